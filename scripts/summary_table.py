#!/usr/bin/python3
"""Tabulates the summary.json of `tvcbf run` output directories as one Markdown table.

Usage:

  scripts/summary_table.py --out out/summary.md DIR [DIR ...]

One row per DIR (in the order given). The table is also printed to stdout.
Exits non-zero, naming the file, if a DIR/summary.json is missing or malformed.
Standard library only.
"""

import argparse
import datetime
import json
import math
import os
import shlex
import sys

REQUIRED = ("scenario", "controller", "seed", "collided", "min_distance", "min_h_true", "goal_reached",
            "max_abs_y", "step_time_us", "qp_status_counts")

HEADER = ("scenario", "controller", "seed", "collided", "min_distance [m]", "min_h_true", "goal_reached",
          "max_abs_y [m]", "step median [us]", "step p99 [us]", "step max [us]", "QP status counts",
          "filter status counts")
ALIGN = ("---", "---", "--:", ":-:", "--:", "--:", ":-:", "--:", "--:", "--:", "--:", "---", "---")


class InputError(Exception):
    pass


def load_summary(d):
    path = os.path.join(d, "summary.json")
    if not os.path.isfile(path):
        raise InputError("%s: file not found" % path)
    try:
        with open(path) as f:
            s = json.load(f)
    except (OSError, ValueError) as e:
        raise InputError("%s: cannot parse JSON: %s" % (path, e))
    if not isinstance(s, dict):
        raise InputError("%s: expected a JSON object" % path)
    missing = [k for k in REQUIRED if k not in s]
    if missing:
        raise InputError("%s: missing key(s) %s" % (path, ", ".join(missing)))
    if not isinstance(s["step_time_us"], dict) or not isinstance(s["qp_status_counts"], dict):
        raise InputError("%s: step_time_us and qp_status_counts must be objects" % path)
    return s


def num(v, digits):
    if v is None:
        return "-"
    try:
        v = float(v)
    except (TypeError, ValueError):
        return str(v)
    return "%.*f" % (digits, v) if math.isfinite(v) else str(v)


def yes_no(v):
    return "yes" if v else "no"


def cell(s):
    return str(s).replace("|", "\\|").replace("\n", " ")


def counts(c):
    items = sorted(c.items(), key=lambda kv: (-kv[1] if isinstance(kv[1], (int, float)) else 0, kv[0]))
    return ", ".join("%s: %s" % (k, v) for k, v in items) or "-"


def row(s):
    st = s["step_time_us"]
    return [s["scenario"], s["controller"], s["seed"], yes_no(s["collided"]), num(s["min_distance"], 3),
            num(s["min_h_true"], 3), yes_no(s["goal_reached"]), num(s["max_abs_y"], 3),
            num(st.get("median"), 1), num(st.get("p99"), 1), num(st.get("max"), 1), counts(s["qp_status_counts"]),
            counts(s["status_counts"]) if isinstance(s.get("status_counts"), dict) else "-"]


def table(summaries):
    lines = ["| " + " | ".join(HEADER) + " |", "|" + "|".join(ALIGN) + "|"]
    lines += ["| " + " | ".join(cell(c) for c in row(s)) + " |" for s in summaries]
    return "\n".join(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True, help="Markdown file to write (directories are created)")
    p.add_argument("dirs", nargs="+", metavar="DIR", help="run directories written by `tvcbf run`")
    args = p.parse_args()
    try:
        summaries = [load_summary(d) for d in args.dirs]
    except InputError as e:
        print("summary_table.py: error: %s" % e, file=sys.stderr)
        return 1
    tab = table(summaries)
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    command = shlex.join(["scripts/summary_table.py"] + sys.argv[1:])
    text = ("# Run summary\n\n"
            "Produced by `%s` on %s from the summary.json of each run directory "
            "(written by `tvcbf run FILE --out DIR`). Distances are FCL distances in m; min_h_true is the "
            "barrier at the true obstacle pose without inflation; step times are the controller's "
            "per-tick wall time.\n\n%s\n" % (command, now, tab))
    out_dir = os.path.dirname(args.out)
    if out_dir:
        os.makedirs(out_dir, exist_ok=True)
    with open(args.out, "w") as f:
        f.write(text)
    print(tab)
    return 0


if __name__ == "__main__":
    sys.exit(main())
