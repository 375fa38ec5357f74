"""Figures of a breakage kernel (docs/breakage-kernel.md, "Figures"), from kernel.json alone.

- survival.png: the Kaplan-Meier survival S(strain) of every (N, G), a panel per N, with
  Greenwood's 95 % band; runs that reach the cap whole keep S above zero at the cap.
- rate.png: the breakage rate per unit strain, lambda / G, against G, a curve per N: the
  exponential estimate with its exact 95 % interval (points with no breakup as the interval's upper
  end, open markers) and the two fitted closed forms, b = A G^a N^c and
  b = A G exp(-(G0 N^q / G)^p), evaluated from their parameters.
"""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
import numpy as np  # noqa: E402


def _cap_strain(kernel):
    cap = kernel["campaign"].get("cap", {})
    return cap.get("strain")


def survival_figure(kernel, path):
    sizes = sorted({g["N"] for g in kernel["groups"]})
    fig, axes = plt.subplots(1, len(sizes), figsize=(4.2 * len(sizes), 3.6), sharey=True, squeeze=False)
    cap = _cap_strain(kernel)
    for ax, N in zip(axes[0], sizes):
        groups = [g for g in kernel["groups"] if g["N"] == N]
        colours = plt.cm.viridis(np.linspace(0, 0.9, len(groups)))
        for g, c in zip(groups, colours):
            km = g["kaplan_meier_strain"]
            end = cap if cap else (km["time"][-1] if km["time"] else 1.0)
            t = np.concatenate(([0.0], np.asarray(km["time"], float), [end]))
            s = np.concatenate(([1.0], np.asarray(km["survival"], float),
                                [km["survival"][-1] if km["survival"] else 1.0]))
            se = np.concatenate(([0.0], np.asarray(km["std_err"], float), [km["std_err"][-1] if km["std_err"] else 0.0]))
            ax.step(t, s, where="post", color=c, label=f"G = {g['G_1_s']:.4g} 1/s ({g['breakups']}/{g['runs']})")
            ax.fill_between(t, np.clip(s - 1.96 * se, 0, 1), np.clip(s + 1.96 * se, 0, 1), step="post", color=c,
                            alpha=0.15, linewidth=0)
        ax.set_xscale("symlog", linthresh=0.01)
        ax.set_xlabel("strain G t")
        ax.set_title(f"N = {N}")
        ax.set_ylim(0, 1.02)
        ax.legend(fontsize=6.5, loc="lower left")
    axes[0][0].set_ylabel("survival S (Kaplan-Meier, 95 % band)")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def _fitted(form, p, N, G):
    if form == "power_law":
        return p["A"] * G ** p["a"] * N ** p.get("c", 0.0)
    return p["A"] * G * np.exp(-np.power(p["G0"] * N ** p.get("q", 0.0) / G, p["p"]))


def rate_figure(kernel, path):
    sizes = sorted({g["N"] for g in kernel["groups"]})
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    colours = plt.cm.plasma(np.linspace(0, 0.85, len(sizes)))
    fits = {n: f for n, f in kernel.get("fits", {}).items() if "parameters" in f}
    for N, c in zip(sizes, colours):
        gs = [g for g in kernel["groups"] if g["N"] == N]
        G = np.array([g["G_1_s"] for g in gs])
        lam = np.array([g["rate_1_s"] for g in gs]) / G
        lo = np.array([g["rate_lo_1_s"] for g in gs]) / G
        hi = np.array([g["rate_hi_1_s"] for g in gs]) / G
        some = lam > 0
        ax.errorbar(G[some], lam[some], yerr=[lam[some] - lo[some], hi[some] - lam[some]], fmt="o", color=c,
                    capsize=2, label=f"N = {N}")
        ax.plot(G[~some], hi[~some], "v", mfc="none", color=c)
        Gs = np.geomspace(G.min(), G.max(), 200)
        for name, ls in (("power_law", ":"), ("activated", "-")):
            if name in fits:
                with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                    ax.plot(Gs, _fitted(name, fits[name]["parameters"], N, Gs) / Gs, ls, color=c, lw=1)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("shear rate G (1/s)")
    ax.set_ylabel("breakage rate per unit strain, lambda / G")
    handles, labels = ax.get_legend_handles_labels()
    handles += [Line2D([], [], ls="-", color="k", lw=1), Line2D([], [], ls=":", color="k", lw=1),
                Line2D([], [], ls="", marker="v", mfc="none", color="k")]
    labels += ["activated fit", "power-law fit", "no breakup: 95 % upper bound"]
    ax.legend(handles, labels, fontsize=7, loc="lower right")
    lo_all = min((g["rate_lo_1_s"] / g["G_1_s"] for g in kernel["groups"] if g["rate_lo_1_s"] > 0), default=1e-6)
    ax.set_ylim(bottom=max(lo_all / 10, 1e-7))
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def write(kernel, out_dir):
    """survival.png and rate.png into out_dir; returns their paths."""
    paths = [os.path.join(out_dir, "survival.png"), os.path.join(out_dir, "rate.png")]
    survival_figure(kernel, paths[0])
    rate_figure(kernel, paths[1])
    return paths


__all__ = ["survival_figure", "rate_figure", "write"]
