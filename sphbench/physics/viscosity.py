"""Monaghan artificial viscosity (thesis 2.60), only for approaching pairs:
    Pi_ab = (-alpha c_ab mu_ab + beta mu_ab^2) / rho_ab,
    mu_ab = h min(v_ab.r_ab, 0) / (r_ab^2 + 0.01 h^2)
subtracted from the diagonal of the pair stress tensor. A receding pair has
mu_ab = 0, hence Pi_ab = 0 exactly: written with min() rather than a branch, so
the pair loop stays vectorisable (stack.py)."""
from .base import Term


class Viscosity(Term):
    def pass2_pair(self, ctx):
        d = ctx.dim
        vr = " + ".join(f"(vi{a} - v[j, {a}]) * d{a}" for a in range(d))
        if ctx.total:
            # the total Lagrangian form (total_lagrangian.py): the pair's pressure Pi_ab of
            # the current configuration, per unit of the reference gradient
            diag = "\n".join(f"t{a}{b} -= pi_ab * 0.5 * (Gtl[i, {a}, {b}] + Gtl[j, {a}, {b}])"
                              for a in range(d) for b in range(d))
        else:
            diag = "\n".join(f"t{a}{a} -= pi_ab" for a in range(d))
        return f"""vr = {vr}
mu_ab = h * min(vr, 0.0) / (r2 + 0.01 * h * h)
pi_ab = (-P_alpha * 0.5 * (csi + cs[j]) * mu_ab + P_beta * mu_ab * mu_ab) / (0.5 * (rhoi + rho[j]))
{diag}"""


def build(case):
    v = case.physics.viscosity
    if v is None or (v.alpha == 0 and v.beta == 0):
        return None
    return Viscosity("viscosity", {"alpha": v.alpha, "beta": v.beta})
