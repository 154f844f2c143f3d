#!/usr/bin/python3
"""Figures of the manipulability transfer pipeline (scripts/transfer.sh), from its files only:
  plot-transfer.py OUT_DIR
reads OUT_DIR/demos-*.h5 (teacher runs), model-M.json, reference.h5 and student-*.h5, and writes
OUT_DIR/figures/*.png: demonstrations, GMM components, the GMR reference (path and ellipsoids, and M over
time with its covariance), the student's reproductions, the distance to the reference over time, and the
SPD-cone view of the 2x2 ellipsoids (paper, Figs. ManipTransferGMM, ManipTransferGMR, ManipTransferTracking).
"""
import glob
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "plotting"))
import manip_plots as mp  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

SCALE = 0.1  # ellipse drawing scale: the axes of M^(1/2) in m/s per rad/s, drawn x0.1 as m

STUDENTS = [("student-position.h5", "position only (no manipulability term)", "#ff7f0e"),
            ("student-scalar.h5", "$K_M$ scalar", "#5b2c6f"),
            ("student-precision.h5", "$K_M$ from GMR precision", "#17becf")]


def main(out):
    fig_dir = os.path.join(out, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    demos = [r for f in sorted(glob.glob(os.path.join(out, "demo-*.h5"))) for r in mp.read_runs(f)]
    reference = mp.read_runs(os.path.join(out, "reference.h5"))
    model = mp.read_model(os.path.join(out, "model-M.json"))
    students = [(label, mp.read_runs(os.path.join(out, name)), color)
                for name, label, color in STUDENTS if os.path.exists(os.path.join(out, name))]

    fig, ax = plt.subplots(1, 2, figsize=(11, 5))
    mp.plot_paths_with_ellipses(ax[0], demos, mp.COLORS["demo"], "teacher demonstrations", SCALE)
    mp.finish(ax[0], "Demonstrations (3-DoF teacher); ellipses: $M^{1/2}$ x %g" % SCALE)
    mp.plot_gmm_components(ax[1], demos, model, reference, SCALE)
    mp.finish(ax[1], "SPD GMM, K = %d" % len(model["components"]))
    fig.tight_layout()
    fig.savefig(os.path.join(fig_dir, "demonstrations_gmm.png"), dpi=130)

    fig, ax = plt.subplots(figsize=(6, 5))
    mp.plot_paths_with_ellipses(ax, reference, mp.COLORS["reference"], "GMR $\\hat{x}_t$, $\\hat{M}_t$", SCALE)
    mp.finish(ax, "Desired path and manipulability (GMR); ellipses x %g" % SCALE)
    fig.tight_layout()
    fig.savefig(os.path.join(fig_dir, "reference.png"), dpi=130)

    fig = plt.figure(figsize=(7, 7))
    mp.plot_profile_over_time(fig, reference, demos)
    fig.suptitle("GMR on the SPD manifold: $\\hat{M}_t$ and its covariance")
    fig.tight_layout()
    fig.savefig(os.path.join(fig_dir, "reference_over_time.png"), dpi=130)

    if students:
        fig, axes = plt.subplots(1, len(students), figsize=(5.2 * len(students), 5), squeeze=False)
        for ax, (label, runs, color) in zip(axes[0], students):
            r, ref = runs[0], reference[0]
            for i in range(0, len(r["t"]), max(1, len(r["t"]) // 15)):
                j = min(i, len(ref["t"]) - 1)
                mp.draw_ellipse(ax, r["x"][i], ref["M"][j], SCALE, mp.COLORS["reference"], alpha=0.2,
                                label="desired" if i == 0 else None)
                mp.draw_ellipse(ax, r["x"][i], r["M"][i], SCALE, color, fill=False,
                                label="reproduced" if i == 0 else None)
            ax.plot(r["x"][:, 0], r["x"][:, 1], "k-", lw=1.5, label="end-effector path")
            links = mp.planar_links(r["attrs"].get("robot", "").split(":", 1)[-1])
            if links:
                for i, alpha in ((0, 0.35), (len(r["t"]) // 2, 0.55), (len(r["t"]) - 1, 0.9)):
                    tip = mp.draw_posture(ax, links, r["q"][i], "0.3", label="posture" if i == 0 else None,
                                          alpha=alpha)
                    ax.annotate("t = %.2f s" % r["t"][i], tip, textcoords="offset points", xytext=(6, 6),
                                fontsize=8)
            mp.finish(ax, "5-DoF student: " + label + "\n(ellipses x %g)" % SCALE)
        fig.tight_layout()
        fig.savefig(os.path.join(fig_dir, "reproductions.png"), dpi=130)

        fig, ax = plt.subplots(figsize=(7, 4))
        mp.plot_distance(ax, [(label, runs) for label, runs, _ in students])
        ax.set_title("Distance to the desired ellipsoids")
        fig.tight_layout()
        fig.savefig(os.path.join(fig_dir, "distance.png"), dpi=130)

        fig, ax = plt.subplots(figsize=(7, 4))
        mp.plot_distance(ax, [(label, runs) for label, runs, _ in students], key="joint_speed",
                         ylabel="$\\|\\dot{q}_t\\|$ [rad/s]")
        ax.set_title("Joint speed")
        fig.tight_layout()
        fig.savefig(os.path.join(fig_dir, "joint_speed.png"), dpi=130)

        fig, ax = plt.subplots(figsize=(7, 4))
        mp.plot_distance(ax, [(label, runs) for label, runs, _ in students], key="position_error",
                         ylabel="$\\|\\hat{x}_t - x_t\\|$ [m]")
        ax.set_title("Position error")
        fig.tight_layout()
        fig.savefig(os.path.join(fig_dir, "position_error.png"), dpi=130)

    fig = plt.figure(figsize=(7.5, 6))
    ax = fig.add_subplot(projection="3d")
    grey = ["0.35", "0.5", "0.65", "0.8"]
    series = [("demonstration %d" % (k + 1), d["M"], grey[k % 4]) for k, d in enumerate(demos)]
    series.append(("GMR reference", reference[0]["M"], mp.COLORS["reference"]))
    series += [(label, runs[0]["M"], color) for label, runs, color in students]
    mp.plot_spd_cone(ax, series)
    ax.set_title("Ellipsoids in the SPD cone")
    # The legend sits outside the axes: a tight bounding box keeps its longest label whole.
    fig.savefig(os.path.join(fig_dir, "spd_cone.png"), dpi=130, bbox_inches="tight")
    print(fig_dir)


if __name__ == "__main__":
    main(sys.argv[1])
