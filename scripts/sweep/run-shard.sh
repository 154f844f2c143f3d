#!/usr/bin/env bash
# One shard of a sweep: scripts/sweep/run-shard.sh DIR K N TOOL ARGS... runs `TOOL ARGS... --shard K/N
# -o DIR/shard-K.h5` (creating DIR), the one place that names a shard's file. Used by parallel.sh (on
# every host) and slurm.sh (every array task).
set -euo pipefail
dir=$1 k=$2 n=$3
shift 3
mkdir -p "$dir"
exec "$@" --shard "$k/$n" -o "$dir/shard-$k.h5"
