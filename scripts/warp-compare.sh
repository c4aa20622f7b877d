#!/usr/bin/env bash
# Hooke against NVIDIA Warp on this machine's CPU: the benchmark cloth built the
# same way in both (scripts/warp_cloth.py), first checked to agree after the same
# steps, then timed in alternating runs (Warp, Hooke serial, Hooke threads, per
# round) so that drift in the machine's speed falls on all three alike.
#
#   scripts/warp-compare.sh                                  # 100x100 and 700x500, 3 rounds
#   scripts/warp-compare.sh --sizes 50x50,200x200 --rounds 5
#   scripts/warp-compare.sh --hooke /path/to/hooke           # a prebuilt binary
#
# Options (defaults in brackets):
#   --sizes LIST        cloth sizes, comma-separated [100x100,700x500]
#   --rounds N          timing rounds [3]
#   --hooke PATH        the hooke binary [target/release/hooke, built with cargo if missing]
#   --steps N           timed steps per run [300]
#   --warmup N          untimed steps before them [50]
#   --check-steps N     steps before sum_y is compared [1000]
# Env: WARP_VENV (the venv, made on first use) [~/.cache/hooke/warp-venv];
#      OUT (the JSON lines and the table) [target/warp-compare].
#
# Warp's CPU kernels run on one thread; Hooke's threads backend uses every core.
set -euo pipefail
cd "$(dirname "$0")/.."

WARP_VERSION=1.20.1
sizes=100x100,700x500
rounds=3
hooke=target/release/hooke
steps=300
warmup=50
check_steps=1000
while [ $# -gt 0 ]; do
  case "$1" in
    --sizes) sizes=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --hooke) hooke=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --warmup) warmup=$2; shift 2 ;;
    --check-steps) check_steps=$2; shift 2 ;;
    -h|--help) sed -n '2,21p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "warp-compare.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
IFS=, read -r -a size_list <<< "$sizes"
out=${OUT:-target/warp-compare}
mkdir -p "$out"

venv=${WARP_VENV:-$HOME/.cache/hooke/warp-venv}
py=$venv/bin/python
# Reinstall only when the pinned Warp is not the one there, so reruns start at once.
if ! "$py" -c "import warp, numpy, sys; sys.exit(warp.__version__ != '$WARP_VERSION')" 2>/dev/null; then
  echo "== venv $venv (warp-lang $WARP_VERSION, numpy)"
  python3 -m venv "$venv"
  "$py" -m pip install --quiet --upgrade pip
  "$py" -m pip install --quiet "warp-lang==$WARP_VERSION" numpy
fi

if [ ! -x "$hooke" ]; then
  if [ "$hooke" = target/release/hooke ]; then
    echo "== cargo build --release -p hooke-cli"
    cargo build --release -p hooke-cli
  else
    echo "warp-compare.sh: $hooke is not an executable" >&2; exit 2
  fi
fi

cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)
cores=$(nproc)
{
  echo "cpu: $cpu, $cores cores (nproc)"
  echo "date: $(date -u +%FT%TZ)"
  echo "hooke: $("$hooke" --version 2>/dev/null || echo "$hooke")"
  echo "warp-lang: $WARP_VERSION (CPU kernels on one thread)"
  # Other work on the machine inflates every median; the load says how much there was.
  echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
} | tee "$out/machine.txt"

warp() { "$py" scripts/warp_cloth.py "$@" 2>>"$out/warp.stderr"; }

echo "== correctness: sum_y after $check_steps steps from rest"
: > "$out/check.jsonl"
: > "$out/warp.stderr"
for size in "${size_list[@]}"; do
  "$hooke" bench --size "$size" --backend serial --check-steps "$check_steps" --steps 1 \
    --dump "$out/hooke-$size.npy" --json | sed "s/^/{\"who\":\"hooke\",\"rec\":/; s/\$/}/" >> "$out/check.jsonl"
  warp --size "$size" --check-steps "$check_steps" --steps 0 --compare "$out/hooke-$size.npy" \
    | sed "s/^/{\"who\":\"warp\",\"rec\":/; s/\$/}/" >> "$out/check.jsonl"
done
"$py" - "$out/check.jsonl" <<'EOF'
import json, sys
recs = [json.loads(l) for l in open(sys.argv[1])]
ok = True
print("| size | steps | Hooke sum_y | Warp sum_y | relative difference | max position difference (m) | max displacement (m) |")
print("|---|---:|---:|---:|---:|---:|---:|")
for h, w in zip(recs[0::2], recs[1::2]):
    h, w = h["rec"], w["rec"]
    rel = abs(w["sum_y"] - h["sum_y"]) / max(abs(h["sum_y"]), 1e-30)
    # sum_y alone barely sees a lost pin (2e-4 at 100x100): the positions are compared too,
    # against how far the nodes moved.
    ok &= rel <= 1e-4 and w["finite"] and w["max_abs_pos_diff"] <= 1e-2 * w["max_displacement"]
    print(f"| {h['size']} | {h['check_steps']} | {h['sum_y']:.9g} | {w['sum_y']:.9g} | {rel:.2e} | {w['max_abs_pos_diff']:.2e} | {w['max_displacement']:.2e} |")
if not ok:
    sys.exit("warp-compare.sh: Warp and Hooke disagree (sum_y past 1e-4 relative, or positions past 1% of the motion): the models differ")
EOF

echo "== timing: $rounds rounds of Warp, Hooke serial, Hooke threads; $steps steps after $warmup"
: > "$out/timing.jsonl"
tag() { sed "s/^/{\"round\":$1,\"who\":\"$2\",\"rec\":/; s/\$/}/" >> "$out/timing.jsonl"; }
for r in $(seq 1 "$rounds"); do
  for size in "${size_list[@]}"; do
    echo "round $r: $size"
    warp --size "$size" --check-steps "$warmup" --steps "$steps" | tag "$r" warp
    "$hooke" bench --size "$size" --backend serial --check-steps "$warmup" --steps "$steps" --json | tag "$r" serial
    "$hooke" bench --size "$size" --backend threads --check-steps "$warmup" --steps "$steps" --json | tag "$r" threads
  done
done

echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$out/machine.txt"
"$py" - "$out/timing.jsonl" "$cpu" "$cores" "$rounds" <<'EOF' | tee "$out/table.md"
import json, statistics, sys
path, cpu, cores, rounds = sys.argv[1:]
by = {}
fastest = {}
threads = {}
for line in open(path):
    t = json.loads(line)
    size = t["rec"]["size"]
    by.setdefault((size, t["who"]), []).append(t["rec"]["ms_per_step"])
    fastest.setdefault((size, t["who"]), []).append(t["rec"]["ms_min"])
    if t["who"] == "threads":
        threads[size] = t["rec"]["threads"]
sizes = list(dict.fromkeys(s for s, _ in by))
print()
print(f"CPU: {cpu}, {cores} cores. Warp CPU runs on 1 thread; Hooke serial on 1; Hooke threads on "
      f"{', '.join(sorted(set(str(threads[s]) for s in sizes)))}. ms/step: median over {rounds} rounds "
      "of each run's median step.")
print()


def table(times, what):
    print(f"| size | Warp CPU {what} | Hooke serial {what} | Hooke threads {what} | Warp/serial | Warp/threads | serial/threads |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for s in sizes:
        w, se, th = (statistics.median(times[(s, k)]) for k in ("warp", "serial", "threads"))
        print(f"| {s} | {w:.3f} | {se:.3f} | {th:.3f} | {w / se:.1f} | {w / th:.1f} | {se / th:.2f} |")


table(by, "ms/step")
# On a busy machine the median step carries others' work; the fastest step is
# the nearest to the code's own speed, so it is shown too.
print()
print(f"Fastest step, ms (median over {rounds} rounds of each run's fastest):")
print()
table(fastest, "fastest ms")
EOF
