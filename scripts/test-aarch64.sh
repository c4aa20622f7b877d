#!/usr/bin/env bash
# The core's tests that matter on the phones' instruction set, for aarch64-unknown-linux-gnu
# under qemu-user: the reference sums, serial ≡ threads, the SIMD variants (and the hand-written
# NEON stencil, bit for bit against the portable one) against the bits the x86-64 portable build
# records, and the property tests at a small count.
#
# Installs what it needs once (Debian: qemu-user, gcc-aarch64-linux-gnu, libc6-dev-arm64-cross;
# rustup: the aarch64 target). Emulation runs about 20x slower than this machine, so the long
# cases run shorter (HOOKE_DETERMINISM_STEPS) or are left to the native run: the 200x200 and
# 700x500 reference sums and the 1.5 s floor-contact run, which check arithmetic the other cases
# cover.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
target=aarch64-unknown-linux-gnu
sysroot=/usr/aarch64-linux-gnu

if ! command -v qemu-aarch64 >/dev/null || ! command -v aarch64-linux-gnu-gcc >/dev/null || [ ! -d "$sysroot/lib" ]; then
  command -v apt-get >/dev/null || { echo "test-aarch64: needs qemu-aarch64 and aarch64-linux-gnu-gcc (Debian: qemu-user gcc-aarch64-linux-gnu)"; exit 1; }
  sudo=$([ "$(id -u)" = 0 ] || echo sudo)
  packages="qemu-user gcc-aarch64-linux-gnu libc6-dev-arm64-cross"
  $sudo apt-get install -y $packages || { $sudo apt-get update && $sudo apt-get install -y $packages; }
fi
rustup target list --installed | grep -qx "$target" || rustup target add "$target"

export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_RUNNER="qemu-aarch64 -L $sysroot"
export HOOKE_DETERMINISM_STEPS=${HOOKE_DETERMINISM_STEPS:-100}
export HOOKE_PROPERTY_CASES=${HOOKE_PROPERTY_CASES:-16}
start=$SECONDS
cargo test --release -p hooke --target "$target" --test reference --test determinism --test simd --test properties -- \
  --skip cloth_700x500 --skip cloth_200x200 --skip tet_bodies_fall_bounce
echo "test-aarch64: passed under $(qemu-aarch64 --version | head -n 1) in $((SECONDS - start)) s"
