"""Linear modal analysis of the discrete oscillating plate: the bending period each total-form stiffness gives, without time stepping (docs/BENDING.md).

The plate of catalogue/oscillating_plate.toml (L = 10, t = 1, clamp 1.0 deep, E 1, nu 0.3975,
rho 1, plane strain) on the lattice of N particles through the thickness. For small
motion the total forms are linear elasticity with the stiffness K = sum_a V0_a B_a^T D B_a
(B_a: the strain of particle a from its gradient weights G_ab) plus, for the quadratic
form, the residual energy's alpha sum_a beta_a R_a^T W_a R_a. The generalised eigenproblem
K phi = omega^2 M phi on the free particles gives the period of the mode nearest the
first cantilever mode; the engine's runs reproduce it (N = 6: 1.0302 both). ``--fem``
gives the plane-strain continuum's period (scikit-fem, 8-node quadrilaterals), the
reference the discretisation converges to. The unstabilised total form has zero-energy
modes that overlap the cantilever mode at 10 and more across (the pick then lands on one:
2.42 at 10); its runs give its period there (1.085 at 10).

    python benchmarks/plate_modal.py --scheme quadratic --n 4 6 10 20
    python benchmarks/plate_modal.py --scheme quadratic --n 6 10 --alpha 0.5 1 2
    python benchmarks/plate_modal.py --scheme total --n 4 6 10
    python benchmarks/plate_modal.py --fem
"""
from __future__ import annotations

import argparse
import math

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from scipy.spatial import cKDTree

from sphbench.mode_shapes import cantilever_shape, plate_omega
from sphbench.physics.quadratic_total import RIDGE, monomials

E, NU, RHO, T, L, CLAMP = 1.0, 0.3975, 1.0, 1.0, 10.0, 1.0


def _cubic(q):
    return np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))


def _dcubic(q):
    return np.where(q < 1, -3 * q + 2.25 * q**2, np.where(q < 2, -0.75 * (2 - q) ** 2, 0.0))


def lattice(n: int, length=L):
    dx = T / n
    xs = np.arange(-CLAMP + dx / 2, length, dx)
    ys = -T / 2 + dx / 2 + dx * np.arange(n)
    return np.array([(x, y) for y in ys for x in xs]), dx


def stiffness(X, dx, scheme, alpha=1.0, hfac=1.5, wall=True):
    """The stiffness matrix (2n x 2n, dofs [u_x | u_y]) and the particles' energy volumes."""
    n, d = X.shape
    h = hfac * dx
    wfac = 10.0 / (7 * np.pi * h * h)
    V = np.full(n, dx * dx)
    held = X[:, 0] < 0
    pairs = cKDTree(X).query_pairs(2 * h - 1e-12, output_type="ndarray")
    a = np.concatenate([pairs[:, 0], pairs[:, 1]])
    b = np.concatenate([pairs[:, 1], pairs[:, 0]])
    Xab = X[b] - X[a]
    r = np.linalg.norm(Xab, axis=1)
    W = wfac * _cubic(r / h)
    Smat = None
    if scheme == "total":  # the B-corrected reference gradient (physics/total_lagrangian.py)
        gW = (wfac / h * _dcubic(r / h) / r)[:, None] * (-Xab)
        M = np.zeros((n, d, d))
        np.add.at(M, a, V[b, None, None] * Xab[:, :, None] * gW[:, None, :])
        G = V[b, None] * np.einsum("eji,ej->ei", np.linalg.inv(M)[a], gW)
        Ve = V
    else:  # the quadratic fit (physics/quadratic_total.py), clamped particles on the face x = 0
        Xf = X.copy()
        if wall:
            Xf[held, 0] = 0.0
        D = np.where((held[a] | (not wall))[:, None], Xab, Xf[b] - Xf[a]) / h
        mons = monomials(d)
        m = len(mons)
        p = np.stack([D[:, mo[0]] if len(mo) == 1 else D[:, mo[0]] * D[:, mo[1]] for mo in mons], axis=1)
        w = V[b] * W
        A = np.zeros((n, m, m))
        np.add.at(A, a, w[:, None, None] * p[:, :, None] * p[:, None, :])
        A[:, d:, d:] += RIDGE * np.eye(m - d)
        q = np.einsum("eij,ej->ei", np.linalg.inv(A)[a], p) * w[:, None]
        G = q[:, :d] / h
        # residual rows r_ab = u_b - u_a - sum_c (u_c - u_a) q_ac . p_ab
        order = np.argsort(a, kind="stable")
        start = np.searchsorted(a[order], np.arange(n + 1))
        rows, cols, vals = [], [], []
        for e in range(len(a)):
            ent = order[start[a[e]]:start[a[e] + 1]]
            coef = q[ent] @ p[e]
            rows += [e] * (len(ent) + 3)
            cols += [b[e], a[e], a[e]] + list(b[ent])
            vals += [1.0, -1.0, coef.sum()] + list(-coef)
        R = sp.csr_matrix((vals, (rows, cols)), shape=(len(a), n))
        m2 = np.bincount(a, weights=w * np.sum(D * D, axis=1) * h * h, minlength=n)
        keep = np.where(held[a], 0.0, 1.0) if wall else np.ones(len(a))
        Gm = E / (2 * (1 + NU))
        Smat = alpha * Gm * (R.T @ sp.diags(keep * w * 2.0 * d / m2[a] * V[a]) @ R)
        Ve = np.where(held, 0.0, V) if wall else V
    rows = [a, a + n, 2 * n + a, 2 * n + a]
    blocks = [(0, 0, 0), (n, 1, 1), (0, 2, 1), (n, 2, 0)]  # (dof offset, strain row, gradient component)
    R_, C_, V_ = [], [], []
    for (off, srow, comp) in blocks:
        rr = srow * n + a
        R_ += [rr, rr]
        C_ += [off + b, off + a]
        V_ += [G[:, comp], -G[:, comp]]
    Bm = sp.csr_matrix((np.concatenate(V_), (np.concatenate(R_), np.concatenate(C_))), shape=(3 * n, 2 * n))
    Gm = E / (2 * (1 + NU))
    lam = E / (3 * (1 - 2 * NU)) - 2 * Gm / 3
    Dm = np.array([[lam + 2 * Gm, lam, 0], [lam, lam + 2 * Gm, 0], [0, 0, Gm]])
    K = Bm.T @ sp.kron(sp.csr_matrix(Dm), sp.diags(Ve)) @ Bm
    if Smat is not None:
        K = K + sp.kron(sp.eye(2), Smat)
    return K.tocsr(), dx


def period_ratio(n, scheme="quadratic", alpha=1.0, hfac=1.5, wall=True, length=L) -> float:
    """Period of the discrete plate's first bending mode over the thin-plate theory's."""
    X, dx = lattice(n, length)
    K, _ = stiffness(X, dx, scheme, alpha, hfac, wall)
    free = np.flatnonzero(X[:, 0] > 0)
    dofs = np.concatenate([free, len(X) + free])
    Kf = K[dofs][:, dofs]
    Mf = sp.diags(np.full(len(dofs), RHO * dx * dx))
    vals, vecs = sla.eigsh(Kf, k=8, M=Mf, sigma=-1e-9, which="LM")
    mode = np.concatenate([np.zeros(len(free)), cantilever_shape(X[free, 0] / length)])
    overlap = np.abs(vecs.T @ (Mf @ mode)) / np.sqrt(np.sum(vecs * (Mf @ vecs), axis=0))
    k = int(np.argmax(overlap))
    return (2 * math.pi / math.sqrt(vals[k])) / (2 * math.pi / plate_omega(E, NU, RHO, T, length))


def fem_ratio(per_t=16, length=L) -> float:
    from skfem import Basis, BilinearForm, ElementQuad2, ElementVector, MeshQuad, asm
    from skfem.helpers import dot
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    m = MeshQuad.init_tensor(np.linspace(0, length, int(per_t * length) + 1), np.linspace(-T / 2, T / 2, per_t + 1))
    ib = Basis(m, ElementVector(ElementQuad2()), intorder=4)
    K = asm(linear_elasticity(*lame_parameters(E, NU)), ib)  # plane strain
    M = asm(BilinearForm(lambda u, v, w: RHO * dot(u, v)), ib)
    free = ib.complement_dofs(ib.get_dofs(lambda x: np.isclose(x[0], 0.0)).all())
    vals = sla.eigsh(K[free][:, free], k=1, M=M[free][:, free], sigma=0, which="LM")[0]
    return (2 * math.pi / math.sqrt(vals[0])) / (2 * math.pi / plate_omega(E, NU, RHO, T, length))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scheme", choices=["quadratic", "total"], default="quadratic")
    ap.add_argument("--n", type=int, nargs="+", default=[4, 6, 10, 20])
    ap.add_argument("--alpha", type=float, nargs="+", default=[1.0])
    ap.add_argument("--h-over-dx", type=float, default=1.5)
    ap.add_argument("--length", type=float, default=L)
    ap.add_argument("--no-wall", action="store_true", help="clamped particles stay where they are in the fit")
    ap.add_argument("--fem", action="store_true", help="the plane-strain continuum (scikit-fem)")
    args = ap.parse_args()
    if args.fem:
        for per_t in (4, 8, 16):
            print(f"fem elements through t {per_t}: period / theory {fem_ratio(per_t, args.length):.5f}")
        return
    for n in args.n:
        for al in args.alpha:
            r = period_ratio(n, args.scheme, al, args.h_over_dx, not args.no_wall, args.length)
            print(f"{args.scheme} n {n} alpha {al:g}: period / theory {r:.5f}", flush=True)


if __name__ == "__main__":
    main()
