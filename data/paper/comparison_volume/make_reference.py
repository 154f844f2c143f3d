#!/usr/bin/python3
"""The reference of scripts/paper/comparison_volume.sh (paper, "Comparisons with manipulability-based
optimization", Fig:ComparisonVolume): an L-shaped tip path, first along +x then along +y, each leg a
minimum-jerk profile (zero velocity at the start, the corner and the end), and desired 2x2 ellipsoids
whose major axis follows the direction of motion (R diag(major, minor) R^T, R the rotation to the leg's
direction; the two are joined along the affine-invariant geodesic over the second around the corner).

  make_reference.py OUT.h5 X0 Y0 LEG DURATION MAJOR MINOR DT

X0, Y0: start (m); LEG: length of each leg (m); DURATION: time per leg (s); MAJOR, MINOR: eigenvalues of
the desired ellipsoids ((m/s)^2 per (rad/s)^2); DT: sample period (s). Writes three runs with t, x, M:
0 the whole L, 1 the first leg, 2 the second leg (its t continues the first's; both hold the corner).
"""
import sys
import os

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "scripts",
                                "paper"))
import rest_plots as rp  # noqa: E402


def minimum_jerk(s):
    s = np.clip(s, 0.0, 1.0)
    return 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5


def main(path, x0, y0, leg, duration, major, minor, dt):
    n = int(round(duration / dt))
    t = np.arange(2 * n + 1) * dt
    first, second = minimum_jerk(t / duration), minimum_jerk(t / duration - 1.0)
    x = np.stack([x0 + leg * first, y0 + leg * second], axis=1)
    along = [rp.rotation(a) @ np.diag([major, minor]) @ rp.rotation(a).T for a in (0.0, np.pi / 2)]
    blend = np.clip(t - (duration - 0.5), 0.0, 1.0)  # 0 before, 1 after the second around the corner
    m = np.stack([rp.geodesic(along[0], along[1], minimum_jerk(b)) for b in blend])
    runs = [{"t": t, "x": x, "M": m}, {"t": t[:n + 1], "x": x[:n + 1], "M": m[:n + 1]},
            {"t": t[n:], "x": x[n:], "M": m[n:]}]
    rp.write_trajectory(path, runs)


if __name__ == "__main__":
    if len(sys.argv) != 9:
        raise SystemExit(__doc__)
    try:
        args = [float(v) for v in sys.argv[2:]]
    except ValueError:
        raise SystemExit("make_reference.py: X0 Y0 LEG DURATION MAJOR MINOR DT: expected numbers, got %s"
                         % " ".join(sys.argv[2:]))
    if not (args[2] > 0 and args[3] > 0 and args[4] > 0 and args[5] > 0 and 0 < args[6] < args[3]):
        raise SystemExit("make_reference.py: expected LEG, DURATION, MAJOR, MINOR > 0 and 0 < DT < DURATION")
    main(sys.argv[1], *args)
