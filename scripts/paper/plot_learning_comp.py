#!/usr/bin/python3
"""Fig:LearningComp from the files of scripts/paper/learning_comp.sh:
  plot_learning_comp.py OUT_DIR
reads OUT_DIR/demo.h5, model-{spd,cholesky}.json (manip-fit), gmr-{spd,cholesky}-wide.h5 (manip-regress),
truth-wide.h5, compare-{demo,wide}.json (manip-compare) and regress-*-wide.json (summaries); writes
learning_comp.png, learning_comp_distance.png, results.json and table.md.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rest_plots as rp  # noqa: E402
from rest_plots import mp, tp  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SCALE = 0.045  # ellipses along the time axis: t + 0.045 M^(1/2) u, |u| = 1


def gmm_mean(model):
    """(time, M) of the single component of a manip-fit model (SPD factor, or the Cholesky baseline's L)."""
    c = model["components"][0]
    if "M" in c["mean"]:
        return c["mean"]["t"][0], np.array(c["mean"]["M"])
    l11, l21, l22 = c["mean"]["M_cholesky"]  # spd::cholesky_vec: lower triangle column by column
    low = np.array([[l11, 0.0], [l21, l22]])
    return c["mean"]["t"][0], low @ low.T


def distance(a, b):
    """Affine-invariant distance (Eq:SPDdist), for the curves over time only."""
    aih = np.linalg.inv(rp.sqrtm(a))
    return float(np.sqrt(np.sum(np.log(np.linalg.eigvalsh(aih @ b @ aih)) ** 2)))


YLABEL = "ellipse $0.045\\,M^{1/2}u$ [unit$^{1/2}$]"


def frame(ax, truth):
    """The time axis of the ellipse plots, with room for the ellipses (patches do not autoscale)."""
    ax.set_xlim(truth["t"][0] - 0.1, truth["t"][-1] + 0.1)
    ax.set_ylim(-0.12, 0.3)  # room for the legend above the ellipses
    ax.set_aspect("equal", adjustable="box")


def ellipses_over_time(ax, run, color, label, every, alpha=0.35):
    for k, i in enumerate(range(0, len(run["t"]), every)):
        mp.draw_ellipse(ax, [run["t"][i], 0.0], run["M"][i], SCALE, color, alpha=alpha,
                        label=label if k == 0 else None, fill=False, lw=1.4)


def main(out):
    demo = mp.read_runs(os.path.join(out, "demo.h5"))[0]
    truth = mp.read_runs(os.path.join(out, "truth-wide.h5"))[0]
    gmr = {k: mp.read_runs(os.path.join(out, "gmr-%s-wide.h5" % k))[0] for k in ("spd", "cholesky")}
    means = {k: gmm_mean(mp.read_model(os.path.join(out, "model-%s.json" % k))) for k in ("spd", "cholesky")}
    compare = {g: tp.read_table(os.path.join(out, "compare-%s.json" % g)) for g in ("demo", "wide")}
    extrapolated = {k: rp.read_summary(os.path.join(out, "regress-%s-wide.json" % k))["extrapolated_steps"]
                    for k in ("spd", "cholesky")}
    t0, t1 = demo["t"][0], demo["t"][-1]
    names = {"spd": ("geometry-aware", rp.GREEN, rp.BLUE), "cholesky": ("Cholesky-Euclidean", rp.ORANGE,
                                                                          rp.RED)}

    fig = plt.figure(figsize=(13, 6))
    grid = fig.add_gridspec(2, 2, width_ratios=[1.6, 1])
    ax = fig.add_subplot(grid[0, 0])
    ellipses_over_time(ax, demo, rp.GRAY, "demonstration", 5)
    for k, (label, _, color) in names.items():
        t, m = means[k]
        mp.draw_ellipse(ax, [t, 0.0], m, SCALE, color, alpha=0.35, label="GMM mean, %s" % label)
    mp.finish(ax, "(a) demonstrated data and the 1-state GMM means", xlabel="t [s]",
              ylabel=YLABEL)
    frame(ax, truth)

    ax = fig.add_subplot(grid[1, 0])
    ax.axvspan(t0, t1, color="0.92", label="demonstrated range")
    for k, (label, color, _) in names.items():
        ellipses_over_time(ax, gmr[k], color, "GMR, %s" % label, 10, alpha=0.8)
    mp.finish(ax, "(c) GMR profiles, extrapolated outside [%.3g, %.3g] s" % (t0, t1), xlabel="t [s]",
              ylabel=YLABEL)
    frame(ax, truth)

    ax = fig.add_subplot(grid[:, 1], projection="3d")
    series = [("true geodesic (extended)", truth["M"], "k"), ("demonstration", demo["M"], rp.GRAY)]
    series += [("GMR, %s" % label, gmr[k]["M"], color) for k, (label, color, _) in names.items()]
    mp.plot_spd_cone(ax, series)
    for k, (label, _, color) in names.items():
        p = tp.mandel_point(means[k][1])
        ax.scatter([p[0]], [p[1]], [p[2]], color=color, s=40, label="GMM mean, %s" % label)
    ax.legend(fontsize=7)
    ax.set_title("(b) GMR profiles in the cone $\\mathcal{S}_{++}^2$")
    fig.suptitle("Fig. LearningComp: geometry-aware vs Cholesky-Euclidean GMM/GMR (K = 1), extrapolation")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "learning_comp.png"), dpi=130)

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.axvspan(t0, t1, color="0.92", label="demonstrated range")
    for k, (label, color, _) in names.items():
        d = [distance(a, b) for a, b in zip(gmr[k]["M"], truth["M"])]
        ax.semilogy(gmr[k]["t"], np.maximum(d, 1e-12), color=color, lw=2, label="GMR, %s" % label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("$d(\\hat M_t, M^{geodesic}_t)$ (affine-invariant)")
    ax.set_title("Fig. LearningComp: distance of the GMR profiles to the true geodesic")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "learning_comp_distance.png"), dpi=130)

    rows = []
    for g, which, t in (("wide", "initial_distance", truth["t"][0]), ("demo", "initial_distance", t0),
                        ("demo", "final_distance", t1), ("wide", "final_distance", truth["t"][-1])):
        where = "demonstrated" if t0 <= t <= t1 else "extrapolated"
        rows.append(["d to the true geodesic at t = %.3g s (%s)" % (t, where), None,
                     tp.number(compare[g]["geometry-aware"][which]), tp.number(compare[g]["cholesky"][which])])
    rows.append(["d(GMM mean, true geodesic at the mean time)", None,
                 tp.number(distance(means["spd"][1], rp.geodesic_at(truth, means["spd"][0]))),
                 tp.number(distance(means["cholesky"][1], rp.geodesic_at(truth, means["cholesky"][0])))])
    rows.append(["d between the two GMM means", None, tp.number(distance(means["spd"][1], means["cholesky"][1])),
                 None])
    rows.append(["extrapolated GMR steps (manip-regress)", None, extrapolated["spd"], extrapolated["cholesky"]])
    spd_far, chol_far = rows[3][2], rows[3][3]
    notes = ("As the paper: both GMM means nearly coincide (distance %.3g between them), and the two GMR "
             "profiles agree near the mean time but separate away from it. The geometry-aware GMR stays on "
             "the demonstrated geodesic, also when extrapolating (d = %.3g at t = %.3g s), because the "
             "conditional mean of a 1-state SPD GMM is Exp_mu(Sigma_MT Sigma_TT^-1 (t - mu_t)), a geodesic "
             "through the mean; the Cholesky-Euclidean profile L(t) L(t)^T is not a geodesic and ends %.3g "
             "from it. The paper reports these only as a figure (no published numbers). The demonstration is "
             "ours (the paper does not print it): 51 ellipsoids on the geodesic from diag(4, 0.5) to the "
             "ellipsoid diag(2, 1) rotated by 60 degrees, without noise. The paper's purple curve (the "
             "geodesic through the Euclidean GMM mean) is not drawn." % (rows[5][2], spd_far, truth["t"][-1],
                                                                         chol_far))
    if not (spd_far is not None and chol_far is not None and spd_far < chol_far):
        notes = "UNEXPECTED: the geometry-aware profile is not closer to the geodesic when extrapolating. " + notes
    setup = ("One demonstration of %d 2x2 SPD matrices at t in [%.3g, %.3g] s on an affine-invariant geodesic "
             "(data/paper/learning_comp/make_demo.py). manip-fit -K 1 on (t, M) (time x SPD(2) manifold), and "
             "manip-fit -K 1 --baseline cholesky (Euclidean GMM on t and the entries of the Cholesky factor "
             "L); manip-regress over the demonstrated range and over [%.3g, %.3g] s (%d samples); "
             "manip-compare against the geodesic sampled on the same grids."
             % (len(demo["t"]), t0, t1, truth["t"][0], truth["t"][-1], len(truth["t"])))
    tp.write_results(out, "learning_comp", "Geometry-aware vs Cholesky-Euclidean learning with extrapolation",
                     ["Fig:LearningComp", "Eq:SPD_GMM", "Eq:SPD_GMRmean", "Eq:SPD_GMRpt"], setup,
                     [{"caption": "Distance of the GMR profile to the demonstrated geodesic (Fig:LearningComp)",
                       "columns": ["quantity", "paper", "ours: geometry-aware", "ours: Cholesky-Euclidean"],
                       "rows": rows}],
                     ["learning_comp.png", "learning_comp_distance.png"], notes)


if __name__ == "__main__":
    main(sys.argv[1])
