#!/usr/bin/env python3
"""fr3_loop: the FR3 arm (models/fr3/collision.yaml: URDF chain + six capsules
and a hand sphere) under joint-velocity control, a board coming down onto the
wrist, in a hand-written loop: pose EKF on the board's measured pose, forward
kinematics and primitive Jacobians, PD reference towards qbar, the
joint-velocity and joint-position limits as input bounds, and the TVCBF-QP
over every primitive x board pair (k = 3 on the EKF's covariance). The plant
is an ideal integrator q += dt u.

The C++ twin is examples/cpp/fr3_loop.cc (same output).
Run: PYTHONPATH=build/python /usr/bin/python3 examples/python/fr3_loop.py [ROBOT_FILE]
"""

import math
import pathlib
import sys

import numpy as np

import tvcbf

SOURCE_DIR = pathlib.Path(__file__).resolve().parents[2]


def main(argv):
    robot_file = argv[1] if len(argv) > 1 else str(SOURCE_DIR / "models" / "fr3" / "collision.yaml")
    model = tvcbf.load_robot_file(robot_file)
    data = tvcbf.RobotData(model)
    n, P = model.nq, model.num_primitives
    names = model.primitive_names

    pi = math.pi
    qbar = np.array([0, -pi / 4, 0, -3 * pi / 4, 0, pi / 2, pi / 4])
    tvcbf.forward_kinematics(model, data, qbar)
    hand0 = data.primitive_poses[P - 1].position
    print("FR3: %d joints, %d primitives; %s at qbar: (%.4f, %.4f, %.4f)" % (n, P, names[P - 1], *hand0))

    # The board: horizontal, x = 0.35, coming down from z = 1.4 at 0.6 m/s onto
    # the wrist and stopping at z = 0.75 (as scenarios/fr3_board_top.yaml).
    board = tvcbf.Shape.box([0.9, 0.6, 0.02])
    board_q = np.array([1.0, 0.0, 0.0, 0.0])

    ekf = tvcbf.PoseEkf(tvcbf.PoseEkfSettings(
        position_measurement_covariance=1e-6 * np.eye(3),
        rotation_measurement_covariance=1e-4 * np.eye(3),
        acceleration_noise_density=2.0 * np.eye(3),
        angular_acceleration_noise_density=0.5 * np.eye(3)))

    v_max = model.velocity_limits
    config = tvcbf.SafetyFilterConfig(
        num_inputs=n,
        params=tvcbf.BarrierParams(gamma=1.0, beta=1.03, k=3.0),  # noise-aware pose on the EKF's covariance
        u_min=-v_max, u_max=v_max)
    flt = tvcbf.SafetyFilter(config, model.shapes, [tvcbf.ObstacleModel([board])])

    dt, kp, kd, g = 0.01, 2.0, 0.1, 5.0
    q_min, q_max = model.position_lower_limits, model.position_upper_limits
    q = qbar.copy()
    qdot = np.zeros(n)
    counts = {}
    min_h, min_alpha_true, max_dev, min_h_primitive = math.inf, math.inf, 0.0, -1
    ticks = 200
    for tick in range(ticks):
        t = tick * dt
        # Motion capture (exact here) -> EKF -> the estimate one period ahead.
        board_p = np.array([0.35, 0.0, max(0.75, 1.4 - 0.6 * t)])
        ekf.update(t, board_p, board_q)
        e = ekf.predict_at(t + dt)
        obstacles = [tvcbf.ObstacleState(pose=e.pose, velocity=e.velocity, angular_velocity=e.angular_velocity,
                                         position_covariance=e.position_covariance)]
        # Kinematics of every primitive.
        tvcbf.forward_kinematics(model, data, q)
        poses = data.primitive_poses
        robot = []
        X_true = tvcbf.Pose(board_p)  # ground truth at the board's true pose
        for i in range(P):
            J = tvcbf.primitive_jacobian(model, data, i)
            robot.append(tvcbf.RobotPrimitiveState(pose=poses[i], velocity=J[:3] @ qdot, jacobian=J))
        # Every primitive x the board at its true pose in one call (the all-pairs query).
        truth = tvcbf.compute_robot_scalings(model, data, [board], [X_true])
        min_alpha_true = min([min_alpha_true] + [p.alpha for p in truth])
        # PD reference and input bounds (velocity limits, position limits as g (q_lim - q)).
        u_ref = kp * (qbar - q) - kd * qdot
        lb = np.maximum(-v_max, g * (q_min - q))
        ub = np.minimum(v_max, g * (q_max - q))
        out = flt.step(robot, obstacles, u_ref, lb, ub)
        counts[out.status] = counts.get(out.status, 0) + 1
        for i, pair in enumerate(out.pairs):
            if pair.h < min_h:
                min_h, min_h_primitive = pair.h, i
        qdot = out.u
        q = q + dt * qdot
        max_dev = max(max_dev, np.max(np.abs(q - qbar)))
    tvcbf.forward_kinematics(model, data, q)
    hand = data.primitive_poses[P - 1].position
    print("board from z = 1.40 m down to 0.75 m at 0.60 m/s, %d ticks of %.0f ms" % (ticks, 1e3 * dt))
    print("TVCBF: min h %.4f (%s), min alpha* at the true pose %.4f (%s), max |q - qbar| %.4f rad"
          % (min_h, names[min_h_primitive], min_alpha_true, "clear" if min_alpha_true > 1 else "COLLIDED", max_dev))
    print("  %s at the end: (%.4f, %.4f, %.4f); ticks:" % (names[P - 1], *hand)
          + "".join(" %s %d" % (k, counts[k]) for k in sorted(counts)))
    return 0 if min_alpha_true > 1 else 1  # alpha* > 1: no contact


if __name__ == "__main__":
    sys.exit(main(sys.argv))
