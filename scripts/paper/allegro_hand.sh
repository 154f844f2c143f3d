#!/usr/bin/env bash
# Paper, "Manipulability tracking for a robotic hand" (Fig:Allegro): the right Allegro hand
# (data/robots/allegro_right.urdf, four 4-DoF fingers) holds an object with fingertip contacts. The
# object's centre is the mean of the four fingertips: the grasp matrix G = [I I I I] (translation), and the
# fingers' system ellipsoid is G^+T J_a J_a^T G^+ (Eq:MultipleArmsVelocityMapping). Leader-follower: the
# thumb tracks a medium-size isotropic ellipsoid with Eq:ManipTrackFirstTask; the index, middle and ring
# fingers hold their tip positions relative to the thumb tip and track the same ellipsoid in that task's
# nullspace (Eq:ManipTrackSecTask; task-priority law). The stack is the task file
# data/paper/allegro_hand/allegro_hand.task.json.
#
#   scripts/paper/allegro_hand.sh [OUT_DIR]        (default out/paper/allegro_hand)
#
# STEPS (default: the task file's 300 steps of 0.01 s) shortens the run (the smoke test). Builds first
# (scripts/build.sh); set MANIP_BIN to use tools built elsewhere.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:-$root/out/paper/allegro_hand}
source "$root/scripts/tools-bin.sh"  # bin: the tools (built first unless MANIP_BIN is set)
mkdir -p "$out"
rm -f "$out"/*.h5 "$out"/*.json "$out"/*.md "$out"/*.png
data=$root/data/paper/allegro_hand
robot=$root/data/robots/allegro_right.urdf

echo "== the task file at ${STEPS:-its own} steps"
/usr/bin/python3 "$root/scripts/paper/task_file_copy.py" "$data/allegro_hand.task.json" "$out/task.json" \
  "${STEPS:-0}"

echo "== tracking (manip-track --task)"
"$bin/manip-track" --task "$out/task.json" -o "$out/allegro_hand.h5" --quiet

echo "== initial and final postures (manip-info --q)"
for k in first last; do
  q=$(/usr/bin/python3 "$root/scripts/paper/rest_plots.py" "$k-q" "$out/allegro_hand.h5")
  "$bin/manip-info" "$robot" "--q=$q" --summary json > "$out/posture-$k.json"
done

echo "== figures and results.json"
/usr/bin/python3 "$root/scripts/paper/plot_allegro_hand.py" "$out"
cat "$out/table.md"
