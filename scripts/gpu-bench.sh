#!/usr/bin/env bash
# GPU figures for the README, on a machine with a real GPU. Builds
# release, prints the adapter, reruns the paper's Table 1 with every backend,
# and times `gpu` on the 700x500 cloth with many steps per submit.
#
#   scripts/gpu-bench.sh              # results in $OUT, else target/gpu-bench/
#   HOOKE_GPU_ADAPTER=h100 scripts/gpu-bench.sh   # pick an adapter by name
#   QUICK=1 ALLOW_CPU_ADAPTER=1 scripts/gpu-bench.sh # smoke test of the script (small sizes, lavapipe ok)
#   HOOKE=/path/to/hooke scripts/gpu-bench.sh       # use a prebuilt binary (a machine without crates.io)
#   MARKDOWN=1 scripts/gpu-bench.sh                 # also print Table 1 as markdown (runs it twice)
#
# The GPU machine needs a Vulkan driver (libvulkan1 and the vendor's ICD);
# `WGPU_BACKEND=vulkan` pins the API if several are present.
#
# Everything lands as JSON lines: paper-table1.jsonl (one row per size x
# integrator, ms per step by backend; paper-table1.md with MARKDOWN=1),
# bench-700x500.jsonl (`hooke bench` records), layouts.jsonl (the gpu force
# layouts against each other), plus machine.txt with the adapter. Lavapipe (llvmpipe) is for correctness only:
# the script refuses to publish from it unless ALLOW_CPU_ADAPTER=1.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${OUT:-target/gpu-bench}
mkdir -p "$out"
export NODEVICE_SELECT=1 # no display probing by Mesa's device-select layer
if [ "${QUICK:-0}" = 1 ]; then
  big=100x100; paper_sizes=(--sizes 50x50,100x100); steps=50; budget=0.1
else
  big=700x500; paper_sizes=(); steps=1000; budget=1.0
fi

if [ -n "${HOOKE:-}" ]; then
  H=$HOOKE
else
  echo "== build (release)"
  cargo build --release -p hooke-cli
  H=${CARGO_TARGET_DIR:-target}/release/hooke
fi

echo "== adapter"
probe=$("$H" bench --backend gpu --size 10x10 --steps 1 --check-steps 1 --json)
adapter=$(printf '%s\n' "$probe" | sed -n 's/.*"adapter":"\([^"]*\)".*/\1/p')
echo "adapter: $adapter"
{
  echo "adapter: $adapter"
  echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores"
  command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader || true
  echo "date: $(date -u +%FT%TZ)"
} | tee "$out/machine.txt"
case "$adapter" in
  *llvmpipe*|*lavapipe*|*SwiftShader*)
    if [ "${ALLOW_CPU_ADAPTER:-0}" != 1 ]; then
      echo "the adapter is a CPU rasteriser; set ALLOW_CPU_ADAPTER=1 to run anyway (figures not for publishing)" >&2
      exit 1
    fi ;;
esac

echo "== hooke paper --table 1, every backend"
"$H" paper --table 1 --backends all --steps 400 --budget "$budget" "${paper_sizes[@]}" --json | tee "$out/paper-table1.jsonl"
if [ "${MARKDOWN:-0}" = 1 ]; then
  "$H" paper --table 1 --backends all --steps 400 --budget "$budget" "${paper_sizes[@]}" | tee "$out/paper-table1.md"
fi

echo "== $big on gpu, batched (64 steps per submit), every integrator"
: > "$out/bench-$big.jsonl"
for integrator in euler midpoint rk4 verlet; do
  "$H" bench --backend gpu --size "$big" --integrator "$integrator" --steps "$steps" --json | tee -a "$out/bench-$big.jsonl"
done
# The paper's split beside it, and the CPU for scale.
"$H" bench --backend gpu-hybrid --size "$big" --steps 100 --json | tee -a "$out/bench-$big.jsonl"
"$H" bench --backend threads --size "$big" --steps 100 --json | tee -a "$out/bench-$big.jsonl"

echo "== gpu force layouts against each other (cloth $big, tets large)"
: > "$out/layouts.jsonl"
for layout in stencil gather pairs; do
  "$H" bench --backend gpu --size "$big" --layout "$layout" --steps "$steps" --json | tee -a "$out/layouts.jsonl"
done
for scene in box sphere torus; do
  for layout in gather pairs; do
    for backend in gpu gpu-hybrid; do
      "$H" bench --backend "$backend" --scene "$scene" --size large --layout "$layout" --steps "$steps" --json | tee -a "$out/layouts.jsonl"
    done
  done
done

echo "results in $out"
