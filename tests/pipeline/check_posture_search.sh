#!/usr/bin/env bash
# check_posture_search.sh TOOLS_DIR OUT_DIR: runs scripts/posture-search.sh with 100 postures per case and
# checks its claims: in both cases some sampled posture ends closer to the desired ellipsoid than the given
# one, the given redundancy-resolution posture reproduces scripts/paper/first_task.sh (b) (0.9547), the
# ranked tables hold ten rows, and the figure was written.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
MANIP_BIN=$1 POSTURES=100 bash "$here/../../scripts/posture-search.sh" "$2" >/dev/null
/usr/bin/python3 - "$2" <<'PY'
import json, os, sys
out = sys.argv[1]
r = json.load(open(os.path.join(out, "results.json")))
problems = []
for case in ("redundancy", "panda"):
    c = r[case]
    if c["postures"] != 100:
        problems.append("%s: %d postures, expected 100" % (case, c["postures"]))
    if not c["best_final_distance"] < c["given_final_distance"]:
        problems.append("%s: best sampled %.4f not below the given %.4f"
                        % (case, c["best_final_distance"], c["given_final_distance"]))
    rows = [l for l in open(os.path.join(out, "top-%s.md" % case)) if l.startswith("| %s#" % case)]
    if len(rows) != 10:
        problems.append("top-%s.md: %d rows, expected 10" % (case, len(rows)))
if abs(r["redundancy"]["given_final_distance"] - 0.9547) > 1e-4:
    problems.append("given redundancy posture: %.4f, first_task.sh (b) gives 0.9547"
                    % r["redundancy"]["given_final_distance"])
if not os.path.getsize(os.path.join(out, "posture_search.png")) > 10000:
    problems.append("posture_search.png missing or empty")
if problems:
    sys.exit("posture search: " + "; ".join(problems))
print("posture search: ok")
PY
