#!/usr/bin/env bash
# The main job: set up, build, and run what tvcbf reproduces so far, writing
# the summary table and figures under out/ (and docs/benchmarks.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh release
mkdir -p out
echo "== benchmarks (scaling engine, safety-filter tick, QP) -> docs/benchmarks.md"
/usr/bin/python3 scripts/benchmark_table.py --binary build/scaling_bench --output docs/benchmarks.md --save-json out/scaling_bench.json \
  --extra build/filter_bench --extra build/qp_bench
echo "== example query"
build/tvcbf scaling --input examples/scaling_query.json | tee out/scaling_query_result.json
echo "main job done: docs/benchmarks.md, out/"
