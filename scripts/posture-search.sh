#!/usr/bin/env bash
# Posture search (issue 19; paper, Discussion: tracking is local, and "the robot may achieve a better
# tracking performance if it is allowed to look for other initial postures"): many initial postures of
# one tracking task, ranked by the final distance, against the given posture.
#   (a) the paper's redundancy-resolution case (scripts/paper/first_task.sh (b), Eq:ManipTrackSecTask):
#       the 4-DoF planar arm (links of 4 m) tracks M = [20 -40; -40 150] in the nullspace of a position
#       task; every posture must bring its tip to the tip of the given posture (a fixed target, not its
#       own initial tip), 500 postures around the given one (each joint within +-0.6 rad, seeded);
#   (b) the Panda, the velocity ellipsoid of its translation (rows 0-2) as main task (Eq:ManipTrackFirstTask)
#       towards the ellipsoid of another configuration, from its ready posture and from 500 postures
#       uniform within its joint limits (seeded), which the runs honour.
# Writes OUT_DIR/{redundancy,panda}.h5 (the given posture is run 0), top-{redundancy,panda}.md (the ten
# best, manip-compare --sort final_distance --top 10), posture_search.png, results.json, and
# warnings-{redundancy,panda}.txt (the runs manip-track reports as fast or jumping: postures near
# singularities; with --damping none, as the paper, some diverge).
#
#   scripts/posture-search.sh [OUT_DIR]        (default out/posture-search)
# POSTURES=N samples N postures per case instead of 500 (the test: fewer).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/out/posture-search}
postures=${POSTURES:-500}
source "$root/scripts/tools-bin.sh"  # bin: the tools (built first unless MANIP_BIN is set)
mkdir -p "$out"
rm -f "$out"/*.h5 "$out"/*.md "$out"/*.json "$out"/*.png "$out"/*.txt

echo "== (a) redundancy resolution, 4-DoF planar arm: the given posture and $postures around it"
robot="planar:n=4;length=4"
q0=-1.5707963267948966,0.5235987755982988,1.5707963267948966,1.4
# The fixed target of every posture: the given posture's tip, and the paper's desired ellipsoid.
"$bin/manip-track" --robot "$robot" --q0="$q0" --target-M "20,-40;-40,150" --steps 0 -o "$out/tip.h5" --quiet
/usr/bin/python3 - "$out/tip.h5" "$out/target.h5" <<'PY'
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "r") as f:
    x = f["runs/0000/x"][0]
with h5py.File(sys.argv[2], "w") as g:
    g.attrs["format"], g.attrs["version"], g.attrs["units"] = "manip-trajectory", np.int64(1), "SI"
    run = g.create_group("runs/0000")
    run["t"] = np.zeros(1)
    run["x"] = x.reshape(1, -1)
    run["M"] = np.array([[[20.0, -40.0], [-40.0, 150.0]]])
PY
"$bin/manip-track" --robot "$robot" --q0="$q0" --q0-sample around:"$postures":0.6 --q0-seed 1 \
  --reference "$out/target.h5" \
  --controller geometric --priority nullspace --gain-x 8 --gain-M 5 --dt 0.01 --steps 48 --damping none \
  -o "$out/redundancy.h5" --quiet 2>"$out/warnings-redundancy.txt"
rm "$out/tip.h5"

echo "== (b) Panda, translational velocity ellipsoid as main task: ready posture and $postures uniform ones"
"$bin/manip-track" --robot "$root/data/robots/panda.urdf" --task-rows 0,1,2 \
  --q0 0,-0.785,0,-2.356,0,1.571,0.785 --q0-sample uniform:"$postures" --q0-seed 1 \
  --target-q 1.2,0.9,-1.0,-1.2,1.4,0.8,0 --controller geometric --gain-M 3 --dt 0.01 --steps 100 \
  -o "$out/panda.h5" --quiet 2>"$out/warnings-panda.txt"

for case in redundancy panda; do
  "$bin/manip-compare" "$case=$out/$case.h5" --sort final_distance --top 10 -o "$out/top-$case.md"
  "$bin/manip-compare" "$case=$out/$case.h5" --format json -o "$out/$case.json"
done

echo "== figure"
/usr/bin/python3 "$root/scripts/plot-posture-search.py" "$out"
for case in redundancy panda; do
  echo "-- $case: the ten best postures ($(wc -l <"$out/warnings-$case.txt") warning lines)"
  cat "$out/top-$case.md"
done
