#!/usr/bin/python3
"""The demonstration of scripts/paper/learning_comp.sh (paper, "Importance of geometry-awareness /
Learning", Fig:LearningComp): one time series of 2x2 ellipsoids on the affine-invariant geodesic from M_a
to M_b (Eq:SPDmaps), rotating by 60 degrees while it stretches, and the same geodesic sampled on other time
grids as the ground truth of the regressions.

  make_demo.py OUT_DIR DEMO_GRID TRUTH_GRID [TRUTH_GRID ...]

A grid is START:STOP:COUNT (s; COUNT equally spaced times, as manip-regress --start --stop --count). The
demonstration t in [t0, t1] maps to s = (t - t0) / (t1 - t0) on the geodesic, so s in [0, 1]. Writes
OUT_DIR/demo.h5 and OUT_DIR/truth-<k>.h5 (k = 1, 2, ...), one run each with t and M.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "scripts",
                                "paper"))
import rest_plots as rp  # noqa: E402

M_A = rp.rotation(0.0) @ np.diag([4.0, 0.5]) @ rp.rotation(0.0).T
M_B = rp.rotation(np.pi / 3) @ np.diag([2.0, 1.0]) @ rp.rotation(np.pi / 3).T


def grid(text):
    try:
        start, stop, count = text.split(":")
        t = np.linspace(float(start), float(stop), int(count))
    except ValueError:
        raise SystemExit("make_demo.py: grid '%s': expected START:STOP:COUNT" % text)
    if len(t) < 2 or not np.all(np.diff(t) > 0):
        raise SystemExit("make_demo.py: grid '%s': expected START < STOP and COUNT >= 2" % text)
    return t


def main(out, demo, truths):
    t_demo = grid(demo)
    t0, t1 = t_demo[0], t_demo[-1]
    on_geodesic = lambda t: np.stack([rp.geodesic(M_A, M_B, (s - t0) / (t1 - t0)) for s in t])
    rp.write_trajectory(os.path.join(out, "demo.h5"), [{"t": t_demo, "M": on_geodesic(t_demo)}])
    for k, text in enumerate(truths, 1):
        t = grid(text)
        rp.write_trajectory(os.path.join(out, "truth-%d.h5" % k), [{"t": t, "M": on_geodesic(t)}])


if __name__ == "__main__":
    if len(sys.argv) < 4:
        raise SystemExit(__doc__)
    main(sys.argv[1], sys.argv[2], sys.argv[3:])
