#!/usr/bin/env python3
"""Tables of the spinning-obstacle study (docs/spinning.md) from the batch
directories OUT/<scenario>__<candidate> that scripts/spin_study.sh writes.

  python3 scripts/spin_report.py out/spin
"""
import json
import os
import statistics
import sys

CANDIDATES = {
    "A_today": "today (class_k linear, rotation full)",
    "B_clearance": "rotation clearance",
    "C_log": "class_k log",
    "D_quadratic": "class_k quadratic, gamma2 = 1",
    "E_clearance_log": "rotation clearance + class_k log",
}


def pct(x):
    return f"{100 * x:.1f} %"


def ci(b, key):
    lo, hi = b[key + "_ci95"]
    return f"[{100 * lo:.1f}, {100 * hi:.1f}] %"


def main(out):
    dirs = sorted(d for d in os.listdir(out) if "__" in d and os.path.isfile(os.path.join(out, d, "batch.json")))
    order = ["spin_bar_planar", "spin_capsule_planar", "spin_bar_close_planar", "fr3_spin_board",
             "rectangle_fast_world", "rectangle_fast_ego", "rectangle_fast_plain"]
    scenarios = [s for s in order if any(d.startswith(s + "__") for d in dirs)]
    for d in dirs:
        s = d.split("__")[0]
        if s not in scenarios:
            scenarios.append(s)
    for s in scenarios:
        print(f"\n**`{s}`**\n")
        arm = s.startswith("fr3")
        detour = "max joint deviation median / max (rad)" if arm else "detour max \\|dy\\| median / max (m)"
        print(f"| candidate | seeds | collisions (95 % CI) | runs with h_true < 0 (95 % CI) | relaxed ticks | "
              f"min distance p01 / median (m) | {detour} | time to goal median (s) |")
        print("|---|---|---|---|---|---|---|---|")
        for c, label in CANDIDATES.items():
            p = os.path.join(out, f"{s}__{c}")
            if not os.path.isfile(os.path.join(p, "batch.json")):
                continue
            b = json.load(open(os.path.join(p, "batch.json")))
            runs = [json.loads(l) for l in open(os.path.join(p, "runs.jsonl")) if l.strip()]
            dev = [r["max_joint_deviation"] if arm else r["max_abs_y"] for r in runs]
            ttg = [r["time_to_goal"] for r in runs if r.get("time_to_goal") is not None]
            md = b["quantiles"]["min_distance"]
            print(f"| {label} | {b['runs']} | {b['collisions']} {ci(b, 'collision_rate')} | "
                  f"{b['unsafe_runs']} {ci(b, 'unsafe_rate')} | {pct(b['relaxed_tick_fraction_mean'])} | "
                  f"{md['p01']:.3f} / {md['median']:.3f} | {statistics.median(dev):.3f} / {max(dev):.3f} | "
                  f"{statistics.median(ttg):.2f} |" if ttg else
                  f"| {label} | {b['runs']} | {b['collisions']} {ci(b, 'collision_rate')} | "
                  f"{b['unsafe_runs']} {ci(b, 'unsafe_rate')} | {pct(b['relaxed_tick_fraction_mean'])} | "
                  f"{md['p01']:.3f} / {md['median']:.3f} | {statistics.median(dev):.3f} / {max(dev):.3f} | - |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "out/spin"))
