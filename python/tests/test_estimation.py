"""CvKalmanFilter and PoseEkf on synthetic tracks; settings errors."""

import math

import numpy as np
import pytest

import tvcbf


def quat_mul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def quat_exp(phi):
    th = np.linalg.norm(phi)
    if th < 1e-15:
        return np.array([1.0, 0, 0, 0])
    return np.concatenate([[math.cos(th / 2)], math.sin(th / 2) * phi / th])


def rotation_angle_between(q1, q2):
    return 2 * math.acos(min(1.0, abs(float(np.dot(q1, q2)))))


def test_pose_ekf_converges_on_a_synthetic_track():
    rng = np.random.default_rng(3)
    sp, sr = 0.002, 0.01  # 2 mm, 0.01 rad
    ekf = tvcbf.PoseEkf(tvcbf.PoseEkfSettings(position_measurement_covariance=sp ** 2 * np.eye(3),
                                              rotation_measurement_covariance=sr ** 2 * np.eye(3),
                                              acceleration_noise_density=0.01 * np.eye(3),
                                              angular_acceleration_noise_density=0.01 * np.eye(3)))
    assert not ekf.initialized
    p0, v = np.array([0.5, -0.2, 1.0]), np.array([0.3, -0.4, 0.1])
    q0, w = np.array([1.0, 0, 0, 0]), np.array([0.2, -0.5, 0.8])  # world-frame angular velocity
    statuses = set()
    dt, T = 0.005, 3.0
    for i in range(int(T / dt) + 1):
        t = i * dt
        p_true = p0 + v * t
        q_true = quat_mul(quat_exp(w * t), q0)  # R(t) = exp([w t]x) R(0)
        z_p = p_true + rng.normal(scale=sp, size=3)
        z_q = quat_mul(quat_exp(rng.normal(scale=sr, size=3)), q_true)
        statuses.add(ekf.update(t, z_p, z_q))
    assert statuses == {"accepted"}
    e = ekf.estimate
    assert e.time == pytest.approx(T)
    np.testing.assert_allclose(e.position, p0 + v * T, atol=3 * sp)
    np.testing.assert_allclose(e.velocity, v, atol=0.02)
    np.testing.assert_allclose(e.angular_velocity, w, atol=0.05)
    assert rotation_angle_between(e.quaternion, quat_mul(quat_exp(w * T), q0)) < 3 * sr
    # The covariance has shrunk far below the initial one and is consistent in size.
    assert np.sqrt(np.diag(e.velocity_covariance)).max() < 0.05
    # Prediction ahead without changing the filter.
    ahead = ekf.predict_at(T + 0.5)
    np.testing.assert_allclose(ahead.position, p0 + v * (T + 0.5), atol=0.02)
    assert ekf.time == pytest.approx(T)
    assert ekf.predict_at(T - 1) is None
    assert ekf.update(T - 1, p0, q0) == "rejected_out_of_order"
    assert ekf.update(T + 0.01, [math.nan, 0, 0], q0) == "rejected_invalid"


def test_cv_kalman_converges_on_a_synthetic_track():
    rng = np.random.default_rng(5)
    s = 0.01
    kf = tvcbf.CvKalmanFilter(tvcbf.CvKalmanSettings(measurement_covariance=s ** 2 * np.eye(3),
                                                     process_noise_density=1e-4 * np.eye(3)))
    p0, v = np.array([5.0, 0, 0]), np.array([-4.0, 0.5, 0])
    for i in range(201):
        t = 0.01 * i
        assert kf.update(t, p0 + v * t + rng.normal(scale=s, size=3)) == "accepted"
    np.testing.assert_allclose(kf.velocity, v, atol=0.05)
    np.testing.assert_allclose(kf.position, p0 + v * 2.0, atol=3 * s)
    assert kf.mean.shape == (6,) and kf.covariance.shape == (6, 6)
    assert kf.predict(2.5) and kf.time == pytest.approx(2.5)
    assert not kf.predict(2.0)


@pytest.mark.parametrize("make, field", [
    (lambda: tvcbf.PoseEkf(tvcbf.PoseEkfSettings(gate_chi2=-1)), "pose_ekf.gate_chi2"),
    (lambda: tvcbf.PoseEkf(tvcbf.PoseEkfSettings(initial_velocity_std=0)), "pose_ekf.initial_velocity_std"),
    (lambda: tvcbf.CvKalmanFilter(tvcbf.CvKalmanSettings(gate_chi2=-1)), "cv_kalman.gate_chi2"),
    (lambda: tvcbf.CvKalmanSettings(measurement_covariance=np.eye(2)), "measurement_covariance"),
    (lambda: tvcbf.PoseEkf().update(0.0, [0, 0, 0], [1, 0, 0]), "z_q"),
])
def test_bad_settings_raise_value_error_naming_the_field(make, field):
    with pytest.raises(ValueError) as info:
        make()
    assert str(info.value).startswith(field), str(info.value)
