#!/usr/bin/env bash
# The toolkit's main job: manipulability transfer on the C-shape task (paper, "Manipulability Learning
# Example with 2 Planar Robots" and its reproduction in "Exploiting 4th-order precision matrix as
# controller gain"), as one pipeline of the tools:
#
#   3-DoF teacher follows 4 C paths -> demos.h5 -> manip-fit (x: Euclidean GMM, M: SPD GMM, K = 5)
#   -> manip-regress (x_hat_t, M_hat_t with covariances) -> 5-DoF student tracks x_hat as main task and
#   M_hat in the position nullspace (scalar gain, precision gain) and without the manipulability term
#   -> manip-compare table -> figures.
#
#   scripts/transfer.sh [OUT_DIR]          (default out/transfer; STEP sets the reference grid step
#                                        and control period, default 0.01 s)
# Installs packages and builds first (scripts/build.sh); set MANIP_BIN to use tools built elsewhere.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/out/transfer}
step=${STEP:-0.01}
source "$root/scripts/tools-bin.sh"  # bin: the tools (built first unless MANIP_BIN is set)
data=$root/data/c-shape
mkdir -p "$out"
rm -f "$out"/*.h5 "$out"/*.json "$out"/table.md

teacher="planar:n=3;length=5"
student="planar:n=5;length=5"
student_q0="2.32,-0.18,-0.71,-1.17,-1.11"   # tip at the start of the C (scripts/make-c-paths.py)
paths=()
for k in 1 2 3 4; do paths+=(--path "$data/path-$k.csv"); done

echo "== 1. teacher demonstrations (3-DoF planar, links of 5 m)"
"$bin/manip-track" --robot "$teacher" --q0-file "$data/q0.csv" --pair "${paths[@]}" --quiet \
  -o "$out/demo-teacher.h5"

echo "== 2. learning: GMM on (t, x) and SPD GMM on (t, M), K = 5"
"$bin/manip-fit" "$out/demo-teacher.h5" --channel x,M -K 5 --quiet -o "$out/model.json" --summary json \
  > "$out/fit-summary.json"

echo "== 3. reference profile by GMR (x_hat_t, M_hat_t with covariances)"
"$bin/manip-regress" "$out/model-x.json" "$out/model-M.json" --start 0 --stop 10 --step "$step" --quiet \
  -o "$out/reference.h5"

echo "== 4. 5-DoF student tracks x_hat (main task) and M_hat (position nullspace, Eq:ManipTrackSecTask)"
# K_x = 10/s keeps the tip on the path; K_M = 10/s (scalar), or 0.01 x the GMR precision (Eq:FullGainMat).
track=("$bin/manip-track" --robot "$student" --reference "$out/reference.h5" --q0 "$student_q0" --gain-x 10
  --quiet)
"${track[@]}" --controller position -o "$out/student-position.h5"
# Scalar gain 10: gains 1.5 to 3 leave the ellipsoid error to grow until the arm nears configurations
# that need over 100 rad/s and jumps (position error 0.5 to 7.7 m, depending on rounding-level changes
# in the fit); from 6 to 20 the runs are smooth and agree to 2 digits whichever EM fitted the model.
"${track[@]}" --controller geometric --priority nullspace --gain-M 10 -o "$out/student-scalar.h5"
"${track[@]}" --controller geometric --priority nullspace --gain-M 0.01 --gain-M-precision diagonal \
  -o "$out/student-precision.h5"

echo "== 5. comparison against the reference"
"$bin/manip-compare" position="$out/student-position.h5" scalar="$out/student-scalar.h5" \
  precision="$out/student-precision.h5" --reference "$out/reference.h5" -o "$out/table.md"
"$bin/manip-compare" position="$out/student-position.h5" scalar="$out/student-scalar.h5" \
  precision="$out/student-precision.h5" --reference "$out/reference.h5" --format json -o "$out/table.json"
cat "$out/table.md"

echo "== 6. figures"
/usr/bin/python3 "$root/scripts/plot-transfer.py" "$out"
