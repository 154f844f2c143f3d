#!/usr/bin/python3
"""The transfer task's demonstrations from the handwritten letters of data/letters (paper, "Manipulability
Learning Example with 2 Planar Robots", as in the authors' public example):

  make-c-paths.py teacher LETTER OUT_DIR
      the first 4 demonstrations of LETTER (C, L or N), each resampled to 100 points by a not-a-knot cubic
      spline over its 200 samples (MATLAB's spline), at t = 0.01, 0.02, ..., 1 s: OUT_DIR/path-k.csv
      (t, x, y in m), and the joint trajectory of a 3-DoF planar teacher (links of 5 m) following it,
      OUT_DIR/teacher-k.csv (t, q1, q2, q3 in rad): inverse kinematics (Newton steps with the Jacobian's
      pseudo-inverse, at most 0.1 rad each, to 1e-12 m) for every point, started for the first one from
      q0 = (pi/4, 0, -pi/9) and for each next one from the previous solution, as the authors' example does
      (the Robotics Toolbox's ikine on the whole path). q0's tip is not on the first point; every sample is.
  make-c-paths.py start REFERENCE.h5 N SEED
      prints the configuration of an N-DoF planar arm (links of 5 m) with its tip on the reference's first
      x (inverse kinematics from SEED, comma-separated rad): the student's start on the path.
  make-c-paths.py precision-scale REFERENCE.h5 GAIN
      prints the scale s of the precision gain K_M,t = s diag(Sigma_t^-1) (Eq:FullGainMat, Sigma_t the
      reference's M_cov) for which the largest over t of the mean of K_M,t's Mandel entries is GAIN: the
      rule that turns the GMR precision into a gain, equal to the scalar gain GAIN where the demonstrations
      agree most and lower elsewhere (on the letter C the precision falls from 7.3 at the start to 0.01
      in the middle and rises to 0.3 at the end).

Needs numpy (and h5py for `start`): run with /usr/bin/python3.
"""
import math
import os
import sys

import numpy as np

LINK = 5.0
DEMOS = 4
POINTS = 100
DT = 0.01
TEACHER_Q0 = (math.pi / 4, 0.0, -math.pi / 9)


def spline(y, xi):
    """Not-a-knot cubic spline through (1..n, y) (n >= 4) evaluated at xi, as MATLAB's spline."""
    n = len(y)
    a = np.zeros((n, n))
    r = np.zeros(n)
    # Second derivatives m_i at the knots (unit spacing): m_{i-1} + 4 m_i + m_{i+1} = 6 (y_{i+1} - 2 y_i + y_{i-1})
    for i in range(1, n - 1):
        a[i, i - 1:i + 2] = (1.0, 4.0, 1.0)
        r[i] = 6.0 * (y[i + 1] - 2.0 * y[i] + y[i - 1])
    a[0, 0:3] = (1.0, -2.0, 1.0)  # not-a-knot: the third derivative is continuous at knots 2 and n - 1
    a[n - 1, n - 3:n] = (1.0, -2.0, 1.0)
    m = np.linalg.solve(a, r)
    out = np.empty(len(xi))
    for j, x in enumerate(xi):
        i = min(int(math.floor(x)) - 1, n - 2)  # interval [i, i + 1] in 0-based knots
        s = x - (i + 1)
        out[j] = ((1 - s) * y[i] + s * y[i + 1] +
                  ((1 - s) ** 3 - (1 - s)) * m[i] / 6.0 + (s ** 3 - s) * m[i + 1] / 6.0)
    return out


def tip(q):
    a = np.cumsum(q)
    return LINK * np.array([np.cos(a).sum(), np.sin(a).sum()])


def jacobian(q):
    a = np.cumsum(q)
    c, s = LINK * np.cos(a), LINK * np.sin(a)
    return np.array([-np.cumsum(s[::-1])[::-1], np.cumsum(c[::-1])[::-1]])


def ik(x, q, what):
    """Newton steps q += J^+ (x - tip(q)) from q, each scaled to at most 0.1 rad per joint (a full step
    from far away can land on another branch), until the tip is within 1e-12 m of x."""
    q = np.array(q, dtype=float)
    for _ in range(1000):
        e = x - tip(q)
        if np.linalg.norm(e) < 1e-12:
            return q
        dq = np.linalg.pinv(jacobian(q)) @ e
        q = q + dq * min(1.0, 0.1 / np.abs(dq).max())
    sys.exit("make-c-paths.py: %s: inverse kinematics did not reach %s" % (what, x))


def read_letter(letter):
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "letters", letter + ".csv")
    data = np.genfromtxt(path, delimiter=",", names=True)
    return [np.stack([data["x"][data["demo"] == d], data["y"][data["demo"] == d]], axis=1)
            for d in range(1, DEMOS + 1)]


def teacher(letter, out_dir):
    os.makedirs(out_dir, exist_ok=True)
    t = DT * np.arange(1, POINTS + 1)
    for k, demo in enumerate(read_letter(letter), start=1):
        xi = np.linspace(1, len(demo), POINTS)
        path = np.stack([spline(demo[:, 0], xi), spline(demo[:, 1], xi)], axis=1)
        q = [TEACHER_Q0]
        for i, p in enumerate(path):
            q.append(ik(p, q[-1], "%s demonstration %d, point %d" % (letter, k, i)))
        q = np.array(q[1:])
        with open(os.path.join(out_dir, "path-%d.csv" % k), "w") as f:
            f.write("t,x,y\n")
            for ti, p in zip(t, path):
                f.write("%.2f,%.12g,%.12g\n" % (ti, p[0], p[1]))
        with open(os.path.join(out_dir, "teacher-%d.csv" % k), "w") as f:
            f.write("t,q1,q2,q3\n")
            for ti, qi in zip(t, q):
                f.write("%.2f,%s\n" % (ti, ",".join("%.15g" % v for v in qi)))


def start(reference, n, seed):
    import h5py
    with h5py.File(reference, "r") as f:
        x = f["runs/0000/x"][0]
    seed = [float(v) for v in seed.split(",")]
    if len(seed) != n:
        sys.exit("make-c-paths.py: start: SEED has %d entries, expected %d" % (len(seed), n))
    print(",".join("%.12g" % v for v in ik(np.array(x), seed, "student start")))


def precision_scale(reference, gain):
    import h5py
    with h5py.File(reference, "r") as f:
        cov = f["runs/0000/M_cov"][:]
    precision = np.array([np.diag(np.linalg.inv(c)) for c in cov])
    print("%.12g" % (gain / precision.mean(axis=1).max()))


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "teacher":
        teacher(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 5 and sys.argv[1] == "start":
        start(sys.argv[2], int(sys.argv[3]), sys.argv[4])
    elif len(sys.argv) == 4 and sys.argv[1] == "precision-scale":
        precision_scale(sys.argv[2], float(sys.argv[3]))
    else:
        sys.exit(__doc__)
