"""The table of docs/safety.md, "Orientation uncertainty": reads the batches of
scripts/pose_study.sh (out/pose_study/<scenario>_<mode>/batch.json, runs.jsonl)
and, if given, the batch wall times it logged ("<scenario> <mode> wall <s> s").
Usage: scripts/pose_study_table.py [OUT_DIR] [WALL_LOG]"""
import json, sys
root = sys.argv[1] if len(sys.argv) > 1 else "out/pose_study"
wall_log = sys.argv[2] if len(sys.argv) > 2 else None
rows = [("planar_rotating_bar", "planar robot, 4 m bar rotating at -0.4 rad/s, 5 deg orientation noise"),
        ("fr3_board_top_rotnoise", "FR3, board from above, 5 deg orientation noise")]
print("| scenario | danger | seeds | collisions | collision rate (95 % CI) | runs with h_true < 0 (95 % CI) | min h_true p01 / median | min distance p01 / median (m) | cost: median time to goal (s) / max joint deviation (rad) | relaxed ticks | step time median / p99 (us, medians over runs) | batch wall time |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
wall = {}
for line in (open(wall_log) if wall_log else []):
    p = line.split()
    if len(p) >= 4 and p[2] == 'wall': wall[(p[0], p[1])] = p[3]
for sc, desc in rows:
    for d in ["ref_norotnoise", "paper", "pose", "pose_exact"]:
        try:
            b = json.load(open(f"{root}/{sc}_{d}/batch.json"))
        except FileNotFoundError:
            continue
        q = b["quantiles"]
        import statistics
        runs = [json.loads(l) for l in open(f"{root}/{sc}_{d}/runs.jsonl")]
        if sc.startswith("fr3"):
            cost = "%.3f rad" % statistics.median(r["max_joint_deviation"] for r in runs)
        else:
            cost = "%.2f s (goal %d/%d)" % (statistics.median(r["time_to_goal"] for r in runs if r["goal_reached"]), sum(r["goal_reached"] for r in runs), len(runs))
        c = b["collision_rate_ci95"]; u = b["unsafe_rate_ci95"]
        label = "`paper`, no orientation noise (reference)" if d == "ref_norotnoise" else f"`{d}`"
        print(f"| {desc} (`{sc}`) | {label} | {b['runs']} | {b['collisions']} | {100*b['collision_rate']:.1f} % [{100*c[0]:.1f}, {100*c[1]:.1f}] % | "
              f"{b['unsafe_runs']} ({100*b['unsafe_rate']:.1f} %) [{100*u[0]:.1f}, {100*u[1]:.1f}] % | "
              f"{q['min_h_true']['p01']:.3f} / {q['min_h_true']['median']:.3f} | {q['min_distance']['p01']:.3f} / {q['min_distance']['median']:.3f} | "
              f"{cost} | {100*b['relaxed_tick_fraction_mean']:.2f} % | {q['step_time_us_median']['median']:.1f} / {q['step_time_us_p99']['median']:.1f} | {wall.get((sc, 'ref' if d == 'ref_norotnoise' else d), '?')} s |")
