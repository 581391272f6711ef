"""Penalty contact and Coulomb friction between bodies (thesis Ch. 4; docs/PHYSICS.md section 3).

Bodies in contact (``[[interactions]] mode = "contact"``) have no kernel
interaction across; they meet only through the forces below. The term exists
only when a case has a contact pair, so a scene without one runs none of this.

Surface particles (4.3.1), recomputed at every neighbour-list rebuild
    A particle is on a surface when its count of same-body neighbours closer than
    the kernel support 2h is at most 75% of the full count (the count of an
    interior particle of the lattice: 24 for h = 1.5 dx in 2D), a corner at 50%
    or below. Counts change only when a neighbourhood changes, which the Verlet
    rebuild (any particle moved half the skin) already tracks, so the flags are
    refreshed there and cost one pass over the kernel list per rebuild.

Normals (4.1), recomputed every step
    n_a = normalise( sum_b (x_a - x_b) / r_ab W_ab ) over all same-body neighbours
    (EXCLUDE_SURFACE = False). The thesis preferred to leave the other surface
    particles out; measured here that is worse on lattice circles and tilts the
    faces of a square near its corners (see EXCLUDE_SURFACE). A particle whose sum
    is shorter than NORMAL_MIN of its weights (a layer inside a body three particles
    thick) gets no normal.
    Normals turn with the body (a rolling ball), so they are recomputed each step;
    that costs a pass over the surface particles only.
    Corners carry two normals: the normals of the non-corner surface particles
    around a corner particle that turn furthest either way from its own normal,
    when they differ by more than CORNER_MIN_ANGLE = 60 deg (else the corner keeps
    its own): a square corner (90 deg) gets its two face normals, the steps of a
    lattice circle (about 41 deg apart on R 12) keep one.

Interaction zone (4.3.3)
    A rectangle centred on surface particle a, turned with its normal: a particle
    b of a body in contact with a's is in a's zone when |r.n| < R_contact and
    |r.t| < dx (r = x_b - x_a, t the tangent). A corner's zone is the intersection
    of the zones of its normals; the force then acts along the normal of least
    penetration (the face b is most outside of), which removes the spurious corner
    contacts of the thesis's Fig. 4.5.

Penalty force (4.2; its formula is lost in the thesis text)
    on b, along n_a:  F_n = k (R_contact - r.n) w(r.t),  k = stiffness E* dx^(d-2),
    E* = 2 E_a E_b / (E_a + E_b) (= E for one material), and -F_n on a.
    E dx^(d-2) is the stiffness of one lattice cell of the material itself (a
    square of side dx under uniaxial load); the default stiffness is 0.3 of it, a
    contact layer softer than the bulk, as penalty methods in FE codes use (a
    fraction of the element stiffness). What it does (A.6, the penalty_bounce
    report, ball R 10 at 0.03c): stiffness 0.2 / 0.3 / 0.5 / 0.7 / 1 / 3 gives
    restitution 0.95 / 0.93 / 0.90 / 0.88 / 0.87 / 0.85 and a closest approach of
    0.60 / 0.71 / 0.85 / 0.92 / 0.97 / 1.07 spacings: a stiff contact stops the
    ball's flat lattice facets within a step or two and leaves energy in
    lattice-scale vibrations, which the artificial viscosity takes; a soft one
    spreads the stop over more steps but lets the particles come closer. 0.3 keeps
    the Appendix's bounce above 0.9 with the particles at least 0.7 dx apart. The
    loss shrinks with resolution at any stiffness (k = E: 0.869 / 0.936 / 0.963 at
    R = 10 / 20 / 40 dx, sweeps/penalty_bounce_resolution.toml). The contact
    frequency sqrt(k / m) stays below c / dx, so the bulk's time step resolves it.
    w(s) = 1 - |s| / dx ("hat", default) sums to one over a row of surface
    particles dx apart, so a particle sliding along a flat surface feels the same
    normal force at any offset; the thesis's uniform zone (w = 1, "uniform")
    doubles the force whenever two lattices are out of register.
    Optional normal damping (``damping`` = zeta, default 0 as in the thesis) adds
    -2 zeta sqrt(k m_ab) (v_b - v_a).n_a w to F_n (zeta = 1: a critically damped
    pair); F_n is never negative (the dashpot slows a separation, never pulls).
    Whose zones: with ``zones = "both"`` (the thesis) every surface particle of
    either body carries a zone, so two surface particles facing each other
    interact through both zones (twice k). The default ``"auto"`` keeps only the
    zones of the held body when one body of the pair is fixed or prescribed and
    the other free (else both): a free body's normals tilt with its lattice steps
    and its vibrations, and its zones then push the flat surface sideways. Measured
    on A.8 at mu 0 (a frictionless ball on a fixed surface): with both bodies'
    zones its mean velocity over the run is -41 v0 (it is thrown about by the
    tilted forces while it settles); with the surface's zones only, 1.000000.

Friction (4.3)
    F_t = -min(mu F_n, s m_ab |v_t| / dt) v_t / |v_t| on b (and the opposite on a),
    v_t the tangential part (along n_a) of v_b - v_a, m_ab = m_a m_b / (m_a + m_b),
    s = stick_fraction. Above the slip speed s m_ab |v_t| / dt > mu F_n this is
    Coulomb's law; below it the friction removes the fraction s of the pair's slip
    per step instead of reversing it, so pairs stick without the step-to-step
    chatter of pure Coulomb (stick_fraction = 1e30) in an explicit scheme.
    What it does (sliding_block sweep, mu 0.4): the same deceleration (1.000 mu g)
    either way; after the stop the slab rests (|v| < 1e-5 v0) with the cap and
    chatters at about 1e-3 v0 without it. Where the load is concentrated (the
    resolved A.7 slide, mu 0.6) the cap binds while the slip is small: the
    deceleration is 0.84 mu N/M with s = 0.5, 0.93 with s = 1, 0.97 pure Coulomb.

Pair forces are computed in gather form (each particle writes only itself) with
the pair's force evaluated by the same code from both rows, so it is bit-for-bit
equal and opposite and the result does not depend on the thread count.
"""
from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numpy as np
from numba import njit, prange

from ..fastmath import PAIR_FASTMATH
from ..kernels import cubic_f, cubic_f_sel
from .base import Term

SURFACE_FRACTION = 0.75
CORNER_FRACTION = 0.50
CORNER_MIN_ANGLE = math.radians(60.0)  # a lattice disc's steps turn 41 deg, a square corner 90
# the two faces of a convex corner are less than 180 degrees apart: two normals further
# apart are the two sides of a body one to four particles across (2D corners)
CORNER_MAX_ANGLE = math.radians(150.0)
FACE_MIN2 = 1  # 2D: a face's line holds at least this many neighbours (the top of a strip two across: one)
NORMALS = 2  # normals a particle may carry (2D corners)
# a sum (4.1) shorter than this fraction of the sum of its weights has no open side
# (the middle row of a body three particles thick): no normal, no zone. A flat
# face gives 0.43, a square corner 0.77.
NORMAL_MIN = 0.1
# leave other surface particles out of the normal sum (the thesis's choice)? Measured
# (tests/test_contact.py): including them is more accurate on lattice circles (R 12:
# largest error 11.9 deg against 18.5) and exact on square faces up to one particle
# from a corner (excluding them tilts the normal 2 particles from a corner by 15 deg).
EXCLUDE_SURFACE = False

# slots of the per body-pair parameter table c_par[body_a, body_b, :]
P_R, P_K, P_MU, P_STICK, P_HAT, P_DX, P_DAMP, P_ZONES = range(8)
NPAR = 8  # P_ZONES in par[a, b]: 1 when body a's zones act on body b
# Counts of neighbours within the support 2h (surface flags, a face's support, the
# candidates of a corner's normals) leave out those at 2h to within COUNT_TOL of it, as
# full_count does: at h = 1.5 dx lattice neighbours lie at exactly 2h (3 spacings), and
# whether the round-off of x_i - x_j put them inside depended on the spacing (at spacing
# 0.3 a 2 x 2 column's bottom corners had two normals instead of three;
# tests/test_similarity.py). W and its gradient vanish there, so no sum changes.
COUNT_TOL = 1e-9


@njit(cache=True, inline="always")
def _counted(r2, supp2):
    """Whether a neighbour at squared distance r2 counts as within the support (supp2 = 4 h^2)."""
    return r2 < supp2 * (1.0 - COUNT_TOL)


def full_count(dim: int, h_over_dx: float) -> int:
    """Neighbours of an interior particle of the square lattice within the support 2h."""
    rc = 2.0 * h_over_dx
    m = int(math.ceil(rc)) + 1
    g = np.arange(-m, m + 1)
    mesh = np.meshgrid(*([g] * dim), indexing="ij")
    r2 = sum(c.astype(float) ** 2 for c in mesh)
    return int(np.count_nonzero((r2 > 0) & (r2 < rc * rc - 1e-12)))


# ---------------------------------------------------------------- kernels
@njit(parallel=True, cache=True)
def surface_flags(x, body, nstart, nidx, supp2, full, flag):
    """flag[i] = 0 interior, 1 surface, 2 corner, by same-body neighbour count."""
    n = x.shape[0]
    surf = SURFACE_FRACTION * full
    corner = CORNER_FRACTION * full
    for i in prange(n):
        c = 0
        for k in range(nstart[i], nstart[i + 1]):
            j = nidx[k]
            if body[j] != body[i]:
                continue
            dx = x[i, 0] - x[j, 0]
            dy = x[i, 1] - x[j, 1]
            if _counted(dx * dx + dy * dy, supp2):
                c += 1
        if c <= corner:
            flag[i] = 2
        elif c <= surf:
            flag[i] = 1
        else:
            flag[i] = 0


@njit(cache=True, inline="always")
def _face_support2(i, cx, cy, x, body, nstart, nidx, supp2, tol, flat):
    """How many same-body neighbours of i lie on the line through x_i normal to c
    (|r.c| < flat); -1 when one lies further than tol outside along c (c is not the
    normal of an open face). The 2D form of _face_support."""
    cnt = 0
    for k in range(nstart[i], nstart[i + 1]):
        j = nidx[k]
        if body[j] != body[i]:
            continue
        dx = x[j, 0] - x[i, 0]
        dy = x[j, 1] - x[i, 1]
        if not _counted(dx * dx + dy * dy, supp2):
            continue
        rc = dx * cx + dy * cy
        if rc > tol:
            return -1
        if abs(rc) < flat:
            cnt += 1
    return cnt


@njit(cache=True, inline="always")
def _best_face2(i, ox, oy, fx, fy, cmin, x, body, flag, own, nstart, nidx, supp2, tol, flat):
    """(neighbours on its line, cx, cy) of the 2D face normal with the most neighbours on its
    line (at least FACE_MIN2; -1 if none) among: the own normal (ox, oy) less its part along
    f (the own normal itself when f = 0), the own normals of i's surface neighbours, and the
    own normal; the first of equals wins, and a candidate within acos(cmin) of f is left out."""
    best = -1
    bx = 0.0
    by = 0.0
    for k in range(nstart[i] - 1, nstart[i + 1] + 1):
        if k < nstart[i]:  # the own normal less its part along f
            d = ox * fx + oy * fy
            cx = ox - d * fx
            cy = oy - d * fy
            s = math.sqrt(cx * cx + cy * cy)
            if s < 0.1:
                continue
            cx /= s
            cy /= s
        elif k == nstart[i + 1]:  # the own normal (already the first candidate when f = 0)
            if fx == 0.0 and fy == 0.0:
                continue
            cx = ox
            cy = oy
        else:
            j = nidx[k]
            if body[j] != body[i] or flag[j] == 0 or own[j, 0] == 0.0 and own[j, 1] == 0.0:
                continue
            rx = x[j, 0] - x[i, 0]
            ry = x[j, 1] - x[i, 1]
            if not _counted(rx * rx + ry * ry, supp2):  # a list entry in the skin: not a neighbour
                continue
            cx = own[j, 0]
            cy = own[j, 1]
        if cx * fx + cy * fy > cmin:
            continue
        cnt = _face_support2(i, cx, cy, x, body, nstart, nidx, supp2, tol, flat)
        if cnt >= FACE_MIN2 and cnt > best:
            best = cnt
            bx = cx
            by = cy
    return best, bx, by


@njit(parallel=True, cache=True)
def surface_normals(x, body, flag, nstart, nidx, h, exclude_surface, own, nrm, nn, dxs=0.0):
    """Kernel-weighted normals (4.1) of surface particles: own[i] is particle i's
    normal, nrm[i, :nn[i]] the normals its zone uses (two at a corner). With
    exclude_surface, other surface particles are left out of the sum (the
    thesis's variant) unless that leaves nothing. dxs: the lattice spacing, for the
    open-face test of the corner normals (OPEN_TOL spacings; default h / 1.5)."""
    n = x.shape[0]
    supp = 2.0 * h
    tol = OPEN_TOL * (dxs if dxs > 0.0 else h / 1.5)
    for i in prange(n):
        own[i, 0] = 0.0
        own[i, 1] = 0.0
        nn[i] = 0
        if flag[i] == 0:
            continue
        for attempt in range(0 if exclude_surface else 1, 2):  # 0: without surface neighbours, 1: all
            sx = 0.0
            sy = 0.0
            sw = 0.0
            for k in range(nstart[i], nstart[i + 1]):
                j = nidx[k]
                if body[j] != body[i] or (attempt == 0 and flag[j] != 0):
                    continue
                dx = x[i, 0] - x[j, 0]
                dy = x[i, 1] - x[j, 1]
                r = math.sqrt(dx * dx + dy * dy)
                if r == 0.0 or r >= supp:
                    continue
                w = cubic_f(r / h) / r
                sx += dx * w
                sy += dy * w
                sw += r * w
            s = math.sqrt(sx * sx + sy * sy)
            if s > NORMAL_MIN * sw:  # else no side is open (a layer inside a thin body)
                own[i, 0] = sx / s
                own[i, 1] = sy / s
                nn[i] = 1
                break
    for i in prange(n):
        if nn[i] == 0:
            continue
        ox = own[i, 0]
        oy = own[i, 1]
        nrm[i, 0, 0] = ox
        nrm[i, 0, 1] = oy
        if flag[i] != 2:
            continue
        # a corner: the neighbouring face normals turned furthest either way
        lo = 0.0
        hi = 0.0
        jlo = -1
        jhi = -1
        for k in range(nstart[i], nstart[i + 1]):
            j = nidx[k]
            if body[j] != body[i] or flag[j] != 1 or own[j, 0] == 0.0 and own[j, 1] == 0.0:
                continue
            dx = x[i, 0] - x[j, 0]
            dy = x[i, 1] - x[j, 1]
            if not _counted(dx * dx + dy * dy, supp * supp):
                continue
            ang = math.atan2(ox * own[j, 1] - oy * own[j, 0], ox * own[j, 0] + oy * own[j, 1])
            if jlo < 0 or ang < lo:
                lo = ang
                jlo = j
            if jhi < 0 or ang > hi:
                hi = ang
                jhi = j
        if jlo >= 0 and CORNER_MIN_ANGLE < hi - lo < CORNER_MAX_ANGLE:
            nrm[i, 0, 0] = own[jlo, 0]
            nrm[i, 0, 1] = own[jlo, 1]
            nrm[i, 1, 0] = own[jhi, 0]
            nrm[i, 1, 1] = own[jhi, 1]
            nn[i] = 2
            continue
        # No two faces that way: either the particle keeps its own normal (a lattice
        # disc's steps), or it is a corner of a body one to four particles across, whose
        # faces have few or no face particles (flag 1) and whose other side's face
        # particles are within reach (the two furthest turned are then the two sides, 180
        # degrees apart, or one side only). There the faces are picked as in 3D
        # (corner_normals3): candidates are the own normals of the surface neighbours, the
        # own normal, and the own normal less its part along the first face picked; a
        # face's normal is open (no same-body neighbour more than OPEN_TOL outside along
        # it) and has at least FACE_MIN2 neighbours on its line (within FACE_FLAT); the
        # first face has the most, the second the most of those more than
        # CORNER_MIN_ANGLE from the first. With one face found the own normal stays.
        flat = FACE_FLAT * tol / OPEN_TOL
        best, f0x, f0y = _best_face2(i, ox, oy, 0.0, 0.0, 2.0, x, body, flag, own, nstart, nidx, supp * supp, tol, flat)
        if best < 0:
            continue
        best, f1x, f1y = _best_face2(i, ox, oy, f0x, f0y, math.cos(CORNER_MIN_ANGLE), x, body, flag, own, nstart, nidx,
                                     supp * supp, tol, flat)
        if best >= 0:
            nrm[i, 0, 0] = f0x
            nrm[i, 0, 1] = f0y
            nrm[i, 1, 0] = f1x
            nrm[i, 1, 1] = f1y
            nn[i] = 2


@njit(cache=True)
def zone_force(a, b, x, v, m, nrm, nn, par, dt):
    """Force on b from the zone of surface particle a: (fx, fy, fn); fn = 0 when
    b is outside. The same call serves both rows of the pair (bit-identical)."""
    R = par[P_R]
    dxs = par[P_DX]
    rx = x[b, 0] - x[a, 0]
    ry = x[b, 1] - x[a, 1]
    best = -1
    best_rp = 0.0
    best_rt = 0.0
    for q in range(nn[a]):
        nx = nrm[a, q, 0]
        ny = nrm[a, q, 1]
        rp = rx * nx + ry * ny
        rt = ry * nx - rx * ny
        if abs(rp) >= R or abs(rt) >= dxs:
            return 0.0, 0.0, 0.0
        if best < 0 or rp > best_rp:
            best = q
            best_rp = rp
            best_rt = rt
    if best < 0:
        return 0.0, 0.0, 0.0
    nx = nrm[a, best, 0]
    ny = nrm[a, best, 1]
    ux = v[b, 0] - v[a, 0]
    uy = v[b, 1] - v[a, 1]
    un = ux * nx + uy * ny
    mab = m[a] * m[b] / (m[a] + m[b])
    k = par[P_K]
    fn = (1.0 - par[P_HAT] * abs(best_rt) / dxs) * (k * (R - best_rp) - 2.0 * par[P_DAMP] * math.sqrt(k * mab) * un)
    if fn <= 0.0:  # the dashpot may slow a separation, never pull
        return 0.0, 0.0, 0.0
    fx = fn * nx
    fy = fn * ny
    mu = par[P_MU]
    if mu > 0.0:
        tx = ux - un * nx
        ty = uy - un * ny
        vt = math.sqrt(tx * tx + ty * ty)
        if vt > 0.0:
            ft = mu * fn
            cap = par[P_STICK] * mab * vt / dt
            if cap < ft:
                ft = cap
            fx -= ft * tx / vt
            fy -= ft * ty / vt
    return fx, fy, fn


@njit(parallel=True, cache=True)
def contact_forces(x, v, m, dt, acc, body, flag, nrm, nn, cstart, cidx, par):
    """Add the contact accelerations to acc (gather form; par indexed by body, the declared body)."""
    n = x.shape[0]
    for i in prange(n):
        fx = 0.0
        fy = 0.0
        for k in range(cstart[i], cstart[i + 1]):
            j = cidx[k]
            if nn[i] > 0 and par[body[i], body[j], P_ZONES] > 0.0:  # i's zone pushes j: -F on i
                gx, gy, gn = zone_force(i, j, x, v, m, nrm, nn, par[body[i], body[j]], dt)
                fx -= gx
                fy -= gy
            if nn[j] > 0 and par[body[j], body[i], P_ZONES] > 0.0:  # j's zone pushes i: +F on i
                gx, gy, gn = zone_force(j, i, x, v, m, nrm, nn, par[body[j], body[i]], dt)
                fx += gx
                fy += gy
        acc[i, 0] += fx / m[i]
        acc[i, 1] += fy / m[i]


@njit(cache=True)
def contact_step(x, v, m, h, dt, acc, nstart, nidx, body, grp, flag, own, nrm, nn, cstart, cidx, par):
    """One step of contact: normals of the current positions, then the forces (the
    parameters by declared body, grp)."""
    surface_normals(x, body, flag, nstart, nidx, h, EXCLUDE_SURFACE, own, nrm, nn, par[:, :, P_DX].max())
    contact_forces(x, v, m, dt, acc, grp, flag, nrm, nn, cstart, cidx, par)


# ---------------------------------------------------------------- 3D kernels
# The same rules in 3D (docs/CONTACT3D.md): the count thresholds are the same
# fractions of the 3D full count (92 for h = 1.5 dx), which puts a face particle at
# 63% (surface), the layer below at 86% (interior), an edge at 39% and a corner at
# 24% (several normals); every particle of a 2 x 2 column counts at most 21%.
# Normals of a particle flagged 2 (an edge or corner) are picked at each list rebuild
# from candidates: its own normal, its surface neighbours' own normals and their sums
# with its own, and these projected on the plane of a normal already picked. A
# candidate is a face's normal when no same-body neighbour lies further than
# OPEN_TOL outside along it; of those more than CORNER_MIN_ANGLE from every normal
# picked, the next picked is the one with the most neighbours on its plane (within
# FACE_FLAT), at least FACE_MIN: a lattice face's exact normal beats a tilted one, and
# the bisector of an edge (only the edge line on its plane) loses to both faces. A
# particle with one face found keeps its own normal (the steps of a lattice sphere).
# Between rebuilds the normals turn with the particle's own normal (the rotation that
# takes its own normal at the rebuild to its own normal now).
# Hysteresis of the flags: in 3D, 30 lattice points lie exactly on the support sphere
# r = 2h = 3 dx (h = 1.5 dx), 17 of them on a face particle's side, so a compression of
# the lattice below 1% adds up to 17 to a face particle's count (58 -> 75 of 92, 82%)
# and would make it interior, without its normal, while it is pressed (measured on
# hertz_sphere: the block's top particle under the sphere's apex lost its zone at
# t = 66 and the load fell to zero). A flag is kept until the count passes these.
SURFACE_KEEP = 0.85  # a face particle with the whole shell counts 75 (82%); the layer under a face 79 (86%)
CORNER_KEEP = 0.60  # an edge particle with its shell points counts at most 46 (50%)
# A count cannot tell a face particle pressed by more than a few per cent from the layer
# under a face: pressed further, the count passes SURFACE_KEEP too (hertz_sphere, thesis
# scheme: the top particle on the axis counts 79 at delta 0.28, loses its zone and the
# load falls; docs/CONTACT3D.md). So a surface particle whose count has passed its keep
# also stays one while its normal sum (4.1) has an open side (at least NORMAL_MIN of its
# weights, as own_normals3 decides whether it has a normal): pressing a face does not
# close it. Only particles already flagged are kept so; the layer under a face (never
# flagged: 86% at rest) stays interior however it is pressed.
OPEN_TOL = 0.25  # spacings: a candidate normal with a same-body neighbour further outside is not a face's
FACE_FLAT = 0.1  # spacings: neighbours this close to a candidate's plane count as its face's
FACE_MIN = 2  # a face has at least this many neighbours on its plane (an edge line has them too)
NORMALS3 = 3  # an edge has two faces, a corner three
# a zone's box (tangent_frames3) is widened by this fraction of R_contact + dx: far more
# than the round-off between its extents and zone_force3's dot products (about 1e-16)
BOX_PAD = 1e-9


@njit(cache=True, inline="always")
def _normal_sum3(i, x, body, nstart, nidx, supp2, inv_h):
    """The kernel-weighted normal sum (4.1) of particle i over its same-body neighbours
    and the sum of its weights, (sx, sy, sz, sw). The loop body has no branch (an entry of
    another body, beyond the support or at r = 0 adds a zero), so it vectorises where the
    caller is compiled with fast-math flags (own_normals3); inlined, it is compiled with
    the caller's flags."""
    bi = body[i]
    xi0 = x[i, 0]
    xi1 = x[i, 1]
    xi2 = x[i, 2]
    sx = 0.0
    sy = 0.0
    sz = 0.0
    sw = 0.0
    for k in range(nstart[i], nstart[i + 1]):
        j = nidx[k]
        dx = xi0 - x[j, 0]
        dy = xi1 - x[j, 1]
        dz = xi2 - x[j, 2]
        r2 = dx * dx + dy * dy + dz * dz
        ok = (r2 < supp2) & (r2 > 0.0) & (body[j] == bi)
        r = math.sqrt(r2)
        w = cubic_f_sel(r * inv_h) / r if ok else 0.0
        sx += dx * w
        sy += dy * w
        sz += dz * w
        sw += r * w
    return sx, sy, sz, sw


@njit(cache=True, inline="always")
def _open_side(i, x, body, nstart, nidx, supp2):
    """Whether the normal sum (4.1) of particle i over its same-body neighbours is at
    least NORMAL_MIN of the sum of its weights (the sums of own_normals3)."""
    sx, sy, sz, sw = _normal_sum3(i, x, body, nstart, nidx, supp2, 2.0 / math.sqrt(supp2))
    return math.sqrt(sx * sx + sy * sy + sz * sz) >= NORMAL_MIN * sw


@njit(parallel=True, cache=True)
def surface_flags3(x, body, nstart, nidx, supp2, full, flag):
    """flag[i] = 0 interior, 1 surface, 2 edge or corner, by same-body neighbour count,
    with hysteresis (the flag before is in flag): a surface particle stays one up to
    SURFACE_KEEP of the full count, an edge or corner up to CORNER_KEEP, and beyond
    while its normal sum has an open side (_open_side)."""
    n = x.shape[0]
    surf = SURFACE_FRACTION * full
    corner = CORNER_FRACTION * full
    surf_keep = SURFACE_KEEP * full
    corner_keep = CORNER_KEEP * full
    for i in prange(n):
        old = flag[i]
        c = 0
        for k in range(nstart[i], nstart[i + 1]):
            j = nidx[k]
            if body[j] != body[i]:
                continue
            dx = x[i, 0] - x[j, 0]
            dy = x[i, 1] - x[j, 1]
            dz = x[i, 2] - x[j, 2]
            if _counted(dx * dx + dy * dy + dz * dz, supp2):
                c += 1
        if c <= corner or old == 2 and c <= corner_keep:
            flag[i] = 2
        elif c <= surf or old >= 1 and c <= surf_keep:
            flag[i] = 1
        elif old >= 1 and _open_side(i, x, body, nstart, nidx, supp2):
            flag[i] = 1
        else:
            flag[i] = 0


@njit(parallel=True, cache=True, fastmath=PAIR_FASTMATH)
def own_normals3(x, body, flag, nstart, nidx, h, own):
    """Kernel-weighted normal (4.1) of every surface particle over all its same-body
    neighbours (_normal_sum3, vectorised as pass 1 with its fast-math flags: the same sums
    in a fixed order of partial sums); zero where the sum has no open side (shorter than
    NORMAL_MIN of its weights)."""
    n = x.shape[0]
    supp2 = 4.0 * h * h
    inv_h = 1.0 / h
    for i in prange(n):
        own[i, 0] = 0.0
        own[i, 1] = 0.0
        own[i, 2] = 0.0
        if flag[i] == 0:
            continue
        sx, sy, sz, sw = _normal_sum3(i, x, body, nstart, nidx, supp2, inv_h)
        s = math.sqrt(sx * sx + sy * sy + sz * sz)
        if s > NORMAL_MIN * sw:
            own[i, 0] = sx / s
            own[i, 1] = sy / s
            own[i, 2] = sz / s


@njit(cache=True)
def _candidate(i, q, x, body, own, nstart, nidx, supp2, c):
    """Candidate normal q of particle i into c (False when there is none): q = 0 its
    own normal, 2p + 1 the own normal of its p-th row entry, 2p + 2 that plus its own."""
    if q == 0:
        c[0] = own[i, 0]
        c[1] = own[i, 1]
        c[2] = own[i, 2]
        return True
    p = (q - 1) // 2
    j = nidx[nstart[i] + p]
    if body[j] != body[i]:
        return False
    ox = own[j, 0]
    oy = own[j, 1]
    oz = own[j, 2]
    if ox == 0.0 and oy == 0.0 and oz == 0.0:
        return False
    dx = x[i, 0] - x[j, 0]
    dy = x[i, 1] - x[j, 1]
    dz = x[i, 2] - x[j, 2]
    if not _counted(dx * dx + dy * dy + dz * dz, supp2):
        return False
    if (q - 1) % 2 == 1:
        ox += own[i, 0]
        oy += own[i, 1]
        oz += own[i, 2]
    s = math.sqrt(ox * ox + oy * oy + oz * oz)
    if s < 0.1:
        return False
    c[0] = ox / s
    c[1] = oy / s
    c[2] = oz / s
    return True


@njit(cache=True)
def _project(c, p):
    """c projected on the plane normal to the unit vector p, normalised (False when
    c is within about 17 deg of p)."""
    d = c[0] * p[0] + c[1] * p[1] + c[2] * p[2]
    c[0] -= d * p[0]
    c[1] -= d * p[1]
    c[2] -= d * p[2]
    s = math.sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2])
    if s < 0.3:
        return False
    c[0] /= s
    c[1] /= s
    c[2] /= s
    return True


@njit(cache=True)
def _face_support(i, c, x, body, nstart, nidx, supp2, tol, flat):
    """How many same-body neighbours of i lie on the plane through x_i normal to c
    (|r.c| < flat); -1 when one lies further than tol outside along c (c is not the
    normal of an open face)."""
    cnt = 0
    for k in range(nstart[i], nstart[i + 1]):
        j = nidx[k]
        if body[j] != body[i]:
            continue
        dx = x[j, 0] - x[i, 0]
        dy = x[j, 1] - x[i, 1]
        dz = x[j, 2] - x[i, 2]
        if not _counted(dx * dx + dy * dy + dz * dz, supp2):
            continue
        rc = dx * c[0] + dy * c[1] + dz * c[2]
        if rc > tol:
            return -1
        if abs(rc) < flat:
            cnt += 1
    return cnt


@njit(parallel=True, cache=True)
def corner_normals3(x, body, flag, nstart, nidx, h, dxs, own, own0, ref, nrm, nn, redo):
    """The normals of every surface particle with redo[i] (one on a face, up to three
    at edges and corners: rules above). For an edge or corner, own0 keeps the own
    normal they were picked with and the direction to ref, the same-body neighbour
    furthest from the line of the own normal (turn_normals3)."""
    n = x.shape[0]
    supp2 = 4.0 * h * h
    tol = OPEN_TOL * dxs
    flat = FACE_FLAT * dxs
    cmax = math.cos(CORNER_MIN_ANGLE)
    for i in prange(n):
        if not redo[i]:
            continue
        for a in range(3):
            own0[i, a] = own[i, a]
            own0[i, 3 + a] = 0.0
            nrm[i, 0, a] = own[i, a]
        ref[i] = -1
        nn[i] = 0 if own[i, 0] == 0.0 and own[i, 1] == 0.0 and own[i, 2] == 0.0 else 1
        if nn[i] == 0 or flag[i] != 2:
            continue
        bperp = 0.0
        for k in range(nstart[i], nstart[i + 1]):
            j = nidx[k]
            if body[j] != body[i]:
                continue
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            dz = x[j, 2] - x[i, 2]
            r2 = dx * dx + dy * dy + dz * dz
            if not _counted(r2, supp2):
                continue
            d = dx * own[i, 0] + dy * own[i, 1] + dz * own[i, 2]
            perp = r2 - d * d
            if perp > bperp + 1e-12 * dxs * dxs:
                bperp = perp
                ref[i] = j
                own0[i, 3] = dx
                own0[i, 4] = dy
                own0[i, 5] = dz
        c = np.empty(3)
        best = np.empty(3)
        ncand = 1 + 2 * (nstart[i + 1] - nstart[i])
        got = 0
        for slot in range(NORMALS3):
            bscore = -1
            # candidates as they are (pass 0), then projected on the plane of each picked normal
            for proj in range(got + 1):
                for q in range(ncand):
                    if not _candidate(i, q, x, body, own, nstart, nidx, supp2, c):
                        continue
                    if proj > 0 and not _project(c, nrm[i, proj - 1]):
                        continue
                    far = True
                    for p in range(got):
                        if c[0] * nrm[i, p, 0] + c[1] * nrm[i, p, 1] + c[2] * nrm[i, p, 2] >= cmax:
                            far = False
                    if not far:
                        continue
                    score = _face_support(i, c, x, body, nstart, nidx, supp2, tol, flat)
                    if score > bscore:
                        bscore = score
                        best[0] = c[0]
                        best[1] = c[1]
                        best[2] = c[2]
            if bscore < FACE_MIN:
                break
            for a in range(3):
                nrm[i, slot, a] = best[a]
            got += 1
        if got <= 1:  # one face (or none open): the particle keeps its own normal
            for a in range(3):
                nrm[i, 0, a] = own[i, a]
            got = 1
        nn[i] = got


@njit(cache=True, inline="always")
def _frame(n0, n1, n2, r0, r1, r2):
    """Orthonormal frame rows (n, e2, e3) of the unit n and r (e2 along r's part normal
    to n), as (ok, its 9 entries row by row); ok False when r is (nearly) along n."""
    d = r0 * n0 + r1 * n1 + r2 * n2
    ux = r0 - d * n0
    uy = r1 - d * n1
    uz = r2 - d * n2
    s = math.sqrt(ux * ux + uy * uy + uz * uz)
    if s < 1e-6 * math.sqrt(r0 * r0 + r1 * r1 + r2 * r2):  # relative: r is a length
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    ux /= s
    uy /= s
    uz /= s
    return (True, n0, n1, n2, ux, uy, uz,
            n1 * uz - n2 * uy, n2 * ux - n0 * uz, n0 * uy - n1 * ux)


@njit(cache=True, inline="always")
def _turn(i, x, flag, own, own0, ref, nrm, nn):
    """turn_normals3 for particle i."""
    if nn[i] == 0 or own[i, 0] == 0.0 and own[i, 1] == 0.0 and own[i, 2] == 0.0:
        return
    if flag[i] != 2:
        nrm[i, 0, 0] = own[i, 0]
        nrm[i, 0, 1] = own[i, 1]
        nrm[i, 0, 2] = own[i, 2]
        return
    j = ref[i]
    if j < 0:
        return
    ok0, a00, a01, a02, a10, a11, a12, a20, a21, a22 = _frame(own0[i, 0], own0[i, 1], own0[i, 2],
                                                               own0[i, 3], own0[i, 4], own0[i, 5])
    if not ok0:
        return
    r0 = x[j, 0] - x[i, 0]
    r1 = x[j, 1] - x[i, 1]
    r2 = x[j, 2] - x[i, 2]
    ok1, b00, b01, b02, b10, b11, b12, b20, b21, b22 = _frame(own[i, 0], own[i, 1], own[i, 2], r0, r1, r2)
    if not ok1:
        return
    for q in range(nn[i]):
        # v' = F1^T (F0 v)
        c0 = a00 * nrm[i, q, 0] + a01 * nrm[i, q, 1] + a02 * nrm[i, q, 2]
        c1 = a10 * nrm[i, q, 0] + a11 * nrm[i, q, 1] + a12 * nrm[i, q, 2]
        c2 = a20 * nrm[i, q, 0] + a21 * nrm[i, q, 1] + a22 * nrm[i, q, 2]
        nrm[i, q, 0] = b00 * c0 + b10 * c1 + b20 * c2
        nrm[i, q, 1] = b01 * c0 + b11 * c1 + b21 * c2
        nrm[i, q, 2] = b02 * c0 + b12 * c1 + b22 * c2
    own0[i, 0] = own[i, 0]
    own0[i, 1] = own[i, 1]
    own0[i, 2] = own[i, 2]
    own0[i, 3] = r0
    own0[i, 4] = r1
    own0[i, 5] = r2


@njit(parallel=True, cache=True)
def turn_normals3(x, flag, own, own0, ref, nrm, nn):
    """A face particle's normal is its own normal. The normals of an edge or corner
    particle turn as its frame does: the frame of its own normal and the direction to
    one same-body neighbour (ref, picked at the rebuild), own0[:, :3] and own0[:, 3:]
    at the last step; the rotation is F_now^T F_then, exact for a rigid rotation. A
    particle whose sum has no open side now keeps its normals."""
    n = own.shape[0]
    for i in prange(n):
        _turn(i, x, flag, own, own0, ref, nrm, nn)


@njit(cache=True)
def tangents3(nx, ny, nz):
    """Two unit tangents of the unit normal n: t1 = e x n / |e x n| with e the axis
    least along n (so a face of the lattice gets lattice-aligned tangents), t2 = n x t1."""
    ax = abs(nx)
    ay = abs(ny)
    az = abs(nz)
    if ax <= ay and ax <= az:  # e = x
        t1x, t1y, t1z = 0.0, -nz, ny
    elif ay <= az:  # e = y
        t1x, t1y, t1z = nz, 0.0, -nx
    else:  # e = z
        t1x, t1y, t1z = -ny, nx, 0.0
    s = math.sqrt(t1x * t1x + t1y * t1y + t1z * t1z)
    t1x /= s
    t1y /= s
    t1z /= s
    return t1x, t1y, t1z, ny * t1z - nz * t1y, nz * t1x - nx * t1z, nx * t1y - ny * t1x


@njit(cache=True, inline="always")
def _frames(i, nrm, nn, tan, box, R, dxs):
    """tangent_frames3 for particle i."""
    b0 = np.inf
    b1 = np.inf
    b2 = np.inf
    for q in range(nn[i]):
        nx = nrm[i, q, 0]
        ny = nrm[i, q, 1]
        nz = nrm[i, q, 2]
        t1x, t1y, t1z, t2x, t2y, t2z = tangents3(nx, ny, nz)
        tan[i, q, 0] = t1x
        tan[i, q, 1] = t1y
        tan[i, q, 2] = t1z
        tan[i, q, 3] = t2x
        tan[i, q, 4] = t2y
        tan[i, q, 5] = t2z
        b0 = min(b0, R * abs(nx) + dxs * (abs(t1x) + abs(t2x)))
        b1 = min(b1, R * abs(ny) + dxs * (abs(t1y) + abs(t2y)))
        b2 = min(b2, R * abs(nz) + dxs * (abs(t1z) + abs(t2z)))
    pad = BOX_PAD * (R + dxs)
    box[i, 0] = b0 + pad
    box[i, 1] = b1 + pad
    box[i, 2] = b2 + pad


@njit(parallel=True, cache=True)
def tangent_frames3(nrm, nn, tan, box, R, dxs):
    """tan[i, q] = the two tangents (tangents3) of each normal nrm[i, q] in use, made
    once per step instead of once per pair and normal; box[i] = the half-sizes of an
    axis-aligned box about particle i that holds its whole zone for any pair row
    (R and dxs the largest R_contact and spacing of the rows): the zone of a normal
    is its cube (half-sizes R along n, dxs along t1 and t2), whose extent along axis
    a is R |n_a| + dxs (|t1_a| + |t2_a|); an edge's or corner's zone lies in each of
    its cubes, so in the least of their extents. Widened by BOX_PAD so that
    round-off never puts outside the box a point that zone_force3 finds inside."""
    n = nn.shape[0]
    for i in prange(n):
        _frames(i, nrm, nn, tan, box, R, dxs)


@njit(parallel=True, cache=True)
def turn_frames3(x, flag, own, own0, ref, nrm, nn, tan, box, R, dxs):
    """turn_normals3 then tangent_frames3, in one loop (one pass over the normals):
    the same operations on each particle, so the same numbers to the bit."""
    n = own.shape[0]
    for i in prange(n):
        _turn(i, x, flag, own, own0, ref, nrm, nn)
        _frames(i, nrm, nn, tan, box, R, dxs)


@njit(cache=True, inline="always")
def zone_force3(a, b, x, v, m, nrm, tan, nn, par, dt):
    """Force on b from the zone of surface particle a in 3D: (fx, fy, fz, fn). The
    zone of one normal is the cube |r.n| < R_contact, |r.t1|, |r.t2| < dx (tangents
    tan, tangent_frames3); an edge's or corner's is the intersection of its normals'
    cubes, and the force acts along the normal of least penetration. Hat weight
    (1 - |r.t1|/dx)(1 - |r.t2|/dx)."""
    R = par[P_R]
    dxs = par[P_DX]
    rx = x[b, 0] - x[a, 0]
    ry = x[b, 1] - x[a, 1]
    rz = x[b, 2] - x[a, 2]
    best = -1
    best_rp = 0.0
    best_w = 0.0
    for q in range(nn[a]):
        nx = nrm[a, q, 0]
        ny = nrm[a, q, 1]
        nz = nrm[a, q, 2]
        rp = rx * nx + ry * ny + rz * nz
        if abs(rp) >= R:
            return 0.0, 0.0, 0.0, 0.0
        s1 = abs(rx * tan[a, q, 0] + ry * tan[a, q, 1] + rz * tan[a, q, 2])
        s2 = abs(rx * tan[a, q, 3] + ry * tan[a, q, 4] + rz * tan[a, q, 5])
        if s1 >= dxs or s2 >= dxs:
            return 0.0, 0.0, 0.0, 0.0
        if best < 0 or rp > best_rp:
            best = q
            best_rp = rp
            best_w = 1.0 - par[P_HAT] * (1.0 - (1.0 - s1 / dxs) * (1.0 - s2 / dxs))
    if best < 0:
        return 0.0, 0.0, 0.0, 0.0
    nx = nrm[a, best, 0]
    ny = nrm[a, best, 1]
    nz = nrm[a, best, 2]
    ux = v[b, 0] - v[a, 0]
    uy = v[b, 1] - v[a, 1]
    uz = v[b, 2] - v[a, 2]
    un = ux * nx + uy * ny + uz * nz
    mab = m[a] * m[b] / (m[a] + m[b])
    k = par[P_K]
    fn = best_w * (k * (R - best_rp) - 2.0 * par[P_DAMP] * math.sqrt(k * mab) * un)
    if fn <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    fx = fn * nx
    fy = fn * ny
    fz = fn * nz
    mu = par[P_MU]
    if mu > 0.0:
        tx = ux - un * nx
        ty = uy - un * ny
        tz = uz - un * nz
        vt = math.sqrt(tx * tx + ty * ty + tz * tz)
        if vt > 0.0:
            ft = mu * fn
            cap = par[P_STICK] * mab * vt / dt
            if cap < ft:
                ft = cap
            fx -= ft * tx / vt
            fy -= ft * ty / vt
            fz -= ft * tz / vt
    return fx, fy, fz, fn


@njit(parallel=True, cache=True)
def contact_forces3(x, v, m, dt, acc, grp, nrm, tan, nn, box, cstart, cmid, cmir, cidx, cf, par):
    """Add the 3D contact accelerations to acc, each pair evaluated once. The list's
    rows are split (neighbours.build_split): on its upper entry k in row i a pair's
    force on i (both particles' zones; par by group) is made, added to i and kept in
    cf[:, k]; the lower entries of row j then subtract what their mirrors kept. The
    two forces are opposite to the bit, and every particle's sum runs in the order of
    its row whatever the thread count."""
    n = x.shape[0]
    for i in prange(n):
        fx = 0.0
        fy = 0.0
        fz = 0.0
        xi0 = x[i, 0]
        xi1 = x[i, 1]
        xi2 = x[i, 2]
        gi = grp[i]
        zi = nn[i] > 0
        bi0 = box[i, 0]
        bi1 = box[i, 1]
        bi2 = box[i, 2]
        # unsigned indices: numba wraps a signed index (a[-1] is the last element), a
        # select per load; unsigned, the loop takes 10% less time (the same arithmetic)
        for k in range(np.uint64(cmid[i]), np.uint64(cstart[i + 1])):
            j = np.uint64(cidx[k])
            px = 0.0
            py = 0.0
            pz = 0.0
            rx = x[j, 0] - xi0
            ry = x[j, 1] - xi1
            rz = x[j, 2] - xi2
            ax = abs(rx)
            ay = abs(ry)
            az = abs(rz)
            # the zone tests only where the other particle is in the zone's box
            # (tangent_frames3): most entries are neighbours' particles outside every zone
            ini = zi & (ax < bi0) & (ay < bi1) & (az < bi2)
            inj = (nn[j] > 0) & (ax < box[j, 0]) & (ay < box[j, 1]) & (az < box[j, 2])
            if ini | inj:
                gj = grp[j]
                if ini and par[gi, gj, P_ZONES] > 0.0:
                    gx, gy, gz, gn = zone_force3(i, j, x, v, m, nrm, tan, nn, par[gi, gj], dt)
                    px -= gx
                    py -= gy
                    pz -= gz
                if inj and par[gj, gi, P_ZONES] > 0.0:
                    gx, gy, gz, gn = zone_force3(j, i, x, v, m, nrm, tan, nn, par[gj, gi], dt)
                    px += gx
                    py += gy
                    pz += gz
            cf[0, k] = px
            cf[1, k] = py
            cf[2, k] = pz
            fx += px
            fy += py
            fz += pz
        acc[i, 0] += fx / m[i]
        acc[i, 1] += fy / m[i]
        acc[i, 2] += fz / m[i]
    for j in prange(n):
        fx = 0.0
        fy = 0.0
        fz = 0.0
        for q in range(np.uint64(cstart[j]), np.uint64(cmid[j])):
            k = np.uint64(cmir[q])
            fx += cf[0, k]
            fy += cf[1, k]
            fz += cf[2, k]
        acc[j, 0] -= fx / m[j]
        acc[j, 1] -= fy / m[j]
        acc[j, 2] -= fz / m[j]


@njit(cache=True)
def contact_step3(x, v, m, h, dt, acc, nstart, nidx, body, grp, flag, own, own0, ref, nrm, tan, nn, box, cstart, cmid,
                  cmir, cidx, cf, par, own_in_pass1=False):
    """One 3D step of contact: own normals of the current positions (unless pass 1 has
    made them, ``own_in_pass1``: Contact.pass1_pair), the normals turned with them and
    their tangents (one loop), then the forces."""
    if not own_in_pass1:
        own_normals3(x, body, flag, nstart, nidx, h, own)
    turn_frames3(x, flag, own, own0, ref, nrm, nn, tan, box, par[:, :, P_R].max(), par[:, :, P_DX].max())
    contact_forces3(x, v, m, dt, acc, grp, nrm, tan, nn, box, cstart, cmid, cmir, cidx, cf, par)


# ---------------------------------------------------------------- the term
_SOURCE_HASH = hashlib.sha256(Path(__file__).read_bytes()).hexdigest()[:12]
ARRAYS = ("c_body", "c_grp", "c_flag", "c_own", "c_nrm", "c_nn", "c_start", "c_index", "c_par")
ARRAYS3 = ARRAYS + ("c_own0", "c_ref", "c_tan", "c_box", "c_mid", "c_mir", "c_f")


class Contact(Term):
    """Penalty contact + friction; lists rebuilt with the kernel list. The parameter
    table is indexed by declared body (``c_grp``: the members of a body array share
    one row), the same-body tests by member (``c_body``)."""

    def __init__(self, case, gmask, par, cutoff):
        # the source hash in the import line renames the generated module when this
        # file changes: numba's cache of the generated step does not see changes to
        # the functions it calls in other modules
        fn = "contact_step3" if case.dimension == 3 else "contact_step"
        super().__init__("contact", arrays=ARRAYS3 if case.dimension == 3 else ARRAYS,
                         imports=f"from sphbench.physics.contact import {fn}  # contact.py {_SOURCE_HASH}")
        self.gmask = gmask  # declared bodies in contact
        self.cmask = member_mask(case, gmask)  # members in contact (the scene's bodies)
        self.par = par
        self.cutoff = cutoff
        self.full = full_count(case.dimension, case.kernel.h_over_dx)
        self.h = case.h
        self.dx = case.spacing
        self.dim = case.dimension
        # the 2D step's normals read every surface particle's kernel row; the 3D term
        # works out a rigid member's flags and normals once (rebuild) and keeps them
        self.reads_rigid_rows = case.dimension == 2
        # In 3D, with the updated form and the cubic spline, pass 1 forms the own normals'
        # sums (4.1) beside its own: its loop has every entry's r, its inside test and the
        # kernel's shape value fw = W / wfac, the weights of own_normals3, so a separate
        # loop over the rows (11% of the A.15 step) is saved. Elsewhere (the total form,
        # whose list and kernel are those of t = 0; another kernel, whose fw is not the
        # cubic spline's) the contact step makes them (own_normals3).
        self.own_in_pass1 = (case.dimension == 3 and case.kernel.kind == "cubic_spline"
                             and case.physics.formulation != "total")
        self.needs_w = self.own_in_pass1

    def _fused(self, ctx) -> bool:
        """Whether the step built for ctx makes the own normals in pass 1 (the snippets and
        the step's call decide it alike)."""
        return self.own_in_pass1 and ctx.dim == 3 and ctx.kernel == "cubic_spline" and not ctx.total

    # own normals (4.1) in pass 1: the weight of an entry is W(r) / r (own_normals3's),
    # over same-body entries inside the support; a flagged particle gets the unit sum
    # where the sum has an open side (NORMAL_MIN of the weights), every other one zero
    def pass1_init(self, ctx):
        if not self._fused(ctx):
            return ""
        return "cn_0 = 0.0\ncn_1 = 0.0\ncn_2 = 0.0\ncn_w = 0.0\ncn_b = c_body[i]"

    def pass1_pair(self, ctx):
        if not self._fused(ctx):
            return ""
        return ("cn_wt = fw / r if inside & (c_body[j] == cn_b) else 0.0\n"
                "cn_0 += d0 * cn_wt\ncn_1 += d1 * cn_wt\ncn_2 += d2 * cn_wt\ncn_w += r * cn_wt")

    def pass1_store(self, ctx):
        if not self._fused(ctx):
            return ""
        return f"""cn_s = math.sqrt(cn_0 * cn_0 + cn_1 * cn_1 + cn_2 * cn_2)
if c_flag[i] != 0 and cn_s > {NORMAL_MIN!r} * cn_w:
    c_own[i, 0] = cn_0 / cn_s
    c_own[i, 1] = cn_1 / cn_s
    c_own[i, 2] = cn_2 / cn_s
else:
    c_own[i, 0] = 0.0
    c_own[i, 1] = 0.0
    c_own[i, 2] = 0.0"""

    def step(self, ctx):
        if ctx.dim == 3:
            return ("contact_step3(x, v, m, h, dt, acc, nstart, nidx, c_body, c_grp, c_flag, c_own, c_own0, "
                    "c_ref, c_nrm, c_tan, c_nn, c_box, c_start, c_mid, c_mir, c_index, c_f, c_par, "
                    f"{self._fused(ctx)})")
        return ("contact_step(x, v, m, h, dt, acc, nstart, nidx, c_body, c_grp, c_flag, c_own, c_nrm, c_nn, "
                "c_start, c_index, c_par)")

    def scene_arrays(self, scene) -> dict:
        n, d = scene.n, scene.dim
        grp = scene.group if scene.group is not None else scene.body
        out = {
            "c_body": scene.body.astype(np.int64).copy(),
            "c_grp": grp.astype(np.int64).copy(),
            "c_flag": np.zeros(n, np.int64),
            "c_own": np.zeros((n, d)),
            "c_nrm": np.zeros((n, NORMALS if d == 2 else NORMALS3, d)),
            "c_nn": np.zeros(n, np.int64),
            "c_start": np.zeros(n + 1, np.int64),
            "c_index": np.zeros(0, np.int64),
            "c_par": self.par.copy(),
        }
        if d == 3:
            out["c_own0"] = np.zeros((n, 6))
            out["c_ref"] = np.full(n, -1, np.int64)
            out["c_tan"] = np.zeros((n, NORMALS3, 6))
            out["c_box"] = np.zeros((n, 3))
            out["c_mid"] = np.zeros(n, np.int64)
            out["c_mir"] = np.zeros(0, np.int64)
            out["c_f"] = np.zeros((3, 0))
        return out

    def rebuild(self, sim) -> None:
        st, sc = sim.state, sim.scene
        ex = st.extra
        if self.dim == 3:  # split rows: each pair evaluated once (contact_forces3)
            start, index, mid, mir = pair_list(st.x, sc.body, self.cmask, self.cutoff + sim.skin, split=True)
            ex["c_mid"] = mid
            ex["c_mir"] = mir
            if ex["c_f"].shape[1] < len(index):
                ex["c_f"] = np.zeros((3, int(1.25 * len(index)) + 16))
        else:
            start, index = pair_list(st.x, sc.body, self.cmask, self.cutoff + sim.skin)
        ex["c_start"] = start
        ex["c_index"] = index
        if self.dim == 3:
            # normals are picked again only where a flag changed (and at the first build):
            # elsewhere they have turned with the particle since they were picked, and a
            # new pick would cost more than the rest of the step (O(row^2) per particle)
            old = ex["c_flag"].copy()
            rigid = sim.rigid[ex["c_body"]] if sim.rigid.any() else None
            if rigid is not None and "contact_flag" not in sim.rigid_cache:
                self._rigid_normals(sim, rigid, old)
            surface_flags3(st.x, ex["c_body"], sim.nlist[0], sim.nlist[1], 4.0 * self.h * self.h,
                           float(self.full), ex["c_flag"])
            redo = (ex["c_flag"] != old) | ((ex["c_nn"] == 0) & (ex["c_flag"] > 0))
            if rigid is not None:  # their rows are not in the list: flags and normals as worked out
                ex["c_flag"][rigid] = sim.rigid_cache["contact_flag"]
                redo[rigid] = False
            own_normals3(st.x, ex["c_body"], ex["c_flag"], sim.nlist[0], sim.nlist[1], self.h, ex["c_own"])
            corner_normals3(st.x, ex["c_body"], ex["c_flag"], sim.nlist[0], sim.nlist[1], self.h, self.dx,
                            ex["c_own"], ex["c_own0"], ex["c_ref"], ex["c_nrm"], ex["c_nn"], redo)
        else:
            surface_flags(st.x, ex["c_body"], sim.nlist[0], sim.nlist[1], 4.0 * self.h * self.h,
                          float(self.full), ex["c_flag"])

    def _rigid_normals(self, sim, rigid, old):
        """The flags and normals of the particles of rigidly moved members (rigid; the
        kernel list leaves out their rows, Simulation.list_mask), from a list of their
        pairs inside, once per Simulation: they translate, so they keep both. Their own
        normal stays zero in the step's sums, so turn_normals3 leaves their normals be."""
        from .. import neighbours

        st, ex = sim.state, sim.state.extra
        mask = np.zeros_like(sim.list_mask)
        held = np.flatnonzero(sim.rigid)
        mask[held, held] = True
        start, idx = neighbours.build(st.x, ex["c_body"], mask, 2.0 * self.h)
        flag = old.copy()
        surface_flags3(st.x, ex["c_body"], start, idx, 4.0 * self.h * self.h, float(self.full), flag)
        own = np.zeros_like(ex["c_own"])
        own_normals3(st.x, ex["c_body"], flag, start, idx, self.h, own)
        redo = rigid & ((flag != old) | ((ex["c_nn"] == 0) & (flag > 0)))
        corner_normals3(st.x, ex["c_body"], flag, start, idx, self.h, self.dx, own, ex["c_own0"], ex["c_ref"],
                        ex["c_nrm"], ex["c_nn"], redo)
        sim.rigid_cache["contact_flag"] = flag[rigid]


def member_mask(case, gmask) -> np.ndarray:
    """The contact mask between the scene's bodies (a body array's members are bodies
    of their own, geometry.array_members) from the mask between declared bodies; never
    a member with itself."""
    group = np.repeat(np.arange(len(case.bodies)),
                      [math.prod(b.array.count) if b.array is not None else 1 for b in case.bodies])
    mm = gmask[group[:, None], group[None, :]]
    np.fill_diagonal(mm, False)
    return mm


def pair_list(x, body, cmask, cutoff, split=False):
    """CSR list of the particle pairs of bodies in contact closer than cutoff; with
    ``split``, its rows split into lower and upper parts (neighbours.build_split)."""
    from .. import neighbours

    return neighbours.build_split(x, body, cmask, cutoff) if split else neighbours.build(x, body, cmask, cutoff)


def _row(case, fields, Ea, Eb):
    dx = case.spacing
    row = np.zeros(NPAR)
    row[P_R] = fields.R_contact
    row[P_K] = fields.stiffness * 2.0 * Ea * Eb / (Ea + Eb) * dx ** (case.dimension - 2)
    row[P_MU] = fields.mu
    row[P_STICK] = fields.stick_fraction
    row[P_HAT] = 1.0 if fields.zone_weight == "hat" else 0.0
    row[P_DX] = dx
    row[P_DAMP] = fields.damping
    return row


def _reach(case, R):
    """The farthest a particle in a zone can be from the zone's particle."""
    dx = case.spacing
    return math.hypot(R, dx) if case.dimension == 2 else math.sqrt(R * R + 2.0 * dx * dx)


def zone_owners(case, it) -> tuple:
    """The declared bodies (indices) whose surface particles carry zones in interaction it:
    its ``zones``, with "auto" the held body's alone when one body is fixed or prescribed
    and the other free (its normals stay true), else both."""
    names = [b.name for b in case.bodies]
    a, b = names.index(it.bodies[0]), names.index(it.bodies[1])
    zones = it.zones
    if zones == "auto":
        held = [case.bodies[a].motion != "free", case.bodies[b].motion != "free"]
        zones = "first" if held == [True, False] else "second" if held == [False, True] else "both"
    return {"both": (a, b), "first": (a,), "second": (b,)}[zones]


def parameters(case):
    """(contact mask, per body-pair parameter table, list cutoff without skin), by
    declared body: a body array's contact among its members is its diagonal entry."""
    names = [b.name for b in case.bodies]
    nb = len(names)
    cmask = np.zeros((nb, nb), bool)
    par = np.zeros((nb, nb, NPAR))
    reach = 0.0
    for it in case.interactions:
        if it.mode != "contact":
            continue
        a, b = names.index(it.bodies[0]), names.index(it.bodies[1])
        row = _row(case, it, case.bodies[a].material.E, case.bodies[b].material.E)
        for p, q in ((a, b), (b, a)):
            cmask[p, q] = True
            par[p, q] = row
            par[p, q, P_ZONES] = 1.0 if p in zone_owners(case, it) else 0.0
        reach = max(reach, _reach(case, it.R_contact))
    for a, body in enumerate(case.bodies):
        arr = body.array
        if arr is None or arr.mode != "contact":
            continue
        E = body.material.E
        cmask[a, a] = True
        par[a, a] = _row(case, arr, E, E)
        par[a, a, P_ZONES] = 1.0  # members are alike: both zones, as the thesis
        reach = max(reach, _reach(case, arr.R_contact))
    return cmask, par, reach


def uses_contact(case) -> bool:
    """Whether any interaction or body array of the case is a penalty contact."""
    return (any(it.mode == "contact" for it in case.interactions)
            or any(b.array is not None and b.array.mode == "contact" for b in case.bodies))


def build(case):
    if not uses_contact(case):
        return None
    cmask, par, reach = parameters(case)
    return Contact(case, cmask, par, reach)
