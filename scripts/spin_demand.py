#!/usr/bin/env python3
"""Speed a spinning obstacle's TVCBF row demands from the robot (docs/spinning.md).

A sphere (r = 0.4) and a box 3 x 0.3 x 1 m spinning at 1.5 rad/s about z,
gamma = 1, beta = 1.03, the box centre at distance d along x. For each
far-field option (class_k, rotation) the row is grad^T v >= -kappa(h) - dh/dt;
the speed it demands along its gradient is max(0, -kappa(h) - dh/dt) / |grad|
(the robot's speed towards larger h). Printed: the worst over the box's
orientation (0..180 degrees, 1 degree steps), per distance, as a Markdown table.

  PYTHONPATH=build/python python3 scripts/spin_demand.py
"""
import math
import sys

import numpy as np

import tvcbf

DISTANCES = [2, 4, 8, 16, 32]
CANDIDATES = [  # (label, class_k, rotation, gamma2)
    ("today: linear, full", "linear", "full", 1.0),
    ("class_k quadratic (gamma2 = 1)", "quadratic", "full", 1.0),
    ("class_k quadratic (gamma2 = 0.1)", "quadratic", "full", 0.1),
    ("class_k log", "log", "full", 1.0),
    ("rotation clearance", "linear", "clearance", 1.0),
    ("clearance + log", "log", "clearance", 1.0),
]


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def demanded(d, class_k, rotation, gamma2, w=1.5):
    robot = tvcbf.Shape.sphere(0.4)
    box = tvcbf.Shape.box([3.0, 0.3, 1.0])
    params = tvcbf.BarrierParams(gamma=1.0, beta=1.03, gamma2=gamma2)
    opts = tvcbf.PairOptions(params=params, rotation=rotation)
    worst = 0.0
    for deg in range(180):
        obs = tvcbf.ObstacleState(pose=tvcbf.Pose([d, 0, 0], rot_z(math.radians(deg))), angular_velocity=[0, 0, w])
        pb = tvcbf.evaluate_pair(robot, tvcbf.PrimitiveState(), box, obs, opts)
        g = np.linalg.norm(pb.grad_robot[:3])
        need = -tvcbf.class_k(pb.h, params, class_k) - pb.dhdt
        worst = max(worst, max(0.0, need) / g)
    return worst


def main():
    print("| candidate | " + " | ".join(f"{d} m" for d in DISTANCES) + " |")
    print("|---|" + "---|" * len(DISTANCES))
    for label, k, r, g2 in CANDIDATES:
        print(f"| {label} | " + " | ".join(f"{demanded(d, k, r, g2):.2f}" for d in DISTANCES) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
