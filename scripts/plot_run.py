#!/usr/bin/python3
"""Plots a `tvcbf run` output directory: snapshots.png, h.png and distance.png.

Usage:

  scripts/plot_run.py DIR [DIR ...]

Each DIR must hold log.csv, geometry.json and summary.json as written by
`tvcbf run FILE --out DIR`. The figures are written into DIR:

  snapshots.png  six snapshots (robot blue, obstacles orange at their true pose,
                 travelled paths dashed, estimated obstacle path dotted), one of
                 them at the closest approach (minimum over all dist_* columns)
  h.png          top: h_ctrl_* and h_true_* over time, bottom: FCL distance dist_*
  distance.png   the distance panel alone

With more than 12 pairs, only the 6 pairs that come closest are coloured and named in the
legends of h.png and distance.png; the other pairs are drawn thin and grey. With more than 12
obstacles, snapshots.png draws the obstacle paths of the last 3 s and the estimated paths of the
6 obstacles that come closest only.

Exits non-zero (after trying every DIR) if an input file is missing or malformed,
naming the file. Needs numpy and matplotlib only.
"""

import csv
import json
import math
import os
import re
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import to_rgb  # noqa: E402
from matplotlib.ticker import MultipleLocator  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_arm  # noqa: E402  (arm runs: robot.type "arm" in geometry.json)

STRING_COLUMNS = ("qp_status", "status")
BASE_COLUMNS = ("t", "robot_x", "robot_y", "robot_z", "uref_x", "uref_y", "u_x", "u_y")
OBS_FIELDS = ("x", "y", "z", "qw", "qx", "qy", "qz",
              "est_x", "est_y", "est_z", "est_qw", "est_qx", "est_qy", "est_qz",
              "est_vx", "est_vy", "est_vz", "meas_x", "meas_y", "meas_z")
TAIL_COLUMNS = ("step_us", "max_slack", "qp_status", "status")
PAIR_RE = re.compile(r"^(h_true|dist)_r(\d+)_o(\d+)_p(\d+)$")

N_SNAPSHOTS = 6
VIEW_MARGIN = 4.0  # m around the robot path
ENCOUNTER = 4.0  # m above the closest distance: ticks that count as the encounter
GRID = 2.0  # m, "each small grid is 2 m x 2 m"
PANELS_WIDTH = 14.0  # inches taken by the snapshot panels of one row

ROBOT_COLOR = "tab:blue"
ROBOT_PATH_COLOR = "#8ab8e6"
OBS_COLOR = "tab:orange"
OBS_PATH_COLOR = "#ffbf80"
# One colour per obstacle (geometry.json's order), static obstacles grey; the robot keeps blue.
OBS_PALETTE = ["tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan"]
STATIC_COLOR = "0.55"
OBS_EST_COLOR = "#b34700"
UNSAFE_COLOR = "#ffcccc"
# Cluttered runs (e.g. scenarios/crowd_planar.yaml, 100 obstacles): with more than LEGEND_LIMIT
# pairs, only the LEGEND_NEAREST pairs that come closest get a colour and a legend entry; the
# others are drawn thin and grey under one entry. Runs with few pairs are drawn as before.
LEGEND_LIMIT = 12
LEGEND_NEAREST = 6
OTHER_COLOR = "0.75"
TRAIL = 3.0  # s: cluttered runs' snapshots draw the obstacle paths of the last TRAIL seconds only


class InputError(Exception):
    pass


# ----------------------------------------------------------------------------- loading

def load_json(path, required):
    if not os.path.isfile(path):
        raise InputError("%s: file not found" % path)
    try:
        with open(path) as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        raise InputError("%s: cannot parse JSON: %s" % (path, e))
    if not isinstance(data, dict):
        raise InputError("%s: expected a JSON object" % path)
    missing = [k for k in required if k not in data]
    if missing:
        raise InputError("%s: missing key(s) %s" % (path, ", ".join(missing)))
    return data


def load_log(path):
    """Returns (columns, numeric dict name -> float array, strings dict name -> list)."""
    if not os.path.isfile(path):
        raise InputError("%s: file not found" % path)
    try:
        with open(path, newline="") as f:
            rows = [r for r in csv.reader(f) if r]
    except (OSError, csv.Error, UnicodeDecodeError) as e:
        raise InputError("%s: cannot read CSV: %s" % (path, e))
    if len(rows) < 2:
        raise InputError("%s: needs a header row and at least one data row" % path)
    header, body = [c.strip() for c in rows[0]], rows[1:]
    if len(set(header)) != len(header):
        raise InputError("%s: duplicate column names in header" % path)
    for n, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise InputError("%s: line %d has %d fields, header has %d" % (path, n, len(row), len(header)))
    missing = [c for c in BASE_COLUMNS + TAIL_COLUMNS if c not in header]
    if missing:
        raise InputError("%s: missing column(s) %s" % (path, ", ".join(missing)))

    num_idx = [i for i, c in enumerate(header) if c not in STRING_COLUMNS]
    cells = [[row[i] for i in num_idx] for row in body]
    try:
        values = np.array(cells, dtype=float)
    except ValueError:
        for n, row in enumerate(cells, start=2):
            for i, cell in zip(num_idx, row):
                try:
                    float(cell)
                except ValueError:
                    raise InputError("%s: line %d, column %s: not a number: %r" % (path, n, header[i], cell))
        raise InputError("%s: non-numeric data" % path)
    numeric = {header[i]: values[:, k] for k, i in enumerate(num_idx)}
    strings = {c: [row[header.index(c)].strip() for row in body] for c in STRING_COLUMNS}
    return header, numeric, strings


def count_obstacles(header, path):
    n = 0
    while "obs%d_x" % n in header:
        n += 1
    for j in range(n):
        missing = ["obs%d_%s" % (j, f) for f in OBS_FIELDS if "obs%d_%s" % (j, f) not in header]
        if missing:
            raise InputError("%s: missing column(s) %s" % (path, ", ".join(missing)))
    return n


def outline(prim, path, what):
    xy = np.asarray(prim.get("outline_xy", []), dtype=float) if isinstance(prim, dict) else np.zeros(0)
    if xy.ndim != 2 or xy.shape[0] < 2 or xy.shape[1] != 2 or not np.all(np.isfinite(xy)):
        raise InputError("%s: %s: \"outline_xy\" must be a list of at least two [x, y] pairs" % (path, what))
    return xy


def load_run(d):
    log_path = os.path.join(d, "log.csv")
    geo_path = os.path.join(d, "geometry.json")
    sum_path = os.path.join(d, "summary.json")
    header, num, _ = load_log(log_path)
    geo = load_json(geo_path, ("robot", "obstacles"))
    summ = load_json(sum_path, ("scenario", "controller", "collided"))

    n_obs = count_obstacles(header, log_path)
    try:
        robot = [outline(p, geo_path, "robot primitive %d" % i) for i, p in enumerate(geo["robot"]["primitives"])]
        obstacles = [[outline(p, geo_path, "obstacle %d primitive %d" % (j, i)) for i, p in enumerate(o["primitives"])]
                     for j, o in enumerate(geo["obstacles"])]
    except (KeyError, TypeError, AttributeError) as e:
        raise InputError("%s: malformed robot/obstacles entry (%s)" % (geo_path, e))
    if len(obstacles) != n_obs:
        raise InputError("%s: %d obstacles, but %s has columns for %d" % (geo_path, len(obstacles), log_path, n_obs))
    for c in header:
        m = PAIR_RE.match(c)
        if m and (int(m.group(2)) >= len(robot) or int(m.group(3)) >= n_obs
                  or int(m.group(4)) >= len(obstacles[int(m.group(3))])):
            raise InputError("%s: column %s refers to a primitive not in %s" % (log_path, c, geo_path))
    goal = geo.get("goal")
    if goal is not None:
        try:
            goal = [float(goal[0]), float(goal[1])]
        except (TypeError, ValueError, IndexError):
            raise InputError("%s: \"goal\" must be [x, y, z] or null" % geo_path)
    names = [str(o.get("name") or "o%d" % j) for j, o in enumerate(geo["obstacles"])]
    static = [bool(o.get("static", False)) for o in geo["obstacles"]]
    pairs, labels = geo.get("pairs") or [], geo.get("pair_labels") or []
    pair_labels = dict(zip(pairs, labels)) if len(pairs) == len(labels) else {}
    return dict(dir=d, header=header, num=num, summ=summ, robot=robot, obstacles=obstacles, n_obs=n_obs,
                goal=goal, names=names, static=static, pair_labels=pair_labels)


# ----------------------------------------------------------------------------- helpers

def columns(run, prefix):
    return [c for c in run["header"] if c.startswith(prefix)]


SERIES_RE = re.compile(r"^(h_ctrl|h_true|dist)_(r(\d+)_o(\d+)_p(\d+))$")


def obstacle_color(run, j):
    """Obstacle j's colour: its own from the palette, grey when static."""
    if run["static"][j]:
        return STATIC_COLOR
    moving = sum(1 for i in range(j) if not run["static"][i])
    return OBS_PALETTE[moving % len(OBS_PALETTE)]


def series_label(run, col):
    """A log column named by its pair: "h_true: r0 x wall_north" (geometry.json's pair_labels)."""
    m = SERIES_RE.match(col)
    if not m or m.group(2) not in run["pair_labels"]:
        return col
    return "%s: %s" % (m.group(1), run["pair_labels"][m.group(2)])


def series_color(run, col):
    """The colour of the pair's obstacle, lighter for the robot's later primitives (None: matplotlib's)."""
    m = SERIES_RE.match(col)
    if not m:
        return None
    i, j = int(m.group(3)), int(m.group(4))
    if j >= len(run["static"]):
        return None
    r, g, b = to_rgb(obstacle_color(run, j))
    w = min(0.6, 0.25 * i)
    return (r + (1 - r) * w, g + (1 - g) * w, b + (1 - b) * w)


def finite(a):
    a = np.array(a, dtype=float)
    a[~np.isfinite(a)] = np.nan
    return a


def yaw(qw, qx, qy, qz):
    return math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def obstacle_pose(run, j, k):
    n = run["num"]
    p = [n["obs%d_%s" % (j, f)][k] for f in ("x", "y", "qw", "qx", "qy", "qz")]
    return p[0], p[1], yaw(*p[2:])


def transform(xy, x, y, th):
    c, s = math.cos(th), math.sin(th)
    return np.column_stack((c * xy[:, 0] - s * xy[:, 1] + x, s * xy[:, 0] + c * xy[:, 1] + y))


def ctrl_is_distance(run, col):
    """The MPC logs its constraint value (a signed distance, not an h) as an h_ctrl_ column."""
    return str(run["summ"].get("controller", "")).lower() == "mpc" or "signed_distance" in col


def distance_columns(run):
    return columns(run, "dist_") + [c for c in columns(run, "h_ctrl_") if ctrl_is_distance(run, c)]


def closest(run):
    """(per-tick minimum over all dist_* columns, else h_true_* columns, is_distance) or (None, False)."""
    for cols, is_dist in ((columns(run, "dist_"), True), (columns(run, "h_true_"), False)):
        if cols:
            m = np.column_stack([finite(run["num"][c]) for c in cols])
            m = np.where(np.isnan(m), np.inf, m).min(axis=1)
            if np.isfinite(m).any():
                return m, is_dist
    return None, False


def snapshot_ticks(run, count=N_SNAPSHOTS):
    """Evenly spaced ticks over the run, one of them moved onto the closest approach.

    For a long run whose encounter (closest distance within ENCOUNTER m of its minimum,
    padded by half its length on each side) covers under half of the ticks, the
    snapshots span only that padded encounter.
    """
    n = len(run["num"]["t"])
    first, last = 0, n - 1
    d, is_dist = closest(run)
    k_min = None if d is None else int(np.argmin(d))
    if k_min is not None and is_dist:
        near = d <= d[k_min] + ENCOUNTER
        a = b = k_min
        while a > 0 and near[a - 1]:
            a -= 1
        while b < n - 1 and near[b + 1]:
            b += 1
        pad = (b - a) // 2 + 1
        a, b = max(0, a - pad), min(n - 1, b + pad)
        if b - a + 1 < n / 2:
            first, last = a, b
    ticks = [int(round(v)) for v in np.linspace(first, last, min(count, last - first + 1))]
    if k_min is not None and k_min not in ticks and len(ticks) > 2:
        i = 1 + int(np.argmin([abs(k - k_min) for k in ticks[1:-1]]))
        ticks[i] = k_min
    return sorted(set(ticks))


def view_window(run, first, last):
    """Robot path bbox over ticks [first, last], expanded by VIEW_MARGIN (or the robot's size + 1 m)."""
    n = run["num"]
    rx, ry = finite(n["robot_x"][first:last + 1]), finite(n["robot_y"][first:last + 1])
    if not np.isfinite(rx).any() or not np.isfinite(ry).any():
        raise InputError("%s: robot_x/robot_y has no finite value" % os.path.join(run["dir"], "log.csv"))
    reach = max([np.abs(p).max() for p in run["robot"]] + [0.0])
    m = max(VIEW_MARGIN, reach + 1.0)
    return np.nanmin(rx) - m, np.nanmax(rx) + m, np.nanmin(ry) - m, np.nanmax(ry) + m


title = plot_arm.title  # one title for planar and arm figures (scenario, controller, safety, relaxation)


def unsafe_mask(run):
    cols = columns(run, "h_true_")
    if not cols:
        return None
    m = np.column_stack([finite(run["num"][c]) for c in cols])
    return np.any(np.nan_to_num(m, nan=np.inf) < 0, axis=1)


# ----------------------------------------------------------------------------- figures

def obstacle_distance(run, j):
    """Per tick: the smallest dist_* of obstacle j's pairs (nan without such columns)."""
    cols = [c for c in columns(run, "dist_") if PAIR_RE.match(c) and int(PAIR_RE.match(c).group(3)) == j]
    if not cols:
        return np.full(len(run["num"]["t"]), np.nan)
    return np.nanmin(np.column_stack([finite(run["num"][c]) for c in cols]), axis=1)


def plot_snapshots(run, path):
    n = run["num"]
    t = n["t"]
    ticks = snapshot_ticks(run)
    x0, x1, y0, y1 = view_window(run, ticks[0], ticks[-1])
    aspect = (x1 - x0) / (y1 - y0)
    # Wide windows: 2 rows of 3; otherwise one row. Panel sizes keep the equal aspect exact.
    nrows = 2 if aspect > 1.2 and len(ticks) > 3 else 1
    ncols = int(math.ceil(len(ticks) / nrows))
    pw = PANELS_WIDTH / ncols
    ph = pw / aspect
    if ph > 4.0:
        ph, pw = 4.0, 4.0 * aspect
    left, right, bottom, top, ws, hs = 0.7, 0.2, 0.55, 0.95, 0.2, 0.45  # inches
    fw = left + right + ncols * pw + (ncols - 1) * ws
    fh = bottom + top + nrows * ph + (nrows - 1) * hs
    fig, axes = plt.subplots(nrows, ncols, figsize=(fw, fh), sharex=True, sharey=True, squeeze=False)
    fig.subplots_adjust(left=left / fw, right=1 - right / fw, bottom=bottom / fh, top=1 - top / fh,
                        wspace=ws / pw, hspace=hs / ph)
    span = max(x1 - x0, y1 - y0)
    label_step = GRID * max(1, int(math.ceil(span / 24.0)))
    rx, ry = n["robot_x"], n["robot_y"]
    for ax in axes.flat[len(ticks):]:
        ax.set_visible(False)
    # Cluttered runs: the obstacle paths of the last TRAIL seconds only, the estimated paths of the
    # LEGEND_NEAREST obstacles that come closest only.
    crowded = run["n_obs"] > LEGEND_LIMIT
    est_paths = range(run["n_obs"])
    if crowded:
        est_paths = nearest([obstacle_distance(run, j) for j in range(run["n_obs"])], LEGEND_NEAREST)
    trail = int(round(TRAIL / max(t[1] - t[0], 1e-9))) if crowded and len(t) > 1 else len(t)
    for ax, k in zip(axes.flat, ticks):
        ax.plot(rx[:k + 1], ry[:k + 1], "--", color=ROBOT_PATH_COLOR, lw=1.2, label="robot path")
        k0 = max(0, k - trail)
        first_est = min(est_paths) if len(est_paths) else -1
        for j in range(run["n_obs"]):
            ax.plot(n["obs%d_x" % j][k0:k + 1], n["obs%d_y" % j][k0:k + 1], "--", color=OBS_PATH_COLOR,
                    lw=1.2 if crowded else 2.0,
                    label=("obstacle path (last %g s)" % TRAIL if crowded else "obstacle path") if j == 0 else None)
            if j in est_paths:
                ax.plot(n["obs%d_est_x" % j][:k + 1], n["obs%d_est_y" % j][:k + 1], ":", color=OBS_EST_COLOR, lw=1.0,
                        label=("estimated path (%d nearest)" % len(est_paths) if crowded else "estimated obstacle path")
                        if j == first_est else None)
            ox, oy, th = obstacle_pose(run, j, k)
            if all(map(math.isfinite, (ox, oy, th))):
                for i, xy in enumerate(run["obstacles"][j]):
                    p = transform(xy, ox, oy, th)
                    if crowded:  # one legend entry for all, as before
                        lab = "obstacle" if i == 0 and j == 0 else None
                    else:
                        lab = (run["names"][j] + (" (static)" if run["static"][j] else "")) if i == 0 else None
                    ax.fill(p[:, 0], p[:, 1], color=obstacle_color(run, j), alpha=0.75, lw=0.8, label=lab)
        if math.isfinite(rx[k]) and math.isfinite(ry[k]):
            for i, xy in enumerate(run["robot"]):
                ax.fill(xy[:, 0] + rx[k], xy[:, 1] + ry[k], color=ROBOT_COLOR, alpha=0.6, lw=0.8,
                        label="robot" if i == 0 else None)
        if run["goal"] is not None:
            ax.plot(*run["goal"], marker="*", ms=11, color="tab:green", ls="none", label="goal")
        ax.text(0.97, 0.04, "t = %.2f s" % t[k], transform=ax.transAxes, ha="right", va="bottom", fontsize=9,
                bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.8))
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal", adjustable="box")
        for a in (ax.xaxis, ax.yaxis):
            a.set_major_locator(MultipleLocator(label_step))
            a.set_minor_locator(MultipleLocator(GRID))
        ax.grid(True, which="both", color="0.85", lw=0.6)
        ax.set_axisbelow(True)
        ax.tick_params(labelsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("x [m]", fontsize=9)
    for ax in axes[:, 0]:
        ax.set_ylabel("y [m]", fontsize=9)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=len(labels), fontsize=8, frameon=False,
               bbox_to_anchor=(0.5, 1 - 0.4 / fh))
    fig.suptitle(title(run), fontsize=11, y=1 - 0.08 / fh, va="top")
    fig.savefig(path, dpi=130)
    plt.close(fig)


def nearest(values, count):
    """Indices of the `count` series with the smallest minimum (all-nan series last)."""
    mins = [np.nanmin(v) if np.isfinite(v).any() else np.inf for v in values]
    return set(sorted(range(len(values)), key=lambda i: mins[i])[:count])


def plot_series(run, ax, t, cols, vals, labelled, other_label, **style):
    """Plots vals; only the indices in `labelled` get a colour and a legend entry, the others are
    thin grey lines under one `other_label` entry (drawn first, below the labelled ones)."""
    others = [i for i in range(len(cols)) if i not in labelled]
    for n, i in enumerate(others):
        ax.plot(t, vals[i], color=OTHER_COLOR, lw=0.6, ls=style.get("ls", "-"), zorder=1,
                label=(other_label % len(others)) if n == 0 else None)
    for i in range(len(cols)):
        if i in labelled:
            ax.plot(t, vals[i], lw=1.2, label=series_label(run, cols[i]), color=series_color(run, cols[i]), zorder=2,
                    **style)


def mark_min(ax, t, cols, values, what, run=None):
    m = np.column_stack(values)
    if not np.isfinite(m).any():
        return
    k, c = np.unravel_index(np.nanargmin(m), m.shape)
    ax.plot(t[k], m[k, c], "kv", ms=6)
    name = series_label(run, cols[c]) if run is not None else cols[c]
    ax.annotate("min %s = %.3f\n(%s, t = %.2f s)" % (what, m[k, c], name, t[k]), (t[k], m[k, c]),
                xytext=(8, 8), textcoords="offset points", fontsize=7)


def distance_panel(ax, run, mask):
    t = run["num"]["t"]
    cols = distance_columns(run)
    vals = [finite(run["num"][c]) for c in cols]
    if len(cols) > LEGEND_LIMIT:
        plot_series(run, ax, t, cols, vals, nearest(vals, LEGEND_NEAREST), "%d farther pairs")
    else:
        for c, v in zip(cols, vals):
            ax.plot(t, v, lw=1.2, label=series_label(run, c), color=series_color(run, c))
    ax.axhline(0.0, color="k", ls="--", lw=1.0)
    shade(ax, t, mask)
    if cols:
        mark_min(ax, t, cols, vals, "distance", run)
        zoom_near_zero(ax, vals, 5.0, " m")
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("distance [m]")
    ax.grid(True, color="0.9")


def zoom_near_zero(ax, values, cap, unit):
    """Shows the interesting band near zero: large far-away values are clipped at `cap`."""
    vals = [v[np.isfinite(v)] for v in values]
    vals = [v for v in vals if v.size]
    if not vals:
        return
    lo, hi = min(v.min() for v in vals), max(v.max() for v in vals)
    if hi > cap:
        bottom = min(lo, 0.0)
        ax.set_ylim(bottom - 0.05 * (cap - bottom), cap)
        ax.text(0.99, 0.97, "clipped at %g%s (max %.3g)" % (cap, unit, hi), transform=ax.transAxes, ha="right",
                va="top", fontsize=7, color="0.4")


def shade(ax, t, mask, label=None):
    if mask is not None and mask.any():
        ax.fill_between(t, 0, 1, where=mask, color=UNSAFE_COLOR, transform=ax.get_xaxis_transform(),
                        step="mid", lw=0, label=label)


def plot_h(run, path):
    t = run["num"]["t"]
    mask = unsafe_mask(run)
    fig, (top, bot) = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    ctrl = [c for c in columns(run, "h_ctrl_") if not ctrl_is_distance(run, c)]
    true = columns(run, "h_true_")
    if len(true) > LEGEND_LIMIT or len(ctrl) > LEGEND_LIMIT:
        # Many pairs: colour the pairs whose h_true (else h_ctrl) comes lowest.
        key = true if true else ctrl
        low = {key[i].split("_", 2)[2] for i in nearest([finite(run["num"][c]) for c in key], LEGEND_NEAREST)}
        for cols_, style, what in ((ctrl, {}, "%d other h_ctrl"), (true, {"ls": "-." if ctrl else "-"}, "%d other h_true")):
            vals = [finite(run["num"][c]) for c in cols_]
            plot_series(run, top, t, cols_, vals, {i for i, c in enumerate(cols_) if c.split("_", 2)[2] in low}, what,
                        **style)
    else:
        for c in ctrl:
            top.plot(t, finite(run["num"][c]), lw=1.2, label=series_label(run, c), color=series_color(run, c))
        for c in true:
            top.plot(t, finite(run["num"][c]), lw=1.2, ls="-." if ctrl else "-", label=series_label(run, c),
                     color=series_color(run, c))
    top.axhline(0.0, color="k", ls="--", lw=1.0)
    shade(top, t, mask, "any h_true < 0")
    if true:
        mark_min(top, t, true, [finite(run["num"][c]) for c in true], "h_true", run)
    zoom_near_zero(top, [finite(run["num"][c]) for c in ctrl + true], 5.0, "")
    if ctrl or true:
        top.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    top.set_ylabel("h")
    top.grid(True, color="0.9")
    distance_panel(bot, run, mask)
    top.set_title(title(run))
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def plot_distance(run, path):
    fig, ax = plt.subplots(figsize=(10, 3.5))
    distance_panel(ax, run, unsafe_mask(run))
    ax.set_title(title(run))
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv):
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__.strip(), file=sys.stdout if argv else sys.stderr)
        return 0 if argv else 2
    failed = 0
    for d in argv:
        try:
            if not os.path.isdir(d):
                raise InputError("%s: not a directory" % d)
            if plot_arm.is_arm_run(d):
                plot_arm.plot_dir(d)
                print("wrote %s/{snapshots,h,distance}.png" % d)
                continue
            run = load_run(d)
            with np.errstate(all="ignore"):
                plot_snapshots(run, os.path.join(d, "snapshots.png"))
                plot_h(run, os.path.join(d, "h.png"))
                plot_distance(run, os.path.join(d, "distance.png"))
            print("wrote %s/{snapshots,h,distance}.png" % d)
        except (InputError, plot_arm.InputError) as e:
            print("plot_run.py: error: %s" % e, file=sys.stderr)
            failed += 1
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
