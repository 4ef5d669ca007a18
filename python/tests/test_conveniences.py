"""The newcomer's conveniences (docs/quickstart.md): the all-pairs query and
d alpha*/dq against finite differences, ObstacleState.from_estimate for both
estimators, planar_robot_states, tvcbf.distance (FCL) against closed forms
and alpha*, and the loud misuse cases (queries before forward_kinematics,
k > 0 with a zero covariance, a URDF given to load_robot_file, a padded
polygon robot primitive, one set of estimator defaults)."""

import math
import warnings

import numpy as np
import pytest

import tvcbf


@pytest.fixture(scope="module")
def fr3(fr3_file):
    return tvcbf.load_robot_file(fr3_file)


QBAR = np.array([0, -math.pi / 4, 0, -3 * math.pi / 4, 0, math.pi / 2, math.pi / 4])


def test_all_pairs_against_compute_scaling_and_finite_differences(fr3):
    data = tvcbf.RobotData(fr3)
    rng = np.random.default_rng(3)
    obstacles = [tvcbf.Shape.box([0.9, 0.6, 0.02]), tvcbf.Shape.sphere(0.1)]
    for _ in range(3):
        q = QBAR + rng.normal(0, 0.3, 7)
        poses = [tvcbf.Pose([0.35, 0, 0.85 + 0.05 * rng.normal()]), tvcbf.Pose([0.7, 0.1 * rng.normal(), 0.4])]
        tvcbf.forward_kinematics(fr3, data, q)
        pairs = tvcbf.compute_robot_scalings(fr3, data, obstacles, poses, beta=1.1)
        assert len(pairs) == fr3.num_primitives * 2
        assert [(p.primitive, p.obstacle) for p in pairs] == [(i, j) for i in range(fr3.num_primitives)
                                                              for j in range(2)]
        for p in pairs:
            A, X_A = fr3.shapes[p.primitive], data.primitive_poses[p.primitive]
            ref = tvcbf.compute_scaling(A, X_A, obstacles[p.obstacle], poses[p.obstacle])
            assert p.ok and p.alpha == ref.alpha and p.h == pytest.approx(ref.alpha - 1.1, abs=1e-15)
            J = tvcbf.primitive_jacobian(fr3, data, p.primitive)
            np.testing.assert_allclose(p.dalpha_dq, J.T @ ref.grad_A, rtol=1e-12, atol=1e-14)
            np.testing.assert_allclose(
                tvcbf.scaling_joint_gradient(fr3, data, p.primitive, ref.grad_A), p.dalpha_dq, rtol=1e-14, atol=0)
            np.testing.assert_array_equal(p.grad_obstacle, ref.grad_B)
        # Central differences for the closest pair.
        c = min(pairs, key=lambda p: p.alpha)
        d2 = tvcbf.RobotData(fr3)
        eps = 1e-5
        for k in range(7):
            a = []
            for s in (eps, -eps):
                qk = q.copy()
                qk[k] += s
                tvcbf.forward_kinematics(fr3, d2, qk)
                a.append(tvcbf.compute_scaling(fr3.shapes[c.primitive], d2.primitive_poses[c.primitive],
                                               obstacles[c.obstacle], poses[c.obstacle]).alpha)
            fd = (a[0] - a[1]) / (2 * eps)
            assert c.dalpha_dq[k] == pytest.approx(fd, rel=1e-5, abs=1e-5)


def test_queries_before_forward_kinematics_raise(fr3):
    data = tvcbf.RobotData(fr3)
    assert not data.has_kinematics
    for call in (lambda: tvcbf.primitive_jacobian(fr3, data, 0), lambda: data.primitive_poses,
                 lambda: data.frame_poses, lambda: tvcbf.frame_jacobian(fr3, data, 1),
                 lambda: tvcbf.joint_inertia_diagonal(fr3, data), lambda: tvcbf.primitive_poses(fr3, data),
                 lambda: data.q, lambda: data.joint_axes,
                 lambda: tvcbf.compute_robot_scalings(fr3, data, [tvcbf.Shape.sphere(0.1)], [tvcbf.Pose([1, 0, 0])])):
        with pytest.raises(RuntimeError, match="forward_kinematics|ForwardKinematics"):
            call()
    tvcbf.forward_kinematics(fr3, data, QBAR)
    assert data.has_kinematics and len(data.primitive_poses) == fr3.num_primitives


def test_obstacle_state_from_either_estimate():
    kf = tvcbf.CvKalmanFilter()
    kf.update(0.0, [1, 2, 0])
    kf.update(0.1, [0.9, 2.05, 0])
    e = kf.estimate
    o = tvcbf.ObstacleState.from_estimate(e, rotation=tvcbf.exp_so3([0, 0, 0.5]), angular_velocity=[0, 0, 1],
                                          fd_dt=0.01)
    np.testing.assert_array_equal(o.pose.position, e.position)
    np.testing.assert_array_equal(o.velocity, e.velocity)
    np.testing.assert_array_equal(o.position_covariance, e.covariance[:3, :3])
    np.testing.assert_allclose(o.pose_next.position, e.position + 0.01 * e.velocity, rtol=1e-15)
    assert o.fd_dt == 0.01
    ekf = tvcbf.PoseEkf()
    ekf.update(0.0, [0.3, 0, 1], [1, 0, 0, 0])
    ekf.update(0.01, [0.3, 0, 0.99], [1, 0, 0, 0])
    pe = ekf.estimate
    po = tvcbf.ObstacleState.from_estimate(pe)
    np.testing.assert_array_equal(po.orientation_covariance, pe.covariance[6:9, 6:9])
    np.testing.assert_array_equal(po.cross_covariance, pe.covariance[0:3, 6:9])
    np.testing.assert_array_equal(po.angular_velocity, pe.angular_velocity)
    with pytest.raises(ValueError, match="R_WO"):
        tvcbf.ObstacleState.from_estimate(e, rotation=2 * np.eye(3))


def test_planar_robot_states():
    states = tvcbf.planar_robot_states([(0.3, 0), (-0.3, 0.1, 0)], [1, 2], [0.5, -0.25])
    assert len(states) == 2
    np.testing.assert_array_equal(states[1].pose.position, [0.7, 2.1, 0])
    np.testing.assert_array_equal(states[0].velocity, [0.5, -0.25, 0])
    J = np.zeros((6, 2))
    J[0, 0] = J[1, 1] = 1
    np.testing.assert_array_equal(states[0].jacobian, J)
    with pytest.raises(ValueError, match=r"offsets\[0\]"):
        tvcbf.planar_robot_states([(0.3,)], [0, 0], [0, 0])


def test_distance_against_closed_forms_and_alpha():
    s1, s2 = tvcbf.Shape.sphere(1.0), tvcbf.Shape.sphere(0.5)
    r = tvcbf.distance(s1, tvcbf.Pose([0, 0, 0]), s2, tvcbf.Pose([3, 0, 0]))
    assert not r.contact and r.distance == pytest.approx(1.5, abs=1e-6)
    np.testing.assert_allclose(r.p_A, [1, 0, 0], atol=1e-5)
    np.testing.assert_allclose(r.p_B, [2.5, 0, 0], atol=1e-5)
    r = tvcbf.distance(s1, tvcbf.Pose([0, 0, 0]), s2, tvcbf.Pose([0, 1.2, 0]))
    assert r.contact and r.distance == pytest.approx(-0.3, abs=1e-4)
    # alpha* > 1 exactly when the distance is > 0 (random boxes and capsules).
    rng = np.random.default_rng(1)
    box, cap = tvcbf.Shape.box([0.6, 0.3, 0.2]), tvcbf.Shape.capsule(0.1, 0.5)
    for _ in range(40):
        X_A = tvcbf.Pose(rng.normal(0, 0.1, 3), tvcbf.exp_so3(rng.normal(0, 1, 3)))
        X_B = tvcbf.Pose(rng.normal(0, 0.5, 3), tvcbf.exp_so3(rng.normal(0, 1, 3)))
        d = tvcbf.distance(box, X_A, cap, X_B)
        if abs(d.distance) > 1e-4:
            assert (tvcbf.compute_scaling(box, X_A, cap, X_B).alpha > 1) == (d.distance > 0)
        if not d.contact:
            assert np.linalg.norm(d.p_B - d.p_A) == pytest.approx(d.distance, abs=1e-6)
    with pytest.raises(ValueError, match="padded_polygon"):
        pp = tvcbf.Shape.padded_polygon([[1, 0], [-1, 1], [-1, -1]], [1, 1, 1], 0.1)
        tvcbf.distance(s1, tvcbf.Pose(), pp, tvcbf.Pose([3, 0, 0]))


def test_k_without_covariance_warns_once():
    config = tvcbf.SafetyFilterConfig(num_inputs=2, u_min=[-1, -1], u_max=[1, 1], params=tvcbf.BarrierParams(k=1.0))
    flt = tvcbf.SafetyFilter(config, [tvcbf.Shape.sphere(0.5)], [tvcbf.ObstacleModel([tvcbf.Shape.sphere(1.0)])])
    robot = tvcbf.planar_robot_states([(0, 0)], [0, 0], [0, 0])
    bare = [tvcbf.ObstacleState(pose=tvcbf.Pose([3, 0, 0]), velocity=[-1, 0, 0])]
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        out = flt.step(robot, bare, [1, 0])
        flt.step(robot, bare, [1, 0])
    assert out.num_k_without_covariance == 1
    runtime = [x for x in w if issubclass(x.category, RuntimeWarning)]
    assert len(runtime) == 1
    assert "zero position_covariance" in str(runtime[0].message)
    covered = [tvcbf.ObstacleState(pose=tvcbf.Pose([3, 0, 0]), velocity=[-1, 0, 0],
                                   position_covariance=0.01 * np.eye(3))]
    assert flt.step(robot, covered, [1, 0]).num_k_without_covariance == 0
    # k = 0: nothing to warn about.
    plain = tvcbf.SafetyFilter(tvcbf.SafetyFilterConfig(num_inputs=2, u_min=[-1, -1], u_max=[1, 1]),
                               [tvcbf.Shape.sphere(0.5)], [tvcbf.ObstacleModel([tvcbf.Shape.sphere(1.0)])])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert plain.step(robot, bare, [1, 0]).num_k_without_covariance == 0


def test_load_robot_file_on_a_urdf_says_so(source_dir):
    with pytest.raises(tvcbf.RobotFileError, match="this is a URDF"):
        tvcbf.load_robot_file(str(source_dir / "models" / "fr3" / "fr3.urdf"))


def test_padded_polygon_robot_primitive_says_why(tmp_path, source_dir):
    text = (source_dir / "tests" / "malformed" / "scenarios" / "robot_primitive_padded_polygon_no_params.yaml").read_text()
    f = tmp_path / "pp.yaml"
    f.write_text(text)
    with pytest.raises(tvcbf.ScenarioError, match="must not be padded_polygon for a robot primitive.*FCL"):
        tvcbf.load_scenario(str(f))


def test_one_set_of_estimator_defaults():
    kf, ekf = tvcbf.CvKalmanSettings(), tvcbf.PoseEkfSettings()
    assert kf.initial_velocity_std == ekf.initial_velocity_std == 5.0
    np.testing.assert_array_equal(kf.process_noise_density, 0.1 * np.eye(3))
    np.testing.assert_array_equal(ekf.acceleration_noise_density, 0.1 * np.eye(3))
    assert ekf.initial_angular_velocity_std == 2.0
    # The scenario loader's side: ScenarioFile.EstimatorDefaultsAreTheLibrarys (C++).
