#!/usr/bin/python3
"""Fig:Nao from the files of scripts/paper/nao_com.sh:
  plot_nao_com.py OUT_DIR
reads OUT_DIR/{velocity,force}.task.json and .h5 (manip-track --task) and posture-{first,last}.json
(manip-info --q, velocity run); writes nao_com.png, results.json and table.md.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rest_plots as rp  # noqa: E402
from rest_plots import mp, tp  # noqa: E402
from plot_allegro_hand import read_stack_run  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PRIMARY = ["l_foot", "l_foot_R", "r_foot", "r_foot_R", "com_xy"]  # tasks of priority 0
SKIP = ("frame", "Finger", "Thumb", "gaze", "sole", "gripper")  # sensor frames and fingers: not drawn
TYPES = ["velocity", "force"]


def main(out):
    stacks = {k: rp.read_json(os.path.join(out, "%s.task.json" % k)) for k in TYPES}
    runs = {k: read_stack_run(os.path.join(out, "%s.h5" % k)) for k in TYPES}
    postures = {k: mp.read_positions(os.path.join(out, "posture-%s.json" % k)) for k in ("first", "last")}
    desired = np.array(stacks["velocity"]["tasks"][-1]["target"])
    m = runs["velocity"]["tasks"]["com_M"]["M"]

    fig = plt.figure(figsize=(15, 5))
    for i, (k, title, color, mk) in enumerate([("first", "initial posture", "0.55", m[0]),
                                               ("last", "final posture", "k", m[-1])]):
        ax = fig.add_subplot(1, 3, i + 1, projection="3d")
        mp.draw_tree_3d(ax, postures[k], color, label=title, skip=SKIP)
        com = postures[k][2]
        ax.scatter(*com, color=rp.RED, s=40, label="centre of mass")
        mp.draw_ellipsoid_3d(ax, com, desired, 1.0, rp.GREEN, label="desired $\\hat M$")
        mp.draw_ellipsoid_3d(ax, com, mk, 1.0, rp.YELLOW if k == "first" else rp.PURPLE,
                             label="initial $M$" if k == "first" else "final $M$", alpha=0.5)
        mp.equal_axes_3d(ax, np.array([p for n, p in postures[k][0].items() if not any(s in n for s in SKIP)]))
        ax.set_title("NAO, %s (CoM velocity ellipsoids $M^{1/2}u$)" % title, fontsize=9)
        ax.legend(fontsize=7, loc="upper left")
    ax = fig.add_subplot(1, 3, 3)
    for k, color in zip(TYPES, (rp.PURPLE, rp.BLUE)):
        ax.plot(runs[k]["t"], runs[k]["diagnostics"]["error.com_M"], color=color, lw=2, label="%s ellipsoid" % k)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("$d(M_t, \\hat M)$ (affine-invariant)")
    ax.set_title("distance of the CoM ellipsoid to $\\hat M$", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.subplots_adjust(left=0.02, right=0.98, wspace=0.25)
    fig.savefig(os.path.join(out, "nao_com.png"), dpi=110)

    rows, summary = [], []
    for k in TYPES:
        d = runs[k]["diagnostics"]
        held = max(float(d["error." + p].max()) for p in PRIMARY)
        rows += [["%s: initial d(M, M_hat)" % k, None, tp.number(float(d["error.com_M"][0]))],
                 ["%s: final d(M, M_hat)" % k, None, tp.number(float(d["error.com_M"][-1]))],
                 ["%s: max error of the feet and CoM projection tasks" % k, None, tp.number(held)],
                 ["%s: max joint speed [rad/s]" % k, None, tp.number(float(d["joint_speed"].max()))]]
        summary.append("%s: d %s from %.3g to %.3g, feet and CoM projection held within %.2g"
                       % (k, "decreases" if d["error.com_M"][-1] < d["error.com_M"][0] else "does NOT decrease",
                          d["error.com_M"][0], d["error.com_M"][-1], held))
    notes = ("The paper shows Fig:Nao only (no numbers): the distance decreases while NAO keeps its balance, "
             "with the arms stretched along the frontal axis at the end. Ours: %s (m and rad; over %.3g s). "
             "Finding: with the six virtual joints in J_CoM (Mistry08) the base translations contribute the "
             "identity, so the CoM ellipsoid of all 31 coordinates is I + O(0.005) (at q0) and "
             "nearly untrackable (1.3 x stretched along x: d 0.262 -> 0.261 in 3 s); the task files weight "
             "the virtual joints out (actuator_limits 1e-6 for velocity, 1e6 for force, Eq:WeightedFK), "
             "giving the ellipsoid of the actuated joints. The default absolute damping (0.05) smothers the "
             "velocity case (4e-5 rad/s, d 1.5002 -> 1.5000 in 3 s); the runs use \"damping\": \"relative\"."
             % ("; ".join(summary), runs["velocity"]["t"][-1]))
    setup = ("data/robots/nao_v50.urdf with a floating base (31 coordinates), q0 = %s (standing, knees bent, "
             "arms down). Priority 0: l_sole and r_sole position and orientation and the CoM's (x, y) held "
             "(K = 10/s, Eq:JacobianBalancing); priority 1: the CoM's manipulability (Eq:CoMtracking, K_M = "
             "%s/s) towards the ellipsoid of the same stance with both arms stretched forward; task-priority "
             "law, relative damping, %d steps of %s s (data/paper/nao_com/{velocity,force}.task.json)."
             % (rp.list_text(stacks["velocity"]["q0"]), stacks["velocity"]["tasks"][-1]["gain"],
                len(runs["velocity"]["t"]) - 1, stacks["velocity"]["simulation"]["dt"]))
    tp.write_results(out, "nao_com", "Manipulability tracking for a humanoid centre of mass (NAO)",
                     ["Fig:Nao", "Eq:JacobianBalancing", "Eq:CoMtracking"], setup,
                     [{"caption": "NAO: the CoM ellipsoid's distance and the balance tasks (Fig:Nao)",
                       "columns": ["quantity", "paper", "ours"], "rows": rows}], ["nao_com.png"], notes)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    main(sys.argv[1])
