#!/usr/bin/env bash
# Builds and runs every test from nothing: installs packages, checks formatting, builds (Release) and runs
# ctest, then builds and runs the unit tests once more under AddressSanitizer + UndefinedBehaviorSanitizer
# (at -O1 with assertions on, Eigen's bounds and size checks included: faster to build than -O3 and a
# stricter check), then runs the fuzz targets for a short fixed budget.
#   scripts/test.sh            everything (what CI runs)
#   scripts/test.sh --quick    Release build and ctest only
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
jobs=$(nproc)
# Unity batches (cmake/manip_unity.cmake) in all three builds: fewer CPU seconds than file by file (the spd
# library 155 -> 106, learning 50 -> 38 at -O3; issue 20).
export MANIP_UNITY=ON

"$root/scripts/install-deps.sh"
"$root/scripts/check-format.sh"

"$root/scripts/build.sh" "$root/build"
ctest --test-dir "$root/build" --output-on-failure -j "$jobs"

if [ "${1:-}" = "--quick" ]; then
  exit 0
fi

MANIP_TARGET=unit_tests "$root/scripts/build.sh" "$root/build-sanitize" -DMANIP_SANITIZE=ON \
  -DMANIP_BUILD_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1"
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir "$root/build-sanitize" --output-on-failure -j "$jobs" -L unit

if [ -x "$root/scripts/fuzz.sh" ]; then
  "$root/scripts/fuzz.sh"
fi
