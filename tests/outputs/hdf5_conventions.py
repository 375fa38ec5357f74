#!/usr/bin/python3
"""Every HDF5 file aggflow wrote under the given directories follows the conventions that h5py,
MDAnalysis, VMD's H5MD plugin and ParaView expect (docs/outputs.md):

  - every string attribute and string dataset is variable-length UTF-8 (h5py returns str for such
    attributes, bytes for fixed-length ones, which MDAnalysis then fails to match);
  - H5MD files: /h5md version [1, 1], author/name, creator/name and version; each particle group
    has box with dimension 3 and boundary (3 strings, 'none' or 'periodic'); every time-dependent
    element has step (integer) and time (float, unit) datasets as long as value, and value a unit
    where it has one.

    tests/outputs/hdf5_conventions.py DIR [DIR ...]
"""
import os
import sys

import h5py
import numpy as np


def string_problems(f):
    bad = []

    def check_type(what, tid):
        if isinstance(tid, h5py.h5t.TypeStringID):
            if not tid.is_variable_str():
                bad.append(f"{what}: fixed-length string")
            elif tid.get_cset() != h5py.h5t.CSET_UTF8:
                bad.append(f"{what}: not UTF-8")

    def visit(name, obj):
        for key in obj.attrs:
            check_type(f"{obj.name}@{key}", obj.attrs.get_id(key).get_type())
            v = obj.attrs[key]
            if isinstance(obj.attrs.get_id(key).get_type(), h5py.h5t.TypeStringID):
                vals = v.tolist() if isinstance(v, np.ndarray) else [v]
                if not all(isinstance(x, str) for x in vals):
                    bad.append(f"{obj.name}@{key}: h5py returns {type(vals[0]).__name__}, not str")
        if isinstance(obj, h5py.Dataset):
            check_type(obj.name, obj.id.get_type())

    visit("/", f)
    f.visititems(visit)
    return bad


def h5md_problems(f):
    bad = []
    if list(f["h5md"].attrs["version"]) != [1, 1]:
        bad.append("h5md@version is not [1, 1]")
    for g, keys in (("h5md/author", ["name"]), ("h5md/creator", ["name", "version"])):
        for k in keys:
            if g not in f or not isinstance(f[g].attrs.get(k), str) or not f[g].attrs[k]:
                bad.append(f"{g}@{k} missing or empty")
    for name, grp in f.get("particles", {}).items():
        box = grp.get("box")
        if box is None:
            bad.append(f"particles/{name}: no box")
            continue
        if int(box.attrs.get("dimension", 0)) != 3:
            bad.append(f"particles/{name}/box@dimension is not 3")
        b = list(box.attrs.get("boundary", []))
        if len(b) != 3 or any(x not in ("none", "periodic") for x in b):
            bad.append(f"particles/{name}/box@boundary is {b}")
        if "periodic" in b and "edges" not in box:
            bad.append(f"particles/{name}/box: periodic without edges")

    def elements(name, obj):
        if isinstance(obj, h5py.Group) and "value" in obj and isinstance(obj["value"], h5py.Dataset):
            for k in ("step", "time"):
                if k not in obj:
                    bad.append(f"{obj.name}: no {k}")
                    continue
                d = obj[k]
                if d.shape and d.shape[0] != obj["value"].shape[0]:
                    bad.append(f"{obj.name}/{k}: {d.shape[0]} entries for {obj['value'].shape[0]} values")
                if k == "step" and d.dtype.kind not in "iu":
                    bad.append(f"{obj.name}/step is not integer")
                if k == "time" and (d.dtype.kind != "f" or d.attrs.get("unit") != "s"):
                    bad.append(f"{obj.name}/time is not float in s")

    for top in ("particles", "observables", "connectivity"):
        if top in f:
            f[top].visititems(elements)
    return bad


def main():
    files = [os.path.join(r, n) for d in sys.argv[1:] for r, _, ns in os.walk(d) for n in ns if n.endswith(".h5")]
    if not files:
        sys.exit(f"no .h5 files under {sys.argv[1:]}")
    problems = []
    for p in sorted(files):
        with h5py.File(p, "r") as f:
            is_h5md = "h5md" in f
            found = string_problems(f) + (h5md_problems(f) if is_h5md else [])
        problems += [f"{p}: {x}" for x in found]
        print(f"{p}: {'H5MD, ' if is_h5md else ''}{'ok' if not found else f'{len(found)} problems'}")
    for x in problems:
        print(x)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
