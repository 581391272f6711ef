"""Particle maps: which points of a square (cubic) lattice a body occupies.

A body is a base shape minus any number of cut-out shapes. Its particles are the
lattice points ``offset + k * spacing`` (k integer, offset half a spacing by
default so that a rectangle [0, X] x [0, Y] holds exactly X/dx * Y/dx cell
centres) that lie inside. Every shape is a point-membership test, so the same
code serves 2D and 3D: the lattice is built from the bounding box of the shape
in as many dimensions as the point it is given. A shell is a surface, not a region:
its particles are where the lattice's lines cross it (shell_points), less the cut-outs.
"""
from __future__ import annotations

import numpy as np

# Membership is decided to within _TOL spacings (a point on a shape's boundary is inside,
# whatever the round-off of its coordinates), in length units _TOL * spacing: relative,
# so that a case in SI units with a spacing of 1e-6 m builds the particles of the same case
# at spacing 1 (an absolute 1e-9 took a disc of 10 spacings' radius at spacing 1e-6 to its
# whole bounding box, 400 particles for 316). Squared distances are compared to within
# _TOL * spacing^2. At spacing 1 every test is the one it was.
_TOL = 1e-9


def lattice(lo, hi, spacing, offset):
    """All lattice points offset + k*spacing with lo <= p <= hi per axis."""
    tol = _TOL * spacing
    axes = []
    for a, b, o in zip(lo, hi, offset):
        k0 = int(np.floor((a - o) / spacing)) - 1
        k1 = int(np.ceil((b - o) / spacing)) + 1
        g = o + spacing * np.arange(k0, k1 + 1)
        axes.append(g[(g >= a - tol) & (g <= b + tol)])
    mesh = np.meshgrid(*axes, indexing="ij")
    # row-major in (y, x) order for 2D so that particles run along x first: keeps
    # neighbours close in memory (rows of a plate are contiguous)
    pts = np.stack([m.ravel() for m in mesh], axis=1)
    order = np.lexsort(tuple(pts[:, k] for k in range(pts.shape[1])))
    return pts[order]


def inside_rectangle(p, origin, size, scale=1.0):
    o = np.asarray(origin, float)
    s = np.asarray(size, float)
    tol = _TOL * scale
    return np.all((p > o - tol) & (p < o + s + tol), axis=1)


def inside_disc(p, centre, radius, closed=True, scale=1.0):
    r2 = np.sum((p - np.asarray(centre, float)) ** 2, axis=1)
    tol2 = _TOL * scale * scale
    return r2 <= radius**2 + tol2 if closed else r2 < radius**2 - tol2


def inside_ring(p, centre, outer, inner, scale=1.0):
    r2 = np.sum((p - np.asarray(centre, float)) ** 2, axis=1)
    tol2 = _TOL * scale * scale
    return (r2 < outer**2 - tol2) & (r2 >= inner**2 - tol2)


def inside_polygon(p, vertices):
    """Even-odd rule for a 2D polygon given by its vertices (in order)."""
    v = np.asarray(vertices, float)
    x, y = p[:, 0], p[:, 1]
    inside = np.zeros(len(p), bool)
    n = len(v)
    for k in range(n):
        x1, y1 = v[k]
        x2, y2 = v[(k + 1) % n]
        cond = (y1 > y) != (y2 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
        inside ^= cond & (x < xc)
    return inside


def bounding_box(shape) -> tuple[np.ndarray, np.ndarray]:
    k = shape.kind
    if k in ("rectangle", "box"):
        o = np.asarray(shape.origin, float)
        return o, o + np.asarray(shape.size, float)
    if k in ("disc", "ring", "sphere", "shell"):
        c = np.asarray(shape.centre, float)
        r = shape.outer if k == "ring" else shape.radius
        return c - r, c + r
    if k == "polygon":
        v = np.asarray(shape.vertices, float)
        return v.min(axis=0), v.max(axis=0)
    if k == "profile":
        return np.array([shape.x0, shape.y0]), np.array([shape.x0 + shape.length, shape.y0 + shape.width])
    raise ValueError(f"unknown shape kind {k!r}")


def select(spacing: float, sel, pts: np.ndarray) -> np.ndarray:
    """Boolean mask of the points (of one body, spaced ``spacing``) picked by a
    selection (spec.Selection): every point, a box, or the ``count`` rows nearest one side."""
    d = pts.shape[1]
    if sel.kind == "all":
        return np.ones(len(pts), dtype=bool)
    if sel.kind == "box":
        lo = np.asarray(sel.lo[:d], float)
        hi = np.asarray(sel.hi[:d], float)
        tol = _TOL * spacing
        return np.all((pts >= lo - tol) & (pts <= hi + tol), axis=1)
    axis, upper = {"left": (0, False), "right": (0, True), "bottom": (1, False), "top": (1, True),
                   "back": (2, False), "front": (2, True)}[sel.side]
    if axis >= d:
        raise ValueError(f"selection side {sel.side!r} needs a {axis + 1}D case")
    c = pts[:, axis]
    edge = c.max() if upper else c.min()
    dist = (edge - c) if upper else (c - edge)
    return dist < (sel.count - 0.5) * spacing


def inside(shape, p, scale=1.0):
    """Which points p lie in the shape, to within _TOL * scale (scale: the case's spacing)."""
    k = shape.kind
    if k in ("rectangle", "box"):
        return inside_rectangle(p, shape.origin, shape.size, scale)
    if k in ("disc", "sphere"):
        return inside_disc(p, shape.centre, shape.radius, shape.closed, scale)
    if k == "ring":
        return inside_ring(p, shape.centre, shape.outer, shape.inner, scale)
    if k == "polygon":
        return inside_polygon(p, shape.vertices)
    if k == "profile":
        return inside_profile(p, shape, scale)
    if k == "shell":
        raise ValueError("a shell is a surface, not a region: it cannot be a cut-out")
    raise ValueError(f"unknown shape kind {k!r}")


def inside_profile(p, shape, scale=1.0):
    """A bar of length L and width W whose width is reduced symmetrically by a
    cubic-spline bump ``depth * f(|x - xc| / hp) / f(0)`` (a waist)."""
    from .kernels import cubic_f

    x = p[:, 0] - shape.x0
    y = p[:, 1] - shape.y0
    xc = 0.5 * shape.length
    q = np.abs(x - xc) / shape.waist_h
    cut = shape.depth * np.array([cubic_f(float(qq)) for qq in q]) / cubic_f(0.0)
    tol = _TOL * scale
    return (x > -tol) & (x < shape.length + tol) & (y > cut - tol) & (y < shape.width - cut + tol)


def shell_points(shape, spacing: float, offset) -> np.ndarray:
    """Points on the surface of a disc (2D) or sphere (3D) about one spacing apart: where
    the lattice's lines cross the surface. A crossing of a line along axis a is kept where
    a is the normal's largest component (the first such axis at a tie), so the surface is
    cut into 2d patches, each the lattice of the other axes projected onto it along a:
    neighbours on a patch are at most sqrt(2) spacings apart along the surface, and a point
    near the pole of axis a lies exactly over (or under) a lattice point of the plane
    across a (so a shell pressed into a lattice-aligned face meets one column of it per
    point)."""
    c = np.asarray(shape.centre, float)
    R = float(shape.radius)
    d = len(c)
    out = []
    for a in range(d):
        others = [b for b in range(d) if b != a]
        grid = lattice(c[others] - R, c[others] + R, spacing, np.asarray(offset, float)[others])
        rho2 = np.sum((grid - c[others]) ** 2, axis=1)
        on = rho2 <= R * R + _TOL * spacing * spacing
        grid, rho2 = grid[on], rho2[on]
        h = np.sqrt(np.maximum(R * R - rho2, 0.0))
        for sign in (-1.0, 1.0):
            p = np.empty((len(grid), d))
            p[:, others] = grid
            p[:, a] = c[a] + sign * h
            n = np.abs(p - c)
            keep = np.argmax(n + 1e-12 * spacing * (d - np.arange(d)), axis=1) == a
            out.append(p[keep & ((sign < 0) | (h > _TOL * spacing))])
    return np.concatenate(out)


def body_points(geometry, spacing: float, dim: int) -> np.ndarray:
    """Lattice points of a body geometry (base shape minus cut-outs); a shell's points
    are on its surface (shell_points)."""
    lo, hi = bounding_box(geometry.shape)
    lo, hi = lo[:dim], hi[:dim]
    off = geometry.lattice_offset if geometry.lattice_offset is not None else [0.5 * spacing] * dim
    if geometry.shape.kind == "shell":
        pts = shell_points(geometry.shape, spacing, off[:dim])
        keep = np.ones(len(pts), dtype=bool)
    else:
        pts = lattice(lo, hi, spacing, off)
        keep = inside(geometry.shape, pts, spacing)
    for cut in geometry.subtract:
        keep &= ~inside(cut, pts, spacing)
    pts = pts[keep]
    if getattr(geometry, "bow", None) is not None:
        pts = pts + bow_displacement(geometry.bow, pts)
    if geometry.jitter:
        rng = np.random.default_rng(geometry.jitter_seed)
        pts = pts + rng.uniform(-1.0, 1.0, pts.shape) * geometry.jitter * spacing
    return pts


def bow_displacement(bow, pts: np.ndarray) -> np.ndarray:
    """Displacement of a shaped perturbation (spec.Bow) at the points ``pts``."""
    xi = (pts[:, bow.along] - bow.start) / bow.length
    if bow.shape == "clamped_free":
        f = np.where(xi > 0, 1.0 - np.cos(0.5 * np.pi * np.maximum(xi, 0.0)), 0.0)
    else:
        f = np.where((xi > 0) & (xi < 1), 0.5 * (1.0 - np.cos(2.0 * np.pi * xi)), 0.0)
    u = np.zeros_like(pts)
    u[:, bow.axis] = bow.amplitude * f
    return u


def array_members(body, spacing: float, dim: int) -> list[tuple[str, np.ndarray]]:
    """(name, points) of every member of a body array (spec.BodyArray), or the body
    itself when it has none. Member ``name[i,j,k]`` is the body's points moved by
    ``(i, j, k) * (extent + gap)``, extent the size of the shape's bounding box; the
    members run with the last axis fastest."""
    pts = body_points(body.geometry, spacing, dim)
    arr = body.array
    if arr is None:
        return [(body.name, pts)]
    lo, hi = bounding_box(body.geometry.shape)
    pitch = (hi[:dim] - lo[:dim]) + np.asarray(arr.gap, float)
    out = []
    for idx in np.ndindex(*arr.count):
        out.append((f"{body.name}[{','.join(str(i) for i in idx)}]", pts + np.asarray(idx, float) * pitch))
    return out
