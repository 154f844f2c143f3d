#!/usr/bin/env bash
# Reproduces the paper's experiments and writes one report (scripts/paper/README.md):
#   the C-shape transfer (scripts/transfer.sh) into OUT_ROOT/transfer, every scripts/paper/<name>.sh into
#   OUT_ROOT/<name>, each writing its results.json, then scripts/paper/report.py -> OUT_ROOT/report.md
#   (tables with the paper's published numbers beside ours, figures as PNG links, notes).
#
#   scripts/reproduce-paper.sh [OUT_ROOT]      (default out/paper)
#
# Builds once (scripts/build.sh, which installs missing packages) and passes MANIP_BIN to every script;
# set MANIP_BIN to use tools built elsewhere. A failing experiment does not stop the others: the report
# marks it, and the exit code is 1.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/out/paper}
source "$root/scripts/tools-bin.sh"
export MANIP_BIN
mkdir -p "$out"
timings=$out/timings.tsv
: > "$timings"
failed=0

# run NAME COMMAND...: runs one experiment, logging to OUT_ROOT/NAME.log, recording status and duration.
run() {
  local name=$1 start status ms
  shift
  echo "== $name"
  start=$(date +%s%N)
  if "$@" > "$out/$name.log" 2>&1; then status=ok; else status="failed (exit $?, see $name.log)"; failed=1; fi
  ms=$((($(date +%s%N) - start) / 1000000))
  printf '%s\t%s\t%d.%03d\n' "$name" "$status" $((ms / 1000)) $((ms % 1000)) >> "$timings"
  echo "   $status"
}

transfer() {  # (set -e does not act inside an if condition: chain with &&)
  "$root/scripts/transfer.sh" "$out/transfer" &&
    /usr/bin/python3 "$root/scripts/paper/report.py" transfer "$out/transfer"
}
run transfer transfer
for script in "$root"/scripts/paper/*.sh; do
  name=$(basename "$script" .sh)
  run "$name" "$script" "$out/$name"
done

/usr/bin/python3 "$root/scripts/paper/report.py" report "$out"
echo "report: $out/report.md"
exit "$failed"
