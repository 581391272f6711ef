"""Total Lagrangian form with a quadratic-fit reference gradient and its residual
stabilisation (``physics.formulation = "total"`` with ``physics.quadratic``): bending
stiffness that is right at free surfaces without a tuned coefficient (docs/BENDING.md).

Each particle a fits the current relative positions of its reference neighbours with
a polynomial of second degree in the reference offsets X_ab = X_b - X_a,

    x_b - x_a ~ C_a p(X_ab),   p = (X / h, X (x) X / h^2)   (5 monomials in 2D, 9 in 3D),

by weighted least squares, weights w_ab = V0_b W0_ab:

    A_a  = sum_b w_ab p_ab p_ab^T  (+ lam on the quadratic block),  q_ab = A_a^-1 p_ab w_ab
    C_a  = sum_b (x_b - x_a) (x) q_ab,   F_a = C_a[:, :d] / h,   dF_a = sum_b (v_b - v_a) (x) q_ab[:d] / h.

F is exact for every quadratic motion, at the surface too (the B-corrected gradient of
the "total" form is exact only for linear motion; in bending the surface strain is
read at the centre of the truncated support, inside the body: the free-surface
deficit). The momentum equation is the variational one of the energy sum_a V0_a psi(F_a):

    m_a dv_a/dt = sum_b (T_a p_ab w_ab - T_b p_ba w_ba),   T_a = V0_a P_a A_a^-1[:d, :] / h,

P = J sigma F^-T; equal and opposite per pair (linear momentum to round-off) and
objective (angular momentum). The zero-energy modes of a particle gradient are held by
the residual of the same fit, r_ab = (x_b - x_a) - C_a p_ab, as the energy

    E_s = sum_a (alpha G_a V0_a / 2 h^2) sum_b w_ab |r_ab|^2.

Because C_a minimises sum_b w_ab |r_ab|^2 (plus the ridge), the derivative of E_s at
fixed C_a is its whole derivative, so its force is a pair force,
m_a dv_a/dt += beta_a w_ab r_ab - beta_b w_ba r_ba (beta = alpha G V0 / h^2), it
conserves energy, momentum and angular momentum, and it is zero for every quadratic
motion: bending is (to the cubic remainder of the mode shape) untouched by it, so the
bending stiffness does not depend on alpha. lam = 1e-8 (monomials scaled by h) only
makes A invertible where the support cannot resolve a square (2 particles through a
thickness): there it keeps the linear fit in that direction.
Viscosity enters as in the total form (physics/total_lagrangian.py), with F from the fit.
``physics.quadratic.cell_quadrature`` adds each particle's strain energy over its own
lattice cell from the fit's strain gradient (cell_gradient_lines): one strain per
particle is the midpoint rule, which gives a strip of N particles through its thickness
(1 - 1 / N^2) of its bending energy.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Term
from .total_lagrangian import _inverse

RIDGE = 1e-8  # on the quadratic block of A (monomials scaled by h)


def monomials(dim: int) -> list[tuple[int, ...]]:
    """The fit's monomials as tuples of axes: (a,) linear, (a, b) with a <= b quadratic."""
    lin = [(a,) for a in range(dim)]
    quad = [(a, b) for a in range(dim) for b in range(a, dim)]
    return lin + quad


def _p_exprs(dim: int, X: list[str], s: str) -> list[str]:
    """Source of the monomials p(X) (X: names of the offset's components, s: 1/h)."""
    out = []
    for mono in monomials(dim):
        if len(mono) == 1:
            out.append(f"{X[mono[0]]} * {s}")
        else:
            out.append(f"{X[mono[0]]} * {X[mono[1]]} * ({s} * {s})")
    return out


def fit_matrices(X: np.ndarray, V: np.ndarray, start: np.ndarray, idx: np.ndarray, W: np.ndarray,
                 h: float, shift: np.ndarray | None = None, held: np.ndarray | None = None):
    """A_a^-1 (n, m, m) of the fit (module doc) on the reference positions X, volumes V,
    list (start, idx) and kernel values W per entry, and sum_b w_ab |X_ab|^2 (n,). The
    fit of a particle that is not ``held`` sees each neighbour at X_b + shift_b (a clamped
    particle on its clamp face); a held particle's fit is on X."""
    n, d = X.shape
    mons = monomials(d)
    m = len(mons)
    rows = np.repeat(np.arange(n), np.diff(start))
    D = X[idx] - X[rows]
    if shift is not None:
        D = np.where(held[rows][:, None], D, D + shift[idx] - shift[rows])
    D = D / h
    p = np.empty((len(idx), m))
    for c, mono in enumerate(mons):
        p[:, c] = D[:, mono[0]] if len(mono) == 1 else D[:, mono[0]] * D[:, mono[1]]
    w = V[idx] * W
    A = np.zeros((n, m, m))
    np.add.at(A, rows, (w[:, None, None] * p[:, :, None] * p[:, None, :]))
    A[:, d:, d:] += RIDGE * np.eye(m - d)
    m2 = np.bincount(rows, weights=w * np.sum(D * D, axis=1) * h * h, minlength=n)
    return np.linalg.inv(A), m2


def clamp_shift(scene) -> tuple[np.ndarray, np.ndarray]:
    """(shift, held): the move of each clamped particle onto its clamp face (zero for the
    others) and which particles a clamp condition holds. The face of a clamp is the plane
    half-way between its outermost clamped row and the body's first free row, on each axis
    and side where the body goes on beyond the clamp; a clamped particle goes to the
    nearest face."""
    from ..geometry import select

    case = scene.case
    n, d = scene.n, scene.dim
    shift = np.zeros((n, d))
    held = np.zeros(n, bool)
    for c in case.conditions:
        if c.kind != "clamp":
            continue
        group = scene.group if scene.group is not None else scene.body  # declared body of each particle
        members = np.flatnonzero(group == [b.name for b in case.bodies].index(c.body))
        pick = members[select(case.spacing, c.select, scene.x[members])]
        rest = np.setdiff1d(members, pick)
        held[pick] = True
        faces = []  # (axis, plane)
        for a in range(d):
            cmin, cmax = scene.x[pick, a].min(), scene.x[pick, a].max()
            tol = 1e-9 * case.spacing
            above = scene.x[rest, a][scene.x[rest, a] > cmax + tol]
            below = scene.x[rest, a][scene.x[rest, a] < cmin - tol]
            if len(above):
                faces.append((a, 0.5 * (cmax + above.min())))
            if len(below):
                faces.append((a, 0.5 * (cmin + below.max())))
        if not faces:
            continue
        dist = np.array([np.abs(scene.x[pick, a] - pl) for a, pl in faces])
        near = np.argmin(dist, axis=0)
        for k, (a, pl) in enumerate(faces):
            sel = pick[near == k]
            shift[sel, a] = pl - scene.x[sel, a]
    return shift, held


@dataclass
class QuadraticTotalLagrangian(Term):
    total_lagrangian = True  # the stack's base loops take the total form
    pair_antisymmetric = False  # adds to a{a} directly (the total form keeps full rows anyway)

    def scene_arrays(self, scene):
        from .. import kernels, neighbours

        n, d = scene.n, scene.dim
        h = scene.h
        m = len(monomials(d))
        V = scene.m / scene.rho0
        start, idx = neighbours.build(scene.x, scene.body, scene.kernel_mask, 2.0 * h)
        rows = np.repeat(np.arange(n), np.diff(start))
        r = np.linalg.norm(scene.x[idx] - scene.x[rows], axis=1)
        f = np.vectorize(getattr(kernels, kernels.PAIR_SHAPE_FUNCTIONS[scene.case.kernel.kind][0]))
        W = scene.wfac * f(r / h)
        shift, held = clamp_shift(scene)
        Ainv, m2 = fit_matrices(scene.x, V, start, idx, W, h, shift, held)
        eq = np.where(held, 0.0, 1.0)  # a clamped particle is rigid: no strain or residual energy
        # beta = 2 G V0 d / sum_b w_ab |X_ab|^2: with alpha = 1 a residual r_ab = eps X_ab is
        # charged the shear energy G eps:eps V0 of the strain eps (module doc)
        bq = eq * 2.0 * scene.G * V * d / np.where(m2 > 0.0, m2, np.inf)
        extra = {}
        if self.cell:
            # the cell term's coefficient V0 dx^2 / 12 (dx = V0^(1/d), the lattice cell) and
            # the Lame constant lambda = K - 2 G / 3 (plane strain in 2D, as the stress update)
            extra = {"gq": eq * V * V ** (2.0 / d) / 12.0, "lq": scene.K - 2.0 * scene.G / 3.0,
                     "hq": np.full(n, 1.0 / h)}
        return {**extra, "Vtl": V, "Btl": np.zeros((n, d, d)), "Gtl": np.zeros((n, d, d)), "Fq": np.zeros((n, d, d)),
                "Aq": Ainv, "Ah": eq[:, None, None] * Ainv[:, :d, :] / h, "Cq": np.zeros((n, d, m)),
                "Tq": np.zeros((n, d, m)), "bq": bq, "Sq": shift, "eq": eq}

    cell: bool = False  # the cell-integrated strain energy (cell_gradient_lines)

    def _m(self, d):
        return len(monomials(d))

    def pass1_init(self, ctx):
        d, m = ctx.dim, self._m(ctx.dim)
        lines = [f"qA{c}{e} = Aq[i, {c}, {e}]" for c in range(m) for e in range(m)]
        lines += [f"qC{a}_{c} = 0.0" for a in range(d) for c in range(m)]
        lines += [f"qD{a}{b} = 0.0" for a in range(d) for b in range(d)]
        lines += [f"qsi{a} = Sq[i, {a}]" for a in range(d)]
        lines.append("qei = eq[i]")
        return "\n".join(lines)

    def pass1_pair(self, ctx):
        d, m = ctx.dim, self._m(ctx.dim)
        # the cache holds X_a - X_b (= -X_ab) in pw[d+1:2d+1]; x_b - x_a = -d, v_b - v_a = u
        # a clamped neighbour is seen on its clamp face: X_b + S_b, x_b + S_b (S = 0 elsewhere)
        # (a clamped particle's own fit sees its neighbours where they are: qei = 0)
        lines = [f"qS{a} = qei * (Sq[j, {a}] - qsi{a})" for a in range(d)]
        lines += [f"qX{a} = qS{a} - pw{d + 1 + a}[k]" for a in range(d)]
        lines += [f"qx{a} = qS{a} - d{a}" for a in range(d)]
        lines += [f"qp{c} = {e}" for c, e in enumerate(_p_exprs(d, [f"qX{a}" for a in range(d)], "inv_h"))]
        lines.append("qw = vol * wfac * fw")
        lines += [f"qq{c} = qw * (" + " + ".join(f"qA{c}{e} * qp{e}" for e in range(m)) + ")" for c in range(m)]
        lines += [f"qC{a}_{c} += qx{a} * qq{c}" for a in range(d) for c in range(m)]
        lines += [f"qD{a}{b} += u{a} * qq{b}" for a in range(d) for b in range(d)]
        return "\n".join(lines)

    def pass1_store(self, ctx):
        d, m = ctx.dim, self._m(ctx.dim)
        lines = [f"Cq[i, {a}, {c}] = qC{a}_{c}" for a in range(d) for c in range(m)]
        lines += [f"qF{a}{b} = qC{a}_{b} * inv_h" for a in range(d) for b in range(d)]
        lines += _inverse("qF", "qFi", d)
        # L = dF F^-1, dF = sum (v_b - v_a) (x) q_ab[:d] / h
        lines += [f"L[i, {a}, {b}] = eq[i] * inv_h * (" + " + ".join(f"qD{a}{c} * qFi{c}{b}" for c in range(d)) + ")"
                  for a in range(d) for b in range(d)]
        lines += [f"Fq[i, {a}, {b}] = qF{a}{b}" for a in range(d) for b in range(d)]
        lines.append("drho[i] = -rhoi * (" + " + ".join(f"L[i, {a}, {a}]" for a in range(d)) + ")")
        return "\n".join(lines)

    def update_sigma(self, ctx):
        d, m = ctx.dim, self._m(ctx.dim)
        # F from the fit, J = det F, P = J sigma F^-T, T = V0 P A^-1[:d, :] / h
        lines = [f"qf{a}{b} = Fq[i, {a}, {b}]" for a in range(d) for b in range(d)]
        lines += _inverse("qf", "qfi", d, det="qJ")
        lines += [f"qP{a}{b} = qJ * (" + " + ".join(f"sig[i, {a}, {c}] * qfi{b}{c}" for c in range(d)) + ")"
                  for a in range(d) for b in range(d)]
        # a clamped particle is rigid: it keeps zero stress (its L is zero)
        lines += [f"sig[i, {a}, {b}] *= eq[i]" for a in range(d) for b in range(d)]
        lines.append("qV = Vtl[i]")
        lines += [f"Tq[i, {a}, {c}] = qV * (" + " + ".join(f"qP{a}{b} * Ah[i, {b}, {c}]" for b in range(d)) + ")"
                  for a in range(d) for c in range(m)]
        if self.cell:
            lines += cell_gradient_lines(d)
        # the base pair tensor carries only the viscosity: G = F^-T B / J as in the total form
        lines += [f"sr2[i, {a}, {b}] = 0.0" for a in range(d) for b in range(d)]
        lines.append("qJi = 1.0 / qJ if qJ != 0.0 else 0.0")
        lines += [f"Gtl[i, {a}, {b}] = qJi * (" + " + ".join(f"qfi{c}{a} * Btl[i, {c}, {b}]" for c in range(d)) + ")"
                  for a in range(d) for b in range(d)]
        return "\n".join(lines)

    def pass2_init(self, ctx):
        d, m = ctx.dim, self._m(ctx.dim)
        lines = ["qs = 1.0 / h", "qVi = Vtl[i]", "qbi = P_alpha * bq[i]", "qim = 1.0 / mi"]
        lines += [f"qsi{a} = Sq[i, {a}]" for a in range(d)]
        lines += [f"qT{a}_{c} = Tq[i, {a}, {c}]" for a in range(d) for c in range(m)]
        lines += [f"qC{a}_{c} = Cq[i, {a}, {c}]" for a in range(d) for c in range(m)]
        return "\n".join(lines)

    def pass2_pair(self, ctx):
        d, m = ctx.dim, self._m(ctx.dim)
        lines = [f"qS{a} = Sq[j, {a}] - qsi{a}" for a in range(d)]
        lines += [f"qX{a} = qS{a} - pw{d + 1 + a}[k]" for a in range(d)]
        pab = _p_exprs(d, [f"qX{a}" for a in range(d)], "qs")
        lines += [f"qp{c} = {e}" for c, e in enumerate(pab)]
        # p(X_ba) = p(-X_ab): the linear monomials change sign, the quadratic ones do not
        sgn = ["-" if len(mono) == 1 else "" for mono in monomials(d)]
        lines.append("qW = wfac * fw")
        lines.append("qwab = Vtl[j] * qW")
        lines.append("qwba = qVi * qW")
        for a in range(d):
            own = " + ".join(f"qT{a}_{c} * qp{c}" for c in range(m))
            other = " + ".join(f"{sgn[c]}Tq[j, {a}, {c}] * qp{c}" for c in range(m))
            fit_a = " + ".join(f"qC{a}_{c} * qp{c}" for c in range(m))
            fit_b = " + ".join(f"{sgn[c]}Cq[j, {a}, {c}] * qp{c}" for c in range(m))
            # residuals r_ab = (x_b - x_a) - C_a p_ab and r_ba = (x_a - x_b) - C_b p_ba
            lines.append(f"qra{a} = qS{a} - d{a} - ({fit_a})")
            lines.append(f"qrb{a} = d{a} - qS{a} - ({fit_b})")
            lines.append(f"a{a} += qim * (qwab * ({own}) - qwba * ({other}) "
                         f"+ qbi * qwab * qra{a} - P_alpha * bq[j] * qwba * qrb{a})")
        return "\n".join(lines)


def cell_gradient_lines(d: int) -> list[str]:
    """Source (update_sigma, after T_a) adding the cell term's share to T_a.

    One strain per particle integrates the strain energy over the body with the midpoint
    rule: a bending strain varies linearly across each particle's cell, and its energy
    over N cells through a thickness t is (t^3 / 12)(1 - 1 / N^2) of the exact one. The
    fit's quadratic coefficients hold the second derivatives of the motion,
    H_k = dF / dX_k, so each particle integrates over its own cell (side dx, dx^d = V0)
    the quadratic expansion psi(E_a + xi . grad E): with g_k = dE / dX_k = sym(F^T H_k)
    (the Green strain's gradient: objective) and psi(g) = lambda / 2 (tr g)^2 + mu g : g,

        E_c = sum_a gq_a sum_k psi(g_k),   gq = V0 dx^2 / 12,

    (the cross term averages to zero over the cell). Its derivative with respect to the
    fit C_a = sum_b (x_b - x_a) (x) q_ab is Z_a (d x m), and the pair form of the
    momentum equation takes it as T_a += Z_a A_a^-1 (T_a = dE / dC_a A_a^-1 for any
    energy of C_a), so the force stays equal and opposite per pair and conservative.
    Exact for a bent strip: sum over rows of (y_r^2 + dx^2 / 12) dx = t^3 / 12."""
    mons = monomials(d)
    col = {mo: c for c, mo in enumerate(mons)}
    m = len(mons)
    lines = ["qgc = gq[i]", "qla = lq[i]", "qih = hq[i]"]  # hq = 1 / h (the update has no h)
    # H[i][J][K] = d2 x_i / dX_J dX_K from C[:, (J, K)]: (2 if J == K else 1) / h^2
    for i in range(d):
        for J in range(d):
            for K in range(d):
                c = col[(min(J, K), max(J, K))]
                f = "2.0" if J == K else "1.0"
                lines.append(f"qH{i}{J}{K} = {f} * Cq[i, {i}, {c}] * (qih * qih)")
    for k in range(d):
        # g_k = sym(F^T H_k), S_k = lambda tr g_k I + 2 mu g_k
        for J in range(d):
            for L in range(d):
                if J <= L:
                    a = " + ".join(f"qf{i}{J} * qH{i}{L}{k}" for i in range(d))
                    b = " + ".join(f"qf{i}{L} * qH{i}{J}{k}" for i in range(d))
                    lines.append(f"qg{J}{L} = 0.5 * ({a} + {b})")
        lines.append("qtr = " + " + ".join(f"qg{J}{J}" for J in range(d)))
        for J in range(d):
            for L in range(d):
                lo, hi = min(J, L), max(J, L)
                lines.append(f"qs{J}{L} = qgc * (2.0 * Gi * qg{lo}{hi}" + (" + qla * qtr)" if J == L else ")"))
        # dE/dF += sum_k H_k S_k,  dE/dH[i][L][k] = (F S_k)[i][L]
        for i in range(d):
            for J in range(d):
                term = " + ".join(f"qH{i}{L}{k} * qs{L}{J}" for L in range(d))
                lines.append(f"qZF{i}{J} = {'' if k == 0 else f'qZF{i}{J} + '}{term}")
            for L in range(d):
                lines.append(f"qZH{i}{L}{k} = " + " + ".join(f"qf{i}{J} * qs{J}{L}" for J in range(d)))
    # Z = dE/dC: the linear columns through F = C[:, :d] / h, the quadratic ones through H
    for i in range(d):
        for c, mo in enumerate(mons):
            if len(mo) == 1:
                lines.append(f"qZ{i}_{c} = qZF{i}{mo[0]} * qih")
            elif mo[0] == mo[1]:
                lines.append(f"qZ{i}_{c} = 2.0 * qZH{i}{mo[0]}{mo[0]} * (qih * qih)")
            else:
                J, K = mo
                lines.append(f"qZ{i}_{c} = (qZH{i}{J}{K} + qZH{i}{K}{J}) * (qih * qih)")
    lines += [f"Tq[i, {i}, {c}] += " + " + ".join(f"qZ{i}_{e} * Aq[i, {e}, {c}]" for e in range(m))
              for i in range(d) for c in range(m)]
    return lines


def build(case):
    qd = case.physics.quadratic
    if qd is None or case.physics.formulation != "total":
        return None
    arrays = ("Vtl", "Btl", "Gtl", "Fq", "Aq", "Ah", "Cq", "Tq", "bq", "Sq", "eq")
    if qd.cell_quadrature:
        arrays += ("gq", "lq", "hq")
    term = QuadraticTotalLagrangian("quadratic_total", {"alpha": qd.stabilisation}, arrays=arrays,
                                    keeps_sr2_symmetric=False, needs_w=True)
    term.cell = bool(qd.cell_quadrature)
    return term
