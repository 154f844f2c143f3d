#!/usr/bin/env bash
# The toolkit's main job: manipulability transfer on handwritten letters (paper, "Manipulability Learning
# Example with 2 Planar Robots" and its reproduction in "Exploiting 4th-order precision matrix as
# controller gain", with the settings of the authors' public example), as one pipeline of the tools:
#
#   first 4 demonstrations of C (data/letters), resampled to 100 points, t = 0.01..1 s
#   -> 3-DoF teacher (links of 5 m) follows them by inverse kinematics from q0 = (pi/4, 0, -pi/9)
#   -> joint trajectories (CSV) -> manip-import (x, M of every sample) -> demos.h5
#   -> manip-fit (x: Euclidean GMM, M: SPD GMM, K = 5) -> manip-regress (x_hat_t, M_hat_t, covariances)
#   -> 5-DoF student tracks x_hat as main task and M_hat in the position nullspace (scalar gain, precision
#   gain) and without the manipulability term -> manip-compare table -> figures.
#
#   scripts/transfer.sh [--letter C|L|N] [OUT_DIR]     (default C, out/transfer)
# Environment: GAIN_M (scalar K_M, 1/s, default 10) and GAIN_X (K_x, default 100), the authors' values.
# Installs packages and builds first (scripts/build.sh); set MANIP_BIN to use tools built elsewhere.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
letter=C
if [ "${1:-}" = "--letter" ]; then
  letter=${2:?--letter needs C, L or N}
  shift 2
fi
case $letter in C | L | N) ;; *) echo "transfer.sh: --letter: expected C, L or N, got '$letter'" >&2; exit 2 ;; esac
out=${1:-$root/out/transfer}
gain_m=${GAIN_M:-10}
gain_x=${GAIN_X:-100}
source "$root/scripts/tools-bin.sh"  # bin: the tools (built first unless MANIP_BIN is set)
py=/usr/bin/python3
mkdir -p "$out/demos"
rm -f "$out"/*.h5 "$out"/*.json "$out"/table.md "$out"/demos/*.csv

teacher="planar:n=3;length=5"
student="planar:n=5;length=5"
student_seed="0.349066,0,0.523599,1.047198,2.094395"  # the authors' student q0 (pi/9, 0, pi/6, pi/3, 2pi/3)

echo "== 1. teacher demonstrations: letter $letter, 3-DoF planar arm (links of 5 m), joint trajectories"
"$py" "$root/scripts/make-c-paths.py" teacher "$letter" "$out/demos"
"$bin/manip-import" "$out"/demos/teacher-{1,2,3,4}.csv --robot "$teacher" --ellipsoid velocity --quiet \
  -o "$out/demo-teacher.h5"

echo "== 2. learning: GMM on (t, x) and SPD GMM on (t, M), K = 5 (regularization 1e-4, as the authors)"
"$bin/manip-fit" "$out/demo-teacher.h5" --channel x,M -K 5 --regularization 1e-4 --quiet -o "$out/model.json" \
  --summary json > "$out/fit-summary.json"

echo "== 3. reference profile by GMR (x_hat_t, M_hat_t with covariances), t = 0.01..1 s"
"$bin/manip-regress" "$out/model-x.json" "$out/model-M.json" --start 0.01 --stop 1 --step 0.01 --quiet \
  -o "$out/reference.h5"

echo "== 4. 5-DoF student tracks x_hat (main task) and M_hat (position nullspace, Eq:ManipTrackSecTask)"
# Starts on the path (inverse kinematics from the authors' student q0 to x_hat at 0.01 s).
student_q0=$("$py" "$root/scripts/make-c-paths.py" start "$out/reference.h5" 5 "$student_seed")
# Precision gain (Eq:FullGainMat): K_M,t = s diag(Sigma_t^-1), s chosen so that the mean of K_M,t's entries
# is GAIN_M where it is largest (scripts/make-c-paths.py precision-scale): the scalar gain where the
# demonstrations agree most (the start of the C), lower where they vary.
precision_scale=$("$py" "$root/scripts/make-c-paths.py" precision-scale "$out/reference.h5" "$gain_m")
track=("$bin/manip-track" --robot "$student" --reference "$out/reference.h5" --q0 "$student_q0"
  --gain-x "$gain_x" --quiet)
"${track[@]}" --controller position -o "$out/student-position.h5"
"${track[@]}" --controller geometric --priority nullspace --gain-M "$gain_m" -o "$out/student-scalar.h5"
"${track[@]}" --controller geometric --priority nullspace --gain-M "$precision_scale" \
  --gain-M-precision diagonal -o "$out/student-precision.h5"
echo "$student_q0" > "$out/student-q0.txt"
echo "$precision_scale" > "$out/precision-scale.txt"

echo "== 5. comparison against the reference"
runs=(position="$out/student-position.h5" scalar="$out/student-scalar.h5" precision="$out/student-precision.h5")
"$bin/manip-compare" "${runs[@]}" --reference "$out/reference.h5" -o "$out/table.md"
"$bin/manip-compare" "${runs[@]}" --reference "$out/reference.h5" --format json -o "$out/table.json"
cat "$out/table.md"

echo "== 6. figures"
"$py" "$root/scripts/plot-transfer.py" "$out"
