"""Monaghan artificial viscosity (thesis 2.60), only for approaching pairs:
    Pi_ab = (-alpha c_ab mu_ab + beta mu_ab^2) / rho_ab,
    mu_ab = h min(v_ab.r_ab, 0) / (r_ab^2 + 0.01 h^2)
subtracted from the diagonal of the pair stress tensor. A receding pair has
mu_ab = 0, hence Pi_ab = 0 exactly: written with min() rather than a branch, so
the pair loop stays vectorisable (stack.py)."""
from dataclasses import dataclass

import numpy as np

from .base import Term

# Balsara's floor: 1e-4 c / h in the switch's denominator (Balsara 1995)
BALSARA_FLOOR = 1e-4


@dataclass
class Viscosity(Term):
    # True: Pi_ab times the pair mean of Balsara's factor bal (physics.viscosity.switch)
    balsara: bool = False

    def update(self, ctx):
        if not self.balsara:
            return ""
        d = ctx.dim
        # |curl v| = |L - L^T| / sqrt(2) (Frobenius), |div v| = |tr L|
        w2 = " + ".join(f"w{a}{b} * w{a}{b}" for a in range(d) for b in range(d) if a != b)
        return f"""div_v = abs(tr)
curl_v = math.sqrt(2.0 * ({w2}))
bal[i] = div_v / (div_v + curl_v + P_floor * cs[i])"""

    def scene_arrays(self, scene):
        return {"bal": np.ones(scene.n)} if self.balsara else {}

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
        bal = " * 0.5 * (bal[i] + bal[j])" if self.balsara else ""
        return f"""vr = {vr}
mu_ab = h * min(vr, 0.0) / (r2 + 0.01 * h * h)
pi_ab = (-P_alpha * 0.5 * (csi + cs[j]) * mu_ab + P_beta * mu_ab * mu_ab) / (0.5 * (rhoi + rho[j])){bal}
{diag}"""


def build(case):
    v = case.physics.viscosity
    if v is None or (v.alpha == 0 and v.beta == 0):
        return None
    values = {"alpha": v.alpha, "beta": v.beta}
    if v.switch == "balsara":
        values["floor"] = BALSARA_FLOOR / case.h
        return Viscosity("viscosity", values, arrays=("bal",), balsara=True)
    return Viscosity("viscosity", values)
