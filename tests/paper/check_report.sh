#!/usr/bin/env bash
# check_report.sh REPORT_PY OUT_ROOT: assembles OUT_ROOT/report.md from the smoke tests' outputs and checks
# that it has every experiment's title and table, and that every figure it links exists.
set -euo pipefail
report=$1 root=$2
rm -f "$root/report.md" "$root/timings.tsv"
/usr/bin/python3 "$report" report "$root"
/usr/bin/python3 - "$root" <<'PY'
import json, os, re, sys
root = sys.argv[1]
text = open(os.path.join(root, "report.md")).read()
names = [d for d in os.listdir(root) if os.path.exists(os.path.join(root, d, "results.json"))]
assert len(names) >= 4, names
for name in names:
    results = json.load(open(os.path.join(root, name, "results.json")))
    assert "## " + results["title"] in text, results["title"]
    for table in results["tables"]:
        assert "**" + table["caption"] + "**" in text, table["caption"]
links = re.findall(r"!\[[^]]*\]\(([^)]+)\)", text)
assert len(links) >= len(names), links
missing = [l for l in links if not os.path.getsize(os.path.join(root, l)) > 0]
assert not missing, missing
print("report.md: %d experiments, %d figures" % (len(names), len(links)))
PY
