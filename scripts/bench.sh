#!/usr/bin/env bash
# The benchmark figures the README publishes, on this machine. Each line is one
# `hooke bench --json` record; compare figures as ratios within one run.
set -euo pipefail
cd "$(dirname "$0")/.."
H=target/release/hooke
out=${BENCH_OUT:-target/bench}
mkdir -p "$out"
T=$(nproc)
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $T cores" | tee "$out/machine.txt"
run() { "$H" bench --json --threads "$T" "$@" | tee -a "$out/bench.jsonl"; }
: > "$out/bench.jsonl"
# Cloth at the paper sizes: every integrator on serial and threads; the mutex baseline for Euler.
for size in 50x50 200x200 700x500; do
  run --scene cloth --size "$size" --integrator all --backend serial --steps 200
  run --scene cloth --size "$size" --integrator all --backend threads --steps 200
  run --scene cloth --size "$size" --integrator euler --backend paper-mutex --steps 30
done
# Layouts measured against each other (cloth 700x500, Euler, serial and threads).
for layout in stencil pairs gather; do
  run --scene cloth --size 700x500 --layout "$layout" --backend serial --steps 30
  run --scene cloth --size 700x500 --layout "$layout" --backend threads --steps 30
done
# Tet bodies: both list layouts.
for scene in box sphere torus; do
  for layout in pairs gather; do
    run --scene "$scene" --size large --layout "$layout" --backend serial --steps 300
  done
done
# The threading threshold: serial against threads over cloth sizes.
for size in 30x30 50x50 60x60 70x70 80x80 100x100 140x140; do
  run --scene cloth --size "$size" --backend serial --steps 500
  run --scene cloth --size "$size" --backend threads --min-parallel 0 --steps 500
done
# Multi-body drops at the paper's Table 3 sizes.
for n in 3858 10223 38233; do
  run --scene drop --size "$n" --backend serial --steps 100
  run --scene drop --size "$n" --backend threads --steps 100
done
# What each skip saves (README, "Skips").
bash scripts/skips-bench.sh | tee "$out/skips.md"
echo "records: $out/bench.jsonl, $out/skips.jsonl"
