"""Prints a trajectory file as one JSON object, read with h5py + numpy only (no toolkit code):
{"attrs": {...}, "runs": {"0000": {"attrs": {...}, "datasets": {"t": {"shape": [N], "dtype": "float64",
"values": [...]}, ..., "diagnostics/distance": {...}}}}}; a version 2 file has "batch": {"datasets": {"t":
{"shape": [R, N], ..., "units", "chunks", "compression", "shuffle"}, "run_attributes/label": {"values":
[...]}, ...}} instead of "runs". Used by test_formats to check that our files are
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


def batch(group):
    datasets = {}

    def visit(key, obj):
        if not isinstance(obj, h5py.Dataset):
            return
        if obj.dtype.kind in "OS":
            datasets[key] = {"values": [v.decode() if isinstance(v, bytes) else v for v in obj[()].tolist()]}
            return
        data = obj[()]
        datasets[key] = {"shape": list(data.shape), "dtype": str(data.dtype), "values": data.tolist(),
                         "units": obj.attrs.get("units"), "chunks": list(obj.chunks or []),
                         "compression": obj.compression, "shuffle": bool(obj.shuffle)}

    group.visititems(visit)
    return {"datasets": datasets}


def main(path):
    with h5py.File(path, "r") as f:
        if "batch" in f:
            json.dump({"attrs": attrs(f), "batch": batch(f["batch"])}, sys.stdout)
            return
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
