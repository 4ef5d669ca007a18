#!/usr/bin/python3
"""Tests scripts/plot_arm.py (and plot_run.py's dispatch to it) on a synthetic arm run directory.

Run as: /usr/bin/python3 scripts/test/plot_arm_test.py

Writes an arm run directory in the `tvcbf run` format (two robot primitives, a capsule and a
sphere "hand", and one box obstacle that comes in from far away, touches the hand and leaves;
50 ticks) into a temporary directory and runs the scripts on it.
"""

import csv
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
PLOT_RUN = os.path.join(SCRIPTS, "plot_run.py")
PLOT_ARM = os.path.join(SCRIPTS, "plot_arm.py")
sys.path.insert(0, SCRIPTS)
import plot_arm  # noqa: E402

TICKS = 50
DT = 0.02
CAPSULE_R, CAPSULE_L = 0.08, 0.3
HAND_R = 0.1
BOX = np.array([0.3, 0.2, 0.1])  # full edge lengths
BOX_OFFSET = np.array([0.0, 0.0, 0.05])  # the box primitive in the obstacle frame
POSE = ("x", "y", "z", "qw", "qx", "qy", "qz")
NAMES = ("upper", "hand")
# A cube (half edge 0.08) with its corners cut (x + y + z <= 0.2 and the like): 24 vertices.
CUT_CUBE_A = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]] + \
    [[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
CUT_CUBE_B = [0.08] * 6 + [0.2] * 8
# A square pyramid, apex (0, 0, 0.1), base z = -0.05.
PYRAMID_A = [[0, 0, -1], [2, 0, 1], [-2, 0, 1], [0, 2, 1], [0, -2, 1]]
PYRAMID_B = [0.05, 0.1, 0.1, 0.1, 0.1]


def directions():
    return [np.array((a, b, c), dtype=float) / math.sqrt(a * a + b * b + c * c)
            for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1) if (a, b, c) != (0, 0, 0)]


def support(kind, d):
    if kind == "sphere":
        return HAND_R * d
    if kind == "capsule":
        return np.array([math.copysign(CAPSULE_L / 2, d[0]) if d[0] else 0.0, 0.0, 0.0]) + CAPSULE_R * d
    return np.sign(d) * BOX / 2


def quat_z(yaw):
    return [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]


def box_distance(p, centre):
    """Distance from point p to the axis-aligned box at centre (negative inside)."""
    q = np.abs(p - centre) - BOX / 2
    return float(np.linalg.norm(np.maximum(q, 0.0)) + min(q.max(), 0.0))


def write_arm_run(d, ticks=TICKS):
    os.makedirs(d, exist_ok=True)
    header = ["t"] + ["q%d" % i for i in range(7)] + ["qd%d" % i for i in range(7)]
    header += ["uref%d" % i for i in range(7)] + ["u%d" % i for i in range(7)]
    header += ["prim%d_%s" % (i, f) for i in range(2) for f in POSE]
    header += ["obs0_" + f for f in POSE] + ["obs0_est_" + f for f in POSE]
    header += ["obs0_est_vx", "obs0_est_vy", "obs0_est_vz", "obs0_meas_x", "obs0_meas_y", "obs0_meas_z"]
    pairs = ["r0_o0_p0", "r1_o0_p0"]
    header += ["h_ctrl_" + p for p in pairs] + ["h_true_" + p for p in pairs] + ["dist_" + p for p in pairs]
    header += ["step_us", "max_slack", "qp_status", "status"]
    rng = np.random.default_rng(3)
    rows, min_d = [], []
    for k in range(ticks):
        t = k * DT
        s = k / (ticks - 1)
        q = 0.4 * math.sin(math.pi * s)
        upper = np.array([0.0, 0.0, 0.5])
        hand = np.array([0.3 - 0.05 * s, 0.0, 0.7 - 0.05 * math.sin(math.pi * s)])
        # The box comes in from 2 m away (beyond the view window), grazes the hand mid-run, leaves.
        centre = np.array([0.3 + 1.7 * (2 * s - 1) ** 2, 0.0, 0.43])
        yaw = 0.3 * s
        obs = list(centre - BOX_OFFSET) + quat_z(yaw)  # obstacle frame; the box sits at +BOX_OFFSET
        est = [v + rng.normal(0, 0.01) for v in obs[:3]] + obs[3:]
        if k == 0:
            est = [float("nan")] * 7  # estimator not initialised yet
        d_hand = box_distance(hand, centre) - HAND_R
        d_upper = box_distance(upper + np.array([CAPSULE_L / 2, 0, 0]), centre) - CAPSULE_R
        dists = [d_upper, d_hand]
        h_true = [dd * (1.0 + abs(dd)) for dd in dists]
        h_ctrl = [h - 0.02 for h in h_true]
        row = [t] + [q] * 7 + [0.1] * 7 + [0.0] * 14
        row += list(upper) + quat_z(0.2) + list(hand) + [1.0, 0.0, 0.0, 0.0]
        row += obs + est + [-1.0, 0.0, 0.0] + list(centre + rng.normal(0, 0.01, 3))
        row += h_ctrl + h_true + dists + [40.0 + rng.random(), 0.0, "solved", "ok"]
        rows.append(row)
        min_d.append(min(dists))
    with open(os.path.join(d, "log.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    dirs = directions()
    prims = [dict(type="capsule", radius=CAPSULE_R, length=CAPSULE_L, name=NAMES[0], link="link3",
                  support_points=[support("capsule", u).tolist() for u in dirs]),
             dict(type="sphere", radius=HAND_R, name=NAMES[1], link="hand",
                  support_points=[support("sphere", u).tolist() for u in dirs])]
    box = dict(type="box", size=BOX.tolist(), support_points=[support("box", u).tolist() for u in dirs],
               position=BOX_OFFSET.tolist(), quaternion=[1.0, 0.0, 0.0, 0.0])
    geo = dict(scenario="synthetic_arm", controller="tvcbf", dt=DT, goal=None,
               robot=dict(type="arm", model="models/fr3/collision.yaml", primitives=prims),
               obstacles=[dict(name="crate", primitives=[box])], pairs=pairs, h_ctrl=pairs)
    with open(os.path.join(d, "geometry.json"), "w") as f:
        json.dump(geo, f)
    summ = dict(scenario="synthetic_arm", controller="tvcbf", seed=1, collided=bool(min(min_d) < 0),
                min_distance=min(min_d), ticks=ticks, max_joint_deviation=0.4,
                min_h_true_per_primitive={n: 0.0 for n in NAMES}, min_distance_per_obstacle={"crate": min(min_d)})
    with open(os.path.join(d, "summary.json"), "w") as f:
        json.dump(summ, f)
    return int(np.argmin(min_d))


def run(*args):
    return subprocess.run([sys.executable] + list(args), capture_output=True, text=True, timeout=120)


def drop_column(d, name):
    path = os.path.join(d, "log.csv")
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    i = rows[0].index(name)
    with open(path, "w", newline="") as f:
        csv.writer(f).writerows([r[:i] + r[i + 1:] for r in rows])


def assert_nonblank_png(test, path):
    test.assertTrue(os.path.isfile(path), path)
    img = mpimg.imread(path)
    test.assertGreater(img.shape[0], 100, path)
    test.assertGreater(img.shape[1], 100, path)
    rgb = img[..., :3]
    non_white = np.mean(np.any(rgb < 0.95, axis=2))
    test.assertGreater(non_white, 0.01, "%s looks blank" % path)
    test.assertGreater(float(rgb.std()), 0.02, "%s looks blank" % path)


class PlotArmTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="plot_arm_test_")
        cls.base = os.path.join(cls.tmp, "base")
        cls.k_min = write_arm_run(cls.base)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def copy(self, name):
        d = os.path.join(self.tmp, name)
        shutil.copytree(self.base, d)
        return d

    def test_plot_run_dispatches_to_arm(self):
        d = self.copy("dispatch")
        r = run(PLOT_RUN, d)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("wrote", r.stdout)
        for name in ("h.png", "distance.png", "snapshots.png"):
            assert_nonblank_png(self, os.path.join(d, name))

    def test_plot_arm_directly(self):
        d = self.copy("direct")
        r = run(PLOT_ARM, d)
        self.assertEqual(r.returncode, 0, r.stderr)
        for name in ("h.png", "distance.png", "snapshots.png"):
            assert_nonblank_png(self, os.path.join(d, name))

    def test_missing_column_names_log(self):
        for col in ("dist_r1_o0_p0", "prim1_qz", "obs0_est_x"):
            d = self.copy("missing_" + col)
            drop_column(d, col)
            r = run(PLOT_RUN, d)
            self.assertNotEqual(r.returncode, 0, col)
            self.assertIn(os.path.join(d, "log.csv"), r.stderr, col)
            self.assertIn(col, r.stderr)
            self.assertFalse(os.path.exists(os.path.join(d, "h.png")), col)

    def test_bad_geometry_names_geometry(self):
        d = self.copy("bad_geometry")
        path = os.path.join(d, "geometry.json")
        with open(path) as f:
            geo = json.load(f)
        del geo["obstacles"][0]["primitives"][0]["size"]
        with open(path, "w") as f:
            json.dump(geo, f)
        r = run(PLOT_RUN, d)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn(path, r.stderr)

    def test_not_arm_goes_planar(self):
        d = self.copy("not_arm")
        path = os.path.join(d, "geometry.json")
        with open(path) as f:
            geo = json.load(f)
        geo["robot"]["type"] = "planar"
        with open(path, "w") as f:
            json.dump(geo, f)
        self.assertFalse(plot_arm.is_arm_run(d))
        r = run(PLOT_RUN, d)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("robot_x", r.stderr)  # the planar loader's complaint

    def test_other_dirs_still_plotted_after_a_failure(self):
        bad = self.copy("bad_then_good")
        drop_column(bad, "t")
        good = self.copy("good_after_bad")
        r = run(PLOT_RUN, bad, good)
        self.assertEqual(r.returncode, 1)
        self.assertIn(os.path.join(bad, "log.csv"), r.stderr)
        assert_nonblank_png(self, os.path.join(good, "snapshots.png"))

    def test_snapshot_ticks_and_view_window(self):
        runinfo = plot_arm.load_run(self.base)
        ticks = plot_arm.snapshot_ticks(runinfo)
        self.assertEqual(len(ticks), 6)
        self.assertIn(self.k_min, ticks)
        self.assertEqual((ticks[0], ticks[-1]), (0, TICKS - 1))
        lo, hi = plot_arm.view_window(runinfo)
        # The box starts 2 m out: its positions are clipped to the robot's bbox + OBSTACLE_REACH.
        robot_hi_x = 0.3 + HAND_R
        self.assertLessEqual(hi[0], robot_hi_x + plot_arm.OBSTACLE_REACH + plot_arm.VIEW_PAD + 1e-9)
        self.assertGreater(hi[0], robot_hi_x + 0.3)
        self.assertLessEqual(lo[2], 0.43 - BOX[2] / 2 + 1e-9)  # the box's bottom at the encounter is in view
        self.assertTrue(np.all(hi > lo))

    def test_geometry_helpers(self):
        R = plot_arm.rotation([0.0, 0.0, 0.0, 1.0])  # 180 deg about z
        np.testing.assert_allclose(R @ [1.0, 2.0, 3.0], [-1.0, -2.0, 3.0], atol=1e-12)
        self.assertIsNone(plot_arm.rotation([0.0, 0.0, 0.0, 0.0]))
        faces = plot_arm.capsule_faces(CAPSULE_R, CAPSULE_L)
        r = np.linalg.norm(faces[..., 1:], axis=-1)
        self.assertAlmostEqual(float(np.abs(faces[..., 0]).max()), CAPSULE_L / 2 + CAPSULE_R)
        self.assertAlmostEqual(float(r.max()), CAPSULE_R)
        self.assertEqual(len(plot_arm.polyhedron_edges(plot_arm.box_faces(BOX))), 12)
        sq = np.array([[-1.0, -1, 0], [2, -1, 0], [2, 1, 0], [-1, 1, 0]])
        clipped = plot_arm.clip_polygon(sq, np.array([0.0, -5, -5]), np.array([1.0, 5, 5]))
        np.testing.assert_allclose(clipped[:, 0].min(), 0.0)
        np.testing.assert_allclose(clipped[:, 0].max(), 1.0)
        self.assertIsNone(plot_arm.clip_polygon(sq + [10, 0, 0], np.zeros(3) - 5, np.zeros(3) + 5))
        segs = plot_arm.clip_segments(np.array([[[-2.0, 0, 0], [2, 0, 0]], [[9, 9, 9], [9, 9, 8]]]),
                                      np.array([-1.0, -1, -1]), np.array([1.0, 1, 1]))
        np.testing.assert_allclose(segs, [[[-1.0, 0, 0], [1, 0, 0]]])

    def test_polytope_helpers(self):
        # A cube with its corners cut: 14 planes, 24 vertices, 14 faces (6 octagons, 8 triangles), 36 edges.
        v = plot_arm.polytope_vertices(CUT_CUBE_A, CUT_CUBE_B)
        self.assertEqual(v.shape, (24, 3))
        self.assertTrue(np.all(v @ np.array(CUT_CUBE_A, dtype=float).T <= np.array(CUT_CUBE_B) + 1e-12))
        for faces in (plot_arm.hull_faces(v, CUT_CUBE_A, CUT_CUBE_B), plot_arm.hull_faces(v)):
            self.assertEqual(faces.shape, (14, 8, 3))
            self.assertEqual(len(plot_arm.polyhedron_edges(faces)), 36)
        # A square pyramid: four planes meet at the apex, counted once.
        v = plot_arm.polytope_vertices(PYRAMID_A, PYRAMID_B)
        self.assertEqual(len(v), 5)
        np.testing.assert_allclose(v[np.argmax(v[:, 2])], [0.0, 0.0, 0.1], atol=1e-12)
        self.assertEqual(len(plot_arm.polyhedron_edges(plot_arm.hull_faces(v, PYRAMID_A, PYRAMID_B))), 8)
        # Unbounded (no -z plane): fewer than 4 vertices.
        self.assertLess(len(plot_arm.polytope_vertices(PYRAMID_A[1:], PYRAMID_B[1:])), 4)
        # A polytope with support points only: the hull through them. A box's support points include
        # face centres and edge midpoints; the faces are its 6 rectangles all the same.
        pts = [support("box", u).tolist() for u in directions()]
        s = plot_arm.parse_shape(dict(type="polytope", support_points=pts), "g.json", "p")
        self.assertEqual(s["faces"].shape, (6, 4, 3))
        self.assertEqual(len(s["edges"]), 12)
        self.assertAlmostEqual(s["reach"], float(np.linalg.norm(BOX / 2)))
        # Cone (apex at -3h/4 on body x, base radius h tan(half_angle) at +h/4) and ellipsoids.
        s = plot_arm.parse_shape(dict(type="cone", height=0.2, half_angle=0.4), "g.json", "p")
        x = s["faces"][..., 0]
        self.assertAlmostEqual(float(x.min()), -0.15)
        self.assertAlmostEqual(float(x.max()), 0.05)
        self.assertAlmostEqual(float(np.linalg.norm(s["faces"][..., 1:], axis=-1).max()), 0.2 * math.tan(0.4))
        for p in (dict(type="ellipsoid", semi_axes=[0.1, 0.06, 0.04]),
                  dict(type="ellipsoid", P=[[100.0, 0, 0], [0, 1 / 0.06 ** 2, 0], [0, 0, 1 / 0.04 ** 2]])):
            f = plot_arm.parse_shape(p, "g.json", "p")["faces"].reshape(-1, 3)
            np.testing.assert_allclose(np.abs(f).max(axis=0), [0.1, 0.06, 0.04], rtol=1e-9)
        for bad in (dict(type="polytope", A=PYRAMID_A[1:], b=PYRAMID_B[1:]),
                    dict(type="polytope", A=PYRAMID_A, b=PYRAMID_B[1:]),
                    dict(type="polytope", vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0]]),
                    dict(type="cone", height=0.2, half_angle=2.0),
                    dict(type="ellipsoid", P=[[1.0, 0, 0], [0, -1, 0], [0, 0, 1]])):
            with self.assertRaises(plot_arm.InputError, msg=str(bad)):
                plot_arm.parse_shape(bad, "g.json", "p")

    def test_polytopes_and_other_shapes_drawn(self):
        # The obstacle carries every shape that is drawn from its parameters (no support points).
        d = self.copy("shapes")
        path = os.path.join(d, "geometry.json")
        with open(path) as f:
            geo = json.load(f)
        geo["obstacles"][0]["primitives"] += [
            dict(type="polytope", A=CUT_CUBE_A, b=CUT_CUBE_B, position=[0.0, 0.0, 0.2]),
            dict(type="polytope", A=PYRAMID_A, b=PYRAMID_B, position=[0.1, 0.0, 0.2], quaternion=quat_z(0.3)),
            dict(type="polytope", vertices=[[0, 0, 0.1], [0.1, 0, -0.05], [-0.05, 0.09, -0.05], [-0.05, -0.09, -0.05]],
                 position=[-0.1, 0.0, 0.2]),
            dict(type="cone", height=0.2, half_angle=0.4, position=[0.0, 0.1, 0.2]),
            dict(type="ellipsoid", P=[[100.0, 0, 0], [0, 400, 0], [0, 0, 900]], position=[0.0, -0.1, 0.2])]
        geo["robot"]["primitives"][1] = dict(type="polytope", A=CUT_CUBE_A, b=CUT_CUBE_B, name=NAMES[1], link="hand")
        with open(path, "w") as f:
            json.dump(geo, f)
        runinfo = plot_arm.load_run(d)
        self.assertEqual([s["type"] for s in runinfo["obstacles"][0]["prims"]],
                         ["box", "polytope", "polytope", "polytope", "cone", "ellipsoid"])
        self.assertEqual(runinfo["prims"][1]["faces"].shape, (14, 8, 3))
        r = run(PLOT_ARM, d)
        self.assertEqual(r.returncode, 0, r.stderr)
        assert_nonblank_png(self, os.path.join(d, "snapshots.png"))
        # An empty polytope (a corner cut beyond the opposite corner): an error naming geometry.json.
        geo["obstacles"][0]["primitives"][1]["b"] = CUT_CUBE_B[:-1] + [-1.0]
        with open(path, "w") as f:
            json.dump(geo, f)
        r = run(PLOT_ARM, d)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn(path, r.stderr)
        self.assertIn("polytope", r.stderr)


if __name__ == "__main__":
    unittest.main()
