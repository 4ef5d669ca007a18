#!/usr/bin/env python3
"""controller.escape on the paper's TVCBF scenarios and the safety study's
(docs/safety.md, "Pinches: escape"): every scenario with escape none and
horizon over the same N seeds (`tvcbf batch`), per-seed collisions compared
(a collision with horizon at a seed where none is safe is a new collision),
with the relaxed and escaped ticks and the step time.

Usage: /usr/bin/python3 scripts/escape_effect.py [--tvcbf build/tvcbf] [--seeds 1000] [--threads 2]
           [--out out/escape_effect]
Scenarios with an unbounded input set get controller.escape_speed=8 (m/s:
twice the fastest obstacle of the paper's scenes) with horizon, which needs it.
"""
import argparse
import json
import os
import subprocess

PLANAR = ["circles_tvcbf", "circles_static", "circles_noise_aware", "circles_noise_unaware",
          "circles_limits_inflated", "circles_limits_plain", "rectangle_tvcbf", "rectangle_fast_world",
          "rectangle_fast_ego", "rectangle_fast_plain"]  # the TVCBF ones (rectangle_mpc, rectangle_fast_circular: no escape)
ARM = ["fr3_board_top", "fr3_board_top_plain", "fr3_board_behind", "fr3_board_behind_plain", "fr3_two_boxes",
       "fr3_two_boxes_plain"]
UNBOUNDED = {"circles_tvcbf", "circles_static", "circles_noise_aware", "circles_noise_unaware"}


def batch(tool, scenario, seeds, threads, out, sets):
    if not os.path.exists(os.path.join(out, "batch.json")):
        cmd = [tool, "batch", os.path.join("scenarios", scenario + ".yaml"), "--seeds", str(seeds), "--threads",
               str(threads), "--out", out, "--quiet"]
        for s in sets:
            cmd += ["--set", s]
        subprocess.run(cmd, check=True)
    runs = [json.loads(line) for line in open(os.path.join(out, "runs.jsonl"))]
    return {r["seed"]: r for r in runs}


def median(xs):
    xs = sorted(xs)
    if not xs:
        return float("nan")
    m = len(xs) // 2
    return xs[m] if len(xs) % 2 else 0.5 * (xs[m - 1] + xs[m])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--tvcbf", default="build/tvcbf")
    ap.add_argument("--seeds", type=int, default=1000)
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--out", default="out/escape_effect")
    a = ap.parse_args()
    print("| scenario | controller | collisions, none -> horizon | new collisions | min distance (min over seeds), "
          "none / horizon | relaxed ticks | escaped ticks | step median / p99 (us, median over seeds), none / horizon |")
    print("|---|---|---|---|---|---|---|---|")
    for s in PLANAR + ARM:
        res = {}
        for mode in ("none", "horizon"):
            sets = ["controller.escape=" + mode]
            if mode == "horizon" and s in UNBOUNDED:
                sets.append("controller.escape_speed=8")
            res[mode] = batch(a.tvcbf, s, a.seeds, a.threads, os.path.join(a.out, s + "-" + mode), sets)
        n, h = res["none"], res["horizon"]
        seeds = sorted(n)
        cn = sum(n[k]["collided"] for k in seeds)
        ch = sum(h[k]["collided"] for k in seeds)
        new = sum(h[k]["collided"] and not n[k]["collided"] for k in seeds)
        relaxed = sum(h[k]["status_counts"].get("relaxed", 0) for k in seeds)
        ticks = sum(h[k]["ticks"] for k in seeds)
        escaped = sum(h[k]["escaped_ticks"] for k in seeds)
        st = lambda r, q: median([r[k]["step_time_us"][q] for k in seeds])
        print("| %s | %s | %d -> %d | %d | %.3f / %.3f | %.1f %% | %d | %.1f / %.0f, %.1f / %.0f |" % (
            s, n[seeds[0]]["controller"], cn, ch, new, min(n[k]["min_distance"] for k in seeds),
            min(h[k]["min_distance"] for k in seeds), 100.0 * relaxed / ticks, escaped,
            st(n, "median"), st(n, "p99"), st(h, "median"), st(h, "p99")))


if __name__ == "__main__":
    main()
