#!/usr/bin/env /usr/bin/python3
"""Plot of an `aggflow compare` directory (docs/studies.md).

    tools/compare_report.py COMPARE_DIR

Reads COMPARE_DIR/compare.json and cases/<variant>/{summary.json,timeseries.csv}; writes
COMPARE_DIR/df_t.png: the Df(t) curves of every variant overlaid (top: Df against strain; bottom:
the radius of gyration), breakage marked. The tables (comparison.md, comparison.csv) are written by
`aggflow compare` itself. Needs numpy and matplotlib.
"""
import os
import sys

import aggflow_outputs as ao  # tools/, next to this script


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    study = ao.Study(d)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np
    except ImportError as e:
        sys.exit(f"compare_report.py: {e}")
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for i, v in enumerate(study.meta["variants"]):
        run = study.cases[v["variant"]]
        try:
            data = run.timeseries
        except (OSError, ValueError):
            continue
        if "strain" not in data:
            continue
        s = run.summary
        label = v["variant"] + ("" if v["state"] == "done" else f" ({v['state']})")
        if s.get("df_mean_last_rotation") is not None:
            label += f", ⟨Df⟩={s['df_mean_last_rotation']:.3f}"
        line, = a1.plot(np.atleast_1d(data["strain"]), np.atleast_1d(data["df"]), lw=1.2, ls=["-", "--", "-.", ":"][i % 4],
                        label=label)
        a2.plot(np.atleast_1d(data["strain"]), np.atleast_1d(data["rg_m"]) * 1e6, lw=1.2, ls=["-", "--", "-.", ":"][i % 4],
                color=line.get_color())
        if s.get("broke") and s.get("breakage_time_s") is not None:
            g = s.get("study", {}).get("shear_rate_1_s")
            if g:
                a1.axvline(s["breakage_time_s"] * g, color=line.get_color(), lw=0.8, ls=":")
    a1.ticklabel_format(axis="y", useOffset=False)
    a2.ticklabel_format(axis="y", useOffset=False)
    a1.set_ylabel("Df")
    a1.grid(alpha=0.3)
    a1.legend(fontsize=8)
    a1.set_title(f"aggflow compare: {ao.display_path(study.meta['compare'])}", fontsize=10)
    a2.set_ylabel("Rg (µm)")
    a2.set_xlabel("strain")
    a2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "df_t.png"), dpi=120)
    print(f"compare_report.py: wrote {d}/df_t.png", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
