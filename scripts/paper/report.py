#!/usr/bin/python3
"""The report of scripts/reproduce-paper.sh, from the experiments' results.json files (schema in
scripts/paper/README.md):

  report.py transfer OUT_ROOT/transfer   results.json of scripts/transfer.sh, from its table.json and runs
  report.py report OUT_ROOT              OUT_ROOT/report.md: every OUT_ROOT/<name>/results.json, with the
                                         status and duration of each script from OUT_ROOT/timings.tsv

Reads only our files; numbers come from the experiments' outputs, never typed here.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rest_plots as rp  # noqa: E402
from rest_plots import mp, tp  # noqa: E402
import numpy as np  # noqa: E402

# The paper's order; experiments not listed here follow alphabetically.
ORDER = ["transfer", "first_task", "tracking_comp", "cost_comp", "task_with_precision",
          "weighted_manipulability", "nullspace_manip", "learning_comp", "comparison_volume", "bimanual_transfer",
          "allegro_hand", "nao_com"]
KEYS = ["experiment", "title", "paper_refs", "setup", "tables", "figures", "notes"]
TRANSFER_RUNS = [("position", "student-position.h5", "position task only (no manipulability term)"),
                 ("scalar", "student-scalar.h5", "manipulability in the nullspace, scalar K_M"),
                 ("precision", "student-precision.h5", "manipulability in the nullspace, precision K_M")]


def transfer(out):
    """results.json of the C-shape transfer (scripts/transfer.sh), from table.json (manip-compare) and
    the students' runs (diagnostics/distance and joint_speed)."""
    table = {row["run"]: row for row in rp.read_json(os.path.join(out, "table.json"))}
    runs = {k: mp.read_runs(os.path.join(out, name)) for k, name, _ in TRANSFER_RUNS}
    rows, speed = [], {}
    for k, _, label in TRANSFER_RUNS:
        distance = np.concatenate([r["diagnostics"]["distance"] for r in runs[k]])
        speed[k] = float(np.concatenate([r["diagnostics"]["joint_speed"] for r in runs[k]]).mean())
        rows.append([label + ": final d to M_hat", None, tp.number(table[k]["final_distance"])])
        rows.append([label + ": mean d to M_hat over time", None, tp.number(float(distance.mean()))])
        rows.append([label + ": max position error [m]", None, tp.number(table[k]["max_position_error"])])
        rows.append([label + ": mean joint speed [rad/s]", None, tp.number(speed[k])])
    closer = all(table[k]["final_distance"] < table["position"]["final_distance"] for k in ("scalar", "precision"))
    lower_effort = speed["precision"] < speed["scalar"]
    notes = ("The paper reports the transfer as figures only (Fig:ManipTransferTracking, no numbers). Its "
             "claims: the student reproduces the C path while matching the demonstrated ellipsoids with a scalar "
             "and with a precision gain, and the precision gain, high only where the demonstrations vary "
             "little, lowers the control effort in between. Ours: with the manipulability term both students "
             "end %s the reference ellipsoids than the position-only student; the precision-gain student's "
             "mean joint speed is %s the scalar-gain one's. Figures in figures/ (scripts/plot-transfer.py)."
             % ("closer to" if closer else "NOT closer to", "below" if lower_effort else "NOT below"))
    setup = ("3-DoF planar teacher (links 5 m) follows the first 4 handwritten demonstrations of C "
             "(data/letters, resampled to 100 points, t = 0.01..1 s) by inverse kinematics from "
             "q0 = (pi/4, 0, -pi/9); manip-import computes x and M; manip-fit K = 5 (Euclidean GMM on (t, x), "
             "SPD GMM on (t, M)); manip-regress x_hat, M_hat with covariances; a 5-DoF planar student (links "
             "5 m), started on the path, tracks x_hat (K_x = 100/s) with M_hat in the position nullspace "
             "(Eq:ManipTrackSecTask), K_M = 10/s or the diagonal of the GMR precision scaled to 10/s where it "
             "is highest (Eq:FullGainMat), and without the manipulability term (scripts/transfer.sh).")
    figures = sorted(os.path.join("figures", f) for f in os.listdir(os.path.join(out, "figures"))
                     if f.endswith(".png"))
    tp.write_results(out, "transfer", "Manipulability transfer on the C-shape task",
                     ["Fig:ManipTransferGMM", "Fig:ManipTransferGMR", "Fig:ManipTransferTracking",
                      "Eq:ManipTrackSecTask", "Eq:FullGainMat"], setup,
                     [{"caption": "Student reproductions against the GMR reference (Fig:ManipTransferTracking)",
                       "columns": ["quantity", "paper", "ours"], "rows": rows}], figures, notes)


def read_timings(root):
    timings = {}
    path = os.path.join(root, "timings.tsv")
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                name, status, seconds = line.rstrip("\n").split("\t")
                timings[name] = (status, float(seconds))
    return timings


def check(results, path):
    missing = [k for k in KEYS if k not in results]
    if missing:
        raise SystemExit("report.py: %s: missing field(s) %s" % (path, ", ".join(missing)))
    for i, table in enumerate(results["tables"]):
        for j, row in enumerate(table["rows"]):
            if len(row) != len(table["columns"]):
                raise SystemExit("report.py: %s: tables[%d].rows[%d]: expected %d cells, got %d"
                                 % (path, i, j, len(table["columns"]), len(row)))


def report(root):
    timings = read_timings(root)
    names = sorted(set(timings) | {d for d in os.listdir(root)
                                   if os.path.exists(os.path.join(root, d, "results.json"))},
                   key=lambda n: (ORDER.index(n) if n in ORDER else len(ORDER), n))
    lines = ["# Reproducing Jaquier et al., Geometry-aware Manipulability Learning, Tracking and Transfer", "",
             "Written by scripts/reproduce-paper.sh (scripts/paper/report.py). Every number in the \"ours\" "
             "columns was read from the tools' outputs of this run; \"paper\" is the published value (n/a "
             "where the paper gives a figure only).", "",
             "| experiment | script | status | time [s] |", "|---|---|---|---|"]
    sections = []
    for name in names:
        status, seconds = timings.get(name, ("not run by this report", float("nan")))
        path = os.path.join(root, name, "results.json")
        script = "scripts/transfer.sh" if name == "transfer" else "scripts/paper/%s.sh" % name
        if not os.path.exists(path):
            lines.append("| %s | %s | %s, no results.json | %.1f |" % (name, script, status, seconds))
            continue
        results = rp.read_json(path)
        check(results, path)
        lines.append("| [%s](#%s) | %s | %s | %.1f |" % (results["title"], name, script, status, seconds))
        part = ["", '<a id="%s"></a>' % name, "## %s" % results["title"], "",
                "Paper: %s. Script: `%s`, output `%s/`." % (", ".join(results["paper_refs"]), script, name), "",
                "**Setup.** " + results["setup"], ""]
        for table in results["tables"]:
            part += [tp.markdown(table), ""]
        part += ["![%s](%s/%s)" % (f, name, f) for f in results["figures"]]
        part += ["", "**Notes.** " + results["notes"]]
        sections += part
    tmp = os.path.join(root, ".report.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(lines + sections) + "\n")
    os.replace(tmp, os.path.join(root, "report.md"))


if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[1] not in ("transfer", "report"):
        raise SystemExit(__doc__)
    (transfer if sys.argv[1] == "transfer" else report)(sys.argv[2])
