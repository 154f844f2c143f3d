#!/usr/bin/env python3
"""Writes the four C-shaped Cartesian paths of the transfer task (paper, section "Manipulability Learning
Example with 2 Planar Robots") to data/c-shape/path-{1..4}.csv, columns t (s), x (m), y (m), and the teacher's initial
configurations to data/c-shape/q0.csv (one row per path, rad).

The 3-DoF planar teacher (links of 5 m) starts at configuration q0 (slightly different per path); each path
starts at that configuration's tip and draws half a circle counter-clockwise (a "C" open to the right)
with a smooth (minimum-jerk) time law, so the teacher can follow it from rest. Radii and the initial
configurations vary a little across the four paths, as the paper's demonstrations do. Pure Python: any
python3 runs it.
"""
import math
import os
import sys

LINK = 5.0
DURATION = 10.0   # s
SAMPLES = 101     # t = 0, 0.1, ..., 10 s
PATHS = [  # (q0 in rad, radius in m)
    ((0.35, 1.00, 0.90), 4.0),
    ((0.30, 1.05, 0.90), 4.2),
    ((0.40, 0.95, 0.85), 3.8),
    ((0.33, 1.02, 0.95), 4.1),
]


def tip(q):
    x = y = a = 0.0
    for qi in q:
        a += qi
        x += LINK * math.cos(a)
        y += LINK * math.sin(a)
    return x, y


def main(out_dir):
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "q0.csv"), "w") as f:
        f.write("q1,q2,q3\n")
        for q0, _ in PATHS:
            f.write(",".join("%g" % v for v in q0) + "\n")
    for k, (q0, radius) in enumerate(PATHS, start=1):
        x0, y0 = tip(q0)
        cx, cy = x0, y0 - radius
        path = os.path.join(out_dir, f"path-{k}.csv")
        with open(path, "w") as f:
            f.write("t,x,y\n")
            for i in range(SAMPLES):
                t = DURATION * i / (SAMPLES - 1)
                tau = t / DURATION
                s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
                theta = math.pi / 2 + math.pi * s
                f.write("%.6f,%.12g,%.12g\n" % (t, cx + radius * math.cos(theta), cy + radius * math.sin(theta)))
        print(path)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "data", "c-shape"))
