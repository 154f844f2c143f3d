#!/usr/bin/python3
"""Initial and final postures of the bimanual reproductions (Fig:ManipTransferReproBaxter,
Fig:ManipTransferReproFranka) from the files of scripts/paper/bimanual_transfer.sh:
  plot_bimanual_postures.py OUT_DIR
reads OUT_DIR/{baxter,baxter_split,pandas}.h5 (manip-track --task), their task files, reference.h5 and
posture-ROBOT-{first,last}.json (manip-info --q; the Pandas as posture-pandas-{left,right}-K.json, one per
arm, placed here at the task file's base positions); writes bimanual_postures.png: 3-D stick figures with the
system's ellipsoid M^F_a and the learned M_hat at the object (the grippers' midpoint).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rest_plots as rp  # noqa: E402
from rest_plots import mp  # noqa: E402
from plot_allegro_hand import read_stack_run  # noqa: E402
import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROWS = [("baxter", "Baxter (dx main task)"), ("baxter_split", "Baxter, the paper's split"),
        ("pandas", "two Pandas (dx main task)")]
SIZE = 0.15  # m: the largest semi-axis of the final M_hat as drawn


def posture(out, robot, k, stack):
    """read_positions' (bodies, edges, com) of one reproduction at its first or last sample."""
    if robot != "pandas":
        return mp.read_positions(os.path.join(out, "posture-%s-%s.json" % (robot, k)))
    bodies, edges = {}, []
    for arm in stack["robots"]:
        b, e, _ = mp.read_positions(os.path.join(out, "posture-pandas-%s-%s.json" % (arm["name"], k)))
        base = np.array(arm.get("base", {}).get("position", [0, 0, 0]), dtype=float)
        bodies.update({"%s/%s" % (arm["name"], n): p + base for n, p in b.items()})
        edges += [("%s/%s" % (arm["name"], p), "%s/%s" % (arm["name"], c)) for p, c in e]
    return bodies, edges, None


def main(out):
    with h5py.File(os.path.join(out, "reference.h5"), "r") as f:
        reference = f["runs"][sorted(f["runs"].keys())[0]]["tasks/system/M"][()]
    scale = SIZE / np.sqrt(np.linalg.eigvalsh(reference[-1]).max())
    fig = plt.figure(figsize=(10, 14))
    for r, (robot, name) in enumerate(ROWS):
        stack = rp.read_json(os.path.join(out, "%s_reproduction.task.json" % robot))
        tips = next(t for t in stack["tasks"] if t["name"] == "system")["links"]
        m = read_stack_run(os.path.join(out, "%s.h5" % robot))["tasks"]["system"]["M"]
        for c, (k, title, color, mk, mh) in enumerate([("first", "initial", "0.55", m[0], reference[0]),
                                                        ("last", "final", "k", m[-1], reference[-1])]):
            positions = posture(out, robot, k, stack)
            ax = fig.add_subplot(len(ROWS), 2, 2 * r + c + 1, projection="3d")
            mp.draw_tree_3d(ax, positions, color, label="%s posture" % title)
            centre = np.mean([positions[0][t] for t in tips], axis=0)
            mp.draw_ellipsoid_3d(ax, centre, mh, scale, rp.GREEN, label="learned $\\hat M^F_a$")
            mp.draw_ellipsoid_3d(ax, centre, mk, scale, rp.YELLOW if k == "first" else rp.PURPLE,
                                 label="%s $M^F_a$" % title, alpha=0.5)
            mp.equal_axes_3d(ax, np.array(list(positions[0].values())))
            ax.set_title("%s, %s" % (name, title), fontsize=9)
            ax.legend(fontsize=7, loc="upper left")
    fig.suptitle("dual force ellipsoids at the grippers' midpoint, drawn as %.3g $M^{1/2}u$" % scale, fontsize=10)
    fig.subplots_adjust(left=0.02, right=0.98, top=0.95, bottom=0.02, hspace=0.15)
    fig.savefig(os.path.join(out, "bimanual_postures.png"), dpi=100)


if __name__ == "__main__":
    main(sys.argv[1])
