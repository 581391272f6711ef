"""Mass-proportional velocity damping (dynamic relaxation), optional:

    dv_a/dt += -c v_a

It removes kinetic energy from every mode at the rate c (a mode of angular
frequency w gets the damping ratio c / (2 w)) and leaves every static
equilibrium unchanged, so a slowly loaded structure settles onto its static
path instead of oscillating about it. Not in the thesis; used where a report
compares with a static solution far from the start (the large-deflection
strut of A.14, report/buckling.py). Off unless ``physics.damping`` is given.
"""
from .base import Term


class Damping(Term):
    def accel(self, ctx):
        d = ctx.dim
        return "\n".join(f"ax{a} -= P_c * v[i, {a}]" for a in range(d))


def build(case):
    dmp = getattr(case.physics, "damping", None)
    if dmp is None or dmp.rate == 0:
        return None
    return Damping("damping", {"c": dmp.rate})
