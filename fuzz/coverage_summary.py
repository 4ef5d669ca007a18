#!/usr/bin/env python3
"""Per-file edge coverage of a libFuzzer run: reads the COVERED_FUNC /
UNCOVERED_FUNC lines of `TARGET -runs=0 -print_coverage=1 CORPUS...` on stdin
and prints, for the project's own sources (under ROOT/src and ROOT/tools),
the instrumented edges the corpus reaches. Usage: coverage_summary.py ROOT

The numbers are libFuzzer's (SanitizerCoverage edges), counted per function
over the out-of-line copies the compiler emitted; an inlined copy counts in its
caller."""
import re
import sys

root = sys.argv[1].rstrip("/") + "/"
line_re = re.compile(r"^(UN)?COVERED_FUNC: hits: \d+ edges: (\d+)/(\d+) .* (\S+):\d+$")
files = {}
for line in sys.stdin:
    m = line_re.match(line.strip())
    if not m:
        continue
    path = m.group(4)
    if not (path.startswith(root + "src/") or path.startswith(root + "tools/")):
        continue
    covered, total = files.get(path[len(root):], (0, 0))
    files[path[len(root):]] = (covered + int(m.group(2)), total + int(m.group(3)))
# Files the target links but never enters (e.g. the QP solver for the
# scenario loader) are left out of the table and the total.
reached = {p: ct for p, ct in files.items() if ct[0] > 0}
all_c = sum(c for c, _ in reached.values())
all_t = sum(t for _, t in reached.values())
for path, (c, t) in sorted(reached.items(), key=lambda kv: -kv[1][1]):
    if t >= 20:  # skip headers with a few inline functions
        print(f"  {path:45s} {c:6d}/{t:<6d} edges {100.0 * c / t:5.1f}%")
if all_t:
    print(f"  {'(reached project sources, total)':45s} {all_c:6d}/{all_t:<6d} edges {100.0 * all_c / all_t:5.1f}%"
          f"  ({len(files) - len(reached)} linked files not entered)")
