#!/usr/bin/env bash
# The spinning-obstacle study of docs/spinning.md: one `tvcbf batch` (1000
# seeds) per scenario x far-field candidate into OUT/<scenario>__<candidate>,
# then scripts/spin_report.py OUT prints the tables.
#   bash scripts/spin_study.sh [--seeds N] [--threads T] [--out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=1000 threads=2 out=out/spin
while [ $# -gt 0 ]; do
  case "$1" in
    --seeds) seeds=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
declare -A cand=(
  [A_today]=""
  [B_clearance]="--set controller.rotation=clearance"
  [C_log]="--set controller.class_k=log"
  [D_quadratic]="--set controller.class_k=quadratic --set controller.gamma2=1"
  [E_clearance_log]="--set controller.rotation=clearance --set controller.class_k=log"
)
for f in spin_bar_planar spin_capsule_planar spin_bar_close_planar fr3_spin_board \
         rectangle_fast_world rectangle_fast_ego rectangle_fast_plain; do
  for c in A_today B_clearance C_log D_quadratic E_clearance_log; do
    d="$out/${f}__$c"
    [ -f "$d/batch.json" ] && continue
    # shellcheck disable=SC2086
    build/tvcbf batch "scenarios/$f.yaml" --seeds "$seeds" --threads "$threads" --out "$d" --quiet ${cand[$c]}
    echo "done $d"
  done
done
/usr/bin/python3 scripts/spin_report.py "$out"
