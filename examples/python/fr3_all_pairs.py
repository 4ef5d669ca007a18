#!/usr/bin/env python3
"""fr3_all_pairs: the all-pairs query on the FR3 (models/fr3/collision.yaml:
six capsules and a hand sphere) against a board, a post and a ball:
alpha*, h = alpha* - beta and d alpha*/dq = grad^T J (the chain rule) for
every primitive x obstacle pair in one call (compute_robot_scalings), the
closest pair, and a central finite-difference check of its d alpha*/dq
over the seven joints.

The C++ twin is examples/cpp/fr3_all_pairs.cc (same output).
Run: PYTHONPATH=build/python /usr/bin/python3 examples/python/fr3_all_pairs.py [ROBOT_FILE]
"""

import math
import os
import sys

import numpy as np

import tvcbf

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "models", "fr3", "collision.yaml")
    model = tvcbf.load_robot_file(path)
    data = tvcbf.RobotData(model)
    pi = math.pi
    q = np.array([0.1, -pi / 4, 0.05, -3 * pi / 4, 0, pi / 2, pi / 4])
    tvcbf.forward_kinematics(model, data, q)

    obstacles = [tvcbf.Shape.box([0.9, 0.6, 0.02]), tvcbf.Shape.capsule(0.05, 0.8), tvcbf.Shape.sphere(0.1)]
    names = ["board", "post", "ball"]
    poses = [tvcbf.Pose([0.35, 0, 0.85]), tvcbf.Pose([0.3, 0.45, 0.4], tvcbf.exp_so3([0, pi / 2, 0])),
             tvcbf.Pose([0.65, -0.1, 0.35])]
    pairs = tvcbf.compute_robot_scalings(model, data, obstacles, poses)
    prim = model.primitive_names

    print("FR3: %d primitives x %d obstacles = %d pairs" % (model.num_primitives, len(obstacles), len(pairs)))
    for j, name in enumerate(names):
        best = min((p for p in pairs if p.obstacle == j), key=lambda p: p.alpha)
        print("  %-5s closest to %-10s alpha* %.4f  h %.4f" % (name, prim[best.primitive], best.alpha, best.h))
    c = min(pairs, key=lambda p: p.alpha)
    print("closest pair: %s x %s, d alpha*/dq =" % (prim[c.primitive], names[c.obstacle])
          + "".join(" %.4f" % g for g in c.dalpha_dq))

    # Central differences of alpha* over each joint.
    worst, eps = 0.0, 1e-6
    d2 = tvcbf.RobotData(model)
    shape, obstacle, pose = model.shapes[c.primitive], obstacles[c.obstacle], poses[c.obstacle]
    for k in range(7):
        a = []
        for sign in (1, -1):
            qk = q.copy()
            qk[k] += sign * eps
            tvcbf.forward_kinematics(model, d2, qk)
            a.append(tvcbf.compute_scaling(shape, d2.primitive_poses[c.primitive], obstacle, pose).alpha)
        fd = (a[0] - a[1]) / (2 * eps)
        worst = max(worst, abs(fd - c.dalpha_dq[k]) / (1 + abs(fd)))
    ok = worst < 1e-5
    print("finite-difference check of d alpha*/dq: %s (relative error < 1e-5)" % ("passed" if ok else "FAILED"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
