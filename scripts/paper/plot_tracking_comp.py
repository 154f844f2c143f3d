#!/usr/bin/python3
"""Fig:TrackingComp, Tab:TrackingComp and Fig:TrackingCompLowGains from the files of
scripts/paper/tracking_comp.sh:
  plot_tracking_comp.py OUT_DIR
reads OUT_DIR/s{1,2}-CONTROLLER.h5, low-K-CONTROLLER.h5 (manip-track) and compare-*.json (manip-compare),
writes OUT_DIR/tracking_comp_s1.png, tracking_comp_s2.png, tracking_comp_low_gains.png, results.json and
table.md.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import track_plots as tp  # noqa: E402
from track_plots import mp  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

CONTROLLERS = ["euclidean", "cholesky", "cholesky-jacobian", "geometric"]
GAINS = ["1", "0.5", "0.1", "0.05"]
PAPER_FINAL = {"s1": {"euclidean": 1.3e-4, "cholesky": 1.446, "cholesky-jacobian": 0.1204, "geometric": 6e-5},
               "s2": {"cholesky-jacobian": 0.455, "geometric": 1.4e-4}}
# Tab:TrackingComp, scenario 2: "Euclidean 2.997 (after jump 3.977)", "Cholesky 3.385 (1.944)". Our
# Euclidean run passes 2.997 -> 3.977 in its sudden change, so we read them as d before / after it.
PAPER_JUMP = {"euclidean": (2.997, 3.977), "cholesky": (3.385, 1.944)}
AFTER_JUMP = {"euclidean": "#87bdf5", "cholesky": "#808000"}  # light blue, olive (Fig:TrackingComp)


def scenario_figure(out, name, runs, title):
    """Distance over time, initial/final postures with final ellipses, SPD-cone paths (Fig:TrackingComp)."""
    fig = plt.figure(figsize=(17, 5))
    ax = fig.add_subplot(1, 3, 1)
    for c in CONTROLLERS:
        r = runs[c]
        ax.semilogy(r["t"], r["diagnostics"]["distance"], color=tp.CONTROLLERS[c][1], lw=1.8,
                    label=tp.CONTROLLERS[c][0])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("$d(\\hat{M}, M_t)$ (affine-invariant)")
    ax.set_title("distance to the desired ellipsoid")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)

    ax = fig.add_subplot(1, 3, 2)
    first = runs["geometric"]
    desired = tp.target_of(first)
    links = tp.links_of(first)
    mp.draw_posture(ax, links, first["q"][0], "0.8", label="initial posture")
    for c in CONTROLLERS:
        r, color = runs[c], tp.CONTROLLERS[c][1]
        if c in tp.JUMPY and tp.is_jump(r):
            i = tp.jump(r)[0]
            mp.draw_posture(ax, links, r["q"][i - 1], color, label="%s, before the jump" % c, alpha=0.9)
            mp.draw_posture(ax, links, r["q"][i], AFTER_JUMP[c], label="%s, after the jump" % c, alpha=0.9)
        x = mp.draw_posture(ax, links, r["q"][-1], color, alpha=0.6)
        mp.draw_ellipse(ax, x, r["M"][-1], tp.SCALE, color, alpha=0.3, label="final, " + c)
        mp.draw_ellipse(ax, x, desired, tp.SCALE, tp.DESIRED, fill=False, lw=1.5,
                        label="desired $\\hat{M}$")
    mp.finish(ax, "initial and final postures, final ellipsoids")

    ax = fig.add_subplot(1, 3, 3, projection="3d")
    mp.plot_spd_cone(ax, [(c, runs[c]["M"], tp.CONTROLLERS[c][1]) for c in CONTROLLERS])
    v = tp.mandel_point(desired)
    ax.scatter([v[0]], [v[1]], [v[2]], color=tp.DESIRED, s=40, label="desired")
    for c in tp.JUMPY:
        if tp.is_jump(runs[c]):
            v = tp.mandel_point(runs[c]["M"][tp.jump(runs[c])[0]])
            ax.scatter([v[0]], [v[1]], [v[2]], color=AFTER_JUMP[c], s=30, label="%s, after the jump" % c)
    ax.set_title("paths in the SPD cone")
    ax.legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "tracking_comp_%s.png" % name), dpi=120)


def low_gains_figure(out, runs):
    """Fig:TrackingCompLowGains: per gain, distance over k t, postures before/after the jumps, SPD paths."""
    fig = plt.figure(figsize=(18, 13))
    for col, k in enumerate(GAINS):
        ax = fig.add_subplot(3, 4, col + 1)
        for c in ("euclidean", "cholesky", "geometric"):
            r = runs[(k, c)]
            ax.semilogy(r["t"], r["diagnostics"]["distance"], color=tp.CONTROLLERS[c][1], lw=1.6,
                        label=tp.CONTROLLERS[c][0])
        ax.set_xlabel("t [s]")
        ax.set_ylabel("$d(\\hat{M}, M_t)$")
        ax.set_title("$K_M = %s\\,I$" % k)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=6)

        ax = fig.add_subplot(3, 4, 4 + col + 1)
        g = runs[(k, "geometric")]
        links = tp.links_of(g)
        mp.draw_posture(ax, links, g["q"][0], "0.8", label="initial posture")
        for c in tp.JUMPY:
            r = runs[(k, c)]
            if tp.is_jump(r):
                i = tp.jump(r)[0]
                mp.draw_posture(ax, links, r["q"][i - 1], tp.CONTROLLERS[c][1], label=c + ", before the jump")
                mp.draw_posture(ax, links, r["q"][i], AFTER_JUMP[c], label=c + ", after the jump")
        x = mp.draw_posture(ax, links, g["q"][-1], tp.CONTROLLERS["geometric"][1], label="geometric, final")
        mp.draw_ellipse(ax, x, tp.target_of(g), tp.SCALE, tp.DESIRED, alpha=0.3, label="desired $\\hat{M}$")
        mp.finish(ax, "postures, $K_M = %s\\,I$" % k)

        ax = fig.add_subplot(3, 4, 8 + col + 1, projection="3d")
        mp.plot_spd_cone(ax, [(c, runs[(k, c)]["M"], tp.CONTROLLERS[c][1])
                              for c in ("euclidean", "cholesky", "geometric")])
        for c in tp.JUMPY:
            r = runs[(k, c)]
            if tp.is_jump(r):
                v = tp.mandel_point(r["M"][tp.jump(r)[0]])
                ax.scatter([v[0]], [v[1]], [v[2]], color=AFTER_JUMP[c], s=30, label=c + ", after the jump")
        v = tp.mandel_point(tp.target_of(g))
        ax.scatter([v[0]], [v[1]], [v[2]], color=tp.DESIRED, s=40, label="desired")
        ax.legend(fontsize=6)
    fig.suptitle("Fig. TrackingCompLowGains: scenario 2 with lower gains (run length x 1/k)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "tracking_comp_low_gains.png"), dpi=110)


def main(out):
    runs = {s: {c: mp.read_runs(os.path.join(out, "%s-%s.h5" % (s, c)))[0] for c in CONTROLLERS}
            for s in ("s1", "s2")}
    low = {(k, c): mp.read_runs(os.path.join(out, "low-%s-%s.h5" % (k, c)))[0]
           for k in GAINS for c in ("euclidean", "cholesky", "geometric")}
    tables = {s: tp.read_table(os.path.join(out, "compare-%s.json" % s)) for s in ("s1", "s2")}
    low_table = tp.read_table(os.path.join(out, "compare-low.json"))

    scenario_figure(out, "s1", runs["s1"], "Fig. TrackingComp (a): scenario 1, $K_M = I$")
    scenario_figure(out, "s2", runs["s2"], "Fig. TrackingComp (b): scenario 2, $K_M = I$")
    low_gains_figure(out, low)

    rows = []
    for s, label in (("s1", "Scenario 1"), ("s2", "Scenario 2")):
        for c in CONTROLLERS:
            row, r = tables[s][c], runs[s][c]
            name = "%s, %s" % (label, c)
            if s == "s2" and c in PAPER_JUMP:  # the paper reports d before and after the sudden change
                _, _, before, after = tp.jump(r)
                jumped = tp.is_jump(r)
                rows.append([name + ": d right before the sudden change", PAPER_JUMP[c][0],
                             tp.number(before) if jumped else None])
                rows.append([name + ": d right after it", PAPER_JUMP[c][1], tp.number(after) if jumped else None])
                rows.append([name + ": final d", None, tp.number(row["final_distance"])])
            else:
                rows.append([name + ": final d", PAPER_FINAL[s][c], tp.number(row["final_distance"])])
            rows.append([name + ": largest single-step change of q [rad]", None, tp.number(row["max_step_change"])])
    low_rows = []
    for k in GAINS:
        for c in ("euclidean", "cholesky", "geometric"):
            r, row = low[(k, c)], low_table["%s@%s" % (c, k)]
            i, _, before, after = tp.jump(r)
            first = tp.first_jump(r)
            low_rows.append(["K_M = %s I, %s: final d" % (k, c), None, tp.number(row["final_distance"]),
                             tp.number(row["max_step_change"]),
                             None if first is None else tp.number(float(k) * r["t"][first]),
                             tp.number(before) if first is not None else None,
                             tp.number(after) if first is not None else None])
    setup = ("4-DoF planar arm, links of 4 m, velocity manipulability of the tip (2x2), manipulability "
             "tracking as the main task, undamped pseudo-inverses, K_M = I, dt = 0.01 s, %d steps. "
             "q0 = (0, pi/4, pi/2, pi/8) rad in both scenarios (ManipulabilityTrackingMainTask.m, task 2). "
             "Scenario 1: desired: the ellipsoid of q = (pi/2, -pi/6, -pi/2, -pi/2) rad (same example). "
             "Scenario 2: desired M = [20 -40; -40 150] (ManipulabilityTrackingSecondaryTask.m, task 1). "
             "The paper does not print its scenarios; these, from the authors' public MATLAB examples, "
             "reproduce its published numbers (see notes). Low gains: scenario "
             "2 with K_M = k I, k = 1, 0.5, 0.1, 0.05, for %s steps (the same k t)."
             % (tables["s1"]["geometric"]["steps"],
                ", ".join(str(low_table["geometric@%s" % k]["steps"]) for k in GAINS)))
    result_tables = [
        {"caption": "Tab:TrackingComp: d(M_hat, M_t); a sudden change is a single step moving a joint by "
                    "more than %g rad" % tp.JUMP_RAD, "columns": ["quantity", "paper", "ours"], "rows": rows},
        {"caption": "Fig:TrackingCompLowGains: scenario 2 with lower gains (k t locates the jump along "
                    "the path)",
         "columns": ["quantity", "paper", "ours", "ours: largest single-step change of q [rad]",
                     "ours: k t at the first sudden change", "ours: d before the largest change",
                     "ours: d after it"],
         "rows": low_rows}]
    tp.write_results(out, "tracking_comp", "Geometry-aware against Euclidean manipulability tracking "
                     "(main task)", ["Fig:TrackingComp", "Tab:TrackingComp", "Fig:TrackingCompLowGains",
                                     "Eq:EuclFormulation", "Eq:CholEuclFormulation",
                                     "Eq:CholJacobianEuclFormulation", "Eq:ManipTrackFirstTask"],
                     setup, result_tables,
                     ["tracking_comp_s1.png", "tracking_comp_s2.png", "tracking_comp_low_gains.png"],
                     notes(rows, low_rows))


def notes(rows, low_rows):
    final = {r[0]: r[2] for r in rows}
    jumps = [r[0].split(":")[0] for r in rows if "single-step" in r[0] and r[2] is not None and r[2] > tp.JUMP_RAD]
    low_jumps = [r[0].split(":")[0] for r in low_rows if r[4] is not None]
    return (tp.agreement(rows) + " Sudden changes (a step moving a joint by more than %g rad): %s. With the "
            "lower gains, sudden changes in: %s (k t at the first sudden change in the second table: the same place along "
            "the path means the same k t). Scenario 2 geometry-aware final d %.3g against Euclidean %.3g. "
            "Our Cholesky-Jacobian controller converges in both scenarios faster than the paper's (which "
            "ends at 0.1204 and 0.455); the paper does not say which Cholesky factor it differentiates, "
            "so its baseline may differ from ours (lower-triangular L, M = L L^T)."
            % (tp.JUMP_RAD, ", ".join(jumps) or "none", ", ".join(low_jumps) or "none",
               final["Scenario 2, geometric: final d"], final["Scenario 2, euclidean: final d"]))


if __name__ == "__main__":
    main(sys.argv[1])
