#!/usr/bin/env python3
"""planar_filter_loop: the paper's moving circles with the TVCBF-QP safety
filter in a hand-written control loop. A planar single integrator (disc,
R = 0.5, from (-5, -0.5)) wants to drive right at u_ref = (2, 0) with
u_x >= 0; a disc obstacle (R = 1.5) comes at it from (5, 0) at (-4, 0) m/s.
With the time-varying barrier (dh/dt analytic) the robot stays clear; the
time-invariant CBF (dh/dt = 0) collides, as the paper remarks.

The C++ twin is examples/cpp/planar_filter_loop.cc (same output).
Run: PYTHONPATH=build/python /usr/bin/python3 examples/python/planar_filter_loop.py
"""

import math
import sys

import numpy as np

import tvcbf

INF = math.inf


def run(dhdt, label):
    """Returns True if the robot stayed clear of the obstacle."""
    config = tvcbf.SafetyFilterConfig(num_inputs=2, u_min=[0, -INF], u_max=[INF, INF], dhdt=dhdt)  # U = {u_x >= 0}
    circle = tvcbf.ObstacleModel([tvcbf.Shape.sphere(1.5)])
    flt = tvcbf.SafetyFilter(config, [tvcbf.Shape.sphere(0.5)], [circle])

    dt = 0.01
    p = np.array([-5.0, -0.5, 0.0])
    p_o = np.array([5.0, 0.0, 0.0])
    v_o = np.array([-4.0, 0.0, 0.0])
    u_ref = np.array([2.0, 0.0])
    u = np.zeros(2)
    J = np.zeros((6, 2))
    J[0, 0] = J[1, 1] = 1  # [v; w] = J u: the disc translates in x, y
    counts = {}
    min_gap, min_h, max_abs_y = INF, INF, 0.0
    for _ in range(500):
        robot = [tvcbf.RobotPrimitiveState(pose=tvcbf.Pose(p), velocity=[u[0], u[1], 0], jacobian=J)]
        obstacles = [tvcbf.ObstacleState(pose=tvcbf.Pose(p_o), velocity=v_o)]  # exact obstacle state
        out = flt.step(robot, obstacles, u_ref)
        counts[out.status] = counts.get(out.status, 0) + 1
        min_h = min(min_h, out.pairs[0].h)
        u = out.u
        p = p + dt * np.array([u[0], u[1], 0.0])
        p_o = p_o + dt * v_o
        min_gap = min(min_gap, np.linalg.norm(p - p_o) - 2.0)
        max_abs_y = max(max_abs_y, abs(p[1] + 0.5))
    print("%s: %s, min gap %.4f m, min h %.4f, max |dy| %.4f m, final position (%.4f, %.4f)"
          % (label, "clear" if min_gap > 0 else "COLLIDED", min_gap, min_h, max_abs_y, p[0], p[1]))
    print("  ticks:" + "".join(" %s %d" % (k, counts[k]) for k in sorted(counts)))
    return min_gap > 0


def main():
    tvcbf_clear = run("analytic", "TVCBF (dhdt analytic)")
    static_clear = run("static", "static CBF (dhdt static)")
    # The expected outcome: the TVCBF stays clear, the static CBF collides.
    return 0 if tvcbf_clear and not static_clear else 1


if __name__ == "__main__":
    sys.exit(main())
