#!/usr/bin/env bash
# Builds tvcbf and runs every test. Usage: scripts/test.sh [release|sanitize|all] (default all:
# the release build, then the AddressSanitizer + UndefinedBehaviorSanitizer build).
set -euo pipefail
cd "$(dirname "$0")/.."
kinds="${1:-all}"
[ "$kinds" = all ] && kinds="release sanitize"
jobs="${TVCBF_JOBS:-$(nproc)}"
for kind in $kinds; do
  bash scripts/build.sh "$kind"
  dir=build; [ "$kind" = sanitize ] && dir=build-asan
  echo "== tests ($kind)"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir "$dir" --output-on-failure -j "$jobs"
done
