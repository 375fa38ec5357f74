#!/usr/bin/python3
"""tools/aggflow_outputs.py reads a run and a sweep directory as aggflow wrote them.

    tests/outputs/outputs_module.py RUN_DIR SWEEP_DIR

RUN_DIR: a (shortened) reference run; SWEEP_DIR: the output of tests/data/outputs-sweep.yaml.
"""
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import aggflow_outputs as ao  # noqa: E402


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def main():
    run_dir, sweep_dir = sys.argv[1], sys.argv[2]
    run = ao.Run(run_dir)
    s, ts, t = run.summary, run.timeseries, run.trajectory
    check(s["n_particles"] == 50 and s["status"] == "completed", f"summary: {s.get('n_particles')}, {s.get('status')}")
    for c in ("time_s", "strain", "df", "rg_m", "n_clusters"):
        check(c in ts and len(ts[c]) == len(ts["time_s"]) > 1, f"timeseries column {c}")
    check(t.n_particles == 50 and t.n_frames == s["h5md"]["frames"], f"trajectory {t.n_particles} x {t.n_frames}")
    with h5py.File(os.path.join(run_dir, "trajectory.h5"), "r") as f:
        raw = np.array(f["particles/aggregate/position/value"])
        unit = f["particles/aggregate/position/value"].attrs["unit"]
    check(unit == "nm", f"position unit {unit!r}")
    check(np.allclose(t.position, raw * 1e-9, rtol=1e-15, atol=0), "positions in m = stored nm * 1e-9")
    check(np.allclose(t.radius, 1e-6, rtol=1e-12), f"radius {t.radius[:3]} m")
    check(t.time[-1] == s["simulated_time_s"] or abs(t.time[-1] - s["simulated_time_s"]) < 1e-12, "last frame time")
    rg_last = np.sqrt(((t.position[-1] - t.position[-1].mean(axis=0)) ** 2).sum(axis=1).mean())
    check(abs(t.observables["rg"][-1] - rg_last) < 1e-12 * rg_last, "observables/rg in m is Rg of the last frame")
    check(abs(ts["rg_m"][-1] - rg_last) < 1e-6 * rg_last, f"timeseries rg_m {ts['rg_m'][-1]} vs frame {rg_last}")
    check(len(t.bonds_at(0)) >= 49, "a connected aggregate of 50 has at least 49 bonds")
    check(t.creator.get("name") == "aggflow" and t.config["aggregate"]["type"] == "tunable_fractal", "creator, config")

    st = ao.Study(sweep_dir)
    check(st.kind == "sweep" and list(st.cases) == ["a01", "a02"], f"sweep cases {list(st.cases)}")
    rows = ao.result_rows(sweep_dir)
    check([r["case"] for r in rows] == ["a01", "a02"], "results.csv rows")
    check(list(st.results) == ["case", "aggregate", "ffp_max_N", "fn_ratio", "ft_ratio", "outcome", "mean_df",
                               "breakage_time_s", "df_before_breakage"], f"results columns {list(st.results)}")
    check(list(st.results["aggregate"]) == [1.0, 2.0] and list(st.results["outcome"]) == ["survived"] * 2, "results values")
    check(np.isnan(st.results["mean_df"]).all(), "mean_df empty (shorter than a revolution) -> NaN")
    for cid, case in st.cases.items():
        check(case.summary["status"] == "completed" and case.trajectory.n_frames == 5, f"{cid}: {case.trajectory.n_frames} frames")
        check(case.case["id"] == cid, f"{cid}: case.json")
    title = ao.run_title(os.path.join(sweep_dir, "cases", "a01"))
    check(title == "a01 (tests/data/outputs-sweep.yaml)", f"title {title!r}")
    check(not ao.display_path("/somewhere/else/run").startswith("/"), "no absolute path outside the repository")
    check(ao.si_factor("nm") == 1e-9 and ao.si_factor("m s-1") == 1.0 and ao.si_factor("kg m-3") == 1.0, "si_factor")
    print(f"aggflow_outputs: run {run.id}: {t.n_frames} frames x {t.n_particles} particles, "
          f"{len(ts['time_s'])} timeseries rows; sweep: {len(st.cases)} cases, results.csv {len(rows)} rows")
    return 0


if __name__ == "__main__":
    sys.exit(main())
