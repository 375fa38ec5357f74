#!/usr/bin/env /usr/bin/python3
"""Render an aggregate of spheres to PNG (docs/aggregates.md).

  render_aggregate.py FILE [--frame K] [--view xz] [-o out.png]
      FILE: CSV with header x,y,z[,r] (metres) or an aggflow H5MD file
      (/particles/aggregate/position/value, frame K, default the last).
  render_aggregate.py --grid [DIR] [-o docs/figures/reference-aggregates.png]
      the ten reference aggregates DIR/aggregate-01.csv ... -10.csv side by side (the study's Figure 1).

Spheres are drawn in orthographic projection, back to front, shaded by depth, with the primary
radius Rp (default 1e-6 m, or the file's radii). The title gives N, Rg and Df from the Gmachowski
relation (same equations as modules/observables/morphology.cpp).
"""
import argparse
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

import aggflow_outputs  # noqa: E402  (tools/, next to this script)

VIEWS = {"xz": (0, 2, 1), "xy": (0, 1, 2), "yz": (1, 2, 0)}  # (horizontal, vertical, depth towards viewer)


def structure_factor(df):
    """Gmachowski (2002), docs/aggregates.md eq. (2)."""
    d = 1.56 - (1.728 - df / 2) ** 2
    if d < 0:
        return float("nan")
    b = math.sqrt(d) - 0.228
    if b <= 0:
        return float("nan")
    return b ** df * ((2 + df) / df) ** (df / 2)


def fractal_dimension(n, rg_over_rp, lo=1.0, hi=3.0):
    """Root of ln S(Df) + Df ln(Rg/Rp) - ln N on [lo, hi] by bisection; None when there is none."""
    if n < 2 or rg_over_rp <= 0:
        return None
    g = lambda df: math.log(structure_factor(df)) + df * math.log(rg_over_rp) - math.log(n)  # noqa: E731
    a, b = lo, hi
    fa, fb = g(a), g(b)
    if fa * fb > 0:
        return None
    for _ in range(200):
        m = 0.5 * (a + b)
        fm = g(m)
        if (fm > 0) == (fa > 0):
            a, fa = m, fm
        else:
            b = m
        if b - a < 1e-12:
            break
    return 0.5 * (a + b)


def read_csv(path):
    rows, header = [], None
    with open(path) as f:
        for lineno, line in enumerate(f, 1):
            t = line.strip()
            if not t or t.startswith("#"):
                continue
            fields = [s.strip() for s in t.split(",")]
            if header is None:
                header = fields
                if not {"x", "y", "z"} <= set(header):
                    sys.exit(f"{path}:{lineno}: header must name x,y,z (optionally r)")
                continue
            if len(fields) != len(header):
                sys.exit(f"{path}:{lineno}: expected {len(header)} values, found {len(fields)}")
            rows.append([float(v) for v in fields])
    a = np.array(rows)
    x = a[:, [header.index(c) for c in "xyz"]]
    r = a[:, header.index("r")] if "r" in header else None
    return x, r


def read_h5md(path, frame):
    t = aggflow_outputs.load_trajectory(path, frames=frame)  # in metres, whatever unit the file has
    return t.position, t.radius


def load(path, frame=-1):
    with open(path, "rb") as f:
        sig = f.read(8)
    return read_h5md(path, frame) if sig == b"\x89HDF\r\n\x1a\n" else read_csv(path)


def draw(ax, x, r, rp, view="xz", title=None, extent=None):
    h, v, d = VIEWS[view]
    if r is None:
        r = np.full(len(x), rp)
    c = x.mean(axis=0)
    x = (x - c) / rp
    r = r / rp
    order = np.argsort(x[:, d])
    depth = x[:, d]
    span = max(depth.max() - depth.min(), 1e-12)
    cmap = plt.get_cmap("copper")
    for i in order:
        shade = 0.35 + 0.6 * (depth[i] - depth.min()) / span
        ax.add_patch(Circle((x[i, h], x[i, v]), r[i], facecolor=cmap(shade), edgecolor="black", linewidth=0.4))
        ax.add_patch(Circle((x[i, h] - 0.3 * r[i], x[i, v] + 0.3 * r[i]), 0.35 * r[i], facecolor="white", alpha=0.25 * shade,
                            edgecolor="none"))
    lim = extent or (np.abs(x[:, [h, v]]).max() + 1.5)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)


def label(x, rp, name):
    n = len(x)
    rg = math.sqrt(((x - x.mean(axis=0)) ** 2).sum(axis=1).mean())
    df = fractal_dimension(n, rg / rp)
    dft = f"{df:.3f}" if df is not None else "n/a"
    return f"{name}\nN={n}, Rg={rg / rp:.3f} Rp, Df={dft}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file", nargs="?", help="CSV or H5MD file (with --grid: directory of aggregate-NN.csv)")
    ap.add_argument("--grid", action="store_true", help="render the ten reference aggregates side by side")
    ap.add_argument("--frame", type=int, default=-1, help="H5MD frame (default: the last)")
    ap.add_argument("--view", choices=sorted(VIEWS), default="xz", help="projection plane (default xz: the flow plane)")
    ap.add_argument("--rp", type=float, default=1e-6, help="primary radius when the file has none, m")
    ap.add_argument("-o", "--out", help="output PNG")
    a = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    if a.grid:
        d = a.file or os.path.join(root, "configs", "aggregates")
        out = a.out or os.path.join(root, "docs", "figures", "reference-aggregates.png")
        data = [load(os.path.join(d, f"aggregate-{k:02d}.csv")) for k in range(1, 11)]
        ext = max(np.abs((x - x.mean(axis=0))[:, [VIEWS[a.view][0], VIEWS[a.view][1]]]).max() / a.rp for x, _ in data) + 1.5
        fig, axes = plt.subplots(2, 5, figsize=(15, 7.4))
        for k, (ax, (x, r)) in enumerate(zip(axes.flat, data), 1):
            draw(ax, x, r, a.rp, a.view, label(x, a.rp, f"aggregate {k}"), extent=ext)
        fig.suptitle(f"The ten reference aggregates (tunable_fractal, N = 50, target Df = 2.30), {a.view} projection, "
                     f"axes in units of Rp", fontsize=11)
        fig.tight_layout()
    else:
        if not a.file:
            ap.error("a file is required unless --grid")
        x, r = load(a.file, a.frame)
        out = a.out or os.path.splitext(a.file)[0] + ".png"
        fig, ax = plt.subplots(figsize=(5, 5))
        draw(ax, x, r, a.rp, a.view, label(x, a.rp, aggflow_outputs.display_path(a.file)))
        fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main()
