"""Fixed-pivot population-balance solver for pure breakage (Kumar & Ramkrishna, Chem. Eng. Sci. 51,
1311, 1996), docs/breakage-kernel.md "Population balance".

    dN_i/dt = sum_{k >= i} n_{i,k} S_k N_k - S_i N_i

N_i: number of flocs at pivot x_i (volume); S_k: breakage rate at x_k; n_{i,k}: the fragments of a
floc at x_k assigned to pivot i so that number and volume are both kept:

    n_{i,k} = int_{x_i}^{x_{i+1}} (x_{i+1} - v)/(x_{i+1} - x_i) beta(v|x_k) dv
            + int_{x_{i-1}}^{x_i} (v - x_{i-1})/(x_i - x_{i-1}) beta(v|x_k) dv     (upper limits <= x_k)

beta(v|x) is the number density of fragments of size v from a parent x (int beta dv = fragments
per event, int v beta dv = x). The integrals are taken exactly from the daughter distribution's
cumulative number and volume, B0(v, x) = int_0^v beta du and B1(v, x) = int_0^v u beta du.
Fragments below the first pivot go to it by number (or, for a grid whose first pivot is one
primary particle, by volume). The system is linear and autonomous, so it is advanced exactly,
N(t) = expm(A t) N(0).
"""
import numpy as np
from scipy import linalg, special


class UniformBinary:
    """beta(v|x) = 2/x on (0, x): two fragments, every split point equally likely."""

    def B0(self, v, x):
        return 2.0 * np.clip(v, 0, x) / x

    def B1(self, v, x):
        return np.clip(v, 0, x) ** 2 / x


class BetaDaughters:
    """beta(v|x) = nu/x * Beta(v/x; alpha, alpha (nu - 1)): nu fragments whose volume fractions have
    mean 1/nu, so that int v beta dv = x for every alpha (the generalised form of Diemer & Olson,
    Chem. Eng. Sci. 57, 2211, 2002). nu = 2 and alpha = 1 is UniformBinary."""

    def __init__(self, nu, alpha):
        if not nu > 1 or not alpha > 0:
            raise ValueError("BetaDaughters needs nu > 1 and alpha > 0")
        self.nu, self.a, self.b = float(nu), float(alpha), float(alpha) * (float(nu) - 1.0)

    def B0(self, v, x):
        y = np.clip(v / x, 0, 1)
        return self.nu * special.betainc(self.a, self.b, y)

    def B1(self, v, x):
        # int_0^y u Beta(u; a, b) du = a/(a+b) I_y(a+1, b)
        y = np.clip(v / x, 0, 1)
        return self.nu * x * self.a / (self.a + self.b) * special.betainc(self.a + 1, self.b, y)


def geometric_grid(x_min, x_max, ratio):
    """Pivots x_min, x_min r, x_min r^2, ... up to and including the first >= x_max."""
    n = int(np.ceil(np.log(x_max / x_min) / np.log(ratio))) + 1
    return x_min * ratio ** np.arange(n)


def fragment_matrix(x, daughters, below="number"):
    """n_{i,k} for pivots x (increasing) and a daughter distribution with B0, B1. Fragments below the
    first pivot go to it keeping their number (`below="number"`) or their volume ("volume")."""
    n = x.size
    Nm = np.zeros((n, n))
    for k in range(1, n):
        xk = x[k]
        e = x[: k + 1]
        B0, B1 = daughters.B0(e, xk), daughters.B1(e, xk)
        dB0, dB1, dx = np.diff(B0), np.diff(B1), np.diff(e)
        # cell [x_i, x_{i+1}]: weight (x_{i+1} - v)/dx to pivot i, (v - x_i)/dx to pivot i + 1
        Nm[:k, k] += (e[1:] * dB0 - dB1) / dx
        Nm[1 : k + 1, k] += (dB1 - e[:-1] * dB0) / dx
        Nm[0, k] += B0[0] if below == "number" else B1[0] / x[0]
    return Nm


class BreakagePBE:
    """The fixed-pivot breakage population balance on pivots x with rate S(x) and daughters."""

    def __init__(self, x, rate, daughters, below="number"):
        self.x = np.asarray(x, dtype=float)
        S = np.asarray(rate(self.x), dtype=float)
        S[0] = 0.0  # the smallest pivot does not break (its fragments would leave the grid)
        self.S = S
        self.A = fragment_matrix(self.x, daughters, below) * S[None, :] - np.diag(S)

    def initial(self, density, x_cut=None):
        """Pivot numbers from a number density n(v): each cell [x_{i-1}, x_i] is integrated
        (Gauss-Legendre, 8 points) and shared between its ends so that number and volume are kept."""
        g, w = np.polynomial.legendre.leggauss(8)
        N0 = np.zeros_like(self.x)
        for i in range(1, self.x.size):
            a, b = self.x[i - 1], self.x[i]
            v = 0.5 * (b - a) * g + 0.5 * (a + b)
            f = density(v) * 0.5 * (b - a) * w
            frac = (v - a) / (b - a)
            N0[i] += (f * frac).sum()
            N0[i - 1] += (f * (1 - frac)).sum()
        return N0

    def solve(self, N0, times):
        """N(t) for each t of `times` (rows)."""
        return np.array([linalg.expm(self.A * t) @ N0 for t in times])

    def moments(self, N, orders=(0, 1, 2)):
        return np.array([[(row * self.x ** k).sum() for k in orders] for row in np.atleast_2d(N)])


def tabulated_rate(v_table, rate_table):
    """A rate S(v) from a table (log-log interpolation inside, the end values held outside and 0
    where the table is 0)."""
    lv = np.log(np.asarray(v_table, dtype=float))
    r = np.asarray(rate_table, dtype=float)
    lr = np.log(np.where(r > 0, r, 1e-300))

    def S(v):
        out = np.exp(np.interp(np.log(v), lv, lr))
        return np.where(out > 1e-290, out, 0.0)

    return S


def band(x, v_table, rate_lo, rate_hi, daughters, N0, times, samples=64, seed=1, rate_fn=None, runs_out=None,
         below="number"):
    """The kernel's uncertainty carried to the size distribution: rates drawn per tabulated size,
    log-uniform within [rate_lo, rate_hi] (independently per size, one draw for the whole run), each
    draw solved, and the pointwise 2.5 %, 50 % and 97.5 % quantiles of N_i(t) returned
    (shape (3, len(times), len(x))). `rate_fn`, if given, maps a table of rates to S(v) (default:
    tabulated_rate). `runs_out`, a list, receives every draw's solution."""
    rng = np.random.default_rng(seed)
    lo, hi = np.asarray(rate_lo, dtype=float), np.asarray(rate_hi, dtype=float)
    make = rate_fn or (lambda r: tabulated_rate(v_table, r))
    runs = []
    for _ in range(samples):
        u = rng.random(lo.size)
        r = np.where(lo > 0, np.exp(np.log(np.maximum(lo, 1e-300)) * (1 - u) + np.log(np.maximum(hi, 1e-300)) * u), hi * u)
        runs.append(BreakagePBE(x, make(r), daughters, below).solve(N0, times))
    if runs_out is not None:
        runs_out.extend(runs)
    return np.quantile(np.array(runs), [0.025, 0.5, 0.975], axis=0)


G_MATCH_REL = 1e-4  # two shear rates of a kernel closer than this are one


def from_kernel(kernel, G, times, ratio=2 ** 0.25, samples=64, seed=1):
    """Flocs of the kernel's largest N under shear rate G (one of the campaign's, to G_MATCH_REL),
    over `times` (s): the measured rate per size with its interval (kernel.json `groups`), the
    fitted daughter distribution (uniform binary when none was fitted), pivots from one primary particle to the
    largest N in steps of `ratio`. Flocs below the smallest measured size do not break (the kernel
    says nothing about them; a primary particle cannot); fragments below one particle go to the
    first pivot by volume, so that particles are conserved. Returns dict(N (pivots, particles),
    times, quantiles (2.5, 50, 97.5 %) of the pivot numbers per initial floc, of the number of flocs
    per initial floc and of the number-mean size in particles, and `particles`, the largest
    deviation of the particles per initial floc from N over all draws and times)."""
    # one shear rate for every size: sizes with rates of their own may give it to fewer digits
    rows = sorted((g for g in kernel["groups"] if abs(g["G_1_s"] / G - 1.0) <= G_MATCH_REL), key=lambda g: g["N"])
    if not rows:
        raise ValueError(f"no (N, G = {G}) rows in the kernel")
    vp = rows[0]["v_m3"] / rows[0]["N"]
    n_max = rows[-1]["N"]
    Np = geometric_grid(1.0, n_max, ratio)
    Np[-1] = n_max
    x = Np * vp
    d = kernel.get("daughter") or {}
    f = d.get("fit")
    daughters = BetaDaughters(f["nu"], f["alpha"]) if f else UniformBinary()
    v_tab = np.array([r["v_m3"] for r in rows])
    lo = np.array([r["rate_lo_1_s"] for r in rows])
    hi = np.array([r["rate_hi_1_s"] for r in rows])

    def make(r):
        tab = tabulated_rate(v_tab, r)
        return lambda v: np.where(v >= v_tab[0] * (1 - 1e-12), tab(v), 0.0)

    N0 = np.zeros_like(x)
    N0[-1] = 1.0
    sols = []
    q = band(x, v_tab, lo, hi, daughters, N0, times, samples=samples, seed=seed, rate_fn=make, runs_out=sols,
             below="volume")
    # moments per draw (the quantiles of a moment are not the moment of the quantiles)
    m0 = [s.sum(axis=1) for s in sols]
    mean = [(s * Np).sum(axis=1) / s.sum(axis=1) for s in sols]
    qs = [0.025, 0.5, 0.975]
    return {"N": Np, "times": np.asarray(times), "numbers": q,
            "flocs_per_initial": np.quantile(np.array(m0), qs, axis=0),
            "mean_size": np.quantile(np.array(mean), qs, axis=0), "daughters": "fitted" if f else "uniform binary",
            "particles": float(max(np.abs((s * Np).sum(axis=1) - n_max).max() for s in sols))}
