#!/usr/bin/python3
"""Tests scripts/plot_run.py and scripts/summary_table.py on synthetic run directories.

Run as: /usr/bin/python3 scripts/test/plot_scripts_test.py

Writes run directories in the `tvcbf run` format (a sphere robot passing a moving,
slowly turning box) into a temporary directory and runs both scripts on them; the
summary table also on arm runs (kinematic and MuJoCo plant, no goal), a constant-reference
planar run and runs without geometry.json / scenario.yaml (summary.json, geometry.json and
scenario.yaml only).
"""

import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402

SCRIPTS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PLOT = os.path.join(SCRIPTS, "plot_run.py")
TABLE = os.path.join(SCRIPTS, "summary_table.py")

RADIUS = 0.5
HALF = (1.0, 0.4)  # box half extents
OBS_FIELDS = ("x", "y", "z", "qw", "qx", "qy", "qz")


def circle(r, n=32):
    a = np.linspace(0, 2 * math.pi, n, endpoint=False)
    return np.column_stack((r * np.cos(a), r * np.sin(a))).tolist()


def box_distance(px, py, ox, oy, yaw):
    """Distance from a point to the box (0 inside), the box at (ox, oy) turned by yaw."""
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = px - ox, py - oy
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    qx, qy = abs(lx) - HALF[0], abs(ly) - HALF[1]
    return math.hypot(max(qx, 0.0), max(qy, 0.0)) + min(max(qx, qy), 0.0)


def write_run(d, scenario, controller, ticks=300, dodge=0.0, seed=0):
    """Writes log.csv, geometry.json and summary.json; the robot swerves by `dodge` m."""
    os.makedirs(d, exist_ok=True)
    rng = np.random.default_rng(seed)
    dt = 0.01
    h_ctrl = ["min_signed_distance"] if controller == "mpc" else ["r0_o0_p0"]
    header = ["t", "robot_x", "robot_y", "robot_z", "uref_x", "uref_y", "u_x", "u_y"]
    header += ["obs0_" + f for f in OBS_FIELDS] + ["obs0_est_" + f for f in OBS_FIELDS]
    header += ["obs0_est_vx", "obs0_est_vy", "obs0_est_vz", "obs0_meas_x", "obs0_meas_y", "obs0_meas_z"]
    header += ["h_ctrl_" + n for n in h_ctrl] + ["h_true_r0_o0_p0", "dist_r0_o0_p0"]
    header += ["step_us", "max_slack", "qp_status", "status"]
    rows, dists, htrue, ys = [], [], [], []
    qp_counts, st_counts, steps = {}, {}, []
    for k in range(ticks):
        t = k * dt
        rx = -3.0 + 2.0 * t
        ry = dodge * math.exp(-((t - 2.0) / 0.5) ** 2)
        uy = dodge * -2 * (t - 2.0) / 0.25 * math.exp(-((t - 2.0) / 0.5) ** 2)
        ox, oy, yaw = 9.0 - 4.0 * t, 0.3, 0.2 * t
        q = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
        mx, my = ox + rng.normal(0, 0.2), oy + rng.normal(0, 0.2)
        est = [ox + rng.normal(0, 0.05), oy + rng.normal(0, 0.05), 0.0] + q
        if k == 0:
            est = [float("nan")] * 7  # estimator not initialised yet
        dist = box_distance(rx, ry, ox, oy, yaw) - RADIUS
        h = (dist + RADIUS) ** 2 - RADIUS ** 2 if dist > -RADIUS else dist
        hc = dist if controller == "mpc" else h - 0.2
        qp = "solved" if k % 50 else "primal_infeasible"
        status = "ok" if qp == "solved" else "relaxed"
        step = 200.0 + 50.0 * rng.random()
        rows.append([t, rx, ry, 0.0, 2.0, 0.0, 2.0, uy, ox, oy, 0.0] + q + est
                    + [-4.0, 0.0, 0.0, mx, my, 0.0, hc, h, dist, step, 0.0, qp, status])
        dists.append(dist), htrue.append(h), ys.append(ry), steps.append(step)
        qp_counts[qp] = qp_counts.get(qp, 0) + 1
        st_counts[status] = st_counts.get(status, 0) + 1
    with open(os.path.join(d, "log.csv"), "w") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(v if isinstance(v, str) else "%.9g" % v for v in r) + "\n")
    collided = min(dists) < 0
    geometry = {
        "scenario": scenario, "controller": controller, "dt": dt, "goal": [4.0, 0.0, 0.0],
        "robot": {"start": [-3.0, 0.0, 0.0], "primitives": [{"type": "sphere", "outline_xy": circle(RADIUS)}]},
        "obstacles": [{"name": "box", "primitives": [{"type": "box", "outline_xy": [
            [-HALF[0], -HALF[1]], [HALF[0], -HALF[1]], [HALF[0], HALF[1]], [-HALF[0], HALF[1]]]}]}],
        "pairs": ["r0_o0_p0"], "h_ctrl": h_ctrl,
    }
    summary = {
        "scenario": scenario, "controller": controller, "seed": seed, "collided": collided,
        "first_collision_time": next((k * dt for k, v in enumerate(dists) if v < 0), None),
        "min_distance": min(dists), "min_h_true": min(htrue), "goal_reached": False, "time_to_goal": None,
        "max_abs_y": max(abs(y) for y in ys),
        "step_time_us": {"median": float(np.median(steps)), "p99": float(np.percentile(steps, 99)),
                         "max": max(steps)},
        "qp_status_counts": qp_counts, "status_counts": st_counts, "ticks": ticks, "max_slack": 0.0,
        "final_position": rows[-1][1:4], "description": "synthetic sphere passing a moving box",
    }
    with open(os.path.join(d, "geometry.json"), "w") as f:
        json.dump(geometry, f)
    with open(os.path.join(d, "summary.json"), "w") as f:
        json.dump(summary, f)
    return summary


def write_table_run(d, scenario, controller="tvcbf", arm=False, goal=True, plant=None, geometry=True,
                    scenario_yaml=None):
    """Writes what summary_table.py reads: summary.json, and geometry.json and scenario.yaml (`plant`,
    double-quoted as `tvcbf run` writes it, if given; `scenario_yaml` replaces the whole file)."""
    os.makedirs(d, exist_ok=True)
    summary = {
        "scenario": scenario, "description": "", "controller": controller, "seed": 1, "collided": False,
        "first_collision_time": None, "min_distance": 0.25, "min_h_true": 0.5, "goal_reached": False,
        "time_to_goal": None, "max_abs_y": 0.125, "final_position": [0.0, 0.0, 0.0],
        "step_time_us": {"median": 10.0, "p99": 20.0, "max": 30.0}, "qp_status_counts": {"solved": 5},
        "status_counts": {"ok": 5}, "max_slack": 0.0, "ticks": 5,
    }
    if arm:
        summary["max_joint_deviation"] = 0.5
        summary["min_h_true_per_primitive"] = {"hand": 0.5}
    with open(os.path.join(d, "summary.json"), "w") as f:
        json.dump(summary, f)
    if geometry:
        geo = {"scenario": scenario, "controller": controller, "dt": 0.01,
               "goal": [4.0, 0.0, 0.0] if goal and not arm else None,
               "robot": {"type": "arm" if arm else "planar", "primitives": []},
               "obstacles": [], "pairs": [], "h_ctrl": []}
        with open(os.path.join(d, "geometry.json"), "w") as f:
            json.dump(geo, f)
    if scenario_yaml is None and plant is not None:
        scenario_yaml = 'dt: 0.01\nname: "%s"\nplant: "%s"\nplant_substeps: 10\nrobot:\n  type: "%s"\n' % (
            scenario, plant, "arm" if arm else "planar")
    if scenario_yaml is not None:
        with open(os.path.join(d, "scenario.yaml"), "w") as f:
            f.write(scenario_yaml)


def table_rows(text):
    """The Markdown table in text as a list of {column: cell} (header and separator dropped)."""
    lines = [l for l in text.splitlines() if l.startswith("|")]
    split = lambda l: [c.strip() for c in l.strip().strip("|").split("|")]  # noqa: E731
    header = split(lines[0])
    return [dict(zip(header, split(l))) for l in lines[2:]]


def run(*args):
    return subprocess.run([sys.executable] + list(args), capture_output=True, text=True, timeout=120)


class PlotScriptsTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="tvcbf_plot_test_")
        self.runs = {
            "moving_box_tvcbf": write_run(os.path.join(self.tmp, "a"), "moving_box_tvcbf", "tvcbfqp", dodge=0.0),
            "moving_box_mpc": write_run(os.path.join(self.tmp, "b"), "moving_box_mpc", "mpc", dodge=2.0, seed=1),
        }
        self.dirs = [os.path.join(self.tmp, "a"), os.path.join(self.tmp, "b")]

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def test_synthetic_runs_are_sane(self):
        self.assertTrue(self.runs["moving_box_tvcbf"]["collided"])
        self.assertFalse(self.runs["moving_box_mpc"]["collided"])

    def test_plot_run(self):
        r = run(PLOT, *self.dirs)
        self.assertEqual(r.returncode, 0, r.stderr)
        for d in self.dirs:
            for name in ("snapshots.png", "h.png", "distance.png"):
                path = os.path.join(d, name)
                self.assertTrue(os.path.isfile(path), path)
                img = mpimg.imread(path)
                self.assertGreater(img.shape[0], 100)
                self.assertGreater(float(np.var(img[..., :3])), 1e-3, "%s looks blank" % path)

    def test_series_and_obstacles_named_and_coloured(self):
        """Legends name pairs by geometry.json's pair_labels; each obstacle has its own colour, static ones grey;
        a geometry.json without the labels (older runs) falls back to the column names."""
        import importlib.util
        spec = importlib.util.spec_from_file_location("plot_run", PLOT)
        pr = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(pr)
        d = self.dirs[0]
        legacy = pr.load_run(d)
        self.assertEqual(pr.series_label(legacy, "h_true_r0_o0_p0"), "h_true_r0_o0_p0")
        with open(os.path.join(d, "geometry.json")) as f:
            g = json.load(f)
        g["pair_labels"] = ["robot x box"]
        g["obstacles"][0]["static"] = True
        with open(os.path.join(d, "geometry.json"), "w") as f:
            json.dump(g, f)
        named = pr.load_run(d)
        self.assertEqual(pr.series_label(named, "h_true_r0_o0_p0"), "h_true: robot x box")
        self.assertEqual(pr.series_label(named, "dist_r0_o0_p0"), "dist: robot x box")
        self.assertEqual(pr.obstacle_color(named, 0), pr.STATIC_COLOR)
        named["static"] = [False, False, True, False]
        self.assertEqual([pr.obstacle_color(named, j) for j in range(4)],
                         [pr.OBS_PALETTE[0], pr.OBS_PALETTE[1], pr.STATIC_COLOR, pr.OBS_PALETTE[2]])
        r = run(PLOT, d)
        self.assertEqual(r.returncode, 0, r.stderr)

    def test_summary_table(self):
        out = os.path.join(self.tmp, "out", "summary.md")
        r = run(TABLE, "--out", out, *self.dirs)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(out) as f:
            text = f.read()
        rows = [l for l in text.splitlines() if l.startswith("|")][2:]  # drop header and separator
        self.assertEqual(len(rows), 2)
        self.assertEqual([l.split("|")[1].strip() for l in rows], ["moving_box_tvcbf", "moving_box_mpc"])
        self.assertIn("solved: 294, primal_infeasible: 6", rows[0])
        self.assertIn("summary_table.py --out", text)
        self.assertIn(rows[0], r.stdout)

    def test_missing_log_fails(self):
        os.remove(os.path.join(self.dirs[0], "log.csv"))
        r = run(PLOT, self.dirs[0])
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("log.csv", r.stderr)

    def test_malformed_log_fails(self):
        with open(os.path.join(self.dirs[1], "log.csv"), "a") as f:
            f.write("1,2,3\n")
        r = run(PLOT, self.dirs[1])
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("log.csv", r.stderr)

    def test_missing_summary_fails(self):
        os.remove(os.path.join(self.dirs[1], "summary.json"))
        r = run(TABLE, "--out", os.path.join(self.tmp, "s.md"), *self.dirs)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("summary.json", r.stderr)


    def test_summary_table_plant_and_empty_cells(self):
        t = lambda name: os.path.join(self.tmp, name)  # noqa: E731
        write_table_run(t("arm"), "fr3_board", arm=True, plant="kinematic")
        write_table_run(t("arm_mujoco"), "fr3_board", arm=True, plant="mujoco")
        write_table_run(t("arm_nogeo"), "fr3_two_boxes", arm=True, geometry=False,
                        scenario_yaml="plant: 'mujoco'  # quoted by hand\n")
        write_table_run(t("constant"), "circles_tvcbf", goal=False,
                        scenario_yaml='name: "circles_tvcbf"\nplant_substeps: 10\nrobot:\n  plant: "x"\n')
        write_table_run(t("nogeo"), "rectangle_tvcbf", geometry=False)
        dirs = self.dirs + [t("arm"), t("arm_mujoco"), t("arm_nogeo"), t("constant"), t("nogeo")]
        out = t("summary.md")
        r = run(TABLE, "--out", out, *dirs)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(out) as f:
            text = f.read()
        self.assertIn("| scenario | controller | plant | seed | collided | min_distance [m] | min_h_true "
                      "| goal_reached | max_abs_y [m] | step median [us] |", text)
        self.assertIn("|---|---|---|--:|:-:|--:|--:|:-:|--:|--:|--:|--:|---|---|\n", text)
        rows = table_rows(text)
        self.assertEqual(len(rows), 7)
        got = [(x["scenario"], x["plant"], x["goal_reached"], x["max_abs_y [m]"]) for x in rows]
        y0, y1 = ("%.3f" % self.runs[k]["max_abs_y"] for k in ("moving_box_tvcbf", "moving_box_mpc"))
        self.assertEqual(got, [
            ("moving_box_tvcbf", "kinematic", "no", y0),  # no scenario.yaml: kinematic; a goal, not reached
            ("moving_box_mpc", "kinematic", "no", y1),
            ("fr3_board", "kinematic", "", ""),  # arm: no goal, no planar max_abs_y
            ("fr3_board", "mujoco", "", ""),
            ("fr3_two_boxes", "mujoco", "no", ""),  # no geometry.json: arm by max_joint_deviation, goal unknown
            ("circles_tvcbf", "kinematic", "", "0.125"),  # constant reference: no goal; only top-level plant
            ("rectangle_tvcbf", "kinematic", "no", "0.125"),  # no geometry.json: today's yes/no
        ])
        self.assertEqual(rows[2]["seed"], "1")  # the other columns as before
        self.assertEqual(rows[2]["min_distance [m]"], "0.250")
        self.assertEqual(rows[2]["step median [us]"], "10.0")
        self.assertEqual(rows[2]["QP status counts"], "solved: 5")
        self.assertIn("| fr3_board | tvcbf | mujoco | 1 | no | 0.250 | 0.500 |  |  | 10.0 | 20.0 | 30.0 | solved: 5 "
                      "| ok: 5 |", r.stdout)

    def test_summary_table_goal_reached(self):
        d = os.path.join(self.tmp, "goal")
        write_table_run(d, "rectangle_tvcbf", plant="kinematic")
        with open(os.path.join(d, "summary.json")) as f:
            summary = json.load(f)
        summary.update(goal_reached=True, time_to_goal=3.5)
        with open(os.path.join(d, "summary.json"), "w") as f:
            json.dump(summary, f)
        r = run(TABLE, "--out", os.path.join(self.tmp, "s.md"), d)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(table_rows(r.stdout)[0]["goal_reached"], "yes")

    def test_malformed_scenario_yaml_fails(self):
        d = os.path.join(self.tmp, "arm")
        bad = ['plant: "mujoco\n', "plant:\n  type: mujoco\n", "plant: ~\n", 'plant: "a" b\n',
               'plant: "kinematic"\nplant: "mujoco"\n', "plant: [mujoco]\n", b"plant: \xff\n"]
        for text in bad:
            with self.subTest(text=text):
                write_table_run(d, "fr3_board", arm=True)
                with open(os.path.join(d, "scenario.yaml"), "wb") as f:
                    f.write(text if isinstance(text, bytes) else text.encode())
                r = run(TABLE, "--out", os.path.join(self.tmp, "s.md"), d)
                self.assertEqual(r.returncode, 1, r.stderr)
                self.assertIn("summary_table.py: error: %s" % os.path.join(d, "scenario.yaml"), r.stderr)
                self.assertNotIn("Traceback", r.stderr)

    def test_malformed_geometry_fails(self):
        d = os.path.join(self.tmp, "arm")
        bad = ["{", "[]", '{"goal": null, "robot": []}', '{"goal": null, "robot": {"type": 1}}',
               '{"goal": 3, "robot": {"type": "planar"}}']
        for text in bad:
            with self.subTest(text=text):
                write_table_run(d, "fr3_board", arm=True, plant="mujoco")
                with open(os.path.join(d, "geometry.json"), "w") as f:
                    f.write(text)
                r = run(TABLE, "--out", os.path.join(self.tmp, "s.md"), d)
                self.assertEqual(r.returncode, 1, r.stderr)
                self.assertIn("summary_table.py: error: %s" % os.path.join(d, "geometry.json"), r.stderr)
                self.assertNotIn("Traceback", r.stderr)


if __name__ == "__main__":
    unittest.main()
