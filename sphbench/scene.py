"""Build a scene from a validated case: particle arrays, bodies, conditions and
the physics stack. Pure numpy; no time stepping here."""
from __future__ import annotations

import sys
from dataclasses import dataclass, field

import numpy as np

from . import geometry
from .kernels import kernel_factor
from .mode_shapes import profile_velocity
from .physics import art_stress, body_force, gradient_correction, viscosity, xsph
from .physics import damping, force_condition
from .physics import contact
from .physics import damage, plasticity, schedule, total_lagrangian
from .physics import quadratic_total
from .spec import Case
from .stack import Stack

# The physics terms, one factory each (None when the case leaves the term off), in the
# order the stack emits their snippets at every insertion point and lays out their
# parameters and arrays. The order decides what a term sees (a later term reads what an
# earlier one wrote) and the order of the floating-point sums (changing it changes results
# at round-off), so a new term goes where its comment says why.
TERM_FACTORIES = (
    gradient_correction.build,  # pass1_store: L and drho from the corrected gradient, first
    viscosity.build,            # pass2_pair: -Pi_ab on the pair tensor's diagonal
    xsph.build,                 # pass1: the XSPH velocity xs
    plasticity.build,           # update: radial return of S, before sigma is formed
    damage.build,               # update_sigma: softens sigma / sr2, before artificial stress and the total form read them
    art_stress.build,           # update_sigma: R from the (damaged) stress; pass2_pair: f^n (R_a + R_b)
    body_force.build,           # accel: gravity
    force_condition.build,      # step, accel: prescribed forces
    damping.build,              # accel: -c v
    contact.build,              # step: penalty contact and friction forces into acc, after pass 2
    schedule.build,             # step: prescribed velocities of the time (vpres), before the integration
    total_lagrangian.build,     # last: update_sigma turns the finished Cauchy stress into the reference pair tensor
    quadratic_total.build,      # or, as last, the total form with the quadratic fit (docs/BENDING.md)
)


@dataclass
class Scene:
    case: Case
    x: np.ndarray
    v: np.ndarray
    m: np.ndarray
    rho0: np.ndarray
    K: np.ndarray
    G: np.ndarray
    cs: np.ndarray
    body: np.ndarray
    body_names: list[str]
    vmask: np.ndarray
    vpres: np.ndarray
    cond: np.ndarray
    cond_names: list[str]
    kernel_mask: np.ndarray
    stack: Stack
    extra: dict = field(default_factory=dict)
    # declared body (spec index) of each particle; body is the member: the same but
    # for body arrays, whose members are bodies of their own
    group: np.ndarray | None = None
    member_group: np.ndarray | None = None  # declared body of each member
    warnings: list = field(default_factory=list)  # the build's warning lines (split_warnings)

    @property
    def n(self) -> int:
        return len(self.x)

    @property
    def dim(self) -> int:
        return self.x.shape[1]

    @property
    def h(self) -> float:
        return self.case.h

    @property
    def wfac(self) -> float:
        return kernel_factor(self.case.kernel.kind, self.dim, self.h)


def build_scene(case: Case, extra_terms: list | None = None) -> Scene:
    d = case.dimension
    xs, vs, ms, rho0, K, G, cs, bid, gid = [], [], [], [], [], [], [], [], []
    names = [b.name for b in case.bodies]  # declared bodies (groups of members)
    member_names: list[str] = []  # a body array's members are bodies of their own
    member_group: list[int] = []
    for k, b in enumerate(case.bodies):
        members = geometry.array_members(b, case.spacing, d)
        if len(members[0][1]) == 0:
            raise ValueError(f"bodies.{b.name}.geometry: the shape holds no lattice point")
        for mname, p in members:
            _add_member(case, b, k, len(member_names), p, xs, vs, ms, rho0, K, G, cs, bid, gid)
            member_names.append(mname)
            member_group.append(k)
    x = np.concatenate(xs)
    v = np.concatenate(vs)
    body = np.concatenate(bid)
    group = np.concatenate(gid)
    check_overlap(case, x, group)
    notes = (split_warnings(case, x, v, group) + contact_warnings(case, x, body, group)
             + zoneless_warnings(case, x, body, group) + support_warnings(case))
    for line in notes:
        _warn_once(case, line)
    n = len(x)
    vmask = np.zeros((n, d), bool)
    vpres = np.zeros((n, d))
    cond = np.full(n, -1, np.int64)
    cond_names: list[str] = []
    for k, b in enumerate(case.bodies):
        if b.motion != "free":
            sel = group == k
            vmask[sel] = True
            vpres[sel] = 0.0 if b.motion == "fixed" else v[sel]
            cond[sel] = len(cond_names)
            cond_names.append(b.name)
    loads = []  # force conditions: (index, particles, condition)
    for k, c in enumerate(case.conditions):
        bi = names.index(c.body)
        idx = np.flatnonzero(group == bi)
        pick = idx[geometry.select(case.spacing, c.select, x[idx])]
        if len(pick) == 0:
            raise ValueError(f"conditions.{k}.select: selects no particle of body {c.body!r}")
        if c.kind == "force":
            loads.append((k, pick, c))
        else:
            for a, val in enumerate([0.0] * d if c.kind == "clamp" else c.velocity):
                if val is not None:
                    vmask[pick, a] = True
                    vpres[pick, a] = val
                    v[pick, a] = val
        cond[pick] = len(cond_names)
        cond_names.append(c.name or f"{c.body}_{c.select.side or 'box'}{k}")
    kmask = kernel_mask(case, np.asarray(member_group, np.int64))
    terms = [f(case) for f in TERM_FACTORIES] + list(extra_terms or [])
    m_all, cs_all = np.concatenate(ms), np.concatenate(cs)
    uniform = tuple(name for name, arr in (("m", m_all), ("cs", cs_all)) if len(arr) and np.all(arr == arr[0]))
    stack = Stack(d, case.kernel.kind, terms, uniform=uniform)
    scene = Scene(case, x, v, m_all, np.concatenate(rho0), np.concatenate(K), np.concatenate(G),
                  cs_all, body, member_names, vmask, vpres, cond, cond_names, kmask, stack,
                  extra=force_condition.fill(n, d, m_all, loads) if loads else {}, group=group,
                  member_group=np.asarray(member_group, np.int64), warnings=notes)
    for term in stack.terms:  # initial values of the terms' own arrays
        scene.extra.update(term.scene_arrays(scene))
    return scene


def check_overlap(case: Case, x: np.ndarray, group: np.ndarray) -> None:
    """Refuse two interacting bodies (kernel or contact) whose particles coincide: closer
    than a quarter spacing (less the bodies' jitter), where their lattices overlap. A
    ValueError names the first body and the place."""
    from scipy.spatial import cKDTree

    names = [b.name for b in case.bodies]
    trees = {}
    for a in range(len(names)):
        for b in range(a + 1, len(names)):
            if case.interaction_mode(names[a], names[b]) == "none":
                continue
            jit = case.bodies[a].geometry.jitter + case.bodies[b].geometry.jitter
            tol = case.spacing * max(0.25 - jit, 1e-6)
            for k in (a, b):
                if k not in trees:
                    trees[k] = cKDTree(x[group == k])
            dist, _ = trees[b].query(x[group == a], distance_upper_bound=tol)
            close = np.flatnonzero(dist < tol)
            if len(close):
                i = int(close[0])
                at = ", ".join(f"{c:.4g}" for c in x[group == a][i])
                raise ValueError(f"bodies.{names[a]}: {len(close)} of its particles coincide with particles of body "
                                 f"{names[b]!r} (the first at ({at}), {dist[i]:.3g} apart, under {tol:.3g}); the "
                                 f"bodies overlap: move one, or give the pair mode = 'none' to let them pass "
                                 f"through each other")


# Two bodies touch when particles of both are closer than TOUCH spacings: neighbouring
# lattice rows are 1 spacing apart, a row left empty between the bodies makes 2.
TOUCH = 1.5
# the fields of a body that carry its initial velocity (split_warnings)
VELOCITY_FIELDS = ("velocity", "velocity_profile", "spin")
_WARNED: set = set()


def split_warnings(case: Case, x: np.ndarray, v: np.ndarray, group: np.ndarray) -> list[str]:
    """Warning lines for pairs of bodies that touch at t = 0 with no interaction declared
    between them, where the default does what a body split by hand did not ask for:

    * ``default_interaction = "none"``: the two bodies pass through each other;
    * the default kernel interaction, between two free bodies that differ only in their
      initial velocity: they are joined into one body (exactly as if they were one,
      to round-off) that starts with a velocity jump across their interface (what such a
      stepped start costs against a velocity_profile: benchmarks/split_strips.py).

    A pair declared in ``interactions`` (any mode, "none" included) is never warned about."""
    from scipy.spatial import cKDTree

    names = [b.name for b in case.bodies]
    declared = {frozenset(it.bodies) for it in case.interactions}
    reach = TOUCH * case.spacing
    trees: dict = {}
    out = []
    for a in range(len(names)):
        for b in range(a + 1, len(names)):
            ba, bb = case.bodies[a], case.bodies[b]
            if frozenset((ba.name, bb.name)) in declared:
                continue
            split = False
            if case.default_interaction == "kernel":
                if ba.motion != "free" or bb.motion != "free":
                    continue
                keep = set(VELOCITY_FIELDS) | {"name", "geometry"}
                same = ba.model_dump(exclude=keep) == bb.model_dump(exclude=keep)
                split = same and any(getattr(ba, f) != getattr(bb, f) for f in VELOCITY_FIELDS)
                if not split:
                    continue
            ia, ib = np.flatnonzero(group == a), np.flatnonzero(group == b)
            if b not in trees:
                trees[b] = cKDTree(x[ib])
            dist, j = trees[b].query(x[ia], distance_upper_bound=reach)
            close = np.flatnonzero(dist < reach)
            if not len(close):
                continue
            pair = f"bodies {ba.name!r} and {bb.name!r} touch ({len(close)} particles of {ba.name!r} within " \
                   f"{TOUCH:g} spacings of {bb.name!r})"
            if split:
                jump = float(np.linalg.norm(v[ia[close]] - v[ib[j[close]]], axis=1).max())
                out.append(f"{pair} and differ only in their initial velocity: with no interaction declared "
                           f"the kernel joins them into one body that starts with a velocity jump of {jump:.3g} "
                           f"across their interface; for a velocity field over one body give it a "
                           f"velocity_profile, or declare the pair (mode = 'kernel') to keep the split")
            else:
                out.append(f"{pair} but do not interact (default_interaction = 'none' and no interaction "
                           f"declared): they pass through each other; declare the pair (mode = 'kernel' joins "
                           f"them, 'contact', or 'none' to keep them apart without this line), or make them one "
                           f"body with a velocity_profile")
    return out


def contact_warnings(case: Case, x: np.ndarray, body: np.ndarray, group: np.ndarray) -> list[str]:
    """Warning lines for bodies in penalty contact whose particles start closer than their
    R_contact: the penalty then pushes them apart from the first step, as if they had
    been pressed together. R_contact is a length, so a case run at a finer spacing with
    the catalogue's R_contact (one spacing at its own) starts with every gap of a body
    array or every touching pair inside the zones (A.15 at spacing 0.5: neighbouring
    columns 0.52 apart under R_contact 1.0 went unstable at step 81). Pairs exactly
    R_contact apart (the catalogue's "just touching" starts) are not warned about."""
    from scipy.spatial import cKDTree

    names = [b.name for b in case.bodies]
    tol = 1e-6 * case.spacing
    out = []

    def advice(R, dmin):
        return (f"the penalty pushes them apart from the first step. R_contact is a length ({R / case.spacing:.3g} "
                f"spacings of {case.spacing:g} here); to start them just touching make it at most {dmin:.4g}")

    trees: dict = {}
    for it in case.interactions:
        if it.mode != "contact":
            continue
        a, b = names.index(it.bodies[0]), names.index(it.bodies[1])
        if b not in trees:
            trees[b] = cKDTree(x[group == b])
        dist, _ = trees[b].query(x[group == a], distance_upper_bound=it.R_contact - tol)
        close = np.isfinite(dist) & (dist < it.R_contact - tol)
        if close.any():
            dmin = float(dist[close].min())
            out.append(f"contact {names[a]!r}-{names[b]!r}: {int(close.sum())} particles of {names[a]!r} start within "
                       f"R_contact = {it.R_contact:g} of {names[b]!r} (the closest {dmin:.4g} apart): " + advice(it.R_contact, dmin))
    for k, bd in enumerate(case.bodies):
        arr = bd.array
        if arr is None or arr.mode != "contact":
            continue
        idx = np.flatnonzero(group == k)
        pairs = cKDTree(x[idx]).query_pairs(arr.R_contact - tol, output_type="ndarray")
        if len(pairs):
            pairs = pairs[body[idx[pairs[:, 0]]] != body[idx[pairs[:, 1]]]]
        if len(pairs):
            dmin = float(np.linalg.norm(x[idx[pairs[:, 0]]] - x[idx[pairs[:, 1]]], axis=1).min())
            out.append(f"bodies.{bd.name}.array: {len(pairs)} pairs of particles of neighbouring members start within "
                       f"R_contact = {arr.R_contact:g} of each other (the closest {dmin:.4g} apart: the gap and "
                       f"one spacing): " + advice(arr.R_contact, dmin))
    return out


def zoneless_warnings(case: Case, x: np.ndarray, body: np.ndarray, group: np.ndarray) -> list[str]:
    """Warning lines for bodies whose interaction zones a contact uses (its `zones`, "auto"
    as physics/contact.py resolves it) with surface particles that can carry no zone: flagged surface (the 75% rule, physics/contact.py) but with no open side
    to their normal sum (4.1), and no neighbour within 1.5 spacings that has one. On a body one
    particle across (a strip of width 1, a column of 1 x 1) the sum cancels along the whole
    body, so other bodies meet it only at its ends; the middle row of a body three particles
    thick also has no normal, but its face rows beside it carry the zones."""
    from .neighbours import build
    from .physics import contact as C

    names = [b.name for b in case.bodies]
    inter = set()  # the bodies whose zones a contact uses (physics/contact.py, parameters)
    for it in case.interactions:
        if it.mode == "contact":
            inter |= set(C.zone_owners(case, it))
    inter |= {k for k, b in enumerate(case.bodies) if b.array is not None and b.array.mode == "contact"}
    if not inter:
        return []
    d, h = case.dimension, case.h
    sel = np.flatnonzero(np.isin(group, sorted(inter)))
    xs, bs = np.ascontiguousarray(x[sel]), body[sel].astype(np.int64)
    nb = int(body.max()) + 1
    start, idx = build(xs, bs, np.eye(nb, dtype=bool), 2.0 * h)
    n = len(sel)
    flag = np.zeros(n, np.int64)
    own = np.zeros((n, d))
    if d == 2:
        C.surface_flags(xs, bs, start, idx, 4.0 * h * h, float(C.full_count(2, case.kernel.h_over_dx)), flag)
        C.surface_normals(xs, bs, flag, start, idx, h, C.EXCLUDE_SURFACE, own, np.zeros((n, C.NORMALS, 2)),
                          np.zeros(n, np.int64), case.spacing)
    else:
        C.surface_flags3(xs, bs, start, idx, 4.0 * h * h, float(C.full_count(3, case.kernel.h_over_dx)), flag)
        C.own_normals3(xs, bs, flag, start, idx, h, own)
    has = np.any(own != 0.0, axis=1)
    near = (1.5 * case.spacing) ** 2
    out = []
    for k in sorted(inter):
        bad = 0
        for i in np.flatnonzero((group[sel] == k) & (flag > 0) & ~has):
            js = idx[start[i]:start[i + 1]]
            js = js[(bs[js] == bs[i]) & (np.sum((xs[js] - xs[i]) ** 2, axis=1) < near)]
            bad += not has[js].any()
        if bad:
            out.append(f"bodies.{names[k]}: {bad} of its surface particles carry no interaction zone (a body one "
                       f"particle across: its normal sum (4.1) cancels), so other bodies meet it in contact only "
                       f"at its ends; make it at least two particles across")
    return out


# the largest h / dx at which the contact's surface rules (physics/contact.py: the 75% / 50%
# counts, the normals of faces, edges and corners) were measured to give each lattice particle
# of a box the normals of the faces it lies on, and none inside (boxes 8 x 8, 2-4 x 10 in 2D;
# 6^3, 2 x 2 x 8, 3 x 3 x 8 in 3D; docs/CONTACT3D.md, "Surfaces")
CONTACT_MAX_H_OVER_DX = {2: 1.7, 3: 1.5}


def support_warnings(case: Case) -> list[str]:
    """A warning line for a case with contact whose kernel reaches further than the surface
    rules were measured for (CONTACT_MAX_H_OVER_DX): with a wider support the layer under a
    face near an edge counts below 75% and its normal sum is open, so it carries a zone one
    spacing inside its body, and a 2 x 2 column's edges lose a normal (3D, h = 2 dx: 32 of
    the 64 inner particles of a 6^3 cube, 12 of 32 of the column)."""
    from .physics.contact import uses_contact

    top = CONTACT_MAX_H_OVER_DX[case.dimension]
    if not uses_contact(case) or case.kernel.h_over_dx <= top:
        return []
    return [f"kernel.h_over_dx: {case.kernel.h_over_dx:g} is above {top:g}, the largest at which the contact's "
            f"surface rules were measured to give the faces, edges and corners of a {case.dimension}D box their "
            f"normals and its inner particles none: with a wider support particles one spacing inside carry zones "
            f"(docs/CONTACT3D.md, \"Surfaces\")"]


def _warn_once(case: Case, line: str) -> None:
    """Print a build warning on stderr once per process (a case is built more than once
    on its way to a run: validation, the size check, the run itself)."""
    label = case.name + (f"/{case.variant}" if case.variant else "")
    if (label, line) not in _WARNED:
        _WARNED.add((label, line))
        print(f"warning: {label}: {line}", file=sys.stderr)


def rigid_members(sc: "Scene") -> np.ndarray:
    """(members,) True for a member that its conditions move rigidly and that meets no
    other member through the kernel: every particle's velocity held in every component,
    all to one prescribed velocity under one condition (the tbc indenter). Its
    particles' relative velocities are exactly zero, so its pairs inside add exactly
    zero to every rate and to every force (its stress stays zero) and the held
    velocity overrides its own accelerations: Simulation leaves them out of the kernel
    list (Simulation.list_mask)."""
    nb = len(sc.body_names)
    if sc.n == 0:
        return np.zeros(nb, bool)
    order = np.argsort(sc.body, kind="stable")
    body = sc.body[order]
    first = np.flatnonzero(np.r_[True, body[1:] != body[:-1]])
    members = body[first]
    held = np.logical_and.reduce(sc.vmask[order], axis=1)
    vals = np.column_stack([sc.cond[order].astype(float), sc.vpres[order]])
    same = np.all(np.maximum.reduceat(vals, first) == np.minimum.reduceat(vals, first), axis=1)
    out = np.zeros(nb, bool)
    out[members] = np.logical_and.reduceat(held, first) & same & (sc.cond[order][first] >= 0)
    alone = ~(sc.kernel_mask & ~np.eye(nb, dtype=bool)).any(axis=1)
    return out & alone


def kernel_mask(case: Case, member_group: np.ndarray) -> np.ndarray:
    """(members x members) True where two members interact through the kernel: a
    member with itself, members of different declared bodies as case.interaction_mode
    says, never two members of one body array."""
    names = [b.name for b in case.bodies]
    nb = len(names)
    gmask = np.zeros((nb, nb), bool)
    for a in range(nb):
        for b in range(nb):
            gmask[a, b] = a != b and case.interaction_mode(names[a], names[b]) == "kernel"
    kmask = gmask[member_group[:, None], member_group[None, :]]
    np.fill_diagonal(kmask, True)
    return kmask


def _add_member(case, b, k, member, p, xs, vs, ms, rho0, K, G, cs, bid, gid):
    """Append the particle arrays of one member (of declared body b, index k)."""
    d = case.dimension
    n = len(p)
    v = np.zeros((n, d))
    if b.velocity is not None:
        v[:] = np.asarray(b.velocity, float)
    if b.spin:
        if d != 2:
            raise ValueError(f"bodies.{b.name}.spin: only 2D spins are supported")
        c = p.mean(axis=0)
        v[:, 0] += -b.spin * (p[:, 1] - c[1])
        v[:, 1] += b.spin * (p[:, 0] - c[0])
    if b.velocity_profile is not None:
        v += profile_velocity(b.velocity_profile, p)
    mat = b.material
    mass = b.particle_mass if b.particle_mass is not None else mat.rho * case.spacing**d
    xs.append(p)
    vs.append(v)
    ms.append(np.full(n, mass))
    # rest density consistent with the particle mass on the lattice
    rho0.append(np.full(n, mass / case.spacing**d))
    K.append(np.full(n, mat.bulk))
    G.append(np.full(n, mat.shear))
    cs.append(np.full(n, mat.sound_speed))
    bid.append(np.full(n, member, np.int64))
    gid.append(np.full(n, k, np.int64))
