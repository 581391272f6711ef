"""Total Lagrangian form (optional, ``physics.formulation = "total"``): the kernel
is taken in the reference configuration, once, so particles never change
neighbours and the tensile instability of the updated form (the plate
at R = 80 dx, the 40 dx plate in tension past t = 500) has nothing to act on.
Not in the thesis's schemes; it cites the total Lagrangian form as the remedy.

With X the positions at t = 0, V0_b = m_b / rho0_b and grad0 W_ab = grad W(X_a - X_b)
(on the list built once, at t = 0), every particle keeps

    M_a   = sum_b V0_b (X_b - X_a) (x) grad0 W_ab,    B_a = M_a^-1   (once)
    Fr_a  = sum_b V0_b (x_b - x_a) (x) grad0 W_ab,    F_a = Fr_a B_a  (every step)
    dFr_a = sum_b V0_b (v_b - v_a) (x) grad0 W_ab

so F is exact for any affine motion, surface included (F = I at t = 0). The
material model is the updated form's, unchanged: the velocity gradient
L = dF F^-1 = dFr Fr^-1 (B cancels) drives the Jaumann/Hooke update of the Cauchy
stress sigma and d rho/dt = -rho tr L. The momentum equation is the reference one,

    dv_a/dt = sum_b m_b (T_a + T_b) grad0 W_ab,   T = P B / rho0^2,   P = J sigma F^-T,

in the symmetric pair form of the corrected updated scheme, so linear momentum is
conserved to round-off (for bodies of one rho0 this is the usual
sum_b V0_a V0_b (P_a B_a + P_b B_b) grad0 W_ab / m_a).

The pair loops read grad0 W and W0 from the list's cache instead of evaluating the
kernel: no square root or division per pair. Viscosity (Monaghan) is computed from
the current positions and velocities and enters as the pressure it is in the
current configuration. The updated form's pair term -Pi_ab I stands for a stress
sigma = -Pi_ab rho^2 I; its reference counterpart P B / rho0^2 with P = J sigma F^-T
and rho = rho0 / J is -Pi_ab G, G = F^-T B / J, averaged over the pair:
t -= Pi_ab (G_a + G_b) / 2. Applied along grad0 W unchanged instead, it pushed a
spinning disc (omega 0.01) across its current pair directions and the disc blew
up within half a turn (measured; the stability suite's spin_total_lagrangian). Not offered with artificial stress (nothing to
correct) or the gradient correction (built in): the spec says so. The kernel list of
t = 0 bonds only bodies that interact by the kernel: bodies that are apart at t = 0
never meet through it (a run warns), and particles that were neighbours stay
bonded however far they move (no fracture). Bodies in ``contact`` meet through the
contact term, whose own lists follow the current positions as in the updated form.
"""
from dataclasses import dataclass

from .base import Term


@dataclass
class TotalLagrangian(Term):
    total_lagrangian = True  # the stack's base loops take the total form
    hourglass: bool = False  # Ganzenmueller's hourglass control (physics.hourglass)

    @property
    def pair_antisymmetric(self):  # the hourglass force adds to a{a} directly
        return not self.hourglass

    def scene_arrays(self, scene):
        import numpy as np

        n, d = scene.n, scene.dim
        K, G = scene.K, scene.G
        return {"Vtl": scene.m / scene.rho0, "Ftl": np.zeros((n, d, d)), "Btl": np.zeros((n, d, d)),
                "Gtl": np.zeros((n, d, d)), "Fcur": np.zeros((n, d, d)),
                "Etl": 9.0 * K * G / (3.0 * K + G)}  # Young's modulus, for the hourglass control

    def pass2_pair(self, ctx):
        d = ctx.dim
        if not self.hourglass:
            return ""
        # Ganzenmueller (2015): per pair, the part of x_b - x_a that F does not give,
        # eps^a = F_a X_ab - x_ab (and eps^b), projected on the pair direction,
        # delta = (eps^a + eps^b) . x_ab / |x_ab|, pulls the pair back along x_ab:
        # m_a dv_a/dt -= alpha/2 E_ab V0_a V0_b W0_ab / |X_ab|^2 delta x_ab / |x_ab|
        # (a pair stretched beyond F X_ab has delta < 0 and is pulled together)
        # (a central pair force, equal and opposite: momentum and angular momentum kept).
        # Here d = x_a - x_b = -x_ab and the cache holds D0 = X_a - X_b = -X_ab.
        D = [f"pw{d + 1 + a}[k]" for a in range(d)]
        lines = ["hr = math.sqrt(r2)", "hir = 1.0 / hr if r2 > 0.0 else 0.0"]
        lines += [f"hD{a} = {D[a]}" for a in range(d)]
        lines += [f"he{a} = 2.0 * d{a} - (" + " + ".join(f"(Fcur[i, {a}, {b}] + Fcur[j, {a}, {b}]) * hD{b}" for b in range(d)) + ")"
                  for a in range(d)]
        lines.append("hdel = -(" + " + ".join(f"he{a} * d{a}" for a in range(d)) + ") * hir")
        lines.append("hX2 = " + " + ".join(f"hD{a} * hD{a}" for a in range(d)))
        lines.append("hiX2 = 1.0 / hX2 if hX2 > 0.0 else 0.0")
        lines.append("hc = 0.25 * P_alpha * (Etl[i] + Etl[j]) * Vtl[i] * Vtl[j] / m[i] * wfac * fw * hiX2 * hdel * hir")
        lines += [f"a{a} += hc * d{a}" for a in range(d)]  # -hc r x_ab / |x_ab| = +hc d
        return "\n".join(lines)

    def pass1_init(self, ctx):
        d = ctx.dim
        return "\n".join(f"Fr{a}{b} = 0.0" for a in range(d) for b in range(d))

    def pass1_pair(self, ctx):
        d = ctx.dim
        # x_b - x_a = -d; the stack has set vol = V0_b and g = grad0 W_ab
        return "\n".join(f"Fr{a}{b} -= vol * d{a} * g{b}" for a in range(d) for b in range(d))

    def pass1_store(self, ctx):
        d = ctx.dim
        lines = [f"Ftl[i, {a}, {b}] = Fr{a}{b}" for a in range(d) for b in range(d)]
        lines += _inverse("Fr", "Ri", d)
        # L = dFr Fr^-1 (dFr is the stack's L{a}{b}: sum V0_b (v_b - v_a) (x) grad0 W)
        for a in range(d):
            for b in range(d):
                lines.append(f"L[i, {a}, {b}] = " + " + ".join(f"L{a}{c} * Ri{c}{b}" for c in range(d)))
        lines.append("drho[i] = -rhoi * (" + " + ".join(f"L[i, {a}, {a}]" for a in range(d)) + ")")
        return "\n".join(lines)

    def update_sigma(self, ctx):
        d = ctx.dim
        # F = Fr B, J = det F, P = J sigma F^-T, sr2 <- P B / rho0^2 (sigma = sig[i])
        lines = [f"tf{a}{b} = " + " + ".join(f"Ftl[i, {a}, {c}] * Btl[i, {c}, {b}]" for c in range(d))
                 for a in range(d) for b in range(d)]
        lines += [f"Fcur[i, {a}, {b}] = tf{a}{b}" for a in range(d) for b in range(d)]
        lines += _inverse("tf", "tfi", d, det="tJ")
        lines += [f"tp{a}{b} = tJ * (" + " + ".join(f"sig[i, {a}, {c}] * tfi{b}{c}" for c in range(d)) + ")"
                  for a in range(d) for b in range(d)]
        lines.append("tr0 = 1.0 / (rho0[i] * rho0[i])")
        lines += [f"sr2[i, {a}, {b}] = tr0 * (" + " + ".join(f"tp{a}{c} * Btl[i, {c}, {b}]" for c in range(d)) + ")"
                  for a in range(d) for b in range(d)]
        # G = F^-T B / J, for the viscosity's pair pressure (viscosity.py subtracts
        # pi_ab (G_a + G_b) / 2 instead of pi_ab I; see the module doc)
        lines.append("tJi = 1.0 / tJ if tJ != 0.0 else 0.0")
        lines += [f"Gtl[i, {a}, {b}] = tJi * (" + " + ".join(f"tfi{c}{a} * Btl[i, {c}, {b}]" for c in range(d)) + ")"
                  for a in range(d) for b in range(d)]
        return "\n".join(lines)


def _inverse(m: str, out: str, d: int, det: str = "") -> list[str]:
    """Source for out = m^-1 (and det = det m if named) of a d x d matrix held in
    scalars {m}{a}{b}; an (unphysical) singular m leaves out = I."""
    dv = det or f"{out}_det"
    if d == 2:
        lines = [f"{dv} = {m}00 * {m}11 - {m}01 * {m}10"]
        cof = {(0, 0): f"{m}11", (0, 1): f"-{m}01", (1, 0): f"-{m}10", (1, 1): f"{m}00"}
    else:
        lines = [f"{dv} = ({m}00 * ({m}11 * {m}22 - {m}12 * {m}21) - {m}01 * ({m}10 * {m}22 - {m}12 * {m}20)"
                 f" + {m}02 * ({m}10 * {m}21 - {m}11 * {m}20))"]
        cof = {}
        for a in range(3):
            for b in range(3):
                r = [k for k in range(3) if k != b]  # rows of m left when column a is taken out (transposed)
                c = [k for k in range(3) if k != a]
                sign = "" if (a + b) % 2 == 0 else "-"
                cof[(a, b)] = f"{sign}({m}{r[0]}{c[0]} * {m}{r[1]}{c[1]} - {m}{r[0]}{c[1]} * {m}{r[1]}{c[0]})"
    lines.append(f"{out}_s = 1.0 / {dv} if {dv} != 0.0 else 0.0")
    for a in range(d):
        for b in range(d):
            eye = "1.0" if a == b else "0.0"
            lines.append(f"{out}{a}{b} = {cof[(a, b)]} * {out}_s if {dv} != 0.0 else {eye}")
    return lines


def build(case):
    if getattr(case.physics, "formulation", "updated") != "total":
        return None
    if case.physics.quadratic is not None:  # the quadratic-fit form (physics/quadratic_total.py)
        return None
    hg = case.physics.hourglass
    return TotalLagrangian("total_lagrangian", {"alpha": hg.alpha} if hg else {},
                           arrays=("Vtl", "Ftl", "Btl", "Gtl", "Fcur", "Etl"), keeps_sr2_symmetric=False,
                           needs_w=hg is not None, hourglass=hg is not None)
