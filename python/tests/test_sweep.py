"""tvcbf.sweep (docs/cluster.md): local runs equal `tvcbf sweep`'s, a real
dask.distributed LocalCluster of 2 worker processes gives the same results,
and a worker killed mid-sweep loses nothing."""

import json
import os
import signal
import subprocess
import tempfile
import threading
import time

import distributed  # setup.sh installs python3-pandas and python3-distributed: the tests need both
import numpy as np
import pandas as pd
import pytest

import tvcbf
from tvcbf import _sweep

UNTIMED = ["point", "seed", "collided", "goal_reached", "min_distance", "min_h_true", "time_to_goal", "max_abs_y"]


def untimed_points(points):
    """The per-point table without the measured step-time columns."""
    return points[[c for c in points.columns if not c.startswith("step_time_us")]]


def circles(source_dir):
    return str(source_dir / "scenarios" / "circles_noise_aware.yaml")


GRID = {"controller.k": [0, 1], "sensor.noise_std": [0.5, 1.0]}
SETS = ["duration=3.0"]


def test_local_sweep_equals_the_cli(source_dir):
    points, runs = tvcbf.sweep(circles(source_dir), GRID, seeds=3, overrides=SETS)
    assert len(runs) == 12 and list(runs["point"]) == [p for p in range(4) for _ in range(3)]
    assert list(points["controller.k"]) == ["0", "0", "1", "1"] and list(points["runs"]) == [3] * 4
    cli = os.environ.get("TVCBF_CLI")
    if not cli:
        pytest.skip("TVCBF_CLI not set (ctest sets it)")
    with tempfile.TemporaryDirectory() as d:
        p = subprocess.run([cli, "sweep", circles(source_dir), "--grid", "controller.k=0,1", "--grid",
                            "sensor.noise_std=0.5,1.0", "--seeds", "3", "--out", d, "--set", "duration=3.0", "--quiet"],
                           capture_output=True, text=True)
        assert p.returncode == 0, p.stderr
        with open(os.path.join(d, "runs.jsonl")) as f:
            recs = [json.loads(line) for line in f]
        csv = pd.read_csv(os.path.join(d, "sweep.csv"))
    assert len(recs) == len(runs)
    for (_, row), rec in zip(runs.iterrows(), recs):
        for key in UNTIMED:
            assert row[key] == rec[key] or (row[key] is None and rec[key] is None), key
    counts = [sum(r["collided"] for r in recs if r["point"] == i) for i in range(4)]
    assert list(points["collisions"]) == counts
    # Every sweep.csv column but the measured step times, to its 9 digits.
    assert set(points.columns) == set(csv.columns)
    for col in csv.columns:
        if col.startswith("step_time_us") or col in GRID:
            continue
        np.testing.assert_allclose(points[col].to_numpy(float), csv[col].to_numpy(float), rtol=1e-8, atol=1e-12,
                                   equal_nan=True, err_msg=col)


def test_errors_name_the_field(source_dir):
    with pytest.raises(tvcbf.ScenarioError, match='controller has unknown key "kk"'):
        tvcbf.sweep(circles(source_dir), {"controller.kk": [1]}, seeds=1)
    with pytest.raises(tvcbf.ScenarioError, match="controller.k must be"):
        tvcbf.sweep(circles(source_dir), {"controller.k": [0, -1]}, seeds=1)
    with pytest.raises(ValueError, match="seeds must be"):
        tvcbf.sweep(circles(source_dir), GRID, seeds=0)
    with pytest.raises(ValueError, match="grid must have"):
        tvcbf.sweep(circles(source_dir), {}, seeds=1)
    for bad in (2.7, True, "3", -1):
        with pytest.raises(ValueError, match="seeds must be an integer >= 1, got"):
            tvcbf.sweep(circles(source_dir), GRID, seeds=bad)
    with pytest.raises(ValueError, match="first_seed must be an integer >= 0, got -1"):
        tvcbf.sweep(circles(source_dir), GRID, seeds=1, first_seed=-1)
    with pytest.raises(ValueError, match="goes past the largest seed"):
        tvcbf.sweep(circles(source_dir), GRID, seeds=2, first_seed=2 ** 64 - 1)
    with pytest.raises(ValueError, match=r"grid\['seed'\]"):
        tvcbf.sweep(circles(source_dir), {"seed": [1, 2]}, seeds=1)
    with pytest.raises(ValueError, match="chunk_size must be"):
        tvcbf.sweep(circles(source_dir), GRID, seeds=1, chunk_size=0)


def test_numpy_grid_values_are_the_python_values(source_dir):
    a = tvcbf.sweep(circles(source_dir), {"controller.k": np.linspace(0.0, 1.0, 2)}, seeds=1, overrides=SETS)
    b = tvcbf.sweep(circles(source_dir), {"controller.k": [0.0, 1.0]}, seeds=1, overrides=SETS)
    assert list(a[0]["controller.k"]) == ["0.0", "1.0"]
    pd.testing.assert_frame_equal(a[1][UNTIMED], b[1][UNTIMED])


def test_a_failed_run_is_recorded_and_counted(source_dir):
    good = _sweep._run_chunk(circles(source_dir), SETS, 0, {"controller.k": "1"}, [1, 2])
    bad = _sweep._run_chunk(str(source_dir / "no_such_scenario.yaml"), SETS, 1, {"controller.k": "2"}, [1, 2, 3])
    assert [("error" in r, r["seed"]) for r in bad] == [(True, 1), (True, 2), (True, 3)]
    assert "no_such_scenario.yaml" in bad[0]["error"]
    points, runs = _sweep._tables(["controller.k"], [("1",), ("2",)], good + bad)
    assert list(points["runs"]) == [2, 0] and list(points["failed"]) == [0, 3]
    assert points["collision_rate"].isna().tolist() == [False, True]
    assert runs["error"].isna().tolist() == [True, True, False, False, False]
    assert runs.loc[2:, "min_distance"].isna().all()


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        with distributed.Client(c) as client:
            yield client


def test_local_cluster_gives_the_local_results(source_dir, cluster):
    local_points, local_runs = tvcbf.sweep(circles(source_dir), GRID, seeds=6, overrides=SETS)
    points, runs = tvcbf.sweep(circles(source_dir), GRID, seeds=6, overrides=SETS, client=cluster, chunk_size=2)
    pd.testing.assert_frame_equal(runs[UNTIMED], local_runs[UNTIMED])
    pd.testing.assert_frame_equal(untimed_points(points), untimed_points(local_points))


def test_a_killed_worker_loses_nothing(source_dir, cluster):
    arm = str(source_dir / "scenarios" / "fr3_board_top.yaml")
    grid = {"controller.k": [3, 2]}
    ref_points, ref_runs = tvcbf.sweep(arm, grid, seeds=20)
    pids = cluster.run(os.getpid)  # {worker address: pid}
    victim = sorted(pids.values())[0]
    killed_at = []

    def kill_soon():
        time.sleep(0.4)  # tasks are running on both workers (the sweep takes over a second)
        os.kill(victim, signal.SIGKILL)
        killed_at.append(time.monotonic())

    t = threading.Thread(target=kill_soon)
    t.start()
    points, runs = tvcbf.sweep(arm, grid, seeds=20, client=cluster, chunk_size=1)
    done_at = time.monotonic()
    t.join()
    assert killed_at and done_at > killed_at[0]  # the worker died mid-sweep
    assert victim not in cluster.run(os.getpid).values()  # and was replaced (the nanny restarts it)
    assert len(runs) == 40 and runs["error"].isna().all()
    pd.testing.assert_frame_equal(runs[UNTIMED], ref_runs[UNTIMED])
    pd.testing.assert_frame_equal(untimed_points(points), untimed_points(ref_points))
