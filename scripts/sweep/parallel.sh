#!/usr/bin/env bash
# A sweep on GNU parallel: the cases of one manip-track batch in N shards, run as N jobs on the local
# cores or other hosts, then joined by manip-merge into the file one run of the whole batch writes.
#
#   scripts/sweep/parallel.sh -n 8 -o all.h5 -- --config sweep.json --threads 1
#   scripts/sweep/parallel.sh -n 32 -S 8/node1 -S 8/node2 -b q0.csv -o all.h5 -- --robot ... --q0-file q0.csv
#
# Options before `--` (the rest are manip-track's, without --shard and -o):
#   -n N         shards (default: the number of local cores)
#   -o FILE      merged output (required)
#   -j JOBS      jobs at once per host (default: its cores); give manip-track --threads 1 when JOBS = cores
#   -S LOGIN     run on this host too (GNU parallel --sshlogin, e.g. 4/user@node1, ':' the local host);
#                repeatable. Remote hosts need this checkout (the tools, run-shard.sh) at the same path;
#                shard files come back with --return, inputs go with -b
#   -b FILE      send FILE to the remote hosts (GNU parallel --basefile; its path relative to here), repeatable
#   -k           keep the shard files (in .sweep-NAME/ beside the output)
# MANIP_BIN names the tools' folder (default: build/tools, built first). Shards are written to a folder
# beside the output and removed after a successful merge; a failed shard stops the sweep (exit 1), and
# nothing is written to the output.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
shards=$(nproc) output="" jobs="" keep=0
logins=() basefiles=()
usage() { sed -n '2,22p' "$0" >&2; exit 2; }
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
  case $1 in
    -n) shards=$2; shift 2 ;;
    -o) output=$2; shift 2 ;;
    -j) jobs=$2; shift 2 ;;
    -S) logins+=(--sshlogin "$2"); shift 2 ;;
    -b) basefiles+=(--basefile "$2"); shift 2 ;;
    -k) keep=1; shift ;;
    *) echo "parallel.sh: unknown option '$1'" >&2; usage ;;
  esac
done
[ "${1:-}" = "--" ] || usage
shift
[ -n "$output" ] || { echo "parallel.sh: -o FILE is required" >&2; exit 2; }
[[ $shards =~ ^[1-9][0-9]*$ ]] || { echo "parallel.sh: -n: expected a number of shards >= 1, got '$shards'" >&2; exit 2; }
command -v parallel >/dev/null || { echo "parallel.sh: GNU parallel is not installed (Debian: parallel)" >&2; exit 2; }
# shellcheck source=scripts/tools-bin.sh
source "$root/scripts/tools-bin.sh"  # bin: the tools (built first unless MANIP_BIN is set)

out_dir=$(cd "$(dirname "$output")" && pwd)
dir=$out_dir/.sweep-$(basename "$output")-$$
remote=()
[ ${#logins[@]} -eq 0 ] || remote=("${logins[@]}" "${basefiles[@]}" --return "$dir/shard-{}.h5" --cleanup)
status=0
parallel --will-cite --halt now,fail=1 -q ${jobs:+-j "$jobs"} "${remote[@]}" \
  "$root/scripts/sweep/run-shard.sh" "$dir" {} "$shards" "$bin/manip-track" "$@" \
  ::: $(seq 1 "$shards") || status=$?
if [ "$status" -eq 0 ]; then
  files=()
  for k in $(seq 1 "$shards"); do files+=("$dir/shard-$k.h5"); done
  "$bin/manip-merge" "${files[@]}" -o "$output" || status=$?
fi
[ "$keep" -eq 1 ] || rm -rf "$dir"
exit "$status"
