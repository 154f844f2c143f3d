#!/usr/bin/env bash
# Runs the libFuzzer targets of tests/fuzz but the URDF loader's (see below) for a fixed time each, from a
# seed corpus copied from data/examples/, in the sanitizer tree of scripts/build-sanitize.sh (clang,
# AddressSanitizer + UBSan, assertions on; built first if needed, the same tree as the sanitizer unit tests).
# Exits non-zero on a crash, a sanitizer report or a leak (libFuzzer's exit code).
#   scripts/fuzz.sh [SECONDS_PER_TARGET]    default 20
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build-sanitize
seconds=${1:-20}

MANIP_TARGET=fuzz_targets "$root/scripts/build-sanitize.sh" "$build"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() {  # run TARGET SEED_GLOB [LIBFUZZER OPTIONS...]
  local target=$1 corpus=$work/$1 seeds=$2
  shift 2
  mkdir -p "$corpus"
  # shellcheck disable=SC2086  # the seed glob expands here
  cp $seeds "$corpus"/
  echo "fuzz.sh: $target for ${seconds}s" >&2
  (cd "$work" && "$build/tests/fuzz/$target" -max_total_time="$seconds" -max_len=8192 -print_final_stats=1 "$@" \
    "$corpus" 2>"$work/$target.log") || { tail -n 60 "$work/$target.log" >&2; exit 1; }
  grep -E "^(stat::number_of_executed_runs|Done)" "$work/$target.log" >&2 || true
}
run fuzz_model_reader "$root/data/examples/*.json"
run fuzz_csv_import "$root/data/examples/*.csv"
run fuzz_trajectory_reader "$root/data/examples/*.h5"
# fuzz_urdf_loader is built but not run here: within seconds it reaches a heap-buffer over-read inside
# TinyXML 2.6.2 (Debian's libtinyxml, under urdfdom 3.0's parseURDF; TiXmlBase::ReadName reads past the end
# of some malformed documents; found 2026-12-17), which is not ours to fix and which ASan's interceptor
# suppressions did not silence reliably; urdfdom also leaks on malformed documents. Run it by hand:
#   ASAN_OPTIONS=detect_leaks=0 build-sanitize/tests/fuzz/fuzz_urdf_loader -max_len=8192 CORPUS_DIR
echo "fuzz.sh: no crash, no sanitizer report" >&2
