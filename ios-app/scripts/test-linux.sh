#!/usr/bin/env bash
# The iOS app's logic that is not UI (HookeCore, Foundation only) on Linux: compiled with the
# generated Swift bindings (module Hooke) in the cached Debian trixie chroot that
# tests/swift/run.sh makes (Swift 6.0.3, language mode 6), and its XCTest cases run against
# the real release library; test-linux-chroot.sh is the part that runs inside. The SwiftUI
# app is only parsed here, apart from RendererDriver.swift (no UIKit), which is compiled and
# tested; the simulator workflow (.github/workflows/ios.yml) builds and tests the rest.
#
# Usage: ios-app/scripts/test-linux.sh [LIB_DIR] [BINDINGS_DIR]   (make test-ios-core;
# defaults target/release, target/bindings/swift). Env: HOOKE_SWIFT_CHROOT (default
# $HOME/.cache/hooke/swift-chroot). Needs root (chroot, mount /proc). The chroot is made by
# tests/swift/run.sh (make test-swift) on first use; this script only reuses it.
set -euo pipefail
cd "$(dirname "$0")/../.."
LIB_DIR=$(realpath "${1:-target/release}")
BINDINGS=$(realpath "${2:-target/bindings/swift}")
ROOT=${HOOKE_SWIFT_CHROOT:-${HOOKE_CACHE:-$HOME/.cache/hooke}/swift-chroot}
SECONDS=0

[[ -f $LIB_DIR/libhooke_ffi.so ]] || { echo "test-ios-core: $LIB_DIR/libhooke_ffi.so missing (make bindings builds it)"; exit 1; }
for f in Hooke.swift HookeFFI.h HookeFFI.modulemap; do
    [[ -f $BINDINGS/$f ]] || { echo "test-ios-core: $BINDINGS/$f missing (make bindings)"; exit 1; }
done
[[ $(id -u) == 0 ]] || { echo "test-ios-core: needs root (chroot, mount /proc)"; exit 1; }
if [[ ! -f $ROOT/.hooke-ready ]]; then
    echo "test-ios-core: no Swift chroot at $ROOT yet; making it with tests/swift/run.sh's recipe"
    # run.sh makes the chroot first, then runs its own tests (cheap once the chroot exists).
    bash tests/swift/run.sh "$LIB_DIR" "$BINDINGS"
fi

# A copy into the chroot (nothing of the repo is bind-mounted; only /proc is mounted, privately).
WORK=$ROOT/work/hooke-ios-core
rm -rf "$WORK" && mkdir -p "$WORK"/{bindings,core,tests,app,lib,data}
cp "$BINDINGS"/Hooke.swift "$BINDINGS"/HookeFFI.h "$BINDINGS"/HookeFFI.modulemap "$WORK/bindings/"
cp ios-app/HookeKit/Sources/HookeCore/*.swift "$WORK/core/"
cp ios-app/HookeKit/Tests/HookeCoreTests/*.swift "$WORK/tests/"
cp ios-app/scripts/linux-xctest-main.swift "$WORK/tests/main.swift"   # top-level code must be in main.swift
find ios-app/App -name '*.swift' -exec cp {} "$WORK/app/" \;
cp rust/hooke-paper/hong2016-tables.json "$WORK/data/"
cp "$LIB_DIR/libhooke_ffi.so" "$WORK/lib/"

cp ios-app/scripts/test-linux-chroot.sh "$WORK/run.sh"

# Inside a private mount namespace: /proc is mounted for this run only, and no other run's
# mount or unmount of ROOT/proc (tests/swift/run.sh uses the same chroot) can reach it.
unshare --mount --propagation private /bin/bash -c '
    mountpoint -q "$0/proc" || mount -t proc proc "$0/proc"
    exec chroot "$0" /usr/bin/env -i PATH=/usr/bin:/bin HOME=/root RUST_BACKTRACE=0 \
        HOOKE_PAPER_JSON=/work/hooke-ios-core/data/hong2016-tables.json /bin/bash /work/hooke-ios-core/run.sh
' "$ROOT"
echo "test-ios-core: ok (${SECONDS}s)"
