#!/usr/bin/env bash
# Paper, "Comparisons with Euclidean tracking", redundancy-resolution part (sec:GeomImportance): a 4-DoF
# planar arm (links of 4 m) holds its tip at the initial position (K_x = 8 I) and matches a desired
# manipulability ellipsoid in the position nullspace with the geometry-aware controller
# (Eq:ManipTrackSecTask), its Euclidean (Eq:EuclFormulationNullspace), Cholesky
# (Eq:CholEuclFormulationNullspace) and Cholesky-Jacobian (Eq:CholJacobianEuclFormulationNullspace)
# counterparts (K_M = I), and the Stein-divergence gradient (Eq:GradientFormulation, Eq:SteinDiv,
# alpha = 1); two scenarios (Fig:CostComp, Tab:CompCost).
#
#   scripts/paper/cost_comp.sh [OUT_DIR]         (default out/paper/cost_comp; STEPS sets the number
#                                                 of steps, default 1000 = 10 s)
#
# The paper does not print its scenarios. We use the two of the authors' public MATLAB example
# (NoemieJaquier/Manipulability, examples/Tracking/ManipulabilityTrackingSecondaryTask.m, tasks 1 and 2):
# their initial configurations, desired ellipsoids and K_x = 8, with the paper's K_M = I, alpha = 1.
# Builds first (scripts/build.sh); set MANIP_BIN to use tools built elsewhere.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:-$root/out/paper/cost_comp}
steps=${STEPS:-1000}
source "$root/scripts/tools-bin.sh"  # bin: the tools (built first unless MANIP_BIN is set)
mkdir -p "$out"
rm -f "$out"/*.h5 "$out"/*.json "$out"/*.md "$out"/*.png

robot="planar:n=4;length=4"
track=("$bin/manip-track" --robot "$robot" --dt 0.01 --steps "$steps" --damping none --hold-position
  --priority nullspace --gain-x 8 --gain-M 1 --quiet)
# scenario 1: q0 = (-pi/2, pi/6, pi/2, 1.4), desired M = [20 -40; -40 150]
s1=(--q0=-1.5707963267948966,0.5235987755982988,1.5707963267948966,1.4 --target-M "20,-40;-40,150")
# scenario 2: q0 = (pi/16, -pi/4, -pi/2, -pi/2), desired: the ellipsoid of q = (pi/2, -pi/6, -pi/2, -pi/2)
s2=(--q0 0.19634954084936207,-0.7853981633974483,-1.5707963267948966,-1.5707963267948966
  --target-q 1.5707963267948966,-0.5235987755982988,-1.5707963267948966,-1.5707963267948966)

echo "== Fig:CostComp: 5 controllers x 2 scenarios, tip held, $steps steps of 0.01 s"
for s in s1 s2; do
  declare -n scenario=$s
  inputs=()
  for c in euclidean cholesky cholesky-jacobian geometric stein; do  # stein: alpha = --gain-M = 1
    "${track[@]}" "${scenario[@]}" --controller "$c" -o "$out/$s-$c.h5"
    inputs+=("$c=$out/$s-$c.h5")
  done
  "$bin/manip-compare" --format json -o "$out/compare-$s.json" "${inputs[@]}"
done

echo "== figures and results.json"
/usr/bin/python3 "$root/scripts/paper/plot_cost_comp.py" "$out"
cat "$out/table.md"
