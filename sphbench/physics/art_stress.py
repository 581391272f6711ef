"""Artificial stress against the tensile instability (Monaghan 2000, Gray et al.
2001; thesis 3.6-3.7). In the principal frame of sigma_a,
    R'_a = -eps sigma'_a / rho_a^2 for tensile principal stresses, else 0,
rotated back; the momentum pair term gains f_ab^n (R_a + R_b) with
f_ab = W(r_ab) / W(dx)."""
from dataclasses import dataclass

from .base import Term


@dataclass
class ArtificialStress(Term):
    # a whole-number exponent n (4 and 6 in the literature), written into the code as
    # multiplications; 0: n is a run-time parameter P_n
    integer_n: int = 0

    def update_sigma(self, ctx):
        d = ctx.dim
        if d == 2:
            # principal stresses and directions in closed form: p = mean +- rad, and
            # cos 2th = (s00 - s11) / (2 rad), sin 2th = s01 / rad (th = 0 when rad = 0,
            # as atan2(0, 0) gives), so no atan2 / cos / sin per particle
            return """hd = 0.5 * (s00 - s11)
rad = math.sqrt(hd * hd + s01 * s01)
mean = 0.5 * (s00 + s11)
p1 = mean + rad
p2 = mean - rad
if rad > 0.0:
    c2 = hd / rad
    s2 = s01 / rad
else:
    c2 = 1.0
    s2 = 0.0
cc = 0.5 * (1.0 + c2)
ss = 0.5 * (1.0 - c2)
cs_ = 0.5 * s2
r1 = -P_eps * p1 * irho2 if p1 > 0.0 else 0.0
r2_ = -P_eps * p2 * irho2 if p2 > 0.0 else 0.0
R[i, 0, 0] = cc * r1 + ss * r2_
R[i, 1, 1] = ss * r1 + cc * r2_
R[i, 0, 1] = cs_ * (r1 - r2_)
R[i, 1, 0] = R[i, 0, 1]"""
        return """sm = np.empty((3, 3))
sm[0, 0] = s00; sm[0, 1] = s01; sm[0, 2] = s02
sm[1, 0] = s01; sm[1, 1] = s11; sm[1, 2] = s12
sm[2, 0] = s02; sm[2, 1] = s12; sm[2, 2] = s22
ev, vec = np.linalg.eigh(sm)
for p in range(3):
    ev[p] = -P_eps * ev[p] * irho2 if ev[p] > 0.0 else 0.0
for a in range(3):
    for b in range(3):
        acc_r = 0.0
        for p in range(3):
            acc_r += vec[a, p] * ev[p] * vec[b, p]
        R[i, a, b] = acc_r"""

    def pass2_pair(self, ctx):
        d = ctx.dim
        if self.integer_n:
            # a whole-number exponent (4 and 6 in the literature) is written into the
            # code as a chain of multiplications (by squaring), not a call of pow()
            lines = ["fq = fw * P_inv_wdx"] + _power_lines("fq", self.integer_n, "fn")
        else:
            lines = ["fn = (fw * P_inv_wdx) ** P_n"]
        for a in range(d):
            for b in range(d):
                if ctx.symmetric_pair_tensor and b < a:
                    continue  # R is symmetric: the stack mirrors t{a}{b}
                lines.append(f"t{a}{b} += fn * (R[i, {a}, {b}] + R[j, {a}, {b}])")
        return "\n".join(lines)


def _power_lines(x: str, n: int, out: str) -> list[str]:
    """Source computing out = x**n (n >= 1) by repeated squaring."""
    lines, base, acc, k = [], x, None, n
    step = 0
    while k:
        if k & 1:
            if acc is None:
                lines.append(f"{out} = {base}")
                acc = out
            else:
                lines.append(f"{out} = {out} * {base}")
        k >>= 1
        if k:
            nxt = f"{x}_p{step}"
            lines.append(f"{nxt} = {base} * {base}")
            base = nxt
            step += 1
    return lines


def build(case):
    s = case.physics.artificial_stress
    if s is None or s.eps == 0:
        return None
    from ..kernels import PAIR_SHAPE_FUNCTIONS
    from .. import kernels

    f = getattr(kernels, PAIR_SHAPE_FUNCTIONS[case.kernel.kind][0])  # the pair loops' form
    fw_dx = f(case.spacing / case.h)  # shape function at one spacing
    integer_n = int(s.n) if float(s.n).is_integer() else 0
    values = {} if integer_n else {"n": s.n}
    values.update({"eps": s.eps, "inv_wdx": 1.0 / fw_dx})
    return ArtificialStress("artificial_stress", values, arrays=("R",), needs_w=True, integer_n=integer_n)
