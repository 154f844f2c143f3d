#!/usr/bin/env bash
# check_transfer.sh TOOLS_DIR OUT_DIR: runs the transfer pipeline on the built tools and checks that the
# student with the manipulability term ends closer to the demonstrated ellipsoids than without it, that
# its path error stays small, and that the figures were written. The pipeline takes about 3 s, so it runs
# at full size: a coarser control period (0.02 s) already degrades the nullspace tracking.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
MANIP_BIN=$1 bash "$here/../../scripts/transfer.sh" "$2" >/dev/null
/usr/bin/python3 - "$2" <<'PY'
import json, os, sys
out = sys.argv[1]
rows = {r["run"]: r for r in json.load(open(os.path.join(out, "table.json")))}
position, scalar, precision = rows["position"], rows["scalar"], rows["precision"]
problems = []
for name, r in (("scalar", scalar), ("precision", precision)):
    if not r["final_distance"] < 0.8 * position["final_distance"]:
        problems.append("%s gain: final distance %.3f not below 0.8 x %.3f (position only)"
                        % (name, r["final_distance"], position["final_distance"]))
    if not r["final_position_error"] < 0.01:
        problems.append("%s gain: final position error %.3g m" % (name, r["final_position_error"]))
    if not r["max_position_error"] < 1.0:  # 4% of the 25 m reach, during the initial transient
        problems.append("%s gain: position error reached %.3g m" % (name, r["max_position_error"]))
figures = ["demonstrations_gmm.png", "reference.png", "reference_over_time.png", "reproductions.png",
           "distance.png", "position_error.png", "spd_cone.png"]
problems += ["missing figure " + f for f in figures if not os.path.getsize(os.path.join(out, "figures", f)) > 0]
if problems:
    sys.exit("transfer pipeline: " + "; ".join(problems))
print("transfer pipeline: scalar %.3f, precision %.3f, position only %.3f (final distance)"
      % (scalar["final_distance"], precision["final_distance"], position["final_distance"]))
PY
