#!/usr/bin/env /usr/bin/python3
"""Report of an `aggflow sweep` directory (docs/studies.md).

    tools/sweep_report.py SWEEP_DIR [--out DIR]

Reads SWEEP_DIR/results.csv, failures.csv, sweep.json and cases/<id>/{summary.json,timeseries.csv}
and writes into SWEEP_DIR/report/ (or --out):

  report.md                       the tables below, in Markdown
  table_outcome.csv               one row per force-ratio combination, one column per aggregate:
                                  <Df> over the last revolution if the aggregate survived
                                  ("Df_end=..." if the run was shorter than one revolution),
                                  "broke@<t> s" if it broke
  table_df_before_breakage.csv    the same grid: Df just before breakage (empty if it survived)
  df_t_grid.png                   Df against strain for every case, one small plot each
                                  (rows: combinations, columns: aggregates; broken cases in red)
  mean_df_vs_ft.png               <Df> (survivors) and Df before breakage (broken) against F*t
  mean_df_vs_ft_over_fn.png       the same against F*t/F*n

Needs numpy and matplotlib for the plots (the tables are written without them).
"""
import argparse
import csv
import math
import os
import sys

import aggflow_outputs as ao  # tools/, next to this script


def num(s):
    try:
        v = float(s)
        return v if math.isfinite(v) else None
    except (TypeError, ValueError):
        return None


def fmt(v, digits=4):
    return "" if v is None else f"{v:.{digits}g}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep_dir")
    ap.add_argument("--out", help="report directory (default SWEEP_DIR/report)")
    a = ap.parse_args()
    d = a.sweep_dir
    out = a.out or os.path.join(d, "report")
    os.makedirs(out, exist_ok=True)
    rows = ao.result_rows(d)
    failures = ao.result_rows(d, "failures.csv")
    if not rows and not failures:
        sys.exit(f"sweep_report.py: no results in {d}/results.csv")
    try:
        study = ao.Study(d)
    except FileNotFoundError:
        study = None
    cases_meta = {c["id"]: c for c in study.meta.get("cases", [])} if study else {}

    # Per case: the row, its summary (df_initial, df_final, time...) and the axes besides the study's.
    study_axes = {"study.aggregate", "study.ffp_max_N", "study.fn_ratio", "study.ft_ratio", "study.fn_max_N", "study.ft_max_N"}
    cases = []
    for r in rows:
        s = ao.load_summary(os.path.join(d, "cases", ao.case_run_id(r)))
        other = {k: v for k, v in cases_meta.get(r["case"], {}).get("axes", {}).items() if k not in study_axes}
        c = dict(
            id=r["case"],
            run_id=ao.case_run_id(r),
            agg=r["aggregate"],
            ffp=num(r["ffp_max_N"]),
            fn=num(r["fn_ratio"]),
            ft=num(r["ft_ratio"]),
            broke=r["outcome"] == "broke",
            mean_df=num(r["mean_df"]),
            t_break=num(r["breakage_time_s"]),
            df_before=num(r["df_before_breakage"]),
            df_final=s.get("df_final"),
            df_initial=s.get("df_initial"),
            strain=s.get("strain"),
            wall=s.get("wall_time_s"),
            steps=s.get("steps"),
            shear_rate=s.get("study", {}).get("shear_rate_1_s"),
            other=", ".join(f"{k.split('.')[-1]}={v}" for k, v in sorted(other.items())),
        )
        cases.append(c)

    def combo(c):
        return (c["fn"] or 0, c["ft"] or 0, c["ffp"] or 0, c["other"])

    def combo_label(k):
        fn, ft, ffp, other = k
        s = f"F*n={fmt(fn)} F*t={fmt(ft)} (Ff/p)max={fmt(ffp)} N"
        return s + (f" [{other}]" if other else "")

    combos = sorted({combo(c) for c in cases})
    aggs = sorted({c["agg"] for c in cases}, key=lambda x: (num(x) is None, num(x) or 0, x))
    grid = {(combo(c), c["agg"]): c for c in cases}
    short_runs = any((not c["broke"]) and c["mean_df"] is None for c in cases)

    def outcome_cell(c, md):
        if c is None:
            return ""
        if c["broke"]:
            return ("**broke** " if md else "broke@") + (f"{c['t_break']:.3g} s" if c["t_break"] is not None else "")
        if c["mean_df"] is not None:
            return f"{c['mean_df']:.3f}"
        return (f"Df_end={c['df_final']:.3f}" if c["df_final"] is not None else "survived") + ("†" if md else "")

    def before_cell(c):
        return "" if c is None or not c["broke"] else fmt(c["df_before"], 4)

    hdr = ["F*n", "F*t", "ffp_max_N"] + (["other"] if any(k[3] for k in combos) else [])
    with open(os.path.join(out, "table_outcome.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(hdr + [f"aggregate_{g}" for g in aggs] + ["broken_fraction"])
        for k in combos:
            cs = [grid.get((k, g)) for g in aggs]
            n = [c for c in cs if c is not None]
            w.writerow([fmt(k[0]), fmt(k[1]), fmt(k[2])] + ([k[3]] if "other" in hdr else []) +
                       [outcome_cell(c, False) for c in cs] + [fmt(sum(c["broke"] for c in n) / max(1, len(n)), 3)])
    with open(os.path.join(out, "table_df_before_breakage.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(hdr + [f"aggregate_{g}" for g in aggs])
        for k in combos:
            w.writerow([fmt(k[0]), fmt(k[1]), fmt(k[2])] + ([k[3]] if "other" in hdr else []) +
                       [before_cell(grid.get((k, g))) for g in aggs])

    def md_table(cell):
        head = "| " + " | ".join(hdr) + " | " + " | ".join(f"a{g}" for g in aggs) + " |\n"
        head += "|" + "---|" * (len(hdr) + len(aggs)) + "\n"
        body = ""
        for k in combos:
            body += "| " + " | ".join([fmt(k[0]), fmt(k[1]), fmt(k[2])] + ([k[3]] if "other" in hdr else [])) + " | "
            body += " | ".join(cell(grid.get((k, g))) for g in aggs) + " |\n"
        return head + body

    n_broke = sum(c["broke"] for c in cases)
    walls = [c["wall"] for c in cases if c["wall"] is not None]
    title = ao.display_path(study.meta["sweep"]) if study and study.meta.get("sweep") else ao.display_path(d)
    md = [f"# Sweep report: {title}\n"]
    md.append(f"{len(cases)} finished cases ({n_broke} broke, {len(cases) - n_broke} survived), "
              f"{len(failures)} failed; total run wall time {sum(walls):.1f} s "
              f"(mean {sum(walls) / max(1, len(walls)):.2f} s per case, summed over cases).\n")
    md.append("## Outcome per case\n")
    md.append("Cell: ⟨Df⟩ over the last revolution if the aggregate survived, **broke** and the breakage time "
              "if it broke" + ("; † the run was shorter than one revolution (strain 4π), so ⟨Df⟩ is undefined and "
                               "the cell shows Df at the end of the run" if short_runs else "") + ".\n")
    md.append(md_table(lambda c: outcome_cell(c, True)))
    md.append("\n## Df just before breakage (broken cases)\n")
    md.append(md_table(before_cell))
    if failures:
        md.append("\n## Failed cases (not in results.csv)\n")
        md.append("| case | status | exit code | reason |\n|---|---|---|---|\n")
        for r in failures:
            md.append(f"| {r['case']} | {r['status']} | {r['exit_code']} | {r['reason']} |\n")
    md.append("\n## Plots\n\n![Df(t) of every case](df_t_grid.png)\n\n![mean Df against F*t](mean_df_vs_ft.png)\n\n"
              "![mean Df against F*t/F*n](mean_df_vs_ft_over_fn.png)\n")
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(x.rstrip("\n") for x in md) + "\n")

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np  # noqa: F401 (the plots need it: checked here, used by the loader)
    except ImportError as e:
        print(f"sweep_report.py: {e}; tables written, plots skipped", file=sys.stderr)
        return 2

    # Df(t) of every case: rows = combinations, columns = aggregates.
    nr, nc = len(combos), len(aggs)
    fig, axes = plt.subplots(nr, nc, figsize=(1.9 * nc + 1.6, 1.25 * nr + 0.8), sharex=True, sharey=True, squeeze=False)
    for i, k in enumerate(combos):
        for j, g in enumerate(aggs):
            ax = axes[i][j]
            c = grid.get((k, g))
            ax.tick_params(labelsize=6)
            ax.ticklabel_format(axis="y", useOffset=False)
            if c is None:
                ax.set_axis_off()
                continue
            try:
                ts = ao.load_timeseries(os.path.join(d, "cases", c["run_id"]))
                ax.plot(ts["strain"], ts["df"], lw=0.8, color="tab:red" if c["broke"] else "tab:blue")
            except (OSError, KeyError):
                pass
            if c["broke"] and c["t_break"] is not None and c["shear_rate"]:
                ax.axvline(c["t_break"] * c["shear_rate"], color="tab:red", lw=0.5, ls="--")
            ax.axhline(c["df_initial"] or 2.3, color="0.6", lw=0.5, ls=":")
            if i == 0:
                ax.set_title(f"aggregate {g}", fontsize=7)
            if j == 0:
                ax.set_ylabel(f"F*n={fmt(k[0])}\nF*t={fmt(k[1])}" + (f"\nFfp={fmt(k[2], 2)}" if len({x[2] for x in combos}) > 1 else ""),
                              fontsize=6, rotation=0, ha="right", va="center")
    for ax in axes[-1]:
        ax.set_xlabel("strain", fontsize=7)
    fig.suptitle("Df against strain\n(blue: survived, red: broke, dashed: breakage; dotted: initial Df)", fontsize=8)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    fig.savefig(os.path.join(out, "df_t_grid.png"), dpi=110)
    plt.close(fig)

    # Mean Df against F*t and against F*t/F*n.
    def scatter(xkey, xlabel, fname):
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        fns = sorted({c["fn"] for c in cases if c["fn"] is not None})
        cmap = plt.get_cmap("viridis")
        for n_i, fn in enumerate(fns):
            col = cmap(n_i / max(1, len(fns) - 1))
            sv = [c for c in cases if c["fn"] == fn and not c["broke"]]
            br = [c for c in cases if c["fn"] == fn and c["broke"] and c["df_before"] is not None]
            ysv = [c["mean_df"] if c["mean_df"] is not None else c["df_final"] for c in sv]
            xs = [xkey(c) for c in sv]
            ok = [(x, y) for x, y in zip(xs, ysv) if x is not None and y is not None]
            if ok:
                ax.scatter(*zip(*ok), color=col, s=22, label=f"F*n={fmt(fn)} survived")
                # mean over aggregates at each x
                byx = {}
                for x, y in ok:
                    byx.setdefault(x, []).append(y)
                xm = sorted(byx)
                ax.plot(xm, [sum(byx[x]) / len(byx[x]) for x in xm], color=col, lw=1)
            okb = [(xkey(c), c["df_before"]) for c in br if xkey(c) is not None]
            if okb:
                ax.scatter(*zip(*okb), color=col, marker="x", s=22, label=f"F*n={fmt(fn)} broke (Df before)")
        di = [c["df_initial"] for c in cases if c["df_initial"] is not None]
        if di:
            ax.axhline(sum(di) / len(di), color="0.5", ls=":", lw=1, label="initial Df (mean)")
        ax.set_xscale("log")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("⟨Df⟩ last revolution" + (" (Df at end where the run is shorter)" if short_runs else ""))
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=6, ncol=2)
        fig.tight_layout()
        fig.savefig(os.path.join(out, fname), dpi=120)
        plt.close(fig)

    scatter(lambda c: c["ft"], "F*t = (Ft)max / (Ff/p)max", "mean_df_vs_ft.png")
    scatter(lambda c: (c["ft"] / c["fn"]) if c["ft"] and c["fn"] else None, "F*t / F*n = (Ft)max / (Fn)max",
            "mean_df_vs_ft_over_fn.png")
    print(f"sweep_report.py: wrote {out}/report.md, tables (CSV) and plots (PNG)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
