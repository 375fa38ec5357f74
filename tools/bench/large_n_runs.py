#!/usr/bin/env /usr/bin/python3
"""Cost of an `overdamped` run against N, free draining and rpy (studies/benchmarks/large-n.md).

    tools/bench/large_n_runs.py OUTDIR [--aggflow build/aggflow] [--cases SPEC,...] [--threads T]
                                [--table FILE.csv] [--figure FILE.png]

A case is FLOW:N:STRAIN[:DF] (default: the list below): a tunable_fractal aggregate of N spheres at
Df DF (default 2.3; seed 1), (F*n, F*t) = (10, 1), (Ff/p)max = 1e-10 N, run for STRAIN units of strain from
its generation (configs/reference-overdamped.yaml, no outputs, no steady test). Per case: wall and
CPU time (the child's user + system time), CPU time per unit of strain, internal steps per unit of
strain, CPU time per step and per sphere-step, Krylov iterations per Newton iteration, bond
formations, peak memory (summary.json peak_memory_MiB). A case already in OUTDIR (its
summary.json completed) is read, not run again. The figure draws CPU time per unit of strain
against N with the slopes N, N log N and N^2 through N = 200 of the shortest free-draining window.
"""
import argparse
import csv
import json
import math
import os
import resource
import subprocess
import sys
import time

DEFAULT = ["free_draining:50:1", "free_draining:200:1", "free_draining:1000:1", "free_draining:50:0.02",
           "free_draining:200:0.02", "free_draining:1000:0.02", "free_draining:5000:0.02", "free_draining:10000:0.02",
           "free_draining:5000:0.1", "rpy:50:1", "rpy:200:1", "rpy:50:0.2", "rpy:200:0.2", "rpy:1000:0.2",
           "free_draining:200:0.02:1.9", "free_draining:1000:0.02:1.9", "free_draining:5000:0.02:1.9",
           "free_draining:10000:0.02:1.9"]


def run_case(agg, root, out, flow, n, strain, threads, df):
    d = os.path.join(out, f"{flow}-n{n}-s{strain}" + ("" if df == 2.3 else f"-df{df}"))
    sj = os.path.join(d, "summary.json")
    cpu_file = os.path.join(d, "cpu_s.txt")
    if os.path.exists(sj) and os.path.exists(cpu_file):
        s = json.load(open(sj))
        if s.get("status") == "completed":
            return s, float(open(cpu_file).read()), s["wall_time_s"]
    cmd = [agg, "run", os.path.join(root, "configs/reference-overdamped.yaml"), "--quiet", "--out", d,
           "--set", "study.aggregate=null", "--set", f"aggregate.n={n}", "--set", f"aggregate.df_target={df}",
           "--set", "study.fn_ratio=10",
           "--set", "study.ft_ratio=1", "--set", f"flow.type={flow}", "--set", "run.until_steady=false",
           "--set", f"run.duration_strain={strain}", "--set", "outputs=[]", "--set", f"run.threads={threads}"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.time()
    subprocess.run(cmd, check=True)
    wall = time.time() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    open(cpu_file, "w").write(f"{cpu:.3f}\n")
    return json.load(open(sj)), cpu, wall


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("--aggflow", default=None)
    ap.add_argument("--cases", default=",".join(DEFAULT))
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--table", default=None)
    ap.add_argument("--figure", default=None)
    a = ap.parse_args()
    root = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
    agg = a.aggflow or os.path.join(root, "build", "aggflow")
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for spec in a.cases.split(","):
        flow, n, strain, *rest = spec.split(":")
        df = float(rest[0]) if rest else 2.3
        s, cpu, wall = run_case(agg, root, a.out, flow, int(n), float(strain), a.threads, df)
        o = s["overdamped"]
        st = max(o["internal_steps"], 1)
        rows.append(dict(flow=flow, n=int(n), strain=float(strain), df_target=df, threads=a.threads, wall_s=round(wall, 2),
                         cpu_s=round(cpu, 2), cpu_per_strain_s=round(cpu / float(strain), 3),
                         steps_per_strain=round(o["internal_steps"] / float(strain)),
                         cpu_per_step_ms=round(1e3 * cpu / st, 4),
                         cpu_per_sphere_step_us=round(1e6 * cpu / st / int(n), 3),
                         krylov_per_newton=round(o["krylov_iterations"] / max(o["newton_iterations"], 1), 2),
                         bond_formations=o["bond_formation_events"], max_order=o.get("max_order"),
                         peak_memory_MiB=round(s.get("peak_memory_MiB", float("nan")), 1),
                         df_initial=round(s["df_initial"], 4), df_final=round(s["df_final"], 4)))
        print(f"{spec}: {cpu:.1f} s CPU", file=sys.stderr)
    keys = list(rows[0].keys())
    print("| " + " | ".join(keys) + " |")
    print("|" + "---|" * len(keys))
    for r in rows:
        print("| " + " | ".join(str(r[k]) for k in keys) + " |")
    if a.table:
        with open(a.table, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=keys)
            w.writeheader()
            w.writerows(rows)
    if a.figure:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4.5))
        windows = sorted({(r["flow"], r["strain"], r["df_target"]) for r in rows})
        marks = {"free_draining": "o", "rpy": "s"}
        def key(r):
            return (r["flow"], r["strain"], r["df_target"])
        for flow, strain, df in windows:
            pts = sorted((r["n"], r["cpu_per_strain_s"]) for r in rows if key(r) == (flow, strain, df))
            ax.loglog(*zip(*pts), marks.get(flow, "x") + ("-" if df == 2.3 else "--"),
                      label=f"{flow}, Df {df:g}, first {strain:g} of strain")
        # slopes through the shortest free-draining window that has several N
        fd = [w for w in windows if w[0] == "free_draining" and w[2] == 2.3
              and sum(1 for r in rows if key(r) == w) > 1]
        if fd:
            w = min(fd, key=lambda w: w[1])
            # from N = 200 on: at N = 50 the start of a short window weighs more than the run
            pts = sorted((r["n"], r["cpu_per_strain_s"]) for r in rows if key(r) == w)
            n0, c0 = next((p for p in pts if p[0] >= 200), pts[0])
            ns = [n0, max(r["n"] for r in rows)]
            ax.loglog(ns, [c0 * x / n0 for x in ns], "k:", lw=1, label="N")
            ax.loglog(ns, [c0 * x * math.log(x) / (n0 * math.log(n0)) for x in ns], "k--", lw=1, label="N log N")
            ax.loglog(ns, [c0 * (x / n0) ** 2 for x in ns], "k-.", lw=1, label="N²")
        ax.set_xlabel("N (primary particles)")
        ax.set_ylabel("CPU time per unit of strain (s)")
        ax.set_title("overdamped, (F*n, F*t) = (10, 1)")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(a.figure, dpi=120)


if __name__ == "__main__":
    main()
