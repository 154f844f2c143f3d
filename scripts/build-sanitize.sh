#!/usr/bin/env bash
# Configures and builds the sanitizer tree: clang++ with AddressSanitizer + UndefinedBehaviorSanitizer, at
# -O1 -g1 with assertions on (Eigen's bounds and size checks included), and libFuzzer's coverage
# instrumentation in the libraries the fuzz targets parse with (tests/fuzz/CMakeLists.txt). One tree serves both the unit tests under the sanitizers
# (scripts/test.sh) and the fuzz targets (scripts/fuzz.sh), so CI compiles the libraries once for both;
# clang needs about 30% fewer CPU seconds than g++ here (tests/control/test_stack.cpp: 51 vs 74 s).
#   scripts/build-sanitize.sh [BUILD_DIR]     default build-sanitize/; MANIP_TARGET as in scripts/build.sh
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build-sanitize}
if [ -f "$build/CMakeCache.txt" ] && ! grep -q '^CMAKE_CXX_COMPILER:.*clang++' "$build/CMakeCache.txt"; then
  echo "build-sanitize.sh: $build was configured with another compiler than clang++; remove it first" >&2
  exit 2
fi
CC=clang CXX=clang++ "$root/scripts/build.sh" "$build" -DMANIP_SANITIZE=ON -DMANIP_BUILD_FUZZ=ON \
  -DMANIP_BUILD_BENCHMARKS=OFF -DMANIP_UNIT_TESTS=ON -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" -DCMAKE_CXX_FLAGS=
