#!/usr/bin/env python3
"""The pinch study of controller.escape (docs/safety.md, "Pinches: escape"):
2-4 obstacles (spheres and boxes, some spinning) aimed at the planar robot
(holding its position, u_ref = 0) from directions spread around it (evenly,
each jittered by up to a quarter of the spacing, a random rotation) at
2-4 m/s, arriving together after 1.5-2.5 s, with
U = [-2, 2]^2, [-4, 4]^2 or R^2. Each case is run with controller.escape
none and horizon, and checked for escapability: some constant command within
U (24 directions x 2 speeds: half and all of the bound, 4 and 8 m/s for R^2),
held for the whole run with no filter (controller.type none, the true motion,
the run's 1 ms collision check), avoids every collision.

Usage: /usr/bin/python3 scripts/pinch_study.py [--cases 1000] [--build build] [--out out/pinch_study]
           [--jobs 2] [--set PATH=VALUE ...]
Writes OUT/cases/<case>.yaml, OUT/results.jsonl (one line per case and bound)
and prints the markdown table of docs/safety.md. Deterministic: case i is
drawn from numpy's default_rng(i).
"""
import argparse
import json
import math
import multiprocessing
import os
import sys

import numpy as np

BOUNDS = [2.0, 4.0, math.inf]
UNBOUNDED_SPEED = 8.0  # the escape's and the escapability check's largest speed for U = R^2


def case_yaml(i):
    rng = np.random.default_rng(i)
    k = int(rng.integers(2, 5))
    arrive = float(rng.uniform(1.5, 2.5))
    lines = [
        "# Pinch case %d (scripts/pinch_study.py): %d obstacles converging on the robot, arriving at t = %.3f s"
        % (i, k, arrive),
        "name: pinch_%04d" % i,
        'description: "Pinch: %d obstacles converging on the robot"' % k,
        "dt: 0.01", "plant_substeps: 10", "duration: %.3f" % (arrive + 1.5), "seed: 1",
        "robot:", "  start: [0.0, 0.0, 0.0]", "  u_min: [-2.0, -2.0]", "  u_max: [2.0, 2.0]",
        "  primitives:", "    - {type: sphere, radius: 0.5}",
        "reference:", "  type: constant", "  u: [0.0, 0.0]",
        "estimator:", "  type: truth",
        "controller:", "  type: tvcbf", "  gamma: 1.0", "  beta: 1.03", "  k: 0.0", "  b: 1.0",
        "obstacles:",
    ]
    a0 = float(rng.uniform(0, 2 * math.pi))
    for j in range(k):
        a = a0 + 2 * math.pi * (j + float(rng.uniform(-0.25, 0.25))) / k  # spread around the robot, jittered
        speed = float(rng.uniform(2.0, 4.0))
        d = np.array([math.cos(a), math.sin(a)])
        p = d * speed * arrive  # aimed at the robot, which holds its position at the origin
        v = -d * speed
        lines.append("  - name: o%d" % j)
        if rng.uniform() < 0.7:
            lines.append("    primitives: [{type: sphere, radius: %.3f}]" % rng.uniform(0.5, 1.0))
            spin = 0.0
        else:
            lines.append("    primitives: [{type: box, size: [%.3f, %.3f, 1.0]}]" % (rng.uniform(0.8, 2.0), rng.uniform(0.3, 0.6)))
            spin = float(rng.uniform(-1.5, 1.5))
        lines += ["    motion:", "      type: constant_velocity",
                  "      position: [%.4f, %.4f, 0.0]" % (p[0], p[1]),
                  "      velocity: [%.4f, %.4f, 0.0]" % (v[0], v[1])]
        if spin:
            lines.append("      angular_velocity: [0.0, 0.0, %.3f]" % spin)
    return "\n".join(lines) + "\n"


def bound_sets(b):
    if math.isinf(b):
        return ["robot.u_min=[-.inf, -.inf]", "robot.u_max=[.inf, .inf]", "controller.escape_speed=%g" % UNBOUNDED_SPEED]
    return ["robot.u_min=[%g, %g]" % (-b, -b), "robot.u_max=[%g, %g]" % (b, b)]


def run(tvcbf, f, sets):
    r = tvcbf.run_scenario(tvcbf.load_scenario(f, sets))
    return r.summary


def escapable(tvcbf, f, b):
    top = UNBOUNDED_SPEED if math.isinf(b) else b
    base = bound_sets(b)[:2] + ["controller.type=none"]
    for speed in (top, top / 2):
        for k in range(24):
            a = 2 * math.pi * k / 24
            u = (speed * math.cos(a), speed * math.sin(a))
            if not math.isinf(b):  # within U = [-b, b]^2: the direction's ray, clipped to the box
                s = min(b / max(abs(u[0]), abs(u[1])) * speed, speed) / speed
                u = (u[0] * min(1, s), u[1] * min(1, s))
            sm = run(tvcbf, f, base + ["reference.u=[%.6f, %.6f]" % u])
            if not sm["collided"]:
                return True
    return False


def one_case(args):
    i, build, out, extra = args
    sys.path.insert(0, os.path.join(build, "python"))
    import tvcbf  # noqa: E402 (the built module)
    f = os.path.join(out, "cases", "pinch_%04d.yaml" % i)
    rows = []
    for b in BOUNDS:
        row = {"case": i, "bound": "inf" if math.isinf(b) else b}
        for mode in ("none", "horizon"):
            sm = run(tvcbf, f, bound_sets(b) + ["controller.escape=" + mode] + extra)
            row[mode] = {"collided": sm["collided"], "min_distance": sm["min_distance"],
                         "min_h_true": sm["min_h_true"], "relaxed": sm["status_counts"].get("relaxed", 0),
                         "escaped": sm["escaped_ticks"], "step_median_us": sm["step_time_us"]["median"],
                         "step_max_us": sm["step_time_us"]["max"]}
        row["escapable"] = escapable(tvcbf, f, b)
        rows.append(row)
    return rows


def wilson(k, n, z=1.96):
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, c - h), min(1.0, c + h))


def pct(k, n):
    lo, hi = wilson(k, n)
    return "%d / %d (%.1f %% [%.1f, %.1f])" % (k, n, 100 * k / max(n, 1), 100 * lo, 100 * hi)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", type=int, default=1000)
    ap.add_argument("--build", default="build")
    ap.add_argument("--out", default="out/pinch_study")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--set", action="append", default=[], help="extra override for both modes, e.g. controller.escape_trust=0")
    a = ap.parse_args()
    os.makedirs(os.path.join(a.out, "cases"), exist_ok=True)
    for i in range(a.cases):
        with open(os.path.join(a.out, "cases", "pinch_%04d.yaml" % i), "w") as fh:
            fh.write(case_yaml(i))
    rows = []
    with multiprocessing.Pool(a.jobs) as pool:
        for part in pool.imap(one_case, [(i, os.path.abspath(a.build), a.out, a.set) for i in range(a.cases)], chunksize=4):
            rows += part
    with open(os.path.join(a.out, "results.jsonl"), "w") as fh:
        for r in rows:
            fh.write(json.dumps(r) + "\n")
    print("| U | escapable | collisions, none | collisions, horizon | escapable and collided: none -> horizon | "
          "reduction | relaxed ticks with an escape | step max, none / horizon (us, median over cases) |")
    print("|---|---|---|---|---|---|---|---|")
    for b in ["2.0", "4.0", "inf"]:
        rs = [r for r in rows if str(r["bound"]) == b]
        n = len(rs)
        esc = sum(r["escapable"] for r in rs)
        cn = sum(r["none"]["collided"] for r in rs)
        ch = sum(r["horizon"]["collided"] for r in rs)
        en = sum(r["none"]["collided"] and r["escapable"] for r in rs)
        eh = sum(r["horizon"]["collided"] and r["escapable"] for r in rs)
        relaxed = sum(r["horizon"]["relaxed"] for r in rs)
        escaped = sum(r["horizon"]["escaped"] for r in rs)
        med = lambda xs: float(np.median(xs)) if xs else float("nan")
        label = "R^2" if b == "inf" else "[-%s, %s]^2" % (b[:-2], b[:-2])
        print("| %s | %s | %s | %s | %d -> %d | %s | %d of %d | %.0f / %.0f |" % (
            label, pct(esc, n), pct(cn, n), pct(ch, n), en, eh,
            "%.1f %%" % (100 * (en - eh) / en) if en else "-", escaped, relaxed,
            med([r["none"]["step_max_us"] for r in rs]), med([r["horizon"]["step_max_us"] for r in rs])))
    new = sum(r["horizon"]["collided"] and not r["none"]["collided"] for r in rows)
    print("\nCases where horizon collides and none does not: %d of %d" % (new, len(rows)))


if __name__ == "__main__":
    main()
