#!/usr/bin/env bash
# Builds tvcbf and runs every test. Usage: scripts/test.sh [release|sanitize|fuzz|all] (default all:
# the release build, then the AddressSanitizer + UndefinedBehaviorSanitizer build, then the
# libFuzzer targets for TVCBF_FUZZ_SECONDS each, scripts/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
kinds="${1:-all}"
[ "$kinds" = all ] && kinds="release sanitize fuzz"
jobs="${TVCBF_JOBS:-$(nproc)}"
for kind in $kinds; do
  if [ "$kind" = fuzz ]; then
    bash scripts/fuzz.sh
    continue
  fi
  bash scripts/build.sh "$kind"
  dir=build; [ "$kind" = sanitize ] && dir=build-asan
  echo "== tests ($kind)"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir "$dir" --output-on-failure -j "$jobs"
done
