"""Euler-Bernoulli cantilever modes: initial velocity profiles (spec.VelocityProfile) and
the thin-plate frequencies the oscillating-plate report compares with."""
from __future__ import annotations

import math

import numpy as np

# k L of the first three modes of a beam clamped at one end and free at the other:
# the roots of 1 + cos(kL) cosh(kL) = 0
CANTILEVER_KL = (1.8751040687119611, 4.6940911329739246, 7.8547574382376126)


def cantilever_shape(xi: np.ndarray, mode: int = 1) -> np.ndarray:
    """The mode's shape at xi = x / L in [0, 1], scaled to 1 at the free end (xi = 1);
    0 for xi < 0 (the clamp), continued beyond xi = 1."""
    kl = CANTILEVER_KL[mode - 1]
    s = (math.cosh(kl) + math.cos(kl)) / (math.sinh(kl) + math.sin(kl))

    def f(z):
        kz = kl * z
        return np.cosh(kz) - np.cos(kz) - s * (np.sinh(kz) - np.sin(kz))

    xi = np.asarray(xi, float)
    return np.where(xi > 0.0, f(np.maximum(xi, 0.0)) / f(1.0), 0.0)


def profile_velocity(profile, pts: np.ndarray) -> np.ndarray:
    """Velocity of a spec.VelocityProfile at the points ``pts`` (n, d)."""
    xi = (pts[:, profile.along] - profile.start) / profile.length
    v = np.zeros_like(pts, dtype=float)
    v[:, profile.axis] = profile.amplitude * cantilever_shape(xi, profile.mode)
    return v


def plate_omega(E: float, nu: float, rho: float, thickness: float, length: float, mode: int = 1,
                plane_strain: bool = True) -> float:
    """Angular frequency of a thin clamped-free plate (Euler-Bernoulli, per unit width):
    omega^2 = E' t^2 k^4 / (12 rho), k = (k L) / L, E' = E / (1 - nu^2) in plane strain."""
    Ep = E / (1.0 - nu * nu) if plane_strain else E
    k = CANTILEVER_KL[mode - 1] / length
    return math.sqrt(Ep * thickness**2 * k**4 / (12.0 * rho))
