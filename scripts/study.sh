#!/usr/bin/env bash
# The one-second work-precision studies the README publishes (docs/study/) and
# the method table built into the library from them (rust/hooke-ffi/methods.json).
# Every run is timed on this machine, so run it with nothing else on the machine;
# the whole set takes about 45 minutes on 2 cores.
#
#   scripts/study.sh            every scene
#   scripts/study.sh cloth-50x50 box-small   only those
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p hooke-cli
H=target/release/hooke
T=$(nproc)
common=(--t-end 1 --frame-ladder --precision f32 --threads "$T" --integrator all --max-run-seconds 25)

study() {
  local name=$1
  shift
  echo "== $name" >&2
  "$H" accuracy "${common[@]}" "$@" --out "docs/study/$name"
}

run_one() {
  case $1 in
  cloth-50x50) study "$1" --scene cloth --size 50x50 --reference-dt 2.5e-5 --reference-refinements 1 \
    --scheme tr-bdf2,bdf2,backward-euler --global-solve multigrid,direct,chebyshev --iterations 1,3,10 ;;
  cloth-100x100) study "$1" --scene cloth --size 100x100 --reference-dt 2.5e-5 --reference-refinements 1 \
    --scheme tr-bdf2,bdf2 --global-solve multigrid,direct,chebyshev --iterations 3,10 ;;
  cloth-200x200) study "$1" --scene cloth --size 200x200 --reference-dt 2.5e-5 --reference-refinements 1 \
    --scheme tr-bdf2,bdf2 --global-solve multigrid,direct --iterations 1,3,10 ;;
  # Contact makes the drops chaotic: a finer reference does not converge, so one step is used.
  drop-3858) study "$1" --scene drop --size 3858 --reference-dt 2.5e-5 --reference-refinements 0 \
    --scheme tr-bdf2,bdf2,backward-euler --global-solve direct --iterations 1,3,10 ;;
  drop-38233) study "$1" --scene drop --size 38233 --reference-dt 5e-5 --reference-refinements 0 \
    --scheme tr-bdf2,bdf2 --global-solve direct --iterations 1,3,10 ;;
  box-small | sphere-small | torus-small) study "$1" --scene "${1%-small}" --size small \
    --reference-dt 2.5e-5 --reference-refinements 0 \
    --scheme tr-bdf2,bdf2,backward-euler --global-solve direct --iterations 1,3,10 ;;
  *)
    echo "unknown study $1" >&2
    exit 2
    ;;
  esac
}

if [ $# -eq 0 ]; then
  set -- cloth-50x50 cloth-100x100 cloth-200x200 drop-3858 drop-38233 box-small sphere-small torus-small
fi
for s in "$@"; do run_one "$s"; done
"$H" methods docs/study/*/accuracy.json --out rust/hooke-ffi/methods.json
python3 scripts/study-table.py docs/study/*/accuracy.json > docs/study/tables.md
echo "wrote docs/study/ and rust/hooke-ffi/methods.json" >&2
