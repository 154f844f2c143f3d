#!/usr/bin/env bash
# Builds and runs every test from nothing: installs packages, checks formatting, builds (Release, g++) and
# runs ctest, then builds the sanitizer tree (scripts/build-sanitize.sh: clang, AddressSanitizer +
# UndefinedBehaviorSanitizer at -O1 with assertions on) and runs the unit tests in it, then runs the fuzz
# targets of the same tree for a short fixed budget (scripts/fuzz.sh). Prints each stage's duration.
# Every test runs once: the Release tree holds the tools' and pipelines' tests and, of the unit suites, only
# test_release (-DMANIP_UNIT_TESTS=OFF: the allocation tests, which cannot count under the sanitizers, and
# the long EM property tests; tests/CMakeLists.txt), the sanitizer tree the other unit tests (issue 20: the
# Release tree no longer compiles them too).
#   scripts/test.sh            everything (what CI runs)
#   scripts/test.sh --quick    Release build with the unit tests, and ctest only
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
jobs=$(nproc)
# Unity batches (cmake/manip_unity.cmake) in both builds: fewer CPU seconds than file by file (the spd
# library 155 -> 106, learning 50 -> 38 at -O3; issue 20).
export MANIP_UNITY=ON

# stage NAME: prints the seconds since the previous stage (CI's log shows where its time goes).
last=$SECONDS
stage() {
  echo "test.sh: $1 took $((SECONDS - last)) s" >&2
  last=$SECONDS
}

"$root/scripts/install-deps.sh"
"$root/scripts/check-format.sh"
stage "packages and format check"

quick=OFF
[ "${1:-}" = "--quick" ] && quick=ON
"$root/scripts/build.sh" "$root/build" "-DMANIP_UNIT_TESTS=$quick"
ctest --test-dir "$root/build" --output-on-failure -j "$jobs"
stage "Release build and ctest"
if [ "$quick" = ON ]; then
  exit 0
fi

MANIP_TARGET="unit_tests fuzz_targets" "$root/scripts/build-sanitize.sh" "$root/build-sanitize"
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir "$root/build-sanitize" --output-on-failure -j "$jobs" -L unit
stage "sanitizer build and unit tests"

"$root/scripts/fuzz.sh"
stage "fuzzing"
