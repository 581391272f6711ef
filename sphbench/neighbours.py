"""Cell lists and Verlet neighbour lists (CSR), dimension-generic.

``build(x, body, mask, cutoff)`` returns ``(start, index)``: the neighbours of
particle i are ``index[start[i]:start[i+1]]``, every j != i with
|x_i - x_j| < cutoff whose body pair is allowed by ``mask[body_i, body_j]``.
The order within a row is fixed (cell by cell, particles in index order) so the
list, and everything computed from it in gather form, does not depend on the
number of threads. Lists are built with cutoff = support + skin and reused until
some particle has moved more than skin / 2 (:func:`max_displacement`).

Bodies that the mask never pairs, directly or through others, form separate
components (the 165 columns of the tbc case, which meet only by contact): each
component gets a grid of its own over its bounding cells, so a particle's candidates
are its own component's particles only. The grids are the one global grid cut into
boxes (the same cells, numbered within each box in the same order), so the rows are
the same, entry for entry, as those of one grid over all particles.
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
def _boxes(ci, comp, ncomp):
    """Each component's box of the global cells: ci made relative to the box's lowest
    cell (in place), the box's size cdims[c] and first cell number cbase[c], and each
    particle's cell number in the boxes (the last axis fastest within a box, boxes one
    after the other), with the number of cells in all boxes."""
    n, d = ci.shape
    cmin = np.full((ncomp, d), np.iinfo(np.int64).max, np.int64)
    cmax = np.full((ncomp, d), -1, np.int64)
    for i in range(n):
        c = comp[i]
        for a in range(d):
            cmin[c, a] = min(cmin[c, a], ci[i, a])
            cmax[c, a] = max(cmax[c, a], ci[i, a])
    cdims = np.ones((ncomp, d), np.int64)
    cbase = np.zeros(ncomp + 1, np.int64)
    for c in range(ncomp):
        size = 1
        if cmax[c, 0] >= 0:  # a component with particles
            for a in range(d):
                cdims[c, a] = cmax[c, a] - cmin[c, a] + 1
                size *= cdims[c, a]
        cbase[c + 1] = cbase[c] + size
    lin = np.empty(n, np.int64)
    for i in range(n):
        c = comp[i]
        s = 0
        for a in range(d):
            ci[i, a] -= cmin[c, a]
            s = s * cdims[c, a] + ci[i, a]
        lin[i] = cbase[c] + s
    return cdims, cbase, lin, cbase[ncomp]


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


@njit(cache=True, inline="always")
def _run(i, o0, o1, ci, comp, cdims, cbase, cstart, slin):
    """Candidates of particle i in the run at cell offsets (o0, o1) along the axes
    before the last (those there are): cell-sorted positions [p0, p1). ci: the cells
    in i's component's box (:func:`_boxes`), of size cdims[comp[i]].

    Cells have half the cutoff, so the candidates lie within 2 cells along each axis.
    Cells are numbered with the last axis fastest, so the 5 cells along it around a
    particle's cell hold one contiguous run of the cell-sorted particles: 5^(d-1) runs,
    visited in the same order as cell by cell. They cover (2.5 cutoff)^d instead of
    the (3 cutoff)^d of cells of the cutoff: 31% fewer candidates in 2D. A run's ends
    come from ``cstart`` (one entry per cell) or, where the grid would be too large for
    that (``cstart`` empty: bodies far apart, an escaped particle), by binary search in
    the particles' sorted cell numbers ``slin``. Runs come in increasing position, so a
    row, written run by run, is sorted by cell-sorted position (``_finalize`` uses it)."""
    last = ci.shape[1] - 1
    g = comp[i]
    cl = ci[i, last]
    lo = max(cl - 2, 0)
    hi = min(cl + 2, cdims[g, last] - 1)
    lin = 0
    if last >= 1:
        c = ci[i, 0] + o0
        if c < 0 or c >= cdims[g, 0]:
            return 0, 0
        lin = c
    if last >= 2:
        c = ci[i, 1] + o1
        if c < 0 or c >= cdims[g, 1]:
            return 0, 0
        lin = lin * cdims[g, 1] + c
    base = cbase[g] + lin * cdims[g, last]
    if cstart.shape[0] > 0:
        return cstart[base + lo], cstart[base + hi + 1]
    return _first_at_least(slin, base + lo), _first_at_least(slin, base + hi + 1)


@njit(cache=True, inline="always")
def _kept(p, xi0, xi1, xi2, xs, bs, bi, mask, all_allowed, rc2, own):
    """Whether the candidate at cell-sorted position p is a neighbour of the particle at
    (xi0, xi1, xi2) of body bi and position own: closer than the cutoff (rc2 its
    square; xs padded to 3 components), not the particle itself, its body pair allowed
    (the walk of _scan and of _count)."""
    t0 = xi0 - xs[p, 0]
    t1 = xi1 - xs[p, 1]
    t2 = xi2 - xs[p, 2]
    keep = (t0 * t0 + t1 * t1 + t2 * t2 < rc2) & (p != own)
    if not all_allowed:
        keep = keep & mask[bi, bs[p]]
    return keep


@njit(parallel=True, cache=True)
def _capacity(ci, comp, cdims, cbase, cstart, slin, cap):
    """cap[i + 1]: the number of candidates of particle i (the length of its runs)."""
    n, d = ci.shape
    nrun = 5 ** (d - 1)
    for i in prange(n):
        c = 0
        for k in range(nrun):
            # run offsets along the axes before the last (constant divisors: no division)
            p0, p1 = _run(i, (k // 5 if d == 3 else k) - 2, k % 5 - 2, ci, comp, cdims, cbase, cstart, slin)
            c += p1 - p0
        cap[i + 1] = c


@njit(parallel=True, cache=True)
def _scan(x, xs, bs, body, mask, all_allowed, cutoff, ci, comp, cdims, cbase, cstart, slin, rank, soff, scratch, cnt,
          low):
    """One pass over the candidates: the neighbours of particle i, as cell-sorted
    positions p, into scratch[soff[i]:], in increasing p; cnt[i] of them, low[i] of them
    below i's own position rank[i].

    No unpredictable branch: every candidate is written at the next free slot and kept
    only if it passes (a scratch row has room for all candidates: no check either).
    Indices are unsigned: numba wraps a signed index, a select per load."""
    n, d = x.shape
    rc2 = cutoff * cutoff
    nrun = 5 ** (d - 1)
    for i in prange(n):
        c = 0
        below = 0
        base = np.uint64(soff[i])
        own = np.uint64(rank[i])
        bi = body[i]
        xi0 = x[i, 0]
        xi1 = x[i, 1] if d > 1 else 0.0
        xi2 = x[i, 2] if d > 2 else 0.0
        for k in range(nrun):
            p0, p1 = _run(i, (k // 5 if d == 3 else k) - 2, k % 5 - 2, ci, comp, cdims, cbase, cstart, slin)
            if d == 2 and all_allowed:  # the common case, without the third component and the mask
                for p in range(np.uint64(p0), np.uint64(p1)):
                    t0 = xi0 - xs[p, 0]
                    t1 = xi1 - xs[p, 1]
                    keep = (t0 * t0 + t1 * t1 < rc2) & (p != own)
                    scratch[base + np.uint64(c)] = p
                    c += keep
                    below += keep & (p < own)
                continue
            for p in range(np.uint64(p0), np.uint64(p1)):
                keep = _kept(p, xi0, xi1, xi2, xs, bs, bi, mask, all_allowed, rc2, own)
                scratch[base + np.uint64(c)] = p
                c += keep
                below += keep & (p < own)
        cnt[i + 1] = c
        low[i] = below


@njit(parallel=True, cache=True)
def _count(x, xs, bs, body, mask, all_allowed, cutoff, ci, comp, cdims, cbase, cstart, slin, rank, cnt):
    """cnt[i]: the number of neighbours of particle i (the rows' lengths of _scan)."""
    n, d = x.shape
    rc2 = cutoff * cutoff
    nrun = 5 ** (d - 1)
    for i in prange(n):
        c = 0
        own = np.uint64(rank[i])  # unsigned, as in _scan: no wraparound select per load (17% less time)
        bi = body[i]
        xi0 = x[i, 0]
        xi1 = x[i, 1] if d > 1 else 0.0
        xi2 = x[i, 2] if d > 2 else 0.0
        for k in range(nrun):
            p0, p1 = _run(i, (k // 5 if d == 3 else k) - 2, k % 5 - 2, ci, comp, cdims, cbase, cstart, slin)
            for p in range(np.uint64(p0), np.uint64(p1)):
                c += _kept(p, xi0, xi1, xi2, xs, bs, bi, mask, all_allowed, rc2, own)
        cnt[i] = c


@njit(parallel=True, cache=True)
def _finalize(order, rank, soff, scratch, start, low, index, mirror, split):
    """Copy the rows from the scratch into the CSR, as particle indices. With ``split``
    also ``mirror``: for an entry q of row j below j's own position (holding i), the
    position of j in the upper part of row i: that part of i's scratch row is sorted, so
    it is the count of its entries below j's position rank[j]; mirror[k] = k for an
    upper entry."""
    n = low.shape[0]
    for j in prange(n):
        a = start[j]
        sj = soff[j]
        m = start[j + 1] - a
        for t in range(m):
            index[a + t] = order[scratch[sj + t]]
        if split:
            for t in range(low[j], m):
                mirror[a + t] = a + t
            key = rank[j]
            for t in range(low[j]):
                i = order[scratch[sj + t]]
                b = np.uint64(soff[i] + low[i])  # i's upper part, in its scratch row
                e = b + np.uint64(start[i + 1] - start[i] - low[i])
                before = 0  # entries before j there (sorted): a count, which vectorises
                for u in range(b, e):
                    before += scratch[u] < key
                mirror[a + t] = start[i] + low[i] + before


def _components(mask):
    """(component of each body, whether the mask allows every pair of bodies within a
    component): bodies are in one component when the mask pairs them, directly or
    through others."""
    nb = mask.shape[0]
    if nb == 1 or mask.all():
        return np.zeros(nb, np.int64), bool(mask.all())
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    _, lab = connected_components(csr_matrix(mask | mask.T), directed=False)
    lab = lab.astype(np.int64)
    same = lab[:, None] == lab[None, :]
    return lab, bool(mask[same].all())


def _prepare(x, body, mask, cutoff):
    n, d = x.shape
    ci, lin, dims = _cells(x, 0.5 * cutoff)
    bcomp, all_within = _components(np.asarray(mask, bool))
    comp = bcomp[body]
    ncomp = int(bcomp.max()) + 1 if bcomp.size else 1
    if ncomp == 1:  # one box: the global grid
        cdims, cbase = dims[None, :].copy(), np.zeros(2, np.int64)
        ncell = int(np.prod(dims.astype(np.float64)))
    else:
        cdims, cbase, lin, ncell = _boxes(ci, comp, ncomp)
    if ncell <= 16 * n + 4096:
        cstart, order = _bins(lin, ncell)
        slin = np.empty(0, np.int64)
    else:  # a sparse grid (bodies far apart): no array per cell, binary search instead
        order = np.argsort(lin, kind="stable")
        slin = lin[order]
        cstart = np.empty(0, np.int64)
    xs, bs = _sorted(x, body, order)
    return (x, xs, bs, body, mask, all_within, cutoff), (ci, comp, cdims, cbase, cstart, slin), order


def _room(work, name, size, dtype):
    """A 1D array of ``size`` entries: a view of a buffer kept in ``work`` (grown by a
    quarter when too small) or, without ``work``, a new array. A list rebuilt every few
    dozen steps then writes into memory it has written before: fresh pages of a new
    array cost a page fault each on first touch (reusing them took 11% off the rings'
    neighbour-search time per step, benchmarks/peer_pysph.py --phases)."""
    if work is None:
        return np.empty(size, dtype)
    buf = work.get(name)
    if buf is None or buf.shape[0] < size or buf.dtype != dtype:
        buf = work[name] = np.empty(int(size * 1.25) + 64, dtype)
    return buf[:size]


def _lists(x, body, mask, cutoff, work, split):
    n = x.shape[0]
    pts, grid, order = _prepare(x, body, mask, cutoff)
    soff = np.zeros(n + 1, np.int64)
    _capacity(*grid, soff)
    np.cumsum(soff, out=soff)
    rank = np.empty(n, np.int64)
    rank[order] = np.arange(n)
    scratch = _room(work, "scratch", soff[-1], np.dtype(np.int32 if n < 2**31 else np.int64))
    start = np.zeros(n + 1, np.int64)
    low = np.empty(n, np.int64)
    _scan(*pts, *grid, rank, soff, scratch, start, low)
    np.cumsum(start, out=start)
    index = _room(work, "index", start[-1], np.dtype(np.int32))  # int32 halves the pair loops' memory traffic
    mdt = np.dtype(np.int64 if start[-1] >= 2**31 else np.int32)
    mirror = _room(work, "mirror", start[-1] if split else 0, mdt)
    _finalize(order, rank, soff, scratch, start, low, index, mirror, split)
    return start, index, start[:-1] + low, mirror


def counts(x: np.ndarray, body: np.ndarray, mask: np.ndarray, cutoff: float) -> np.ndarray:
    """The row lengths of :func:`build` (each particle's number of allowed neighbours
    closer than ``cutoff``), without making the list."""
    n = x.shape[0]
    pts, grid, order = _prepare(x, body, mask, cutoff)
    rank = np.empty(n, np.int64)
    rank[order] = np.arange(n)
    cnt = np.empty(n, np.int64)
    _count(*pts, *grid, rank, cnt)
    return cnt


def build(x: np.ndarray, body: np.ndarray, mask: np.ndarray, cutoff: float, work: dict | None = None):
    """CSR neighbour list of all allowed pairs closer than ``cutoff``; ``work``: see
    :func:`_room` (the returned index is then a view of a buffer the next build reuses)."""
    start, index, _, _ = _lists(x, body, mask, cutoff, work, False)
    return start, index


def build_split(x: np.ndarray, body: np.ndarray, mask: np.ndarray, cutoff: float, work: dict | None = None):
    """The list of :func:`build`, every row split at the particle's own position in the
    cell order: ``index[start[i]:mid[i]]`` are the neighbours before it ("lower"),
    ``index[mid[i]:start[i+1]]`` those after it ("upper"), so every pair is upper in one
    of its two rows and lower in the other. ``mirror[q]`` of a lower entry q is the
    position of the same pair in the upper part of the other row (for an upper entry k,
    ``mirror[k] = k``). Pass 2 evaluates each pair once, on its upper entry, and hands
    the pair's share to the other particle through ``mirror`` (stack.py). The body mask
    must be symmetric (it is: interactions are pairs of bodies). ``work``: as for
    :func:`build`."""
    if not np.array_equal(mask, mask.T):
        raise ValueError("build_split needs a symmetric body mask")
    return _lists(x, body, mask, cutoff, work, True)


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
