#!/usr/bin/env /usr/bin/python3
"""Rigid-motion shielding of an aggregate at three far-field levels (docs/flow.md, "rpy").

    tools/rpy_fts_shielding.py TRAJECTORY.h5 [--frame K]

Reads the spheres of an aggflow H5MD file (frame K, default 0; equal radii) and holds them in the
rigid-body motion of the simple shear u = z e_x about their centroid. Prints the summed magnitudes
of the holding forces over free draining's (the quantity of `flow.validation: shielding`) for
  - `no_disturbance`: the RPY mobility of forces and torques alone (rpy with shear_disturbance: false);
  - `first_reflection`: each sphere's stresslet that of an isolated sphere in the imposed strain,
    its velocity field acting on the others (rpy's default, RpyFlow::rigid_motion_shielding);
  - `self_consistent`: the stresslets solved with the forces and torques (far-field FTS: every
    sphere rigid in the strain that the others' forces, torques and stresslets add to the imposed one).

Fields of a sphere of radius a at r (outside it): the translating sphere's
u = (1/8 pi mu)[(1/r + a^2/3r^3) F + (1/r^3 - a^2/r^5) r (r.F)], the rotlet (1/8 pi mu) T x r / r^3,
and the force-free sphere in strain (Batchelor & Green 1972, eq. 2.4) written with its stresslet
S = (20/3) pi mu a^3 E. A receiving sphere moves with Faxen's (1 + a^2/6 lap) u, turns with
curl u / 2 and takes the stresslet (20/3) pi mu a^3 (1 + a^2/10 lap) e, e = sym grad u. The
derivatives are central differences (step 1e-3 a). An analysis outside the solver: aggflow's rpy
flow has the first two levels; the first two printed here reproduce its validation values.
"""
import argparse
import sys

import h5py
import numpy as np

H = 1e-3  # finite-difference step, in radii


def u_force(r, f, a):
    s = np.linalg.norm(r)
    return ((1 / s + a * a / (3 * s**3)) * f + (1 / s**3 - a * a / s**5) * r * (r @ f)) / (8 * np.pi)


def u_torque(r, t, a):
    return np.cross(t, r) / np.linalg.norm(r) ** 3 / (8 * np.pi)


def u_stresslet(r, S, a):
    s = np.linalg.norm(r)
    rSr = r @ S @ r
    return -(3 / (8 * np.pi)) * rSr * r / s**5 - (3 * a * a / (40 * np.pi)) * (2 * S @ r / s**5 - 5 * rSr * r / s**7)


def grad(u, x):
    g = np.zeros((3, 3))
    for l in range(3):
        e = np.zeros(3)
        e[l] = H
        g[:, l] = (u(x + e) - u(x - e)) / (2 * H)
    return g


def lap(u, x):
    c = u(x)
    out = np.zeros_like(c)
    for l in range(3):
        e = np.zeros(3)
        e[l] = H
        out += (u(x + e) - 2 * c + u(x - e)) / (H * H)
    return out


# symmetric traceless matrices: five basis elements, and the coefficients of one in them
BASIS = []
for i, j in [(0, 0), (1, 1), (0, 1), (0, 2), (1, 2)]:
    m = np.zeros((3, 3))
    m[i, j] = m[j, i] = 1.0
    if i == j:
        m[2, 2] = -1.0
    BASIS.append(m)
BASIS_FLAT = np.array([b.flatten() for b in BASIS]).T


def coefficients(E):
    return np.linalg.lstsq(BASIS_FLAT, E.flatten(), rcond=None)[0]


def response(u, r, a):
    """Velocity, rotation and Faxen strain of a sphere at r in the field u."""
    U = u(r) + (a * a / 6) * lap(u, r)
    g = grad(u, r)
    W = 0.5 * np.array([g[2, 1] - g[1, 2], g[0, 2] - g[2, 0], g[1, 0] - g[0, 1]])
    lap_g = np.array([lap(lambda y, l=l: grad(u, y)[:, l], r) for l in range(3)]).T
    E = 0.5 * (g + g.T) + (a * a / 10) * 0.5 * (lap_g + lap_g.T)
    return U, W, coefficients(E)


def grand_fts(x, a):
    """Rows U(3), W(3), E(5) of each sphere; columns F(3), T(3), S(5) of each sphere (mu = 1)."""
    n, nd = len(x), 11
    M = np.zeros((nd * n, nd * n))
    c_s = 1.0 / ((20.0 / 3.0) * np.pi * a**3)
    for i in range(n):
        M[nd * i:nd * i + 3, nd * i:nd * i + 3] = np.eye(3) / (6 * np.pi * a)
        M[nd * i + 3:nd * i + 6, nd * i + 3:nd * i + 6] = np.eye(3) / (8 * np.pi * a**3)
        for q in range(5):
            M[nd * i + 6:nd * i + 11, nd * i + 6 + q] = -c_s * coefficients(BASIS[q])
    for j in range(n):
        for c in range(nd):
            if c < 3:
                e = np.eye(3)[c]
                field = lambda y, e=e: u_force(y, e, a)
            elif c < 6:
                e = np.eye(3)[c - 3]
                field = lambda y, e=e: u_torque(y, e, a)
            else:
                S = BASIS[c - 6]
                field = lambda y, S=S: u_stresslet(y, S, a)
            for i in range(n):
                if i != j:
                    U, W, E = response(field, x[i] - x[j], a)
                    M[nd * i:nd * i + 3, nd * j + c], M[nd * i + 3:nd * i + 6, nd * j + c] = U, W
                    M[nd * i + 6:nd * i + 11, nd * j + c] = E
    return M


def shielding(x):
    """The three ratios for spheres of radius 1 at x (positions in radii), a dict."""
    a, n, nd = 1.0, len(x), 11
    E_inf = np.zeros((3, 3))
    E_inf[0, 2] = E_inf[2, 0] = 0.5
    spin = np.array([0.0, 0.5, 0.0])
    centre = x.mean(axis=0)
    M = grand_fts(x, a)
    rhs = np.zeros(nd * n)
    free = 0.0
    for i in range(n):
        slip = np.array([centre[2], 0, 0]) + np.cross(spin, x[i] - centre) - np.array([x[i][2], 0, 0])
        rhs[nd * i:nd * i + 3] = slip
        rhs[nd * i + 6:nd * i + 11] = -coefficients(E_inf)  # rigid: no strain rate of its own
        free += 6 * np.pi * a * np.linalg.norm(slip)
    ft = np.array([nd * i + k for i in range(n) for k in range(6)])
    st = np.array([nd * i + 6 + k for i in range(n) for k in range(5)])

    def ratio(forces):
        return float(np.linalg.norm(forces.reshape(n, -1)[:, :3], axis=1).sum() / free)

    none = np.linalg.solve(M[np.ix_(ft, ft)], rhs[ft])
    isolated = np.tile(coefficients(E_inf) * (20.0 / 3.0) * np.pi * a**3, n)
    first = np.linalg.solve(M[np.ix_(ft, ft)], rhs[ft] - M[np.ix_(ft, st)] @ isolated)
    full = np.linalg.solve(M, rhs)
    return {"no_disturbance": ratio(none), "first_reflection": ratio(first), "self_consistent": ratio(full)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("trajectory")
    ap.add_argument("--frame", type=int, default=0)
    args = ap.parse_args()
    with h5py.File(args.trajectory, "r") as f:
        x = np.array(f["particles/aggregate/position/value"][args.frame])
        radius = np.array(f["particles/aggregate/radius"]) if "particles/aggregate/radius" in f else None
    a_m = float(radius.flat[0]) if radius is not None else 1e-6
    if radius is not None and np.ptp(radius) > 1e-9 * a_m:
        sys.exit("rpy_fts_shielding.py: the spheres must have equal radii")
    r = shielding(x / a_m)  # in radii; mu = 1, shear rate 1
    print(f"spheres: {len(x)}")
    for k, v in r.items():
        print(f"{k}: {v:.4f}")


if __name__ == "__main__":
    main()
