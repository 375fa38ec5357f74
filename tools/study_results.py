#!/usr/bin/env /usr/bin/python3
"""docs/study-results.md from an `aggflow sweep configs/sweep-study.yaml` directory (docs/studies.md).

    tools/study_results.py SWEEP_DIR [SWEEP_DIR ...] [--docs docs] [--note TEXT] [--append FILE]
                           [--merged NAME]

Runs tools/sweep_report.py on each sweep for its tables and plots (DOCS/study-results/<sweep>/),
then adds, over all of them,
(with --merged NAME, the sweeps are first joined into one, DOCS/study-results/NAME/: a grid run in
parts gets one set of tables and plots),
what the study's answer needs beyond them: per force-ratio row the outcome counts and the mean
<Df> of the survivors (the last completed revolution), how many reached the steady state and
after how many revolutions, and the cost: wall time per case (distribution) and in all.
"""
import argparse
import csv
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile


def merge(dirs, name, tmp):
    """One sweep directory joining several (their cases linked, results.csv and failures.csv joined)."""
    out = os.path.join(tmp, name)
    os.makedirs(os.path.join(out, "cases"))
    for fname in ("results.csv", "failures.csv"):
        header, body = None, []
        for d in dirs:
            p = os.path.join(d, fname)
            if not os.path.exists(p):
                continue
            lines = open(p).read().splitlines()
            if lines:
                header = header or lines[0]
                body += lines[1:]
        if header:
            open(os.path.join(out, fname), "w").write("\n".join([header] + body) + "\n")
    for d in dirs:
        for c in os.listdir(os.path.join(d, "cases")):
            os.symlink(os.path.abspath(os.path.join(d, "cases", c)), os.path.join(out, "cases", c))
    parts = " + ".join(os.path.basename(json.load(open(os.path.join(d, "sweep.json"))).get("sweep", d)) for d in dirs)
    json.dump({"sweep": f"{name} ({parts})", "cases": []}, open(os.path.join(out, "sweep.json"), "w"))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("sweep_dirs", nargs="+")
    ap.add_argument("--append", default=None, help="Markdown file appended to the page")
    ap.add_argument("--docs", default=os.path.join(os.path.dirname(__file__), "..", "docs"))
    ap.add_argument("--note", default="")
    ap.add_argument("--wall", type=float, default=None, help="wall time of the sweep, s (else the sum / jobs)")
    ap.add_argument("--merged", default=None, help="join the sweeps into one named sweep first")
    a = ap.parse_args()
    if a.merged:
        a.sweep_dirs = [merge(a.sweep_dirs, a.merged, tempfile.mkdtemp(prefix="study_results_"))]
    out = os.path.join(a.docs, "study-results")
    os.makedirs(out, exist_ok=True)
    rows = []
    for d in a.sweep_dirs:
        name = os.path.basename(os.path.normpath(d))
        subprocess.run([sys.executable, os.path.join(os.path.dirname(__file__), "sweep_report.py"), d,
                        "--out", os.path.join(out, name)], check=True)
        with open(os.path.join(d, "results.csv")) as f, open(os.path.join(out, name, "results.csv"), "w") as g:
            g.write(f.read())
        rows += [dict(r, _dir=d) for r in csv.DictReader(open(os.path.join(d, "results.csv")))]
    cases = []
    for r in rows:
        p = os.path.join(r["_dir"], "cases", r["case"], "summary.json")
        try:
            j = json.load(open(p))
        except OSError:
            continue
        od = j.get("overdamped", {})
        revs = j.get("df_mean_per_revolution") or []
        cases.append(dict(case=r["case"], agg=int(r["aggregate"]), fn=float(r["fn_ratio"]), ft=float(r["ft_ratio"]),
                          ffp=float(r["ffp_max_N"]), outcome=r["outcome"], wall=j.get("wall_time_s", 0.0),
                          steady=j.get("steady", False), revolutions=j.get("revolutions", 0.0), revs=revs,
                          steps=od.get("internal_steps", j.get("steps", 0)),
                          tb=j.get("breakage_time_s"), strain=j.get("strain", 0.0)))
    combos = sorted({(c["fn"], c["ft"]) for c in cases}, key=lambda k: (-k[0], -k[1]))
    md = ["# Study results: the 50-particle aggregates in shear, to steady state", ""]
    if a.note:
        md += [a.note, ""]
    n = len(cases)
    walls = sorted(c["wall"] for c in cases)
    total = sum(walls)
    md += [f"{n} cases of the grid of `configs/sweep-study.yaml` (free draining, integrator `overdamped`, "
           "`run.until_steady`, cap strain 150). Inertia-free: a case depends on (F*n, F*t) only, "
           "so the rows below pool the shear rates ((Ff/p)max) that give the same ratios.", ""]
    md += ["## Outcome and ⟨Df⟩ per force-ratio row", "",
           "| F*n | F*t | cases | broke | survived | steady | mean revolutions | survivors' ⟨Df⟩ (last revolution) | min–max |",
           "|---|---|---|---|---|---|---|---|---|"]
    for fn, ft in combos:
        cs = [c for c in cases if c["fn"] == fn and c["ft"] == ft]
        br = [c for c in cs if c["outcome"] == "broke"]
        sv = [c for c in cs if c["outcome"] != "broke"]
        last = [c["revs"][-1] for c in sv if c["revs"]]
        st = sum(1 for c in sv if c["steady"])
        mr = statistics.mean(c["revolutions"] for c in sv) if sv else float("nan")
        md.append(f"| {fn:g} | {ft:g} | {len(cs)} | {len(br)} | {len(sv)} | {st} | "
                  f"{mr:.1f} | {statistics.mean(last):.3f} | {min(last):.3f}–{max(last):.3f} |" if last else
                  f"| {fn:g} | {ft:g} | {len(cs)} | {len(br)} | {len(sv)} | {st} | – | – | – |")
    md += ["", "Per aggregate and per case, per sweep: " + ", ".join(
        f"[{os.path.basename(os.path.normpath(d))}](study-results/{os.path.basename(os.path.normpath(d))}/report.md) "
        f"([results.csv](study-results/{os.path.basename(os.path.normpath(d))}/results.csv))" for d in a.sweep_dirs), ""]
    md += ["## ⟨Df⟩ per revolution of the survivors", "",
           "| case | F*n | F*t | ⟨Df⟩ per revolution | steady |", "|---|---|---|---|---|"]
    for c in sorted(cases, key=lambda c: (-c["fn"], -c["ft"], c["agg"])):
        if c["outcome"] != "broke" and c["revs"]:
            md.append(f"| {c['case']} | {c['fn']:g} | {c['ft']:g} | " + ", ".join(f"{v:.3f}" for v in c["revs"]) +
                      f" | {'yes' if c['steady'] else 'no'} |")
    md += ["", "## Cost", ""]
    if walls:
        q = lambda f: walls[min(len(walls) - 1, int(f * (len(walls) - 1)))]
        md += [f"Wall time per case (s): median {q(0.5):.1f}, 90 % {q(0.9):.1f}, max {walls[-1]:.1f}; "
               f"sum {total:.0f} s ({total / 3600:.2f} core-hours)."]
        if a.wall:
            md += [f"Sweep wall time: {a.wall:.0f} s."]
        by = {}
        for c in cases:
            by.setdefault((c["fn"], c["ft"]), []).append(c["wall"])
        md += ["", "| F*n | F*t | mean wall per case, s | mean internal steps per unit strain |", "|---|---|---|---|"]
        for fn, ft in combos:
            cs = [c for c in cases if c["fn"] == fn and c["ft"] == ft]
            sps = [c["steps"] / c["strain"] for c in cs if c["strain"] > 0]
            md.append(f"| {fn:g} | {ft:g} | {statistics.mean(c['wall'] for c in cs):.1f} | "
                      f"{statistics.mean(sps):.0f} |" if sps else f"| {fn:g} | {ft:g} | – | – |")
    md += ["", "## Plots", ""]
    for d in a.sweep_dirs:
        nm = os.path.basename(os.path.normpath(d))
        md += [f"### {nm}", "", f"![Df(t) of every case](study-results/{nm}/df_t_grid.png)", "",
               f"![mean Df against F*t](study-results/{nm}/mean_df_vs_ft.png)", "",
               f"![mean Df against F*t/F*n](study-results/{nm}/mean_df_vs_ft_over_fn.png)", ""]
    if a.append:
        md += [open(a.append).read()]
    open(os.path.join(a.docs, "study-results.md"), "w").write("\n".join(md) + "\n")


if __name__ == "__main__":
    main()
