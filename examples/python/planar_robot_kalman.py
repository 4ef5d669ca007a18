#!/usr/bin/env python3
"""planar_robot_kalman: a custom two-primitive planar robot (two discs, a
"dumbbell" 0.6 m long) driving right through the path of a disc obstacle
that crosses from above, in a hand-written loop: the obstacle's position is
measured with a deterministic 5 cm wobble (so that the C++ and Python twins
print the same), a constant-velocity Kalman filter estimates it,
ObstacleState.from_estimate hands the estimate (mean, velocity and
covariance) to the filter, planar_robot_states gives both primitives' states
and Jacobians, and the TVCBF-QP (k = 2: the estimate's covariance matters)
filters u_ref. Ground truth: alpha* at the true pose (> 1: no contact).

The C++ twin is examples/cpp/planar_robot_kalman.cc (same output).
Run: PYTHONPATH=build/python /usr/bin/python3 examples/python/planar_robot_kalman.py
"""

import math
import sys

import numpy as np

import tvcbf


def main():
    offsets = [(0.3, 0.0), (-0.3, 0.0)]
    robot_shapes = [tvcbf.Shape.sphere(0.25), tvcbf.Shape.sphere(0.25)]
    disc = tvcbf.Shape.sphere(0.6)

    config = tvcbf.SafetyFilterConfig(num_inputs=2, u_min=[-1.5, -1.5], u_max=[1.5, 1.5], params=tvcbf.BarrierParams(k=2.0))
    flt = tvcbf.SafetyFilter(config, robot_shapes, [tvcbf.ObstacleModel([disc])])
    # The library's defaults, but R for 5 cm and an exact z.
    kf = tvcbf.CvKalmanFilter(tvcbf.CvKalmanSettings(measurement_covariance=np.diag([0.05**2, 0.05**2, 1e-6])))

    dt = 0.01
    p, v = np.array([-4.0, 0.0, 0.0]), np.zeros(3)
    p_o0, v_o = np.array([0.5, 4.0, 0.0]), np.array([0.0, -1.2, 0.0])
    counts = {}
    min_h = min_alpha_true = math.inf
    max_sigma = 0.0
    for tick in range(700):
        t = tick * dt
        p_o = p_o0 + t * v_o
        z = p_o + 0.05 * np.array([math.sin(7.0 * t), math.cos(5.0 * t), 0.0])
        kf.update(t, z)
        obstacle = tvcbf.ObstacleState.from_estimate(kf.predict_at(t + dt))
        max_sigma = max(max_sigma, math.sqrt(obstacle.position_covariance[0, 0]))
        robot = tvcbf.planar_robot_states(offsets, p, v)
        u_ref = np.array([1.0 * (4.0 - p[0]), -1.0 * p[1]])
        out = flt.step(robot, [obstacle], u_ref)
        counts[out.status] = counts.get(out.status, 0) + 1
        min_h = min([min_h] + [pb.h for pb in out.pairs])
        v = np.array([out.u[0], out.u[1], 0.0])
        p = p + dt * v
        for off, shape in zip(offsets, robot_shapes):
            X_R = tvcbf.Pose(p + np.array([off[0], off[1], 0.0]))
            X_O = tvcbf.Pose(p_o0 + (t + dt) * v_o)
            min_alpha_true = min(min_alpha_true, tvcbf.compute_scaling(shape, X_R, disc, X_O).alpha)
    print("two-disc robot, Kalman-estimated disc crossing at 1.2 m/s, 700 ticks of 10 ms")
    print("TVCBF (k = 2): min h %.4f, min alpha* at the true pose %.4f (%s)"
          % (min_h, min_alpha_true, "clear" if min_alpha_true > 1 else "COLLIDED"))
    print("  largest position std of the estimate %.4f m; final position (%.4f, %.4f); ticks:%s"
          % (max_sigma, p[0], p[1], "".join(" %s %d" % (k, counts[k]) for k in sorted(counts))))
    return 0 if min_alpha_true > 1 else 1


if __name__ == "__main__":
    sys.exit(main())
