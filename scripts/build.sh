#!/usr/bin/env bash
# Configures and builds tvcbf. Usage: scripts/build.sh [release|sanitize] (default release).
set -euo pipefail
cd "$(dirname "$0")/.."
kind="${1:-release}"
jobs="${TVCBF_JOBS:-$(nproc)}"
case "$kind" in
  release) dir=build; flags=(-DCMAKE_BUILD_TYPE=Release) ;;
  # -O1 -g1 under ASan: line tables (stack traces keep file:line); -g1 compiled the heaviest file ~30 %
  # faster than -g, -O1 ~33 % faster than -O2 (scaling_fcl_test.cc: 203 s against 303 s). CI's
  # whole ASan build: 15.9 min at -O1, 23.8 min at -O2.
  sanitize) dir=build-asan; flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DTVCBF_SANITIZE=ON -DTVCBF_BUILD_BENCHMARKS=OFF) ;;
  *) echo "unknown build kind '$kind' (release|sanitize)" >&2; exit 2 ;;
esac
cmake -S . -B "$dir" "${flags[@]}" > /dev/null
cmake --build "$dir" -j "$jobs"
