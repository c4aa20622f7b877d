#!/usr/bin/env bash
# Swift bindings on Linux: XCTest in a Debian 13 (trixie) chroot, whose `swiftlang` package
# (Swift 6.0.3) Debian 12 lacks. The chroot is made once with debootstrap and cached outside
# the repo; each run copies the release library, the generated bindings and tests/swift/*.swift
# into ROOT/work/hooke-swift (nothing of the repo is bind-mounted; only /proc is mounted),
# builds the bindings as module `Hooke` (libHooke.so) and the tests against it, and runs them.
#
# Usage: tests/swift/run.sh [LIB_DIR] [BINDINGS_DIR]   (defaults: target/release, target/bindings/swift)
# Env: WGPU_BACKEND, VK_ICD_FILENAMES, NODEVICE_SELECT, HOOKE_GPU_ADAPTER and CI pass into the chroot
# (make test-swift sets lavapipe's); HOOKE_SWIFT_CHROOT (default $HOME/.cache/hooke/swift-chroot), HOOKE_DEBIAN_MIRROR
# (default: the Debian mirror this machine's apt sources name; where they name none, set it to a
# Debian archive URL, the directory holding dists/ and pool/). Needs root (chroot, mount).
set -euo pipefail
cd "$(dirname "$0")/../.."
LIB_DIR=$(realpath "${1:-target/release}")
BINDINGS=$(realpath "${2:-target/bindings/swift}")
ROOT=${HOOKE_SWIFT_CHROOT:-${HOOKE_CACHE:-$HOME/.cache/hooke}/swift-chroot}
SECONDS=0

[[ -f $LIB_DIR/libhooke_ffi.so ]] || { echo "test-swift: $LIB_DIR/libhooke_ffi.so missing (make bindings builds it)"; exit 1; }
for f in Hooke.swift HookeFFI.h HookeFFI.modulemap; do
    [[ -f $BINDINGS/$f ]] || { echo "test-swift: $BINDINGS/$f missing (make bindings)"; exit 1; }
done
[[ $(id -u) == 0 ]] || { echo "test-swift: needs root (debootstrap, chroot, mount /proc)"; exit 1; }

# The Debian mirror the host's apt already uses (deb lines or deb822 URIs:), not the security one;
# nothing when the sources name none.
debian_mirror() {
    cat /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources 2>/dev/null \
        | grep -E '^[[:space:]]*(deb[[:space:]]|URIs:)' | grep -oE 'https?://[^][:space:]]+' \
        | grep -vE 'security' | grep -E '/debian/?$' | head -1 || true
}

if [[ ! -f $ROOT/.hooke-ready ]]; then
    mirror=${HOOKE_DEBIAN_MIRROR:-$(debian_mirror)}
    # A guessed host could be unreachable or unwanted here: ask rather than pick one.
    if [[ -z $mirror ]]; then
        echo "test-swift: no Debian mirror in this machine's apt sources (/etc/apt/sources.list and" \
            "/etc/apt/sources.list.d/) to make the trixie chroot from. Set HOOKE_DEBIAN_MIRROR to a Debian" \
            "archive URL (the directory holding dists/ and pool/), e.g. HOOKE_DEBIAN_MIRROR=http://<mirror>/debian make test"
        exit 1
    fi
    command -v debootstrap >/dev/null || apt-get install -y -q debootstrap >/dev/null
    echo "test-swift: creating the trixie chroot in $ROOT from $mirror (once; about 3 GB)"
    tmp=$ROOT.tmp
    if mountpoint -q "$tmp/proc" 2>/dev/null; then umount "$tmp/proc"; fi
    rm -rf "$tmp"
    mkdir -p "$(dirname "$ROOT")"
    debootstrap --variant=minbase trixie "$tmp" "$mirror" >/dev/null
    mount -t proc proc "$tmp/proc"
    trap 'umount "$tmp/proc" 2>/dev/null || true' EXIT
    chroot "$tmp" /bin/sh -c 'apt-get update -q >/dev/null && DEBIAN_FRONTEND=noninteractive \
        apt-get install -y -q --no-install-recommends swiftlang libc6-dev >/dev/null && apt-get clean'
    umount "$tmp/proc"
    trap - EXIT
    date -u >"$tmp/.hooke-ready"
    rm -rf "$ROOT" && mv "$tmp" "$ROOT"
    echo "test-swift: chroot ready (${SECONDS}s)"
fi
created=$SECONDS

# Lavapipe inside the chroot, once (the GPU backends and the renderer run on it there too).
if [[ ! -f $ROOT/.hooke-vulkan ]]; then
    echo "test-swift: installing lavapipe (mesa-vulkan-drivers, libvulkan1) into the chroot (once)"
    mountpoint -q "$ROOT/proc" || mount -t proc proc "$ROOT/proc"
    chroot "$ROOT" /bin/sh -c 'apt-get update -q >/dev/null && DEBIAN_FRONTEND=noninteractive \
        apt-get install -y -q --no-install-recommends mesa-vulkan-drivers libvulkan1 >/dev/null && apt-get clean'
    umount "$ROOT/proc"
    date -u >"$ROOT/.hooke-vulkan"
fi
vulkan=$SECONDS

# Copy what the build needs into the chroot (a copy, not a bind mount: nothing inside can reach the repo).
WORK=$ROOT/work/hooke-swift
rm -rf "$WORK" && mkdir -p "$WORK/bindings" "$WORK/tests" "$WORK/lib"
cp "$BINDINGS"/Hooke.swift "$BINDINGS"/HookeFFI.h "$BINDINGS"/HookeFFI.modulemap "$WORK/bindings/"
cp tests/swift/*.swift "$WORK/tests/"
cp "$LIB_DIR/libhooke_ffi.so" "$WORK/lib/"

mountpoint -q "$ROOT/proc" || { mount -t proc proc "$ROOT/proc"; trap 'umount "$ROOT/proc" 2>/dev/null || true' EXIT; }
# The GPU environment (make test-swift sets lavapipe's) and CI pass into the otherwise empty environment.
# The host's ICD path may not exist inside: Debian 13 names lavapipe's lvp_icd.json (12: lvp_icd.x86_64.json).
if [[ -n ${VK_ICD_FILENAMES:-} && ! -f $ROOT$VK_ICD_FILENAMES ]]; then
    lvp=$(cd "$ROOT" && ls usr/share/vulkan/icd.d/lvp_icd*.json 2>/dev/null | head -1 || true)
    [[ -n $lvp ]] && VK_ICD_FILENAMES=/$lvp
fi
GPU_ENV=()
for v in WGPU_BACKEND VK_ICD_FILENAMES NODEVICE_SELECT HOOKE_GPU_ADAPTER CI; do
    [[ -n ${!v:-} ]] && GPU_ENV+=("$v=${!v}")
done
chroot "$ROOT" /usr/bin/env -i PATH=/usr/bin:/bin HOME=/root RUST_BACKTRACE=0 "${GPU_ENV[@]}" /bin/bash -c '
    set -euo pipefail
    cd /work/hooke-swift
    W=$PWD
    MAP="-Xcc -fmodule-map-file=$W/bindings/HookeFFI.modulemap"   # an absolute path (a relative one fails)
    echo "test-swift: $(swiftc --version 2>&1 | head -1)"
    mkdir -p build
    swiftc -module-name Hooke -parse-as-library -emit-library -emit-module -emit-module-path build/Hooke.swiftmodule \
        -o build/libHooke.so $MAP bindings/Hooke.swift -L lib -lhooke_ffi
    swiftc -o build/hooke-tests -I build $MAP tests/*.swift -L build -lHooke -L lib -lhooke_ffi \
        -Xlinker -rpath -Xlinker $W/build -Xlinker -rpath -Xlinker $W/lib
    build/hooke-tests
'
echo "test-swift: ok (chroot $([[ $created -gt 0 ]] && echo "created in ${created}s" || echo cached), lavapipe $((vulkan - created))s, build and XCTest $((SECONDS - vulkan))s)"
