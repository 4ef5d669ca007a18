#!/usr/bin/env python3
"""walls_and_spinner: a scenario file with two static walls (motion type
static) and a spinning capsule (scenarios/walls_spinning_planar.yaml), run
through the simulation harness as `tvcbf run` does (without writing files):
the outcome, and per obstacle (by its name) the smallest FCL distance to
the robot over the run, from the log's dist_r<i>_o<j>_p<l> columns.

The C++ twin is examples/cpp/walls_and_spinner.cc (same output).
Run: PYTHONPATH=build/python /usr/bin/python3 examples/python/walls_and_spinner.py [SCENARIO]
"""

import os
import sys

import tvcbf

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "scenarios", "walls_spinning_planar.yaml")
    s = tvcbf.load_scenario(path)
    r = tvcbf.run_scenario(s)
    m = r.summary
    print("%s: %s, min distance %.4f m, min h_true %.4f, goal %s at %.2f s, %d ticks"
          % (s.name, "COLLIDED" if m["collided"] else "safe", m["min_distance"], m["min_h_true"],
             "reached" if m["goal_reached"] else "not reached",
             m["time_to_goal"] if m["time_to_goal"] is not None else -1, m["ticks"]))
    for j, (name, fixed) in enumerate(zip(s.obstacle_names, s.obstacle_static)):
        cols = [c for c in r.columns if c.startswith("dist_r") and ("_o%d_" % j) in c]
        d = min(float(r[c].min()) for c in cols)
        print("  %-10s (%s) closest %.4f m" % (name, "static" if fixed else "moving", d))
    return 1 if m["collided"] else 0


if __name__ == "__main__":
    sys.exit(main())
