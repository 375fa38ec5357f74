#!/usr/bin/python3
"""Every HDF5 file aggflow wrote under the given directories follows the H5MD 1.1 specification
and its units module where they apply, and the conventions h5py and MDAnalysis expect elsewhere
(docs/outputs.md):

  - strings: H5MD's author/name, creator/name and version and box/boundary fixed-length (as the
    specification says); every `unit` (of every file) and units/system variable-length ASCII (the
    units module),
    which h5py returns as str and MDAnalysis matches against its table (a fixed-length unit comes
    back as bytes: "time unit 'b's'' is not recognized"); every other string variable-length UTF-8;
  - H5MD files: /h5md version [1, 1], author/name, creator/name and version; each particle group
    has box with dimension 3 and boundary (3 strings, 'none' or 'periodic'); every time-dependent
    element has step (integer) and time (float, unit s) datasets as long as value; a connectivity
    element's particles_group is an object reference to a group of /particles.

    tests/outputs/hdf5_conventions.py DIR [DIR ...]
"""
import os
import sys

import h5py
import numpy as np


H5MD_FIXED = {("/h5md/author", "name"), ("/h5md/author", "email"), ("/h5md/creator", "name"),
              ("/h5md/creator", "version")}


def wanted_string(obj, key, is_h5md):
    """(variable length, charset) the specification asks of string attribute `key` of `obj`; a `unit`
    follows the units module in every file."""
    if is_h5md and ((obj.name, key) in H5MD_FIXED or (key == "boundary" and obj.name.endswith("/box"))):
        return False, h5py.h5t.CSET_ASCII
    if key == "unit" or (obj.name == "/h5md/modules/units" and key == "system"):
        return True, h5py.h5t.CSET_ASCII
    return True, h5py.h5t.CSET_UTF8


def string_problems(f, is_h5md):
    bad = []

    def check_type(what, tid, want):
        if not isinstance(tid, h5py.h5t.TypeStringID):
            return
        variable, cset = want
        if bool(tid.is_variable_str()) != variable:
            bad.append(f"{what}: {'fixed' if variable else 'variable'}-length string, the specification says "
                       f"{'variable' if variable else 'fixed'}-length")
        if tid.get_cset() != cset:
            bad.append(f"{what}: charset {tid.get_cset()}, expected {cset}")

    def visit(name, obj):
        for key in obj.attrs:
            tid = obj.attrs.get_id(key).get_type()
            want = wanted_string(obj, key, is_h5md)
            check_type(f"{obj.name}@{key}", tid, want)
            if isinstance(tid, h5py.h5t.TypeStringID) and want[0]:
                v = obj.attrs[key]
                vals = v.tolist() if isinstance(v, np.ndarray) else [v]
                if not all(isinstance(x, str) for x in vals):
                    bad.append(f"{obj.name}@{key}: h5py returns {type(vals[0]).__name__}, not str")
        if isinstance(obj, h5py.Dataset):
            check_type(obj.name, obj.id.get_type(), (True, h5py.h5t.CSET_UTF8))

    visit("/", f)
    f.visititems(visit)
    return bad


def text(v):
    return v.decode() if isinstance(v, bytes) else v


def h5md_problems(f):
    bad = []
    if list(f["h5md"].attrs["version"]) != [1, 1]:
        bad.append("h5md@version is not [1, 1]")
    for g, keys in (("h5md/author", ["name"]), ("h5md/creator", ["name", "version"])):
        for k in keys:
            if g not in f or not isinstance(text(f[g].attrs.get(k)), str) or not text(f[g].attrs[k]):
                bad.append(f"{g}@{k} missing or empty")
    for name, grp in f.get("particles", {}).items():
        box = grp.get("box")
        if box is None:
            bad.append(f"particles/{name}: no box")
            continue
        if int(box.attrs.get("dimension", 0)) != 3:
            bad.append(f"particles/{name}/box@dimension is not 3")
        b = [text(x) for x in box.attrs.get("boundary", [])]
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

    def particles_group(name, obj):
        if "particles_group" in obj.attrs:
            ref = obj.attrs["particles_group"]
            if not isinstance(ref, h5py.Reference) or not f[ref].name.startswith("/particles/"):
                bad.append(f"{obj.name}@particles_group is not an object reference to a /particles group")

    if "connectivity" in f:
        f["connectivity"].visititems(particles_group)
    return bad


def main():
    files = [os.path.join(r, n) for d in sys.argv[1:] for r, _, ns in os.walk(d) for n in ns if n.endswith(".h5")]
    if not files:
        sys.exit(f"no .h5 files under {sys.argv[1:]}")
    problems = []
    for p in sorted(files):
        with h5py.File(p, "r") as f:
            is_h5md = "h5md" in f
            found = string_problems(f, is_h5md) + (h5md_problems(f) if is_h5md else [])
        problems += [f"{p}: {x}" for x in found]
        print(f"{p}: {'H5MD, ' if is_h5md else ''}{'ok' if not found else f'{len(found)} problems'}")
    for x in problems:
        print(x)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
