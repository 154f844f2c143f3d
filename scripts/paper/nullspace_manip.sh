#!/usr/bin/env bash
# Paper, "Nullspace of the manipulability Jacobian" (subsec:ManJacNullsp, Fig:NullspaceManip): two 6-DoF
# planar arms (links of 3 m) track a desired manipulability ellipsoid as main task (Eq:ManipTrackFirstTask);
# the second also keeps its first joint at its initial angle, a joint-space objective
# qdot_N = K_q (q_hat - q) with K_q = diag(20, 0, ..., 0) 1/s projected into the nullspace of the
# manipulability Jacobian (Eq:ManipTrackNullspace; manip-track --posture / --posture-gain).
#
#   scripts/paper/nullspace_manip.sh [OUT_DIR]     (default out/paper/nullspace_manip; STEPS sets the
#                                                  number of control steps, default 68)
#
# The scenario is the authors' public MATLAB example (NoemieJaquier/Manipulability,
# examples/Tracking/ManipulabilityTrackingWithNullspace.m): initial configuration, desired ellipsoid,
# K_M = 3/s, nullspace P gain 20/s on q1, dt = 0.01 s, 70 iterations (68 updates, as scripts/paper/
# first_task.sh counts them). Differences: that example adds a joint-velocity damping term (D gain 2) to
# qdot_N, which --posture has not; its pseudo-inverse is damped with lambda^2 = 0.01 below a smallest
# singular value of 0.01, ours adaptively (--damping-lambda 0.1 --damping-threshold 0.01).
# Builds first (scripts/build.sh); set MANIP_BIN to use tools built elsewhere.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:-$root/out/paper/nullspace_manip}
steps=${STEPS:-68}
source "$root/scripts/tools-bin.sh"  # bin: the tools (built first unless MANIP_BIN is set)
mkdir -p "$out"
rm -f "$out"/*.h5 "$out"/*.json "$out"/*.md "$out"/*.png

# q0 = (pi/3, -pi/6, 0, pi/2, pi/3, pi/3); desired: the ellipsoid of (pi/2, pi/4, pi/3, -pi/8, pi/3, pi/5)
q0=1.0471975511965976,-0.5235987755982988,0,1.5707963267948966,1.0471975511965976,1.0471975511965976
q_hat=1.5707963267948966,0.7853981633974483,1.0471975511965976,-0.39269908169872414,1.0471975511965976,0.6283185307179586
track=("$bin/manip-track" --robot "planar:n=6;length=3" --q0 "$q0" --target-q "$q_hat" --controller geometric
  --priority main --gain-M 3 --dt 0.01 --steps "$steps" --damping adaptive --damping-lambda 0.1
  --damping-threshold 0.01 --quiet)

echo "== pure manipulability tracking (Eq:ManipTrackFirstTask)"
"${track[@]}" --summary json -o "$out/tracking.h5" > "$out/tracking.json"
echo "== with the first joint held in the nullspace of the manipulability Jacobian (Eq:ManipTrackNullspace)"
"${track[@]}" --posture "$q0" --posture-gain 20,0,0,0,0,0 --summary json -o "$out/nullspace.h5" \
  > "$out/nullspace.json"

"$bin/manip-compare" "tracking only=$out/tracking.h5" "with nullspace task=$out/nullspace.h5" --format json \
  -o "$out/compare.json"

echo "== figures and results.json"
/usr/bin/python3 "$root/scripts/paper/plot_nullspace_manip.py" "$out"
cat "$out/table.md"
