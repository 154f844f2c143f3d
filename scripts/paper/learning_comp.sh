#!/usr/bin/env bash
# Paper, "Importance of geometry-awareness / Learning" (Fig:LearningComp): a 1-state GMM of one
# demonstration that follows a geodesic of SPD(2), learned on the SPD manifold (Eq:SPD_GMM, GMR by
# Eq:SPD_GMRmean with the covariance transported as Eq:SPD_GMRpt) and by the Euclidean baseline on the
# Cholesky factors (M = L L^T), both regressed beyond the demonstrated time range; the distance of each
# profile to the true (extended) geodesic.
#
#   scripts/paper/learning_comp.sh [OUT_DIR]        (default out/paper/learning_comp)
#
# The paper does not print its demonstration; data/paper/learning_comp/make_demo.py writes one (see its
# README.md). Builds first (scripts/build.sh); set MANIP_BIN to use tools built elsewhere.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:-$root/out/paper/learning_comp}
source "$root/scripts/tools-bin.sh"  # bin: the tools (built first unless MANIP_BIN is set)
mkdir -p "$out"
rm -f "$out"/*.h5 "$out"/*.json "$out"/*.md "$out"/*.png

# Demonstration: t in [0, 1] s, 51 samples. Regression: the demonstrated range, and [-0.5, 1.5] s (half a
# demonstration of extrapolation on either side), 101 samples.
demo_grid=(0 1 51)
wide_grid=(-0.5 1.5 101)

echo "== demonstration: a geodesic of SPD(2) (data/paper/learning_comp/make_demo.py)"
/usr/bin/python3 "$root/data/paper/learning_comp/make_demo.py" "$out" "$(IFS=:; echo "${demo_grid[*]}")" \
  "$(IFS=:; echo "${wide_grid[*]}")" "$(IFS=:; echo "${demo_grid[*]}")"
mv "$out/truth-1.h5" "$out/truth-wide.h5"
mv "$out/truth-2.h5" "$out/truth-demo.h5"

echo "== 1-state GMMs: on time x SPD(2) (geometry-aware) and on time x Cholesky entries (Euclidean)"
"$bin/manip-fit" "$out/demo.h5" --channel M -K 1 --quiet -o "$out/model-spd.json" \
  --summary json > "$out/fit-spd.json"
"$bin/manip-fit" "$out/demo.h5" --channel M -K 1 --baseline cholesky --quiet -o "$out/model-cholesky.json" \
  --summary json > "$out/fit-cholesky.json"

echo "== GMR over the demonstrated range and beyond it (extrapolation)"
for model in spd cholesky; do
  "$bin/manip-regress" "$out/model-$model.json" --quiet -o "$out/gmr-$model-demo.h5" \
    --start "${demo_grid[0]}" --stop "${demo_grid[1]}" --count "${demo_grid[2]}"
  "$bin/manip-regress" "$out/model-$model.json" --quiet -o "$out/gmr-$model-wide.h5" \
    --start "${wide_grid[0]}" --stop "${wide_grid[1]}" --count "${wide_grid[2]}" \
    --summary json > "$out/regress-$model-wide.json"
done

echo "== distance to the true geodesic (first and last sample of each grid)"
"$bin/manip-compare" geometry-aware="$out/gmr-spd-demo.h5" cholesky="$out/gmr-cholesky-demo.h5" \
  --reference "$out/truth-demo.h5" --format json -o "$out/compare-demo.json"
"$bin/manip-compare" geometry-aware="$out/gmr-spd-wide.h5" cholesky="$out/gmr-cholesky-wide.h5" \
  --reference "$out/truth-wide.h5" --format json -o "$out/compare-wide.json"

echo "== figures and results.json"
/usr/bin/python3 "$root/scripts/paper/plot_learning_comp.py" "$out"
cat "$out/table.md"
