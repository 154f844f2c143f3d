#!/usr/bin/python3
"""Fig:CostComp and Tab:CompCost from the files of scripts/paper/cost_comp.sh:
  plot_cost_comp.py OUT_DIR
reads OUT_DIR/s{1,2}-CONTROLLER.h5 (manip-track) and compare-s{1,2}.json (manip-compare), writes
OUT_DIR/cost_comp.png, results.json and table.md.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import track_plots as tp  # noqa: E402
from track_plots import mp  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

CONTROLLERS = ["euclidean", "cholesky", "cholesky-jacobian", "geometric", "stein"]
PAPER_FINAL = {"s1": {"euclidean": 0.433, "cholesky": 0.808, "cholesky-jacobian": 1.418, "geometric": 0.416,
                      "stein": 0.436},
               "s2": {"euclidean": 1.763, "cholesky": 2.271, "cholesky-jacobian": 1.856, "geometric": 1.101,
                      "stein": 1.110}}
LABELS = {c: tp.CONTROLLERS[c][0].replace("FirstTask", "SecTask") for c in CONTROLLERS}
PAPER_MS_PER_STEP = {"geometric": 3.5, "stein": 4.2}  # non-optimised MATLAB, 2.7 GHz laptop (paper)


def main(out):
    runs = {s: {c: mp.read_runs(os.path.join(out, "%s-%s.h5" % (s, c)))[0] for c in CONTROLLERS}
            for s in ("s1", "s2")}
    tables = {s: tp.read_table(os.path.join(out, "compare-%s.json" % s)) for s in ("s1", "s2")}

    fig, axes = plt.subplots(2, 2, figsize=(13, 10))
    for row, (s, title) in enumerate((("s1", "(a) scenario 1"), ("s2", "(b) scenario 2"))):
        ax = axes[row, 0]
        for c in CONTROLLERS:
            r = runs[s][c]
            ax.plot(r["t"], r["diagnostics"]["distance"], color=tp.CONTROLLERS[c][1], lw=1.8, label=LABELS[c])
        ax.set_xlabel("t [s]")
        ax.set_ylabel("$d(\\hat{M}, M_t)$ (affine-invariant)")
        ax.set_title(title + ": distance to the desired ellipsoid")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)

        ax = axes[row, 1]
        first = runs[s]["geometric"]
        links = tp.links_of(first)
        mp.draw_posture(ax, links, first["q"][0], "0.8", label="initial posture")
        for c in CONTROLLERS:
            r, color = runs[s][c], tp.CONTROLLERS[c][1]
            x = mp.draw_posture(ax, links, r["q"][-1], color, alpha=0.7)
            mp.draw_ellipse(ax, x, r["M"][-1], tp.SCALE, color, alpha=0.25, label="final, " + c)
        mp.draw_ellipse(ax, first["x"][0], tp.target_of(first), tp.SCALE, tp.DESIRED, fill=False, lw=2,
                        label="desired $\\hat{M}$")
        mp.finish(ax, title + ": initial and final postures, final ellipsoids")
    fig.suptitle("Fig. CostComp: manipulability-based redundancy resolution, tip held")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "cost_comp.png"), dpi=120)

    rows = []
    for s, label in (("s1", "Scenario 1"), ("s2", "Scenario 2")):
        for c in CONTROLLERS:
            row = tables[s][c]
            rows.append(["%s, %s" % (label, c), PAPER_FINAL[s][c], tp.number(row["final_distance"]),
                         tp.number(row["initial_distance"]), tp.number(row["max_position_error"]),
                         tp.number(row["max_step_change"])])
    timing = []
    for c in ("geometric", "stein"):
        per_step = [tables[s][c]["time_per_step"] for s in ("s1", "s2")]
        ours = None if None in per_step else tp.number(1e3 * sum(per_step) / len(per_step))
        timing.append(["%s, time per control step [ms]" % c, PAPER_MS_PER_STEP[c], ours])
    setup = ("4-DoF planar arm, links of 4 m, velocity manipulability of the tip (2x2). Main task: hold "
             "the initial tip position with K_x = 8 I 1/s; the manipulability acts in the position "
             "nullspace with K_M = I 1/s (tracking controllers) or alpha = 1 (Stein gradient); undamped "
             "pseudo-inverses; dt = 0.01 s, %d steps. Scenario 1: q0 = (-pi/2, pi/6, pi/2, 1.4) rad, "
             "desired M = [20 -40; -40 150]. Scenario 2: q0 = (pi/16, -pi/4, -pi/2, -pi/2) rad, desired: "
             "the ellipsoid of q = (pi/2, -pi/6, -pi/2, -pi/2) rad (the two tasks of the authors' public "
             "ManipulabilityTrackingSecondaryTask.m, K_x = 8 from it; the paper does not print its "
             "scenarios)." % tables["s1"]["geometric"]["steps"])
    result_tables = [
        {"caption": "Tab:CompCost: final d(M_hat, M_t) of the redundancy-resolution formulations",
         "columns": ["quantity", "paper", "ours", "ours: initial d", "ours: largest tip drift [m]",
                     "ours: largest single-step change of q [rad]"], "rows": rows},
        {"caption": "Time per control step (paper: non-optimised MATLAB on a 2.7 GHz laptop; ours: "
                    "manip-track's diagnostics/step_time, wall clock of the state update and the controller, "
                    "mean over both scenarios, on a shared 2-core VM)",
         "columns": ["quantity", "paper", "ours"], "rows": timing}]
    tp.write_results(out, "cost_comp", "Manipulability-based redundancy resolution: geometry-aware against "
                     "Euclidean and Stein-gradient formulations",
                     ["Fig:CostComp", "Tab:CompCost", "Eq:ManipTrackSecTask", "Eq:EuclFormulationNullspace",
                      "Eq:CholEuclFormulationNullspace", "Eq:CholJacobianEuclFormulationNullspace",
                      "Eq:GradientFormulation", "Eq:SteinDiv"],
                     setup, result_tables, ["cost_comp.png"], notes(rows, timing))


def notes(rows, timing):
    final = {r[0]: r[2] for r in rows}
    order = {s: sorted(CONTROLLERS, key=lambda c: final["%s, %s" % (s, c)]) for s in ("Scenario 1", "Scenario 2")}
    timed = all(r[2] is not None for r in timing)
    with open("/proc/loadavg") as f:
        load = f.read().split()[0]
    return (tp.agreement(rows) + " Ranking by final d (best first): scenario 1 %s; scenario 2 %s. The paper "
            "does not print its scenarios; the public MATLAB examples' redundancy-resolution tasks are "
            "used, with K_x = 8 from them, so the final distances need not match its table (with K_M = 5 I "
            "and 48 steps scenario 1 is the redundancy case of Tab:TrackingDistances, which we reproduce "
            "exactly, see first_task). Time per step: %s (load average %s while this ran: 2 shared cores)."
            % (", ".join(order["Scenario 1"]), ", ".join(order["Scenario 2"]),
               "from manip-track's diagnostics/step_time (wall clock, so inflated by the load)" if timed else
               "not measured here: this manip-track records no diagnostics/step_time; see the benchmarks "
               "(tests/bench/bench_control)", load))


if __name__ == "__main__":
    main(sys.argv[1])
