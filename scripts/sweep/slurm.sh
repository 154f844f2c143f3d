#!/usr/bin/env bash
# A sweep on Slurm: the cases of one manip-track batch in N shards as a job array (sbatch --array=1-N, one
# shard per task), and a merge job (manip-merge) that runs when every task succeeded
# (--dependency=afterok). Prints the two job ids.
#
#   scripts/sweep/slurm.sh -n 64 -o /shared/all.h5 -- --config /shared/sweep.json
#   scripts/sweep/slurm.sh -n 8 -o all.h5 -A '--partition=short --time=10' -w -- --robot ... --q0-file q0.csv
#
# Options before `--` (the rest are manip-track's, without --shard and -o):
#   -n N        shards = array tasks (required)
#   -o FILE     merged output (required); the shards go to .sweep-NAME-JOB/ beside it, removed by the merge
#   -c CPUS     CPUs per task (sbatch --cpus-per-task; default 1), passed to manip-track as --threads
#   -A ARGS     more sbatch arguments for both jobs (one string, split on spaces)
#   -w          wait until the merge job ends (sbatch --wait) and exit with its status
# The output's folder, the inputs and this checkout must be on a file system the nodes share; MANIP_BIN
# names the tools' folder (default: build/tools, built first). Task logs: .sweep-NAME-JOB/slurm-%a.out.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
shards="" output="" cpus=1 extra="" wait=0
usage() { sed -n '2,19p' "$0" >&2; exit 2; }
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
  case $1 in
    -n) shards=$2; shift 2 ;;
    -o) output=$2; shift 2 ;;
    -c) cpus=$2; shift 2 ;;
    -A) extra=$2; shift 2 ;;
    -w) wait=1; shift ;;
    *) echo "slurm.sh: unknown option '$1'" >&2; usage ;;
  esac
done
[ "${1:-}" = "--" ] || usage
shift
[ -n "$output" ] || { echo "slurm.sh: -o FILE is required" >&2; exit 2; }
[[ $shards =~ ^[1-9][0-9]*$ ]] || { echo "slurm.sh: -n: expected a number of shards >= 1, got '$shards'" >&2; exit 2; }
command -v sbatch >/dev/null || { echo "slurm.sh: sbatch is not installed (Debian: slurm-client)" >&2; exit 2; }
# shellcheck source=scripts/tools-bin.sh
source "$root/scripts/tools-bin.sh"  # bin: the tools (built first unless MANIP_BIN is set)
bin=$(cd "$bin" && pwd)

out_dir=$(cd "$(dirname "$output")" && pwd)
output=$out_dir/$(basename "$output")
dir=$out_dir/.sweep-$(basename "$output")-$$
mkdir -p "$dir"
# shellcheck disable=SC2206  # -A is a list of sbatch arguments
sbatch_args=($extra)
quoted=$(printf ' %q' "$@")
array=$(sbatch --parsable --job-name=manip-sweep --array="1-$shards" --cpus-per-task="$cpus" \
  --output="$dir/slurm-%a.out" --chdir="$PWD" "${sbatch_args[@]}" \
  --wrap="$(printf '%q' "$root/scripts/sweep/run-shard.sh") $(printf '%q' "$dir") \$SLURM_ARRAY_TASK_ID $shards $(printf '%q' "$bin/manip-track")$quoted --threads $cpus")
array=${array%%;*}
files=""
for k in $(seq 1 "$shards"); do files+=" $(printf '%q' "$dir/shard-$k.h5")"; done
wait_args=()
[ "$wait" -eq 0 ] || wait_args=(--wait)
echo "slurm.sh: array job $array ($shards shards)" >&2
status=0
merge=$(sbatch --parsable --job-name=manip-merge --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --output="$dir/merge.out" --chdir="$PWD" "${sbatch_args[@]}" "${wait_args[@]}" \
  --wrap="$(printf '%q' "$bin/manip-merge")$files -o $(printf '%q' "$output") && rm -r $(printf '%q' "$dir")") ||
  status=$?
echo "slurm.sh: merge job ${merge%%;*} -> $output" >&2
echo "$array ${merge%%;*}"
exit "$status"
