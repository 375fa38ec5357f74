"""Tests of tools/bench/ibm_ownership.py, the model of the slabs of a split LBM+IBM run
(docs/ibm.md, "Slabs sized by the markers"): its balanced split against every split by brute force,
and the slabs it gives the reduced aggregate case on 4 ranks, which the run itself chooses
(tests/test_lbm_mpi.cpp checks the same rows).

    /usr/bin/python3 tests/slab_model/test_ibm_ownership.py        (ctest -L python)
"""
import os
import random
import sys
import unittest

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, os.path.join(ROOT, "tools", "bench"))
from ibm_ownership import balanced_slabs, geometry, slab_cost  # noqa: E402


def brute_force(ny, k, cost, start=0):
    if k == 1:
        return cost(start, ny)
    return min(max(cost(start, end), brute_force(ny, k - 1, cost, end)) for end in range(start + 1, ny - k + 2))


class Slabs(unittest.TestCase):
    def test_balanced_split_is_the_best_split(self):
        rng = random.Random(3)
        for trial in range(60):
            ny = 3 + trial % 9
            k = 1 + trial % min(ny, 4)
            first = [rng.randrange(0, ny - 2) for _ in range(5 + trial % 15)]
            c = 0.5 * (trial % 5)

            def cost(b, e):
                return 4.0 * (e - b) + sum(c for f in first if f + 2 >= b and f < e)

            n = balanced_slabs(ny, k, cost)
            self.assertEqual(sum(n), ny)
            self.assertGreaterEqual(min(n), 1)
            y, worst = 0, 0.0
            for rows in n:
                worst = max(worst, cost(y, y + rows))
                y += rows
            self.assertLessEqual(worst, brute_force(ny, k, cost) * (1 + 1e-11))

    def test_reduced_case_on_four_ranks(self):
        # configs/lbm-ibm-aggregate-reduced.yaml: reference aggregate 1, Rp = 3 dx, 72^3, tau = 1
        centres, offsets = geometry(os.path.join(ROOT, "configs", "aggregates", "aggregate-01.csv"), 3, 72)
        cost = slab_cost(centres, offsets, 72, 72 * 72, 30.0)
        self.assertEqual(balanced_slabs(72, 4, cost), [27, 8, 9, 28])
        self.assertEqual(balanced_slabs(72, 2, cost), [36, 36])


if __name__ == "__main__":
    unittest.main()
