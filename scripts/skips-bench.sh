#!/usr/bin/env bash
# What each skip saves, as pairs of `hooke bench --json` runs in one go (README, "Skips"):
# bodies at rest against the same scene moving, and zero coefficients against the defaults.
# Prints a markdown table; records go to target/bench/skips.jsonl.
set -euo pipefail
cd "$(dirname "$0")/.."
H=${HOOKE:-target/release/hooke}
out=${BENCH_OUT:-target/bench}
mkdir -p "$out"
: > "$out/skips.jsonl"
run() { "$H" bench --json "$@" | tee -a "$out/skips.jsonl" >/dev/null; }
# label | arguments (one record each)
cases=(
  "drop 3858, moving|--scene drop --size 3858 --steps 300"
  "drop 3858, at rest (settled 4 s)|--scene drop --size 3858 --steps 300 --settle 4"
  "drop 3858, at rest, sleeping off|--scene drop --size 3858 --steps 300 --settle 4 --no-sleep"
  "cloth 100x100 drag 1, moving|--scene cloth --size 100x100 --drag 1 --steps 300"
  "cloth 100x100 drag 1, settled (14 s)|--scene cloth --size 100x100 --drag 1 --steps 300 --settle 14"
  "cloth 200x200|--scene cloth --size 200x200 --steps 300"
  "cloth 200x200, damping 0|--scene cloth --size 200x200 --steps 300 --damping 0"
  "cloth 200x200, bending 0|--scene cloth --size 200x200 --steps 300 --bending 0"
  "cloth 200x200, gravity 0|--scene cloth --size 200x200 --steps 300 --gravity 0"
  "cloth 200x200, all three 0|--scene cloth --size 200x200 --steps 300 --damping 0 --bending 0 --gravity 0"
  "sphere large|--scene sphere --size large --steps 300"
  "sphere large, damping 0|--scene sphere --size large --steps 300 --damping 0"
  "sphere large, surface contact|--scene sphere --size large --steps 300 --contact surface"
)
echo "| case | µs/step | springs/step | nodes/step | floor tests/step | asleep |"
echo "|---|---:|---:|---:|---:|---:|"
for c in "${cases[@]}"; do
  label=${c%%|*}
  # shellcheck disable=SC2086
  run ${c#*|}
  tail -1 "$out/skips.jsonl" | python3 -c "
import json, sys
r = json.loads(sys.stdin.read())
print(f\"| $label | {r['ms_per_step'] * 1e3:.2f} | {r['springs_evaluated']} | {r['nodes_integrated']} | {r['collision_tests']} | {r['sleeping_bodies']}/{r['bodies']} |\")"
done
