"""Tests of tools/rpy_fts_shielding.py (docs/flow.md, "rpy"): the held pair's analytic ratios and
a far pair's free draining, at every level. Tolerances are fixed before the runs.

    /usr/bin/python3 tests/rpy_fts/test_rpy_fts_shielding.py        (ctest -L python)
"""
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
from rpy_fts_shielding import shielding  # noqa: E402


class Shielding(unittest.TestCase):
    def test_touching_pair_on_the_extensional_axis(self):
        # rpy's first reflection holds two touching spheres on the extensional axis with 5/3 of
        # free draining's force (the unit test of RpyFlow::rigid_motion_shielding); without the
        # disturbance, a held pair's relative mobility: F = zeta v / (1 - zeta (tt_iso + tt_nn))
        # at r = 2a, tt = 1/(8 pi mu r) (1 + 2a^2/3r^2 and 1 - 2a^2/r^2 along n): ratio 1 / (1 - 5/8)
        e = np.array([1.0, 0.0, 1.0]) / np.sqrt(2.0)
        r = shielding(np.array([-e, e]))
        self.assertAlmostEqual(r["first_reflection"], 5.0 / 3.0, delta=1e-4)
        self.assertAlmostEqual(r["no_disturbance"], 1.0 / (1.0 - 0.625), delta=1e-4)
        # the self-consistent stresslets see the other sphere: not the isolated value
        self.assertGreater(abs(r["self_consistent"] - r["first_reflection"]), 1e-3)

    def test_far_pair_is_free_draining(self):
        e = np.array([1.0, 0.0, 1.0]) / np.sqrt(2.0)
        r = shielding(np.array([-500.0 * e, 500.0 * e]))
        for k, v in r.items():
            self.assertAlmostEqual(v, 1.0, delta=2e-3, msg=k)


if __name__ == "__main__":
    unittest.main()
