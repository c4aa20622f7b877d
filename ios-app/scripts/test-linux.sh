#!/usr/bin/env bash
# The iOS app's logic that is not UI (HookeCore, Foundation only) on Linux: compiled with the
# generated Swift bindings (module Hooke) in the cached Debian trixie chroot that
# tests/swift/run.sh makes (Swift 6.0.3, language mode 6), and its XCTest cases run against
# the real release library. The SwiftUI app sources are only parsed here (no SwiftUI/UIKit on
# Linux); the simulator workflow (.github/workflows/ios.yml) builds and tests them.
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

# A copy into the chroot (nothing of the repo is bind-mounted; only /proc is mounted).
WORK=$ROOT/work/hooke-ios-core
rm -rf "$WORK" && mkdir -p "$WORK"/{bindings,core,tests,app,lib,data}
cp "$BINDINGS"/Hooke.swift "$BINDINGS"/HookeFFI.h "$BINDINGS"/HookeFFI.modulemap "$WORK/bindings/"
cp ios-app/HookeKit/Sources/HookeCore/*.swift "$WORK/core/"
cp ios-app/HookeKit/Tests/HookeCoreTests/*.swift "$WORK/tests/"
cp ios-app/scripts/linux-xctest-main.swift "$WORK/tests/main.swift"   # top-level code must be in main.swift
find ios-app/App -name '*.swift' -exec cp {} "$WORK/app/" \;
cp rust/hooke-cli/src/hong2016-tables.json "$WORK/data/"
cp "$LIB_DIR/libhooke_ffi.so" "$WORK/lib/"

mountpoint -q "$ROOT/proc" || { mount -t proc proc "$ROOT/proc"; trap 'umount "$ROOT/proc" 2>/dev/null || true' EXIT; }
chroot "$ROOT" /usr/bin/env -i PATH=/usr/bin:/bin HOME=/root RUST_BACKTRACE=0 \
    HOOKE_PAPER_JSON=/work/hooke-ios-core/data/hong2016-tables.json /bin/bash -c '
    set -euo pipefail
    cd /work/hooke-ios-core
    W=$PWD
    MAP="-Xcc -fmodule-map-file=$W/bindings/HookeFFI.modulemap"   # an absolute path (a relative one fails)
    echo "test-ios-core: $(swiftc --version 2>&1 | head -1)"
    mkdir -p build
    # The generated bindings as module Hooke, as the Swift package builds them (target Hooke).
    swiftc -swift-version 6 -module-name Hooke -parse-as-library -emit-library -emit-module \
        -emit-module-path build/Hooke.swiftmodule -o build/libHooke.so $MAP bindings/Hooke.swift -L lib -lhooke_ffi
    # HookeCore: Foundation and Hooke only, Swift 6 language mode (strict concurrency), warnings are errors.
    swiftc -swift-version 6 -warnings-as-errors -enable-testing -module-name HookeCore -parse-as-library -emit-library \
        -emit-module -emit-module-path build/HookeCore.swiftmodule -o build/libHookeCore.so -I build $MAP \
        core/*.swift -L build -lHooke -L lib -lhooke_ffi -Xlinker -rpath -Xlinker $W/build -Xlinker -rpath -Xlinker $W/lib
    imports=$(grep -ho "^import [A-Za-z_]*" core/*.swift | sort -u | tr "\n" " ")
    [[ $imports == "import Foundation import Hooke " ]] || { echo "test-ios-core: HookeCore imports $imports(only Foundation and Hooke allowed)"; exit 1; }
    # The SwiftUI app: syntax only (SwiftUI, UIKit and Metal do not exist on Linux).
    if compgen -G "app/*.swift" >/dev/null; then
        swiftc -parse app/*.swift
        echo "test-ios-core: app sources parse ($(ls app | wc -l) files; type-checked only by xcodebuild)"
    fi
    # Every renderer call of the app is in RendererDriver.swift (Foundation, Hooke, HookeCore):
    # type-checked here against the bindings once they export the renderer.
    RENDERER=()
    if grep -q "^open class Renderer\b" bindings/Hooke.swift; then
        RENDERER=(-D HOOKE_RENDERER app/RendererDriver.swift app/RendererDriverTests.swift)
        echo "test-ios-core: the app'"'"'s renderer calls (App/Sources/RendererDriver.swift) are compiled and tested"
    else
        echo "test-ios-core: the bindings export no Renderer yet; RendererDriver.swift parsed only"
    fi
    # The test cases in Swift 5 mode (XCTest'"'"'s allTests lists are not Sendable).
    swiftc -swift-version 5 -o build/hooke-ios-core-tests -I build $MAP tests/*.swift "${RENDERER[@]}" \
        -L build -lHookeCore -lHooke -L lib -lhooke_ffi \
        -Xlinker -rpath -Xlinker $W/build -Xlinker -rpath -Xlinker $W/lib
    # A Vulkan driver in the chroot (lavapipe), if one was installed there, gives the
    # renderer and the GPU backends an adapter; otherwise their unavailable paths are tested.
    for LVP in /usr/share/vulkan/icd.d/lvp_icd.json /usr/share/vulkan/icd.d/lvp_icd.x86_64.json; do
        if [[ -f $LVP ]]; then
            export WGPU_BACKEND=vulkan VK_ICD_FILENAMES=$LVP NODEVICE_SELECT=1
            echo "test-ios-core: GPU paths on lavapipe ($LVP)"
            break
        fi
    done
    build/hooke-ios-core-tests
'
echo "test-ios-core: ok (${SECONDS}s)"
