"""Measures of conservation and integrity computed from stored runs.

Pure numpy/scipy on the arrays of a run dataset (``store.read``): frames of
``position`` and ``velocity`` (time, particle, axis), ``mass`` and ``body``
(particle) and the per-step diagnostics. Used by the collision, rotation and ring
reports and by the stability suite, so that every verdict comes from the same
measured quantities.

Per-body momentum
    The per-step diagnostics sum over all particles; bodies that share a run
    (several independent collisions, ``default_interaction = "none"``) are
    separated here from the frames: p_k(t) = sum over body k of m v.
Rotation
    ``rotation_angle``: the angle of the best-fit rigid rotation (2D Kabsch) of a
    set of particles about its centre of mass, from frame 0, unwrapped;
    ``spin_rate``: L / I about the centre of mass (the rigid-body angular velocity
    that carries the same angular momentum).
Integrity
    ``initial_pairs``: same-body pairs closer than ``radius`` at t = 0 (the
    first and second lattice neighbours for radius 1.5 dx);
    ``broken_pairs``: how many of them are now further apart than ``cutoff``
    (the kernel support 2h: they no longer interact at all), the fracture measure;
    ``fragments``: connected components of each body's graph of particles closer
    than ``cutoff``;
    ``min_distance``: closest approach of two particle sets.
"""
from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree


# ---------------------------------------------------------------- momentum
def body_momenta(ds) -> np.ndarray:
    """(time, body, axis) total momentum of each body at every frame."""
    v = ds.velocity.values
    m = ds.mass.values
    b = ds.body.values
    nb = int(b.max()) + 1
    out = np.zeros((v.shape[0], nb, v.shape[2]))
    for k in range(nb):
        sel = b == k
        out[:, k, :] = np.einsum("p,tpa->ta", m[sel], v[:, sel, :])
    return out


def body_masses(ds) -> np.ndarray:
    m = ds.mass.values
    b = ds.body.values
    return np.array([m[b == k].sum() for k in range(int(b.max()) + 1)])


def relative_drift(p: np.ndarray, ref: float | None = None) -> np.ndarray:
    """|p(t) - p(0)| / ref (ref = |p(0)| unless given); p is (time, axis) or (time,)."""
    p = np.asarray(p, float)
    if p.ndim == 1:
        p = p[:, None]
    dp = np.linalg.norm(p - p[0], axis=1)
    ref = np.linalg.norm(p[0]) if ref is None else ref
    return dp / ref if ref > 0 else dp


def step_momentum(ds) -> np.ndarray:
    """(step, axis) total linear momentum from the per-step diagnostics."""
    axes = list(ds.axis.values)
    return np.stack([ds[f"momentum_{a}"].values for a in axes], axis=1)


# ---------------------------------------------------------------- rotation
def rotation_angle(x: np.ndarray, m: np.ndarray) -> np.ndarray:
    """Angle (radians, unwrapped) of the best-fit rigid rotation of the 2D particle
    set x (time, particle, 2) about its centre of mass, relative to frame 0."""
    w = m / m.sum()
    c = np.einsum("p,tpa->ta", w, x)
    r = x - c[:, None, :]
    r0 = r[0]
    cross = np.einsum("p,tp->t", m, r0[None, :, 0] * r[:, :, 1] - r0[None, :, 1] * r[:, :, 0])
    dot = np.einsum("p,tp->t", m, r0[None, :, 0] * r[:, :, 0] + r0[None, :, 1] * r[:, :, 1])
    return np.unwrap(np.arctan2(cross, dot))


def spin_rate(x: np.ndarray, v: np.ndarray, m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(omega, L, I) per frame about the centre of mass: omega = L / I (2D)."""
    w = m / m.sum()
    c = np.einsum("p,tpa->ta", w, x)
    vc = np.einsum("p,tpa->ta", w, v)
    r = x - c[:, None, :]
    u = v - vc[:, None, :]
    L = np.einsum("p,tp->t", m, r[:, :, 0] * u[:, :, 1] - r[:, :, 1] * u[:, :, 0])
    inertia = np.einsum("p,tp->t", m, r[:, :, 0] ** 2 + r[:, :, 1] ** 2)
    return L / inertia, L, inertia


def first_crossing(t: np.ndarray, y: np.ndarray, level: float) -> float | None:
    """First time at which y falls below level (linear interpolation), or None."""
    below = np.flatnonzero(y < level)
    if len(below) == 0:
        return None
    k = below[0]
    if k == 0:
        return float(t[0])
    t0, t1, y0, y1 = t[k - 1], t[k], y[k - 1], y[k]
    return float(t0 + (level - y0) * (t1 - t0) / (y1 - y0)) if y1 != y0 else float(t1)


# ---------------------------------------------------------------- integrity
def initial_pairs(x0: np.ndarray, body: np.ndarray, radius: float) -> np.ndarray:
    """(npairs, 2) same-body particle pairs i < j with |x_i - x_j| <= radius at x0."""
    tree = cKDTree(x0)
    pairs = tree.query_pairs(radius * (1 + 1e-9), output_type="ndarray")
    if len(pairs) == 0:
        return np.zeros((0, 2), np.int64)
    same = body[pairs[:, 0]] == body[pairs[:, 1]]
    return pairs[same]


def broken_pairs(x: np.ndarray, pairs: np.ndarray, cutoff: float) -> np.ndarray:
    """Boolean per pair: now further apart than cutoff."""
    if len(pairs) == 0:
        return np.zeros(0, bool)
    d = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
    return ~(d <= cutoff)  # a non-finite distance counts as broken


def fragments(x: np.ndarray, body: np.ndarray, cutoff: float) -> list[int]:
    """Number of connected components of each body's particles (edges: closer than cutoff)."""
    out = []
    for k in range(int(body.max()) + 1):
        p = x[body == k]
        if len(p) == 0:
            out.append(0)
            continue
        if not np.all(np.isfinite(p)):
            out.append(len(p))
            continue
        e = cKDTree(p).query_pairs(cutoff, output_type="ndarray")
        g = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(len(p), len(p))) if len(e) else \
            coo_matrix((len(p), len(p)))
        out.append(int(connected_components(g, directed=False)[0]))
    return out


def min_distance(xa: np.ndarray, xb: np.ndarray) -> float:
    """Smallest distance between a particle of set a and one of set b."""
    if len(xa) == 0 or len(xb) == 0:
        return float("inf")
    return float(cKDTree(xb).query(xa)[0].min())


def fracture_history(ds, radius: float | None = None, cutoff: float | None = None, bodies=None) -> dict:
    """Broken initial-neighbour pairs at every frame, for the bodies listed (all by
    default). radius defaults to 1.5 spacings (first and second lattice neighbours),
    cutoff to the kernel support 2h."""
    sp = float(ds.attrs["spacing"])
    h = float(ds.attrs["h"])
    radius = 1.5 * sp if radius is None else radius
    cutoff = 2.0 * h if cutoff is None else cutoff
    x = ds.position.values
    body = ds.body.values
    pairs = initial_pairs(x[0], body, radius)
    if bodies is not None:
        pairs = pairs[np.isin(body[pairs[:, 0]], list(bodies))]
    counts = np.array([int(broken_pairs(x[k], pairs, cutoff).sum()) for k in range(x.shape[0])])
    return {"pairs": int(len(pairs)), "broken": counts, "radius": radius, "cutoff": cutoff}
