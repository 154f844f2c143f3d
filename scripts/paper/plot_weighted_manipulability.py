#!/usr/bin/python3
"""Fig:WeightedManipulability from the files of scripts/paper/weighted_manipulability.sh:
  plot_weighted_manipulability.py OUT_DIR
reads OUT_DIR/ellipsoid-{equal,q1..q4}.h5, track-{equal,highest-q1,lowest-q1}.h5 (manip-track)
and compare.json (manip-compare); writes weighted_manipulability.png, weighted_joints.png,
weighted_distance.png, results.json and table.md.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rest_plots as rp  # noqa: E402
from rest_plots import mp, tp  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

WEIGHTED = ["q1", "q2", "q3", "q4"]
TRACKS = [("equal", "equal maximal joint velocities"), ("highest-q1", "highest velocity limit for $q_1$"),
          ("lowest-q1", "lowest velocity limit for $q_1$")]
JOINT_COLORS = plt.get_cmap("tab10").colors


def limits_of(run):
    return [float(v) for v in tp.option(run, "actuator-limits").split(",")]


def main(out):
    ell = {k: mp.read_runs(os.path.join(out, "ellipsoid-%s.h5" % k))[0] for k in ["equal"] + WEIGHTED}
    runs = {k: mp.read_runs(os.path.join(out, "track-%s.h5" % k))[0] for k, _ in TRACKS}
    table = tp.read_table(os.path.join(out, "compare.json"))

    # (a) the weighted ellipsoids at one configuration
    fig, ax = plt.subplots(figsize=(7, 7))
    r = ell["equal"]
    links = tp.links_of(r)
    x = mp.draw_posture(ax, links, r["q"][0], "0.2", label="posture")
    mp.draw_ellipse(ax, x, r["M"][0], tp.SCALE, rp.GRAY, alpha=0.5, label="equal limits (1 rad/s)")
    for i, k in enumerate(WEIGHTED):
        mp.draw_ellipse(ax, x, ell[k]["M"][0], tp.SCALE, JOINT_COLORS[i], alpha=1.0, fill=False, lw=2,
                        label="$\\dot q_{%d,\\max}$ = 5 rad/s, others 1" % (i + 1))
    mp.finish(ax, "Fig. WeightedManipulability (a): $M = J W W^T J^T$ (ellipses 0.1 $M^{1/2}u$)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "weighted_manipulability.png"), dpi=130)

    # (b) joint trajectories of the tracking
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    for ax, (k, title) in zip(axes, TRACKS):
        run = runs[k]
        for j in range(run["q"].shape[1]):
            ax.plot(run["t"], run["q"][:, j], color=JOINT_COLORS[j], lw=2, label="$q_%d$" % (j + 1))
        ax.set_title("%s, $W$ = diag(%s)" % (title, ", ".join("%g" % w for w in limits_of(run))), fontsize=10)
        ax.set_ylabel("q [rad]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, ncol=4)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle("Fig. WeightedManipulability (b): joint trajectories, tracking as main task")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "weighted_joints.png"), dpi=130)

    fig, ax = plt.subplots(figsize=(7, 4))
    mp.plot_distance(ax, [(title.replace("$", "").replace("_", ""), [runs[k]]) for k, title in TRACKS])
    ax.set_title("Fig. WeightedManipulability: distance to the desired ellipsoid")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "weighted_distance.png"), dpi=130)

    # tables
    equal_volume = np.sqrt(np.linalg.det(ell["equal"]["M"][0]))
    rows_a, deviation = [], 0.0
    for i, k in enumerate(["equal"] + WEIGHTED):
        m = ell[k]["M"][0]
        w, v = np.linalg.eigh(m)
        angle = np.degrees(np.arctan2(v[1, 1], v[0, 1])) % 180.0
        label = "equal limits" if k == "equal" else "q%d 5x faster" % i
        rows_a.append([label + ": sqrt(det M) / equal's", None, tp.number(np.sqrt(np.linalg.det(m)) / equal_volume)])
        rows_a.append([label + ": major-axis angle [deg]", None, tp.number(angle)])
        jac = tp.planar_jacobian(links, ell[k]["q"][0])
        expected = jac @ np.diag(np.square(limits_of(ell[k]))) @ jac.T
        deviation = max(deviation, np.abs(m - expected).max() / np.abs(expected).max())
    rows_a.append(["max relative deviation from J W W^T J^T computed independently", None,
                   tp.number(deviation)])

    rows_b, travel = [], {}
    for k, title in TRACKS:
        q = runs[k]["q"]
        travel[k] = float(np.abs(q[-1, 0] - q[0, 0]))
        others = float(np.abs(q[-1, 1:] - q[0, 1:]).sum())
        rows_b.append(["%s: final d" % k, None, tp.number(table[k]["final_distance"])])
        rows_b.append(["%s: abs(q1(end) - q1(0)) [rad]" % k, None, tp.number(travel[k])])
        rows_b.append(["%s: sum of abs(qk(end) - qk(0)), k = 2..4 [rad]" % k, None, tp.number(others)])

    ordered = travel["highest-q1"] > travel["equal"] > travel["lowest-q1"]
    notes = ("(b) %s the paper: q1 moves %.3g rad with the highest limit on q1, %.3g rad with equal limits and "
             "%.3g rad with the lowest limit (the paper: q1 'significantly moves' with the highest limit, its "
             "influence is 'minimal' with the lowest). The final distances to the desired ellipsoid are in "
             "the table; the weighted runs track the same (unweighted) desired ellipsoid with their weighted "
             "ellipsoid, so their final postures differ. (a) Each ellipsoid stretches along the direction the "
             "faster joint moves the tip, as the paper's Fig. WeightedManipulability (a); the tool's weighted "
             "ellipsoids equal J W W^T J^T computed independently (relative deviation %.2g). The paper gives "
             "figures only, no numbers."
             % ("As" if ordered else "NOT as", travel["highest-q1"], travel["equal"], travel["lowest-q1"],
                deviation))
    setup = ("4-DoF planar arm, links of 4 m, velocity manipulability of the tip (2x2), weighted by "
             "W = diag(qdot_max) (manip-track --actuator-limits, Eq:WeightedFK). (a) q = (0, pi/4, pi/2, pi/8) "
             "rad, limits 1 rad/s and 5 rad/s for joint k (ManipulabilityActuationContribution.m). (b) main "
             "task (Eq:ManipTrackFirstTask with Eq:WeightedVelocityManipJacobian): q0 = (pi/2, -pi/6, -pi/2, "
             "-pi/2) rad, desired M = the unweighted ellipsoid of (pi/16, pi/4, pi/8, -pi/8) rad, K_M = 3 I "
             "1/s, dt = 0.01 s, %d steps, undamped pseudo-inverse; limits (1, 1, 1, 1), (5, 1, 1, 1) and "
             "(0.2, 1, 1, 1) rad/s (ManipulabilityTrackingMainTask.m, task 1)." % table["equal"]["steps"])
    tp.write_results(out, "weighted_manipulability", "Actuator contribution: weighted manipulability",
                     ["Fig:WeightedManipulability", "Eq:WeightedFK", "Eq:WeightedVelocityManipJacobian"], setup,
                     [{"caption": "(a) Weighted velocity ellipsoids at q = (0, pi/4, pi/2, pi/8)",
                       "columns": ["quantity", "paper", "ours"], "rows": rows_a},
                      {"caption": "(b) Tracking as main task with actuator limits (Fig:WeightedManipulability b)",
                       "columns": ["quantity", "paper", "ours"], "rows": rows_b}],
                     ["weighted_manipulability.png", "weighted_joints.png", "weighted_distance.png"], notes)


if __name__ == "__main__":
    main(sys.argv[1])
