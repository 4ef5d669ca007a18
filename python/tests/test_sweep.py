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

import pytest

import tvcbf

pd = pytest.importorskip("pandas")  # setup.sh installs python3-pandas and python3-distributed

UNTIMED = ["point", "seed", "collided", "goal_reached", "min_distance", "min_h_true", "time_to_goal", "max_abs_y"]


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
    for (_, row), rec in zip(runs.iterrows(), recs):
        for key in UNTIMED:
            assert row[key] == rec[key] or (row[key] is None and rec[key] is None), key
    counts = [sum(r["collided"] for r in recs if r["point"] == i) for i in range(4)]
    assert list(points["collisions"]) == counts


def test_errors_name_the_field(source_dir):
    with pytest.raises(tvcbf.ScenarioError, match='controller has unknown key "kk"'):
        tvcbf.sweep(circles(source_dir), {"controller.kk": [1]}, seeds=1)
    with pytest.raises(tvcbf.ScenarioError, match="controller.k must be"):
        tvcbf.sweep(circles(source_dir), {"controller.k": [0, -1]}, seeds=1)
    with pytest.raises(ValueError, match="seeds must be"):
        tvcbf.sweep(circles(source_dir), GRID, seeds=0)
    with pytest.raises(ValueError, match="grid must have"):
        tvcbf.sweep(circles(source_dir), {}, seeds=1)


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        with distributed.Client(c) as client:
            yield client


def test_local_cluster_gives_the_local_results(source_dir, cluster):
    local_points, local_runs = tvcbf.sweep(circles(source_dir), GRID, seeds=6, overrides=SETS)
    points, runs = tvcbf.sweep(circles(source_dir), GRID, seeds=6, overrides=SETS, client=cluster, chunk_size=2)
    pd.testing.assert_frame_equal(runs[UNTIMED], local_runs[UNTIMED])
    pd.testing.assert_frame_equal(points, local_points)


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
    pd.testing.assert_frame_equal(points, ref_points)
