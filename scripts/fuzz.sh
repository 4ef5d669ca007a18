#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang (ASan + UBSan) in build-fuzz and
# runs each for TVCBF_FUZZ_SECONDS seconds (default 60). Exits non-zero if any
# target reports a crash, a leak, a timeout, an out-of-memory or a sanitizer error
# (the reproducer is left in build-fuzz/fuzz/work/<target>/artifacts/).
# Usage: scripts/fuzz.sh [TARGET ...]   (default: all four; fuzz/README.md)
# The checked-in corpora (fuzz/corpus/<target>/) are copied, never written to.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
seconds="${TVCBF_FUZZ_SECONDS:-60}"
jobs="${TVCBF_JOBS:-$(nproc)}"
dir="${TVCBF_FUZZ_BUILD_DIR:-build-fuzz}"
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(fuzz_scenario_loader fuzz_scaling_query fuzz_scaling_solver fuzz_urdf_robot)

# RelWithDebInfo without -DNDEBUG: Eigen's and the library's assertions stay on; line tables only
# (-gline-tables-only: stack traces keep file:line).
CC=clang CXX=clang++ cmake -S . -B "$dir" -DTVCBF_FUZZ=ON -DTVCBF_VIEWER=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" > /dev/null
cmake --build "$dir" -j "$jobs" --target "${targets[@]}"

# A smaller quarantine than ASan's 256 MB: with it the RSS of a long run levels off well below
# -rss_limit_mb (it otherwise grows by ~1.5 KB per execution for minutes).
export ASAN_OPTIONS="${ASAN_OPTIONS:-quarantine_size_mb=64:detect_stack_use_after_return=1:strict_string_checks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# Leaks inside assimp and urdfdom on malformed input are suppressed (fuzz/lsan.supp says which and why).
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$root/fuzz/lsan.supp:print_suppressions=0}"
failed=()
summary=()
for t in "${targets[@]}"; do
  work="$dir/fuzz/work/$t"
  rm -rf "$work"
  mkdir -p "$work/corpus" "$work/artifacts"
  cp fuzz/corpus/"$t"/* "$work/corpus/"
  args=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -seed=1 -print_final_stats=1
        -artifact_prefix="$work/artifacts/")
  seeds=()
  target_env=()
  case "$t" in
    fuzz_scenario_loader) args+=(-dict=fuzz/dict/scenario.dict); seeds=("$root/scenarios" "$root/tests/malformed/scenarios") ;;
    fuzz_scaling_query) args+=(-dict=fuzz/dict/scaling_query.dict); seeds=("$root/tests/malformed/json") ;;
    # assimp hands strtol() line buffers that are not NUL-terminated (reads stay in bounds): fuzz/README.md.
    fuzz_urdf_robot) args+=(-dict=fuzz/dict/urdf.dict); seeds=("$root/models")
      target_env=("ASAN_OPTIONS=$ASAN_OPTIONS:strict_string_checks=0") ;;
  esac
  # Extra seed directories, read only (libFuzzer writes new inputs to the first directory only).
  existing=()
  for s in "${seeds[@]}"; do [ -d "$s" ] && existing+=("$s"); done
  seeds=("${existing[@]}")
  echo "== fuzz $t (${seconds} s)"
  set +e
  env "${target_env[@]}" "$dir/fuzz/$t" "${args[@]}" "$work/corpus" "${seeds[@]}" > "$work/log.txt" 2>&1
  rc=$?
  set -e
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log.txt" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$work/log.txt" | tail -1)
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$work/log.txt" | tail -1)
  cov=$(grep -Eo 'cov: [0-9]+ ft: [0-9]+ corp: [0-9]+/[0-9]+[a-zA-Z]*' "$work/log.txt" | tail -1)
  secs=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$work/log.txt" | tail -1)
  # Edge coverage of the final corpus per source file (libFuzzer's -print_coverage); this also
  # re-runs every corpus input once.
  set +e
  env "${target_env[@]}" "$dir/fuzz/$t" -runs=0 -print_coverage=1 -artifact_prefix="$work/artifacts/" "$work/corpus" "${seeds[@]}" \
    > "$work/coverage.txt" 2>&1
  rc_cov=$?
  set -e
  [ "$rc" -eq 0 ] && rc=$rc_cov
  line="$t: rc $rc, ${execs:-?} execs in ${secs:-?} s (${rate:-?}/s), ${cov:-no coverage line}, peak rss ${rss:-?} MB"
  summary+=("$line")
  /usr/bin/python3 fuzz/coverage_summary.py "$root" < "$work/coverage.txt" > "$work/coverage_summary.txt" || true
  if [ "$rc" -ne 0 ] || [ -n "$(ls -A "$work/artifacts")" ]; then
    failed+=("$t")
    grep -E -m 20 -A 30 'ERROR: |==ERROR|runtime error|fuzz_[a-z_]+: |Test unit written' "$work/log.txt" | head -80 || true
    echo "FAILED: $line; log $work/log.txt, artifacts $work/artifacts/"
  else
    echo "ok: $line"
  fi
  cat "$work/coverage_summary.txt"
done
echo "== fuzz summary"
printf '%s\n' "${summary[@]}"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: findings in ${failed[*]}" >&2
  exit 1
fi
