#!/usr/bin/python3
"""Figure of scripts/posture-search.sh:
  plot-posture-search.py OUT_DIR
reads OUT_DIR/{redundancy,panda}.h5 (manip-track; run 0 is the given posture) and {redundancy,panda}.json
(manip-compare), writes OUT_DIR/posture_search.png (per case: the final distance over the sampled postures,
sorted, against the given posture's; the distance over time of the best posture and the given one) and
results.json.
"""
import json
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

CASES = [("redundancy", "(a) redundancy resolution, 4-DoF planar arm (Eq:ManipTrackSecTask)"),
         ("panda", "(b) Panda, translational ellipsoid as main task (Eq:ManipTrackFirstTask)")]


def main(out):
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5))
    results = {}
    for row, (case, title) in enumerate(CASES):
        with open(os.path.join(out, case + ".json")) as f:
            table = json.load(f)
        final = np.array([r["final_distance"] for r in table])
        given, sampled = final[0], final[1:]
        best = 1 + int(np.argmin(sampled))
        with h5py.File(os.path.join(out, case + ".h5"), "r") as f:
            runs = f["runs"]
            names = sorted(runs.keys())
            t = {i: runs[names[i]]["t"][()] for i in (0, best)}
            d = {i: runs[names[i]]["diagnostics/distance"][()] for i in (0, best)}
            q0 = {i: runs[names[i]]["q"][0].tolist() for i in (0, best)}
        results[case] = {"postures": len(sampled), "given_final_distance": float(given),
                         "best_run": best, "best_final_distance": float(final[best]),
                         "best_q0": q0[best], "given_q0": q0[0],
                         "given_final_position_error": table[0]["final_position_error"],
                         "best_final_position_error": table[best]["final_position_error"],
                         "median_final_distance": float(np.median(sampled)),
                         "better_than_given": int(np.sum(sampled < given))}
        ax = axes[row][0]
        ax.plot(np.arange(1, len(sampled) + 1), np.sort(sampled), ".", ms=3, color="tab:blue",
                label="sampled postures (sorted)")
        ax.axhline(given, color="tab:red", ls="--", label="given posture: %.3f" % given)
        ax.set_yscale("log")
        ax.set_xlabel("rank among %d sampled postures" % len(sampled))
        ax.set_ylabel("final affine-invariant distance")
        ax.set_title(title, fontsize=10)
        ax.legend(fontsize=8)
        ax = axes[row][1]
        ax.plot(t[0], d[0], color="tab:red", label="given posture (run 0)")
        ax.plot(t[best], d[best], color="tab:green", label="best posture (run %d): %.3f" % (best, final[best]))
        ax.set_xlabel("t [s]")
        ax.set_ylabel("distance to the desired ellipsoid")
        ax.set_title("best posture against the given one", fontsize=10)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "posture_search.png"), dpi=110)
    with open(os.path.join(out, "results.json"), "w") as f:
        json.dump(results, f, indent=1)
    for case, r in results.items():
        print("%s: given posture %.4f, best of %d sampled %.4f (run %d), median %.4f, %d better than the given"
              % (case, r["given_final_distance"], r["postures"], r["best_final_distance"], r["best_run"],
                 r["median_final_distance"], r["better_than_given"]))


if __name__ == "__main__":
    main(sys.argv[1])
