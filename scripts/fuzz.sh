#!/usr/bin/env bash
# Coverage-guided fuzzing of the TetGen reader (rust/hooke-mesh/fuzz, libFuzzer through cargo-fuzz).
#
#   bash scripts/fuzz.sh [SECONDS]     (default 60)
#
# Seeds: every .node/.ele pair in tests/fixtures/tetgen, joined by a NUL byte (the target's input
# format). Exits non-zero on a crash or panic, on a hang (one input over 1 s), on a single
# allocation over 32 MB (inputs are at most a few KB, so a header's count must not size a buffer)
# or on the process passing 1 GB; libFuzzer then writes the input to target/fuzz/artifacts/tetgen/
# and prints how to rerun it. The corpus grows in target/fuzz/corpus/tetgen between runs.
#
# cargo-fuzz is installed once into ~/.cache/hooke/cargo-fuzz. libFuzzer needs the nightly-only
# -Zsanitizer flag; a stable toolchain accepts it with RUSTC_BOOTSTRAP=1 (set only here).
set -euo pipefail
seconds=${1:-60}
cd "$(dirname "$0")/.."
root=$PWD
export PATH="$HOME/.cargo/bin:$PATH"

# libfuzzer-sys compiles libFuzzer's C++ sources.
if ! command -v c++ >/dev/null; then
  command -v apt-get >/dev/null || { echo "fuzz: needs a C++ compiler (Debian: g++)"; exit 1; }
  sudo=$([ "$(id -u)" = 0 ] || echo sudo)
  $sudo apt-get install -y g++ || { $sudo apt-get update && $sudo apt-get install -y g++; }
fi

cache=${HOOKE_CACHE:-$HOME/.cache/hooke}
tools=$cache/cargo-fuzz
if [ ! -x "$tools/bin/cargo-fuzz" ]; then
  echo "fuzz: installing cargo-fuzz into $tools (once)"
  cargo install cargo-fuzz --version 0.13.2 --locked --root "$tools"
fi
export PATH="$tools/bin:$PATH"
export RUSTC_BOOTSTRAP=1

corpus=$root/target/fuzz/corpus/tetgen
mkdir -p "$corpus" "$root/target/fuzz/artifacts/tetgen"
for node in tests/fixtures/tetgen/*.node; do
  ele=${node%.node}.ele
  [ -f "$ele" ] || continue
  { cat "$node"; printf '\0'; cat "$ele"; } > "$corpus/seed-$(basename "${node%.node}")"
done

fuzz_dir=$root/rust/hooke-mesh/fuzz
cargo fuzz build --fuzz-dir "$fuzz_dir" --target-dir "$root/target/fuzz/build" tetgen
log=$root/target/fuzz/tetgen.log
set +e
cargo fuzz run --fuzz-dir "$fuzz_dir" --target-dir "$root/target/fuzz/build" tetgen "$corpus" -- \
  -max_total_time="$seconds" -timeout=1 -malloc_limit_mb=32 -rss_limit_mb=1024 \
  -dict="$fuzz_dir/tetgen.dict" -artifact_prefix="$root/target/fuzz/artifacts/tetgen/" \
  -print_final_stats=1 2>&1 | tee "$log" | grep --line-buffered -E '^#[0-9]+[[:space:]]+pulse'; status=${PIPESTATUS[0]}
set -e
if [ "$status" -ne 0 ]; then
  grep -E -A4 'panicked at|ERROR: libFuzzer|^SUMMARY|^Base64|Test unit written' "$log" | head -n 40
  echo "fuzz: FAILED (status $status); the input is in target/fuzz/artifacts/tetgen/"
  exit 1
fi
# The closing figures: executions, coverage (edges), features, corpus size, speed.
done_line=$(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -n 1)
echo "fuzz: ${seconds} s clean: ${done_line}"
grep -E '^stat::(number_of_executed_units|peak_rss_mb)' "$log" | sed 's/^/fuzz: /'
