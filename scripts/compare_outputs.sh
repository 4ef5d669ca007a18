#!/usr/bin/env bash
# Proves that a refactor changes no output: runs two tvcbf binaries (before / after) on every
# shipped scenario (plus --seed 7, plus plant=mujoco for the arm scenarios), the scaling example,
# the malformed-input corpus, a small batch (and its shards + merge) and the --help / usage
# texts, then compares the two output trees file by file with only the wall-clock timings masked
# (log.csv step_us, summary.json / runs.jsonl step_time_us, batch.json wall_time_s and the
# step_time_us quantiles). Details: the docstring of scripts/compare_outputs.py.
#
# usage: scripts/compare_outputs.sh [-j N] [--reuse-a DIR] BIN_A BIN_B [WORKDIR]
#
#   BIN_A, BIN_B    the two tvcbf executables; the trees go to WORKDIR/a and WORKDIR/b
#   WORKDIR         default: a new mktemp -d directory (kept, its path is printed)
#   --reuse-a DIR   use DIR (a tree written earlier, e.g. by
#                   `scripts/compare_outputs.py generate BIN_A DIR`) as the A tree instead of
#                   running BIN_A, which is then not used (it may be given as -). If the inputs
#                   (scenarios, models, tests/malformed, examples) changed since, inputs.sha256
#                   differs and the comparison fails.
#   -j N            commands run in parallel per side (default 2; each uses one core, the
#                   batch uses 2 threads)
#
# Both binaries run from the checkout root with the same relative paths, whatever the caller's
# working directory. Prints one line per differing file, then "compared N files, M differ".
# Exit status: 0 identical (timings aside), 1 a difference or different file sets, 2 usage error.
set -euo pipefail

usage() { sed -n '/^# usage:/,/^# Exit status/s/^# \{0,1\}//p' "$0" >&2; exit 2; }

here="$(cd "$(dirname "$0")" && pwd)"
py=/usr/bin/python3
[ -x "$py" ] || py=python3
jobs=2
reuse_a=
pos=()
while [ $# -gt 0 ]; do
  case "$1" in
    -j) [ $# -ge 2 ] || usage; jobs="$2"; shift 2 ;;
    -j*) jobs="${1#-j}"; shift ;;
    --reuse-a) [ $# -ge 2 ] || usage; reuse_a="$2"; shift 2 ;;
    --reuse-a=*) reuse_a="${1#--reuse-a=}"; shift ;;
    -h|--help) usage ;;
    --) shift; pos+=("$@"); break ;;
    -) pos+=("$1"); shift ;;
    -?*) echo "compare_outputs.sh: unknown option $1" >&2; usage ;;
    *) pos+=("$1"); shift ;;
  esac
done
[ ${#pos[@]} -ge 2 ] && [ ${#pos[@]} -le 3 ] || usage
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || { echo "compare_outputs.sh: -j must be a positive integer, got $jobs" >&2; exit 2; }
bin_a="${pos[0]}"
bin_b="${pos[1]}"
workdir="${pos[2]:-}"
if [ -z "$reuse_a" ]; then
  [ -x "$bin_a" ] && [ -f "$bin_a" ] || { echo "compare_outputs.sh: BIN_A $bin_a: not an executable file" >&2; exit 2; }
else
  [ -f "$reuse_a/_generated.txt" ] || { echo "compare_outputs.sh: --reuse-a $reuse_a: not a tree written by compare_outputs (no _generated.txt)" >&2; exit 2; }
fi
[ -x "$bin_b" ] && [ -f "$bin_b" ] || { echo "compare_outputs.sh: BIN_B $bin_b: not an executable file" >&2; exit 2; }

if [ -z "$workdir" ]; then
  workdir="$(mktemp -d /tmp/compare_outputs.XXXXXX)"
fi
mkdir -p "$workdir"
workdir="$(cd "$workdir" && pwd)"
echo "workdir: $workdir"
if [ -n "$reuse_a" ]; then
  dir_a="$(cd "$reuse_a" && pwd)"
  echo "A: reusing $dir_a ($(grep '^binary:' "$dir_a/_generated.txt"))"
else
  dir_a="$workdir/a"
  "$py" "$here/compare_outputs.py" generate "$bin_a" "$dir_a" -j "$jobs"
fi
dir_b="$workdir/b"
"$py" "$here/compare_outputs.py" generate "$bin_b" "$dir_b" -j "$jobs"
"$py" "$here/compare_outputs.py" compare "$dir_a" "$dir_b"
