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

from ..kernels import cubic_f
from .base import Term

SURFACE_FRACTION = 0.75
CORNER_FRACTION = 0.50
CORNER_MIN_ANGLE = math.radians(60.0)  # a lattice disc's steps turn 41 deg, a square corner 90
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
            if dx * dx + dy * dy < supp2:
                c += 1
        if c <= corner:
            flag[i] = 2
        elif c <= surf:
            flag[i] = 1
        else:
            flag[i] = 0


@njit(parallel=True, cache=True)
def surface_normals(x, body, flag, nstart, nidx, h, exclude_surface, own, nrm, nn):
    """Kernel-weighted normals (4.1) of surface particles: own[i] is particle i's
    normal, nrm[i, :nn[i]] the normals its zone uses (two at a corner). With
    exclude_surface, other surface particles are left out of the sum (the
    thesis's variant) unless that leaves nothing."""
    n = x.shape[0]
    supp = 2.0 * h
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
            if dx * dx + dy * dy >= supp * supp:
                continue
            ang = math.atan2(ox * own[j, 1] - oy * own[j, 0], ox * own[j, 0] + oy * own[j, 1])
            if jlo < 0 or ang < lo:
                lo = ang
                jlo = j
            if jhi < 0 or ang > hi:
                hi = ang
                jhi = j
        if jlo >= 0 and hi - lo > CORNER_MIN_ANGLE:
            nrm[i, 0, 0] = own[jlo, 0]
            nrm[i, 0, 1] = own[jlo, 1]
            nrm[i, 1, 0] = own[jhi, 0]
            nrm[i, 1, 1] = own[jhi, 1]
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
    """Add the contact accelerations to acc (gather form)."""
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
def contact_step(x, v, m, h, dt, acc, nstart, nidx, body, flag, own, nrm, nn, cstart, cidx, par):
    """One step of contact: normals of the current positions, then the forces."""
    surface_normals(x, body, flag, nstart, nidx, h, EXCLUDE_SURFACE, own, nrm, nn)
    contact_forces(x, v, m, dt, acc, body, flag, nrm, nn, cstart, cidx, par)


# ---------------------------------------------------------------- the term
_SOURCE_HASH = hashlib.sha256(Path(__file__).read_bytes()).hexdigest()[:12]
ARRAYS = ("c_body", "c_flag", "c_own", "c_nrm", "c_nn", "c_start", "c_index", "c_par")


class Contact(Term):
    """Penalty contact + friction; lists rebuilt with the kernel list."""

    def __init__(self, case, cmask, par, cutoff):
        # the source hash in the import line renames the generated module when this
        # file changes: numba's cache of the generated step does not see changes to
        # the functions it calls in other modules
        super().__init__("contact", arrays=ARRAYS,
                         imports=f"from sphbench.physics.contact import contact_step  # contact.py {_SOURCE_HASH}")
        self.cmask = cmask
        self.par = par
        self.cutoff = cutoff
        self.full = full_count(case.dimension, case.kernel.h_over_dx)
        self.h = case.h

    def step(self, ctx):
        return ("contact_step(x, v, m, h, dt, acc, nstart, nidx, c_body, c_flag, c_own, c_nrm, c_nn, "
                "c_start, c_index, c_par)")

    def scene_arrays(self, scene) -> dict:
        n = scene.n
        return {
            "c_body": scene.body.astype(np.int64).copy(),
            "c_flag": np.zeros(n, np.int64),
            "c_own": np.zeros((n, 2)),
            "c_nrm": np.zeros((n, NORMALS, 2)),
            "c_nn": np.zeros(n, np.int64),
            "c_start": np.zeros(n + 1, np.int64),
            "c_index": np.zeros(0, np.int64),
            "c_par": self.par.copy(),
        }

    def rebuild(self, sim) -> None:
        st, sc = sim.state, sim.scene
        start, index = pair_list(st.x, sc.body, self.cmask, self.cutoff + sim.skin)
        st.extra["c_start"] = start
        st.extra["c_index"] = index
        surface_flags(st.x, st.extra["c_body"], sim.nlist[0], sim.nlist[1], 4.0 * self.h * self.h,
                      float(self.full), st.extra["c_flag"])


def pair_list(x, body, cmask, cutoff):
    """CSR list of the particle pairs of bodies in contact closer than cutoff."""
    from .. import neighbours

    return neighbours.build(x, body, cmask, cutoff)


def parameters(case):
    """(contact mask, per body-pair parameter table, list cutoff without skin)."""
    names = [b.name for b in case.bodies]
    nb = len(names)
    cmask = np.zeros((nb, nb), bool)
    par = np.zeros((nb, nb, NPAR))
    reach = 0.0
    dx = case.spacing
    d = case.dimension
    for it in case.interactions:
        if it.mode != "contact":
            continue
        a, b = names.index(it.bodies[0]), names.index(it.bodies[1])
        Ea, Eb = case.bodies[a].material.E, case.bodies[b].material.E
        k = it.stiffness * 2.0 * Ea * Eb / (Ea + Eb) * dx ** (d - 2)
        row = np.zeros(NPAR)
        row[P_R] = it.R_contact
        row[P_K] = k
        row[P_MU] = it.mu
        row[P_STICK] = it.stick_fraction
        row[P_HAT] = 1.0 if it.zone_weight == "hat" else 0.0
        row[P_DX] = dx
        row[P_DAMP] = it.damping
        for p, q in ((a, b), (b, a)):
            cmask[p, q] = True
            par[p, q] = row
            zones = it.zones
            if zones == "auto":  # a held body's zones only (its normals stay true)
                held = [case.bodies[a].motion != "free", case.bodies[b].motion != "free"]
                zones = "first" if held == [True, False] else "second" if held == [False, True] else "both"
            owner = {"both": (a, b), "first": (a,), "second": (b,)}[zones]
            par[p, q, P_ZONES] = 1.0 if p in owner else 0.0
        reach = max(reach, math.hypot(it.R_contact, dx))
    return cmask, par, reach


def build(case):
    if not any(it.mode == "contact" for it in case.interactions):
        return None
    cmask, par, reach = parameters(case)
    return Contact(case, cmask, par, reach)
