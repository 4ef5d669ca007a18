"""Barrier of one pair and the TVCBF-QP safety filter: the moving circles, errors."""

import math

import numpy as np
import pytest

import tvcbf

INF = math.inf


def planar_state(p, u):
    J = np.zeros((6, 2))
    J[0, 0] = J[1, 1] = 1
    return tvcbf.RobotPrimitiveState(pose=tvcbf.Pose(p), velocity=[u[0], u[1], 0], jacobian=J)


def moving_circles(dhdt):
    """The paper's moving circles (as safety_filter_test.cc): min gap, status counts."""
    config = tvcbf.SafetyFilterConfig(num_inputs=2, u_min=[0, -INF], u_max=[INF, INF], dhdt=dhdt)
    f = tvcbf.SafetyFilter(config, [tvcbf.Shape.sphere(0.5)], [tvcbf.ObstacleModel([tvcbf.Shape.sphere(1.5)])])
    assert f.num_pairs == 1
    p, po, vo = np.array([-5.0, -0.5, 0]), np.array([5.0, 0, 0]), np.array([-4.0, 0, 0])
    u = np.zeros(2)
    min_gap, statuses = INF, {}
    for _ in range(500):
        out = f.step([planar_state(p, u)], [tvcbf.ObstacleState(pose=tvcbf.Pose(po), velocity=vo)], [2, 0])
        statuses[out.status] = statuses.get(out.status, 0) + 1
        assert out.u[0] >= -1e-12  # within U = {u_x >= 0}
        u = out.u
        p = p + 0.01 * np.array([u[0], u[1], 0])
        po = po + 0.01 * vo
        min_gap = min(min_gap, np.linalg.norm(p - po) - 2.0)
    return min_gap, statuses


def test_moving_circles_tvcbf_stays_clear_static_collides():
    gap, statuses = moving_circles("analytic")
    assert gap > 1.0, gap  # C++: min gap 1.1737 m
    assert statuses.get("fallback", 0) == 0 and statuses.get("invalid_input", 0) == 0
    gap_static, _ = moving_circles("static")
    assert gap_static < 0, "the time-invariant CBF was expected to collide"


def test_filter_solution_satisfies_the_barrier_row():
    config = tvcbf.SafetyFilterConfig(num_inputs=2, u_min=[-1, -1], u_max=[1, 1], params=tvcbf.BarrierParams(k=1, b=1))
    f = tvcbf.SafetyFilter(config, [tvcbf.Shape.sphere(0.5)], [tvcbf.ObstacleModel([tvcbf.Shape.box([3, 0.4, 2])])])
    robot = [planar_state([-1.5, -0.5, 0], [0.5, 0])]
    obs = [tvcbf.ObstacleState(pose=tvcbf.Pose([1.5, 0, 0]), velocity=[-4, 0, 0],
                               position_covariance=0.05 ** 2 * np.eye(3))]
    out = f.step(robot, obs, [2, 0])
    assert out.status in ("ok", "relaxed")
    assert out.qp_status == "solved"
    assert np.all(np.abs(out.u) <= 1 + 1e-12)
    pb = out.pairs[0]
    assert pb.status == "ok" and pb.s_a > 1
    lhs = pb.grad_robot @ robot[0].jacobian @ out.u
    if out.status == "ok":
        assert lhs >= -config.params.gamma * pb.h - pb.dhdt - 1e-7
    assert isinstance(out.active[0], bool)


def test_per_tick_bounds_and_invalid_input_status():
    config = tvcbf.SafetyFilterConfig(num_inputs=2, u_min=[-1, -1], u_max=[1, 1])
    f = tvcbf.SafetyFilter(config, [tvcbf.Shape.sphere(0.5)], [tvcbf.ObstacleModel([tvcbf.Shape.sphere(0.5)])])
    obs = [tvcbf.ObstacleState(pose=tvcbf.Pose([10, 0, 0]))]
    out = f.step([planar_state([0, 0, 0], [0, 0])], obs, [2, 2], u_min=[-0.2, -0.2], u_max=[0.3, 0.4])
    np.testing.assert_allclose(out.u, [0.3, 0.4], atol=1e-9)
    out = f.step([planar_state([math.nan, 0, 0], [0, 0])], obs, [2, 2])
    assert out.status == "invalid_input"
    np.testing.assert_allclose(out.u, f.fallback_command)


def test_evaluate_pair_matches_compute_scaling():
    robot, obstacle = tvcbf.Shape.sphere(0.5), tvcbf.Shape.sphere(1.5)
    rs = tvcbf.PrimitiveState(pose=tvcbf.Pose([0, 0, 0]))
    os_ = tvcbf.ObstacleState(pose=tvcbf.Pose([3, 4, 0]), velocity=[-1, 0, 0])
    pb = tvcbf.evaluate_pair(robot, rs, obstacle, os_, tvcbf.PairOptions(params=tvcbf.BarrierParams(beta=1.03)))
    r = tvcbf.compute_scaling(robot, rs.pose, obstacle, os_.pose)
    assert pb.alpha == pytest.approx(r.alpha) and pb.h == pytest.approx(r.alpha - 1.03)
    np.testing.assert_allclose(pb.grad_robot, r.grad_A)
    assert pb.dhdt == pytest.approx(r.grad_B[:3] @ [-1, 0, 0])
    static = tvcbf.evaluate_pair(robot, rs, obstacle, os_, tvcbf.PairOptions(dhdt="static"))
    assert static.dhdt == 0
    # Noise-aware pose: the obstacle k sigma closer along the centre line.
    os_.position_covariance = 0.1 ** 2 * np.eye(3)
    noisy = tvcbf.evaluate_pair(robot, rs, obstacle, os_, tvcbf.PairOptions(params=tvcbf.BarrierParams(k=2)))
    np.testing.assert_allclose(noisy.p_D, np.array([3, 4, 0]) * (1 - 0.2 / 5), atol=1e-9)


def test_pose_danger_mode_uses_the_orientation_covariance():
    # A 3 m bar, the robot near its end: a 5 degree orientation sigma about z
    # swings the end towards the robot (danger='pose'); zero orientation
    # covariance and an isotropic position one give eq:p_danger exactly.
    robot, bar = tvcbf.Shape.sphere(0.3), tvcbf.Shape.box([3.0, 0.1, 0.4])
    rs = tvcbf.PrimitiveState(pose=tvcbf.Pose([1.3, 0.8, 0]))
    os_ = tvcbf.ObstacleState(pose=tvcbf.Pose([0, 0, 0]), position_covariance=0.01 ** 2 * np.eye(3))
    opts = tvcbf.PairOptions(params=tvcbf.BarrierParams(k=2), danger="pose")
    assert opts.danger == "pose"
    same = tvcbf.evaluate_pair(robot, rs, bar, os_, opts)
    paper = tvcbf.evaluate_pair(robot, rs, bar, os_, tvcbf.PairOptions(params=tvcbf.BarrierParams(k=2)))
    np.testing.assert_allclose(same.p_D, paper.p_D, atol=1e-12)
    np.testing.assert_array_equal(same.dtheta_D, [0, 0, 0])
    os_.orientation_covariance = np.diag([0, 0, np.radians(5) ** 2])
    os_.cross_covariance = np.zeros((3, 3))
    np.testing.assert_array_equal(os_.orientation_covariance, np.diag([0, 0, np.radians(5) ** 2]))
    pose = tvcbf.evaluate_pair(robot, rs, bar, os_, opts)
    assert pose.dtheta_D[2] > 0.1 and pose.h < paper.h - 0.05
    exact = tvcbf.evaluate_pair(robot, rs, bar, os_, tvcbf.PairOptions(params=tvcbf.BarrierParams(k=2),
                                                                        danger="pose_exact"))
    assert exact.h <= pose.h + 1e-12
    assert tvcbf.SafetyFilterConfig(danger="pose_exact").danger == "pose_exact"
    with pytest.raises(ValueError, match="ObstacleState.orientation_covariance"):
        tvcbf.ObstacleState(orientation_covariance=np.zeros((2, 2)))


@pytest.mark.parametrize("make, field", [
    (lambda: tvcbf.SafetyFilter(tvcbf.SafetyFilterConfig(num_inputs=2, u_min=[0, 0, 0]), [], []),
     "safety_filter.u_min"),
    (lambda: tvcbf.SafetyFilter(tvcbf.SafetyFilterConfig(params=tvcbf.BarrierParams(gamma=-1)), [], []),
     "safety_filter.params.gamma"),
    (lambda: tvcbf.SafetyFilter(tvcbf.SafetyFilterConfig(weights=[1, 0]), [], []), "safety_filter.weights"),
    (lambda: tvcbf.SafetyFilter(tvcbf.SafetyFilterConfig(), [tvcbf.Shape.sphere(1)],
                                [tvcbf.ObstacleModel([tvcbf.Shape.sphere(1)], params=tvcbf.BarrierParams(k=-1))]),
     "obstacles[0].k"),
    (lambda: tvcbf.SafetyFilterConfig(dhdt="dynamic"), "dhdt"),
    (lambda: tvcbf.PairOptions(inflation="both"), "inflation"),
    (lambda: tvcbf.PairOptions(rotation="half"), "rotation"),
    (lambda: tvcbf.SafetyFilterConfig(class_k="cubic"), "class_k"),
    (lambda: tvcbf.SafetyFilterConfig(rotation="half"), "rotation"),
    (lambda: tvcbf.BarrierParams(gamma2=-1).validate(), "barrier.gamma2"),
    (lambda: tvcbf.class_k(1.0, tvcbf.BarrierParams(), "cubic"), "mode"),
    (lambda: tvcbf.BarrierParams(beta=0).validate(), "barrier.beta"),
    (lambda: tvcbf.evaluate_pair(tvcbf.Shape.sphere(1), tvcbf.PrimitiveState(), tvcbf.Shape.sphere(1),
                                 tvcbf.ObstacleState(), tvcbf.PairOptions(params=tvcbf.BarrierParams(gamma=0))),
     "options.params.gamma"),
    (lambda: tvcbf.ObstacleState(velocity=[1, 2]), "ObstacleState.velocity"),
    (lambda: tvcbf.RobotPrimitiveState(jacobian=np.zeros((3, 2))), "RobotPrimitiveState.jacobian"),
])
def test_bad_configuration_raises_value_error_naming_the_field(make, field):
    with pytest.raises(ValueError) as info:
        make()
    assert str(info.value).startswith(field), str(info.value)


def test_far_field_options():
    """docs/spinning.md: kappa(h) of class_k, and the filter's row under the options."""
    p = tvcbf.BarrierParams(gamma=1.5, beta=1.03, gamma2=0.5)
    for h in [-0.7, 0.0]:
        for mode in ["linear", "quadratic", "log"]:
            assert tvcbf.class_k(h, p, mode) == 1.5 * h
    assert tvcbf.class_k(2.0, p, "quadratic") == pytest.approx(1.5 * 2 + 0.5 * 4)
    assert tvcbf.class_k(2.0, p, "log") == pytest.approx(1.5 * 3.03 * np.log(3.03 / 1.03))
    robot = [tvcbf.RobotPrimitiveState(jacobian=np.vstack([np.eye(2), np.zeros((4, 2))]))]
    bar = [tvcbf.ObstacleModel([tvcbf.Shape.box([3.0, 0.3, 1.0])])]
    obs = [tvcbf.ObstacleState(pose=tvcbf.Pose([8, 0, 0]), angular_velocity=[0, 0, 1.5])]
    bounds = {}
    for ck, rot in [("linear", "full"), ("quadratic", "full"), ("linear", "clearance")]:
        cfg = tvcbf.SafetyFilterConfig(params=p, class_k=ck, rotation=rot, cull_far_pairs=False)
        assert (cfg.class_k, cfg.rotation) == (ck, rot)
        f = tvcbf.SafetyFilter(cfg, [tvcbf.Shape.sphere(0.4)], bar)
        out = f.step(robot, obs, [0.0, 0.0])
        pb = out.pairs[0]
        kappa = tvcbf.class_k(pb.h, p, ck)
        assert f.barrier_bounds[0] == pytest.approx(-kappa - pb.dhdt)
        bounds[(ck, rot)] = (f.barrier_bounds[0], pb.dhdt)
    # The quadratic kappa and the clearance term both relax the far row.
    assert bounds[("quadratic", "full")][0] < bounds[("linear", "full")][0]
    assert abs(bounds[("linear", "clearance")][1]) <= abs(bounds[("linear", "full")][1])


def test_step_size_errors():
    f = tvcbf.SafetyFilter(tvcbf.SafetyFilterConfig(), [tvcbf.Shape.sphere(0.5)],
                           [tvcbf.ObstacleModel([tvcbf.Shape.sphere(1.0)])])
    obs = [tvcbf.ObstacleState(pose=tvcbf.Pose([5, 0, 0]))]
    with pytest.raises(ValueError, match="^u_ref must be a vector of 2 numbers"):
        f.step([planar_state([0, 0, 0], [0, 0])], obs, [1, 2, 3])
    with pytest.raises(ValueError, match="^robot must have one RobotPrimitiveState per robot shape"):
        f.step([], obs, [1, 2])
    with pytest.raises(ValueError, match=r"^robot\[0\]\.jacobian must be 6 x num_inputs"):
        f.step([tvcbf.RobotPrimitiveState(jacobian=np.zeros((6, 3)))], obs, [1, 2])
    with pytest.raises(ValueError, match="^obstacles must have one ObstacleState"):
        f.step([planar_state([0, 0, 0], [0, 0])], [], [1, 2])


def relaxed_step(relaxation):
    """An obstacle closing at 8 m/s, 1 m away, U = [-1, 1]^2: infeasible."""
    config = tvcbf.SafetyFilterConfig(num_inputs=2, u_min=[-1, -1], u_max=[1, 1], relaxation=relaxation)
    f = tvcbf.SafetyFilter(config, [tvcbf.Shape.sphere(0.5)], [tvcbf.ObstacleModel([tvcbf.Shape.sphere(0.5)])])
    obs = [tvcbf.ObstacleState(pose=tvcbf.Pose([1.5, 0, 0]), velocity=[-8, 0, 0])]
    return f.step([planar_state([0, 0, 0], [0, 0])], obs, [1, 0])


def test_relaxation_modes():
    hard, soft, clip = (relaxed_step(m) for m in ("hard_bounds", "soft_bounds", "soft_bounds_clip"))
    assert hard.status == soft.status == clip.status == "relaxed"
    assert abs(hard.u[0] + 1) < 1e-9  # the strongest escape within U
    assert soft.u[0] < -1 - 1e-3      # the least-squares command leaves U ...
    assert abs(clip.u[0] + 1) < 1e-9  # ... and is clipped back
    assert soft.max_slack < hard.max_slack  # leaving U violates the barrier row less
    assert tvcbf.SafetyFilterConfig(relaxation="soft_bounds").relaxation == "soft_bounds"
    with pytest.raises(ValueError, match="relaxation"):
        tvcbf.SafetyFilterConfig(relaxation="soft")


def test_escape_horizon_leaves_a_pinch():
    """Three spheres 1.8 m away closing at 3 m/s from 0, 120 and 240 degrees: the relaxed
    command stays between them; escape='horizon' picks a strictly better constant command."""
    def step(escape, **kw):
        config = tvcbf.SafetyFilterConfig(num_inputs=2, u_min=[-2, -2], u_max=[2, 2], escape=escape, **kw)
        spheres = [tvcbf.ObstacleModel([tvcbf.Shape.sphere(0.6)]) for _ in range(3)]
        f = tvcbf.SafetyFilter(config, [tvcbf.Shape.sphere(0.4)], spheres)
        obs = []
        for a in (0.0, 2 * math.pi / 3, 4 * math.pi / 3):
            d = np.array([math.cos(a), math.sin(a), 0.0])
            obs.append(tvcbf.ObstacleState(pose=tvcbf.Pose(list(1.8 * d)), velocity=list(-3 * d)))
        return f.step([planar_state([0, 0, 0], [0, 0])], obs, [0.5, 0])
    none, esc = step("none"), step("horizon", escape_trust=0.0)
    assert none.status == esc.status == "relaxed"
    assert not none.escaped and none.escape_candidates == 0
    assert esc.escaped and esc.escape_candidates > 2 and esc.escape_solves > 0
    assert esc.escape_h > esc.escape_h_relaxed
    assert abs(np.abs(esc.u).max() - 2) < 1e-9  # trust 0: the candidate itself, on U's boundary
    assert np.linalg.norm(np.asarray(esc.u) - np.asarray(none.u)) > 0.5
    c = tvcbf.SafetyFilterConfig(escape="horizon", escape_horizon=0.5, escape_steps=4, escape_speed=3.0)
    assert (c.escape, c.escape_horizon, c.escape_steps, c.escape_speed) == ("horizon", 0.5, 4, 3.0)
    with pytest.raises(ValueError, match="escape"):
        tvcbf.SafetyFilterConfig(escape="mpc")
    with pytest.raises(ValueError, match="safety_filter.escape_steps"):
        tvcbf.SafetyFilter(tvcbf.SafetyFilterConfig(u_min=[-1, -1], u_max=[1, 1], escape="horizon", escape_steps=0),
                           [tvcbf.Shape.sphere(0.5)], [])
    with pytest.raises(ValueError, match="safety_filter.escape_speed"):  # U = R^2 needs a speed
        tvcbf.SafetyFilter(tvcbf.SafetyFilterConfig(escape="horizon"), [tvcbf.Shape.sphere(0.5)], [])
