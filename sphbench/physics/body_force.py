"""A uniform body force per unit mass (gravity), added to every free particle."""
from .base import Term


class BodyForce(Term):
    def accel(self, ctx):
        d = ctx.dim
        return "\n".join(f"ax{a} += P_g{a}" for a in range(d))


def build(case):
    g = case.physics.body_force
    if g is None or not any(g):
        return None
    return BodyForce("body_force", {f"g{a}": float(v) for a, v in enumerate(g)})
