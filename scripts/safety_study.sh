#!/usr/bin/env bash
# The Monte Carlo safety study of docs/safety.md: collision rates of every
# noisy scenario (ours and the ablations) over many seeds, the k and b sweeps,
# then the figures and tables (scripts/safety_report.py).
#
#   bash scripts/safety_study.sh [--seeds N] [--mujoco-seeds M] [--threads T] [--out DIR] [--report-only]
#
# Defaults: N = 1000, M = 1000, T = all CPUs, DIR = out/safety. Needs a built
# tool (bash scripts/build.sh release; TVCBF=path overrides build/tvcbf).
# Measured on a 2-core VM with --threads 1: about 35 minutes (the MPC batch alone ~9 min).
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=1000 mujoco_seeds=1000 threads="$(nproc)" out=out/safety report_only=0
while [ $# -gt 0 ]; do
  case "$1" in
    --seeds) seeds="$2"; shift 2 ;;
    --mujoco-seeds) mujoco_seeds="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --report-only) report_only=1; shift ;;
    *) echo "safety_study.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
tool="${TVCBF:-build/tvcbf}"
[ -x "$tool" ] || { echo "safety_study.sh: $tool not found; run bash scripts/build.sh release" >&2; exit 2; }
mkdir -p "$out"

# batch ID SCENARIO SEEDS [--set ...]: one batch into $out/ID (skipped when
# $out/ID/batch.json exists with the same seed count and overrides).
batch() {
  local id="$1" scenario="$2" n="$3"; shift 3
  local sets=()
  for s in "$@"; do sets+=(--set "$s"); done
  if [ -f "$out/$id/batch.json" ] && /usr/bin/python3 - "$out/$id/batch.json" "$n" "$@" <<'EOF'
import json, sys
b = json.load(open(sys.argv[1]))
sys.exit(0 if b["seeds"]["count"] == int(sys.argv[2]) and b["overrides"] == sys.argv[3:] else 1)
EOF
  then
    echo "== $id (done)"
    return
  fi
  echo "== $id: $scenario, $n seeds ${*:+(--set $*)}"
  "$tool" batch "scenarios/$scenario.yaml" --seeds "$n" --threads "$threads" --out "$out/$id" "${sets[@]}"
}

if [ "$report_only" = 0 ]; then
  # 1. Collision rates of the noisy scenarios: ours and the ablations.
  for s in circles_noise_aware circles_noise_unaware rectangle_tvcbf rectangle_fast_world rectangle_fast_ego \
           rectangle_fast_plain rectangle_fast_circular rectangle_mpc \
           fr3_board_top fr3_board_top_plain fr3_board_behind fr3_board_behind_plain fr3_two_boxes fr3_two_boxes_plain; do
    batch "$s" "$s" "$seeds"
  done
  for s in fr3_board_top fr3_board_top_plain fr3_board_behind fr3_board_behind_plain fr3_two_boxes fr3_two_boxes_plain; do
    batch "${s}_mujoco" "$s" "$mujoco_seeds" plant=mujoco
  done
  # 2. k against noise: the moving circles with 0.5 m (the paper's), 1.0 m and 3.0 m noise.
  for std in 0.5 1.0 3.0; do
    for k in 0 0.5 1 1.5 2 2.5 3; do
      batch "k_sweep/noise${std}_k${k}" circles_noise_aware "$seeds" "sensor.noise_std=$std" "controller.k=$k"
    done
  done
  # 3. b against the input limits: the rectangle at -8 m/s with |u| <= 1,
  #    with the default relaxation weight and with rho = 1 (a soft barrier).
  for rho in 1e6 1; do
    for b in 0 1 2 3 4 6; do
      batch "b_sweep/rho${rho}_b${b}" rectangle_fast_world "$seeds" "controller.b=$b" "controller.relaxation_weight=$rho"
    done
  done
fi
/usr/bin/python3 scripts/safety_report.py "$out" --docs docs/safety.md --figures docs/figures
