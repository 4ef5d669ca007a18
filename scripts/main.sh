#!/usr/bin/env bash
# The main job: set up, build, run every scenario in scenarios/ (the paper's
# experiments) and write out/summary.md, out/<scenario>/ (log, summary,
# figures), and the benchmarks (docs/benchmarks.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh release
mkdir -p out
echo "== scenarios -> out/<scenario>/"
dirs=()
for f in scenarios/*.yaml; do
  name="$(basename "$f" .yaml)"
  build/tvcbf run "$f" --out "out/$name"
  dirs+=("out/$name")
  if grep -q "^plant:" "$f"; then  # arm scenarios: also on the MuJoCo plant
    build/tvcbf run "$f" --out "out/${name}_mujoco" --set plant=mujoco
    dirs+=("out/${name}_mujoco")
  fi
done
echo "== figures"
/usr/bin/python3 scripts/plot_run.py "${dirs[@]}"
echo "== summary -> out/summary.md"
/usr/bin/python3 scripts/summary_table.py --out out/summary.md "${dirs[@]}"
echo "== benchmarks (scaling engine, safety-filter tick, QP, planar control steps, scaling with obstacles) -> docs/benchmarks.md"
/usr/bin/python3 scripts/benchmark_table.py --binary build/scaling_bench --output docs/benchmarks.md --save-json out/scaling_bench.json \
  --extra build/filter_bench --extra build/qp_bench --extra build/planar_bench --extra build/arm_bench --extra build/hull_bench --extra build/clutter_bench
echo "== example query"
build/tvcbf scaling --input examples/scaling_query.json > out/scaling_query_result.json
echo "main job done: out/summary.md, out/<scenario>/{log.csv,summary.json,snapshots.png,h.png,distance.png}, docs/benchmarks.md"
