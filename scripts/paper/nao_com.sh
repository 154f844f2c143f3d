#!/usr/bin/env bash
# Paper, "Manipulability tracking for a humanoid center of mass" (Fig:Nao): NAO V5
# (data/robots/nao_v50.urdf, 25 joints, mimic fingers coupled) with a floating base (six virtual joints).
# Priority 0 (Eq:JacobianBalancing): both soles fixed (position and orientation) and the CoM's projection
# on the floor held; priority 1: the CoM's manipulability in that nullspace (Eq:CoMtracking), velocity and
# force ellipsoids, each in its task file data/paper/nao_com/{velocity,force}.task.json. The desired
# ellipsoid is the CoM's at the same stance with both arms stretched forward (the paper's final posture).
#
#   scripts/paper/nao_com.sh [OUT_DIR]        (default out/paper/nao_com)
#
# STEPS (default: the task files' 300 steps of 0.01 s) shortens the runs (the smoke test). Builds first
# (scripts/build.sh); set MANIP_BIN to use tools built elsewhere.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:-$root/out/paper/nao_com}
source "$root/scripts/tools-bin.sh"  # bin: the tools (built first unless MANIP_BIN is set)
mkdir -p "$out"
rm -f "$out"/*.h5 "$out"/*.json "$out"/*.md "$out"/*.png
robot=$root/data/robots/nao_v50.urdf

for ellipsoid in velocity force; do
  echo "== $ellipsoid ellipsoid of the CoM (manip-track --task)"
  /usr/bin/python3 "$root/scripts/paper/task_file_copy.py" "$root/data/paper/nao_com/$ellipsoid.task.json" \
    "$out/$ellipsoid.task.json" "${STEPS:-0}"
  "$bin/manip-track" --task "$out/$ellipsoid.task.json" -o "$out/$ellipsoid.h5" --quiet
done

echo "== initial and final postures of the velocity run (manip-info --q)"
for k in first last; do
  q=$(/usr/bin/python3 "$root/scripts/paper/rest_plots.py" "$k-q" "$out/velocity.h5")
  "$bin/manip-info" "$robot" --floating-base "--q=$q" --summary json > "$out/posture-$k.json"
done

echo "== figures and results.json"
/usr/bin/python3 "$root/scripts/paper/plot_nao_com.py" "$out"
cat "$out/table.md"
