#!/usr/bin/env python3
"""`tvcbf sweep` and `tvcbf sweep merge` end to end through the built tool
(docs/cluster.md): every run equals `tvcbf run FILE --seed s --set ...`,
sweep.csv against runs.jsonl (Wilson intervals recomputed here), shards
merged == the unsharded sweep, --shard slurm from the environment, --resume
after a cut runs.jsonl, and the errors (bad grid paths and values, an empty
grid, zero seeds, merging different or incomplete sweeps).

usage: sweep_cli_test.py path/to/tvcbf path/to/source_dir
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

TOOL = None
SRC = None


def scenario(name):
    return os.path.join(SRC, "scenarios", name + ".yaml")


def sweep(*args, env=None):
    return subprocess.run([TOOL, "sweep", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          timeout=600, env=env)


def runs(d):
    with open(os.path.join(d, "runs.jsonl")) as f:
        return [json.loads(line) for line in f if line.strip()]


def untimed(rs):
    """Runs without the measured step times (the only field that differs between two runs of a seed)."""
    return [{k: v for k, v in r.items() if k != "step_time_us"} for r in rs]


def points_of(d):
    with open(os.path.join(d, "points.jsonl")) as f:
        return [json.loads(line) for line in f if line.strip()]


def untimed_quantiles(q):
    return {k: v for k, v in q.items() if not k.startswith("step_time_us")}


def untimed_points(d):
    return [dict(p, statistics=dict(p["statistics"], quantiles=untimed_quantiles(p["statistics"]["quantiles"])))
            for p in points_of(d)]


def read(path):
    with open(path) as f:
        return f.read()


def csv_rows(d):
    with open(os.path.join(d, "sweep.csv")) as f:
        return list(csv.DictReader(f))


def untimed_csv(d):
    return [{k: v for k, v in r.items() if not k.startswith("step_time_us")} for r in csv_rows(d)]


def wilson(k, n, z=1.96):
    p = k / n
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, c - h), min(1.0, c + h)


GRID = ["--grid", "controller.k=0,1", "--grid", "sensor.noise_std=0.5,1.0"]


class Sweep(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.full = os.path.join(cls.tmp.name, "full")
        r = sweep(scenario("circles_noise_aware"), *GRID, "--seeds", "4", "--out", cls.full, "--threads", "2",
                  "--set", "duration=3.0")
        assert r.returncode == 0, r.stderr
        cls.stdout = r.stdout

    def test_every_run_is_tvcbf_run(self):
        rs = runs(self.full)
        self.assertEqual(len(rs), 16)
        self.assertEqual([(r["point"], r["seed"]) for r in rs], [(p, s) for p in range(4) for s in range(1, 5)])
        for r in (rs[0], rs[6], rs[15]):
            out = os.path.join(self.tmp.name, "run%d_%d" % (r["point"], r["seed"]))
            sets = ["--set", "duration=3.0"]
            for path, value in r["grid"].items():
                sets += ["--set", path + "=" + value]
            p = subprocess.run([TOOL, "run", scenario("circles_noise_aware"), "--out", out, "--seed", str(r["seed"]),
                                "--quiet", *sets], capture_output=True, text=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            with open(os.path.join(out, "summary.json")) as f:
                s = json.load(f)
            mine = {k: v for k, v in r.items() if k not in ("point", "grid", "step_time_us")}
            s.pop("step_time_us")
            self.assertEqual(mine, s)

    def test_csv_matches_runs(self):
        rows = csv_rows(self.full)
        self.assertEqual([(r["controller.k"], r["sensor.noise_std"]) for r in rows],
                         [("0", "0.5"), ("0", "1.0"), ("1", "0.5"), ("1", "1.0")])
        rs = runs(self.full)
        for p, row in enumerate(rows):
            mine = [r for r in rs if r["point"] == p]
            k = sum(r["collided"] for r in mine)
            self.assertEqual(int(row["runs"]), 4)
            self.assertEqual(int(row["failed"]), 0)
            self.assertEqual(int(row["collisions"]), k)
            lo, hi = wilson(k, 4)
            self.assertAlmostEqual(float(row["collision_ci95_lo"]), lo, places=7)
            self.assertAlmostEqual(float(row["collision_ci95_hi"]), hi, places=7)
            d = sorted(r["min_distance"] for r in mine)
            self.assertAlmostEqual(float(row["min_distance_min"]), d[0], places=7)
            self.assertAlmostEqual(float(row["min_distance_median"]), 0.5 * (d[1] + d[2]), places=7)
        self.assertIn("4 grid points x 4 seeds: 16 runs", self.stdout)

    def test_points_equal_tvcbf_batch(self):
        """points.jsonl holds, per grid point, the statistics `tvcbf batch --set` writes to batch.json."""
        points = points_of(self.full)
        self.assertEqual([p["point"] for p in points], [0, 1, 2, 3])
        self.assertEqual(points[2]["grid"], {"controller.k": "1", "sensor.noise_std": "0.5"})
        out = os.path.join(self.tmp.name, "batch_k1")
        r = subprocess.run([TOOL, "batch", scenario("circles_noise_aware"), "--seeds", "4", "--out", out, "--quiet",
                            "--set", "duration=3.0", "--set", "controller.k=1", "--set", "sensor.noise_std=0.5"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=600)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(out, "batch.json")) as f:
            b = json.load(f)
        s = points[2]["statistics"]
        self.assertEqual(points[2]["failed"], 0)
        for key in s:
            if key != "quantiles":
                self.assertEqual(s[key], b[key], key)
        self.assertEqual(untimed_quantiles(s["quantiles"]), untimed_quantiles(b["quantiles"]))
        self.assertIn("min_distance", s["quantiles"])

    def test_shards_merged_equal_the_unsharded_sweep(self):
        dirs = []
        for i in range(3):
            d = os.path.join(self.tmp.name, "shard%d" % i)
            r = sweep(scenario("circles_noise_aware"), *GRID, "--seeds", "4", "--out", d, "--shard", "%d/3" % i,
                      "--set", "duration=3.0", "--quiet")
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual([(x["point"] * 4 + x["seed"] - 1) % 3 for x in runs(d)], [i] * len(runs(d)))
            dirs.append(d)
        merged = os.path.join(self.tmp.name, "merged")
        r = sweep("merge", *dirs, "--out", merged)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(read(os.path.join(merged, "sweep.json")), read(os.path.join(self.full, "sweep.json")))
        self.assertEqual(untimed(runs(merged)), untimed(runs(self.full)))
        self.assertEqual(untimed_csv(merged), untimed_csv(self.full))
        self.assertEqual(untimed_points(merged), untimed_points(self.full))
        # Incomplete, duplicated or foreign shards are refused.
        r = sweep("merge", dirs[0], dirs[1], "--out", os.path.join(self.tmp.name, "m2"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("the shards hold", r.stderr)
        r = sweep("merge", dirs[0], dirs[0], dirs[1], dirs[2], "--out", os.path.join(self.tmp.name, "m3"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("in more than one shard", r.stderr)
        other = os.path.join(self.tmp.name, "other")
        self.assertEqual(sweep(scenario("circles_noise_aware"), "--grid", "controller.k=0,2", "--grid",
                               "sensor.noise_std=0.5,1.0", "--seeds", "4", "--out", other, "--set", "duration=3.0",
                               "--quiet").returncode, 0)
        r = sweep("merge", dirs[0], other, "--out", os.path.join(self.tmp.name, "m4"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("different sweep", r.stderr)

    def test_slurm_shard(self):
        env = dict(os.environ, SLURM_ARRAY_TASK_ID="1", SLURM_ARRAY_TASK_COUNT="3")
        d = os.path.join(self.tmp.name, "slurm")
        r = sweep(scenario("circles_noise_aware"), *GRID, "--seeds", "4", "--out", d, "--shard", "slurm",
                  "--set", "duration=3.0", "--quiet", env=env)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(d, "sweep.json")) as f:
            self.assertEqual(json.load(f)["shard"], "1/3")
        env = {k: v for k, v in os.environ.items() if not k.startswith("SLURM_")}
        r = sweep(scenario("circles_noise_aware"), *GRID, "--seeds", "4", "--out", d, "--shard", "slurm", env=env)
        self.assertEqual(r.returncode, 2)
        self.assertIn("SLURM_ARRAY_TASK_ID is not set", r.stderr)

    def test_resume_after_a_cut(self):
        d = os.path.join(self.tmp.name, "resume")
        args = [scenario("circles_noise_aware"), *GRID, "--seeds", "4", "--out", d, "--set", "duration=3.0"]
        self.assertEqual(sweep(*args, "--quiet").returncode, 0)
        lines = read(os.path.join(d, "runs.jsonl")).splitlines(True)
        with open(os.path.join(d, "runs.jsonl"), "w") as f:
            f.write("".join(lines[:9]) + lines[9][:40])  # a kill in the middle of a line
        r = sweep(*args, "--resume")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("16 runs (7 this time", r.stdout)
        self.assertEqual(untimed(runs(d)), untimed(runs(self.full)))
        self.assertEqual(read(os.path.join(d, "sweep.json")), read(os.path.join(self.full, "sweep.json")))
        # A different sweep in the directory is not resumed.
        r = sweep(scenario("circles_noise_aware"), "--grid", "controller.k=0,3", "--seeds", "4", "--out", d, "--resume")
        self.assertEqual(r.returncode, 2)
        self.assertIn("different sweep", r.stderr)

    def test_errors_name_the_field(self):
        out = os.path.join(self.tmp.name, "bad")
        cases = [
            (["--grid", "controller.kk=0,1", "--seeds", "2"], 'controller has unknown key "kk"'),
            (["--grid", "controller.k=0,-1", "--seeds", "2"], "controller.k must be finite and >= 0, got -1"),
            (["--grid", "controller.k=0,-1", "--seeds", "2"], "grid point controller.k=-1: "),
            (["--grid", "controller.k=", "--seeds", "2"], "--grid controller.k=: empty value"),
            (["--grid", "controller.k=0,1", "--seeds", "0"], "--seeds must be an integer >= 1, got 0"),
            (["--seeds", "2"], "at least one --grid"),
            (["--grid", "controller.k=0", "--grid", "controller.k=1", "--seeds", "2"], "is given twice"),
            (["--grid", "robot.u_max=[1, 1],[2", "--seeds", "2"], "unbalanced"),
        ]
        for extra, message in cases:
            r = sweep(scenario("circles_noise_aware"), "--out", out, *extra)
            self.assertEqual(r.returncode, 2, (extra, r.stderr))
            self.assertIn(message, r.stderr, extra)

    def test_figures(self):
        """scripts/plot_sweep.py: one figure per grid axis."""
        figs = os.path.join(self.tmp.name, "figs")
        p = subprocess.run([sys.executable, os.path.join(SRC, "scripts", "plot_sweep.py"), self.full, "--out", figs],
                           capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        for axis in ("controller_k", "sensor_noise_std"):
            f = os.path.join(figs, "sweep_%s.png" % axis)
            self.assertGreater(os.path.getsize(f), 10000)
            with open(f, "rb") as fh:
                self.assertEqual(fh.read(8), b"\x89PNG\r\n\x1a\n")
        p = subprocess.run([sys.executable, os.path.join(SRC, "scripts", "plot_sweep.py"), self.tmp.name],
                           capture_output=True, text=True)
        self.assertNotEqual(p.returncode, 0)
        self.assertIn("not a sweep directory", p.stderr)

    def test_bracketed_values(self):
        d = os.path.join(self.tmp.name, "vec")
        r = sweep(scenario("circles_limits_inflated"), "--grid", "robot.u_max=[1.0, 1.0],[2.0, 2.0]", "--seeds", "1",
                  "--out", d, "--set", "duration=1.0", "--quiet")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual([x["grid"]["robot.u_max"] for x in runs(d)], ["[1.0, 1.0]", "[2.0, 2.0]"])


if __name__ == "__main__":
    TOOL, SRC = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    unittest.main(argv=sys.argv[:1])
