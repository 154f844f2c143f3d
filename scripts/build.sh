#!/usr/bin/env bash
# Configures and builds the project: scripts/build.sh [BUILD_DIR] [extra cmake arguments...]
# BUILD_DIR defaults to build/; MANIP_TARGET="NAME..." builds those targets instead of all; MANIP_UNITY=ON
# compiles in unity batches (cmake/manip_unity.cmake; scripts/test.sh does), OFF file by file. Unset, a new
# BUILD_DIR gets OFF and an existing one keeps its setting (a pipeline script run after scripts/test.sh
# does not reconfigure the tree and rebuild it file by file).
# A new BUILD_DIR gets the Ninja generator (it compiles a target's files while the libraries it links are
# still being built, which keeps both cores busy); an existing one keeps its generator. Installs missing
# Debian packages first.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
shift || true
"$root/scripts/install-deps.sh"
generator=()
unity=()
[ -f "$build/CMakeCache.txt" ] || { generator=(-G Ninja); unity=(-DMANIP_UNITY=OFF); }
[ -z "${MANIP_UNITY:-}" ] || unity=("-DMANIP_UNITY=$MANIP_UNITY")
cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release "${unity[@]}" "$@" >/dev/null
# shellcheck disable=SC2086  # MANIP_TARGET is a list of target names
cmake --build "$build" -j "$(nproc)" ${MANIP_TARGET:+--target $MANIP_TARGET}
