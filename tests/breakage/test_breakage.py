"""Tests of tools/breakage (docs/breakage-kernel.md): censored estimators against synthetic data
with known rates, closed-form fits that recover known parameters, the fixed-pivot population
balance against Ziff & McGrady (1985), the daughter distribution's moments, and the kernel files
of a hand-built campaign directory. Tolerances are fixed before the runs; the seeds are fixed.

    /usr/bin/python3 tests/breakage/test_breakage.py        (ctest -L python)
"""
import json
import math
import os
import sys
import tempfile
import unittest

import numpy as np
from scipy import integrate

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
from breakage import daughter, figures, fits, kernel, pbe, survival  # noqa: E402


def censored_exponential(rng, rate, n, cap):
    t = rng.exponential(1 / rate, n)
    return np.minimum(t, cap), t < cap


def campaign(rng, rate, sizes, shears, runs, cap_strain):
    out = []
    for N in sizes:
        for G in shears:
            t, e = censored_exponential(rng, rate(N, G), runs, cap_strain / G)
            out.append({"N": N, "G": G, "events": int(e.sum()), "exposure": float(t.sum())})
    return out


class Exponential(unittest.TestCase):
    def test_interval_covers_in_93_to_97_percent(self):
        # 1,000 campaigns of M = 100 runs (the campaign size for N <= 50), capped at one mean
        # lifetime (about 37 % censored).
        rng = np.random.default_rng(20261222)
        lam, covered = 3.0, {"exact": 0, "cox": 0}
        for _ in range(1000):
            t, e = censored_exponential(rng, lam, 100, 1.0 / lam)
            for m in covered:
                r = survival.exponential_rate(t, e, method=m)
                covered[m] += r["lo"] <= lam <= r["hi"]
        for m, c in covered.items():
            print(f"exponential 95 % interval ({m}), M = 100: coverage {c / 10:.1f} %")
            self.assertGreaterEqual(c, 930)
            self.assertLessEqual(c, 970)

    def test_exact_interval_is_conservative_with_few_runs(self):
        # M = 5, capped at 0.3 mean lifetimes: one or two events; "exact" still covers >= 95 %.
        rng = np.random.default_rng(4)
        covered = 0
        for _ in range(1000):
            t, e = censored_exponential(rng, 1.0, 5, 0.3)
            r = survival.exponential_rate(t, e)
            covered += r["lo"] <= 1.0 <= r["hi"]
        print(f"exponential 95 % interval (exact), M = 5: coverage {covered / 10:.1f} %")
        self.assertGreaterEqual(covered, 950)

    def test_rate_is_events_over_exposure(self):
        r = survival.exponential_rate([1.0, 2.0, 3.0, 4.0], [True, False, True, False])
        self.assertEqual(r["rate"], 2 / 10)
        self.assertEqual(r["events"], 2)
        # no event: the lower bound is 0, the upper one chi2_2(0.975)/2T = -ln(0.025)/T
        z = survival.exponential_rate([5.0, 5.0], [False, False])
        self.assertEqual(z["lo"], 0.0)
        self.assertAlmostEqual(z["hi"], -math.log(0.025) / 10, places=12)


class Weibull(unittest.TestCase):
    def test_shape_interval_covers(self):
        rng = np.random.default_rng(7)
        covered = 0
        for _ in range(200):
            t = 2.0 * rng.weibull(1.7, 60)
            e = t < 2.5
            w = survival.weibull_shape(np.minimum(t, 2.5), e)
            covered += w["lo"] <= 1.7 <= w["hi"]
        print(f"Weibull shape 95 % interval coverage: {covered / 2:.1f} % of 200")
        self.assertGreaterEqual(covered, 180)  # 90 %: the profile interval is asymptotic
        self.assertLessEqual(covered, 196)

    def test_exponential_data_give_shape_one(self):
        rng = np.random.default_rng(3)
        t, e = censored_exponential(rng, 1.0, 400, 1.5)
        w = survival.weibull_shape(t, e)
        self.assertLess(w["lo"], 1.0)
        self.assertGreater(w["hi"], 1.0)
        self.assertIsNone(survival.weibull_shape([1.0, 2.0], [True, False]))


class KaplanMeier(unittest.TestCase):
    def test_hand_computed(self):
        km = survival.kaplan_meier([1, 2, 2, 3, 4, 5], [1, 1, 0, 1, 0, 1])
        self.assertEqual(km["time"], [1, 2, 3, 5])
        for a, b in zip(km["survival"], [5 / 6, 2 / 3, 4 / 9, 0.0]):
            self.assertAlmostEqual(a, b, places=14)
        self.assertEqual(km["at_risk"], [6, 5, 3, 1])
        self.assertAlmostEqual(km["std_err"][0], 5 / 6 * math.sqrt(1 / 30), places=14)
        self.assertAlmostEqual(km["std_err"][1], 2 / 3 * math.sqrt(1 / 30 + 1 / 20), places=14)


class Fits(unittest.TestCase):
    sizes = [20, 50, 100, 200]
    shears = list(np.geomspace(100, 3000, 6))

    def check(self, f, truth):
        for k, v in truth.items():
            print(f"{f.name} {k}: {f.params[k]:.5g} [{f.lo[k]:.5g}, {f.hi[k]:.5g}] (true {v:g})")
            self.assertLessEqual(f.lo[k], v, k)
            self.assertGreaterEqual(f.hi[k], v, k)

    def test_power_law_recovered_and_preferred(self):
        rng = np.random.default_rng(11)
        g = campaign(rng, lambda N, G: 1e-6 * G ** 1.8 * N ** 0.6, self.sizes, self.shears, 100, 50)
        pl, act = fits.fit_power_law(g), fits.fit_activated(g)
        self.check(pl, {"a": 1.8, "c": 0.6, "A": 1e-6})
        self.assertLess(pl.aic, act.aic)  # the true form has the lower AIC (fewer parameters, same fit)

    def test_activated_recovered_and_preferred(self):
        rng = np.random.default_rng(12)
        rate = lambda N, G: 0.02 * G * math.exp(-(2000 * N ** -0.5 / G) ** 1.5)
        g = campaign(rng, rate, self.sizes, self.shears, 100, 50)
        pl, act = fits.fit_power_law(g), fits.fit_activated(g)
        self.check(act, {"A": 0.02, "G0": 2000, "q": -0.5, "p": 1.5})
        self.assertLess(act.aic, pl.aic - 10)
        cmp = fits.compare([pl, act])
        self.assertEqual(cmp[0]["form"], "activated")


class PopulationBalance(unittest.TestCase):
    def test_ziff_mcgrady_linear_rate_uniform_binary(self):
        # S(x) = x, beta = 2/x, n(x, 0) = exp(-x): n(x, t) = (1 + t)^2 exp(-x (1 + t)) (Ziff & McGrady
        # 1985), M0 = 1 + t, M1 = 1, M2 = 2/(1 + t). Grid: pivots 1e-6 * 2^(k/16) up to 60 (415 pivots).
        x = pbe.geometric_grid(1e-6, 60.0, 2 ** (1 / 16))
        p = pbe.BreakagePBE(x, lambda v: v, pbe.UniformBinary())
        times = [0.5, 1.0, 2.0, 5.0]
        m = p.moments(p.solve(p.initial(lambda v: np.exp(-v)), times))
        exact = np.array([[1 + t, 1.0, 2 / (1 + t)] for t in times])
        err = np.abs(m / exact - 1).max(axis=0)
        print(f"fixed pivot vs Ziff-McGrady, {x.size} pivots: relative moment errors M0 {err[0]:.2e}, "
              f"M1 {err[1]:.2e}, M2 {err[2]:.2e}")
        self.assertTrue(np.all(err < 1e-3))

    def test_beta_daughters_include_uniform_binary(self):
        x = pbe.geometric_grid(1e-3, 10.0, 2 ** 0.25)
        a = pbe.fragment_matrix(x, pbe.UniformBinary())
        b = pbe.fragment_matrix(x, pbe.BetaDaughters(2, 1.0))
        self.assertLess(np.abs(a - b).max(), 1e-10)
        # number and volume of the fragments of every parent are kept on the grid
        d = pbe.BetaDaughters(3.0, 2.5)
        nm = pbe.fragment_matrix(x, d)
        for k in range(1, x.size):
            # fragments below the first pivot go to it by number: the volume is the parent's plus
            # what that rounding up adds, x_0 B0(x_0) - B1(x_0), to round-off
            excess = x[0] * d.B0(x[0], x[k]) - d.B1(x[0], x[k])
            self.assertAlmostEqual((nm[:, k] * x).sum() / (x[k] + excess), 1.0, places=12)
            self.assertAlmostEqual(nm[:, k].sum(), 3.0, places=10)

    def test_band_collapses_when_the_interval_does(self):
        x = pbe.geometric_grid(1e-3, 10.0, 2 ** 0.5)
        v, r = np.array([1e-2, 1.0, 10.0]), np.array([0.1, 1.0, 3.0])
        N0 = np.zeros_like(x)
        N0[-1] = 1.0
        q = pbe.band(x, v, r, r, pbe.UniformBinary(), N0, [1.0], samples=4)
        ref = pbe.BreakagePBE(x, pbe.tabulated_rate(v, r), pbe.UniformBinary()).solve(N0, [1.0])
        self.assertLess(np.abs(q - ref[None]).max(), 1e-12)
        wide = pbe.band(x, v, r / 2, r * 2, pbe.UniformBinary(), N0, [1.0], samples=16)
        self.assertTrue(np.all(wide[0] <= wide[2] + 1e-15))
        self.assertGreater((wide[2] - wide[0]).max(), 1e-3)


class Daughter(unittest.TestCase):
    def test_mass_is_conserved_to_round_off(self):
        for nu, alpha in ((2.0, 1.0), (2.0, 0.3), (3.5, 2.0), (2.2, 8.0)):
            m = daughter.moments(nu, alpha)
            q = daughter.moments_quadrature(nu, alpha)
            self.assertAlmostEqual(m["M1"], 1.0, places=13)
            self.assertAlmostEqual(m["M0"], nu, places=13)
            self.assertAlmostEqual(q["M1"], 1.0, places=9)
            self.assertAlmostEqual(q["M2"], m["M2"], places=9)

    def test_fit_and_erosion_share(self):
        rng = np.random.default_rng(5)
        events = []
        for _ in range(400):  # binary splits of N = 1000, fraction ~ Beta(3, 3)
            a = int(round(1000 * rng.beta(3, 3)))
            a = min(max(a, 1), 999)
            events.append((1000, sorted([a, 1000 - a], reverse=True)))
        events += [(50, [48, 2])] * 100  # erosion: the largest keeps 96 %
        f = daughter.fit(events[:400])
        self.assertEqual(f["fragments_per_event"], 2.0)
        self.assertAlmostEqual(f["fit"]["alpha"], 3.0, delta=0.4)
        self.assertAlmostEqual(f["fit"]["moments"]["M1"], 1.0, places=13)
        g = daughter.fit(events)
        self.assertAlmostEqual(g["erosion_share"], (100 + sum(daughter.is_erosion(N, s) for N, s in events[:400])) / 500)
        tab = g["table"]["by_parent_N"]["50"]
        self.assertAlmostEqual(sum(tab["density"]) * 0.1, 2.0)  # two fragments per event
        with self.assertRaises(ValueError):
            daughter.events_from_fragments([{"N": 10, "fragments": [{"size": 6}, {"size": 3}]}])


class KernelFiles(unittest.TestCase):
    def test_campaign_directory_to_kernel_files(self):
        rng = np.random.default_rng(9)
        with tempfile.TemporaryDirectory() as d:
            cases = []
            rp = 1e-6
            for N in (20, 50):
                for G in (100.0, 300.0, 1000.0):
                    for r in range(12):
                        cid = f"N{N}_G{G:g}_r{r:03d}"
                        cases.append({"id": cid, "N": N, "G_1_s": G, "seed": len(cases) + 1, "realisation": r,
                                      "cap_strain": 20.0})
                        t = rng.exponential(1 / (1e-5 * G * N))  # strain to breakage
                        broke = bool(t < 20.0)
                        s = {"status": "completed", "broke": broke, "censored": not broke,
                             "exposure_strain": min(t, 20.0), "generator": {"rg_m": 3e-6},
                             "study": {"fn_ratio": 1.0, "ft_ratio": 0.01}, "morphology": {}}
                        if broke:
                            a = int(rng.integers(1, N))
                            s["fragments"] = [{"size": max(a, N - a)}, {"size": min(a, N - a)}]
                            s["last_bond"] = {"mode": "normal"}
                        os.makedirs(os.path.join(d, "cases", cid))
                        with open(os.path.join(d, "cases", cid, "summary.json"), "w") as f:
                            json.dump(s, f)
            camp = {"description": "test", "material": {"fn_max_N": 1e-9, "ft_max_N": 1e-11, "radius_m": rp},
                    "fluid": {"viscosity_Pa_s": 1e-3}, "flow": "free_draining", "df_target": 2.3,
                    "sizes": [20, 50], "shear_rates_1_s": [100.0, 300.0, 1000.0], "realisations": 12,
                    "cap": {"strain": 20.0}, "cases": cases}
            with open(os.path.join(d, "campaign.json"), "w") as f:
                json.dump(camp, f)
            k = kernel.write(d)
            def read():
                out = []
                for n in ("kernel.csv", "kernel.json"):
                    with open(os.path.join(d, n)) as f:
                        out.append(f.read())
                return out
            first = read()
            kernel.write(d)
            self.assertEqual(first, read())
            rows = first[0].strip().split("\n")
            self.assertEqual(rows[0].split(","), kernel.CSV_COLUMNS)
            self.assertEqual(len(rows), 7)
            g = k["groups"][0]
            self.assertEqual(g["runs"], 12)
            self.assertAlmostEqual(g["v_m3"], 20 * 4 / 3 * math.pi * rp ** 3)
            self.assertEqual(g["breakups"] + g["censored"], 12)
            self.assertAlmostEqual(g["rate_1_s"], g["breakups"] / g["exposure_s"])
            self.assertAlmostEqual(g["exposure_s"], g["exposure_strain"] / 100.0)
            self.assertIn("power_law", k["fits"])
            self.assertEqual(k["daughter"]["fragments_per_event"], 2.0)
            with open(os.path.join(d, "kernel.json")) as f:
                md = kernel.markdown(json.load(f))
            self.assertIn("| 50 | 1000 |", md)
            # the population balance driven by this kernel: flocs of N = 50 at G = 1000 1/s
            r = pbe.from_kernel(k, 1000.0, [0.0, 0.01, 0.05], samples=8)
            self.assertEqual(r["N"][-1], 50)
            self.assertTrue(np.all(r["flocs_per_initial"][:, 0] == 1.0))
            self.assertTrue(np.all(np.diff(r["flocs_per_initial"][1]) >= 0))  # breakage only adds flocs
            self.assertTrue(np.all(r["flocs_per_initial"][0] <= r["flocs_per_initial"][2]))
            # particles are conserved in every draw and at every time, to round-off
            self.assertLess(r["particles"], 1e-10)
            # a shear rate given to fewer digits (a size with rates of its own) is the same rate
            r2 = pbe.from_kernel(k, 1000.0 * (1 + 2e-5), [0.0, 0.01, 0.05], samples=8)
            self.assertTrue(np.array_equal(r2["N"], r["N"]))
            # the figures, from kernel.json alone
            with open(os.path.join(d, "kernel.json")) as f:
                paths = figures.write(json.load(f), d)
            for p in paths:
                self.assertGreater(os.path.getsize(p), 10000, p)


if __name__ == "__main__":
    unittest.main(verbosity=2)
