#!/usr/bin/env bash
# smoke.sh SCRIPT OUT_DIR CHECK: runs an experiment script (MANIP_BIN and STEPS from the environment)
# into OUT_DIR, then CHECK (a Python script) on OUT_DIR/results.json; fails if either fails.
set -euo pipefail
script=$1 out=$2 check=$3
rm -rf "$out"
mkdir -p "$(dirname "$out")"
"$script" "$out" > "$out.log" 2>&1 || { cat "$out.log"; echo "smoke.sh: $script failed" >&2; exit 1; }
/usr/bin/python3 "$check" "$out/results.json"
