"""Tests of tools/coupling_table.py (studies/coupling-ten): the table of two couplings' sweeps over
the same aggregates, one case broken, one survived, one not run yet.

    /usr/bin/python3 tests/coupling_table/test_coupling_table.py        (ctest -L python)
"""
import csv
import json
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

TOOL = Path(__file__).resolve().parents[2] / "tools" / "coupling_table.py"


def case(sweep, aggregate, summary):
    d = Path(sweep) / "cases" / f"a{aggregate:02d}"
    d.mkdir(parents=True)
    (d / "case.json").write_text(json.dumps({"id": d.name, "axes": {"study.aggregate": str(aggregate)}}))
    if summary is not None:
        (d / "summary.json").write_text(json.dumps(summary))


class Table(unittest.TestCase):
    def test_two_couplings(self):
        with tempfile.TemporaryDirectory() as t:
            fd, rp, study = Path(t, "fd"), Path(t, "rpy"), Path(t, "study")
            study.mkdir()
            case(fd, 1, {"status": "completed", "broke": True, "breakage_strain": 3.34, "df_initial": 2.2993,
                         "df_before_breakage": 1.9668, "df_mean_per_revolution": [], "strain": 3.34, "wall_time_s": 0.5})
            case(fd, 2, {"status": "completed", "broke": False, "df_initial": 2.30, "df_mean_per_revolution": [2.31, 2.32, 2.33],
                         "strain": 37.7, "wall_time_s": 1.5})
            case(rp, 1, {"status": "completed", "broke": False, "df_initial": 2.2993,
                         "df_mean_per_revolution": [2.27, 2.26, 2.25], "strain": 37.7, "wall_time_s": 4.0,
                         "ibm": {"timing_s": {"lattice_steps": 10, "lattice": 1.0, "ibm": 0.5, "dem": 0.1}}, "mlups": 20.0})
            case(rp, 2, None)  # not run yet
            out = subprocess.run([sys.executable, str(TOOL), str(study), f"free_draining={fd}", f"rpy={rp}"],
                                 capture_output=True, text=True)
            self.assertEqual(out.returncode, 0, out.stderr)
            with open(study / "results.csv") as f:
                rows = list(csv.DictReader(f))
            self.assertEqual([(r["aggregate"], r["coupling"]) for r in rows],
                             [("1", "free_draining"), ("1", "rpy"), ("2", "free_draining"), ("2", "rpy")])
            self.assertEqual(rows[0]["outcome"], "broke")
            self.assertEqual(float(rows[0]["breakage_strain"]), 3.34)
            self.assertEqual(rows[0]["df_rev1"], "")
            self.assertEqual(rows[1]["outcome"], "survived")
            self.assertEqual(float(rows[1]["df_rev3"]), 2.25)
            self.assertEqual(rows[1]["lattice_steps"], "10")
            self.assertEqual(rows[3]["status"], "pending")
            table = (study / "table.md").read_text()
            self.assertIn("| 1 | 2.2993 | broke at strain 3.34; Df before 1.9668 | survived; 2.2700 / 2.2600 / 2.2500 |", table)
            self.assertIn("| 2 | 2.3000 | survived; 2.3100 / 2.3200 / 2.3300 | pending |", table)
            self.assertIn("| free_draining | 1 | 1 | 0 | 0 | 2 s |", table)
            self.assertIn("| rpy | 1 | 0 | 1 | 0 | 4 s |", table)

    def test_usage(self):
        out = subprocess.run([sys.executable, str(TOOL), "only-a-dir"], capture_output=True, text=True)
        self.assertEqual(out.returncode, 2)


if __name__ == "__main__":
    unittest.main()
