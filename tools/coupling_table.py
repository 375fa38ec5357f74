#!/usr/bin/env python3
"""The table of a coupling comparison over several aggregates (studies/coupling-ten).

    tools/coupling_table.py STUDY_DIR NAME=SWEEP_DIR [NAME=SWEEP_DIR ...]

Each SWEEP_DIR is the output of `aggflow sweep` of one coupling over the same aggregates (an axis
`study.aggregate`). The script reads every case's summary.json and writes, into STUDY_DIR:

  results.csv  one row per (aggregate, coupling): status, outcome, breakage strain, Df initial and
               before breakage, <Df> per completed revolution (df_rev1, df_rev2, ...), wall time, and
               for the resolved fluid the lattice steps, MLUPS and the lattice, IBM and DEM seconds
  table.md     the same as a Markdown table (one row per aggregate, one column group per coupling),
               with the outcome counts and the wall time per coupling

A case without a summary.json (not run yet, or running) is listed as `pending`.
"""
import csv
import json
import sys
from pathlib import Path


def load_cases(sweep_dir):
    """{aggregate: summary} of a sweep's cases (aggregate from the case's sets)."""
    out = {}
    cases = Path(sweep_dir) / "cases"
    for case in sorted(cases.iterdir()) if cases.is_dir() else []:
        spec = json.loads((case / "case.json").read_text()) if (case / "case.json").exists() else {}
        agg = spec.get("axes", {}).get("study.aggregate")
        if agg is None:
            continue
        summary = case / "summary.json"
        try:
            out[int(agg)] = json.loads(summary.read_text()) if summary.exists() else None
        except json.JSONDecodeError:
            out[int(agg)] = None  # being written
    return out


def row_of(agg, name, s, revolutions):
    r = {"aggregate": agg, "coupling": name}
    if not s:
        r["status"] = "pending"
        return r
    r["status"] = s.get("status", "")
    broke = bool(s.get("broke"))
    r["outcome"] = "broke" if broke else ("survived" if r["status"] == "completed" else r["status"])
    r["breakage_strain"] = s.get("breakage_strain") if broke else ""
    r["df_initial"] = s.get("df_initial", "")
    r["df_before_breakage"] = s.get("df_before_breakage") if broke else ""
    per_rev = s.get("df_mean_per_revolution") or []
    for k in range(revolutions):
        r[f"df_rev{k + 1}"] = per_rev[k] if k < len(per_rev) else ""
    r["strain"] = s.get("strain", "")
    r["wall_time_s"] = s.get("wall_time_s", "")
    timing = (s.get("ibm") or {}).get("timing_s") or {}
    r["lattice_steps"] = timing.get("lattice_steps", "")
    r["mlups"] = s.get("mlups", "")
    r["lattice_s"] = timing.get("lattice", "")
    r["ibm_s"] = timing.get("ibm", "")
    r["dem_s"] = timing.get("dem", "")
    return r


def fmt(v, digits=4):
    if v == "" or v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.{digits}f}"
    return str(v)


def main(argv):
    if len(argv) < 3 or any("=" not in a for a in argv[2:]):
        print(__doc__, file=sys.stderr)
        return 2
    study = Path(argv[1])
    couplings = [a.split("=", 1) for a in argv[2:]]
    data = {name: load_cases(d) for name, d in couplings}
    aggs = sorted({a for cases in data.values() for a in cases})
    revolutions = 3
    rows = [row_of(a, name, data[name].get(a), revolutions) for a in aggs for name, _ in couplings]
    cols = (["aggregate", "coupling", "status", "outcome", "breakage_strain", "df_initial", "df_before_breakage"]
            + [f"df_rev{k + 1}" for k in range(revolutions)]
            + ["strain", "wall_time_s", "lattice_steps", "mlups", "lattice_s", "ibm_s", "dem_s"])
    with open(study / "results.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in cols})

    names = [n for n, _ in couplings]
    lines = ["| aggregate | Df initial | " + " | ".join(f"{n}: outcome, <Df> per revolution" for n in names) + " |",
             "|---|---|" + "---|" * len(names)]
    by = {(r["aggregate"], r["coupling"]): r for r in rows}
    for a in aggs:
        cells = []
        df0 = ""
        for n in names:
            r = by[(a, n)]
            df0 = df0 or fmt(r.get("df_initial"))
            if r["status"] == "pending":
                cells.append("pending")
                continue
            revs = " / ".join(fmt(r.get(f"df_rev{k + 1}")) for k in range(revolutions) if r.get(f"df_rev{k + 1}") != "")
            if r["outcome"] == "broke":
                cells.append(f"broke at strain {fmt(r['breakage_strain'], 2)}" + (f"; {revs}" if revs else "")
                             + f"; Df before {fmt(r['df_before_breakage'])}")
            else:
                cells.append(f"{r['outcome']}; {revs}")
        lines.append(f"| {a} | {df0} | " + " | ".join(cells) + " |")
    lines.append("")
    lines.append("| coupling | survived | broke | pending | other | wall time, sum over cases |")
    lines.append("|---|---|---|---|---|---|")
    for n in names:
        rs = [by[(a, n)] for a in aggs]
        count = lambda o: sum(1 for r in rs if r.get("outcome", r["status"]) == o)
        other = len(rs) - count("survived") - count("broke") - count("pending")
        wall = sum(float(r["wall_time_s"]) for r in rs if r.get("wall_time_s") not in ("", None))
        lines.append(f"| {n} | {count('survived')} | {count('broke')} | {count('pending')} | {other} | {wall:.0f} s |")
    (study / "table.md").write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
