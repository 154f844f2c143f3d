#!/usr/bin/python3
"""Fig:ManipTransferExpGMM, Fig:ManipTransferReproBaxter, Fig:ManipTransferReproFranka from the files of
scripts/paper/bimanual_transfer.sh:
  plot_bimanual_transfer.py OUT_DIR
reads OUT_DIR/demos.h5 (teacher), model-tasks-dx-value.json, model-tasks-system-M.json (manip-fit),
reference.h5 (manip-regress), baxter.h5, baxter_split.h5, pandas.h5 (manip-track --task) and fit.json;
writes bimanual_transfer.png, bimanual_distance.png, results.json and table.md (bimanual_postures.png is
plot_bimanual_postures.py's).
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rest_plots as rp  # noqa: E402
from rest_plots import tp  # noqa: E402
import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

REPRODUCTIONS = [("baxter", "Baxter", rp.BLUE), ("pandas", "two Pandas", rp.PURPLE),
                 ("baxter_split", "Baxter, the paper's split", rp.ORANGE)]
SETTLE = 0.5  # s: the relative-position task's transient (gain 5/s) left out of its held error


def runs_of(path):
    """Per run: t, dx (N x 3), M (N x 3 x 3) and the diagnostics of a stack's or reference's file."""
    out = []
    with h5py.File(path, "r") as f:
        for name in sorted(f["runs"]):
            g = f["runs"][name]
            d = {k: g["diagnostics"][k][()] for k in g["diagnostics"]} if "diagnostics" in g else {}
            out.append({"t": g["t"][()], "dx": g["tasks/dx/value"][()], "M": g["tasks/system/M"][()],
                        "diagnostics": d})
    return out


def components(path):
    """Priors, means (flat, t first) and covariances of a model file's components."""
    m = json.load(open(path))
    names = [f["name"] for f in m["factors"]]
    means = [np.concatenate([np.ravel(c["mean"][n]) for n in names]) for c in m["components"]]
    return m, means, [np.array(c["covariance"]) for c in m["components"]]


def main_axis_angle(m, direction):
    """Angle in degrees between the main axis of M and a direction."""
    axis = np.linalg.eigh(m)[1][:, -1]
    return float(np.degrees(np.arccos(min(1.0, abs(axis @ direction) / np.linalg.norm(direction)))))


def plot_profiles(out, demos, reference, runs, dx_model, m_model):
    fig, axes = plt.subplots(2, 3, figsize=(15, 8), sharex=True)
    _, dx_means, dx_covs = dx_model
    _, m_means, _ = m_model
    for i in range(3):
        ax = axes[0, i]
        for k, d in enumerate(demos):
            ax.plot(d["t"], d["dx"][:, i], color=rp.GRAY, lw=1, label="demonstrations" if k == 0 else None)
        for k, (mean, cov) in enumerate(zip(dx_means, dx_covs)):
            block = cov[np.ix_([0, 1 + i], [0, 1 + i])]
            rp.mp.draw_ellipse(ax, mean[[0, 1 + i]], block, 2.0, rp.BLUE, alpha=0.3,
                               label="GMM (2 sd)" if k == 0 else None)
        ax.plot(reference["t"], reference["dx"][:, i], color=rp.GREEN, lw=2, label="GMR $\\hat{\\Delta x}$")
        for name, label, color in REPRODUCTIONS:
            ax.plot(runs[name]["t"], runs[name]["dx"][:, i], color=color, lw=1.2, ls="--", label=label)
        ax.set_ylabel("$\\Delta x_%d$ [m]" % (i + 1))
        ax = axes[1, i]
        for k, d in enumerate(demos):
            ax.plot(d["t"], d["M"][:, i, i], color=rp.GRAY, lw=1, label="demonstrations" if k == 0 else None)
        ax.plot(reference["t"], reference["M"][:, i, i], color=rp.GREEN, lw=2, label="GMR $\\hat M$")
        for k, mean in enumerate(m_means):
            ax.plot(mean[0], mean[1:].reshape(3, 3)[i, i], "o", color=rp.PURPLE,
                    label="SPD GMM centres" if k == 0 else None)
        for name, label, color in REPRODUCTIONS:
            ax.plot(runs[name]["t"], runs[name]["M"][:, i, i], color=color, lw=1.2, ls="--", label=label)
        ax.set_ylabel("$M^F_{a,%d%d}$" % (i + 1, i + 1))
        ax.set_xlabel("t [s]")
    axes[0, 0].legend(fontsize=7)
    axes[1, 0].legend(fontsize=7)
    fig.suptitle("Bimanual transfer: relative position and dual force ellipsoid (diagonal) over time")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "bimanual_transfer.png"), dpi=110)
    plt.close(fig)


def plot_distance(out, runs):
    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    for name, label, color in REPRODUCTIONS:
        r = runs[name]
        axes[0].plot(r["t"], r["diagnostics"]["error.system"], color=color, label=label)
        axes[1].plot(r["t"], r["diagnostics"]["error.dx"], color=color, label=label)
    axes[0].set_ylabel("$d(M^F_{a,t}, \\hat M_t)$ (affine-invariant)")
    axes[1].set_ylabel("$|\\Delta x_t - \\hat{\\Delta x}_t|$ [m]")
    axes[1].set_yscale("log")
    for ax in axes:
        ax.set_xlabel("t [s]")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "bimanual_distance.png"), dpi=110)
    plt.close(fig)


def main(out):
    demos = runs_of(os.path.join(out, "demos.h5"))
    reference = runs_of(os.path.join(out, "reference.h5"))[0]
    runs = {name: runs_of(os.path.join(out, name + ".h5"))[0] for name, _, _ in REPRODUCTIONS}
    dx_model = components(os.path.join(out, "model-tasks-dx-value.json"))
    m_model = components(os.path.join(out, "model-tasks-system-M.json"))
    fit = json.load(open(os.path.join(out, "fit.json")))
    plot_profiles(out, demos, reference, runs, dx_model, m_model)
    plot_distance(out, runs)

    extraction = reference["dx"][-1] - reference["dx"][0]
    rows = [["demonstrations (runs), points per model", None, len(demos), fit["models"][0]["points"]],
            ["GMM components K (dx, M^F_a)", 4] + [m["K"] for m in fit["models"]],
            ["extraction |dx_hat(end) - dx_hat(0)| [m]", None, tp.number(float(np.linalg.norm(extraction)))],
            ["angle of M_hat's main axis to the extraction, start / end [deg]", None,
             tp.number(main_axis_angle(reference["M"][0], extraction)),
             tp.number(main_axis_angle(reference["M"][-1], extraction))]]
    mean_d = {}
    for name, label, _ in REPRODUCTIONS:
        r = runs[name]
        d, e = r["diagnostics"]["error.system"], r["diagnostics"]["error.dx"]
        mean_d[name] = float(d.mean())
        held = e[r["t"] >= SETTLE]
        rows += [[label + ": d(M, M_hat) initial / final", None, tp.number(d[0]), tp.number(d[-1])],
                 [label + ": d(M, M_hat) mean / max over time", None, tp.number(mean_d[name]),
                  tp.number(float(d.max()))],
                 [label + ": |dx - dx_hat| max after %g s / final [m]" % SETTLE, None,
                  tp.number(float(held.max())), tp.number(float(e[-1]))],
                 [label + ": main axis of M to the extraction at the end [deg]", None,
                  tp.number(main_axis_angle(r["M"][-1], extraction))],
                 [label + ": max joint speed [rad/s], steps at a joint limit", None,
                  tp.number(float(r["diagnostics"]["joint_speed"].max())),
                  int(r["diagnostics"]["limited"].sum())]]
    rows.append(["two Pandas / Baxter: ratio of mean d", None, tp.number(mean_d["pandas"] / mean_d["baxter"])])
    columns = ["quantity", "paper", "ours", "ours (2)"]
    rows = [row + [None] * (len(columns) - len(row)) for row in rows]
    tables = [{"caption": "Bimanual transfer Baxter -> two Pandas (paper: figures only)", "columns": columns,
               "rows": rows}]
    closer = mean_d["baxter"] < mean_d["pandas"]
    setup = ("Baxter (data/robots/baxter.urdf, 15 DoF: head_pan and two 7-DoF arms, grippers left_gripper, "
             "right_gripper); dual force ellipsoid M^F_a = (G^+T J W W^T J^T G^+)^-1 with G = [I I] and W the "
             "URDF's torque limits (Eq:MultipleArmsVelocityMapping, Eq:WeightedFK). Teacher: 4 postures "
             "(left gripper above the right, the ellipsoid's main axis vertical), dx = p_left - p_right driven "
             "to (0.15, 0.18, 0.35) m at 1.5/s, the initial ellipsoid held in the nullspace (gain 1/s), "
             "dt = 0.01 s, %d steps. manip-fit K = 4 on tasks/dx/value and tasks/system/M; manip-regress on "
             "the teacher's grid. Reproductions (task-priority law): dx main task (5/s), M^F_a in its "
             "nullspace (1/s), all arm joints, on Baxter and on two Pandas (bases at y = +-0.4 m, torque "
             "limits 87/12 Nm); and the paper's split on Baxter: the left arm alone tracks M^F_a as main "
             "task (Eq:ManipTrackFirstTask), the right arm keeps dx and tracks M^F_a in its nullspace, with the "
             "scale-aware damping (\"damping\": \"relative\") (data/paper/bimanual_transfer/*.task.json)." % (len(reference["t"]) - 1))
    notes = ("The paper shows the transfer as figures only. Its claims: Baxter tracks the learned ellipsoid "
             "profile while keeping dx; the Pandas reproduce the task but match the ellipsoid only "
             "approximately (other bases, other capabilities). Ours: the mean distance to M_hat is %s on the "
             "two Pandas than on Baxter (ratio above); Baxter holds dx to the accuracy in the table, the "
             "Pandas less well where their joint limits act (steps in the table). Differences: "
             "the extraction is vertical (the direction of the main axis of our teacher's ellipsoid), not "
             "along the paper's second axis; the demonstrations differ by posture only, not in timing; the "
             "two main reproductions use dx as main task for both arms. The paper's split needs the "
             "scale-aware damping: the torque-weighted ellipsoid's entries are of order 1e4, where the "
             "default absolute rule never acts, and with it the commanded velocities saturate the joint "
             "limits at every step (measured 2026-12-17: dx off by 0.20 m, d 0.075 -> 0.47); with the "
             "relative rule (its task file) no joint limit is reached and the split tracks as the dx-main "
             "reproduction does (rows above). The postures (bimanual_postures.png) are 3-D stick figures of "
             "the kinematic trees, without the robots' shapes." % ("larger" if closer else "NOT larger"))
    tp.write_results(out, "bimanual_transfer", "Manipulability transfer between robots for a bimanual task",
                     ["Fig:ManipTransferExpGMM", "Fig:ManipTransferReproBaxter", "Fig:ManipTransferReproFranka",
                      "Eq:MultipleArmsVelocityMapping", "Eq:ManipTrackSecTask"],
                     setup, tables, ["bimanual_transfer.png", "bimanual_distance.png", "bimanual_postures.png"], notes)


if __name__ == "__main__":
    main(sys.argv[1])
