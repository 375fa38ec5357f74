#!/usr/bin/env python3
"""Markers per rank when the lattice is split in slabs along y (docs/ibm.md, "Markers owned by rank").

    python3 tools/bench/ibm_ownership.py [--aggregate configs/aggregates/aggregate-01.csv]
        [--resolution 5] [--ny 200] [--retraction 0.36] [--spacing 0.8] [--inner-layers 1]
        [--ranks 1,2,4,16,64,128,200] [--marker-cost C [--node-s T --marker-s T --steps N]]

The same rules as LbmIbmFlow::place_markers: a rank works on the markers with a stencil row in its
slab and on every marker of the particles whose centre row it holds. Prints, per rank count, the
largest number of markers a rank works on, of them those with a stencil row in its slab (largest and
mean) and those of its particles without one, the largest number it shares (sends row sums of) and
the most particles a rank owns. Geometry only, no lattice; the stencil rows are lround(y) - 1 .. + 1
as in roma_stencil (Python's round differs from lround only at exact halves).

The slabs are even unless `--marker-cost C` (C > 0): then they are sized as LbmIbmFlow sizes them,
a slab's cost being its nodes (nx * nz per row) plus C per marker its rank works on by the rules
above, split by balanced_slabs (modules/flow/lbm/slab_partition.cpp). With --node-s and
--marker-s (seconds per node update and per marker) the table adds the busiest rank's seconds per
lattice step (its nodes and the markers it works on) and, with --steps, the hours of the run.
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


def geometry(aggregate, resolution, ny, retraction=0.36, spacing=0.8, inner_layers=1):
    """The particles' centre rows (lattice y, the box centred on the origin) and one particle's
    markers' y offsets (dx), as LbmIbmFlow places them."""
    ys = []
    rp = None
    for line in open(aggregate):
        if line.startswith("#"):
            if "Rp =" in line:
                rp = float(line.split("Rp =")[1].split()[0])
            continue
        if line.startswith("x"):
            continue
        ys.append(float(line.split(",")[1]))
    rp = rp or 1e-6
    dx = rp / resolution
    r0 = resolution - retraction
    offsets = shell(r0, spacing)
    for k in range(1, inner_layers + 1):
        if r0 - k * spacing >= 0.5 * spacing:
            offsets += shell(r0 - k * spacing, spacing)
    return [y / dx + 0.5 * ny - 0.5 for y in ys], offsets


def fill(ny, k, cost, cap):
    """balanced_slabs' greedy fill: each rank as far as cap allows, a row left for every later rank."""
    n, y = [], 0
    for r in range(k):
        end_max = ny - (k - r - 1)
        end = y + 1
        if cost(y, end) > cap:
            return None
        while end < end_max and cost(y, end + 1) <= cap:
            end += 1
        if r == k - 1 and end < ny:
            return None
        n.append(end - y)
        y = end
    return n


def balanced_slabs(ny, k, cost):
    """Contiguous slabs of one row or more with the least largest cost (as slab_partition.cpp)."""
    lo, hi = max(cost(y, y + 1) for y in range(ny)), cost(0, ny)
    if fill(ny, k, cost, lo):
        return fill(ny, k, cost, lo)
    for _ in range(200):
        if hi - lo <= 1e-12 * hi:
            break
        mid = 0.5 * (lo + hi)
        if fill(ny, k, cost, mid) is None:
            lo = mid
        else:
            hi = mid
    return fill(ny, k, cost, hi)


def slab_cost(centres, offsets, ny, nodes_per_row, c):
    """LbmIbmFlow::slab_cost: a slab's nodes plus c per marker its rank works on (stencil first rows
    counted by prefix sums per particle; wrapping stencils apart)."""
    parts = []
    for yc in centres:
        counts = [0] * (ny + 3)
        wrapping = []
        for oy in offsets:
            first = math.floor(yc + oy + 0.5) - 1
            if first < 0 or first + 2 >= ny:
                wrapping.append(first)
            else:
                counts[first + 3] += 1
        for i in range(1, len(counts)):
            counts[i] += counts[i - 1]
        parts.append((round(yc) % ny, counts, wrapping, len(offsets)))

    def cost(b, e):
        markers = 0
        for owner, counts, wrapping, m in parts:
            if b <= owner < e:
                markers += m
                continue
            lo, hi = max(b - 2, 0), min(e - 1, ny - 3)
            touching = counts[hi + 3] - counts[lo + 2] if hi >= lo else 0
            touching += sum(1 for f in wrapping if any(b <= (f + k) % ny < e for k in range(3)))
            markers += touching
        return nodes_per_row * (e - b) + c * markers
    return cost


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
    ap.add_argument("--marker-cost", type=float, default=0.0, help="size the slabs: node updates per marker (0: even)")
    ap.add_argument("--nxnz", type=int, default=0, help="nodes per row along y (default ny * ny)")
    ap.add_argument("--node-s", type=float, default=0.0, help="seconds per node update")
    ap.add_argument("--marker-s", type=float, default=0.0, help="seconds per marker per lattice step")
    ap.add_argument("--steps", type=float, default=0.0, help="lattice steps of the run")
    a = ap.parse_args()
    ny = a.ny
    centres, offsets = geometry(a.aggregate, a.resolution, ny, a.retraction, a.spacing, a.inner_layers)
    total = len(centres) * len(offsets)
    print(f"{len(centres)} particles x {len(offsets)} markers = {total}; Rp = {a.resolution} dx, ny = {ny}")
    nxnz = a.nxnz or ny * ny
    timed = a.node_s > 0 and a.marker_s > 0
    print("| ranks K | rows per rank | markers a rank works on, largest | with a stencil row in its slab, largest | mean "
          "| of its particles only (no stencil row), largest | shared (row sums sent), largest | particles owned, largest |"
          + (" busiest rank: rows, markers | s per lattice step |" + (" hours |" if a.steps else "") if timed else ""))
    print("|---|---|---|---|---|---|---|---|" + ("---|---|" + ("---|" if a.steps else "") if timed else ""))
    ks = [K for K in (int(k) for k in a.ranks.split(",")) if K <= ny]
    if a.slab_rows:
        layouts = [[int(v) for v in a.slab_rows.split(",")]]
    elif a.marker_cost > 0:
        cost = slab_cost(centres, offsets, ny, nxnz, a.marker_cost)
        layouts = [balanced_slabs(ny, K, cost) for K in ks]
    else:
        layouts = [[ny // K + (1 if r < ny % K else 0) for r in range(K)] for K in ks]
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
        even = not a.slab_rows and a.marker_cost <= 0
        lay = f"{ny / K:.1f}" if even else ("/".join(map(str, rows)) if K <= 8 else f"{min(rows)}-{max(rows)}")
        works = max(local[q] + owned_only[q] for q in range(K))
        line = (f"| {K} | {lay} | {works} | {max(local)} | {sum(local) / K:.0f} | {max(owned_only)} | {max(shared)} "
                f"| {max(owned)} |")
        if timed:
            cost = [rows[q] * nxnz * a.node_s + (local[q] + owned_only[q]) * a.marker_s for q in range(K)]
            b = max(range(K), key=lambda q: cost[q])
            line += f" {rows[b]}, {local[b] + owned_only[b]} | {cost[b]:.4f} |"
            if a.steps:
                line += f" {cost[b] * a.steps / 3600:.1f} |"
        print(line)


if __name__ == "__main__":
    main()
