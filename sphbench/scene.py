"""Build a scene from a validated case: particle arrays, bodies, conditions and
the physics stack. Pure numpy; no time stepping here."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import geometry
from .kernels import kernel_factor
from .physics import art_stress, body_force, gradient_correction, viscosity, xsph
from .physics import damping, force_condition
from .physics import contact
from .physics import damage, plasticity, schedule, total_lagrangian
from .spec import Case
from .stack import Stack

# term factories, in the order their snippets are emitted; each returns None
# when the case does not enable the term
TERM_FACTORIES = [gradient_correction.build, viscosity.build, xsph.build, art_stress.build, body_force.build]
TERM_FACTORIES += [force_condition.build, damping.build]  # prescribed forces, damping (issue 6)
TERM_FACTORIES.append(contact.build)  # penalty contact and friction between bodies (issue 3)
# issue 5: plasticity (update) and damage (update_sigma) come before artificial
# stress, so its R is formed from the damaged stress; schedules of prescribed velocities
TERM_FACTORIES.insert(TERM_FACTORIES.index(art_stress.build), plasticity.build)
TERM_FACTORIES.insert(TERM_FACTORIES.index(art_stress.build), damage.build)
TERM_FACTORIES.append(schedule.build)
# last: its update_sigma turns the finished Cauchy stress into the reference pair tensor
TERM_FACTORIES.append(total_lagrangian.build)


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


def select(case: Case, sel, pts: np.ndarray) -> np.ndarray:
    """Boolean mask of the particles of one body picked by a selection."""
    d = pts.shape[1]
    if sel.kind == "box":
        lo = np.asarray(sel.lo[:d], float)
        hi = np.asarray(sel.hi[:d], float)
        return np.all((pts >= lo - 1e-9) & (pts <= hi + 1e-9), axis=1)
    axis, upper = {"left": (0, False), "right": (0, True), "bottom": (1, False), "top": (1, True),
                   "back": (2, False), "front": (2, True)}[sel.side]
    if axis >= d:
        raise ValueError(f"selection side {sel.side!r} needs a {axis + 1}D case")
    c = pts[:, axis]
    edge = c.max() if upper else c.min()
    dist = (edge - c) if upper else (c - edge)
    return dist < (sel.count - 0.5) * case.spacing


def build_scene(case: Case, extra_terms: list | None = None) -> Scene:
    d = case.dimension
    xs, vs, ms, rho0, K, G, cs, bid = [], [], [], [], [], [], [], []
    names = [b.name for b in case.bodies]
    for k, b in enumerate(case.bodies):
        p = geometry.body_points(b.geometry, case.spacing, d)
        if len(p) == 0:
            raise ValueError(f"bodies.{b.name}.geometry: the shape holds no lattice point")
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
        bid.append(np.full(n, k, np.int64))
    x = np.concatenate(xs)
    v = np.concatenate(vs)
    body = np.concatenate(bid)
    n = len(x)
    vmask = np.zeros((n, d), bool)
    vpres = np.zeros((n, d))
    cond = np.full(n, -1, np.int64)
    cond_names: list[str] = []
    for k, b in enumerate(case.bodies):
        if b.motion != "free":
            sel = body == k
            vmask[sel] = True
            vpres[sel] = 0.0 if b.motion == "fixed" else v[sel]
            cond[sel] = len(cond_names)
            cond_names.append(b.name)
    loads = []  # force conditions: (index, particles, condition)
    for k, c in enumerate(case.conditions):
        bi = names.index(c.body)
        idx = np.flatnonzero(body == bi)
        pick = idx[select(case, c.select, x[idx])]
        if len(pick) == 0:
            raise ValueError(f"conditions.{k}.select: selects no particle of body {c.body!r}")
        if c.kind == "force":
            loads.append((k, pick, c))
        else:
            for a, val in enumerate(c.velocity):
                if val is not None:
                    vmask[pick, a] = True
                    vpres[pick, a] = val
                    v[pick, a] = val
        cond[pick] = len(cond_names)
        cond_names.append(c.name or f"{c.body}_{c.select.side or 'box'}{k}")
    nb = len(case.bodies)
    kmask = np.zeros((nb, nb), bool)
    for a in range(nb):
        for b in range(nb):
            kmask[a, b] = case.interaction_mode(names[a], names[b]) == "kernel"
    terms = [f(case) for f in TERM_FACTORIES] + list(extra_terms or [])
    m_all, cs_all = np.concatenate(ms), np.concatenate(cs)
    uniform = tuple(name for name, arr in (("m", m_all), ("cs", cs_all)) if len(arr) and np.all(arr == arr[0]))
    stack = Stack(d, case.kernel.kind, terms, uniform=uniform)
    scene = Scene(case, x, v, m_all, np.concatenate(rho0), np.concatenate(K), np.concatenate(G),
                  cs_all, body, names, vmask, vpres, cond, cond_names, kmask, stack,
                  extra=force_condition.fill(n, d, m_all, loads) if loads else {})
    for term in stack.terms:  # initial values of the terms' own arrays
        scene.extra.update(term.scene_arrays(scene))
    return scene
