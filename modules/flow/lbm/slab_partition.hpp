#pragma once
// The rows of each rank when a lattice is split into slabs along y (docs/lbm.md, "Across machines with
// MPI"): as equal as the rows allow, or balanced by the work of a slab (the lattice nodes plus the
// immersed boundary's markers, docs/ibm.md, "Slabs sized by the markers").

#include <functional>
#include <vector>

namespace aggflow::lbm {

/// ny rows over k ranks, as equal as they go: the first ny % k ranks hold one row more.
std::vector<int> equal_slabs(int ny, int k);

/// The work of the slab of rows begin .. end - 1; it must not fall when the slab grows.
using SlabCost = std::function<double(int begin, int end)>;

/// Contiguous slabs of the rows 0 .. ny - 1 over k ranks, each of at least one row, whose largest
/// cost is the least any such split has (bisection on that cost, a greedy fill per trial: the fill
/// succeeds for every cap at or above the optimum because the cost grows with the slab). Needs
/// 1 <= k <= ny and finite costs >= 0; ties go to the lower ranks.
std::vector<int> balanced_slabs(int ny, int k, const SlabCost& cost);

/// The same with the cost of a slab the sum of a work per row (work.size() rows).
std::vector<int> balanced_slabs(const std::vector<double>& work, int k);

}  // namespace aggflow::lbm
