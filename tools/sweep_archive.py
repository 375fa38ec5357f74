#!/usr/bin/env python3
"""Keep a long sweep's finished cases in the repository, so that the campaign resumes on another
machine or checkout (docs/studies.md, "Resume").

    tools/sweep_archive.py save    RUN_DIR ARCHIVE_DIR   # finished cases: case.json + summary.json
    tools/sweep_archive.py restore ARCHIVE_DIR RUN_DIR   # back into a sweep's output directory

`aggflow sweep` counts a case as finished when its cases/<id>/case.json holds the overrides the
sweep gives it and its summary.json a finished status; those two files are all `save` keeps (a few
kB per case; timeseries.csv and trajectories stay behind). `restore` never overwrites a case the run
directory already holds. Rerunning the sweep into RUN_DIR then runs only what is missing.
"""
import json
import os
import shutil
import sys

DONE = {"completed", "stopped"}
KEEP = ("case.json", "summary.json")


def finished(case_dir):
    try:
        with open(os.path.join(case_dir, "summary.json")) as f:
            s = json.load(f)
    except (OSError, ValueError):
        return False
    return s.get("status") in DONE and os.path.exists(os.path.join(case_dir, "case.json"))


def copy_cases(src_root, dst_root, overwrite):
    src, dst = os.path.join(src_root, "cases"), os.path.join(dst_root, "cases")
    if not os.path.isdir(src):
        sys.exit(f"sweep_archive.py: {src}: no cases/ folder (not a sweep output or archive)")
    n = 0
    for cid in sorted(os.listdir(src)):
        if not finished(os.path.join(src, cid)):
            continue
        out = os.path.join(dst, cid)
        if not overwrite and os.path.exists(os.path.join(out, "summary.json")):
            continue
        os.makedirs(out, exist_ok=True)
        for name in KEEP:
            shutil.copy2(os.path.join(src, cid, name), os.path.join(out, name))
        n += 1
    return n


def main(argv):
    if len(argv) != 4 or argv[1] not in ("save", "restore"):
        sys.exit(__doc__)
    mode, a, b = argv[1:]
    n = copy_cases(a, b, overwrite=(mode == "save"))
    print(f"sweep_archive.py: {mode}: {n} finished cases {a} -> {b}")


if __name__ == "__main__":
    main(sys.argv)
