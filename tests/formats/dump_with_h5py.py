"""Prints a trajectory file as one JSON object, read with h5py + numpy only (no toolkit code):
{"attrs": {...}, "runs": {"0000": {"attrs": {...}, "datasets": {"t": {"shape": [N], "dtype": "float64",
"values": [...]}, ..., "diagnostics/distance": {...}}}}}. Used by test_formats to check that our files are
plain HDF5 that other tools read as specified (formats/README.md)."""
import json
import sys

import h5py
import numpy as np


def attrs(obj):
    out = {}
    for key, value in obj.attrs.items():
        if isinstance(value, np.ndarray):
            value = [v.decode() if isinstance(v, bytes) else v for v in value.tolist()]
        elif isinstance(value, np.integer):
            value = int(value)
        out[key] = value
    return out


def main(path):
    with h5py.File(path, "r") as f:
        result = {"attrs": attrs(f), "runs": {}}
        for name, run in f["runs"].items():
            datasets = {}

            def visit(key, obj):
                if isinstance(obj, h5py.Dataset):
                    data = obj[()]
                    datasets[key] = {"shape": list(data.shape), "dtype": str(data.dtype), "values": data.tolist()}

            run.visititems(visit)
            result["runs"][name] = {"attrs": attrs(run), "datasets": datasets}
    json.dump(result, sys.stdout)


if __name__ == "__main__":
    main(sys.argv[1])
