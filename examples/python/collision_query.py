#!/usr/bin/env python3
"""collision_query: the minimum scaling factor alpha* between two convex
primitives and its pose gradients, with both methods; then two spheres against
the closed form alpha* = |d| / (R1 + R2).

The C++ twin is examples/cpp/collision_query.cc (same output).
Run: PYTHONPATH=build/python /usr/bin/python3 examples/python/collision_query.py
"""

import sys

import numpy as np

import tvcbf


def print_vec(label, v):
    print("  %-7s [%s]" % (label, ", ".join("%.6f" % x for x in v)))


def main():
    # A robot link (capsule) below a board (thin box), as in README.md.
    link = tvcbf.Shape.capsule(0.09, 0.15)
    board = tvcbf.Shape.box([0.9, 0.6, 0.02])
    X_WL = tvcbf.Pose.from_position_quaternion([0, 0, 0.5], [1, 0, 0, 0])
    X_WB = tvcbf.Pose.from_position_quaternion([0.2, 0.1, 1.2], [0.9659258262890683, 0.0, 0.25881904510252074, 0.0])

    for method, name in (("raycast", "support_raycast"), ("ipm", "interior_point")):
        r = tvcbf.compute_scaling(link, X_WL, board, X_WB, method=method)
        print("capsule vs box (%s): status %s, alpha %.6f" % (name, r.status, r.alpha))
        print_vec("p_W", r.p_W)
        print_vec("grad_A", r.grad_A)
        print_vec("grad_B", r.grad_B)

    # Two spheres: alpha* = |d| / (R1 + R2), d alpha*/d r_B = d / (|d| (R1 + R2)).
    R1, R2 = 0.5, 1.5
    X1 = tvcbf.Pose([0, 0, 0])
    X2 = tvcbf.Pose([3, 4, 0])
    s = tvcbf.compute_scaling(tvcbf.Shape.sphere(R1), X1, tvcbf.Shape.sphere(R2), X2)
    closed = np.linalg.norm(X2.position - X1.position) / (R1 + R2)
    print("sphere vs sphere: alpha %.6f, closed form %.6f, %s"
          % (s.alpha, closed, "separated" if s.alpha > 1 else "touching or overlapping"))
    print_vec("n_W", s.n_W)
    return 0 if s.ok and abs(s.alpha - closed) < 1e-9 else 1


if __name__ == "__main__":
    sys.exit(main())
