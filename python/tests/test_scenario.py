"""load_scenario / run_scenario: the circles and FR3 runs, the log and summary
contract (docs/scenarios.md), --set style overrides, errors; and the same
results as the `tvcbf run` command line when it is available (TVCBF_CLI)."""

import csv
import json
import math
import os
import subprocess

import numpy as np
import pytest

import tvcbf

SUMMARY_FIELDS = ["scenario", "description", "controller", "seed", "collided", "first_collision_time", "min_distance",
                  "min_h_true", "min_h_true_time", "goal_reached", "time_to_goal", "max_abs_y", "final_position",
                  "step_time_us", "qp_status_counts", "status_counts", "max_slack", "escaped_ticks", "ticks",
                  "unsafe_tick_fraction", "measurement_counts", "max_position_error", "mahalanobis_coverage"]


def planar_columns(num_obstacles=1, pairs=("r0_o0_p0",)):
    cols = ["t", "robot_x", "robot_y", "robot_z", "uref_x", "uref_y", "u_x", "u_y"]
    for j in range(num_obstacles):
        o = f"obs{j}"
        cols += [f"{o}_{c}" for c in ("x", "y", "z", "qw", "qx", "qy", "qz")]
        cols += [f"{o}_est_{c}" for c in ("x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz")]
        cols += [f"{o}_meas_{c}" for c in ("x", "y", "z")] + [f"{o}_est_std", f"{o}_meas_age"]
    cols += [f"h_ctrl_{p}" for p in pairs] + [f"h_true_{p}" for p in pairs] + [f"dist_{p}" for p in pairs]
    return cols + ["step_us", "max_slack"]


@pytest.fixture(scope="module")
def circles_file(source_dir):
    return str(source_dir / "scenarios" / "circles_tvcbf.yaml")


@pytest.fixture(scope="module")
def circles(circles_file):
    return tvcbf.run_scenario(tvcbf.load_scenario(circles_file))


def test_circles_tvcbf_is_safe_with_the_documented_log(circles_file, circles):
    sc = tvcbf.load_scenario(circles_file)
    assert (sc.name, sc.controller, sc.robot_type, sc.plant) == ("circles_tvcbf", "tvcbf", "planar", "kinematic")
    assert sc.pair_names == ["r0_o0_p0"] and sc.obstacle_names == ["circle"]
    assert sc.robot_model is None
    r = circles
    s = r.summary
    assert list(s) == SUMMARY_FIELDS
    assert s["collided"] is False and s["first_collision_time"] is None
    assert s["ticks"] == 501 and s["scenario"] == "circles_tvcbf" and s["seed"] == 1
    assert r.columns == planar_columns()
    assert isinstance(r.data, np.ndarray) and r.data.dtype == np.float64
    assert r.data.shape == (501, len(r.columns)) and r.rows == 501
    assert len(r.qp_status) == len(r.status) == 501
    assert set(r.status) <= {"ok", "relaxed"} and sum(s["status_counts"].values()) == 501
    np.testing.assert_allclose(r["t"], 0.01 * np.arange(501), atol=1e-12)
    # The summary's numbers are the log's.
    assert s["min_h_true"] == pytest.approx(r["h_true_r0_o0_p0"].min(), abs=1e-12)
    assert s["min_distance"] <= r["dist_r0_o0_p0"].min() + 1e-12
    assert s["min_distance"] > 0.2  # the paper's claim (gamma = 3: 0.221 m, docs/experiments.md)
    assert s["max_abs_y"] == pytest.approx(np.abs(r["robot_y"] + 0.5).max(), abs=1e-12)
    assert r["u_x"].min() >= -1e-9  # U = {u_x >= 0}
    np.testing.assert_allclose(s["final_position"], r.data[-1, 1:4], atol=1e-12)
    assert "h_ctrl_r0_o0_p0" in r and "nope" not in r
    with pytest.raises(KeyError):
        r.column("nope")


def test_overrides_like_set(circles_file):
    st = tvcbf.load_scenario(circles_file, ["controller.dhdt=static", "seed=4"])
    assert st.controller == "static_cbf" and st.seed == 4
    assert st.resolved["controller"]["dhdt"] == "static"
    assert st.resolved["robot"]["u_min"] == [0.0, -math.inf]  # infinities survive the conversion
    r = tvcbf.run_scenario(st)
    assert r.summary["collided"] is True  # the time-invariant CBF collides (paper's remark)
    assert r.summary["seed"] == 4
    # A section left to its defaults, a list value and a new gain.
    fast = tvcbf.load_scenario(circles_file, ["obstacles.0.motion.velocity=[-6, 0, 0]", "controller.gamma=2"])
    assert fast.resolved["obstacles"][0]["motion"]["velocity"] == [-6, 0, 0]
    assert fast.resolved["controller"]["gamma"] == 2


@pytest.mark.parametrize("override, words", [
    ("controller.gamma=-1", "controller.gamma"),
    ("controller.nope=1", "nope"),
    ("dt", "dt"),
])
def test_bad_override_raises_scenario_error(circles_file, override, words):
    with pytest.raises(tvcbf.ScenarioError) as info:
        tvcbf.load_scenario(circles_file, [override])
    assert isinstance(info.value, ValueError)
    assert "circles_tvcbf.yaml" in str(info.value) or override in str(info.value)
    assert words in str(info.value)


def test_missing_file(source_dir):
    with pytest.raises(ValueError, match="nope.yaml"):
        tvcbf.load_scenario(str(source_dir / "scenarios" / "nope.yaml"))


def test_fr3_board_top_is_safe(source_dir):
    sc = tvcbf.load_scenario(str(source_dir / "scenarios" / "fr3_board_top.yaml"), ["duration=2.0"])
    assert sc.robot_type == "arm" and sc.robot_model.nq == 7
    r = tvcbf.run_scenario(sc)
    s = r.summary
    assert s["collided"] is False and s["ticks"] == 201
    assert list(s)[:len(SUMMARY_FIELDS)] == SUMMARY_FIELDS
    assert set(s["min_h_true_per_primitive"]) == set(sc.robot_model.primitive_names)
    assert r.columns[:8] == ["t"] + [f"q{i}" for i in range(7)]
    assert r.data.shape == (201, len(r.columns))


def read_cli_log(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    numeric = np.array([[float(x) for x in row[:-2]] for row in body])
    return header[:-2], numeric, [row[-2] for row in body], [row[-1] for row in body]


@pytest.mark.skipif(not os.environ.get("TVCBF_CLI"), reason="TVCBF_CLI (path of the tvcbf tool) not set")
def test_same_results_as_the_command_line(circles_file, circles, tmp_path):
    out = tmp_path / "run"
    subprocess.run([os.environ["TVCBF_CLI"], "run", circles_file, "--out", str(out), "--quiet"], check=True,
                   timeout=300)
    with open(out / "summary.json") as f:
        cli = json.load(f)
    py = dict(circles.summary)
    for s in (cli, py):
        s.pop("step_time_us")
    assert list(py) == list(cli)
    for k in cli:
        if isinstance(cli[k], (float, list)):
            assert py[k] == pytest.approx(cli[k], rel=1e-12, abs=1e-15), k
        else:
            assert py[k] == cli[k], k
    columns, data, qp_status, status = read_cli_log(out / "log.csv")
    assert columns == circles.columns
    assert qp_status == circles.qp_status and status == circles.status
    keep = [c for c, name in enumerate(columns) if name != "step_us"]
    np.testing.assert_allclose(circles.data[:, keep], data[:, keep], rtol=1e-8, atol=1e-12)  # CSV: %.9g


def test_relaxation_mode_from_the_scenario(source_dir):
    """controller.relaxation reaches the filter: soft_bounds may leave U = [-1, 1]^2, the others may not."""
    f = str(source_dir / "scenarios" / "circles_limits_plain.yaml")
    runs = {m: tvcbf.run_scenario(tvcbf.load_scenario(f, ["controller.relaxation=" + m, "duration=3.0"]))
            for m in ("hard_bounds", "soft_bounds", "soft_bounds_clip")}
    for m, r in runs.items():
        assert r.summary["status_counts"].get("relaxed", 0) > 0, m
    for m in ("hard_bounds", "soft_bounds_clip"):
        assert max(np.abs(runs[m]["u_x"]).max(), np.abs(runs[m]["u_y"]).max()) <= 1 + 1e-9, m
    assert max(np.abs(runs["soft_bounds"]["u_x"]).max(), np.abs(runs["soft_bounds"]["u_y"]).max()) > 1.01
    with pytest.raises(tvcbf.ScenarioError, match="controller.relaxation"):
        tvcbf.load_scenario(f, ["controller.relaxation=soft"])


def test_escape_from_the_scenario(source_dir):
    """controller.escape reaches the filter: scenarios/pinch_planar.yaml collides without it."""
    f = str(source_dir / "scenarios" / "pinch_planar.yaml")
    runs = {m: tvcbf.run_scenario(tvcbf.load_scenario(f, ["controller.escape=" + m])) for m in ("none", "horizon")}
    assert runs["none"].summary["collided"] and runs["none"].summary["escaped_ticks"] == 0
    assert not runs["horizon"].summary["collided"]
    assert 0 < runs["horizon"].summary["escaped_ticks"] <= runs["horizon"].summary["status_counts"]["relaxed"]
    with pytest.raises(tvcbf.ScenarioError, match="controller.escape_horizon"):
        tvcbf.load_scenario(f, ["controller.escape_horizon=0"])


def test_with_seed_and_run_summary_equal_loading_with_the_seed(source_dir):
    """Scenario.with_seed(s) + run_summary is the run of load_scenario(file, ['seed=s']) (what sweeps use)."""
    f = str(source_dir / "scenarios" / "circles_noise_aware.yaml")
    base = tvcbf.load_scenario(f, ["duration=2.0"])
    for s in (2, 7):
        a = tvcbf.run_summary(base.with_seed(s))
        b = tvcbf.run_scenario(tvcbf.load_scenario(f, ["duration=2.0", "seed=%d" % s])).summary
        a.pop("step_time_us"), b.pop("step_time_us")
        assert a == b and a["seed"] == s
    assert base.seed == tvcbf.load_scenario(f).seed  # with_seed copies
    assert base.with_seed(9).resolved["seed"] == 9
