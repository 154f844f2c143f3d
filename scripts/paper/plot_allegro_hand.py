#!/usr/bin/python3
"""Fig:Allegro from the files of scripts/paper/allegro_hand.sh:
  plot_allegro_hand.py OUT_DIR
reads OUT_DIR/task.json (the stack), allegro_hand.h5 (manip-track --task) and posture-{first,last}.json
(manip-info --q); writes allegro_hand.png, results.json and table.md.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rest_plots as rp  # noqa: E402
from rest_plots import mp, tp  # noqa: E402
import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

FOLLOWERS = ["index", "middle", "ring"]  # relative_position tasks of the task file (tip - thumb tip)
SCALE = 0.5  # ellipsoids drawn as 0.5 M^(1/2) u, m (M in (m/s)^2 per (rad/s)^2)


def read_stack_run(path):
    """t, q, the diagnostics and every task's value and M of run 0 of a manip-track --task output."""
    with h5py.File(path, "r") as f:
        g = f["runs"][sorted(f["runs"].keys())[0]]
        run = {"t": g["t"][()], "q": g["q"][()],
               "diagnostics": {k: v[()] for k, v in g["diagnostics"].items()},
               "tasks": {k: {c: v[()] for c, v in t.items()} for k, t in g["tasks"].items()}}
    return run


def centre(positions, tips):
    return np.mean([positions[0][t] for t in tips], axis=0)


def main(out):
    stack = rp.read_json(os.path.join(out, "task.json"))
    tasks = {t["name"]: t for t in stack["tasks"]}
    tips = tasks["system"]["links"]
    desired = np.array(tasks["system"]["target"])
    run = read_stack_run(os.path.join(out, "allegro_hand.h5"))
    postures = {k: mp.read_positions(os.path.join(out, "posture-%s.json" % k)) for k in ("first", "last")}
    m = run["tasks"]["system"]["M"]
    d = run["diagnostics"]["error.system"]
    drift = {f: float(np.abs(run["tasks"][f]["value"] - run["tasks"][f]["value"][0]).max()) for f in FOLLOWERS}

    fig = plt.figure(figsize=(15, 5))
    for i, (k, title, color, mk) in enumerate([("first", "initial posture", "0.55", m[0]),
                                               ("last", "final posture", "k", m[-1])]):
        ax = fig.add_subplot(1, 3, i + 1, projection="3d")
        mp.draw_tree_3d(ax, postures[k], color, label=title)
        c = centre(postures[k], tips)
        ax.scatter(*c, color=rp.RED, s=20, label="object centre (mean of the fingertips)")
        mp.draw_ellipsoid_3d(ax, c, desired, SCALE, rp.GREEN, label="desired $\\hat M$")
        mp.draw_ellipsoid_3d(ax, c, mk, SCALE, rp.YELLOW if k == "first" else rp.PURPLE,
                             label="initial $M$" if k == "first" else "final $M$", alpha=0.5)
        mp.equal_axes_3d(ax, np.array(list(postures[k][0].values())))
        ax.set_title("Allegro hand, %s (ellipsoids %.1f $M^{1/2}u$)" % (title, SCALE), fontsize=9)
        ax.legend(fontsize=7, loc="upper left")
    ax = fig.add_subplot(1, 3, 3)
    ax.plot(run["t"], d, color=rp.PURPLE, lw=2)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("$d(M_t, \\hat M)$ (affine-invariant)")
    ax.set_title("distance of the fingers' system ellipsoid to $\\hat M$", fontsize=9)
    ax.grid(alpha=0.3)
    fig.subplots_adjust(left=0.02, right=0.98, wspace=0.25)
    fig.savefig(os.path.join(out, "allegro_hand.png"), dpi=110)

    rows = [["initial d(M, M_hat)", None, tp.number(float(d[0]))],
            ["final d(M, M_hat)", None, tp.number(float(d[-1]))],
            ["final / initial d", None, tp.number(float(d[-1] / d[0]))],
            ["max joint speed [rad/s]", None, tp.number(float(run["diagnostics"]["joint_speed"].max()))]]
    rows += [["%s tip relative to the thumb tip: max drift [m]" % f, None, tp.number(drift[f])]
             for f in FOLLOWERS]
    decreased = d[-1] < d[0]
    held = max(drift.values())
    notes = ("The paper shows Fig:Allegro only (no numbers): the hand changes its posture to match the "
             "desired ellipsoid \"as accurately as possible\" and \"only partially\", the grasp being kept. "
             "Ours: the distance %s from %.3g to %.3g in %.3g s (%.0f %%) while the three followers keep their "
             "tips relative to the thumb's within %.2g m (the held tasks' accuracy). As in the paper the match "
             "is partial: the 12 follower joints have 3 x 3 rows held, leaving 3 for the ellipsoid."
             % ("decreases" if decreased else "does NOT decrease", d[0], d[-1], run["t"][-1],
                100 * (1 - d[-1] / d[0]), held))
    setup = ("data/robots/allegro_right.urdf (16 joints), q0 = %s; grasp matrix G = [I I I I] (3 x 12, the "
             "object's centre is the mean of the fingertips), velocity ellipsoid of the system "
             "(Eq:MultipleArmsVelocityMapping), desired M_hat = %s (isotropic, the initial ellipsoid's volume). "
             "Priority 0: the thumb tracks M_hat (Eq:ManipTrackFirstTask, K_M = %s/s); 1: index, middle, ring "
             "hold their tips relative to the thumb tip (K = %s/s); 2: the followers track M_hat in the "
             "nullspace (Eq:ManipTrackSecTask); task-priority law, %d steps of %s s "
             "(data/paper/allegro_hand/allegro_hand.task.json)."
             % (rp.list_text(stack["q0"]), rp.matrix_text(desired), tasks["system"]["gain"],
                tasks["index"]["gain"], len(run["t"]) - 1, stack["simulation"]["dt"]))
    tp.write_results(out, "allegro_hand", "Manipulability tracking for a robotic hand (Allegro)",
                     ["Fig:Allegro", "Eq:MultipleArmsVelocityMapping", "Eq:ManipTrackFirstTask",
                      "Eq:ManipTrackSecTask"], setup,
                     [{"caption": "Allegro hand: the system ellipsoid's distance and the held grasp (Fig:Allegro)",
                       "columns": ["quantity", "paper", "ours"], "rows": rows}], ["allegro_hand.png"], notes)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    main(sys.argv[1])
