"""Cell lists and Verlet neighbour lists (CSR), dimension-generic.

``build(x, body, mask, cutoff)`` returns ``(start, index)``: the neighbours of
particle i are ``index[start[i]:start[i+1]]``, every j != i with
|x_i - x_j| < cutoff whose body pair is allowed by ``mask[body_i, body_j]``.
The order within a row is fixed (cell by cell, particles in index order) so the
list, and everything computed from it in gather form, does not depend on the
number of threads. Lists are built with cutoff = support + skin and reused until
some particle has moved more than skin / 2 (:func:`max_displacement`).
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True)
def _cells(x, cell):
    n, d = x.shape
    lo = np.empty(d)
    for a in range(d):
        lo[a] = x[:, a].min()
    dims = np.empty(d, np.int64)
    for a in range(d):
        dims[a] = int((x[:, a].max() - lo[a]) / cell) + 1
    ci = np.empty((n, d), np.int64)
    lin = np.empty(n, np.int64)
    for i in range(n):
        s = 0
        for a in range(d):
            c = int((x[i, a] - lo[a]) / cell)
            ci[i, a] = c
            s = s * dims[a] + c
        lin[i] = s
    return ci, lin, dims


@njit(cache=True)
def _bins(lin, ncell):
    n = lin.shape[0]
    count = np.zeros(ncell + 1, np.int64)
    for i in range(n):
        count[lin[i] + 1] += 1
    for c in range(ncell):
        count[c + 1] += count[c]
    order = np.empty(n, np.int64)
    fill = count[:-1].copy()
    for i in range(n):  # stable: particles in index order within a cell
        order[fill[lin[i]]] = i
        fill[lin[i]] += 1
    return count, order


@njit(cache=True)
def _sorted(x, body, order):
    """Positions and bodies in cell order, so a cell's candidates are read contiguously."""
    n, d = x.shape
    xs = np.zeros((n, 3))  # padded to 3 components: a fixed-length distance (see _scan)
    bs = np.empty(n, body.dtype)
    for p in range(n):
        j = order[p]
        for a in range(d):
            xs[p, a] = x[j, a]
        bs[p] = body[j]
    return xs, bs


@njit(cache=True, inline="always")
def _first_at_least(a, v):
    """First index p with a[p] >= v in the sorted array a (len(a) if none)."""
    lo, hi = 0, a.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if a[mid] < v:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(parallel=True, cache=True)
def _scan(x, xs, bs, order, body, mask, all_allowed, cutoff, ci, dims, cstart, slin, start, index, fill):
    """Count (fill=False) or write (fill=True) the neighbours of every particle.

    Cells have half the cutoff, so the candidates lie within 2 cells along each axis.
    Cells are numbered with the last axis fastest, so the 5 cells along it around a
    particle's cell hold one contiguous run of the cell-sorted particles: 5^(d-1) runs,
    visited in the same order as cell by cell. They cover (2.5 cutoff)^d instead of
    the (3 cutoff)^d of cells of the cutoff: 31% fewer candidates in 2D. A run's ends
    come from ``cstart`` (one entry per cell) or, where the grid would be too large for
    that (``cstart`` empty: bodies far apart, an escaped particle), by binary search in
    the particles' sorted cell numbers ``slin``."""
    n, d = x.shape
    rc2 = cutoff * cutoff
    last = d - 1
    nrun = 5 ** last
    dense = cstart.shape[0] > 0
    for i in prange(n):
        cnt = 0
        pos = start[i] if fill else 0
        room = start[i + 1] - start[i] if fill else 0
        bi = body[i]
        xi0 = x[i, 0]
        xi1 = x[i, 1] if d > 1 else 0.0
        xi2 = x[i, 2] if d > 2 else 0.0
        cl = ci[i, last]
        lo = max(cl - 2, 0)
        hi = min(cl + 2, dims[last] - 1)
        for k in range(nrun):
            lin = 0
            ok = True
            div = nrun  # k -> offsets -2 .. 2 of axes 0 .. last-1, axis 0 slowest
            for a in range(last):
                div //= 5
                c = ci[i, a] + (k // div) % 5 - 2
                if c < 0 or c >= dims[a]:
                    ok = False
                    break
                lin = lin * dims[a] + c
            if not ok:
                continue
            base = lin * dims[last]
            if dense:
                p0 = cstart[base + lo]
                p1 = cstart[base + hi + 1]
            else:
                p0 = _first_at_least(slin, base + lo)
                p1 = _first_at_least(slin, base + hi + 1)
            # no unpredictable branch per candidate: the test is summed, and the fill
            # writes every candidate at the next free slot and keeps it only if it passes
            # (the slot after a row's last neighbour is never written: cnt < room)
            for p in range(p0, p1):
                t0 = xi0 - xs[p, 0]
                t1 = xi1 - xs[p, 1]
                t2 = xi2 - xs[p, 2]
                r2 = t0 * t0 + t1 * t1 + t2 * t2
                j = order[p]
                keep = (r2 < rc2) & (j != i)
                if not all_allowed:
                    keep = keep & mask[bi, bs[p]]
                if fill and cnt < room:
                    index[pos + cnt] = j
                cnt += keep
        if not fill:
            start[i + 1] = cnt


def build(x: np.ndarray, body: np.ndarray, mask: np.ndarray, cutoff: float):
    """CSR neighbour list of all allowed pairs closer than ``cutoff``."""
    n, d = x.shape
    ci, lin, dims = _cells(x, 0.5 * cutoff)
    ncell = int(np.prod(dims.astype(np.float64)))
    if ncell <= 16 * n + 4096:
        cstart, order = _bins(lin, ncell)
        slin = np.empty(0, np.int64)
    else:  # a sparse grid (bodies far apart): no array per cell, binary search instead
        order = np.argsort(lin, kind="stable")
        slin = lin[order]
        cstart = np.empty(0, np.int64)
    xs, bs = _sorted(x, body, order)
    allowed = bool(mask.all())
    start = np.zeros(n + 1, np.int64)
    dummy = np.empty(0, np.int32)
    _scan(x, xs, bs, order, body, mask, allowed, cutoff, ci, dims, cstart, slin, start, dummy, False)
    np.cumsum(start, out=start)
    index = np.empty(start[-1], np.int32)  # int32 halves the memory traffic of the pair loops
    _scan(x, xs, bs, order, body, mask, allowed, cutoff, ci, dims, cstart, slin, start, index, True)
    return start, index


def brute_force(x: np.ndarray, body: np.ndarray, mask: np.ndarray, cutoff: float):
    """Reference O(n^2) list, sorted per row (for tests)."""
    d2 = ((x[:, None, :] - x[None, :, :]) ** 2).sum(-1)
    ok = (d2 < cutoff**2) & mask[body[:, None], body[None, :]]
    np.fill_diagonal(ok, False)
    return [np.flatnonzero(row) for row in ok]


@njit(cache=True)
def max_displacement(x, x_ref):
    n, d = x.shape
    best = 0.0
    for i in range(n):
        s = 0.0
        for a in range(d):
            t = x[i, a] - x_ref[i, a]
            s += t * t
        if s > best:
            best = s
    return np.sqrt(best)
