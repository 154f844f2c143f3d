#!/usr/bin/python3
"""Fig:NullspaceManip from the files of scripts/paper/nullspace_manip.sh:
  plot_nullspace_manip.py OUT_DIR
reads OUT_DIR/tracking.h5, nullspace.h5 (manip-track) and compare.json (manip-compare); writes
nullspace_manip.png, results.json and table.md.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rest_plots as rp  # noqa: E402
from rest_plots import mp, tp  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

CASES = [("tracking only", "tracking.h5", rp.BLUE), ("with nullspace task", "nullspace.h5", "k")]


def main(out):
    runs = {label: mp.read_runs(os.path.join(out, name))[0] for label, name, _ in CASES}
    table = tp.read_table(os.path.join(out, "compare.json"))
    held = runs["with nullspace task"]
    q1_hat = float(tp.option(held, "posture").split(",")[0])
    desired = tp.target_of(held)

    fig = plt.figure(figsize=(13, 6))
    grid = fig.add_gridspec(2, 3, width_ratios=[2, 1, 1])
    ax = fig.add_subplot(grid[:, 0])
    links = tp.links_of(held)
    x0 = mp.draw_posture(ax, links, runs["tracking only"]["q"][0], "0.8", label="initial posture")
    for label, _, color in CASES:
        r = runs[label]
        x = mp.draw_posture(ax, links, r["q"][-1], color, label="final, %s" % label)
        mp.draw_ellipse(ax, x, desired, tp.SCALE, rp.GREEN, alpha=0.35, label="desired $\\hat M$")
        mp.draw_ellipse(ax, x, r["M"][-1], tp.SCALE, rp.PURPLE, alpha=1.0, fill=False, lw=2,
                        label="final $M$")
    mp.draw_ellipse(ax, x0, runs["tracking only"]["M"][0], tp.SCALE, rp.YELLOW, alpha=0.5, label="initial $M$")
    mp.draw_posture(ax, links[:1], [q1_hat], rp.GREEN, label="desired first link")
    mp.finish(ax, "6-DoF planar arms (links 3 m), ellipses 0.1 $M^{1/2}u$")

    ax = fig.add_subplot(grid[0, 1:])
    mp.plot_distance(ax, [(label, [runs[label]]) for label, _, _ in CASES])
    ax.set_title("distance to the desired ellipsoid", fontsize=10)
    ax = fig.add_subplot(grid[1, 1:])
    for label, _, color in CASES:
        ax.plot(runs[label]["t"], runs[label]["q"][:, 0], color=color, lw=2, label=label)
    ax.axhline(q1_hat, color=rp.GREEN, ls="--", label="desired $q_1$")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("$q_1$ [rad]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.suptitle("Fig. NullspaceManip: manipulability tracking with a joint objective in the nullspace "
                 "of the manipulability Jacobian (Eq:ManipTrackNullspace)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "nullspace_manip.png"), dpi=130)

    rows, q1_error = [], {}
    for label, _, _ in CASES:
        q = runs[label]["q"][:, 0]
        q1_error[label] = float(np.abs(q - q1_hat).max())
        rows.append(["%s: initial d" % label, None, tp.number(table[label]["initial_distance"])])
        rows.append(["%s: final d" % label, None, tp.number(table[label]["final_distance"])])
        rows.append(["%s: max abs(q1 - q1_hat) [rad]" % label, None, tp.number(q1_error[label])])
    d_held, d_free = table["with nullspace task"]["final_distance"], table["tracking only"]["final_distance"]
    kept = q1_error["with nullspace task"] < q1_error["tracking only"]
    notes = ("%s the paper: the arm with the nullspace objective keeps q1 within %.3g rad of its desired angle "
             "(the pure tracker moves it by up to %.3g rad) and still reaches the desired ellipsoid (final d "
             "%.3g, against %.3g without the objective). The paper gives a figure only (no numbers). The "
             "nullspace objective is P only; the authors' example also damps it with the joint velocity."
             % ("As" if kept else "NOT as", q1_error["with nullspace task"], q1_error["tracking only"],
                d_held, d_free))
    setup = ("6-DoF planar arm, links of 3 m, velocity manipulability of the tip (2x2). q0 = (pi/3, -pi/6, 0, "
             "pi/2, pi/3, pi/3) rad; desired M = the ellipsoid of (pi/2, pi/4, pi/3, -pi/8, pi/3, pi/5) rad; "
             "K_M = 3 I 1/s; dt = 0.01 s, %d steps; adaptive damping (lambda 0.1 below sigma_min 0.01). "
             "Second arm: qdot_N = diag(20, 0, 0, 0, 0, 0) (q0 - q) 1/s projected by I - J_m^+ J_m "
             "(ManipulabilityTrackingWithNullspace.m)." % table["tracking only"]["steps"])
    tp.write_results(out, "nullspace_manip", "Nullspace of the manipulability Jacobian",
                     ["Fig:NullspaceManip", "Eq:ManipTrackNullspace"], setup,
                     [{"caption": "Tracking with and without a first-joint objective in the nullspace",
                       "columns": ["quantity", "paper", "ours"], "rows": rows}],
                     ["nullspace_manip.png"], notes)


if __name__ == "__main__":
    main(sys.argv[1])
