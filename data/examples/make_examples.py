"""Writes the example files of formats/README.md into a folder (default: this one), with h5py, numpy and
json only, so they double as a check that files written by other tools pass the toolkit's strict readers:

  demo1.csv, demo2.csv  recorded demonstrations of the planar 3-DoF arm (CSV import format)
  reference.h5          a reference profile: t, x, x_cov, M, M_cov and a diagnostic (trajectory file)
  model.json            a 2-component GMM on time x SPD(2) (model file)

demos.h5 is then made by the toolkit itself:  manip-import demo1.csv demo2.csv -o demos.h5 --robot ...
Usage: /usr/bin/python3 make_examples.py [FOLDER]
"""
import json
import math
import os
import sys

import h5py
import numpy as np

SQRT2 = math.sqrt(2.0)


def write_demo(path, phase):
    t = np.round(np.linspace(0.0, 1.0, 11), 10)
    with open(path, "w") as f:
        f.write("t,joint1,joint2,joint3\n")
        for ti in t:
            q = [0.5 * math.sin(2 * ti + phase), 0.8 + 0.3 * ti, -0.4 * math.cos(ti + phase)]
            f.write("%g,%s\n" % (ti, ",".join("%.6f" % v for v in q)))


def spd2(a, b, c):
    return np.array([[a, c], [c, b]])


def write_reference(path):
    n = 11
    t = np.linspace(0.0, 1.0, n)
    x = np.stack([0.6 + 0.2 * t, 0.3 * np.sin(np.pi * t)], axis=1)  # N x 2, m
    x_cov = np.stack([np.diag([1e-4, 2e-4]) * (1 + ti) for ti in t])  # N x 2 x 2, m^2
    M = np.stack([spd2(0.4 + 0.2 * ti, 0.2 + 0.1 * ti, 0.05 * ti) for ti in t])  # N x 2 x 2
    M_cov = np.stack([np.diag([1e-3, 1e-3, 5e-4]) for _ in t])  # N x 3 x 3, Mandel (m11, m22, sqrt2 m12)
    distance = np.linspace(0.3, 0.0, n)
    with h5py.File(path, "w") as f:
        f.attrs.update({"format": "manip-trajectory", "version": 1, "robot": "data/robots/planar_3dof.urdf",
                        "tip": "ee", "manipulability": "velocity", "task_rows": [0, 1], "units": "SI",
                        "command": "make_examples.py"})
        run = f.create_group("runs/0000")
        run.attrs.update({"format": "manip-trajectory", "version": 1})
        for name, data in {"t": t, "x": x, "x_cov": x_cov, "M": M, "M_cov": M_cov}.items():
            run.create_dataset(name, data=data)
        run.create_dataset("diagnostics/distance", data=distance)


def write_model(path):
    components = []
    for prior, time, m, var in [(0.4, 0.25, spd2(0.45, 0.22, 0.01), 0.02), (0.6, 0.75, spd2(0.55, 0.27, 0.04), 0.03)]:
        cov = np.diag([var, 1e-3, 1e-3, 5e-4])  # tangent coordinates t(1), M(1,1), M(2,2), sqrt2*M(1,2)
        cov[0, 1] = cov[1, 0] = 1e-3
        components.append({"prior": prior, "mean": {"t": [time], "M": m.tolist()}, "covariance": cov.tolist()})
    model = {
        "format": "manip-model",
        "version": 1,
        "factors": [{"name": "t", "kind": "euclidean", "dim": 1}, {"name": "M", "kind": "spd", "dim": 2}],
        "input": ["t"],
        "output": ["M"],
        "tangent_coordinates": ["t(1)", "M(1,1)", "M(2,2)", "sqrt2*M(1,2)"],
        "components": components,
        "training": {"components": 2, "data": "demos.h5", "iterations": 25, "tolerance": 1e-6},
        "log_likelihood": 152.75,
    }
    with open(path, "w") as f:
        f.write(dumps(model) + "\n")


def dumps(value, indent=0):
    """JSON indented by 2 like the toolkit's writer, arrays of numbers or strings (matrix rows) on one line."""
    pad, inner = " " * indent, " " * (indent + 2)
    if isinstance(value, dict) and value:
        items = ",\n".join(inner + json.dumps(k) + ": " + dumps(v, indent + 2) for k, v in value.items())
        return "{\n" + items + "\n" + pad + "}"
    if isinstance(value, list) and any(isinstance(v, (dict, list)) and v for v in value):
        return "[\n" + ",\n".join(inner + dumps(v, indent + 2) for v in value) + "\n" + pad + "]"
    if isinstance(value, list):
        return "[" + ", ".join(json.dumps(v) for v in value) + "]"
    return json.dumps(value)


def main(folder):
    os.makedirs(folder, exist_ok=True)
    write_demo(os.path.join(folder, "demo1.csv"), 0.0)
    write_demo(os.path.join(folder, "demo2.csv"), 0.3)
    write_reference(os.path.join(folder, "reference.h5"))
    write_model(os.path.join(folder, "model.json"))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__)))
