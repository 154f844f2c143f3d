"""Helpers shared by the tracking experiments of scripts/paper/ (first_task, tracking_comp, cost_comp,
task_with_precision), on top of scripts/plotting/manip_plots.py: the paper's colours, posture sequences,
the results.json of an experiment and its Markdown table.

Reads only the toolkit's files (trajectory HDF5, manip-compare JSON tables).
"""
import json
import math
import os
import shlex
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "plotting"))
import manip_plots as mp  # noqa: E402,F401  (re-exported for the plot scripts)
import numpy as np  # noqa: E402

# Colours the paper's captions name: Fig:FirstTask (initial yellow, final dark purple, desired green) and
# Fig:TrackingComp / Fig:CostComp (Euclidean blue, Cholesky yellow, Cholesky-Jacobian lila,
# geometry-aware red, gradient-based purple).
INITIAL = "#feaf78"
FINAL = "#2d1160"
DESIRED = "#33cc33"
CONTROLLERS = {
    "euclidean": ("Euclidean (Eq:EuclFormulation)", "#1f5fd6"),
    "cholesky": ("Cholesky (Eq:CholEuclFormulation)", "#e6b800"),
    "cholesky-jacobian": ("Cholesky-Jacobian (Eq:CholJacobianEuclFormulation)", "#b07cd8"),
    "geometric": ("geometry-aware (Eq:ManipTrackFirstTask)", "#d62728"),
    "stein": ("gradient-based, Stein (Eq:GradientFormulation)", "#6a1b9a"),
}
SCALE = 0.1  # ellipses drawn as p + 0.1 M^(1/2) u, |u| = 1 (as the paper's figures, 1e-2 M as a covariance)


def links_of(run):
    """Link lengths of the planar robot a run was made with (its 'robot' attribute)."""
    links = mp.planar_links(run["attrs"].get("robot", "").split(":", 1)[-1])
    if links is None:
        raise SystemExit("%s: not a planar robot description" % run["attrs"].get("robot"))
    return links


def draw_posture_sequence(ax, run, every=2, label="posture (light gray: t = 0, black: end)"):
    """Postures of a run from light gray (first) to black (last), as the paper's Fig:FirstTask."""
    links = links_of(run)
    n = len(run["t"])
    for k, i in enumerate(range(0, n, every)):
        gray = 0.85 * (1.0 - i / max(1, n - 1))
        mp.draw_posture(ax, links, run["q"][i], str(gray), label=label if k == 0 else None)
    return links


def read_table(path):
    """manip-compare --format json -> {run label: row}."""
    with open(path) as f:
        return {row["run"]: row for row in json.load(f)}


def jump(run):
    """The largest single-step change of q of a run, the paper's "sudden change" when above JUMP_RAD:
    (step index, change in rad, distance before the step, after it)."""
    change = run["diagnostics"]["step_change"]
    i = int(np.argmax(change))
    d = run["diagnostics"]["distance"]
    return i, float(change[i]), float(d[i - 1]), float(d[i])


def number(v):
    """A measured value for results.json, to 4 significant digits (None stays None, non-finite -> None)."""
    if v is None:
        return None
    return float("%.4g" % v) if math.isfinite(v) else None


def markdown(table):
    """A results.json table as Markdown: its caption in bold, then the table (None as n/a)."""
    def cells(row):
        return "| " + " | ".join("n/a" if c is None else "%.4g" % c if isinstance(c, float) else str(c)
                                 for c in row) + " |"
    lines = ["**" + table["caption"] + "**", "", cells(table["columns"]),
             "|" + "---|" * len(table["columns"])]
    return "\n".join(lines + [cells(r) for r in table["rows"]])


def write_results(out, experiment, title, paper_refs, setup, tables, figures, notes):
    """OUT_DIR/results.json (the schema of scripts/paper/, read by the report) and OUT_DIR/table.md."""
    for f in figures:
        if not os.path.getsize(os.path.join(out, f)) > 0:
            raise SystemExit("%s: figure %s was not written" % (experiment, f))
    results = {"experiment": experiment, "title": title, "paper_refs": paper_refs, "setup": setup,
               "tables": tables, "figures": figures, "notes": notes}
    tmp = os.path.join(out, ".results.json.tmp")
    with open(tmp, "w") as f:
        json.dump(results, f, indent=2)
        f.write("\n")
    os.replace(tmp, os.path.join(out, "results.json"))
    with open(os.path.join(out, "table.md"), "w") as f:
        f.write("\n\n".join(markdown(t) for t in tables) + "\n")


def option(run, name):
    """The value of option --name in the command line a manip-track run records, else None."""
    args = shlex.split(run["attrs"].get("command", ""))
    for i, a in enumerate(args):
        if a == "--" + name:
            return args[i + 1]
        if a.startswith("--" + name + "="):
            return a.split("=", 1)[1]
    return None


def planar_jacobian(links, q):
    """Rows x, y of the tip Jacobian of a planar arm (m/rad), computed independently of the toolkit."""
    a = np.cumsum(q)
    lx, ly = np.array(links) * np.cos(a), np.array(links) * np.sin(a)
    return np.stack([-np.cumsum(ly[::-1])[::-1], np.cumsum(lx[::-1])[::-1]])


def target_of(run):
    """The fixed desired ellipsoid of a manip-track run, from its recorded --target-M or --target-q."""
    m = option(run, "target-M")
    if m is not None:
        return np.array([[float(v) for v in row.split(",")] for row in m.split(";")])
    q = option(run, "target-q")
    if q is None:
        raise SystemExit("run without --target-M or --target-q: %s" % run["attrs"].get("command"))
    j = planar_jacobian(links_of(run), [float(v) for v in q.split(",")])
    return j @ j.T  # velocity manipulability (Eq:VelocityMapping)


JUMP_RAD = 0.3  # a "sudden change" (Fig:TrackingComp): one control step moving a joint by more than this
JUMPY = ("euclidean", "cholesky")  # the controllers whose jumps the paper's figures highlight


def first_jump(run):
    """Index of the first step moving a joint by more than JUMP_RAD, else None."""
    above = np.flatnonzero(run["diagnostics"]["step_change"] > JUMP_RAD)
    return int(above[0]) if above.size else None


def is_jump(run):
    return jump(run)[1] > JUMP_RAD


def mandel_point(m):
    """(m11, m22, sqrt2 m12): a 2x2 SPD matrix as a point of the SPD cone of mp.plot_spd_cone."""
    return [m[0, 0], m[1, 1], math.sqrt(2) * m[0, 1]]


def agreement(rows, rel=0.05):
    """Sentence comparing the 'paper' and 'ours' columns of table rows: which agree within rel."""
    same, other = [], []
    for row in rows:
        if row[1] is None or row[2] is None:
            continue
        close = abs(row[2] - row[1]) <= rel * abs(row[1])
        (same if close else other).append("%s (paper %.4g, ours %.4g)" % (row[0], row[1], row[2]))
    text = "Within %g%% of the paper: %s." % (100 * rel, "; ".join(same) if same else "none")
    return text + (" Different: %s." % "; ".join(other) if other else "")
