"""The load of a rigid sphere pressed into an elastic half-space through the penalty contact's springs, on the lattice.

A model of the hertz_sphere case without SPH (docs/CONTACT3D.md): one penalty spring k = stiffness E dx per lattice
column of the block's top face (the shell indenter puts one particle over each column), in series with an elastic
half-space (Boussinesq: the displacement at distance r of a point load F is F / (pi E* r); a column's own
displacement under its load is that of a uniform pressure on its square cell, 4 ln(1 + sqrt 2) F / (pi E* dx)).
Column j carries F_j >= 0 with F_j / k + u_j = delta - r_j^2 / 2R where it touches, by an active-set solve. The ratio
of its load to Hertz's, P / (4/3 E* sqrt(R) delta^1.5), shows the penalty's own compliance (a very stiff spring
gives the lattice's Hertz) apart from the SPH block's.

    python benchmarks/hertz_penalty_model.py                  # R 10, E 1, nu 0.3, stiffness 1, 4 and 1e6
    python benchmarks/hertz_penalty_model.py --radius 20 --stiffness 1
"""
from __future__ import annotations

import argparse

import numpy as np

from sphbench.reference.analytic import hertz_sphere_load


def load(delta: float, R: float, E: float, nu: float, stiffness: float, n: int = 12) -> float:
    """Total load at the indenter's displacement delta past first touch (dx = 1, columns within n of the axis)."""
    Es = E / (1.0 - nu * nu)
    g = np.arange(-n, n + 1, dtype=float)
    X, Y = (a.ravel() for a in np.meshgrid(g, g))
    gap = (X ** 2 + Y ** 2) / (2.0 * R)
    r = np.hypot(X[:, None] - X[None, :], Y[:, None] - Y[None, :])
    with np.errstate(divide="ignore"):
        G = 1.0 / (np.pi * Es * r)
    G[r == 0] = 4.0 * np.log(1.0 + np.sqrt(2.0)) / (np.pi * Es)
    A = G + np.eye(len(X)) / (stiffness * E)
    act = gap < delta
    F = np.zeros(len(X))
    for _ in range(100):
        F = np.zeros(len(X))
        F[act] = np.linalg.solve(A[np.ix_(act, act)], (delta - gap)[act])
        w = A @ F - (delta - gap)
        drop, add = act & (F < 0.0), ~act & (w < -1e-12)
        if not drop.any() and not add.any():
            break
        act = (act & ~drop) | add
    return float(F.sum())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--radius", type=float, default=10.0)
    ap.add_argument("--E", type=float, default=1.0)
    ap.add_argument("--nu", type=float, default=0.3)
    ap.add_argument("--stiffness", type=float, nargs="*", default=[1.0, 4.0, 1e6])
    a = ap.parse_args()
    depths = [0.1, 0.2, 0.3, 0.5, 0.75, 1.0]
    Es = a.E / (1.0 - a.nu ** 2)
    print(f"R {a.radius:g}: P / P_Hertz at delta " + " ".join(f"{d:g}" for d in depths) + "; relative RMS error, delta <= 1")
    dd = np.linspace(0.02, 1.0, 50)
    for s in a.stiffness:
        ratios = [load(d, a.radius, a.E, a.nu, s) / hertz_sphere_load(Es, a.radius, d) for d in depths]
        P = np.array([load(d, a.radius, a.E, a.nu, s) for d in dd])
        ph = hertz_sphere_load(Es, a.radius, dd)
        err = np.sqrt(np.mean((P - ph) ** 2)) / np.sqrt(np.mean(ph ** 2))
        print(f"  stiffness {s:g}: " + " ".join(f"{q:.2f}" for q in ratios) + f"; {err:.3f}")


if __name__ == "__main__":
    main()
