#!/usr/bin/env bash
# check_transfer.sh TOOLS_DIR OUT_DIR: runs the transfer pipeline (scripts/transfer.sh: letter C, the
# authors' settings) on the built tools and checks its claims: the scalar-gain student ends closer to the
# desired ellipsoids than the student without the manipulability term; the precision-gain student is at
# least as close as the scalar one over the first 10 samples (where the GMR variance is lowest) with a
# lower integral of joint speed over t = 0.2..0.8 s; paths followed (final error < 0.1 m); and both
# students smooth (joint speed below 20 rad/s, no step above 0.15 rad) at K_M = 1, 3 and 10, the scalar one
# closer than without the manipulability term at each. Then that the figures were written.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
MANIP_BIN=$1 bash "$here/../../scripts/transfer.sh" "$2" >/dev/null
for gain in 1 3; do
  MANIP_BIN=$1 GAIN_M=$gain bash "$here/../../scripts/transfer.sh" "$2/gain-$gain" >/dev/null
done
/usr/bin/python3 - "$2" <<'PY'
import json, os, sys
import h5py
import numpy as np
out = sys.argv[1]
rows = {r["run"]: r for r in json.load(open(os.path.join(out, "table.json")))}
position, scalar, precision = rows["position"], rows["scalar"], rows["precision"]
problems = []
if not scalar["final_distance"] < position["final_distance"]:
    problems.append("scalar gain: final distance %.3f not below %.3f (position only)"
                    % (scalar["final_distance"], position["final_distance"]))
for name, r in rows.items():
    if not r["final_position_error"] < 0.1:
        problems.append("%s: final position error %.3g m" % (name, r["final_position_error"]))


def diag(folder, name):
    g = h5py.File(os.path.join(folder, "student-%s.h5" % name), "r")["runs/0000"]
    return {k: g["diagnostics"][k][:] for k in ("distance", "joint_speed", "step_change")}, g["t"][:]


(s, t), (p, _) = diag(out, "scalar"), diag(out, "precision")
between = (t >= 0.2) & (t <= 0.8)
ds, dp = s["distance"][:10].mean(), p["distance"][:10].mean()
es, ep = np.trapz(s["joint_speed"][between], t[between]), np.trapz(p["joint_speed"][between], t[between])
if not dp <= ds:
    problems.append("precision gain: mean distance %.3f over the first 10 samples above the scalar's %.3f" % (dp, ds))
if not ep < es:
    problems.append("precision gain: joint-speed integral %.3f over 0.2..0.8 s not below the scalar's %.3f" % (ep, es))
for folder, gain in ((out, 10), (os.path.join(out, "gain-3"), 3), (os.path.join(out, "gain-1"), 1)):
    for name in ("scalar", "precision"):
        d = diag(folder, name)[0]
        if not d["joint_speed"].max() < 20:
            problems.append("K_M = %d, %s: joint speed reached %.1f rad/s" % (gain, name, d["joint_speed"].max()))
        if not d["step_change"].max() <= 0.15:
            problems.append("K_M = %d, %s: a step of %.2f rad" % (gain, name, d["step_change"].max()))
    table = {r["run"]: r for r in json.load(open(os.path.join(folder, "table.json")))}
    if not table["scalar"]["final_distance"] < table["position"]["final_distance"]:
        problems.append("K_M = %d: scalar gain's final distance %.3f not below %.3f (position only)"
                        % (gain, table["scalar"]["final_distance"], table["position"]["final_distance"]))
figures = ["demonstrations_gmm.png", "reference.png", "reference_over_time.png", "reproductions.png",
           "distance.png", "joint_speed.png", "position_error.png", "spd_cone.png"]
problems += ["missing figure " + f for f in figures if not os.path.getsize(os.path.join(out, "figures", f)) > 0]
if problems:
    sys.exit("transfer pipeline: " + "; ".join(problems))
print("transfer pipeline: final distance scalar %.3f, precision %.3f, position only %.3f; first 10 samples "
      "%.3f / %.3f; joint-speed integral 0.2..0.8 s %.2f / %.2f (scalar / precision)"
      % (scalar["final_distance"], precision["final_distance"], position["final_distance"], ds, dp, es, ep))
PY
