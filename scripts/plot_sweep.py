#!/usr/bin/python3
"""Figures of a `tvcbf sweep` directory (docs/cluster.md): for every grid
axis, the collision and unsafe rates with their Wilson 95 % intervals as
error bars, and the margin (min_distance: median with the p05-p95 band),
against the axis' values; one line per combination of the other axes.

Usage: /usr/bin/python3 scripts/plot_sweep.py DIR [--out FIGDIR]
Reads DIR/sweep.json and DIR/sweep.csv; writes FIGDIR/sweep_<axis>.png
(FIGDIR defaults to DIR/figures; the axis path with '.' -> '_').
"""
import argparse
import csv
import itertools
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def number(text):
    try:
        return float(text)
    except ValueError:
        return None


def value(row, key):
    v = row.get(key, "")
    return float(v) if v not in ("", None) else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir")
    ap.add_argument("--out")
    a = ap.parse_args()
    try:
        with open(os.path.join(a.dir, "sweep.json")) as f:
            sweep = json.load(f)
        with open(os.path.join(a.dir, "sweep.csv")) as f:
            rows = list(csv.DictReader(f))
    except (OSError, ValueError) as e:
        sys.exit("plot_sweep.py: %s: not a sweep directory (%s)" % (a.dir, e))
    grid = [(g["path"], g["values"]) for g in sweep["grid"]]
    out = a.out or os.path.join(a.dir, "figures")
    os.makedirs(out, exist_ok=True)
    for i, (path, values) in enumerate(grid):
        others = [g for j, g in enumerate(grid) if j != i]
        numeric = all(number(v) is not None for v in values)
        xs = [number(v) for v in values] if numeric else list(range(len(values)))
        fig, (ax_rate, ax_margin) = plt.subplots(1, 2, figsize=(11, 4))
        for combo in itertools.product(*[vals for _, vals in others]) if others else [()]:
            label = ", ".join("%s=%s" % (p, v) for (p, _), v in zip(others, combo))
            sel = []
            for v in values:
                key = dict(zip([p for p, _ in others], combo))
                key[path] = v
                match = [r for r in rows if all(r[p] == key[p] for p, _ in grid)]
                sel.append(match[0] if match else None)
            for kind, marker in (("collision", "o"), ("unsafe", "s")):
                rate = [value(r, kind + "_rate") if r else float("nan") for r in sel]
                lo = [rt - value(r, kind + "_ci95_lo") if r else 0 for r, rt in zip(sel, rate)]
                hi = [value(r, kind + "_ci95_hi") - rt if r else 0 for r, rt in zip(sel, rate)]
                ax_rate.errorbar(xs, rate, yerr=[lo, hi], marker=marker, capsize=3,
                                 label=(kind + (" (" + label + ")" if label else "")))
            med = [value(r, "min_distance_median") if r else float("nan") for r in sel]
            p05 = [value(r, "min_distance_p05") if r else float("nan") for r in sel]
            p95 = [value(r, "min_distance_p95") if r else float("nan") for r in sel]
            line, = ax_margin.plot(xs, med, marker="o", label=label or "median")
            ax_margin.fill_between(xs, p05, p95, alpha=0.2, color=line.get_color())
        for ax in (ax_rate, ax_margin):
            ax.set_xlabel(path)
            if not numeric:
                ax.set_xticks(xs)
                ax.set_xticklabels(values)
            ax.grid(alpha=0.3)
        ax_rate.set_ylabel("rate over the seeds (Wilson 95 % interval)")
        ax_margin.set_ylabel("min distance (m): median, p05-p95")
        ax_margin.axhline(0, color="k", lw=0.8)
        ax_rate.legend(fontsize=7)
        if others:
            ax_margin.legend(fontsize=7)
        fig.suptitle("%s: %d seeds per point" % (os.path.basename(sweep["file"]), sweep["seeds"]["count"]))
        fig.tight_layout()
        name = os.path.join(out, "sweep_%s.png" % path.replace(".", "_"))
        fig.savefig(name, dpi=110)
        plt.close(fig)
        print(name)


if __name__ == "__main__":
    main()
