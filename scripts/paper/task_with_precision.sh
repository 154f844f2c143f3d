#!/usr/bin/env bash
# Paper, "Exploiting 4th-order precision matrix as controller gain" (subsec:4orderCov): a 4-DoF planar arm
# (links of 4 m) matches a desired manipulability ellipsoid as its main task (Eq:ManipTrackFirstTask)
# with a diagonal gain K_M taken from a precision matrix (Eq:FullGainMat), in Mandel order
# (m11, m22, sqrt2 m12): equal precision, 10:1 on x1, 10:1 on x2, 3:1 on the correlation
# (Fig:TaskWithPrecision: end-effector trajectories, postures and M over time).
#
#   scripts/paper/task_with_precision.sh [OUT_DIR]   (default out/paper/task_with_precision; STEPS sets
#                                                     the number of steps, default 99 = 0.99 s)
#
# Scenario, precisions and step count are those of the authors' public MATLAB example
# (NoemieJaquier/Manipulability, examples/Tracking/ManipulabilityTrackingControllerGains.m): q0 = (pi/2,
# -pi/6, -pi/2, -pi/2), desired: the ellipsoid of q = (0, pi/4, pi/2, pi/8), K_M the inverse of the
# covariances diag(0.3, 0.3, 0.3), diag(0.03, 0.3, 0.3), diag(0.3, 0.03, 0.3), diag(0.3, 0.3, 0.1).
# Builds first (scripts/build.sh); set MANIP_BIN to use tools built elsewhere.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:-$root/out/paper/task_with_precision}
steps=${STEPS:-99}
source "$root/scripts/tools-bin.sh"  # bin: the tools (built first unless MANIP_BIN is set)
mkdir -p "$out"
rm -f "$out"/*.h5 "$out"/*.json "$out"/*.md "$out"/*.png

track=("$bin/manip-track" --robot "planar:n=4;length=4" --dt 0.01 --steps "$steps" --damping none
  --controller geometric --priority main --quiet
  --q0 1.5707963267948966,-0.5235987755982988,-1.5707963267948966,-1.5707963267948966
  --target-q 0,0.7853981633974483,1.5707963267948966,0.39269908169872414)

echo "== Fig:TaskWithPrecision: diagonal K_M = precision (1/s), 4 cases, $steps steps of 0.01 s"
p=$(awk 'BEGIN { printf "%.17g", 1 / 0.3 }')    # precision 1/0.3
hx=$(awk 'BEGIN { printf "%.17g", 1 / 0.03 }')  # 10:1
hc=$(awk 'BEGIN { printf "%.17g", 1 / 0.1 }')   # 3:1
"${track[@]}" --gain-M-diag "$p,$p,$p" -o "$out/equal.h5"
"${track[@]}" --gain-M-diag "$hx,$p,$p" -o "$out/x1.h5"
"${track[@]}" --gain-M-diag "$p,$hx,$p" -o "$out/x2.h5"
"${track[@]}" --gain-M-diag "$p,$p,$hc" -o "$out/correlation.h5"
"$bin/manip-compare" --format json -o "$out/compare.json" "equal=$out/equal.h5" \
  "precision on x1=$out/x1.h5" "precision on x2=$out/x2.h5" "precision on the correlation=$out/correlation.h5"

echo "== figures and results.json"
/usr/bin/python3 "$root/scripts/paper/plot_task_with_precision.py" "$out"
cat "$out/table.md"
