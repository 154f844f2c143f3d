#!/usr/bin/python3
"""Fig:FirstTask and Tab:TrackingDistances from the files of scripts/paper/first_task.sh:
  plot_first_task.py OUT_DIR
reads OUT_DIR/main-task.h5, redundancy.h5 (manip-track) and compare.json (manip-compare), writes
OUT_DIR/first_task.png, first_task_distance.png, results.json and table.md.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import track_plots as tp  # noqa: E402
from track_plots import mp  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

CASES = [("main task", "main-task.h5", "(a) Manipulability tracking as main task (Eq:ManipTrackFirstTask)"),
         ("redundancy resolution", "redundancy.h5",
          "(b) Redundancy resolution, tip held (Eq:ManipTrackSecTask)")]


def close_up(ax, m_desired, m, color, label, title):
    mp.draw_ellipse(ax, [0, 0], m_desired, tp.SCALE, tp.DESIRED, alpha=0.35, label="desired")
    mp.draw_ellipse(ax, [0, 0], m, tp.SCALE, color, alpha=0.45, label=label)
    mp.finish(ax, title, xlabel="$x_1$ [0.1 m/s per rad/s]", ylabel="$x_2$ [0.1 m/s per rad/s]")
    r = 1.15 * tp.SCALE * max(np.sqrt(np.linalg.eigvalsh(m_desired)[-1]), np.sqrt(np.linalg.eigvalsh(m)[-1]))
    ax.set_xlim(-r, r)
    ax.set_ylim(-r, r)


def main(out):
    table = tp.read_table(os.path.join(out, "compare.json"))
    runs = {label: mp.read_runs(os.path.join(out, name))[0] for label, name, _ in CASES}

    fig = plt.figure(figsize=(12, 8.5))
    grid = fig.add_gridspec(3, 4, height_ratios=[1, 1, 2.2])
    for col, (label, _, title) in enumerate(CASES):
        r = runs[label]
        m_desired = tp.target_of(r)
        close_up(fig.add_subplot(grid[0:2, 2 * col]), m_desired, r["M"][0], tp.INITIAL, "initial",
                 "initial, d = %.3f" % table[label]["initial_distance"])
        close_up(fig.add_subplot(grid[0:2, 2 * col + 1]), m_desired, r["M"][-1], tp.FINAL, "final",
                 "final, d = %.3f" % table[label]["final_distance"])
        ax = fig.add_subplot(grid[2, 2 * col:2 * col + 2])
        tp.draw_posture_sequence(ax, r)
        x0, x1 = r["x"][0], r["x"][-1]
        mp.draw_ellipse(ax, x0, r["M"][0], tp.SCALE, tp.INITIAL, alpha=0.5, label="initial $M$")
        mp.draw_ellipse(ax, x1, m_desired, tp.SCALE, tp.DESIRED, alpha=0.4, label="desired $\\hat{M}$")
        mp.draw_ellipse(ax, x1, r["M"][-1], tp.SCALE, tp.FINAL, alpha=0.45, label="final $M$")
        mp.finish(ax, title)
    fig.suptitle("Fig. FirstTask: 4-DoF planar arm (links 4 m), velocity-based manipulability tracking")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "first_task.png"), dpi=130)

    fig, ax = plt.subplots(figsize=(7, 4))
    mp.plot_distance(ax, [(label, [runs[label]]) for label, _, _ in CASES])
    ax.set_title("Fig. FirstTask: distance to the desired ellipsoid")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "first_task_distance.png"), dpi=130)

    main_row, red_row = table["main task"], table["redundancy resolution"]
    rows = [["Main task, initial d", 1.342, tp.number(main_row["initial_distance"])],
            ["Main task, final d", 0.199, tp.number(main_row["final_distance"])],
            ["Redundancy resolution, initial d", 2.194, tp.number(red_row["initial_distance"])],
            ["Redundancy resolution, final d", 0.955, tp.number(red_row["final_distance"])],
            ["Redundancy resolution, largest tip drift [m]", None, tp.number(red_row["max_position_error"])]]
    setup = ("4-DoF planar arm, links of 4 m, velocity manipulability of the tip (2x2), undamped "
             "pseudo-inverses, dt = 0.01 s. (a) main task (Eq:ManipTrackFirstTask): q0 = (0, pi/4, pi/2, "
             "pi/8) rad, desired M = the ellipsoid of q = (pi/2, -pi/6, -pi/2, -pi/2) rad, K_M = 3 I "
             "1/s, %d steps. (b) redundancy resolution (Eq:ManipTrackSecTask): q0 = (-pi/2, pi/6, pi/2, "
             "1.4) rad, tip held at its initial position with K_x = 8 I 1/s, desired M = [20 -40; -40 150], "
             "K_M = 5 I 1/s, %d steps. Scenarios, gains and step counts from the authors' public MATLAB "
             "examples (ManipulabilityTrackingMainTask.m task 2, ManipulabilityTrackingSecondaryTask.m task 1)."
             % (main_row["steps"], red_row["steps"]))
    notes = notes_for(rows)
    tp.write_results(out, "first_task", "Manipulability tracking as main task and as redundancy resolution",
                     ["Fig:FirstTask", "Tab:TrackingDistances", "Eq:ManipTrackFirstTask",
                      "Eq:ManipTrackSecTask"],
                     setup, [{"caption": "Tab:TrackingDistances: initial and final d(M_hat, M_t)",
                              "columns": ["quantity", "paper", "ours"], "rows": rows}],
                     ["first_task.png", "first_task_distance.png"], notes)


def notes_for(rows):
    return (tp.agreement(rows) + " The paper does not print the scenarios; those of the authors' public "
            "MATLAB examples (main task: task 2 of ManipulabilityTrackingMainTask.m; redundancy resolution: "
            "task 1 of ManipulabilityTrackingSecondaryTask.m) give its numbers, so we take them to be the "
            "paper's. In (b) the position task holds the tip while the nullspace motion changes the "
            "ellipsoid; the largest tip drift is listed.")


if __name__ == "__main__":
    main(sys.argv[1])
