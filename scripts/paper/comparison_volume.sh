#!/usr/bin/env bash
# Paper, "Comparisons with manipulability-based optimization" (Fig:ComparisonVolume,
# Fig:ComparisonVolumeVelocities): two 8-DoF planar arms (links of 1 m) track a desired Cartesian velocity
# profile along an L-shaped path (first +x, then +y); in the nullspace of that position task
# (Eq:ManipTrackSecTask) the first tracks desired ellipsoids elongated along the direction of motion, the
# second maximises the manipulability volume sqrt(det M), or Chiu's compatibility index along the direction
# of motion (gradient steps, Eq:GradientFormulation); then the same with the profile run twice as fast and a
# higher position gain (the achieved Cartesian velocities).
#
#   scripts/paper/comparison_volume.sh [OUT_DIR]     (default out/paper/comparison_volume)
#
# The paper prints neither its path nor its ellipsoids nor its gains: data/paper/comparison_volume/
# make_reference.py writes the reference (see its README.md), and the settings below are ours: the same
# position gain for every arm, the gradient step of the baselines chosen so that their nullspace motion is
# of the size of the tracker's. manip-track derives the feed-forward velocity from the reference's x.
# The compatibility index has one fixed direction per run (--direction), so that arm runs the two legs as
# two runs, the second starting where the first ended. Builds first (scripts/build.sh); set MANIP_BIN to use
# tools built elsewhere.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:-$root/out/paper/comparison_volume}
source "$root/scripts/tools-bin.sh"  # bin: the tools (built first unless MANIP_BIN is set)
mkdir -p "$out"
rm -f "$out"/*.h5 "$out"/*.json "$out"/*.md "$out"/*.png
get() { /usr/bin/python3 "$root/scripts/paper/rest_plots.py" "$@"; }

robot="planar:n=8;length=1"
q0=1.5707963267948966,-0.7853981633974483,-0.7853981633974483,-0.7853981633974483,0,-0.7853981633974483,-0.7853981633974483,0
leg=2          # m per leg
duration=4     # s per leg (nominal); the fast profile takes half
major=60 minor=10   # desired ellipsoid eigenvalues, along / across the motion, (m/s)^2 per (rad/s)^2
dt=0.01
gain_x=5 gain_x_fast=20   # K_x, 1/s
gain_M=1                  # K_M of the tracker, 1/s
alpha_volume=0.5 alpha_compat=1   # gradient steps: peak joint speeds as the tracker's (about 1.2 rad/s)

echo "== reference: L-shaped path from the tip of q0, ellipsoids along the motion"
"$bin/manip-track" --robot "$robot" --q0 "$q0" --hold-position --steps 0 --quiet -o "$out/start.h5"
read -r x0 y0 <<< "$(get first-x "$out/start.h5")"
make_ref=("/usr/bin/python3" "$root/data/paper/comparison_volume/make_reference.py")
"${make_ref[@]}" "$out/reference.h5" "$x0" "$y0" "$leg" "$duration" "$major" "$minor" "$dt"
"${make_ref[@]}" "$out/reference-fast.h5" "$x0" "$y0" "$leg" "$(echo "$duration" | awk '{print $1 / 2}')" \
  "$major" "$minor" "$dt"

track=("$bin/manip-track" --robot "$robot" --priority nullspace --quiet)
for speed in nominal fast; do
  if [ "$speed" = nominal ]; then ref=$out/reference.h5 kx=$gain_x; else ref=$out/reference-fast.h5 kx=$gain_x_fast; fi
  echo "== $speed profile, K_x = $kx/s: ellipsoid tracking (Eq:ManipTrackSecTask) and volume maximisation"
  "${track[@]}" --q0 "$q0" --reference "$ref" --reference-run 0 --gain-x "$kx" --controller geometric \
    --gain-M "$gain_M" -o "$out/$speed-tracking.h5"
  "${track[@]}" --q0 "$q0" --reference "$ref" --reference-run 0 --gain-x "$kx" --controller volume \
    --gain-M "$alpha_volume" -o "$out/$speed-volume.h5"
done

echo "== nominal profile: compatibility index along the motion, one run per leg"
"${track[@]}" --q0 "$q0" --reference "$out/reference.h5" --reference-run 1 --gain-x "$gain_x" \
  --controller compatibility --direction 1,0 --gain-M "$alpha_compat" -o "$out/nominal-compatibility-1.h5"
"${track[@]}" --q0 "$(get last-q "$out/nominal-compatibility-1.h5")" --reference "$out/reference.h5" \
  --reference-run 2 --gain-x "$gain_x" --controller compatibility --direction 0,1 --gain-M "$alpha_compat" \
  -o "$out/nominal-compatibility-2.h5"

echo "== distances to the desired ellipsoids and position errors (runs' diagnostics)"
inputs=()
for f in nominal-tracking nominal-volume nominal-compatibility-1 nominal-compatibility-2 fast-tracking \
  fast-volume; do inputs+=("$f=$out/$f.h5"); done
"$bin/manip-compare" "${inputs[@]}" --format json -o "$out/compare.json"

echo "== figures and results.json"
/usr/bin/python3 "$root/scripts/paper/plot_comparison_volume.py" "$out"
cat "$out/table.md"
