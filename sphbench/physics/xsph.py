"""XSPH (thesis 3.2): particles move with
    v_hat_a = v_a + eps sum_b (m_b / rho_ab) (v_b - v_a) W_ab.
The correction moves particles only; it is not fed back into the velocity."""
from .base import Term


class XSPH(Term):
    def pass1_init(self, ctx):
        d = ctx.dim
        return "\n".join(f"xs{a} = 0.0" for a in range(d))

    def pass1_pair(self, ctx):
        d = ctx.dim
        lines = ["fx = m[j] / (0.5 * (rhoi + rho[j])) * fw * wfac"]
        lines += [f"xs{a} += fx * u{a}" for a in range(d)]
        return "\n".join(lines)

    def pass1_store(self, ctx):
        d = ctx.dim
        return "\n".join(f"xs[i, {a}] = P_eps * xs{a}" for a in range(d))


def build(case):
    x = case.physics.xsph
    if x is None or x.eps == 0:
        return None
    return XSPH("xsph", {"eps": x.eps}, needs_w=True)
