"""Case specifications: strict pydantic models of a TOML case file.

Every model forbids unknown keys and is frozen, and its numbers are strict and finite
(:class:`Strict`: no string or bool becomes a number, no inf or nan). A ``Vector`` has
``dimension`` components (checked in the validation context). Cross-field checks
(bodies named by conditions and interactions exist, one interaction per pair, a fixed
``dt`` below the stable limit and the frame interval) live on :class:`Case`. Lengths are in the
case's own units; particles sit on a lattice of ``spacing``.
"""
from __future__ import annotations

import math
from typing import Annotated, Literal, Optional, Union

import numpy as np

from pydantic_core import core_schema
from pydantic import (AfterValidator, BaseModel, ConfigDict, Discriminator, Field, Tag, ValidationInfo,
                      field_serializer, field_validator, model_validator)

# Courant number (on h) above which a fixed dt is refused:
# dt <= CFL_LIMIT * h / max(c + |v0|). Measured on the A.1 plate (spacing 2,
# fixed dt, 400 time units): stable up to 1.4, blows up at 1.6 within 50 steps
# and at 2.0 within 12. 1.0 keeps a margin of 1.4 for impacts and spins; the
# thesis itself ran at 0.77 (dt = 1, c = 1.16, h = 1.5).
CFL_LIMIT = 1.0


INT64 = 2**63 - 1


def _strict_numbers(schema):
    """Make every number and bool of a core schema strict (no string or bool becomes a
    number, no number or string a bool; an int is still a valid float) and bound every
    int to int64. Applied by :class:`Strict` to each model, so it covers every field."""
    if isinstance(schema, dict):
        if schema.get("type") in ("float", "int", "bool"):
            schema["strict"] = True
        if schema.get("type") == "literal" and not all(isinstance(e, str) for e in schema["expected"]):
            # a number literal (dimension): lax mode takes 2.0 and True for 2 and 1
            literal = dict(schema)
            schema.clear()
            schema.update(core_schema.no_info_before_validator_function(_literal_type(literal["expected"]), literal))
            return schema
        if schema.get("type") == "int":
            schema["le"] = min(schema.get("le", INT64), INT64)
            schema["ge"] = max(schema.get("ge", -INT64 - 1), -INT64 - 1)
        if schema.get("type") in ("int", "bool") and not schema.get("_numpy"):
            # numpy integers and bools (computed values in code) are ints and bools
            inner = dict(schema, _numpy=True)
            schema.clear()
            schema.update(core_schema.no_info_before_validator_function(_from_numpy, inner))
            return schema
        for v in schema.values():
            _strict_numbers(v)
    elif isinstance(schema, list):
        for v in schema:
            _strict_numbers(v)
    return schema


def _from_numpy(v):
    return v.item() if isinstance(v, (np.integer, np.bool_)) else v


def _literal_type(expected):
    """A check that a literal's value has the type of one of its choices (2.0 is not 2)."""
    types = {type(e) for e in expected}

    def check(v):
        if type(v) not in types:
            raise ValueError(f"should be {' or '.join(map(repr, expected))} (got {v!r})")
        return v

    return check


class Strict(BaseModel):
    """Base of every spec model: unknown keys refused, frozen, strict numbers, and no
    non-finite float anywhere (inf and nan are refused with the field's name)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @classmethod
    def __get_pydantic_core_schema__(cls, source, handler):
        return _strict_numbers(handler(source))


def _dimension_components(v, info: ValidationInfo):
    """A vector has as many components as the case has dimensions (the dimension comes
    in the validation context: catalogue.validate passes it)."""
    d = (info.context or {}).get("dimension")
    if d is not None and len(v) != d:
        raise ValueError(f"needs {d} components for a {d}D case (got {len(v)})")
    return v


Vector = Annotated[list[float], AfterValidator(_dimension_components)]


# ---------------------------------------------------------------- shapes
class Rectangle(Strict):
    kind: Literal["rectangle"]
    origin: Vector
    size: Vector

    @field_validator("size")
    @classmethod
    def _positive(cls, v):
        if any(s <= 0 for s in v):
            raise ValueError(f"every size must be > 0 (got {v})")
        return v


class Disc(Strict):
    kind: Literal["disc"]
    centre: Vector
    radius: float = Field(gt=0)
    closed: bool = Field(True, description="include lattice points exactly on the rim")


class Ring(Strict):
    kind: Literal["ring"]
    centre: Vector
    outer: float = Field(gt=0)
    inner: float = Field(ge=0)

    @model_validator(mode="after")
    def _order(self):
        if self.inner >= self.outer:
            raise ValueError(f"inner radius {self.inner} must be below outer {self.outer}")
        return self


class Polygon(Strict):
    kind: Literal["polygon"]
    vertices: list[Vector] = Field(min_length=3)


class Profile(Strict):
    """Bar of length x width whose two long edges are cut in by a cubic-spline
    bump of depth ``depth`` and smoothing length ``waist_h`` (a waist)."""

    kind: Literal["profile"]
    x0: float = 0.0
    y0: float = 0.0
    length: float = Field(gt=0)
    width: float = Field(gt=0)
    depth: float = Field(ge=0)
    waist_h: float = Field(gt=0)


class Box(Rectangle):
    """A 3D rectangle: the cell centres of [origin, origin + size] (a rectangle with
    three components is the same set of points); its fields and checks are Rectangle's."""

    kind: Literal["box"]


class Sphere(Disc):
    """A 3D disc: lattice points within ``radius`` of ``centre``; its fields and checks
    are Disc's."""

    kind: Literal["sphere"]
    closed: bool = Field(True, description="include lattice points exactly on the surface")


class Shell(Strict):
    """The surface of a disc (2D) or sphere (3D) of ``radius`` about ``centre``, sampled where
    the lattice's lines cross it, about one spacing apart (geometry.shell_points): a rigid
    indenter whose particles follow its curvature below one spacing of depth. A surface,
    not a region: it is never a cut-out."""

    kind: Literal["shell"]
    centre: Vector
    radius: float = Field(gt=0)


Shape = Annotated[Union[Rectangle, Disc, Ring, Polygon, Profile, Box, Sphere, Shell], Field(discriminator="kind")]


class Bow(Strict):
    """A shaped initial perturbation (geometry.bow_displacement): the particles move
    along ``axis`` by amplitude * f(xi), xi = (p[along] - start) / length, with f a
    first buckling-mode shape, 0 for xi < 0:
    clamped_free f = 1 - cos(pi xi / 2) (1 at xi = 1, continued beyond);
    clamped_clamped f = (1 - cos(2 pi xi)) / 2 on 0 <= xi <= 1, 0 beyond."""

    shape: Literal["clamped_free", "clamped_clamped"]
    amplitude: float
    start: float
    length: float = Field(gt=0)
    axis: int = Field(0, ge=0, le=2)
    along: int = Field(1, ge=0, le=2)


class VelocityProfile(Strict):
    """An initial velocity field over a body (geometry.profile_velocity): the component
    ``axis`` of the velocity is amplitude * f(xi) / f(1), xi = (p[along] - start) / length,
    f = 0 for xi < 0. Shapes: cantilever_mode, the Euler-Bernoulli mode ``mode`` of a
    beam clamped at xi = 0 and free at xi = 1 (k L = 1.8751, 4.6941, 7.8548),
    f = cosh kx - cos kx - s (sinh kx - sin kx), s = (cosh kL + cos kL) / (sinh kL + sin kL);
    so the velocity at the free end is ``amplitude``. Added to the body's ``velocity``."""

    shape: Literal["cantilever_mode"]
    amplitude: float
    start: float = 0.0
    length: float = Field(gt=0)
    mode: int = Field(1, ge=1, le=3)
    axis: int = Field(1, ge=0, le=2)
    along: int = Field(0, ge=0, le=2)


class Geometry(Strict):
    shape: Shape
    subtract: list[Shape] = []
    lattice_offset: Optional[Vector] = Field(None, description="the lattice's offset from the origin, in length "
                                             "units (default half a spacing on each axis: cell centres)")
    jitter: float = Field(0.0, ge=0.0, lt=0.5, description="random displacement, in spacings")
    jitter_seed: int = 0
    bow: Optional[Bow] = Field(None, description="shaped initial perturbation, in length units")

    @field_validator("subtract")
    @classmethod
    def _no_shell_cut(cls, v):
        if any(c.kind == "shell" for c in v):
            raise ValueError("a shell is a surface, not a region: it cannot be a cut-out")
        return v


# ---------------------------------------------------------------- bodies
class Material(Strict):
    E: float = 1.0
    nu: float = 0.3
    rho: float = 1.0

    @field_validator("E", "rho")
    @classmethod
    def _pos(cls, v, info):
        if not v > 0:
            raise ValueError(f"{info.field_name} must be > 0 (got {v})")
        return v

    @field_validator("nu")
    @classmethod
    def _nu(cls, v):
        if not (0.0 <= v < 0.5):
            raise ValueError(f"Poisson's ratio must satisfy 0 <= nu < 0.5 (got {v})")
        return v

    @property
    def bulk(self) -> float:
        return self.E / (3.0 * (1.0 - 2.0 * self.nu))

    @property
    def shear(self) -> float:
        return self.E / (2.0 * (1.0 + self.nu))

    @property
    def sound_speed(self) -> float:
        nu = self.nu
        return math.sqrt(self.E * (1 - nu) / (self.rho * (1 + nu) * (1 - 2 * nu)))


class Body(Strict):
    name: str

    @field_validator("name")
    @classmethod
    def _name(cls, v):
        # overrides address a body by name in a dotted key (bodies.NAME.velocity)
        if not v.strip() or "." in v:
            raise ValueError(f"a body name must be non-empty and hold no '.' (got {v!r})")
        return v

    geometry: Geometry
    material: Material = Material()
    motion: Literal["free", "fixed", "prescribed"] = "free"
    velocity: Optional[Vector] = None
    velocity_profile: Optional[VelocityProfile] = Field(
        None, description="initial velocity field over the body (a mode shape), added to velocity")
    spin: float = Field(0.0, description="initial angular velocity about the centroid (2D)")
    particle_mass: Optional[float] = Field(None, gt=0, description="default rho * spacing^dim")
    array: Optional["BodyArray"] = Field(None, description="repeat the body on a grid: members that meet "
                                         "each other only as array.mode says (scene.expand_arrays)")


class BodyArray(Strict):
    """A body repeated on a grid (the columns of a coating): ``count[a]`` members along
    axis a, each a copy of the body's geometry moved by ``index * (extent + gap)``,
    extent the size of the shape's bounding box, so neighbouring members' surfaces are
    ``gap`` apart (a fraction of a spacing is allowed: members are separate lattices).
    Members never interact through the kernel; with ``mode = "contact"`` every pair of
    members meets through penalty contact with the parameters below (an interaction's
    contact fields), with ``"none"`` they pass through each other. An interaction or
    condition that names the body applies to every member."""

    count: list[int]
    gap: Vector
    mode: Literal["contact", "none"] = "contact"
    R_contact: float = Field(1.0, gt=0)
    stiffness: float = Field(0.3, gt=0)
    mu: float = Field(0.0, ge=0)
    stick_fraction: float = Field(0.5, gt=0)
    zone_weight: Literal["hat", "uniform"] = "hat"
    damping: float = Field(0.0, ge=0)

    @field_validator("count")
    @classmethod
    def _count(cls, v):
        if not v or any(c < 1 for c in v):
            raise ValueError(f"every count must be >= 1 (got {v})")
        return v

    @field_validator("gap")
    @classmethod
    def _gap(cls, v):
        if any(g < 0 for g in v):
            raise ValueError(f"every gap must be >= 0 (got {v})")
        return v

    def interaction(self, name: str) -> "Interaction":
        """The interaction between two members of the array named ``name``."""
        fields = self.model_dump(exclude={"count", "gap"})
        return Interaction(bodies=(name, name), **fields)


class Interaction(Strict):
    """How two bodies meet: ``kernel`` (bonded: SPH kernel interactions across, as
    inside one body), ``contact`` (penalty contact and friction only, see
    physics/contact.py) or ``none`` (independent: they pass through each other).
    The contact parameters are read only when mode = "contact" (so a variant may
    switch the mode and keep them)."""

    bodies: tuple[str, str]
    mode: Literal["kernel", "contact", "none"]
    R_contact: float = Field(1.0, gt=0, description="contact distance: normal half-depth of the interaction zone (case length units)")
    stiffness: float = Field(0.3, gt=0, description="penalty stiffness in units of E* dx^(d-2), E* = 2 E1 E2 / (E1 + E2); 0.3 by default (physics/contact.py says why)")
    mu: float = Field(0.0, ge=0, description="Coulomb friction coefficient")
    stick_fraction: float = Field(0.5, gt=0, description="friction regularisation: a pair's friction never exceeds the "
                                  "force removing this fraction of its tangential slip in one step (1e30: pure Coulomb)")
    zone_weight: Literal["hat", "uniform"] = Field("hat", description="tangential weight of the penalty force in the zone")
    damping: float = Field(0.0, ge=0, description="normal contact damping, fraction of critical per pair (0: elastic)")
    zones: Literal["auto", "both", "first", "second"] = Field(
        "auto", description="whose surface particles carry interaction zones: both bodies' (the thesis), only the "
                            "first or second body's, or auto: the held body's when one is fixed or prescribed, else both")

    @field_validator("stick_fraction")
    @classmethod
    def _finite(cls, v):
        if not math.isfinite(v):
            raise ValueError("must be finite: write a large value (1e30) for pure Coulomb friction")
        return v


Body.model_rebuild()  # Body.array names BodyArray, defined after it


class Selection(Strict):
    """Which particles of a body a condition acts on: the ``count`` rows nearest one
    side, the particles inside a box [lo, hi], or (``all``, the default of a condition
    that names no selection) every particle of the body."""

    kind: Literal["rows", "box", "all"] = "rows"
    side: Optional[Literal["top", "bottom", "left", "right", "front", "back"]] = None
    count: int = Field(1, ge=1)
    lo: Optional[Vector] = None
    hi: Optional[Vector] = None

    @model_validator(mode="after")
    def _complete(self):
        if self.kind == "rows" and self.side is None:
            raise ValueError("a 'rows' selection needs a side")
        if self.kind == "box" and (self.lo is None or self.hi is None):
            raise ValueError("a 'box' selection needs lo and hi")
        return self


class VelocityCondition(Strict):
    """Prescribe velocity components on selected particles (None leaves one free;
    TOML has no null, so a case file writes "free" for it: velocity = [0.0, "free"])."""

    kind: Literal["velocity"] = "velocity"
    name: Optional[str] = None
    body: str
    select: Selection = Selection(kind="all")
    velocity: list[Optional[float]]

    @field_validator("velocity", mode="before")
    @classmethod
    def _free_in(cls, v):
        if isinstance(v, (list, tuple)):
            return [None if isinstance(e, str) and e.strip().lower() == "free" else e for e in v]
        return v

    @field_serializer("velocity")
    def _free_out(self, v):
        return ["free" if e is None else e for e in v]  # round-trips through TOML

    # time-dependent prescribed velocity (physics/schedule.py)
    schedule: Optional[list[tuple[float, float]]] = Field(
        None, description="[[t, factor], ...]: velocity times a piecewise-linear factor of time "
                          "(repeat a time for a jump; held before the first and after the last point)")

    @field_validator("schedule")
    @classmethod
    def _schedule(cls, v):
        if v is None:
            return v
        if len(v) == 0:
            raise ValueError("a schedule needs at least one [time, factor] point")
        ts = [p[0] for p in v]
        if ts[0] < 0 or any(b < a for a, b in zip(ts, ts[1:])):
            raise ValueError(f"schedule times must be >= 0 and non-decreasing (got {ts})")
        return v


class ForceCondition(Strict):
    """Add a prescribed total force to the selected particles, in equal shares,
    growing linearly from zero: F(t) = force * min(t / ramp_time, 1) (held at
    ``force`` after ``ramp_time``; constant from t = 0 when ramp_time is None).
    Acts on top of the internal forces; components of a particle that a velocity
    condition prescribes stay prescribed. The recorded ``force_<name>_<axis>``
    is the internal force on the selected particles (sum of m a before the
    prescribed force is added); a particle selected by several conditions is
    recorded under the last."""

    kind: Literal["force"]
    name: Optional[str] = None
    body: str
    select: Selection = Selection(kind="all")
    force: Vector
    ramp_time: Optional[float] = Field(None, gt=0, description="time over which the force grows from 0")
    schedule: Optional[list[tuple[float, float]]] = Field(
        None, description="[[t, factor], ...]: force times a piecewise-linear factor of time, in place of "
                          "ramp_time (so a load can be ramped, held and released; repeat a time for a jump)")

    @field_validator("schedule")
    @classmethod
    def _schedule(cls, v):
        return VelocityCondition._schedule(v)

    @model_validator(mode="after")
    def _one_law(self):
        if self.schedule is not None and self.ramp_time is not None:
            raise ValueError("give ramp_time or schedule, not both (a ramp is the schedule [[0, 0], [ramp_time, 1]])")
        return self


class ClampCondition(Strict):
    """Clamp the selected particles: every velocity component held at zero, so they
    keep their places (the clamped end of a cantilever: the rows of the body beyond
    its clamp face, which keep the kernel sums of the clamped section complete)."""

    kind: Literal["clamp"]
    name: Optional[str] = None
    body: str
    select: Selection


def _condition_kind(v):
    return (v.get("kind", "velocity") if isinstance(v, dict) else getattr(v, "kind", "velocity"))


# tagged union on `kind`; a condition without `kind` is a velocity condition
Condition = Annotated[
    Union[Annotated[VelocityCondition, Tag("velocity")], Annotated[ForceCondition, Tag("force")],
          Annotated[ClampCondition, Tag("clamp")]],
    Discriminator(_condition_kind),
]


# ---------------------------------------------------------------- physics
class Viscosity(Strict):
    alpha: float = Field(1.0, ge=0)
    beta: float = Field(0.0, ge=0)
    # None (not written into the resolved spec): no switch
    switch: Optional[Literal["balsara"]] = Field(
        None, description="balsara: Pi_ab scaled by the pair mean of |div v| / (|div v| + |curl v| "
        "+ 1e-4 c / h), so compression keeps it and rotation and bending shed it (docs/PHYSICS.md 2.4)")

    @field_validator("switch", mode="before")
    @classmethod
    def _no_switch(cls, v):
        return None if v == "none" else v  # "none" is the unset default


class XSPH(Strict):
    eps: float = Field(0.5, ge=0, le=1)


class ArtificialStress(Strict):
    n: float = Field(6.0, gt=0)
    eps: float = Field(0.3, ge=0)
    # None ("all", not written into the resolved spec, so the spec hashes of Gray runs stay
    # as they were): f_ab^n on every pair (Gray et al. 2001)
    pairs: Optional[Literal["relative", "closer"]] = Field(
        None, description="relative (the default): f_ab^n - f0_ab^n, f0 of the pair's initial distance, no "
        "energy made in a body under tension; closer: max(f_ab^n - 1, 0), pairs closer than the spacing; all: "
        "f_ab^n on every pair (Gray et al. 2001, what the thesis ran; the default of a stored run's spec, "
        "which lacks the key) (docs/PHYSICS.md 2.6)")

    @model_validator(mode="before")
    @classmethod
    def _default_pairs(cls, data, info: ValidationInfo):
        # a missing key is "relative" in a spec one writes, Gray's form in a stored spec (a
        # run.nc's, a run folder's spec.toml: context {"stored": True}), which lacks the key
        # when it was run with Gray's form
        if isinstance(data, dict) and "pairs" not in data:
            data = {**data, "pairs": None if (info.context or {}).get("stored") else "relative"}
        return data

    @field_validator("pairs", mode="before")
    @classmethod
    def _all_pairs(cls, v):
        return None if v == "all" else v  # "all": Gray's form, stored as None


class Plasticity(Strict):
    """von Mises elastic-perfectly plastic, radial return (physics/plasticity.py)."""

    yield_stress: float = Field(gt=0, description="sigma_Y")
    include_szz: bool = Field(True, description="2D plane strain: J2 includes S_zz")
    bodies: Optional[list[str]] = Field(None, description="bodies that yield (default: all)")


class LinearSofteningDamage(Strict):
    """Linear softening on the history of the largest principal strain (physics/damage.py)."""

    kind: Literal["linear_softening"]
    kappa0: float = Field(gt=0, description="strain at which damage starts")
    kappa_c: float = Field(gt=0, description="strain of full damage")
    max_rate: Optional[float] = Field(None, gt=0, description="largest dD/dt, per time unit; D then follows the present strain (default: no limit)")
    bodies: Optional[list[str]] = Field(None, description="bodies that damage (default: all)")

    @model_validator(mode="after")
    def _order(self):
        if not self.kappa_c > self.kappa0:
            raise ValueError(f"kappa_c ({self.kappa_c}) must be above kappa0 ({self.kappa0})")
        return self


class GradyKippDamage(Strict):
    """Grady-Kipp flaw-activation damage after Benz & Asphaug 1995 (physics/damage.py)."""

    kind: Literal["grady_kipp"]
    m: float = Field(gt=0, description="Weibull exponent")
    k: float = Field(gt=0, description="Weibull coefficient: flaws per unit volume, in length_unit^-3")
    length_unit: float = Field(1.0, gt=0, description="one case length unit (a spacing) in the length unit of k")
    thickness: float = Field(1.0, gt=0, description="2D: out-of-plane thickness of the flaw volume, case length units")
    flaws_per_particle: Optional[float] = Field(None, gt=0, description="flaws drawn per particle (default ln N)")
    growth_speed: float = Field(0.4, gt=0, description="crack-growth speed over the longitudinal sound speed")
    growth_radius: Optional[float] = Field(None, gt=0, description="R_s of dD^(1/3)/dt = c_g / R_s (default h)")
    seed: int = Field(0, description="seed of the flaw distribution")
    max_rate: Optional[float] = Field(None, gt=0, description="largest dD/dt, per time unit (default: no limit beyond the crack growth)")
    bodies: Optional[list[str]] = Field(None, description="bodies that damage (default: all)")


Damage = Annotated[Union[LinearSofteningDamage, GradyKippDamage], Field(discriminator="kind")]


class Damping(Strict):
    """Velocity damping dv/dt -= rate * v (physics/damping.py): dynamic relaxation."""

    rate: float = Field(gt=0, description="damping rate c, 1/time")


class Hourglass(Strict):
    """Hourglass control of the total Lagrangian form (physics/total_lagrangian.py)."""

    alpha: float = Field(10.0, gt=0, description="strength of the pair penalty on F X_ab - x_ab, in units of E")


class Quadratic(Strict):
    """The total form's quadratic-fit gradient and residual stabilisation
    (physics/quadratic_total.py, docs/BENDING.md)."""

    stabilisation: float = Field(1.0, ge=0, description="alpha: the fit residual's energy, alpha G V0 |r / h|^2 "
                                 "per neighbour weight; zero for every quadratic motion, so bending does not depend on it")
    cell_quadrature: bool = Field(False, description="integrate each particle's strain energy over its lattice cell "
                                  "with the fit's strain gradient (V0 dx^2 / 12 sum_k psi(dE / dX_k)): the bending "
                                  "energy of N particles through a thickness without the midpoint rule's 1 - 1 / N^2")


class Physics(Strict):
    viscosity: Optional[Viscosity] = Viscosity()
    xsph: Optional[XSPH] = None
    artificial_stress: Optional[ArtificialStress] = None
    body_force: Optional[Vector] = None
    gradient_correction: Union[bool, Literal["momentum"]] = Field(
        False, description="kernel gradient correction: true = velocity gradient; 'momentum' = also the "
        "momentum equation, in a form that still conserves momentum (physics/gradient_correction.py)")
    plasticity: Optional[Plasticity] = None
    damage: Optional[Damage] = None
    damping: Optional[Damping] = None
    formulation: Literal["updated", "total"] = Field(
        "updated", description="'updated': the thesis's SPH, kernel on the current positions; 'total': "
        "the total Lagrangian form, kernel on the positions at t = 0, no change of neighbours, hence no "
        "tensile instability (physics/total_lagrangian.py)")
    quadratic: Optional[Quadratic] = Field(
        None, description="total form only: the reference gradient from a weighted quadratic fit (exact for "
        "bending at free surfaces) with its residual as the hourglass control (physics/quadratic_total.py)")
    hourglass: Optional[Hourglass] = Field(
        None, description="total form only: a pair penalty on the part of each pair's motion that F does not "
        "describe (the zero-energy modes), Ganzenmueller 2015 (physics/total_lagrangian.py)")

    @field_validator("viscosity", "xsph", "artificial_stress", mode="before")
    @classmethod
    def _off(cls, v):
        # `viscosity = false` switches off the one term that is on by default; a variant
        # may switch off a term of its base the same way (`physics.xsph = false`)
        return None if v is False else v


class Kernel(Strict):
    kind: Literal["cubic_spline", "wendland_c2"] = "cubic_spline"
    h_over_dx: float = Field(1.5, gt=0.5, le=3.0)
    skin: Union[float, Literal["auto"]] = Field(
        "auto", description="Verlet skin, in spacings, or 'auto': 0.15, grown by half (up to 1.0) when "
        "the kernel list lasted fewer than 12 steps, narrowed back when its life in steps times its skin in "
        "spacings passed 7.2 (integrate.AUTO_SKIN)")

    @field_validator("skin", mode="before")
    @classmethod
    def _skin(cls, v):
        if v == "auto":
            return v
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 <= v < math.inf:
            raise ValueError(f"should be a finite number of spacings >= 0 or 'auto', not {v!r}")
        return float(v)


class Time(Strict):
    t_end: Optional[float] = Field(None, gt=0)
    steps: Optional[int] = Field(None, ge=1)
    dt: Optional[float] = Field(None, gt=0)
    cfl: float = Field(0.3, gt=0, le=1.0)
    allow_unstable_dt: bool = False

    @model_validator(mode="after")
    def _one_end(self):
        if (self.t_end is None) == (self.steps is None):
            raise ValueError("give exactly one of t_end or steps")
        return self


class Output(Strict):
    frames: int = Field(50, ge=1, description="frames stored, evenly spaced in steps")
    diagnostics_every: int = Field(1, ge=1)
    checkpoint_seconds: float = Field(60.0, gt=0)


class Case(Strict):
    name: str
    description: str = ""
    dimension: Literal[2, 3] = 2
    spacing: float = 1.0
    kernel: Kernel = Kernel()
    bodies: list[Body] = Field(min_length=1)
    interactions: list[Interaction] = []
    default_interaction: Literal["kernel", "none"] = Field(
        "kernel", description="mode of body pairs not listed in interactions: kernel (standard SPH) or none "
                              "(independent bodies: several variants sharing one run)")
    conditions: list[Condition] = []
    physics: Physics = Physics()
    time: Time
    output: Output = Output()
    variant: Optional[str] = None
    expect: Optional[Literal["complete", "unstable"]] = Field(
        None, description="the outcome this case demonstrates (default complete): a variant that shows a "
        "failure by design says 'unstable', and its run succeeds (exit 0) when it does go unstable")
    report: dict = Field(default_factory=dict, description="free-form settings read by the case's report")

    @field_validator("name", "variant")
    @classmethod
    def _folder_name(cls, v):
        # the name and variant become folder names under the results folder
        if v is None:
            return v
        bad = [c for c in v if c in '/\\:' or ord(c) < 32]
        if not v.strip() or v.startswith(".") or bad:
            raise ValueError(f"{v!r} cannot be a folder name: it must be non-empty, not start with '.', and hold "
                             f"no '/', '\\', ':' or control character")
        return v

    @field_validator("report")
    @classmethod
    def _report_finite(cls, v):
        def walk(x, where):
            if isinstance(x, float) and not math.isfinite(x):
                raise ValueError(f"entry {where or '(root)'} must be a finite number (got {x})")
            for k, e in (x.items() if isinstance(x, dict) else enumerate(x) if isinstance(x, list) else ()):
                walk(e, f"{where}.{k}" if where else str(k))
        walk(v, "")
        return v

    @field_validator("spacing")
    @classmethod
    def _spacing(cls, v):
        if not v > 0:
            raise ValueError(f"spacing must be > 0 (got {v})")
        return v

    @property
    def h(self) -> float:
        return self.kernel.h_over_dx * self.spacing

    def body(self, name: str) -> Body:
        for b in self.bodies:
            if b.name == name:
                return b
        raise KeyError(name)

    def max_sound_speed(self) -> float:
        return max(b.material.sound_speed for b in self.bodies)

    def max_initial_speed(self) -> float:
        vmax = 0.0
        for b in self.bodies:
            v = b.velocity or [0.0] * self.dimension
            # a cantilever mode's largest value is its free end's: |amplitude|
            vp = abs(b.velocity_profile.amplitude) if b.velocity_profile is not None else 0.0
            vmax = max(vmax, math.hypot(*v) + vp)  # hypot: a speed of 1e154 does not square to inf
        return vmax

    def stable_dt(self) -> float:
        """The largest fixed dt accepted: CFL_LIMIT * h / max(c + |v0|)."""
        return CFL_LIMIT * self.h / (self.max_sound_speed() + self.max_initial_speed())

    @model_validator(mode="after")
    def _cross(self):
        d = self.dimension
        names = [b.name for b in self.bodies]
        if len(set(names)) != len(names):
            raise ValueError(f"bodies: names must be unique (got {names})")
        known = ", ".join(names)

        def vec(where, v):
            if v is not None and len(v) != d:
                raise ValueError(f"{where}: needs {d} components for a {d}D case (got {len(v)})")

        for k, b in enumerate(self.bodies):
            vec(f"bodies.{b.name}.velocity", b.velocity)
            shape = b.geometry.shape
            for attr in ("origin", "size", "centre"):
                vec(f"bodies.{b.name}.geometry.shape.{attr}", getattr(shape, attr, None))
            if shape.kind in ("box", "sphere") and d != 3:
                raise ValueError(f"bodies.{b.name}.geometry.shape.kind: {shape.kind!r} is a 3D shape (this case is {d}D)")
            vp = b.velocity_profile
            if vp is not None and max(vp.axis, vp.along) >= d:
                raise ValueError(f"bodies.{b.name}.velocity_profile: axis and along must be below {d} in a {d}D case")
            if b.array is not None:
                vec(f"bodies.{b.name}.array.count", b.array.count)
                vec(f"bodies.{b.name}.array.gap", b.array.gap)
        for k, c in enumerate(self.conditions):
            if c.body not in names:
                raise ValueError(f"conditions.{k}.body: no body named {c.body!r} (bodies: {known})")
            if c.kind != "clamp":
                vec(f"conditions.{k}.{c.kind}", c.velocity if c.kind == "velocity" else c.force)
        for k, it in enumerate(self.interactions):
            for nm in it.bodies:
                if nm not in names:
                    raise ValueError(f"interactions.{k}.bodies: no body named {nm!r} (bodies: {known})")
            if it.bodies[0] == it.bodies[1]:
                raise ValueError(f"interactions.{k}.bodies: an interaction needs two different bodies (got "
                                 f"{it.bodies[0]!r} twice; a body always interacts with itself through the kernel)")
            first = next(j for j, o in enumerate(self.interactions) if set(o.bodies) == set(it.bodies))
            if first != k:
                raise ValueError(f"interactions.{k}.bodies: a second interaction for {it.bodies[0]!r} and "
                                 f"{it.bodies[1]!r} (interactions.{first} is the first); give one per pair")
        vec("physics.body_force", self.physics.body_force)
        if self.physics.formulation == "total":
            ph = self.physics
            if ph.artificial_stress is not None:
                raise ValueError("physics.artificial_stress: not used with formulation = 'total' (its kernel "
                                 "never changes neighbours, so there is no tensile instability to correct); remove it")
            if ph.gradient_correction:
                raise ValueError("physics.gradient_correction: built into formulation = 'total'; remove it")
            if ph.quadratic is not None and ph.hourglass is not None:
                raise ValueError("physics.hourglass: not used with physics.quadratic (its fit residual is the "
                                 "hourglass control); remove one")
        elif self.physics.hourglass is not None:
            raise ValueError("physics.hourglass: only for formulation = 'total' (set physics.formulation)")
        elif self.physics.quadratic is not None:
            raise ValueError("physics.quadratic: only for formulation = 'total' (set physics.formulation)")
        for sec in ("plasticity", "damage"):
            for nm in getattr(getattr(self.physics, sec), "bodies", None) or []:
                if nm not in names:
                    raise ValueError(f"physics.{sec}.bodies: no body named {nm!r} (bodies: {known})")
        if self.time.dt is not None and self.time.t_end is not None:
            frame = self.time.t_end / self.output.frames
            if self.time.dt > frame * (1 + 1e-12):
                raise ValueError(f"time.dt: {self.time.dt:g} is above the frame interval {frame:.4g} (time.t_end / "
                                 f"output.frames), so it could not be kept; lower it or store fewer frames")
        if self.time.dt is not None and not self.time.allow_unstable_dt:
            lim = self.stable_dt()
            if self.time.dt > lim:
                raise ValueError(
                    f"time.dt: {self.time.dt:g} is above the stable limit {lim:.4g} "
                    f"(= {CFL_LIMIT} h / (c + |v|)); lower it or set time.allow_unstable_dt = true"
                )
        return self

    def interaction_mode(self, a: str, b: str) -> str:
        """How bodies a and b interact: same body -> kernel; default for a pair of
        different bodies not listed -> ``default_interaction`` (kernel unless set: standard
        SPH, the thesis's Ch. 3 default)."""
        if a == b:
            return "kernel"
        for it in self.interactions:
            if set(it.bodies) == {a, b}:
                return it.mode
        return self.default_interaction
