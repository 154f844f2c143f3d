#!/usr/bin/env bash
# Paper, "Comparisons with Euclidean tracking" (sec:GeomImportance, Tracking): a 4-DoF planar arm (links
# of 4 m) matches a desired manipulability ellipsoid as its main task with the geometry-aware controller
# (Eq:ManipTrackFirstTask) and three Euclidean ones: Euclidean difference (Eq:EuclFormulation),
# Cholesky-based (Eq:CholEuclFormulation) and Cholesky-Jacobian-based (Eq:CholJacobianEuclFormulation);
# K_M = I; two scenarios (Fig:TrackingComp, Tab:TrackingComp), and scenario 2 again with K_M = I, 0.5 I,
# 0.1 I, 0.05 I (Fig:TrackingCompLowGains).
#
#   scripts/paper/tracking_comp.sh [OUT_DIR]     (default out/paper/tracking_comp; STEPS sets the
#                                                 number of steps at K_M = I, default 1000 = 10 s)
#
# The paper does not print its scenarios. Both start from q0 of the authors' public MATLAB example
# (NoemieJaquier/Manipulability, examples/Tracking/ManipulabilityTrackingMainTask.m, task 2); scenario 1
# tracks that example's desired ellipsoid, scenario 2 the one of ...SecondaryTask.m (task 1). Among the
# configurations and ellipsoids of those examples, these two reproduce the paper's published numbers
# (results.json); K_M = I, 0.01 s period, 10 s.
# With a lower gain K_M = k I the run lasts 1/k times longer, so every gain gets the same "gain x time".
# Builds first (scripts/build.sh); set MANIP_BIN to use tools built elsewhere.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:-$root/out/paper/tracking_comp}
steps=${STEPS:-1000}
source "$root/scripts/tools-bin.sh"  # bin: the tools (built first unless MANIP_BIN is set)
mkdir -p "$out"
rm -f "$out"/*.h5 "$out"/*.json "$out"/*.md "$out"/*.png

robot="planar:n=4;length=4"
track=("$bin/manip-track" --robot "$robot" --dt 0.01 --damping none --priority main --quiet)  # pinv
q0=(--q0 0,0.7853981633974483,1.5707963267948966,0.39269908169872414)  # (0, pi/4, pi/2, pi/8)
# scenario 1: desired: the ellipsoid of q = (pi/2, -pi/6, -pi/2, -pi/2)
s1=("${q0[@]}" --target-q 1.5707963267948966,-0.5235987755982988,-1.5707963267948966,-1.5707963267948966)
# scenario 2: desired M = [20 -40; -40 150]
s2=("${q0[@]}" --target-M "20,-40;-40,150")
controllers=(euclidean cholesky cholesky-jacobian geometric)

echo "== Fig:TrackingComp: 4 controllers x 2 scenarios, K_M = I, $steps steps of 0.01 s"
for c in "${controllers[@]}"; do
  "${track[@]}" "${s1[@]}" --controller "$c" --gain-M 1 --steps "$steps" -o "$out/s1-$c.h5"
  "${track[@]}" "${s2[@]}" --controller "$c" --gain-M 1 --steps "$steps" -o "$out/s2-$c.h5"
done
for s in s1 s2; do
  "$bin/manip-compare" --format json -o "$out/compare-$s.json" \
    "euclidean=$out/$s-euclidean.h5" "cholesky=$out/$s-cholesky.h5" \
    "cholesky-jacobian=$out/$s-cholesky-jacobian.h5" "geometric=$out/$s-geometric.h5"
done

echo "== Fig:TrackingCompLowGains: scenario 2, K_M = I, 0.5 I, 0.1 I, 0.05 I (run length x 1/k)"
gains=(1 0.5 0.1 0.05)
low=()
for k in "${gains[@]}"; do
  n=$(awk -v s="$steps" -v k="$k" 'BEGIN { printf "%d", s / k + 0.5 }')
  for c in euclidean cholesky geometric; do
    "${track[@]}" "${s2[@]}" --controller "$c" --gain-M "$k" --steps "$n" -o "$out/low-$k-$c.h5"
    low+=("$c@$k=$out/low-$k-$c.h5")
  done
done
"$bin/manip-compare" --format json -o "$out/compare-low.json" "${low[@]}"

echo "== figures and results.json"
/usr/bin/python3 "$root/scripts/paper/plot_tracking_comp.py" "$out"
cat "$out/table.md"
