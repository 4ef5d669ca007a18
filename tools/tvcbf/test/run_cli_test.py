#!/usr/bin/env python3
"""`tvcbf run` end to end through the built tool: output files and their
contract (docs/scenarios.md), --seed / --set, exit codes and error messages,
and the paper's moving-circles claim (TVCBF safe, static CBF collides).

usage: run_cli_test.py path/to/tvcbf path/to/source_dir
"""
import csv
import json
import os
import subprocess
import sys
import unittest

from cli_test_support import TempDirTestCase

TOOL = None
SRC = None

SUMMARY_KEYS = ["scenario", "controller", "seed", "collided", "min_distance", "min_h_true", "goal_reached",
                "max_abs_y", "step_time_us", "qp_status_counts"]


def run(*args):
    return subprocess.run([TOOL, "run", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=300)


def load_json(path):
    with open(path) as f:
        return json.load(f)


def load_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def scenario(name):
    return os.path.join(SRC, "scenarios", name + ".yaml")


class RunCommand(TempDirTestCase):

    def test_outputs_and_summary_contract(self):
        d = self.out("circles")
        r = run(scenario("circles_tvcbf"), "--out", d)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("circles_tvcbf (tvcbf, seed 1): safe", r.stdout)
        for f in ("log.csv", "summary.json", "geometry.json", "scenario.yaml"):
            self.assertTrue(os.path.isfile(os.path.join(d, f)), f)
        s = load_json(os.path.join(d, "summary.json"))
        for k in SUMMARY_KEYS:
            self.assertIn(k, s)
        self.assertEqual(set(s["step_time_us"]), {"median", "p99", "max"})
        self.assertFalse(s["goal_reached"])  # the circles runs have no goal
        rows = load_csv(os.path.join(d, "log.csv"))
        self.assertEqual(len(rows), s["ticks"])
        self.assertEqual(sum(s["qp_status_counts"].values()), s["ticks"])
        for col in ("t", "robot_x", "robot_y", "uref_x", "u_x", "obs0_x", "obs0_est_x", "obs0_qw", "h_ctrl_r0_o0_p0",
                    "h_true_r0_o0_p0", "dist_r0_o0_p0", "step_us", "qp_status", "status"):
            self.assertIn(col, rows[0])
        # The summary's minima are the log's.
        self.assertAlmostEqual(min(float(x["h_true_r0_o0_p0"]) for x in rows), s["min_h_true"], places=6)
        self.assertLessEqual(s["min_distance"], min(float(x["dist_r0_o0_p0"]) for x in rows) + 1e-9)
        # max_abs_y: largest lateral deviation from the start line y = -0.5.
        self.assertAlmostEqual(max(abs(float(x["robot_y"]) + 0.5) for x in rows), s["max_abs_y"], places=6)
        # With U = {u_x >= 0} the command never goes backwards.
        self.assertGreaterEqual(min(float(x["u_x"]) for x in rows), -1e-9)

    def test_geometry_names_pairs_and_static_obstacles(self):
        """geometry.json: every obstacle says whether it is static (motion type static, or no velocity), and
        pair_labels, parallel to pairs, names each pair by its robot primitive and obstacle."""
        d = self.out("walls")
        r = run(scenario("walls_spinning_planar"), "--out", d, "--quiet")
        self.assertEqual(r.returncode, 0, r.stderr)
        g = load_json(os.path.join(d, "geometry.json"))
        self.assertEqual([(o["name"], o["static"]) for o in g["obstacles"]],
                         [("wall_north", True), ("wall_south", True), ("spinner", False)])
        self.assertEqual(len(g["pair_labels"]), len(g["pairs"]))
        self.assertEqual(g["pairs"][4], "r1_o1_p0")
        self.assertEqual(g["pair_labels"][4], "r1 x wall_south")
        d2 = self.out("circles_geometry")
        self.assertEqual(run(scenario("circles_tvcbf"), "--out", d2, "--quiet").returncode, 0)
        g2 = load_json(os.path.join(d2, "geometry.json"))
        self.assertEqual(g2["pair_labels"], ["robot x " + g2["obstacles"][0]["name"]])
        self.assertFalse(g2["obstacles"][0]["static"])

    def test_static_cbf_collides_tvcbf_does_not(self):
        res = {}
        for name in ("circles_tvcbf", "circles_static"):
            d = self.out(name)
            r = run(scenario(name), "--out", d, "--quiet")
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(r.stdout, "")
            res[name] = load_json(os.path.join(d, "summary.json"))
        self.assertFalse(res["circles_tvcbf"]["collided"])
        self.assertGreater(res["circles_tvcbf"]["min_distance"], 0)
        self.assertTrue(res["circles_static"]["collided"])
        self.assertEqual(res["circles_static"]["controller"], "static_cbf")

    def test_seed_and_set(self):
        a, b = self.out("a"), self.out("b")
        self.assertEqual(run(scenario("circles_noise_aware"), "--out", a, "--seed", "7", "--quiet").returncode, 0)
        r = run(scenario("circles_noise_aware"), "--out", b, "--quiet", "--set", "controller.k=0",
                "--set", "obstacles.0.motion.velocity=[-6, 0, 0]", "--set", "duration=1.0")
        self.assertEqual(r.returncode, 0, r.stderr)
        sa = load_json(os.path.join(a, "summary.json"))
        self.assertEqual(sa["seed"], 7)
        with open(os.path.join(b, "scenario.yaml")) as f:
            resolved = f.read()
        self.assertIn("k: 0", resolved)
        self.assertIn("velocity: [-6, 0, 0]", resolved)
        # The resolved file repeats the run exactly (infinite input bounds included).
        c = self.out("c")
        r = run(os.path.join(b, "scenario.yaml"), "--out", c, "--quiet")
        self.assertEqual(r.returncode, 0, r.stderr)
        rb, rc = load_csv(os.path.join(b, "log.csv")), load_csv(os.path.join(c, "log.csv"))
        self.assertEqual(len(rb), len(rc))
        for x, y in zip(rb, rc):
            x.pop("step_us"), y.pop("step_us")
            self.assertEqual(x, y)
        rows = load_csv(os.path.join(b, "log.csv"))
        self.assertEqual(len(rows), 101)  # 1 s at 10 ms, both ends
        # The obstacle moves at the overridden speed.
        self.assertAlmostEqual(float(rows[100]["obs0_x"]), 5.0 - 6.0, places=6)

    def test_bad_input_exit_codes_and_messages(self):
        cases = [
            (["--set", "controller.k=-1"], "controller.k must be finite and >= 0, got -1"),
            (["--set", "obstacles.0.motion.velocity=[1]"], "obstacles.0.motion.velocity must have 3 entries, got 1"),
            (["--set", "controller"], "expected path=value"),
            (["--set", "robot.primitives.0.radius=0"], "robot.primitives.0.radius must be finite and > 0, got 0"),
        ]
        for extra, msg in cases:
            r = run(scenario("circles_tvcbf"), "--out", self.out("bad"), *extra)
            self.assertEqual(r.returncode, 2, (extra, r.stderr))
            self.assertIn(scenario("circles_tvcbf") + ": ", r.stderr)
            self.assertIn(msg, r.stderr)
        r = run(os.path.join(self.tmp.name, "missing.yaml"), "--out", self.out("bad"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("missing.yaml: cannot open the file", r.stderr)
        bad = os.path.join(self.tmp.name, "bad.yaml")
        with open(bad, "w") as f:
            f.write("name: bad\nrobot: {start: [0, 0, 0], primitives: [{type: sphere, radius: 0.5}]}\nduration: -1\n")
        r = run(bad, "--out", self.out("bad"))
        self.assertEqual(r.returncode, 2)
        self.assertIn(bad + ": duration must be finite and > 0, got -1", r.stderr)
        # An --out that cannot be a directory.
        blocker = os.path.join(self.tmp.name, "file")
        open(blocker, "w").close()
        r = run(scenario("circles_tvcbf"), "--out", os.path.join(blocker, "sub"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("cannot create the directory", r.stderr)
        # Missing required arguments: CLI11 usage error.
        self.assertNotEqual(run(scenario("circles_tvcbf")).returncode, 0)


if __name__ == "__main__":
    TOOL, SRC = sys.argv[1], sys.argv[2]
    del sys.argv[1:3]
    unittest.main(verbosity=2)
