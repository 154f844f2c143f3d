#!/usr/bin/python3
"""task_file_copy.py IN OUT STEPS: copies a task file (formats/README.md, "Task file") to OUT with its
model paths made absolute (they are relative to the file's folder) and, if STEPS > 0, simulation.steps
set to STEPS (the paper scripts' reduced size for the smoke tests). The input is never modified."""
import json
import os
import sys


def absolute(path, folder):
    return path if path.startswith("planar:") or os.path.isabs(path) else os.path.normpath(
        os.path.join(folder, path))


def main(src, dst, steps):
    folder = os.path.dirname(os.path.abspath(src))
    with open(src) as f:
        doc = json.load(f)
    if "robot" in doc:
        doc["robot"] = absolute(doc["robot"], folder)
    for r in doc.get("robots", []):
        r["model"] = absolute(r["model"], folder)
    if steps > 0:
        doc.setdefault("simulation", {})["steps"] = steps
    tmp = dst + ".tmp"
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=1)
    os.replace(tmp, dst)


if __name__ == "__main__":
    if len(sys.argv) != 4:
        raise SystemExit(__doc__)
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]))
