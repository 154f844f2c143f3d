#!/usr/bin/env bash
# Paper, "Actuators contribution" (subsec:ActuatorsContrib, Fig:WeightedManipulability): velocity
# manipulability ellipsoids weighted by the maximal joint velocities, M = J W W^T J^T with
# W = diag(qdot_max) (Eq:WeightedFK), and their tracking with the weighted manipulability Jacobian
# (Eq:WeightedVelocityManipJacobian; manip-track --actuator-limits):
#   (a) a 4-DoF planar arm (links of 4 m) at q = (0, pi/4, pi/2, pi/8): the ellipsoid when joint k in turn
#       may move 5 times faster than the others, beside the equal-limits one (gray);
#   (b) manipulability tracking as main task (Eq:ManipTrackFirstTask, the scenario of Fig:FirstTask (a))
#       with equal limits, with the highest limit on q1 (5 rad/s, others 1) and with the lowest (0.2 rad/s,
#       others 1): the joint trajectories.
#
#   scripts/paper/weighted_manipulability.sh [OUT_DIR]     (default out/paper/weighted_manipulability;
#                                                          STEPS sets the tracking steps, default 63)
#
# (a) uses the configuration and weight matrices of the authors' public MATLAB example
# (NoemieJaquier/Manipulability, examples/Tracking/ManipulabilityActuationContribution.m); (b) the initial
# configuration, desired ellipsoid, K_M = 3/s, dt = 0.01 s and 63 steps of ManipulabilityTrackingMainTask.m
# (task 1). The desired ellipsoid is the unweighted one of q = (pi/16, pi/4, pi/8, -pi/8) in all three runs
# (the paper does not say whether it weighted it). Builds first (scripts/build.sh); set MANIP_BIN to use
# tools built elsewhere.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:-$root/out/paper/weighted_manipulability}
steps=${STEPS:-63}
source "$root/scripts/tools-bin.sh"  # bin: the tools (built first unless MANIP_BIN is set)
mkdir -p "$out"
rm -f "$out"/*.h5 "$out"/*.json "$out"/*.md "$out"/*.png

robot="planar:n=4;length=4"
track=("$bin/manip-track" --robot "$robot" --dt 0.01 --damping none --quiet)

echo "== (a) weighted ellipsoids at q = (0, pi/4, pi/2, pi/8) (Eq:WeightedFK)"
q_a=0,0.7853981633974483,1.5707963267948966,0.39269908169872414
limits_a=(equal:1,1,1,1 q1:5,1,1,1 q2:1,5,1,1 q3:1,1,5,1 q4:1,1,1,5)
for entry in "${limits_a[@]}"; do
  # zero steps: the run holds the ellipsoid of q0 (its own --target-q, so the tool has a target)
  "${track[@]}" --q0 "$q_a" --target-q "$q_a" --actuator-limits "${entry#*:}" --steps 0 \
    -o "$out/ellipsoid-${entry%%:*}.h5"
done

echo "== (b) tracking as main task with the weighted manipulability Jacobian, $steps steps"
q_hat=0.19634954084936207,0.7853981633974483,0.39269908169872414,-0.39269908169872414
"${track[@]}" --q0 "$q_hat" --target-q "$q_hat" --steps 0 -o "$out/desired.h5"
target=$(/usr/bin/python3 "$root/scripts/paper/rest_plots.py" target-M "$out/desired.h5")
q_b=1.5707963267948966,-0.5235987755982988,-1.5707963267948966,-1.5707963267948966
for entry in equal:1,1,1,1 highest-q1:5,1,1,1 lowest-q1:0.2,1,1,1; do
  "${track[@]}" --q0 "$q_b" --target-M "$target" --actuator-limits "${entry#*:}" --controller geometric \
    --priority main --gain-M 3 --steps "$steps" --summary json -o "$out/track-${entry%%:*}.h5" \
    > "$out/track-${entry%%:*}.json"
done
"$bin/manip-compare" equal="$out/track-equal.h5" highest-q1="$out/track-highest-q1.h5" \
  lowest-q1="$out/track-lowest-q1.h5" --format json -o "$out/compare.json"

echo "== figures and results.json"
/usr/bin/python3 "$root/scripts/paper/plot_weighted_manipulability.py" "$out"
cat "$out/table.md"
