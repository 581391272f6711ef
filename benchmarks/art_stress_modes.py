"""Linear modes of a free 2D lattice with the artificial stress: why its pairs = "all" form grows.

Small motions u about a rest lattice (no prestress), every particle taken as in tension
(R = -eps sigma / rho^2, sigma = C : G u, plane strain). The elastic acceleration is
-K_el u with K_el = G^T C G (symmetric); the artificial stress adds
eps G_phi^T C G u, G_phi the SPH gradient with each pair weighted by its pair factor phi
(f^n for "all", f^n - f0^n = 0 at the rest lattice for "relative"). Prints the smallest
eigenvalue (omega^2 < 0: a mode that grows), the fastest growth rate |Im omega| and, for
that mode, |G u| / |G_phi u| (docs/PHYSICS.md 2.6).

    python benchmarks/art_stress_modes.py [--n 12] [--eps 0.3] [--power 6]
"""
import argparse
import math

import numpy as np


def cubic(q):
    return np.where(q < 1, 1 - 1.5 * q ** 2 + 0.75 * q ** 3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))


def dcubic(q):
    return np.where(q < 1, -3 * q + 2.25 * q ** 2, np.where(q < 2, -0.75 * (2 - q) ** 2, 0.0))


def operators(n, h_over_dx=1.5, E=1.0, nu=0.3, rho=1.0):
    """Gradient D(weights) (4N x 2N), stress S (4N x 4N: L -> sigma) and force F(weights)
    (2N x 4N: sigma -> m a) of an n x n lattice of spacing 1."""
    X = np.array([[i, j] for i in range(n) for j in range(n)], float)
    N, h, V = len(X), h_over_dx, 1.0
    m = rho * V
    c2 = 10.0 / (7.0 * math.pi * h * h)
    d = X[None, :, :] - X[:, None, :]  # x_j - x_i
    r = np.linalg.norm(d, axis=2)
    np.fill_diagonal(r, 1.0)
    inside = (r < 2 * h) & ~np.eye(N, dtype=bool)
    gradW = np.where(inside[:, :, None], -d / r[:, :, None] * (c2 / h) * dcubic(r / h)[:, :, None], 0.0)
    f = np.where(inside, cubic(r / h) / cubic(1.0 / h), 0.0)
    lam, G = E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))
    idx = np.arange(N)

    def D(w):
        out = np.zeros((N, 2, 2, N, 2))
        gw = gradW * w[:, :, None]
        for a in range(2):
            for b in range(2):
                out[:, a, b, :, a] += V * gw[:, :, b]
                out[idx, a, b, idx, a] -= V * gw[:, :, b].sum(1)
        return out.reshape(4 * N, 2 * N)

    def F(w):
        out = np.zeros((N, 2, N, 2, 2))
        gw = gradW * w[:, :, None]
        for a in range(2):
            for b in range(2):
                out[idx, a, idx, a, b] += m / rho ** 2 * gw[:, :, b].sum(1)
                out[:, a, :, a, b] += m / rho ** 2 * gw[:, :, b]
        return out.reshape(2 * N, 4 * N) / m

    S = np.zeros((N, 2, 2, N, 2, 2))
    for a in range(2):
        for b in range(2):
            S[idx, a, b, idx, a, b] += G
            S[idx, a, b, idx, b, a] += G
            if a == b:
                for c in range(2):
                    S[idx, a, a, idx, c, c] += lam
    return D, S.reshape(4 * N, 4 * N), F, f, inside


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=12)
    ap.add_argument("--eps", type=float, default=0.3)
    ap.add_argument("--power", type=float, default=6.0)
    a = ap.parse_args()
    D, S, F, f, inside = operators(a.n)
    one = inside.astype(float)
    Kel = -F(one) @ S @ D(one)
    forms = {"elastic only": None, "all (f^n)": f ** a.power, "relative (f^n - f0^n)": f ** a.power - f ** a.power}
    for name, w in forms.items():
        K = Kel if w is None else Kel + a.eps * F(w) @ S @ D(one)
        ev, vec = np.linalg.eig(K)
        k = int(np.argmin(ev.real))
        rate = np.abs(np.sqrt(ev.astype(complex)).imag).max()
        line = f"{name:24s} min omega^2 {ev.real.min():+.3e}  fastest growth {rate:.3e} per time unit"
        if w is not None and rate > 1e-6:
            u = vec[:, k].real
            line += f"  |G u| / |G_phi u| {np.linalg.norm(D(one) @ u) / np.linalg.norm(D(w) @ u):.3f}"
        print(line)


if __name__ == "__main__":
    main()
