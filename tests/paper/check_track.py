#!/usr/bin/python3
"""check_track.py RESULTS.json: the paper's qualitative claims for the tracking experiments of
scripts/paper/ (first_task, tracking_comp, cost_comp, task_with_precision), checked on our run's
results.json; exits 1 naming each failed claim. Each claim could be false if a controller were wrong."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from check_rest import main, ours, values  # noqa: E402

JUMP_RAD = 0.3  # scripts/paper/track_plots.py: a step moving a joint by more than this is a sudden change


def first_task(r):
    yield "main task: M_t reaches M_hat (Tab:TrackingDistances)", (
        ours(r, "Main task, final d") < 0.25 * ours(r, "Main task, initial d"))
    yield "redundancy resolution: M_t approaches M_hat", (
        ours(r, "Redundancy resolution, final d") < 0.6 * ours(r, "Redundancy resolution, initial d"))
    yield "redundancy resolution: the tip stays put", ours(r, "Redundancy resolution, largest tip drift [m]") < 0.05


def tracking_comp(r):
    step = "largest single-step change of q [rad]"
    yield "scenario 2: the Euclidean controller changes the posture suddenly", (
        ours(r, "Scenario 2, euclidean: " + step) > JUMP_RAD)
    for s in ("Scenario 1", "Scenario 2"):
        yield "%s: the geometry-aware controller moves smoothly" % s, ours(r, s + ", geometric: " + step) < JUMP_RAD
        yield "%s: geometry-aware ends closer than Euclidean and Cholesky" % s, all(
            ours(r, s + ", geometric: final d") < ours(r, "%s, %s: final d" % (s, c)) for c in ("euclidean", "cholesky"))
    at_jump = []
    for k in ("1", "0.5", "0.1", "0.05"):
        final, change, kt = values(r, "K_M = %s I, euclidean: final d" % k)[:3]
        yield "K_M = %s I: the Euclidean controller still changes the posture suddenly" % k, change > JUMP_RAD
        geometric = values(r, "K_M = %s I, geometric: final d" % k)
        yield "K_M = %s I: the geometry-aware controller moves smoothly" % k, geometric[1] < JUMP_RAD
        at_jump.append(kt)
    yield "the Euclidean jumps happen at the same place along the path (k t)", (
        None not in at_jump and max(at_jump) < 2 * min(at_jump))


def cost_comp(r):
    rows = [row for t in r["tables"][:1] for row in t["rows"]]
    yield "the position task holds the tip under every nullspace controller", all(row[4] < 0.01 for row in rows)
    for s in ("Scenario 1", "Scenario 2"):
        for c in ("geometric", "stein"):
            final, initial = values(r, "%s, %s" % (s, c))[:2]
            yield "%s, %s: the ellipsoid moves towards M_hat" % (s, c), final < 0.8 * initial


def task_with_precision(r):
    rows = r["tables"][0]["rows"]
    yield "every precision gain matches the desired ellipsoid", all(row[2] < 0.2 * row[3] for row in rows)
    shifts = [row[5] for row in rows]
    yield "the precision gains change the end-effector motion", max(shifts) - min(shifts) > 0.2


CHECKS = {f.__name__: f for f in (first_task, tracking_comp, cost_comp, task_with_precision)}

if __name__ == "__main__":
    main(CHECKS)
