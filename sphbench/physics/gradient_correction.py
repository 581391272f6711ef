"""Kernel gradient correction of the velocity gradient (Randles & Libersky 1996,
Bonet & Lok 1999), optional.

Near a free surface the kernel sum misses the particles outside the body, so
the SPH velocity gradient under-reads the strain rate of the surface particles
(the thesis's "fuzzy" surface, 4.2). The correction makes it exact for any
linear velocity field, at the surface too:

    M_a   = sum_b V_b (x_b - x_a) (x) grad_a W_ab
    L_a   = L_a^SPH  M_a^-1

and the density rate is taken from the corrected divergence,
d rho_a / dt = -rho_a tr(L_a). Only the strain and spin rates (hence the stress
update) change; the momentum equation keeps its symmetric pair form, so linear
momentum is still conserved to round-off. M_a is left uncorrected where it is
nearly singular (an isolated particle): det(M_a) < 1e-3.
"""
from dataclasses import dataclass

from .base import Term


@dataclass
class GradientCorrection(Term):
    # also correct the momentum equation's pair term (sr2 <- sr2 B); the plain
    # correction changes only the velocity gradient
    momentum: bool = False

    def pass1_init(self, ctx):
        d = ctx.dim
        return "\n".join(f"M{a}{b} = 0.0" for a in range(d) for b in range(d))

    def pass1_pair(self, ctx):
        d = ctx.dim
        return "\n".join(f"M{a}{b} -= vol * d{a} * g{b}" for a in range(d) for b in range(d))

    def pass1_store(self, ctx):
        d = ctx.dim
        if d == 2:
            inv = """det = M00 * M11 - M01 * M10
if det > 1e-3:
    I00 = M11 / det
    I01 = -M01 / det
    I10 = -M10 / det
    I11 = M00 / det
else:
    I00 = 1.0
    I01 = 0.0
    I10 = 0.0
    I11 = 1.0"""
        else:
            inv = """det = (M00 * (M11 * M22 - M12 * M21) - M01 * (M10 * M22 - M12 * M20) + M02 * (M10 * M21 - M11 * M20))
if det > 1e-3:
    I00 = (M11 * M22 - M12 * M21) / det
    I01 = (M02 * M21 - M01 * M22) / det
    I02 = (M01 * M12 - M02 * M11) / det
    I10 = (M12 * M20 - M10 * M22) / det
    I11 = (M00 * M22 - M02 * M20) / det
    I12 = (M02 * M10 - M00 * M12) / det
    I20 = (M10 * M21 - M11 * M20) / det
    I21 = (M01 * M20 - M00 * M21) / det
    I22 = (M00 * M11 - M01 * M10) / det
else:
    I00 = 1.0; I01 = 0.0; I02 = 0.0
    I10 = 0.0; I11 = 1.0; I12 = 0.0
    I20 = 0.0; I21 = 0.0; I22 = 1.0"""
        lines = [inv]
        for a in range(d):
            for b in range(d):
                lines.append(f"L[i, {a}, {b}] = " + " + ".join(f"L{a}{k} * I{k}{b}" for k in range(d)))
        lines.append("drho[i] = -rhoi * (" + " + ".join(f"L[i, {a}, {a}]" for a in range(d)) + ")")
        if self.momentum:
            lines += [f"Bc[i, {a}, {b}] = I{a}{b}" for a in range(d) for b in range(d)]
        return "\n".join(lines)

    def update_sigma(self, ctx):
        d = ctx.dim
        if not self.momentum:
            return ""
        # sr2 <- (sigma / rho^2) B: the pair term (sr2_i B_i + sr2_j B_j) grad_i W_ij stays
        # antisymmetric in i, j, so momentum is conserved
        lines = [f"q{a}{b} = " + " + ".join(f"sr2[i, {a}, {k}] * Bc[i, {k}, {b}]" for k in range(d))
                 for a in range(d) for b in range(d)]
        lines += [f"sr2[i, {a}, {b}] = q{a}{b}" for a in range(d) for b in range(d)]
        return "\n".join(lines)


def build(case):
    gc = case.physics.gradient_correction
    if not gc:
        return None
    if gc == "momentum":
        return GradientCorrection("gradient_correction_momentum", arrays=("Bc",), keeps_sr2_symmetric=False,
                                  momentum=True)
    return GradientCorrection("gradient_correction")
