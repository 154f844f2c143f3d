#!/usr/bin/env bash
# Configures and builds the project: scripts/build.sh [BUILD_DIR] [extra cmake arguments...]
# BUILD_DIR defaults to build/; MANIP_TARGET="NAME..." builds those targets instead of all. Installs missing
# Debian packages first.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
shift || true
"$root/scripts/install-deps.sh"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
# shellcheck disable=SC2086  # MANIP_TARGET is a list of target names
cmake --build "$build" -j "$(nproc)" ${MANIP_TARGET:+--target $MANIP_TARGET}
