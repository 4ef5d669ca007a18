#!/bin/bash
# The orientation-uncertainty study of docs/safety.md ("Orientation uncertainty"):
# danger paper / pose / pose_exact (and paper without orientation noise) on
# planar_rotating_bar and fr3_board_top_rotnoise, 1000 seeds each, into
# out/pose_study/<scenario>_<mode>, then the table. About 10 minutes on one thread.
set -euo pipefail
cd "$(dirname "$0")/.."
out=out/pose_study
mkdir -p "$out"
log="$out/wall_times.log"
: > "$log"
for sc in planar_rotating_bar fr3_board_top_rotnoise; do
  for d in paper pose pose_exact; do
    /usr/bin/time -f "$sc $d wall %e s" -a -o "$log" build/tvcbf batch scenarios/$sc.yaml --seeds 1000 \
      --out "$out/${sc}_$d" --threads 1 --quiet --set controller.danger=$d
  done
  /usr/bin/time -f "$sc ref wall %e s" -a -o "$log" build/tvcbf batch scenarios/$sc.yaml --seeds 1000 \
    --out "$out/${sc}_ref_norotnoise" --threads 1 --quiet --set controller.danger=paper --set sensor.rotation_noise_std=0
done
/usr/bin/python3 scripts/pose_study_table.py "$out" "$log"
