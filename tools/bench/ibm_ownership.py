#!/usr/bin/env python3
"""Markers per rank when the lattice is split in slabs along y (docs/ibm.md, "Markers owned by rank").

    python3 tools/bench/ibm_ownership.py [--aggregate configs/aggregates/aggregate-01.csv]
        [--resolution 5] [--ny 200] [--retraction 0.36] [--spacing 0.8] [--inner-layers 1]
        [--ranks 1,2,4,16,64,128,200]

The same rules as LbmIbmFlow::place_markers: a rank works on the markers with a stencil row in its
slab and on every marker of the particles whose centre row it holds. Prints, per rank count, the
largest number of markers a rank works on, of them those with a stencil row in its slab (largest and
mean) and those of its particles without one, the largest number it shares (sends row sums of) and
the most particles a rank owns. Geometry only, no lattice; the stencil rows are lround(y) - 1 .. + 1
as in roma_stencil (Python's round differs from lround only at exact halves).
"""
import argparse
import math


def shell(r, h):
    n = max(12, round(4 * math.pi * r * r / (h * h)))
    golden = math.pi * (3 - math.sqrt(5))
    pts = []
    for k in range(n):
        z = 1 - (2 * k + 1) / n
        rho = math.sqrt(max(0.0, 1 - z * z))
        pts.append(r * rho * math.sin(golden * k))  # the y component
    return pts


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--aggregate", default="configs/aggregates/aggregate-01.csv")
    ap.add_argument("--resolution", type=float, default=5)
    ap.add_argument("--ny", type=int, default=200)
    ap.add_argument("--retraction", type=float, default=0.36)
    ap.add_argument("--spacing", type=float, default=0.8)
    ap.add_argument("--inner-layers", type=int, default=1)
    ap.add_argument("--ranks", default="1,2,4,16,64,128,200")
    ap.add_argument("--slab-rows", default="", help="rows per rank, comma-separated (one rank count)")
    a = ap.parse_args()
    ys = []
    rp = None
    for line in open(a.aggregate):
        if line.startswith("#"):
            if "Rp =" in line:
                rp = float(line.split("Rp =")[1].split()[0])
            continue
        if line.startswith("x"):
            continue
        ys.append(float(line.split(",")[1]))
    rp = rp or 1e-6
    dx = rp / a.resolution
    r0 = a.resolution - a.retraction
    offsets = shell(r0, a.spacing)
    for k in range(1, a.inner_layers + 1):
        if r0 - k * a.spacing >= 0.5 * a.spacing:
            offsets += shell(r0 - k * a.spacing, a.spacing)
    ny = a.ny
    centres = [y / dx + 0.5 * ny - 0.5 for y in ys]
    total = len(centres) * len(offsets)
    print(f"{len(centres)} particles x {len(offsets)} markers = {total}; Rp = {a.resolution} dx, ny = {ny}")
    print("| ranks K | rows per rank | markers a rank works on, largest | with a stencil row in its slab, largest | mean "
          "| of its particles only (no stencil row), largest | shared (row sums sent), largest | particles owned, largest |")
    print("|---|---|---|---|---|---|---|---|")
    layouts = [[int(v) for v in a.slab_rows.split(",")]] if a.slab_rows else [
        [ny // K + (1 if r < ny % K else 0) for r in range(K)] for K in (int(k) for k in a.ranks.split(",")) if K <= ny]
    for rows in layouts:
        K = len(rows)
        assert sum(rows) == ny
        row_rank = [r for r in range(K) for _ in range(rows[r])]
        local = [0] * K
        owned_only = [0] * K
        shared = [0] * K
        owned = [0] * K
        for c in centres:
            owner = row_rank[round(c) % ny]  # Python rounds half to even; lround half away: equal off .5
            owned[owner] += 1
            for oy in offsets:
                y = c + oy
                first = math.floor(y + 0.5) - 1
                held = {row_rank[(first + b) % ny] for b in range(3)}
                for q in held:
                    local[q] += 1
                if owner not in held:
                    owned_only[owner] += 1
                for q in held:
                    if len(held | {owner}) > 1:
                        shared[q] += 1
        lay = "/".join(map(str, rows)) if a.slab_rows else f"{ny / K:.1f}"
        works = max(local[q] + owned_only[q] for q in range(K))
        print(f"| {K} | {lay} | {works} | {max(local)} | {sum(local) / K:.0f} | {max(owned_only)} | {max(shared)} "
              f"| {max(owned)} |")


if __name__ == "__main__":
    main()
