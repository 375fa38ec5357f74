#!/usr/bin/env /usr/bin/python3
"""Outcome and <Df> of `overdamped` sweep cases against the explicit update's figures
(at (Ff/p)max = 1e-9 N, five revolutions or to breakage, <Df> over the last revolution; measured
with configs/reference.yaml at 3e-9 s, stop_on_breakage). The inertia-free limit depends on (F*n,
F*t) only, so a sweep at another (Ff/p)max is compared on the same ratios. Prints a Markdown table
and, per label, the count of the same outcome and of survivors within 0.005 of the explicit <Df>.

    tools/compare_explicit_table.py SWEEP_DIR [SWEEP_DIR ...] [--label KEY]

Each cell is labelled with the case's (Ff/p)max, or with --label the value of another key of its
config (for example integrator.slip_time_rel, for a sweep with that axis). A broken case shows
its breakage strain. With --explicit-runs DIR (a sweep of the explicit update itself, such as
studies/work-precision/overdamped-vs-explicit/horizon-explicit.yaml) the explicit column shows that sweep's
breakage strains too, and each label counts the breakages on both sides within 5 % in strain.
With --explicit-from DIR the explicit column is that sweep's own (its outcome, its <Df> of the last
revolution, its breakage strains) instead of the table below, which was measured with the split
tangential law: a comparison under another law (studies/work-precision/overdamped-vs-explicit/two-spring-explicit.yaml).
"""
import argparse

import aggflow_outputs as ao  # tools/, next to this script

# The explicit update's table: per aggregate 1-10, "B" = broke, else <Df> over the 5th revolution
EXPLICIT = {
    (1, 0.01): "B B 2.532 B 2.441 2.552 2.494 B B 2.506",
    (1, 0.1): "2.406 B 2.375 2.410 2.432 2.432 2.406 2.382 2.418 2.336",
    (1, 1): "B B 2.192 2.358 2.298 2.326 2.315 B 2.025 B",
    (1, 10): "B B B B 2.332 B B B B B",
    (10, 0.1): "2.361 2.412 2.355 2.417 2.422 2.434 2.426 2.360 2.386 2.331",
    (10, 1): "2.293 2.271 2.271 2.394 2.341 2.336 2.349 2.282 2.270 2.223",
    (10, 10): "2.324 2.257 2.286 2.354 2.345 2.334 2.327 2.276 2.276 2.228",
}

ap = argparse.ArgumentParser()
ap.add_argument("sweep_dirs", nargs="+")
ap.add_argument("--label", default=None, help="config key whose value labels a cell (default: study.ffp_max_N)")
ap.add_argument("--explicit-runs", default=None, help="a sweep of the explicit update: its breakage strains")
ap.add_argument("--explicit-from", default=None,
                help="a sweep of the explicit update that replaces the table: its outcomes, <Df> and breakage strains")
a = ap.parse_args()
if a.explicit_from:
    a.explicit_runs = a.explicit_from
    table = {}
    for r in ao.result_rows(a.explicit_from):
        j = ao.case_summary(a.explicit_from, r["case"])
        revs = j.get("df_mean_per_revolution") or []
        table.setdefault((float(r["fn_ratio"]), float(r["ft_ratio"])), {})[int(r["aggregate"])] = (
            "B" if r["outcome"] == "broke" else f"{revs[-1]:.3f}")
    EXPLICIT = {k: " ".join(v.get(ag, "-") for ag in range(1, 11)) for k, v in sorted(table.items())}


def config_value(cfg, dotted):
    for part in dotted.split("."):
        cfg = cfg[part]
    return cfg


got = {}  # (fn, ft) -> aggregate -> [(label, result)]
for d in a.sweep_dirs:
    for r in ao.result_rows(d):
        j = ao.case_summary(d, r["case"])
        revs = j.get("df_mean_per_revolution") or []
        key = (float(r["fn_ratio"]), float(r["ft_ratio"]))
        if r["outcome"] != "broke" and not revs:
            continue  # a survivor without a completed revolution has no <Df> to compare
        res = ("B", j["strain"]) if r["outcome"] == "broke" else (revs[-1], len(revs), j.get("steady"))
        label = float(r["ffp_max_N"]) if not a.label else config_value(j["config"], a.label)
        got.setdefault(key, {}).setdefault(int(r["aggregate"]), []).append((label, res))
name = "(Ff/p)max" if not a.label else a.label
explicit_strain = {}  # (fn, ft, aggregate) -> breakage strain of the explicit run
if a.explicit_runs:
    for r in ao.result_rows(a.explicit_runs):
        if r["outcome"] == "broke":
            j = ao.case_summary(a.explicit_runs, r["case"])
            explicit_strain[(float(r["fn_ratio"]), float(r["ft_ratio"]), int(r["aggregate"]))] = j["strain"]


def show(label):
    """A label as the config writes it (true/false for a switch such as integrator.inertia)."""
    return str(label).lower() if isinstance(label, bool) else f"{label:g}"


print(f"| F*n | F*t | aggregate | explicit (5 rev.) | overdamped: {name}, ⟨Df⟩ last rev. (revolutions) or B (strain) |")
print("|---|---|---|---|---|")
agree, total, within, survivors, both_broke, strain_within = {}, {}, {}, {}, {}, {}
for key, ex in EXPLICIT.items():
    exs = ex.split()
    for ag in range(1, 11):
        if ag not in got.get(key, {}):
            continue
        e = exs[ag - 1]
        if e == "-":
            continue  # not run on the explicit side
        es = explicit_strain.get((key[0], key[1], ag))
        cells = []
        for label, o in got[key][ag]:
            same = (o[0] == "B") == (e == "B")
            agree[label] = agree.get(label, 0) + same
            total[label] = total.get(label, 0) + 1
            if o[0] != "B" and e != "B":
                survivors[label] = survivors.get(label, 0) + 1
                within[label] = within.get(label, 0) + (abs(o[0] - float(e)) <= 0.005)
            if o[0] == "B" and es is not None:
                both_broke[label] = both_broke.get(label, 0) + 1
                strain_within[label] = strain_within.get(label, 0) + (abs(o[1] - es) <= 0.05 * es)
            c = f"B ({o[1]:.1f})" if o[0] == "B" else f"{o[0]:.3f} ({o[1]}{'' if o[2] else ', cap'})"
            cells.append(f"{show(label)}: {c}{'' if same else ' **differs**'}")
        shown = f"B ({es:.1f})" if e == "B" and es is not None else e
        print(f"| {key[0]:g} | {key[1]:g} | {ag} | {shown} | {'; '.join(cells)} |")
print()
for label in total:
    print(f"{name} {show(label)}: the same outcome in {agree[label]} of {total[label]} cases; "
          f"{within.get(label, 0)} of {survivors.get(label, 0)} survivors on both sides within 0.005"
          + (f"; {strain_within.get(label, 0)} of {both_broke.get(label, 0)} breakages on both sides within 5 % in strain."
             if a.explicit_runs else "."))
low = [o for k, v in got.items() if k[0] < 1 for lst in v.values() for _, o in lst]
if low:
    print(f"F*n < 1: {len(low)} cases, survivors: {sum(1 for o in low if o[0] != 'B')}")
