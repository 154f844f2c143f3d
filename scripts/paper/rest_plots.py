"""Helpers of the experiments weighted_manipulability, nullspace_manip, learning_comp and comparison_volume
(scripts/paper/), on top of scripts/plotting/manip_plots.py (mp) and scripts/paper/track_plots.py (tp: the
results.json writer, the Markdown table, number rounding): SPD matrix functions for the generated inputs,
a trajectory-file writer for them, and reading manip-track / manip-compare JSON outputs.

Reads and writes only the toolkit's formats (formats/README.md).
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import track_plots as tp  # noqa: E402,F401  (re-exported: write_results, markdown, number, colours)
from track_plots import mp  # noqa: E402,F401
import h5py  # noqa: E402
import numpy as np  # noqa: E402

# Colours the captions of Fig:NullspaceManip, Fig:LearningComp and Fig:ComparisonVolume name.
PURPLE = "#5b2c6f"       # tracked / final ellipsoids, our manipulability tracking
GREEN = "#33cc33"        # desired ellipsoids, the geometry-aware GMR profile
YELLOW = "#e6b800"       # initial ellipsoid, the volume maximisation
LIGHT_BLUE = "#56b4e9"   # the compatibility-index maximisation
BLUE = "#1f5fd6"         # geometry-aware GMM mean, the pure tracking robot of Fig:NullspaceManip
RED = "#d62728"          # Euclidean (Cholesky) GMM mean
ORANGE = "#ff7f0e"       # Euclidean (Cholesky) GMR profile
GRAY = "0.6"             # demonstrations, the unweighted ellipsoid


def _eig_apply(m, f):
    w, v = np.linalg.eigh(np.asarray(m, dtype=float))
    return (v * f(w)) @ v.T


def sqrtm(m):
    return _eig_apply(m, np.sqrt)


def logm(m):
    return _eig_apply(m, np.log)


def expm(m):
    return _eig_apply(m, np.exp)


def geodesic(a, b, s):
    """The affine-invariant geodesic from a (s = 0) to b (s = 1) at s (any real: extrapolates), Eq:SPDmaps:
    a^(1/2) exp(s log(a^(-1/2) b a^(-1/2))) a^(1/2)."""
    ah = sqrtm(a)
    aih = np.linalg.inv(ah)
    return ah @ expm(s * logm(aih @ b @ aih)) @ ah


def geodesic_at(run, t):
    """The geodesic through the first and last ellipsoid of a run (a run sampled on a geodesic uniformly in
    time), at time t."""
    ts = run["t"]
    return geodesic(run["M"][0], run["M"][-1], (t - ts[0]) / (ts[-1] - ts[0]))


def rotation(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def write_trajectory(path, runs, robot=None):
    """A trajectory file (formats/README.md, version 1): runs = [{"t": (N,), "x": (N, d), "M": (N, D, D)}]
    (channels optional but t), written to a temporary file and renamed into place."""
    tmp = path + ".tmp"
    with h5py.File(tmp, "w") as f:
        f.attrs["format"] = "manip-trajectory"
        f.attrs["version"] = np.int64(1)
        f.attrs["units"] = "SI"
        f.attrs["command"] = " ".join(sys.argv)
        if robot:
            f.attrs["robot"] = robot
        for i, run in enumerate(runs):
            g = f.create_group("runs/%04d" % i)
            for name in ("t", "q", "x", "M"):
                if name in run:
                    g.create_dataset(name, data=np.asarray(run[name], dtype=float))
    os.replace(tmp, path)


def read_json(path):
    with open(path) as f:
        return json.load(f)


def read_summary(path):
    """The one-line --summary json of a tool, saved to a file."""
    with open(path) as f:
        return json.loads(f.read().strip().splitlines()[-1])


def tip_velocity(run):
    """|x_dot| over the samples of a run, by finite differences of x (m/s); N - 1 values at t[1:]."""
    return np.linalg.norm(np.diff(run["x"], axis=0), axis=1) / np.diff(run["t"])


def matrix_text(m):
    """A matrix as manip-track --target-M text, 'm11,m12;m21,m22', shortest round-trip digits."""
    return ";".join(",".join(repr(float(v)) for v in row) for row in np.asarray(m))


def list_text(v):
    return ",".join(repr(float(x)) for x in v)


USAGE = """rest_plots.py target-M FILE     the first ellipsoid of the first run, as --target-M text
rest_plots.py first-x FILE      the first tip position of the first run, as 'x y' (m)
rest_plots.py first-q FILE      the first configuration of the first run, as --q0 text
rest_plots.py last-q FILE       the last configuration of the first run, as --q0 text"""

if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[1] not in ("target-M", "first-x", "first-q", "last-q"):
        raise SystemExit(USAGE)
    run = mp.read_runs(sys.argv[2])[0]
    print({"target-M": lambda: matrix_text(run["M"][0]),
           "first-x": lambda: " ".join(repr(float(v)) for v in run["x"][0]),
           "first-q": lambda: list_text(run["q"][0]),
           "last-q": lambda: list_text(run["q"][-1])}[sys.argv[1]]())
