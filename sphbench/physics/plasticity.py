"""von Mises elastic-perfectly plastic material, radial return (thesis 5.2, after
Gray & Monaghan 2004; docs/PHYSICS.md section 4).

After each Jaumann/Hooke update of the deviatoric stress S (the ``update``
insertion point, where the new components n{a}{b} are still local), the trial
stress is scaled back onto the yield surface:

    S <- l S,   l = min(1, sigma_Y / sqrt(3 J2)),   J2 = S^ij S^ij / 2

In 2D plane strain J2 includes S_zz by default (``include_szz``); without it J2
is the in-plane invariant (S_xx^2 + S_yy^2 + 2 S_xy^2) / 2, and S_zz is still
scaled with the rest. The return is exact: after it, sqrt(3 J2) <= sigma_Y on
every particle, up to round-off.

Per-particle arrays (so composites can mix elastic and plastic bodies):
    yield_stress[i]     sigma_Y of particle i; +inf for a body that does not
                        yield (``physics.plasticity.bodies``), so l = 1 there.
    plastic_strain[i]   accumulated equivalent plastic strain,
                        d eps_p = (sqrt(3 J2_trial) - sigma_Y) / (3 G), stored in
                        every frame. sigma_Y * eps_p * V is the plastic work of
                        the particle (perfect plasticity).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Term


def j2_terms(d: int, include_szz: bool) -> str:
    """Source of 2 J2 from the local deviatoric components n{a}{b}."""
    if d == 2:
        t = "n00 * n00 + n11 * n11 + 2.0 * n01 * n01"
        return t + (" + n22 * n22" if include_szz else "")
    return "n00 * n00 + n11 * n11 + n22 * n22 + 2.0 * (n01 * n01 + n02 * n02 + n12 * n12)"


def _comps(d):
    return ["n00", "n01", "n11", "n22"] if d == 2 else ["n00", "n01", "n02", "n11", "n12", "n22"]


@dataclass
class Plasticity(Term):
    sigma_y: float = 1.0  # default yield stress of the bodies that yield
    include_szz: bool = True
    bodies: list | None = None  # names of the bodies that yield (None: all)

    def update(self, ctx):
        d = ctx.dim
        scale = "\n".join(f"    {c} *= pl_l" for c in _comps(d))
        return f"""pl_vm2 = 1.5 * ({j2_terms(d, self.include_szz)})
pl_sy = yield_stress[i]
if pl_vm2 > pl_sy * pl_sy:
    pl_vm = math.sqrt(pl_vm2)
    pl_l = pl_sy / pl_vm
{scale}
    plastic_strain[i] += (pl_vm - pl_sy) / (3.0 * Gi)"""

    def scene_arrays(self, scene) -> dict:
        n = scene.n
        sy = np.full(n, np.inf)
        for k, name in enumerate(scene.body_names):
            if self.bodies is None or name in self.bodies:
                sy[scene.body == k] = self.sigma_y
        return {"yield_stress": sy, "plastic_strain": np.zeros(n)}


def build(case):
    p = case.physics.plasticity
    if p is None:
        return None
    return Plasticity("plasticity", arrays=("yield_stress", "plastic_strain"), stored=("plastic_strain",),
                      sigma_y=float(p.yield_stress), include_szz=p.include_szz,
                      bodies=None if p.bodies is None else list(p.bodies))


def radial_return(S: np.ndarray, sigma_y: float, include_szz: bool = True) -> tuple[np.ndarray, float]:
    """Plain-numpy radial return of one 3x3 deviatoric stress (2D plane strain:
    ``include_szz`` says whether S_zz enters J2). Returns (S_returned, l).
    The reference the generated code is tested against."""
    S = np.asarray(S, float)
    if include_szz:
        j2 = 0.5 * float(np.sum(S * S))
    else:
        j2 = 0.5 * float(np.sum(S[:2, :2] * S[:2, :2]))
    vm = np.sqrt(3.0 * j2)
    lf = min(1.0, sigma_y / vm) if vm > 0 else 1.0
    return S * lf, lf


def von_mises(stress: np.ndarray, stress_zz: np.ndarray | None = None) -> np.ndarray:
    """von Mises stress sqrt(3 J2) of total stresses (..., d, d); in 2D plane
    strain pass sigma_zz (...,) so the deviator includes the out-of-plane part."""
    s = np.asarray(stress, float)
    d = s.shape[-1]
    if d == 2:
        szz = np.zeros(s.shape[:-2]) if stress_zz is None else np.asarray(stress_zz, float)
        full = np.zeros(s.shape[:-2] + (3, 3))
        full[..., :2, :2] = s
        full[..., 2, 2] = szz
    else:
        full = s
    tr = np.trace(full, axis1=-2, axis2=-1) / 3.0
    dev = full - tr[..., None, None] * np.eye(3)
    return np.sqrt(1.5 * np.sum(dev * dev, axis=(-2, -1)))
