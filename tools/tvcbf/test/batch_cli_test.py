#!/usr/bin/env python3
"""`tvcbf batch` and `tvcbf batch merge` end to end through the built tool
(docs/cli.md, "tvcbf batch"): batch.json against runs.jsonl, determinism
across thread counts, shards merged == the unsharded batch, the Wilson
interval against an independent implementation, progress output, partial
results of a killed batch, exit codes and error messages.

usage: batch_cli_test.py path/to/tvcbf path/to/source_dir
"""
import json
import math
import os
import pty
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

TOOL = None
SRC = None

QUANTILE_LEVELS = [("min", 0.0), ("p01", 0.01), ("p05", 0.05), ("p25", 0.25), ("median", 0.5), ("p75", 0.75),
                   ("p95", 0.95), ("p99", 0.99), ("max", 1.0)]
BATCH_KEYS = ["scenario", "description", "controller", "file", "overrides", "seeds", "shard", "runs", "collisions",
              "collision_rate", "collision_rate_ci95", "goal_reached_rate", "relaxed_tick_fraction_mean",
              "fallback_tick_fraction_mean", "unsafe_runs", "unsafe_rate", "unsafe_rate_ci95",
              "unsafe_tick_fraction_mean", "mahalanobis_coverage_mean", "quantiles", "collided_seeds", "wall_time_s", "threads"]
TIMING_QUANTILES = ("step_time_us_median", "step_time_us_p99")
# What differs between two batches of the same seeds: timing, and how they were run.
RUN_FIELDS = ("wall_time_s", "threads", "merged_from")
PROGRESS_LINE = re.compile(r"^batch: (\d+)/(\d+) runs, \d+\.\d runs/s, (\d+ s|\d+ min|\d+\.\d h|\?) left$")


def strict_loads(text):
    """json.loads that rejects NaN / Infinity (Python accepts them by default)."""
    def bad(name):
        raise ValueError("non-standard JSON constant " + name)
    return json.loads(text, parse_constant=bad)


def load_json(path):
    with open(path) as f:
        return strict_loads(f.read())


def load_runs(d):
    with open(os.path.join(d, "runs.jsonl")) as f:
        return [strict_loads(line) for line in f if line.strip()]


def scenario(name):
    return os.path.join(SRC, "scenarios", name + ".yaml")


def batch(*args, timeout=600):
    return subprocess.run([TOOL, "batch", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          timeout=timeout)


def without_timing_run(r):
    r = dict(r)
    r.pop("step_time_us")
    return r


def without_timing_batch(b):
    b = {k: v for k, v in b.items() if k not in RUN_FIELDS}
    b["quantiles"] = {k: v for k, v in b["quantiles"].items() if k not in TIMING_QUANTILES}
    return b


def wilson(k, n, z=1.96):
    """The Wilson score interval, written out from the formula."""
    p = k / n
    center = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, center - half), min(1.0, center + half)


def quantile(sorted_values, q):
    """Linear interpolation between order statistics (numpy's default)."""
    h = (len(sorted_values) - 1) * q
    i = math.floor(h)
    if i + 1 >= len(sorted_values):
        return sorted_values[-1]
    return sorted_values[i] + (h - i) * (sorted_values[i + 1] - sorted_values[i])


class BatchTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.base = ["--seeds", "20", "--set", "duration=3.0"]
        cls.results = {}
        # The 20-seed batch on 2 threads, the same on 1 thread, and its shards.
        cls.results["two"] = cls.make("two", scenario("circles_noise_unaware"), *cls.base, "--threads", "2")
        cls.results["one"] = cls.make("one", scenario("circles_noise_unaware"), *cls.base, "--threads", "1")
        # A batch with some collisions (noise of 3 m), unsharded and in 3 shards.
        noisy = [scenario("circles_noise_unaware"), *cls.base, "--set", "sensor.noise_std=3.0"]
        cls.results["noisy"] = cls.make("noisy", *noisy, "--threads", "2")
        for i in range(3):
            cls.results["noisy%d" % i] = cls.make("noisy%d" % i, *noisy, "--shard", "%d/3" % i)
            cls.results["plain%d" % i] = cls.make("plain%d" % i, scenario("circles_noise_unaware"), *cls.base,
                                                  "--shard", "%d/3" % i, "--quiet")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    @classmethod
    def dir(cls, name):
        return os.path.join(cls.tmp.name, name)

    @classmethod
    def make(cls, name, *args):
        return batch(*args, "--out", cls.dir(name))

    def ok(self, name):
        r = self.results[name]
        self.assertEqual(r.returncode, 0, r.stderr)
        return load_json(os.path.join(self.dir(name), "batch.json")), load_runs(self.dir(name))

    def check_consistent(self, b, runs):
        """batch.json is what runs.jsonl says."""
        for k in BATCH_KEYS:
            self.assertIn(k, b)
        n = len(runs)
        self.assertEqual(b["runs"], n)
        seeds = [r["seed"] for r in runs]
        self.assertEqual(seeds, sorted(set(seeds)), "runs.jsonl is in seed order, one line per seed")
        collided = [r["seed"] for r in runs if r["collided"]]
        self.assertEqual(b["collided_seeds"], collided)
        self.assertEqual(b["collisions"], len(collided))
        self.assertAlmostEqual(b["collision_rate"], len(collided) / n, places=15)
        lo, hi = b["collision_rate_ci95"]
        self.assertLessEqual(lo, b["collision_rate"])
        self.assertLessEqual(b["collision_rate"], hi)
        self.assertTrue(0 <= lo < hi <= 1)
        for (k, w) in zip((lo, hi), wilson(len(collided), n)):
            self.assertAlmostEqual(k, w, delta=1e-12)
        self.assertAlmostEqual(b["goal_reached_rate"], sum(r["goal_reached"] for r in runs) / n, places=15)
        relaxed = sum(r["status_counts"].get("relaxed", 0) / r["ticks"] for r in runs) / n
        self.assertAlmostEqual(b["relaxed_tick_fraction_mean"], relaxed, places=12)
        unsafe = [r for r in runs if r["min_h_true"] is None or r["min_h_true"] < 0]
        self.assertEqual(b["unsafe_runs"], len(unsafe))
        self.assertAlmostEqual(b["unsafe_rate"], len(unsafe) / n, places=15)
        for (k, w) in zip(b["unsafe_rate_ci95"], wilson(len(unsafe), n)):
            self.assertAlmostEqual(k, w, delta=1e-12)
        self.assertAlmostEqual(b["unsafe_tick_fraction_mean"], sum(r["unsafe_tick_fraction"] for r in runs) / n,
                               places=12)
        cov = [r["mahalanobis_coverage"] for r in runs if r["mahalanobis_coverage"] is not None]
        if cov:
            self.assertAlmostEqual(b["mahalanobis_coverage_mean"], sum(cov) / len(cov), places=12)
        else:
            self.assertIsNone(b["mahalanobis_coverage_mean"])
        values = {"min_distance": [r["min_distance"] for r in runs], "min_h_true": [r["min_h_true"] for r in runs],
                  "step_time_us_median": [r["step_time_us"]["median"] for r in runs],
                  "step_time_us_p99": [r["step_time_us"]["p99"] for r in runs]}
        self.assertEqual(set(b["quantiles"]), set(values))
        for name, v in values.items():
            q = b["quantiles"][name]
            self.assertEqual([k for k, _ in QUANTILE_LEVELS], list(q), name)
            got = [q[k] for k, _ in QUANTILE_LEVELS]
            v = sorted(x for x in v if x is not None)
            if not v:
                self.assertEqual(got, [None] * len(got), name)
                continue
            self.assertEqual(got, sorted(got), name + " quantiles are ordered")
            self.assertEqual(q["min"], v[0])
            self.assertEqual(q["max"], v[-1])
            for (k, level) in QUANTILE_LEVELS:
                self.assertAlmostEqual(q[k], quantile(v, level), delta=1e-12 * (1 + abs(q[k])), msg=name + "." + k)

    def test_batch_json_matches_runs(self):
        b, runs = self.ok("two")
        self.assertEqual(len(runs), 20)
        self.assertEqual([r["seed"] for r in runs], list(range(1, 21)))  # the file's seed is 1
        self.check_consistent(b, runs)
        self.assertEqual(b["scenario"], "circles_noise_unaware")
        self.assertEqual(b["controller"], "tvcbf")
        self.assertEqual(b["file"], scenario("circles_noise_unaware"))
        self.assertEqual(b["overrides"], ["duration=3.0"])
        self.assertEqual(b["seeds"], {"first": 1, "count": 20})
        self.assertEqual(b["shard"], {"index": 0, "count": 1})
        self.assertEqual(b["threads"], 2)
        self.assertGreater(b["wall_time_s"], 0)
        # Each line is the run's summary.json (tvcbf run, same seed), timing aside.
        d = self.dir("run7")
        r = subprocess.run([TOOL, "run", scenario("circles_noise_unaware"), "--out", d, "--seed", "7", "--set",
                            "duration=3.0", "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(without_timing_run(load_json(os.path.join(d, "summary.json"))), without_timing_run(runs[6]))
        self.assertEqual(runs[6]["ticks"], 301)  # duration=3.0 took effect
        # scenario.yaml: the scenario as run, with the first seed.
        with open(os.path.join(self.dir("two"), "scenario.yaml")) as f:
            text = f.read()
        self.assertRegex(text, r"(?m)^seed: 1$")
        self.assertRegex(text, r"(?m)^duration: 3$")
        # stdout: one summary line.
        out = self.results["two"].stdout
        self.assertRegex(out, r"^circles_noise_unaware \(tvcbf\), 20 runs: \d+ collided \(")
        self.assertIn("on 2 threads", out)

    def test_collisions_and_collided_seeds(self):
        b, runs = self.ok("noisy")
        self.check_consistent(b, runs)
        self.assertTrue(0 < b["collisions"] < 20, "expected some but not all runs to collide, got %d" % b["collisions"])
        self.assertEqual(b["collided_seeds"], [r["seed"] for r in runs if r["collided"]])

    def test_same_results_on_one_thread(self):
        b2, runs2 = self.ok("two")
        b1, runs1 = self.ok("one")
        self.check_consistent(b1, runs1)
        self.assertEqual(b1["threads"], 1)
        self.assertEqual([without_timing_run(r) for r in runs1], [without_timing_run(r) for r in runs2])
        self.assertEqual(without_timing_batch(b1), without_timing_batch(b2))

    def test_shards(self):
        for i in range(3):
            b, runs = self.ok("noisy%d" % i)
            self.check_consistent(b, runs)
            self.assertEqual(b["shard"], {"index": i, "count": 3})
            self.assertEqual(b["seeds"], {"first": 1, "count": 20})
            self.assertEqual([r["seed"] for r in runs], [s for s in range(1, 21) if (s - 1) % 3 == i])

    def test_merged_shards_equal_unsharded_batch(self):
        for prefix, whole in (("noisy", "noisy"), ("plain", "two")):
            b, runs = self.ok(whole)
            parts = [self.dir("%s%d" % (prefix, i)) for i in range(3)]
            m = self.dir(prefix + "_merged")
            r = batch("merge", *parts, "--out", m)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("merged from 3 directories", r.stdout)
            mb, mruns = load_json(os.path.join(m, "batch.json")), load_runs(m)
            self.check_consistent(mb, mruns)
            self.assertEqual(mb["merged_from"], parts)
            self.assertIsNone(mb["threads"])
            self.assertEqual(without_timing_batch(mb), without_timing_batch(b))
            self.assertEqual([without_timing_run(x) for x in mruns], [without_timing_run(x) for x in runs])
            # The order of the directories does not matter, and without --out
            # the merged batch.json goes to stdout.
            r = batch("merge", *reversed(parts))
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(without_timing_batch(strict_loads(r.stdout)), without_timing_batch(mb))
            # A merged directory merges again.
            r = batch("merge", m, parts[0], "--out", m + "2", "--quiet")
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(r.stdout, "")
            self.assertEqual(without_timing_batch(load_json(os.path.join(m + "2", "batch.json"))),
                             without_timing_batch(mb))

    def test_merge_partial_and_duplicates(self):
        s0, s1 = self.dir("noisy0"), self.dir("noisy1")
        b0, runs0 = self.ok("noisy0")
        _, runs1 = self.ok("noisy1")
        r = batch("merge", s0, s0)  # the same runs twice: deduplicated
        self.assertEqual(r.returncode, 0, r.stderr)
        b = strict_loads(r.stdout)
        self.assertEqual(without_timing_batch(b), without_timing_batch(b0))
        r = batch("merge", s0, s1)  # two of three shards: a subset of the seeds
        self.assertEqual(r.returncode, 0, r.stderr)
        b = strict_loads(r.stdout)
        self.assertIsNone(b["shard"])
        self.assertEqual(b["seeds"], {"first": 1, "count": 20})
        self.assertEqual(b["runs"], len(runs0) + len(runs1))
        self.check_consistent(b, sorted(runs0 + runs1, key=lambda x: x["seed"]))

    def test_wilson_interval(self):
        cases = [("k=0", scenario("circles_tvcbf"), []),
                 ("k=n", scenario("circles_static"), ["--set", "controller.dhdt=static"]),
                 ("middle", scenario("circles_noise_unaware"), ["--set", "sensor.noise_std=3.0"])]
        seen = {}
        for name, f, extra in cases:
            d = self.dir("wilson_" + name)
            r = batch(f, "--seeds", "20", "--set", "duration=3.0", *extra, "--out", d, "--quiet")
            self.assertEqual(r.returncode, 0, r.stderr)
            b = load_json(os.path.join(d, "batch.json"))
            k, n = b["collisions"], b["runs"]
            self.assertEqual(n, 20)
            lo, hi = b["collision_rate_ci95"]
            wlo, whi = wilson(k, n)
            self.assertAlmostEqual(lo, wlo, delta=1e-12, msg=name)
            self.assertAlmostEqual(hi, whi, delta=1e-12, msg=name)
            self.assertLessEqual(lo, k / n)
            self.assertLessEqual(k / n, hi)
            seen[name] = (k, lo, hi)
        self.assertEqual(seen["k=0"][0], 0)
        self.assertEqual(seen["k=0"][1], 0.0)
        self.assertAlmostEqual(seen["k=0"][2], 3.8416 / (20 + 3.8416), delta=1e-12)  # z^2 / (n + z^2)
        self.assertEqual(seen["k=n"][0], 20)
        self.assertEqual(seen["k=n"][2], 1.0)
        self.assertAlmostEqual(seen["k=n"][1], 20 / (20 + 3.8416), delta=1e-12)
        self.assertTrue(0 < seen["middle"][0] < 20, seen["middle"])

    def test_null_values(self):
        # A summary writes non-finite values as null; the statistics leave
        # them out (and a statistic without values is null), and the JSON
        # stays standard.
        d = self.dir("nulls")
        shutil.copytree(self.dir("two"), d)
        runs = load_runs(d)
        for r in runs[:5]:
            r["min_distance"] = None
        for r in runs:
            r["min_h_true"] = None
        with open(os.path.join(d, "runs.jsonl"), "w") as fh:
            fh.write("".join(json.dumps(r) + "\n" for r in runs))
        r = batch("merge", d)
        self.assertEqual(r.returncode, 0, r.stderr)
        b = strict_loads(r.stdout)
        self.check_consistent(b, runs)
        self.assertEqual(b["quantiles"]["min_distance"]["min"], min(x["min_distance"] for x in runs[5:]))
        self.assertEqual(b["quantiles"]["min_h_true"], {k: None for k, _ in QUANTILE_LEVELS})

    def test_empty_shard(self):
        d = self.dir("empty_shard")
        r = batch(scenario("circles_tvcbf"), "--seeds", "2", "--shard", "2/3", "--out", d)
        self.assertEqual(r.returncode, 0, r.stderr)
        b = load_json(os.path.join(d, "batch.json"))
        self.assertEqual(b["runs"], 0)
        self.assertIsNone(b["collision_rate"])
        self.assertIsNone(b["collision_rate_ci95"])
        self.assertEqual(load_runs(d), [])

    def test_first_seed(self):
        d = self.dir("first_seed")
        r = batch(scenario("circles_noise_unaware"), "--seeds", "3", "--first-seed", "100", "--set", "duration=0.5",
                  "--out", d, "--quiet")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual([x["seed"] for x in load_runs(d)], [100, 101, 102])
        self.assertEqual(load_json(os.path.join(d, "batch.json"))["seeds"], {"first": 100, "count": 3})
        # --set seed=... moves the first seed too.
        r = batch(scenario("circles_noise_unaware"), "--seeds", "2", "--set", "seed=50", "--set", "duration=0.5",
                  "--out", d, "--quiet")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual([x["seed"] for x in load_runs(d)], [50, 51])

    def test_plain_progress_lines(self):
        r = self.results["two"]
        lines = r.stderr.splitlines()
        self.assertGreaterEqual(len(lines), 2, r.stderr)
        self.assertLessEqual(len(lines), 21, r.stderr)
        done = []
        for line in lines:
            m = PROGRESS_LINE.match(line)
            self.assertIsNotNone(m, line)
            self.assertEqual(m.group(2), "20")
            done.append(int(m.group(1)))
        self.assertEqual(done, sorted(done))
        self.assertEqual(done[-1], 20)
        self.assertEqual(lines[-1].split(", ")[-1], "0 s left")
        self.assertEqual(self.results["plain0"].stderr, "")  # --quiet
        self.assertEqual(self.results["plain0"].stdout, "")

    def test_terminal_progress(self):
        master, slave = pty.openpty()
        d = self.dir("tty")
        p = subprocess.Popen([TOOL, "batch", scenario("circles_noise_unaware"), *self.base, "--out", d],
                             stdout=subprocess.PIPE, stderr=slave)
        os.close(slave)
        chunks = []
        while True:
            try:
                data = os.read(master, 4096)
            except OSError:  # EIO: the tool closed its end
                break
            if not data:
                break
            chunks.append(data)
        os.close(master)
        self.assertEqual(p.wait(timeout=300), 0)
        p.stdout.close()
        text = b"".join(chunks).decode()
        self.assertIn("\r", text)
        self.assertRegex(text, r"batch \[#{30}\] 20/20 +\d+\.\d runs/s +ETA 0 s")
        self.assertTrue(text.endswith("\n"))
        self.assertNotRegex(text, r"batch: \d+/\d+ runs")  # no plain lines on a terminal

    def test_killed_batch_keeps_finished_runs(self):
        d = self.dir("killed")
        os.makedirs(d)
        shutil.copy(os.path.join(self.dir("two"), "batch.json"), d)  # an earlier batch's: removed at the start
        p = subprocess.Popen([TOOL, "batch", scenario("circles_noise_unaware"), "--seeds", "100000", "--threads", "2",
                              "--out", d, "--quiet"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        runs_file = os.path.join(d, "runs.jsonl")
        deadline = time.time() + 120
        while time.time() < deadline:
            if os.path.exists(runs_file) and os.path.getsize(runs_file) > 3000:
                break
            time.sleep(0.05)
        p.send_signal(signal.SIGKILL)
        p.wait()
        with open(runs_file) as f:
            lines = f.read().split("\n")
        complete = [strict_loads(x) for x in lines[:-1]]  # the last piece may be cut off
        self.assertGreaterEqual(len(complete), 3)
        self.assertEqual(len({x["seed"] for x in complete}), len(complete))
        self.assertFalse(os.path.exists(os.path.join(d, "batch.json")))
        r = batch("merge", d)
        self.assertEqual(r.returncode, 2)
        self.assertIn("batch.json", r.stderr)

    def test_bad_input(self):
        f = scenario("circles_noise_unaware")
        out = self.dir("bad")
        cases = [
            ([f, "--seeds", "0", "--out", out], "--seeds must be an integer >= 1, got 0"),
            ([f, "--seeds", "-3", "--out", out], "--seeds must be an integer >= 1, got -3"),
            ([f, "--seeds", "ten", "--out", out], "--seeds must be an integer >= 1, got ten"),
            ([f, "--seeds", "5", "--out", out, "--shard", "3/2"], "--shard must be i/n with integers 0 <= i < n (e.g. 0/4), got 3/2"),
            ([f, "--seeds", "5", "--out", out, "--shard", "0/0"], "got 0/0"),
            ([f, "--seeds", "5", "--out", out, "--shard", "1"], "got 1"),
            ([f, "--seeds", "5", "--out", out, "--threads", "0"], "--threads must be an integer in [1, 1024], got 0"),
            ([f, "--seeds", "5", "--out", out, "--first-seed", "x"], "--first-seed must be an integer"),
            ([f, "--seeds", "5", "--out", out, "--first-seed", "18446744073709551615"],
             "--seeds 5 from seed 18446744073709551615 goes past the largest seed"),
            ([f, "--seeds", "5"], "--out is required"),
            ([f, "--out", out], "--seeds is required"),
            (["--seeds", "5", "--out", out], "FILE is required"),
            ([os.path.join(SRC, "scenarios", "nope.yaml"), "--seeds", "5", "--out", out], "nope.yaml: cannot open"),
            ([f, "--seeds", "5", "--out", out, "--set", "controller.k=-1"], "controller.k must be finite and >= 0, got -1"),
            ([f, "--seeds", "5", "--out", out, "--set", "controller.kk=1"], 'controller has unknown key "kk"'),
            ([f, "--seeds", "5", "--out", "/dev/null/x"], "--out /dev/null/x: cannot create the directory"),
            ([scenario("rectangle_mpc"), "--seeds", "2", "--out", out, "--set", "robot.u_max=[.inf, .inf]"],
             "u_max"),
            (["merge", self.dir("does_not_exist")], "does_not_exist: not a directory"),
            (["merge", self.tmp.name], "batch.json: cannot open"),
            (["merge"], "dirs is required"),
            ([f, "merge", self.dir("two")], "unexpected FILE"),
        ]
        for args, message in cases:
            r = batch(*args)
            self.assertEqual(r.returncode, 2, (args, r.stdout, r.stderr))
            self.assertIn(message, r.stderr, args)
            self.assertEqual(r.stdout, "", args)
        self.assertFalse(os.path.exists(os.path.join(out, "batch.json")))

    def test_merge_refuses_different_batches(self):
        two, noisy = self.dir("two"), self.dir("noisy")
        other = self.dir("other_scenario")
        r = batch(scenario("circles_static"), "--seeds", "3", "--set", "duration=3.0", "--out", other, "--quiet")
        self.assertEqual(r.returncode, 0, r.stderr)
        r = batch("merge", two, other)
        self.assertEqual(r.returncode, 2)
        self.assertIn("%s and %s are batches of different scenarios (circles_noise_unaware with tvcbf vs "
                      "circles_static with static_cbf)" % (two, other), r.stderr)
        r = batch("merge", two, noisy)
        self.assertEqual(r.returncode, 2)
        self.assertIn("%s and %s have different overrides" % (two, noisy), r.stderr)
        # Same overrides, different file contents.
        edited = self.dir("edited")
        os.makedirs(edited, exist_ok=True)
        f = os.path.join(edited, "circles_noise_unaware.yaml")
        with open(scenario("circles_noise_unaware")) as src, open(f, "w") as dst:
            dst.write(src.read().replace("process_noise: 0.1", "process_noise: 0.2"))
        e = self.dir("edited_batch")
        r = batch(f, *self.base, "--out", e, "--quiet")
        self.assertEqual(r.returncode, 0, r.stderr)
        r = batch("merge", two, e)
        self.assertEqual(r.returncode, 2)
        self.assertIn("%s and %s were run from different scenario files (scenario.yaml differs at "
                      "/estimator/process_noise)" % (two, e), r.stderr)
        # Conflicting results for one seed.
        bad = self.dir("conflict")
        shutil.copytree(two, bad)
        with open(os.path.join(bad, "runs.jsonl")) as fh:
            lines = fh.read().splitlines()
        run = strict_loads(lines[4])
        run["min_distance"] = 123.0
        lines[4] = json.dumps(run)
        with open(os.path.join(bad, "runs.jsonl"), "w") as fh:
            fh.write("\n".join(lines) + "\n")
        r = batch("merge", two, bad)
        self.assertEqual(r.returncode, 2)
        self.assertIn("seed 5 has different results in %s and %s (min_distance: " % (two, bad), r.stderr)
        self.assertIn(" vs 123.0)", r.stderr)
        # A damaged runs.jsonl is named with its line.
        with open(os.path.join(bad, "runs.jsonl"), "w") as fh:
            fh.write("\n".join(lines[:2] + ["{not json"] + lines[3:]) + "\n")
        r = batch("merge", bad)
        self.assertEqual(r.returncode, 2)
        self.assertIn(os.path.join(bad, "runs.jsonl") + ":3: not valid JSON", r.stderr)
        with open(os.path.join(bad, "runs.jsonl"), "w") as fh:
            fh.write("\n".join(lines[:5]) + "\n")
        r = batch("merge", bad)
        self.assertEqual(r.returncode, 2)
        self.assertIn("runs.jsonl has 5 runs, but", r.stderr)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    TOOL = os.path.abspath(sys.argv[1])
    SRC = os.path.abspath(sys.argv[2])
    unittest.main(argv=[sys.argv[0]] + sys.argv[3:], verbosity=2)
