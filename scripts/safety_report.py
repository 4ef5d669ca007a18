#!/usr/bin/python3
"""Tables and figures of the Monte Carlo safety study (docs/safety.md).

Usage:

  scripts/safety_report.py DIR [--docs docs/safety.md] [--figures docs/figures]

DIR is the output of scripts/safety_study.sh: one `tvcbf sweep` directory
per sweep (sweep.json, points.jsonl with each grid point's statistics,
runs.jsonl with every run). Each table row is one grid point of one sweep.
The tables replace the text between the `<!-- safety-report:begin -->` and
`<!-- safety-report:end -->` markers of the docs file (printed to stdout when
the file has no markers); the figures are written as
FIGURES/safety_rates.png, safety_k_sweep.png and safety_b_sweep.png.
Every number is read from the sweep files; nothing is typed in.
"""

import argparse
import json
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BEGIN, END = "<!-- safety-report:begin -->", "<!-- safety-report:end -->"

# (id, what it is, ours?, sweep, grid point) in the order of the rates table.
# The id is the scenario file the point equals (its settings as --set); the
# rows after the paper's are the other points of the ablation sweeps.
RATE_ROWS = [
    ("circles_noise_aware", "moving circles, 0.5 m noise: noise-aware TVCBF (k = 1)", True,
     "circles", {"sensor.noise_std": "0.5", "controller.k": "1"}),
    ("circles_noise_unaware", "  ablation: noise-unaware (k = 0)", False,
     "circles", {"sensor.noise_std": "0.5", "controller.k": "0"}),
    ("rectangle_tvcbf", "rectangle, 0.05 m noise: TVCBF (k = 1, b = 1)", True,
     "rectangle", {"controller.k": "1", "controller.b": "1"}),
    ("rectangle_tvcbf", "  ablation: no inflation (k = 1, b = 0)", False,
     "rectangle", {"controller.k": "1", "controller.b": "0"}),
    ("rectangle_tvcbf", "  ablation: noise-unaware (k = 0, b = 1)", False,
     "rectangle", {"controller.k": "0", "controller.b": "1"}),
    ("rectangle_tvcbf", "  ablation: plain (k = 0, b = 0)", False,
     "rectangle", {"controller.k": "0", "controller.b": "0"}),
    ("rectangle_mpc", "  baseline: MPC (White et al.)", False, "rectangle_mpc", {"sensor.noise_std": "0.05"}),
    ("rectangle_fast_world", "rectangle at -8 m/s, world-frame sensor: TVCBF (k = 1, b = 4)", True,
     "rectangle_fast", {"sensor.frame": "world", "controller.k": "1", "controller.b": "4"}),
    ("rectangle_fast_ego", "rectangle at -8 m/s, egocentric sensor: TVCBF (k = 1, b = 4)", True,
     "rectangle_fast", {"sensor.frame": "robot", "controller.k": "1", "controller.b": "4"}),
    ("rectangle_fast_plain", "  ablation: plain TVCBF (k = 0, b = 0)", False,
     "rectangle_fast", {"sensor.frame": "world", "controller.k": "0", "controller.b": "0"}),
    ("rectangle_fast_world", "  ablation: no inflation (k = 1, b = 0)", False,
     "rectangle_fast", {"sensor.frame": "world", "controller.k": "1", "controller.b": "0"}),
    ("rectangle_fast_world", "  ablation: noise-unaware (k = 0, b = 4)", False,
     "rectangle_fast", {"sensor.frame": "world", "controller.k": "0", "controller.b": "4"}),
    ("rectangle_fast_ego", "  ablation: egocentric, plain (k = 0, b = 0)", False,
     "rectangle_fast", {"sensor.frame": "robot", "controller.k": "0", "controller.b": "0"}),
    ("rectangle_fast_circular", "  baseline: circular CBF", False,
     "rectangle_fast_circular", {"sensor.frame": "world"}),
    ("rectangle_fast_circular", "  baseline: circular CBF, egocentric sensor", False,
     "rectangle_fast_circular", {"sensor.frame": "robot"}),
]
for task, what, kb in [("board_top", "board from above", "k = 3, b = 2.5"),
                       ("board_behind", "board from behind", "k = 3, b = 2.5"),
                       ("two_boxes", "two boxes", "k = 3, b = 1")]:
    RATE_ROWS.append((f"fr3_{task}", f"FR3, {what}: TVCBF ({kb})", True, f"fr3_{task}", {}))
    RATE_ROWS.append((f"fr3_{task}_plain", "  ablation: plain (k = 0, b = 0)", False, f"fr3_{task}_plain", {}))
K_VALUES = ["0", "0.5", "1", "1.5", "2", "2.5", "3"]
NOISE = ["0.5", "1.0", "3.0"]
B_VALUES = ["0", "1", "2", "3", "4", "6"]
RHOS = ["1e6", "1"]


def load_batch(d):
    """(batch.json, runs.jsonl records) of a `tvcbf batch` directory (scripts/relaxation_study.py)."""
    with open(os.path.join(d, "batch.json")) as f:
        b = json.load(f)
    with open(os.path.join(d, "runs.jsonl")) as f:
        runs = [json.loads(line) for line in f if line.strip()]
    return b, runs


_SWEEPS = {}


def load_sweep(d):
    """(sweep.json, points.jsonl lines, runs.jsonl records) of a sweep directory, cached."""
    if d not in _SWEEPS:
        with open(os.path.join(d, "sweep.json")) as f:
            definition = json.load(f)
        with open(os.path.join(d, "points.jsonl")) as f:
            points = [json.loads(line) for line in f if line.strip()]
        with open(os.path.join(d, "runs.jsonl")) as f:
            runs = [json.loads(line) for line in f if line.strip()]
        _SWEEPS[d] = definition, points, runs
    return _SWEEPS[d]


def load(root, sweep, point):
    """(statistics, runs, sweep.json) of the grid point of ROOT/SWEEP whose values include POINT,
    or None when the sweep is not there. A point with failed runs is an error: a rate over the
    runs that finished would hide them."""
    d = os.path.join(root, sweep)
    if not os.path.exists(os.path.join(d, "points.jsonl")):
        return None
    definition, points, runs = load_sweep(d)
    match = [p for p in points if all(p["grid"].get(k) == v for k, v in point.items())]
    if len(match) != 1:
        raise SystemExit(f"safety_report.py: {d}: {len(match)} grid points match {point}, expected 1")
    p = match[0]
    if p["failed"]:
        raise SystemExit(f"safety_report.py: {d}: point {p['grid']} has {p['failed']} failed runs (runs.jsonl)")
    return p["statistics"], [r for r in runs if r["point"] == p["point"]], definition, p["grid"]


def rate_percent(batches, key):
    """A rate of each batch and its 95 % interval, in percent, as matplotlib errorbar values and yerr."""
    val = [100 * b[key] for b in batches]
    lo = [100 * (b[key] - b[key + "_ci95"][0]) for b in batches]
    hi = [100 * (b[key + "_ci95"][1] - b[key]) for b in batches]
    return val, [lo, hi]


def prob_k(k, dof):
    """P(chi-square with dof degrees of freedom <= k^2): Prob_k of the paper."""
    x = k * k / 2
    if dof == 2:
        return 1 - math.exp(-x)
    if dof == 3:
        return math.erf(k / math.sqrt(2)) - math.sqrt(2 / math.pi) * k * math.exp(-x)
    raise ValueError(dof)


def pct(x, digits=1):
    return "-" if x is None else f"{100 * x:.{digits}f} %"


def ci(pair, digits=1):
    return f"[{100 * pair[0]:.{digits}f}, {100 * pair[1]:.{digits}f}] %"


def mean(xs):
    xs = [x for x in xs if x is not None]
    return sum(xs) / len(xs) if xs else None


def scenario_k_and_dof(definition, grid):
    """The controller's k (the grid's, else the scenario file's) and the position dimension
    (2 planar, 3 arm) of a sweep point."""
    k, dof, section = 0.0, 2, None
    path = definition["file"]
    if not os.path.isabs(path):
        path = os.path.join(ROOT, path)
    with open(path) as f:
        for line in f:
            if line and not line[0].isspace():
                section = line.split(":")[0]
            stripped = line.split("#")[0].strip()
            if section == "controller" and stripped.startswith("k:"):
                k = float(stripped.split(":", 1)[1])
            if section == "robot" and stripped.replace('"', "") == "type: arm":
                dof = 3
    for override in definition.get("set", []):  # --set comes after the file, the grid after --set
        if override.startswith("controller.k="):
            k = float(override.split("=", 1)[1])
    if "controller.k" in grid:
        k = float(grid["controller.k"])
    return k, dof


def point_text(sweep, grid):
    return f"sweep `{sweep}`" + (": " + ", ".join(f"{k}={v}" for k, v in grid.items()) if grid else "")


def rates_table(root, plant, title):
    lines = [f"**{title}**", "",
             "| scenario | seeds | collisions | collision rate (95 % CI) | runs with h_true < 0 (95 % CI) | "
             "min distance p01 / median (m) | relaxed ticks | coverage of S_k / Prob_k |",
             "|---|---|---|---|---|---|---|---|"]
    rows = []
    for rid, what, ours, sweep, point in RATE_ROWS:
        fr3 = rid.startswith("fr3_")
        if plant == "mujoco" and not fr3:
            continue
        if fr3:
            point = dict(point, plant=plant)
        got = load(root, sweep, point)
        if got is None:
            continue
        b, runs, definition, grid = got
        q = b["quantiles"]["min_distance"]
        k, dof = scenario_k_and_dof(definition, grid)
        cov = b["mahalanobis_coverage_mean"]
        cov_text = "-" if cov is None or k == 0 else f"{cov:.3f} / {prob_k(k, dof):.3f}"
        lines.append(f"| {what.strip()} (`{rid}`; {point_text(sweep, grid)}) | {b['runs']} | {b['collisions']} | "
                     f"{pct(b['collision_rate'])} {ci(b['collision_rate_ci95'])} | {b['unsafe_runs']} "
                     f"{ci(b['unsafe_rate_ci95'])} | {q['p01']:.3f} / {q['median']:.3f} | "
                     f"{pct(b['relaxed_tick_fraction_mean'], 2)} | {cov_text} |")
        rows.append((rid, what, ours, b))
    return lines, rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--docs", default=os.path.join(ROOT, "docs", "safety.md"))
    ap.add_argument("--figures", default=os.path.join(ROOT, "docs", "figures"))
    a = ap.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(a.figures, exist_ok=True)
    out = []

    # ------------------------------------------------------------ rates
    out.append("### Collision rates")
    out.append("")
    lines, rows = rates_table(a.dir, "kinematic", "Kinematic plants (planar single integrator; FR3 kinematic plant)")
    out += lines + [""]
    lines_m, rows_m = rates_table(a.dir, "mujoco", "FR3 on the MuJoCo plant")
    if rows_m:
        out += lines_m + [""]
    if rows:
        fig, ax = plt.subplots(figsize=(9, 0.35 * (len(rows) + len(rows_m)) + 1.2))
        tagged = [(r, "") for r in rows] + [(r, " [MuJoCo]") for r in rows_m]
        labels = [f"{rid}: {what.strip()}"[:70] + tag for (rid, what, _, _), tag in tagged]
        colours = ["tab:blue" if ours else "tab:orange" for (_, _, ours, _), _ in tagged]
        val, err = rate_percent([b for (_, _, _, b), _ in tagged], "collision_rate")
        y = range(len(labels))
        ax.barh(y, val, xerr=err, color=colours, capsize=3)
        ax.set_yticks(list(y))
        ax.set_yticklabels(labels, fontsize=8)
        ax.invert_yaxis()
        ax.set_xlabel("collision rate (%), 95 % Wilson interval")
        title = "Collision rate per scenario (blue: ours, orange: ablation / baseline)"
        if all(b["collisions"] == 0 for _, _, _, b in rows + rows_m):
            title += "\nno run collided: the whiskers are the 95 % upper bounds"
        ax.set_title(title, fontsize=10)
        fig.tight_layout()
        fig.savefig(os.path.join(a.figures, "safety_rates.png"), dpi=110)
        plt.close(fig)
        out.append("![collision rates](figures/safety_rates.png)")
        out.append("")

    # ------------------------------------------------------------ k sweep + Prob_k
    ks = {}
    for std in NOISE:
        for k in K_VALUES:
            got = load(a.dir, "circles", {"sensor.noise_std": std, "controller.k": k})
            if got is not None:
                ks[(std, k)] = got[:2]
    if ks:
        out.append("### k against noise (moving circles, `circles_noise_aware`)")
        out.append("")
        out.append("| noise std (m) | k | Prob_k (chi-square, 2 dof) | coverage of S_k | collision rate (95 % CI) | "
                   "runs with h_true < 0 (95 % CI) | ticks with h_true >= 0 | max \\|dy\\| mean (m) | "
                   "per-tick bound holds | per-run bound holds |")
        out.append("|---|---|---|---|---|---|---|---|---|---|")
        for (std, k), (b, runs) in sorted(ks.items(), key=lambda x: (float(x[0][0]), float(x[0][1]))):
            p = prob_k(float(k), 2)
            safe_tick = 1 - b["unsafe_tick_fraction_mean"]
            safe_run = 1 - b["unsafe_rate"]
            safe_run_lo, safe_run_hi = 1 - b["unsafe_rate_ci95"][1], 1 - b["unsafe_rate_ci95"][0]
            run_verdict = "yes" if safe_run_lo >= p else ("NO" if safe_run_hi < p else "inconclusive")
            dy = mean([r["max_abs_y"] for r in runs])
            cov = b["mahalanobis_coverage_mean"]
            out.append(f"| {std} | {k} | {p:.3f} | {'-' if cov is None else f'{cov:.3f}'} | "
                       f"{pct(b['collision_rate'])} {ci(b['collision_rate_ci95'])} | {pct(b['unsafe_rate'])} "
                       f"{ci(b['unsafe_rate_ci95'])} | {safe_tick:.5f} | {dy:.3f} | "
                       f"{'yes' if safe_tick >= p else 'NO'} | {run_verdict} |")
        out.append("")
        fig, axs = plt.subplots(1, 2, figsize=(11, 4))
        for std, marker in zip(NOISE, ["o", "s", "^"]):
            kk = [float(k) for k in K_VALUES if (std, k) in ks]
            if not kk:
                continue
            bs = [ks[(std, k)][0] for k in K_VALUES if (std, k) in ks]
            rs = [ks[(std, k)][1] for k in K_VALUES if (std, k) in ks]
            val, err = rate_percent(bs, "unsafe_rate")
            axs[0].errorbar(kk, val, yerr=err, marker=marker, capsize=3, label=f"runs with h_true < 0, noise {std} m")
            val, err = rate_percent(bs, "collision_rate")
            axs[0].errorbar(kk, val, yerr=err, marker=marker, capsize=3, linestyle="--",
                            label=f"collisions, noise {std} m")
            axs[1].plot(kk, [mean([r["max_abs_y"] for r in runs]) for runs in rs], marker=marker,
                        label=f"noise {std} m")
        kf = [i / 20 for i in range(61)]
        top = max([100 * b["unsafe_rate_ci95"][1] for b, _ in ks.values()] + [1.0]) * 1.25
        axs[0].plot(kf, [100 * (1 - prob_k(k, 2)) for k in kf], color="grey", linestyle=":",
                    label="1 - Prob_k (the paper's bound on the unsafe rate)")
        axs[0].set_ylim(-0.02 * top, top)
        axs[0].set_xlabel("k")
        seeds = sorted({b["runs"] for b, _ in ks.values()})
        axs[0].set_ylabel(f"rate over {'/'.join(map(str, seeds))} seeds (%)")
        axs[0].legend(fontsize=6, loc="upper right")
        axs[0].set_title("Safety against k (the bound runs off the top for k < 2)")
        axs[1].set_xlabel("k")
        axs[1].set_ylabel("mean max |dy| (m)")
        axs[1].set_title("Conservativeness against k")
        axs[1].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(a.figures, "safety_k_sweep.png"), dpi=110)
        plt.close(fig)
        out.append("![k sweep](figures/safety_k_sweep.png)")
        out.append("")

    # ------------------------------------------------------------ b sweep
    bsw = {}
    for rho in RHOS:
        for bv in B_VALUES:
            got = load(a.dir, "b_sweep", {"controller.relaxation_weight": rho, "controller.b": bv})
            if got is not None:
                bsw[(rho, bv)] = got[:2]
    if bsw:
        out.append("### b against the input limits (rectangle at -8 m/s, |u| <= 1, `rectangle_fast_world`)")
        out.append("")
        out.append("| rho | b | collision rate (95 % CI) | runs with h_true < 0 | relaxed ticks | "
                   "goal reached | time to goal mean (s) | max \\|dy\\| mean (m) | min distance median (m) |")
        out.append("|---|---|---|---|---|---|---|---|---|")
        for (rho, bv), (b, runs) in sorted(bsw.items(), key=lambda x: (-float(x[0][0]), float(x[0][1]))):
            ttg = mean([r["time_to_goal"] for r in runs])
            dy = mean([r["max_abs_y"] for r in runs])
            out.append(f"| {rho} | {bv} | {pct(b['collision_rate'])} {ci(b['collision_rate_ci95'])} | "
                       f"{pct(b['unsafe_rate'])} | {pct(b['relaxed_tick_fraction_mean'], 2)} | "
                       f"{pct(b['goal_reached_rate'])} | {'-' if ttg is None else f'{ttg:.2f}'} | {dy:.3f} | "
                       f"{b['quantiles']['min_distance']['median']:.3f} |")
        out.append("")
        fig, axs = plt.subplots(1, 2, figsize=(11, 4))
        for rho, marker in zip(RHOS, ["o", "s"]):
            bb = [float(v) for v in B_VALUES if (rho, v) in bsw]
            if not bb:
                continue
            bs = [bsw[(rho, v)][0] for v in B_VALUES if (rho, v) in bsw]
            rs = [bsw[(rho, v)][1] for v in B_VALUES if (rho, v) in bsw]
            val, err = rate_percent(bs, "collision_rate")
            axs[0].errorbar(bb, val, yerr=err, marker=marker, capsize=3, label=f"rho = {rho}")
            axs[1].plot(bb, [mean([r["max_abs_y"] for r in runs]) for runs in rs], marker=marker,
                        label=f"max |dy|, rho = {rho}")
        axs[0].set_xlabel("b")
        axs[0].set_ylabel("collision rate (%), 95 % CI")
        axs[0].set_title("Safety against b")
        axs[0].legend(fontsize=7)
        axs[1].set_xlabel("b")
        axs[1].set_ylabel("mean max |dy| (m)")
        axs[1].set_title("Conservativeness against b")
        axs[1].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(a.figures, "safety_b_sweep.png"), dpi=110)
        plt.close(fig)
        out.append("![b sweep](figures/safety_b_sweep.png)")
        out.append("")

    text = "\n".join(out)
    if os.path.exists(a.docs):
        with open(a.docs) as f:
            doc = f.read()
        if BEGIN in doc and END in doc:
            head, rest = doc.split(BEGIN, 1)
            _, tail = rest.split(END, 1)
            with open(a.docs, "w") as f:
                f.write(head + BEGIN + "\n" + text + "\n" + END + tail)
            print(f"safety_report.py: wrote {a.docs} and the figures in {a.figures}")
            return 0
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
