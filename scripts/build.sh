#!/usr/bin/env bash
# Configures and builds tvcbf. Usage: scripts/build.sh [release|sanitize] (default release).
set -euo pipefail
cd "$(dirname "$0")/.."
kind="${1:-release}"
jobs="${TVCBF_JOBS:-$(nproc)}"
case "$kind" in
  release) dir=build; flags=(-DCMAKE_BUILD_TYPE=Release) ;;
  # -g1 (line tables: stack traces keep file:line) compiles ~30 % faster than -g under ASan.
  sanitize) dir=build-asan; flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG" -DTVCBF_SANITIZE=ON -DTVCBF_BUILD_BENCHMARKS=OFF) ;;
  *) echo "unknown build kind '$kind' (release|sanitize)" >&2; exit 2 ;;
esac
cmake -S . -B "$dir" "${flags[@]}" > /dev/null
cmake --build "$dir" -j "$jobs"
