"""Plots of the toolkit's files (formats/README.md), for /usr/bin/python3 with matplotlib and h5py.

Reads only trajectory files (HDF5) and model files (JSON). Every figure has labelled axes with units and a
legend, so it can stand in a paper. Ellipses of 2x2 manipulability matrices M are drawn as
{p + M^(1/2) u : |u| = 1} around a position p, scaled by `scale` for visibility.
"""
import json

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

COLORS = {"demo": "0.55", "reference": "#2ca02c", "student": "#5b2c6f", "initial": "#1f77b4",
          "gmm": "#d62728"}


def read_runs(path):
    """List of dicts, one per run, with the channels present (t, q, x, M, x_cov, M_cov, diagnostics)."""
    runs = []
    with h5py.File(path, "r") as f:
        attrs = {k: _text(v) for k, v in f.attrs.items()}
        for name in sorted(f["runs"].keys()):
            g = f["runs"][name]
            run = {k: np.array(g[k]) for k in ("t", "q", "x", "M", "x_cov", "M_cov") if k in g}
            run["diagnostics"] = {k: np.array(v) for k, v in g["diagnostics"].items()} if "diagnostics" in g else {}
            run["attrs"] = dict(attrs, **{k: _text(v) for k, v in g.attrs.items()})
            runs.append(run)
    return runs


def read_model(path):
    with open(path) as f:
        return json.load(f)


def _text(v):
    return v.decode() if isinstance(v, bytes) else v


def ellipse(center, m, scale=1.0, n=64):
    """Polygon vertices of the 2x2 ellipse M at center."""
    w, v = np.linalg.eigh(np.asarray(m)[:2, :2])
    a = np.linspace(0, 2 * np.pi, n)
    circle = np.stack([np.cos(a), np.sin(a)])
    return (np.asarray(center)[:2, None] + scale * v @ np.diag(np.sqrt(np.maximum(w, 0))) @ circle).T


def draw_ellipse(ax, center, m, scale, color, alpha=0.25, label=None, fill=True, lw=1.0):
    ax.add_patch(Polygon(ellipse(center, m, scale), closed=True, facecolor=color if fill else "none",
                         edgecolor=color, alpha=alpha if fill else 1.0, lw=lw, label=label))


def planar_links(description):
    """Link lengths of a compact planar description ("n=4;length=4" or "lengths=4,4,2"), else None."""
    fields = dict(p.split("=", 1) for p in description.replace(" ", "").split(";") if "=" in p)
    if "lengths" in fields:
        return [float(v) for v in fields["lengths"].split(",")]
    if "n" in fields and "length" in fields:
        return [float(fields["length"])] * int(fields["n"])
    return None


def draw_posture(ax, links, q, color, label=None, alpha=1.0):
    """Planar arm posture: joints as dots, links as lines, from the origin."""
    pts = [np.zeros(2)]
    a = 0.0
    for length, qi in zip(links, q):
        a += qi
        pts.append(pts[-1] + length * np.array([np.cos(a), np.sin(a)]))
    pts = np.array(pts)
    ax.plot(pts[:, 0], pts[:, 1], "-o", color=color, lw=2.5, ms=4, alpha=alpha, label=label)
    return pts[-1]


def finish(ax, title, xlabel="x [m]", ylabel="y [m]", equal=True):
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if equal:
        ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    unique = dict(zip(labels, handles))
    if unique:
        ax.legend(unique.values(), unique.keys(), fontsize=8, loc="best")


def plot_paths_with_ellipses(ax, runs, color, label, scale, every=None, lw=1.5):
    for k, r in enumerate(runs):
        x = r["x"]
        ax.plot(x[:, 0], x[:, 1], color=color, lw=lw, label=label if k == 0 else None)
        if "M" in r:
            for i in range(0, len(x), every or max(1, len(x) // 15)):
                draw_ellipse(ax, x[i], r["M"][i], scale, color, alpha=0.15)


def spd_factor(model, name):
    for i, f in enumerate(model["factors"]):
        if f["name"] == name:
            return i, f
    raise KeyError(name)


def plot_gmm_components(ax, demos, model, reference, scale):
    """Demonstrated ellipses (grey) and the SPD means of the GMM components, placed at the reference
    position of each component's mean time (as the paper's Fig. ManipTransferGMM)."""
    for r in demos:
        for i in range(0, len(r["t"]), 5):
            draw_ellipse(ax, r["x"][i], r["M"][i], scale, COLORS["demo"], alpha=0.08)
    ref = reference[0]
    for k, c in enumerate(model["components"]):
        t = np.atleast_1d(c["mean"][model["input"][0]])[0]
        i = int(np.argmin(np.abs(ref["t"] - t)))
        m = np.array(c["mean"][model["output"][0]])
        draw_ellipse(ax, ref["x"][i], m, scale, COLORS["gmm"], alpha=0.35,
                     label="GMM component means" if k == 0 else None)
    ax.plot(ref["x"][:, 0], ref["x"][:, 1], color="k", lw=1, ls="--", label="GMR path")


def plot_profile_over_time(fig, reference, demos=None):
    """Entries of M_hat_t over time with +-2 standard deviations from the Mandel covariance."""
    r = reference[0]
    labels = ["$M_{11}$", "$M_{22}$", "$M_{12}$"]
    idx = [(0, 0), (1, 1), (0, 1)]
    scale = [1.0, 1.0, 1 / np.sqrt(2)]  # Mandel coordinate -> matrix entry
    axes = fig.subplots(3, 1, sharex=True)
    for j, ax in enumerate(axes):
        a, b = idx[j]
        if demos:
            for k, d in enumerate(demos):
                ax.plot(d["t"], d["M"][:, a, b], color=COLORS["demo"], lw=0.8,
                        label="demonstrations" if k == 0 else None)
        ax.plot(r["t"], r["M"][:, a, b], color=COLORS["reference"], lw=2, label="GMR mean")
        if "M_cov" in r:
            sd = scale[j] * np.sqrt(np.maximum(r["M_cov"][:, j, j], 0))
            ax.fill_between(r["t"], r["M"][:, a, b] - 2 * sd, r["M"][:, a, b] + 2 * sd,
                            color=COLORS["reference"], alpha=0.2, label="GMR $\\pm 2\\sigma$")
        ax.set_ylabel(labels[j] + " [m$^2$/s$^2$]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("t [s]")


def plot_distance(ax, series, key="distance", ylabel="$d(M_t, \\hat M_t)$ (affine-invariant)"):
    for label, runs in series:
        r = runs[0]
        ax.plot(r["t"], r["diagnostics"][key], lw=1.8, label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)


def plot_spd_cone(ax, series):
    """2x2 SPD matrices as points (m11, m22, sqrt2 m12) inside the cone m11 m22 > m12^2."""
    lim = 0
    for label, ms, color in series:
        v = np.stack([ms[:, 0, 0], ms[:, 1, 1], np.sqrt(2) * ms[:, 0, 1]], axis=1)
        ax.plot(v[:, 0], v[:, 1], v[:, 2], color=color, lw=1.5, label=label)
        lim = max(lim, np.abs(v).max())
    r = np.linspace(0, lim, 12)
    a = np.linspace(0, 2 * np.pi, 40)
    rr, aa = np.meshgrid(r, a)
    # boundary m11 m22 = m12^2: m11 = r(1 + cos a), m22 = r(1 - cos a), m12 = r sin a
    ax.plot_wireframe(rr * (1 + np.cos(aa)), rr * (1 - np.cos(aa)), np.sqrt(2) * rr * np.sin(aa),
                      color="0.8", lw=0.4)
    ax.set_xlabel("$M_{11}$")
    ax.set_ylabel("$M_{22}$")
    ax.set_zlabel("$\\sqrt{2}M_{12}$", labelpad=8)
    ax.set_box_aspect(None, zoom=0.85)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0))


def read_positions(path):
    """World positions of a robot's bodies at one configuration: the JSON of
    `manip-info ROBOT --q Q --summary json` -> ({body: xyz}, [(parent, child)], com xyz or None)."""
    info = read_model(path)
    bodies = {k: np.array(v) for k, v in info["positions"]["bodies"].items()}
    edges = [(j["parent"], j["child"]) for j in info["joints"]]
    com = info["positions"]["com"]
    return bodies, edges, None if com is None else np.array(com)


def draw_tree_3d(ax, positions, color, label=None, alpha=1.0, skip=()):
    """3-D stick figure of a kinematic tree: a segment from every body's parent to it, joints as dots.
    `positions` is read_positions' result; bodies whose name contains one of `skip` are left out."""
    bodies, edges, _ = positions
    first = True
    for parent, child in edges:
        if any(s in child for s in skip):
            continue
        p = np.stack([bodies[parent], bodies[child]])
        ax.plot(p[:, 0], p[:, 1], p[:, 2], "-o", color=color, lw=2, ms=2.5, alpha=alpha,
                label=label if first else None)
        first = False


def draw_ellipsoid_3d(ax, center, m, scale, color, label=None, alpha=0.25):
    """Wireframe of the 3x3 ellipsoid {center + scale M^(1/2) u : |u| = 1}."""
    w, v = np.linalg.eigh(np.asarray(m)[:3, :3])
    u, t = np.meshgrid(np.linspace(0, 2 * np.pi, 24), np.linspace(0, np.pi, 12))
    sphere = np.stack([np.cos(u) * np.sin(t), np.sin(u) * np.sin(t), np.cos(t)])
    e = np.einsum("ij,jkl->ikl", v @ np.diag(np.sqrt(np.maximum(w, 0))), sphere) * scale
    c = np.asarray(center)
    ax.plot_wireframe(e[0] + c[0], e[1] + c[1], e[2] + c[2], color=color, lw=0.5, alpha=alpha)
    ax.plot([], [], color=color, label=label)  # legend entry of the wireframe


def equal_axes_3d(ax, points):
    """Equal scales on the three axes around the points (N x 3)."""
    p = np.asarray(points)
    mid, half = (p.max(0) + p.min(0)) / 2, (p.max(0) - p.min(0)).max() / 2 * 1.1
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
