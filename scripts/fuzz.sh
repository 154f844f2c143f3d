#!/usr/bin/env bash
# Runs the libFuzzer targets of tests/fuzz for a fixed time each, from a seed corpus copied from data/examples/
# (data/robots/ for the URDF loader), in the sanitizer tree of scripts/build-sanitize.sh (clang,
# AddressSanitizer + UBSan, assertions on; built first if needed, the same tree as the sanitizer unit tests).
# Exits non-zero on a crash, a sanitizer report or a leak (libFuzzer's exit code), but for a report inside
# Debian's TinyXML or HDF5 under our readers (third_party below).
#   scripts/fuzz.sh [SECONDS_PER_TARGET]    default 20; MANIP_FUZZ_TARGETS="NAME..." runs only those targets
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build-sanitize
seconds=${1:-20}

MANIP_TARGET=fuzz_targets "$root/scripts/build-sanitize.sh" "$build"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
artifacts=$root/out/fuzz
mkdir -p "$artifacts"
# Leaks inside urdfdom and HDF5 on malformed input are theirs (tests/fuzz/lsan.supp); ours still fail.
export LSAN_OPTIONS=suppressions=$root/tests/fuzz/lsan.supp
# third_party LOG: true if LOG's sanitizer report, timeout or out-of-memory lies inside one of Debian's
# parsers under our readers, TinyXML or HDF5: the stack below the first frame in libtinyxml or libhdf5
# holds no frame of this repository (only the sanitizer's interceptors, libFuzzer's handlers and inlined
# libstdc++). Found and not ours to fix:
# - TinyXML 2.6.2 (under urdfdom 3.0's parseURDF) reads past the end of some malformed documents in
#   TiXmlBase::ReadName (in CI's 20 s on 2026-12-17, three times in 10 minutes on 2026-12-24; the input
#   alone does not reproduce it, the over-read depends on the heap around it); ASan's interceptor
#   suppressions did not silence it reliably.
# - HDF5 1.10 copies a corrupted length in H5HG_read (a variable-length string attribute of a damaged
#   file: memcpy-param-overlap, found within 100 runs on 2026-12-24), loops in H5HG__protect on another
#   (a timeout, within 50 runs), and allocates beyond 2 GB on a third (out-of-memory).
third_party() {
  awk -v root="$root/" '
    /ERROR: (AddressSanitizer|libFuzzer: (timeout|out-of-memory))/ { report = 1; next }
    report && /^ +#[0-9]+ / {
      if ($0 ~ /lib(tinyxml|hdf5[a-z_]*)\.so/) { found = 1; exit }
      frame = $0
      sub(/\([^()]*\+0x[0-9a-f]+\)/, "", frame)  # the module of a frame without source (an interceptor)
      if (index(frame, root) > 0) { exit }
    }
    END { exit found ? 0 : 1 }' "$1"
}
third_party_reports=0
run() {  # run TARGET SEED_GLOB [LIBFUZZER OPTIONS...]: fuzzes TARGET for $seconds s in all
  local target=$1 corpus=$work/$1 seeds=$2 start=$SECONDS left
  shift 2
  case " ${MANIP_FUZZ_TARGETS:-$target} " in *" $target "*) ;; *) return 0 ;; esac
  mkdir -p "$corpus"
  # shellcheck disable=SC2086  # the seed glob expands here
  cp $seeds "$corpus"/
  echo "fuzz.sh: $target for ${seconds}s" >&2
  # A report inside TinyXML or HDF5 is printed and the fuzzing goes on for the time left, from the corpus
  # so far.
  while left=$((seconds - (SECONDS - start))) && [ "$left" -gt 0 ]; do
    # No -max_len: libFuzzer takes the largest seed's size, so that no seed is cut (the HDF5 seeds are
    # 12 KB; at 8192 the trajectory reader saw only truncated files, coverage 59 edges instead of 2100).
    # An input that runs longer than 10 s is a finding (-timeout), and findings are kept in out/fuzz/.
    if (cd "$work" && "$build/tests/fuzz/$target" -max_total_time="$left" -timeout=10 -print_final_stats=1 \
      -artifact_prefix="$artifacts/$target-" "$@" "$corpus" 2>"$work/$target.log"); then
      break
    elif third_party "$work/$target.log"; then
      echo "fuzz.sh: $target: a report inside TinyXML or HDF5 (third party, see third_party), going on:" >&2
      grep -m1 -E "^SUMMARY" "$work/$target.log" >&2 || true
      third_party_reports=$((third_party_reports + 1))
      rm -f "$artifacts/$target"-crash-*
    else
      tail -n 60 "$work/$target.log" >&2
      echo "fuzz.sh: $target: the input is in $artifacts/" >&2
      exit 1
    fi
  done
  grep -E "^(stat::number_of_executed_runs|Done)" "$work/$target.log" >&2 || true
}
run fuzz_model_reader "$root/data/examples/*.json"
run fuzz_csv_import "$root/data/examples/*.csv"
run fuzz_trajectory_reader "$root/data/examples/*.h5"
run fuzz_urdf_loader "$root/data/robots/*.urdf"
echo "fuzz.sh: no crash, sanitizer report or timeout in our code ($third_party_reports inside TinyXML or HDF5)" >&2
