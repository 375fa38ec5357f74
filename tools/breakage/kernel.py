"""A campaign directory of `aggflow kernel` into kernel.csv and kernel.json (columns and keys:
docs/breakage-kernel.md "The kernel files").

Rates are per second at the campaign's material and fluid; exposures and breakage times come from
each run's summary.json in strain (G t) and are divided by G. Nothing that differs between two runs
of the same campaign (wall times, paths) goes into the files, so a resumed campaign writes them
byte for byte as an uninterrupted one.
"""
import csv
import io
import json
import math
import os
import sys

import numpy as np

from . import daughter, fits, survival

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import aggflow_outputs  # noqa: E402  (tools/aggflow_outputs.py: the one loader of aggflow outputs)

CSV_COLUMNS = ["N", "v_m3", "rg_m", "G_1_s", "fn_ratio", "ft_ratio", "runs", "breakups", "censored", "exposure_s",
               "exposure_strain", "rate_1_s", "rate_lo_1_s", "rate_hi_1_s", "rate_per_strain", "weibull_shape",
               "weibull_shape_lo", "weibull_shape_hi", "power_law_rate_1_s", "activated_rate_1_s",
               "fragments_per_breakup", "erosion_share"]


def _num(v):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return f"{float(v):.10g}"


def load_runs(out_dir):
    """Per case of campaign.json: its N, G, seed and summary (cases without a finished summary are
    left out and counted)."""
    with open(os.path.join(out_dir, "campaign.json")) as f:
        camp = json.load(f)
    runs, missing = [], 0
    for c in camp["cases"]:
        s = aggflow_outputs.load_summary(os.path.join(out_dir, "cases", c["id"]))
        if s.get("status") not in ("completed", "stopped"):
            missing += 1
            continue
        runs.append({**c, "summary": s})
    return camp, runs, missing


def build(out_dir):
    camp, runs, missing = load_runs(out_dir)
    rp = camp["material"]["radius_m"]
    groups, events = [], []
    broken_at_start = 0
    # the (N, G) points in the campaign's order (a size may have shear rates of its own)
    points = list(dict.fromkeys((c["N"], c["G_1_s"]) for c in camp["cases"]))
    for N, G in points:
        rs = [r for r in runs if r["N"] == N and r["G_1_s"] == G]
        rs_ok = []
        for r in rs:
            if r["summary"].get("morphology", {}).get("note"):  # split at its first sample: no exposure
                broken_at_start += 1
            else:
                rs_ok.append(r)
        if not rs_ok:
            continue
        strain = np.array([r["summary"]["exposure_strain"] for r in rs_ok], dtype=float)
        broke = np.array([bool(r["summary"]["broke"]) for r in rs_ok])
        ex = survival.exponential_rate(strain / G, broke)
        wb = survival.weibull_shape(strain, broke)
        km = survival.kaplan_meier(strain, broke)
        st = rs_ok[0]["summary"].get("study", {})
        ev = [{"N": N, "fragments": r["summary"]["fragments"]} for r in rs_ok if r["summary"]["broke"]]
        evs = daughter.events_from_fragments(ev)
        events.extend(evs)
        groups.append({
            "N": N, "v_m3": N * 4.0 / 3.0 * math.pi * rp ** 3,
            "rg_m": float(np.mean([r["summary"]["generator"]["rg_m"] for r in rs_ok])),
            "G_1_s": G, "fn_ratio": st.get("fn_ratio"), "ft_ratio": st.get("ft_ratio"),
            "runs": len(rs_ok), "breakups": ex["events"], "censored": len(rs_ok) - ex["events"],
            "exposure_s": ex["exposure"], "exposure_strain": float(strain.sum()),
            "rate_1_s": ex["rate"], "rate_lo_1_s": ex["lo"], "rate_hi_1_s": ex["hi"], "rate_per_strain": ex["rate"] / G,
            "weibull_shape": wb["shape"] if wb else None, "weibull_shape_lo": wb["lo"] if wb else None,
            "weibull_shape_hi": wb["hi"] if wb else None,
            "fragments_per_breakup": float(np.mean([len(s) for _, s in evs])) if evs else None,
            "erosion_share": float(np.mean([daughter.is_erosion(n, s) for n, s in evs])) if evs else None,
            "last_bond_modes": {m: sum(1 for r in rs_ok if r["summary"]["broke"]
                                       and r["summary"]["last_bond"]["mode"] == m)
                                for m in ("normal", "tangential", "undetermined")},
            "kaplan_meier_strain": km,
        })
    fit_in = [{"N": g["N"], "G": g["G_1_s"], "events": g["breakups"], "exposure": g["exposure_s"]} for g in groups]
    fitted = {}
    if sum(g["breakups"] for g in groups) > 0 and len(groups) >= 3:
        for name, fn in (("power_law", fits.fit_power_law), ("activated", fits.fit_activated)):
            try:
                fitted[name] = fn(fit_in)
            except (ValueError, np.linalg.LinAlgError) as e:
                fitted[name] = str(e)
    for g in groups:
        for name in ("power_law", "activated"):
            f = fitted.get(name)
            g[f"{name}_rate_1_s"] = float(f.rate(g["N"], g["G_1_s"])) if isinstance(f, fits.Fit) else None
    ok = [f for f in fitted.values() if isinstance(f, fits.Fit)]
    kernel = {
        "format": "aggflow breakage kernel 1",
        "units": {"v_m3": "m^3 (solid volume N 4/3 pi Rp^3)", "rg_m": "m", "G_1_s": "1/s", "rate_1_s": "1/s",
                  "exposure_s": "s", "exposure_strain": "1"},
        "campaign": {k: camp[k] for k in ("description", "material", "fluid", "flow", "df_target", "sizes",
                                          "shear_rates_1_s", "realisations", "points", "cap") if k in camp},
        "runs_finished": len(runs), "runs_missing": missing, "runs_broken_at_start": broken_at_start,
        "groups": groups,
        "fits": {n: (f.as_dict() if isinstance(f, fits.Fit) else {"error": f}) for n, f in fitted.items()},
        "aic": fits.compare(ok) if ok else [],
        "daughter": daughter.fit(events) if events else None,
    }
    return kernel


def write(out_dir):
    k = build(out_dir)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for g in k["groups"]:
        w.writerow([_num(g[c]) for c in CSV_COLUMNS])
    _atomic(os.path.join(out_dir, "kernel.csv"), buf.getvalue())
    _atomic(os.path.join(out_dir, "kernel.json"), json.dumps(_finite(k), indent=1, allow_nan=False, default=_json_default) + "\n")
    return k


def _finite(o):
    """Non-finite numbers (an unbounded interval) as null: strict JSON has no Infinity."""
    if isinstance(o, dict):
        return {str(k): _finite(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_finite(v) for v in o]
    if isinstance(o, (float, np.floating)):
        return float(o) if math.isfinite(o) else None
    return o


def _json_default(o):
    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, np.floating):
        return float(o)
    raise TypeError(type(o))


def _atomic(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def markdown(k):
    """The kernel as Markdown tables (docs/breakage-kernel.md shows one)."""
    f = lambda v, fmt="{:.3g}": "–" if v is None else fmt.format(v)
    out = ["| N | G (1/s) | F*n | runs | broke | λ (1/s) [95 %] | λ/G | Weibull k [95 %] | modes n/t |",
           "|---|---|---|---|---|---|---|---|---|"]
    for g in k["groups"]:
        m = g["last_bond_modes"]
        wk = "–" if g["weibull_shape"] is None else f"{g['weibull_shape']:.2f} [{g['weibull_shape_lo']:.2f}, {g['weibull_shape_hi']:.2f}]"
        out.append(f"| {g['N']} | {g['G_1_s']:.4g} | {f(g['fn_ratio'])} | {g['runs']} | {g['breakups']} | "
                   f"{f(g['rate_1_s'])} [{f(g['rate_lo_1_s'])}, {f(g['rate_hi_1_s'])}] | {f(g['rate_per_strain'])} | {wk} | "
                   f"{m['normal']}/{m['tangential']} |")
    out += ["", "| form | parameter | estimate [95 %] | log L | AIC | determined |", "|---|---|---|---|---|---|"]
    for name, fit in k["fits"].items():
        if "error" in fit:
            out.append(f"| {name} | – | {fit['error']} | | | no |")
            continue
        for p, v in fit["parameters"].items():
            if p.startswith("log"):
                continue
            out.append(f"| {name} | {p} | {f(v, '{:.4g}')} [{f(fit['lo'][p], '{:.4g}')}, {f(fit['hi'][p], '{:.4g}')}] | "
                       f"{fit['loglik']:.2f} | {fit['aic']:.2f} | {'yes' if fit['determined'] else 'no'} |")
    d = k.get("daughter")
    if d:
        out += ["", f"Daughters: {d['events']} breakups, {d['fragments_per_event']:.3f} fragments per breakup, "
                f"erosion {d['erosion_events']} ({100 * d['erosion_share']:.0f} %)."]
        if d["fit"]:
            m = d["fit"]["moments"]
            out.append(f"Fit: nu = {d['fit']['nu']:.3f}, alpha = {d['fit']['alpha']:.3f}; moments M0 = {m['M0']:.4f}, "
                       f"M1 = {m['M1']:.16f}, M2 = {m['M2']:.4f} (measured: M2 = {d['moments_empirical']['M2']:.4f}).")
        e = d["table"]["y_edges"]
        out += ["", "| y = v/v' | " + " | ".join(f"{e[i]:.1f}–{e[i + 1]:.1f}" for i in range(len(e) - 1)) + " |",
                "|---|" + "---|" * (len(e) - 1)]
        for key, row in d["table"]["by_parent_N"].items():
            out.append(f"| N = {key} ({row['events']}) | " + " | ".join(f"{v:.2f}" for v in row["density"]) + " |")
    return "\n".join(out) + "\n"
