#!/usr/bin/env bash
# Paper, "Manipulability transfer between robots for a bimanual task" (Fig:ManipTransferExpGMM,
# Fig:ManipTransferReproBaxter, Fig:ManipTransferReproFranka; issue 16): a scripted teacher on Baxter's two
# arms, four demonstrations from four postures that differ as a person's would: the grippers hold plug
# (left, above) and socket (right) in a posture whose dual force ellipsoid M^F_a (grasp matrix G = [I I],
# Eq:MultipleArmsVelocityMapping, actuator torque limits from the URDF, Eq:WeightedFK) has its main axis
# vertical, along the extraction, and pull them apart along it (the relative position dx tends to a fixed
# target, K = 1.5/s) while holding their ellipsoid in the nullspace. Recorded: dx_t (tasks/dx/value) and
# M^F_a,t (tasks/system/M). A Euclidean GMM on (t, dx) and an SPD GMM on (t, M^F_a), K = 4; GMR gives
# the references; reproductions on Baxter and on two Pandas side by side (bases 0.8 m apart): dx main
# task, M^F_a in its nullspace (Eq:ManipTrackSecTask), all arm joints; and on Baxter the paper's split
# (the left arm alone tracks M^F_a as main task, the right keeps dx and tracks M^F_a in its nullspace),
# with the scale-aware damping, without which it saturates the joint limits (results.json's notes).
#
#   scripts/paper/bimanual_transfer.sh [OUT_DIR]   (default out/paper/bimanual_transfer; STEPS sets the
#                                                  teacher's control steps, default 300 = 3 s)
#
# The task files are data/paper/bimanual_transfer/*.task.json (README there); they name robots/... and
# reference.h5 relative to their folder, so the script runs copies in OUT_DIR next to a link to
# data/robots. Builds first (scripts/build.sh); set MANIP_BIN to use tools built elsewhere.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:-$root/out/paper/bimanual_transfer}
steps=${STEPS:-300}
source "$root/scripts/tools-bin.sh"  # bin: the tools (built first unless MANIP_BIN is set)
data=$root/data/paper/bimanual_transfer
mkdir -p "$out"
rm -f "$out"/*.h5 "$out"/*.json "$out"/*.md "$out"/*.png
ln -sfn "$root/data/robots" "$out/robots"
cp "$data"/*_reproduction.task.json "$out/"
sed "s/\"steps\": 300/\"steps\": $steps/" "$data/baxter_teacher.task.json" > "$out/baxter_teacher.task.json"

echo "== teacher: four demonstrations on Baxter (dx and the dual force ellipsoid)"
"$bin/manip-track" --task "$out/baxter_teacher.task.json" -o "$out/demos.h5" --quiet --summary json \
  > "$out/teacher.json"
echo "== GMM on (t, dx) and on (t, M^F_a), K = 4; GMR references on the teacher's grid"
"$bin/manip-fit" "$out/demos.h5" -o "$out/model.json" --channel tasks/dx/value,tasks/system/M -K 4 --quiet \
  --summary json > "$out/fit.json"
"$bin/manip-regress" "$out/model-tasks-dx-value.json" "$out/model-tasks-system-M.json" -o "$out/reference.h5" \
  --step 0.01 --quiet --summary json > "$out/regress.json"
for robot in baxter pandas baxter_split; do
  echo "== reproduction: $robot"
  "$bin/manip-track" --task "$out/${robot}_reproduction.task.json" -o "$out/$robot.h5" --quiet --summary json \
    > "$out/$robot.json"
done
"$bin/manip-compare" baxter="$out/baxter.h5" pandas="$out/pandas.h5" baxter_split="$out/baxter_split.h5" \
  --format json -o "$out/compare.json"

echo "== initial and final postures (manip-info --q; each Panda alone, placed by the plot)"
for k in first last; do
  for robot in baxter baxter_split; do
    q=$(/usr/bin/python3 "$root/scripts/paper/rest_plots.py" "$k-q" "$out/$robot.h5")
    "$bin/manip-info" "$root/data/robots/baxter.urdf" "--q=$q" --summary json > "$out/posture-$robot-$k.json"
  done
  IFS=, read -ra q <<< "$(/usr/bin/python3 "$root/scripts/paper/rest_plots.py" "$k-q" "$out/pandas.h5")"
  for arm in left right; do
    [ "$arm" = left ] && first=0 || first=7
    "$bin/manip-info" "$root/data/robots/panda.urdf" "--q=$(IFS=,; echo "${q[*]:$first:7}")" --summary json \
      > "$out/posture-pandas-$arm-$k.json"
  done
done
/usr/bin/python3 "$root/scripts/paper/plot_bimanual_postures.py" "$out"

echo "== figures and results.json"
/usr/bin/python3 "$root/scripts/paper/plot_bimanual_transfer.py" "$out"
cat "$out/table.md"
