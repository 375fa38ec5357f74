#!/usr/bin/env /usr/bin/python3
"""Outcome and <Df> of `overdamped` sweep cases against the explicit update's figures of issue 18
(at (Ff/p)max = 1e-9 N, five revolutions or to breakage, <Df> over the last revolution; measured
with configs/reference.yaml at 3e-9 s, stop_on_breakage). The inertia-free limit depends on (F*n,
F*t) only, so a sweep at another (Ff/p)max is compared on the same ratios. Prints a Markdown table.

    tools/compare_explicit_table.py SWEEP_DIR [SWEEP_DIR ...]
"""
import csv, json, os, sys

# issue 18's table: per aggregate 1-10, "B" = broke, else <Df> over the 5th revolution
EXPLICIT = {
    (1, 0.01): "B B 2.532 B 2.441 2.552 2.494 B B 2.506",
    (1, 0.1): "2.406 B 2.375 2.410 2.432 2.432 2.406 2.382 2.418 2.336",
    (1, 1): "B B 2.192 2.358 2.298 2.326 2.315 B 2.025 B",
    (1, 10): "B B B B 2.332 B B B B B",
    (10, 0.1): "2.361 2.412 2.355 2.417 2.422 2.434 2.426 2.360 2.386 2.331",
    (10, 1): "2.293 2.271 2.271 2.394 2.341 2.336 2.349 2.282 2.270 2.223",
    (10, 10): "2.324 2.257 2.286 2.354 2.345 2.334 2.327 2.276 2.276 2.228",
}

got = {}  # (fn, ft) -> aggregate -> [(ffp, result)]
for d in sys.argv[1:]:
    for r in csv.DictReader(open(os.path.join(d, "results.csv"))):
        j = json.load(open(os.path.join(d, "cases", r["case"], "summary.json")))
        revs = j.get("df_mean_per_revolution") or []
        key = (float(r["fn_ratio"]), float(r["ft_ratio"]))
        res = "B" if r["outcome"] == "broke" else (revs[-1], len(revs), j.get("steady"))
        got.setdefault(key, {}).setdefault(int(r["aggregate"]), []).append((float(r["ffp_max_N"]), res))
print("| F*n | F*t | aggregate | explicit (5 rev.) | overdamped: (Ff/p)max, ⟨Df⟩ last rev. (revolutions) or B |")
print("|---|---|---|---|---|")
agree = total = 0
for key, ex in EXPLICIT.items():
    exs = ex.split()
    for a in range(1, 11):
        if a not in got.get(key, {}):
            continue
        e = exs[a - 1]
        cells = []
        for ffp, o in got[key][a]:
            same = (o == "B") == (e == "B")
            agree += same
            total += 1
            c = "B" if o == "B" else f"{o[0]:.3f} ({o[1]}{'' if o[2] else ', cap'})"
            cells.append(f"{ffp:g}: {c}{'' if same else ' **differs**'}")
        print(f"| {key[0]:g} | {key[1]:g} | {a} | {e} | {'; '.join(cells)} |")
print(f"\nSame outcome in {agree} of {total} cases.")
low = [o for k, v in got.items() if k[0] < 1 for lst in v.values() for _, o in lst]
print(f"F*n < 1: {len(low)} cases, survivors: {sum(1 for o in low if o != 'B')}")
