#!/usr/bin/env python3
"""The paper's assumptions, measured: the gamma sweep of the six moving-circles
scenarios and the twelve planar paper scenarios under every
controller.relaxation mode, each over N seeds with `tvcbf batch`.

Usage: /usr/bin/python3 scripts/relaxation_study.py [--tvcbf build/tvcbf] [--seeds 100]
           [--out out/relaxation_study] [--only gamma|modes]
Writes OUT/<study>/<scenario>-<setting>/ (batch.json, runs.jsonl) and prints
the markdown tables of docs/experiments.md ("The paper's infeasible QPs").

A claim "A is safe, B is not" holds when A has no collision in the N seeds
and B's rate (collisions, or unsafe runs: h_true < 0 at some tick) has a
Wilson 95% interval entirely above A's: the contrast is visible in the
rates, not in one lucky seed.
"""
import argparse
import os
import subprocess
import sys

from safety_report import load_batch  # batch.json and runs.jsonl of a batch directory

CIRCLES = ["circles_tvcbf", "circles_static", "circles_noise_aware", "circles_noise_unaware",
           "circles_limits_inflated", "circles_limits_plain"]
PAPER = CIRCLES + ["rectangle_tvcbf", "rectangle_mpc", "rectangle_fast_world", "rectangle_fast_ego",
                   "rectangle_fast_plain", "rectangle_fast_circular"]
GAMMAS = [1, 2, 3, 5, 10]
MODES = ["hard_bounds", "soft_bounds", "soft_bounds_clip"]


def batch(tvcbf, scenario, seeds, out, sets):
    if not os.path.exists(os.path.join(out, "batch.json")):
        cmd = [tvcbf, "batch", os.path.join("scenarios", scenario + ".yaml"), "--seeds", str(seeds), "--out", out,
               "--quiet"]
        for s in sets:
            cmd += ["--set", s]
        subprocess.run(cmd, check=True)
    b, runs = load_batch(out)
    b["max_abs_y_median"] = median([r.get("summary", r).get("max_abs_y", float("nan")) for r in runs])
    b["time_to_goal_median"] = median([r.get("summary", r).get("time_to_goal", -1) for r in runs
                                       if r.get("summary", r).get("goal_reached")])
    return b


def median(xs):
    xs = sorted(x for x in xs if x == x)
    if not xs:
        return float("nan")
    m = len(xs) // 2
    return xs[m] if len(xs) % 2 else 0.5 * (xs[m - 1] + xs[m])


def rate(b, kind):
    n = b["runs"]
    k = b["collisions"] if kind == "collision" else b["unsafe_runs"]
    return k, n, b[kind + "_rate_ci95"]


def fmt_rate(b, kind):
    k, n, ci = rate(b, kind)
    return "%d/%d [%.2f, %.2f]" % (k, n, ci[0], ci[1])


def contrast(safe, unsafe, kind):
    """safe has no collision and unsafe's `kind` rate interval lies above safe's."""
    return safe["collisions"] == 0 and rate(unsafe, kind)[2][0] > rate(safe, kind)[2][1]


def claims(r):
    """The paper's planar claims from batch results r[scenario]; (name, holds, evidence)."""
    out = []
    a, b = r["circles_tvcbf"], r["circles_static"]
    out.append(("moving circles: TVCBF safe, static CBF collides", contrast(a, b, "collision"),
                "collisions %s vs %s" % (fmt_rate(a, "collision"), fmt_rate(b, "collision"))))
    a, b = r["circles_noise_aware"], r["circles_noise_unaware"]
    out.append(("noise: aware keeps h_true >= 0, unaware does not", contrast(a, b, "unsafe"),
                "unsafe %s vs %s; collisions %d vs %d" % (fmt_rate(a, "unsafe"), fmt_rate(b, "unsafe"),
                                                          a["collisions"], b["collisions"])))
    a, b = r["circles_limits_inflated"], r["circles_limits_plain"]
    out.append(("U = [-1, 1]^2: inflated safe, plain not", contrast(a, b, "unsafe"),
                "unsafe %s vs %s; collisions %d vs %d" % (fmt_rate(a, "unsafe"), fmt_rate(b, "unsafe"),
                                                          a["collisions"], b["collisions"])))
    a, m = r["rectangle_tvcbf"], r["rectangle_mpc"]
    ok = a["collisions"] == 0 and a["goal_reached_rate"] == 1.0 and a["max_abs_y_median"] < m["max_abs_y_median"]
    out.append(("rectangle: ours safe, reaches the goal, deviates less than the MPC", ok,
                "collisions %d, goal %.2f, median max|dy| %.3f vs MPC %.3f m" % (
                    a["collisions"], a["goal_reached_rate"], a["max_abs_y_median"], m["max_abs_y_median"])))
    w, e = r["rectangle_fast_world"], r["rectangle_fast_ego"]
    p, c = r["rectangle_fast_plain"], r["rectangle_fast_circular"]
    ok_safe = w["collisions"] == 0 and e["collisions"] == 0
    ok_fail = contrast(w, p, "collision") and contrast(w, c, "collision")
    out.append(("v_o = -8: world and egocentric safe", ok_safe,
                "collisions %s, %s" % (fmt_rate(w, "collision"), fmt_rate(e, "collision"))))
    out.append(("v_o = -8: plain TVCBF and circular CBF collide", ok_fail,
                "collisions %s, %s; min distance min %.3f, %.3f m" % (
                    fmt_rate(p, "collision"), fmt_rate(c, "collision"),
                    p["quantiles"]["min_distance"]["min"], c["quantiles"]["min_distance"]["min"])))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tvcbf", default="build/tvcbf")
    ap.add_argument("--seeds", type=int, default=100)
    ap.add_argument("--out", default="out/relaxation_study")
    ap.add_argument("--only", choices=["gamma", "modes"])
    a = ap.parse_args()
    if a.seeds < 1:
        sys.exit("relaxation_study: --seeds must be >= 1, got %d" % a.seeds)
    if a.only in (None, "gamma"):
        print("### gamma sweep (%d seeds, relaxation hard_bounds)\n" % a.seeds)
        print("| gamma | " + " | ".join(CIRCLES) + " |")
        print("|--:|" + "---|" * len(CIRCLES))
        per_gamma = {}
        for g in GAMMAS:
            r = {s: batch(a.tvcbf, s, a.seeds, os.path.join(a.out, "gamma", "%s-%g" % (s, g)),
                          ["controller.gamma=%g" % g]) for s in CIRCLES}
            per_gamma[g] = r
            cells = ["coll %d, unsafe %d, min h %.3f" % (r[s]["collisions"], r[s]["unsafe_runs"],
                                                          r[s]["quantiles"]["min_h_true"]["min"]) for s in CIRCLES]
            print("| %g | %s |" % (g, " | ".join(cells)))
        print("\n| gamma | static collides | aware safe, unaware not | inflated safe, plain not | all three |")
        print("|--:|:-:|:-:|:-:|:-:|")
        for g in GAMMAS:
            r = per_gamma[g]
            c1 = contrast(r["circles_tvcbf"], r["circles_static"], "collision")
            c2 = contrast(r["circles_noise_aware"], r["circles_noise_unaware"], "unsafe")
            c3 = contrast(r["circles_limits_inflated"], r["circles_limits_plain"], "unsafe")
            yn = lambda x: "yes" if x else "no"  # noqa: E731
            print("| %g | %s | %s | %s | **%s** |" % (g, yn(c1), yn(c2), yn(c3), yn(c1 and c2 and c3)))
        print()
    if a.only in (None, "modes"):
        print("### relaxation modes (%d seeds, the scenario files as they are)\n" % a.seeds)
        res = {m: {s: batch(a.tvcbf, s, a.seeds, os.path.join(a.out, "modes", "%s-%s" % (s, m)),
                            ["controller.relaxation=%s" % m] if s != "rectangle_mpc" else [])
                   for s in PAPER} for m in MODES}
        print("| scenario | " + " | ".join(MODES) + " |")
        print("|---|" + "---|" * len(MODES))
        for s in PAPER:
            cells = []
            for m in MODES:
                b = res[m][s]
                cells.append("coll %d, unsafe %d, min d %.3f, relaxed %.2f" % (
                    b["collisions"], b["unsafe_runs"], b["quantiles"]["min_distance"]["min"],
                    b["relaxed_tick_fraction_mean"]))
            print("| %s | %s |" % (s, " | ".join(cells)))
        print("\n| claim | " + " | ".join(MODES) + " |")
        print("|---|" + ":-:|" * len(MODES))
        table = {m: claims(res[m]) for m in MODES}
        for i, (name, _, _) in enumerate(table[MODES[0]]):
            cells = ["%s (%s)" % ("**yes**" if table[m][i][1] else "no", table[m][i][2]) for m in MODES]
            print("| %s | %s |" % (name, " | ".join(cells)))


if __name__ == "__main__":
    main()
