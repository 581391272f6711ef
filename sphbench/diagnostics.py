"""Per-step reductions over all particles, parallel and deterministic.

Particles are cut into fixed blocks of BLOCK; each block's partial sums are
computed in parallel and then added in block order, so the result does not
depend on the number of threads (a plain parallel reduction would). One pass
gives the diagnostics of a step and what the next step needs: the signal speed
for dt, the largest acceleration, and the largest displacement since the last
neighbour-list build.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .fastmath import FastMathFlags

BLOCK = 256
# reassociation lets the block sums vectorise; the order stays fixed by the compiled
# code, so the sums are still the same for any number of threads (no nnan/ninf: a NaN
# or an infinity must reach the instability check)
REDUCE_FASTMATH = FastMathFlags({"reassoc", "contract", "nsz"})


def layout(d: int, ncond: int) -> dict[str, int]:
    na = 1 if d == 2 else 3
    col = {"ke": 0, "se": 1, "mom": 2, "ang": 2 + d}
    k = 2 + d + na
    for name in ("vmax2", "amax2", "sigmax", "disp2"):
        col[name] = k
        k += 1
    col["force"] = k
    col["ncols"] = k + ncond * d
    return col


@njit(cache=True)
def nblocks(n):
    return (n + BLOCK - 1) // BLOCK


@njit(parallel=True, cache=True, fastmath=REDUCE_FASTMATH)
def reduce_state(x, v, m, rho, S, K, G, P, acc, cs, xref, cond, ncond, part, out):
    n, d = x.shape
    na = 1 if d == 2 else 3
    cm = 2 + d
    cv = cm + na
    cf = cv + 4
    nb = part.shape[0]
    for b in prange(nb):
        for c in range(part.shape[1]):
            part[b, c] = 0.0
        lo = b * BLOCK
        hi = min(n, lo + BLOCK)
        # the block's sums in local variables (in registers, in the same order as a sum
        # into part[b, c] would take): 2 to 3 times faster than summing through memory
        ke = 0.0
        se = 0.0
        p0 = 0.0
        p1 = 0.0
        p2 = 0.0
        l0 = 0.0
        l1 = 0.0
        l2 = 0.0
        vmax = 0.0
        amax = 0.0
        smax = 0.0
        dmax = 0.0
        for i in range(lo, hi):
            vv = 0.0
            aa = 0.0
            dd = 0.0
            for a in range(d):
                vv += v[i, a] * v[i, a]
                aa += acc[i, a] * acc[i, a]
                t = x[i, a] - xref[i, a]
                dd += t * t
            mi = m[i]
            p0 += mi * v[i, 0]
            if d > 1:
                p1 += mi * v[i, 1]
            if d > 2:
                p2 += mi * v[i, 2]
            ke += 0.5 * mi * vv
            ss = 0.0
            for a in range(3):
                for c in range(3):
                    ss += S[i, a, c] * S[i, a, c]
            se += mi / rho[i] * (ss / (4.0 * G[i]) + P[i] * P[i] / (2.0 * K[i]))
            if d == 2:
                l0 += mi * (x[i, 0] * v[i, 1] - x[i, 1] * v[i, 0])
            elif d == 3:
                l0 += mi * (x[i, 1] * v[i, 2] - x[i, 2] * v[i, 1])
                l1 += mi * (x[i, 2] * v[i, 0] - x[i, 0] * v[i, 2])
                l2 += mi * (x[i, 0] * v[i, 1] - x[i, 1] * v[i, 0])
            vmax = max(vmax, vv)
            amax = max(amax, aa)
            smax = max(smax, cs[i] + math.sqrt(vv))
            dmax = max(dmax, dd)
        if ncond > 0:  # forces on the conditioned particles: a loop of its own
            for i in range(lo, hi):
                c = cond[i]
                if c >= 0:
                    for a in range(d):
                        part[b, cf + c * d + a] += m[i] * acc[i, a]
        part[b, 0] = ke
        part[b, 1] = se
        part[b, 2] = p0
        if d > 1:
            part[b, 3] = p1
        if d > 2:
            part[b, 4] = p2
        if d >= 2:
            part[b, cm] = l0
        if d == 3:
            part[b, cm + 1] = l1
            part[b, cm + 2] = l2
        part[b, cv] = vmax
        part[b, cv + 1] = amax
        part[b, cv + 2] = smax
        part[b, cv + 3] = dmax
    for c in range(out.shape[0]):
        out[c] = 0.0
    for b in range(nb):
        for c in range(out.shape[0]):
            if cv <= c < cf:
                if part[b, c] > out[c]:
                    out[c] = part[b, c]
            else:
                out[c] += part[b, c]
