#!/usr/bin/env bash
# Paper, "Velocity-based controller" (subsec:ManTrackForm): a 4-DoF planar arm (links of 4 m) matches a
# desired manipulability ellipsoid
#   (a) as its main task, no position requirement (Eq:ManipTrackFirstTask), and
#   (b) as redundancy resolution while holding its tip at the initial position (Eq:ManipTrackSecTask);
# Fig:FirstTask and Tab:TrackingDistances.
#
#   scripts/paper/first_task.sh [OUT_DIR]        (default out/paper/first_task)
#
# The scenarios are those of the authors' public MATLAB examples (NoemieJaquier/Manipulability,
# examples/Tracking/ManipulabilityTrackingMainTask.m, task 2, and ...SecondaryTask.m, task 1): their initial
# configurations, desired ellipsoids, gains, control period and iteration counts. MATLAB records
# nbIter - 1 samples and reports the last one, i.e. after nbIter - 2 updates: 63 and 48 steps here.
# Builds first (scripts/build.sh); set MANIP_BIN to use tools built elsewhere.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:-$root/out/paper/first_task}
source "$root/scripts/tools-bin.sh"  # bin: the tools (built first unless MANIP_BIN is set)
mkdir -p "$out"
rm -f "$out"/*.h5 "$out"/*.json "$out"/*.md "$out"/*.png

robot="planar:n=4;length=4"
track=("$bin/manip-track" --robot "$robot" --dt 0.01 --damping none --quiet)  # pinv, as the paper

echo "== (a) main task (Eq:ManipTrackFirstTask): K_M = 3/s, 63 steps of 0.01 s"
# q0 = (0, pi/4, pi/2, pi/8); desired: the ellipsoid of (pi/2, -pi/6, -pi/2, -pi/2)
"${track[@]}" --q0 0,0.7853981633974483,1.5707963267948966,0.39269908169872414 \
  --target-q 1.5707963267948966,-0.5235987755982988,-1.5707963267948966,-1.5707963267948966 \
  --controller geometric --priority main --gain-M 3 --steps 63 -o "$out/main-task.h5"

echo "== (b) redundancy resolution (Eq:ManipTrackSecTask): hold the tip, K_x = 8/s, K_M = 5/s, 48 steps"
# q0 = (-pi/2, pi/6, pi/2, 1.4); desired M = [20 -40; -40 150] (m/s)^2 per (rad/s)^2
"${track[@]}" --q0=-1.5707963267948966,0.5235987755982988,1.5707963267948966,1.4 \
  --target-M "20,-40;-40,150" --hold-position --controller geometric --priority nullspace \
  --gain-x 8 --gain-M 5 --steps 48 -o "$out/redundancy.h5"

echo "== distances (Tab:TrackingDistances)"
"$bin/manip-compare" "main task=$out/main-task.h5" "redundancy resolution=$out/redundancy.h5" \
  --format json -o "$out/compare.json"

echo "== figures and results.json"
/usr/bin/python3 "$root/scripts/paper/plot_first_task.py" "$out"
cat "$out/table.md"
