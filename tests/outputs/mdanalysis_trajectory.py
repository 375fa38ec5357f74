#!/usr/bin/python3
"""MDAnalysis opens an aggflow trajectory as a user would, and finds what aggflow wrote.

    tests/outputs/mdanalysis_trajectory.py RUN_DIR

RUN_DIR: the output of `aggflow run configs/reference.yaml` (shortened). Checks, against
summary.json and the file read with h5py: particle count, number of frames, the time of every
frame and every position (MDAnalysis converts nm to Angstrom and s to ps).
"""
import json
import os
import sys
import warnings

import h5py
import numpy as np

warnings.simplefilter("ignore")  # MDAnalysis' own deprecation warnings on import
try:
    import MDAnalysis
except ImportError:
    sys.exit("MDAnalysis is not installed: tools/install-deps.sh installs python3-mdanalysis")


def open_universe(path, n_atoms):
    """The issue's call; MDAnalysis before 2.8 (Debian 12 ships 2.4.2) infers no topology from a file
    named .h5 nor from a particle group not named 'trajectory', so there the particle count is given
    (the H5MD reader, units and all, is the same either way)."""
    try:
        return MDAnalysis.Universe(path, format="H5MD"), "Universe(path, format='H5MD')"
    except (ValueError, KeyError) as e:
        if "valid topology format" not in str(e) and "'trajectory'" not in str(e):
            raise
    return (MDAnalysis.Universe(path, format="H5MD", topology_format="MINIMAL", n_atoms=n_atoms),
            "Universe(path, format='H5MD', topology_format='MINIMAL', n_atoms=N)")


def main():
    run = sys.argv[1]
    path = os.path.join(run, "trajectory.h5")
    with open(os.path.join(run, "summary.json")) as f:
        summary = json.load(f)
    u, call = open_universe(path, summary["n_particles"])  # default unit conversion, as users open it
    with h5py.File(path, "r") as f:
        pos = f["particles/aggregate/position"]
        x_nm, t_s = np.array(pos["value"]), np.array(pos["time"])
        assert pos["value"].attrs["unit"] == "nm" and pos["time"].attrs["unit"] == "s", "units are str, nm and s"
    n, frames = summary["n_particles"], summary["h5md"]["frames"]
    assert len(u.atoms) == n, f"MDAnalysis: {len(u.atoms)} particles, summary.json: {n}"
    assert u.trajectory.n_frames == frames == len(t_s), f"frames: MDAnalysis {u.trajectory.n_frames}, summary {frames}, file {len(t_s)}"
    assert frames >= 3, f"the test run should write several frames, got {frames}"
    assert u.trajectory.units == {"time": "s", "length": "nm", "velocity": "m/s", "force": None}, u.trajectory.units
    worst = 0.0
    for k, ts in enumerate(u.trajectory):
        # MDAnalysis' units: ps and Angstrom; positions as float32
        assert abs(ts.time - t_s[k] * 1e12) <= 1e-9 * max(1.0, t_s[k] * 1e12), (k, ts.time, t_s[k])
        err = np.abs(ts.positions - x_nm[k] * 10.0).max() / np.abs(x_nm[k] * 10.0).max()
        worst = max(worst, err)
        assert err < 1e-6, f"frame {k}: positions differ by {err:.3g} (relative)"
    assert abs(u.trajectory[-1].time * 1e-12 - summary["simulated_time_s"]) <= 1e-9 * summary["simulated_time_s"], \
        (u.trajectory[-1].time, summary["simulated_time_s"])
    print(f"MDAnalysis {MDAnalysis.__version__}, {call}: {n} particles, {frames} frames, last t = {t_s[-1]:.6g} s, "
          f"positions equal to {worst:.2g} (relative; MDAnalysis keeps float32)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
