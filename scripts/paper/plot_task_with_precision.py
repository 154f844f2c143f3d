#!/usr/bin/python3
"""Fig:TaskWithPrecision from the files of scripts/paper/task_with_precision.sh:
  plot_task_with_precision.py OUT_DIR
reads OUT_DIR/{equal,x1,x2,correlation}.h5 (manip-track) and compare.json (manip-compare), writes
OUT_DIR/task_with_precision.png, results.json and table.md.
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import track_plots as tp  # noqa: E402
from track_plots import mp  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

CASES = [("equal", "equal", "(a) equal precision", "#1f77b4"),
         ("x1", "precision on x1", "(b) precision on $x_1$ (10:1)", "#ff7f0e"),
         ("x2", "precision on x2", "(c) precision on $x_2$ (10:1)", "#2ca02c"),
         ("correlation", "precision on the correlation", "(d) precision on the correlation (3:1)", "#9467bd")]
INITIAL = "#1a1a80"  # dark blue (Fig:TaskWithPrecision)
TIME_SCALE = math.sqrt(2e-4)  # ellipses over time: t + sqrt(2e-4) M^(1/2) u, in s


def main(out):
    runs = {f: mp.read_runs(os.path.join(out, f + ".h5"))[0] for f, _, _, _ in CASES}
    table = tp.read_table(os.path.join(out, "compare.json"))
    desired = tp.target_of(runs["equal"])

    fig = plt.figure(figsize=(22, 8.5))
    grid = fig.add_gridspec(2, 5, height_ratios=[2.2, 1])
    for col, (f, label, title, color) in enumerate(CASES):
        r = runs[f]
        ax = fig.add_subplot(grid[0, col])
        links = tp.links_of(r)
        for t_show, gray in ((0.0, "0.8"), (0.25, "0.5"), (r["t"][-1], "0.1")):
            i = int(np.argmin(np.abs(r["t"] - t_show)))
            x = mp.draw_posture(ax, links, r["q"][i], gray, label="posture at t = %.2f s" % r["t"][i])
            mp.draw_ellipse(ax, x, r["M"][i], tp.SCALE, color, alpha=0.3)
        mp.draw_ellipse(ax, r["x"][0], r["M"][0], tp.SCALE, INITIAL, alpha=0.35, label="initial $M$")
        mp.draw_ellipse(ax, r["x"][-1], desired, tp.SCALE, tp.DESIRED, fill=False, lw=2, label="desired $\\hat{M}$")
        ax.plot(r["x"][:, 0], r["x"][:, 1], color=color, lw=2.2, label="end-effector trajectory")
        mp.finish(ax, title)

        ax = fig.add_subplot(grid[1, col])
        for i in range(0, len(r["t"]), 10):
            mp.draw_ellipse(ax, [r["t"][i], 0], desired, TIME_SCALE, tp.DESIRED, alpha=0.15,
                            label="desired" if i == 0 else None)
            mp.draw_ellipse(ax, [r["t"][i], 0], r["M"][i], TIME_SCALE, color, alpha=0.35,
                            label="$M_t$" if i == 0 else None)
        mp.finish(ax, "$M_t$ over time (d: %.3f -> %.3g)" % (table[label]["initial_distance"],
                                                           table[label]["final_distance"]),
                  xlabel="t [s]", ylabel="$M$ (ellipse axes x %.3f s per m/s)" % TIME_SCALE)
        radius = 1.2 * TIME_SCALE * np.sqrt(max(np.linalg.eigvalsh(m)[-1] for m in list(r["M"]) + [desired]))
        ax.set_xlim(-radius, r["t"][-1] + radius)
        ax.set_ylim(-radius, radius)

    ax = fig.add_subplot(grid[:, 4])
    for f, label, title, color in CASES:
        r = runs[f]
        for i in range(0, len(r["t"]), 4):
            mp.draw_ellipse(ax, r["x"][i], r["M"][i], tp.SCALE, color, alpha=0.08)
        ax.plot(r["x"][:, 0], r["x"][:, 1], color=color, lw=2.2, label=label)
    mp.draw_ellipse(ax, runs["equal"]["x"][0], runs["equal"]["M"][0], tp.SCALE, INITIAL, alpha=0.4,
                    label="initial $M$")
    mp.finish(ax, "(e) end-effector trajectories and ellipsoids")
    fig.suptitle("Fig. TaskWithPrecision: manipulability tracking as main task with diagonal precision gains "
                 "(Eq:FullGainMat)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "task_with_precision.png"), dpi=110)

    rows = []
    for f, label, _, _ in CASES:
        r, row = runs[f], table[label]
        d = r["diagnostics"]["distance"]
        rows.append([label + ": final d", None, tp.number(row["final_distance"]),
                     tp.number(row["initial_distance"]), row["steps_to_tolerance"], tp.number(float(np.linalg.norm(r["x"][-1] - r["x"][0]))),
                     tp.number(float(d[int(np.argmin(np.abs(r["t"] - 0.25)))]))])
    setup = ("4-DoF planar arm, links of 4 m, velocity manipulability of the tip (2x2), manipulability "
             "tracking as main task (Eq:ManipTrackFirstTask), undamped pseudo-inverses, dt = 0.01 s, %d "
             "steps. q0 = (pi/2, -pi/6, -pi/2, -pi/2) rad, desired: the ellipsoid of q = (0, pi/4, pi/2, "
             "pi/8) rad. K_M = diag of the precision (Eq:FullGainMat), Mandel order (m11, m22, sqrt2 m12), "
             "1/s: (1/0.3, 1/0.3, 1/0.3), (1/0.03, 1/0.3, 1/0.3), (1/0.3, 1/0.03, 1/0.3), (1/0.3, 1/0.3, "
             "1/0.1). Scenario, covariances and step count from the authors' public "
             "ManipulabilityTrackingControllerGains.m." % table["equal"]["steps"])
    result_tables = [{"caption": "Fig:TaskWithPrecision (the paper gives only figures)",
                      "columns": ["quantity", "paper", "ours", "ours: initial d",
                                  "ours: steps to d <= %g" % table["equal"]["tolerance"],
                                  "ours: tip displacement [m]", "ours: d at t = 0.25 s"], "rows": rows}]
    tp.write_results(out, "task_with_precision", "Manipulability tracking with precision matrices as gains",
                     ["Fig:TaskWithPrecision", "Eq:FullGainMat", "Eq:ManipTrackFirstTask"], setup,
                     result_tables, ["task_with_precision.png"], notes(runs, rows))


def notes(runs, rows):
    final = {r[0].split(":")[0]: r[2] for r in rows}
    at_quarter = {r[0].split(":")[0]: r[6] for r in rows}
    converged = [k for k, v in final.items() if v <= 0.1]
    return ("The paper shows this experiment as figures only. Its claims: every gain ends matching the "
            "desired ellipsoid; a high precision on one component makes the robot fit that component first; "
            "the gains change the end-effector trajectory. The second claim is shown by the figure's M-over-time "
            "row, not measured here. Ours after %.2f s: final d %s; d <= 0.1 reached "
            "by %s; d at t = 0.25 s %s; the end-effector paths differ (figure (e), tip displacements in the "
            "table). Scenario and precisions from the authors' public MATLAB example."
            % (runs["equal"]["t"][-1], ", ".join("%s %.3g" % kv for kv in final.items()),
               ", ".join(converged) if converged else "none",
               ", ".join("%s %.3g" % kv for kv in at_quarter.items())))


if __name__ == "__main__":
    main(sys.argv[1])
