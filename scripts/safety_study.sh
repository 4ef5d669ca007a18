#!/usr/bin/env bash
# The Monte Carlo safety study of docs/safety.md, as `tvcbf sweep`s (docs/cluster.md):
# collision rates of every noisy scenario (ours and the ablations, each an axis of
# a sweep), the k sweep against noise and the b sweep against the input limits;
# then the figures and tables (scripts/safety_report.py reads the sweep directories).
#
#   bash scripts/safety_study.sh [--seeds N] [--threads T] [--out DIR] [--report-only]
#
# Defaults: N = 1000, T = all CPUs, DIR = out/safety. Needs a built tool
# (bash scripts/build.sh release; TVCBF=path overrides build/tvcbf). An
# interrupted study picks up where it stopped (every sweep runs with --resume);
# a sweep directory that holds a different sweep is refused with the reason.
# Each sweep can as well run on a cluster (--shard, then `tvcbf sweep merge`).
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=1000 threads="$(nproc)" out=out/safety report_only=0
while [ $# -gt 0 ]; do
  case "$1" in
    --seeds) seeds="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --report-only) report_only=1; shift ;;
    *) echo "safety_study.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
tool="${TVCBF:-build/tvcbf}"
[ -x "$tool" ] || { echo "safety_study.sh: $tool not found; run bash scripts/build.sh release" >&2; exit 2; }
mkdir -p "$out"

# sweep ID SCENARIO PATH=V1,V2,... [PATH=...]: one sweep of $seeds seeds into $out/ID.
sweep() {
  local id="$1" scenario="$2"; shift 2
  local grid=()
  for g in "$@"; do grid+=(--grid "$g"); done
  echo "== $id: $scenario x $* x $seeds seeds"
  "$tool" sweep "scenarios/$scenario.yaml" "${grid[@]}" --seeds "$seeds" --threads "$threads" --out "$out/$id" --resume
}

if [ "$report_only" = 0 ]; then
  # 1. k against noise on the moving circles (0.5 m is the paper's noise). Its points
  #    (0.5, k = 1) and (0.5, k = 0) are the rows circles_noise_aware and _unaware.
  sweep circles circles_noise_aware sensor.noise_std=0.5,1.0,3.0 controller.k=0,0.5,1,1.5,2,2.5,3
  # 2. The rectangle: noise handling (k) x inflation (b), the TVCBF and its ablations.
  sweep rectangle rectangle_tvcbf controller.k=1,0 controller.b=1,0
  sweep rectangle_mpc rectangle_mpc sensor.noise_std=0.05            # one point: the baseline as written
  # 3. The rectangle at -8 m/s: sensor frame x k x b (rows fast_world, fast_ego, fast_plain),
  #    the circular-CBF baseline in both frames, and b against the input limits |u| <= 1
  #    with the default relaxation weight and with rho = 1 (a soft barrier).
  sweep rectangle_fast rectangle_fast_world sensor.frame=world,robot controller.k=1,0 controller.b=4,0
  sweep rectangle_fast_circular rectangle_fast_circular sensor.frame=world,robot
  sweep b_sweep rectangle_fast_world controller.relaxation_weight=1e6,1 controller.b=0,1,2,3,4,6
  # 4. The FR3 experiments and their plain ablations on the kinematic and the MuJoCo plant.
  for s in fr3_board_top fr3_board_behind fr3_two_boxes; do
    sweep "$s" "$s" plant=kinematic,mujoco
    sweep "${s}_plain" "${s}_plain" plant=kinematic,mujoco
  done
fi
/usr/bin/python3 scripts/safety_report.py "$out" --docs docs/safety.md --figures docs/figures
