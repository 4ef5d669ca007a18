#!/usr/bin/python3
"""Tabulates the summary.json of `tvcbf run` output directories as one Markdown table.

Usage:

  scripts/summary_table.py --out out/summary.md DIR [DIR ...]

One row per DIR (in the order given). The table is also printed to stdout. Besides DIR/summary.json,
DIR/scenario.yaml and DIR/geometry.json (also written by `tvcbf run`) are read if present:

- plant: the top-level `plant:` of DIR/scenario.yaml, quotes stripped; "kinematic" if the key or the
  file is missing (planar scenarios have no plant key).
- max_abs_y [m]: empty for arm runs (geometry.json robot.type "arm"; without geometry.json or its
  robot.type, a summary.json with `max_joint_deviation`, which only arm summaries carry).
- goal_reached: empty for runs without a goal (geometry.json `goal` null: arm runs and constant-reference
  planar runs); yes/no otherwise, also when geometry.json or its `goal` is missing.

Exits non-zero, naming the file, if a DIR/summary.json is missing or malformed, or a DIR/scenario.yaml
or DIR/geometry.json is malformed.
Standard library only.
"""

import argparse
import datetime
import json
import math
import os
import re
import shlex
import sys

REQUIRED = ("scenario", "controller", "seed", "collided", "min_distance", "min_h_true", "goal_reached",
            "max_abs_y", "step_time_us", "qp_status_counts")

HEADER = ("scenario", "controller", "plant", "seed", "collided", "min_distance [m]", "min_h_true", "goal_reached",
          "max_abs_y [m]", "step median [us]", "step p99 [us]", "step max [us]", "QP status counts",
          "filter status counts")
ALIGN = ("---", "---", "---", "--:", ":-:", "--:", "--:", ":-:", "--:", "--:", "--:", "--:", "---", "---")


class InputError(Exception):
    pass


def load_json_object(path):
    """The JSON object in `path`; InputError naming the file otherwise."""
    try:
        with open(path) as f:
            obj = json.load(f)
    except (OSError, ValueError) as e:
        raise InputError("%s: cannot parse JSON: %s" % (path, e))
    if not isinstance(obj, dict):
        raise InputError("%s: expected a JSON object" % path)
    return obj


def load_summary(d):
    path = os.path.join(d, "summary.json")
    if not os.path.isfile(path):
        raise InputError("%s: file not found" % path)
    s = load_json_object(path)
    missing = [k for k in REQUIRED if k not in s]
    if missing:
        raise InputError("%s: missing key(s) %s" % (path, ", ".join(missing)))
    if not isinstance(s["step_time_us"], dict) or not isinstance(s["qp_status_counts"], dict):
        raise InputError("%s: step_time_us and qp_status_counts must be objects" % path)
    return s


PLANT_LINE = re.compile(r"plant[ \t]*:(.*)$")


def load_plant(d):
    """The top-level `plant:` of DIR/scenario.yaml, unquoted; "kinematic" if the key or the file is missing."""
    path = os.path.join(d, "scenario.yaml")
    if not os.path.exists(path):
        return "kinematic"
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise InputError("%s: cannot read: %s" % (path, e))
    values = []
    for n, line in enumerate(lines, 1):
        m = PLANT_LINE.match(line)  # top level only: no indentation; not plant_substeps
        if m:
            values.append((n, m.group(1)))
    if not values:
        return "kinematic"
    if len(values) > 1:
        raise InputError("%s: top-level key plant given %d times (lines %s)"
                         % (path, len(values), ", ".join(str(n) for n, _ in values)))
    n, raw = values[0]
    v = raw.strip()
    bad = InputError("%s:%d: plant must be a string (kinematic or mujoco), got %r" % (path, n, v))
    if v.startswith('"'):
        m = re.fullmatch(r'("(?:[^"\\]|\\.)*")\s*(#.*)?', v)
        try:
            v = json.loads(m.group(1)) if m else None  # the escapes a plant name can hold are JSON's
        except ValueError:
            v = None
        if not isinstance(v, str):
            raise bad
    elif v.startswith("'"):
        m = re.fullmatch(r"'((?:[^']|'')*)'\s*(#.*)?", v)
        if not m:
            raise bad
        v = m.group(1).replace("''", "'")
    else:
        v = re.sub(r"\s+#.*$", "", v).strip()
        if v in ("", "~", "null", "Null", "NULL") or v[0] in "[{&*!|>#%@`":
            raise bad
    if not v.strip():
        raise bad
    return v


def load_geometry(d):
    """DIR/geometry.json as a dict, or None if the file is missing."""
    path = os.path.join(d, "geometry.json")
    if not os.path.exists(path):
        return None
    g = load_json_object(path)
    robot = g.get("robot")
    if robot is not None and not isinstance(robot, dict):
        raise InputError("%s: robot must be an object" % path)
    if isinstance(robot, dict) and "type" in robot and not isinstance(robot["type"], str):
        raise InputError("%s: robot.type must be a string" % path)
    if g.get("goal") is not None and not isinstance(g["goal"], list):
        raise InputError("%s: goal must be an array or null" % path)
    return g


def load_run(d):
    """DIR's summary and the row's context: {"summary", "plant", "is_arm", "has_goal" (None: not known)}."""
    s = load_summary(d)
    plant = load_plant(d)
    g = load_geometry(d)
    robot = g.get("robot") if g is not None else None
    if isinstance(robot, dict) and "type" in robot:
        is_arm = robot["type"] == "arm"
    else:
        is_arm = "max_joint_deviation" in s  # only arm summaries carry it
    has_goal = g["goal"] is not None if g is not None and "goal" in g else None
    return {"summary": s, "plant": plant, "is_arm": is_arm, "has_goal": has_goal}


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


def row(r):
    s, st = r["summary"], r["summary"]["step_time_us"]
    return [s["scenario"], s["controller"], r["plant"], s["seed"], yes_no(s["collided"]), num(s["min_distance"], 3),
            num(s["min_h_true"], 3), "" if r["has_goal"] is False else yes_no(s["goal_reached"]),
            "" if r["is_arm"] else num(s["max_abs_y"], 3),
            num(st.get("median"), 1), num(st.get("p99"), 1), num(st.get("max"), 1), counts(s["qp_status_counts"]),
            counts(s["status_counts"]) if isinstance(s.get("status_counts"), dict) else "-"]


def table(runs):
    lines = ["| " + " | ".join(HEADER) + " |", "|" + "|".join(ALIGN) + "|"]
    lines += ["| " + " | ".join(cell(c) for c in row(r)) + " |" for r in runs]
    return "\n".join(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True, help="Markdown file to write (directories are created)")
    p.add_argument("dirs", nargs="+", metavar="DIR", help="run directories written by `tvcbf run`")
    args = p.parse_args()
    try:
        runs = [load_run(d) for d in args.dirs]
    except InputError as e:
        print("summary_table.py: error: %s" % e, file=sys.stderr)
        return 1
    tab = table(runs)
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
