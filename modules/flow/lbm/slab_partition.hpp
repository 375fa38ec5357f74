#pragma once
// The rows of each rank when a lattice is split into slabs along y (docs/lbm.md, "Across machines with
// MPI"): as equal as the rows allow, or balanced by a work per row (the lattice nodes plus the immersed
// boundary's markers, docs/ibm.md, "Slabs sized by the markers").

#include <vector>

namespace aggflow::lbm {

/// ny rows over k ranks, as equal as they go: the first ny % k ranks hold one row more.
std::vector<int> equal_slabs(int ny, int k);

/// Contiguous slabs of the rows 0 .. work.size() - 1 over k ranks, each of at least one row, whose
/// largest sum of work is the least any such split has (binary search on that sum, a greedy fill per
/// trial). Needs k <= work.size() and every work >= 0; ties go to the lower ranks.
std::vector<int> balanced_slabs(const std::vector<double>& work, int k);

}  // namespace aggflow::lbm
