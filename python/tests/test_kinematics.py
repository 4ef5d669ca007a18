"""FR3 kinematics: FK against an independent numpy FK from the URDF, Jacobians
against finite differences, robot-file and argument errors."""

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import tvcbf


def rpy_matrix(r, p, y):
    Rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    Ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    Rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def axis_angle(axis, angle):
    return tvcbf.exp_so3(np.asarray(axis, dtype=float) / np.linalg.norm(axis) * angle)


def urdf_fk(urdf_file, base, q):
    """World poses {link: (p, R)} of the chain from `base`, joints in order (independent of tvcbf)."""
    joints = {}
    for j in ET.parse(urdf_file).getroot().iter("joint"):
        o = j.find("origin")
        xyz = [float(x) for x in o.get("xyz", "0 0 0").split()] if o is not None else [0, 0, 0]
        rpy = [float(x) for x in o.get("rpy", "0 0 0").split()] if o is not None else [0, 0, 0]
        a = j.find("axis")
        axis = [float(x) for x in a.get("xyz").split()] if a is not None else [1, 0, 0]
        joints[j.find("parent").get("link")] = (j.get("type"), j.find("child").get("link"), np.array(xyz),
                                                rpy_matrix(*rpy), axis)
    poses = {base: (np.zeros(3), np.eye(3))}
    link, k = base, 0
    while link in joints:
        jtype, child, xyz, R_PJ, axis = joints[link]
        p, R = poses[link]
        pj, Rj = p + R @ xyz, R @ R_PJ
        if jtype in ("revolute", "continuous"):
            Rj = Rj @ axis_angle(axis, q[k])
            k += 1
        elif jtype == "prismatic":
            pj = pj + Rj @ (np.asarray(axis) * q[k])
            k += 1
        poses[child] = (pj, Rj)
        link = child
    return poses


@pytest.fixture(scope="module")
def fr3(fr3_file):
    return tvcbf.load_robot_file(fr3_file)


def random_q(model, rng):
    lo, hi = model.position_lower_limits, model.position_upper_limits
    return rng.uniform(lo + 0.1, hi - 0.1)


def test_model_description(fr3):
    assert fr3.nq == 7 and fr3.num_primitives == 7
    assert fr3.joint_names == [f"fr3_joint{i}" for i in range(1, 8)]
    assert fr3.joint_types == ["revolute"] * 7
    assert fr3.primitive_names[-1] == "hand"
    assert [s.type_name for s in fr3.shapes] == ["capsule"] * 6 + ["sphere"]
    assert fr3.frame_names[0] == "fr3_link0" and fr3.frame_names[-1] == "fr3_hand_tcp"
    assert np.all(fr3.velocity_limits > 0) and np.all(fr3.position_lower_limits < fr3.position_upper_limits)


def test_forward_kinematics_matches_an_independent_urdf_fk(fr3, source_dir):
    rng = np.random.default_rng(11)
    data = tvcbf.RobotData(fr3)
    for _ in range(10):
        q = random_q(fr3, rng)
        tvcbf.forward_kinematics(fr3, data, q)
        np.testing.assert_array_equal(data.q, q)
        ref = urdf_fk(str(source_dir / "models" / "fr3" / "fr3.urdf"), "fr3_link0", q)
        frames = data.frame_poses
        for f, name in enumerate(fr3.frame_names):
            p, R = ref[name]
            np.testing.assert_allclose(frames[f].position, p, atol=1e-12, err_msg=name)
            np.testing.assert_allclose(frames[f].rotation, R, atol=1e-12, err_msg=name)
        # Primitive poses = link frame pose composed with X_LP.
        for i, (link, X_LP) in enumerate(zip(fr3.primitive_frames, fr3.primitive_offsets)):
            X_WL = frames[fr3.frame_index(link)]
            X_WP = data.primitive_poses[i]
            np.testing.assert_allclose(X_WP.position, X_WL.to_world(X_LP.position), atol=1e-12)
            np.testing.assert_allclose(X_WP.rotation, X_WL.rotation @ X_LP.rotation, atol=1e-12)


def test_jacobians_match_finite_differences(fr3):
    rng = np.random.default_rng(12)
    data, d2 = tvcbf.RobotData(fr3), tvcbf.RobotData(fr3)
    h = 1e-6
    for _ in range(5):
        q = random_q(fr3, rng)
        tvcbf.forward_kinematics(fr3, data, q)
        for i in range(fr3.num_primitives):
            J = tvcbf.primitive_jacobian(fr3, data, i)
            assert J.shape == (6, 7)
            R0 = data.primitive_poses[i].rotation
            fd = np.zeros((6, 7))
            for j in range(7):
                e = np.zeros(7)
                e[j] = h
                tvcbf.forward_kinematics(fr3, d2, q + e)
                Xp = d2.primitive_poses[i]
                tvcbf.forward_kinematics(fr3, d2, q - e)
                Xm = d2.primitive_poses[i]
                fd[:3, j] = (Xp.position - Xm.position) / (2 * h)
                S = (Xp.rotation - Xm.rotation) / (2 * h) @ R0.T  # = [w]x
                fd[3:, j] = [S[2, 1], S[0, 2], S[1, 0]]
            np.testing.assert_allclose(J, fd, atol=1e-8, err_msg=fr3.primitive_names[i])
        # The hand TCP frame's Jacobian by name and by index agree; a point Jacobian at the frame origin too.
        tcp = fr3.frame_index("fr3_hand_tcp")
        Jf = tvcbf.frame_jacobian(fr3, data, "fr3_hand_tcp")
        np.testing.assert_array_equal(Jf, tvcbf.frame_jacobian(fr3, data, tcp))
        np.testing.assert_allclose(tvcbf.point_jacobian(fr3, data, tcp, data.frame_poses[tcp].position), Jf, atol=1e-15)


def test_kinematics_errors(fr3, source_dir):
    data = tvcbf.RobotData(fr3)
    with pytest.raises(ValueError, match="^q must be a vector of 7 numbers"):
        tvcbf.forward_kinematics(fr3, data, np.zeros(6))
    tvcbf.forward_kinematics(fr3, data, np.zeros(7))
    with pytest.raises(ValueError, match=r"^primitive must be in \[0, 7\), got 9"):
        tvcbf.primitive_jacobian(fr3, data, 9)
    with pytest.raises(ValueError, match="fr3_link42"):
        fr3.frame_index("fr3_link42")
    with pytest.raises(tvcbf.RobotFileError) as info:
        tvcbf.load_robot_file(str(source_dir / "models" / "fr3" / "missing.yaml"))
    assert isinstance(info.value, ValueError) and "missing.yaml" in str(info.value)
