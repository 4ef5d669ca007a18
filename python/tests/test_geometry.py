"""Pose, Shape and compute_scaling: closed forms, finite-difference gradients, errors."""

import math

import numpy as np
import pytest

import tvcbf


def random_rotation(rng):
    return tvcbf.exp_so3(rng.normal(size=3))


def test_two_spheres_closed_form_both_methods():
    rng = np.random.default_rng(1)
    for _ in range(20):
        R1, R2 = rng.uniform(0.1, 2.0, size=2)
        p1, p2 = rng.normal(size=3) * 3, rng.normal(size=3) * 3
        X1 = tvcbf.Pose(p1, random_rotation(rng))
        X2 = tvcbf.Pose(p2, random_rotation(rng))
        d = p2 - p1
        closed = np.linalg.norm(d) / (R1 + R2)
        for method in ("raycast", "ipm"):
            r = tvcbf.compute_scaling(tvcbf.Shape.sphere(R1), X1, tvcbf.Shape.sphere(R2), X2, method=method)
            assert r.ok and r.status == "solved"
            assert r.alpha == pytest.approx(closed, rel=1e-9)
            # d alpha / d r_B = d / (|d| (R1 + R2)); translation gradients are +-n, no torque for spheres.
            n = d / (np.linalg.norm(d) * (R1 + R2))
            np.testing.assert_allclose(r.n_W, n, atol=1e-7)
            np.testing.assert_allclose(r.grad_B[:3], n, atol=1e-7)
            np.testing.assert_allclose(r.grad_A[:3], -n, atol=1e-7)
            np.testing.assert_allclose(r.grad_A[3:], 0, atol=1e-7)
            # The witness point divides the centre line in the ratio R1 : R2.
            np.testing.assert_allclose(r.p_W, p1 + d * R1 / (R1 + R2), atol=1e-7)


def test_scaled_spheres():
    r = tvcbf.compute_scaling(tvcbf.Shape.sphere(0.5), tvcbf.Pose(), tvcbf.Shape.sphere(1.5), tvcbf.Pose([3, 4, 0]),
                              scale_A=2.0, scale_B=0.5)
    assert r.alpha == pytest.approx(5.0 / (2.0 * 0.5 + 0.5 * 1.5), rel=1e-10)


def alpha_at(A, X_A, B, X_B, method):
    return tvcbf.compute_scaling(A, X_A, B, X_B, method=method).alpha


@pytest.mark.parametrize("method", ["raycast", "ipm"])
def test_gradients_match_finite_differences(method):
    rng = np.random.default_rng(7)
    pairs = [
        (tvcbf.Shape.capsule(0.09, 0.15), tvcbf.Shape.box([0.9, 0.6, 0.02])),
        (tvcbf.Shape.ellipsoid([0.3, 0.2, 0.5]), tvcbf.Shape.cylinder(0.2, 0.6)),
        (tvcbf.Shape.cone(0.5, 0.4), tvcbf.Shape.sphere(0.3)),
    ]
    h = 1e-6
    for A, B in pairs:
        for _ in range(5):
            X_A = tvcbf.Pose(rng.normal(size=3) * 0.2, random_rotation(rng))
            X_B = tvcbf.Pose(rng.normal(size=3) * 0.2 + np.array([1.5, 0.3, 0.2]), random_rotation(rng))
            r = tvcbf.compute_scaling(A, X_A, B, X_B, method=method)
            assert r.ok
            for grad, which in ((r.grad_A, "A"), (r.grad_B, "B")):
                fd = np.zeros(6)
                for k in range(6):
                    e = np.zeros(6)
                    e[k] = h
                    if which == "A":
                        fd[k] = (alpha_at(A, X_A.perturbed(e), B, X_B, method)
                                 - alpha_at(A, X_A.perturbed(-e), B, X_B, method)) / (2 * h)
                    else:
                        fd[k] = (alpha_at(A, X_A, B, X_B.perturbed(e), method)
                                 - alpha_at(A, X_A, B, X_B.perturbed(-e), method)) / (2 * h)
                np.testing.assert_allclose(grad, fd, atol=2e-5 * max(1.0, np.abs(fd).max()),
                                           err_msg=f"{A.type_name} vs {B.type_name}, grad_{which}")


def test_invalid_pose_is_a_status_not_an_exception():
    r = tvcbf.compute_scaling(tvcbf.Shape.sphere(1), tvcbf.Pose([math.nan, 0, 0]), tvcbf.Shape.sphere(1), tvcbf.Pose())
    assert r.status == "invalid_input" and not r.ok and r.alpha == 0


def test_pose_round_trip_and_helpers():
    wxyz = np.array([0.9, 0.1, -0.3, 0.2])
    X = tvcbf.Pose.from_position_quaternion([1, 2, 3], wxyz)
    np.testing.assert_allclose(X.quaternion, wxyz / np.linalg.norm(wxyz), atol=1e-12)
    R = X.rotation
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(X.to_world([1, 0, 0]), np.array([1, 2, 3]) + R[:, 0])
    T = X.matrix()
    np.testing.assert_allclose(T[:3, :3], R)
    np.testing.assert_allclose(T[:3, 3], [1, 2, 3])
    # perturbed: p + dp, exp([dtheta]x) R
    Y = X.perturbed([0.1, 0, 0, 0, 0, 0.5])
    np.testing.assert_allclose(Y.position, [1.1, 2, 3])
    np.testing.assert_allclose(Y.rotation, tvcbf.exp_so3([0, 0, 0.5]) @ R, atol=1e-12)
    # Attributes are copies; assignment changes the pose.
    p = X.position
    p[0] = 100
    assert X.position[0] == 1
    X.position = [4, 5, 6]
    np.testing.assert_allclose(X.position, [4, 5, 6])


def test_shape_queries():
    box = tvcbf.Shape.box([2, 4, 6])
    assert box.type_name == "box"
    np.testing.assert_allclose(box.half_size, [1, 2, 3])
    np.testing.assert_allclose(box.support([1, -1, 1]), [1, -2, 3])
    assert box.gauge([0.5, 0, 0]) == pytest.approx(0.5)
    assert box.bounding_radius == pytest.approx(math.sqrt(14))
    assert box.vertices.shape == (8, 3)
    s = tvcbf.Shape.sphere(2)
    assert s.gauge([0, 3, 0]) == pytest.approx(1.5)
    # A polytope (the unit cube as A x <= b) agrees with the box.
    A = np.vstack([np.eye(3), -np.eye(3)])
    cube = tvcbf.Shape.polytope(A, np.ones(6))
    assert cube.type_name == "polytope" and cube.num_halfspaces == 6
    np.testing.assert_allclose(cube.support([1, 1, -1]), [1, 1, -1], atol=1e-12)
    poly = tvcbf.Shape.padded_polygon([[1, 0], [-1, 0], [0, 1], [0, -1]], [1, 1, 1, 1], 0.1)
    assert poly.type_name == "padded_polygon"
    assert poly.bounding_radius == pytest.approx(math.sqrt(2) + 0.1)
    P = np.diag([1 / 0.09, 1 / 0.04, 1 / 0.25])
    e = tvcbf.Shape.ellipsoid_from_matrix(P)
    assert e.gauge([0.3, 0, 0]) == pytest.approx(1.0)
    assert repr(tvcbf.Shape.capsule(0.1, 0.2)) == "Shape.capsule(radius=0.1, length=0.2)"


@pytest.mark.parametrize("make, field", [
    (lambda: tvcbf.Shape.sphere(-1), "sphere.radius"),
    (lambda: tvcbf.Shape.capsule(0.1, 0), "capsule.length"),
    (lambda: tvcbf.Shape.cone(1, 2), "cone.half_angle"),
    (lambda: tvcbf.Shape.box([1, 2]), "box.size"),
    (lambda: tvcbf.Shape.box([1, -2, 3]), "box.size"),
    (lambda: tvcbf.Shape.ellipsoid("abc"), "ellipsoid.semi_axes"),
    (lambda: tvcbf.Shape.polytope(np.eye(3), np.ones(3)), "polytope.A"),
    (lambda: tvcbf.Shape.polytope(np.ones((6, 2)), np.ones(6)), "polytope.A"),
    (lambda: tvcbf.Pose([1, 2]), "Pose.position"),
    (lambda: tvcbf.Pose(rotation=np.eye(2)), "Pose.rotation"),
    (lambda: tvcbf.Pose.from_position_quaternion([0, 0, 0], [0, 0, 0, 0]), "quaternion"),
    (lambda: tvcbf.ScalingSettings(method="newton"), "scaling.method"),
    (lambda: tvcbf.compute_scaling(tvcbf.Shape.sphere(1), tvcbf.Pose(), tvcbf.Shape.sphere(1), tvcbf.Pose(),
                                   method="fast"), "method"),
])
def test_bad_input_raises_value_error_naming_the_field(make, field):
    with pytest.raises(ValueError) as info:
        make()
    assert str(info.value).startswith(field), str(info.value)


def test_value_error_keeps_the_cpp_message():
    with pytest.raises(ValueError, match=r"^sphere\.radius must be finite and > 0, got -1$"):
        tvcbf.Shape.sphere(-1)
