"""Particle-count, step-count and memory estimate of a case, made before anything is allocated.

The commands that build a scene (``run``, ``validate``, ``bench``, ``sweep``) check the
estimate first and refuse a case above the memory this machine has available, or with
an absurd number of steps, naming the field that makes it so (``--allow-large`` lets
it through); ``sphbench show`` prints it. The figures are estimates:

* particles: the lattice cells of each body's bounding box times the fraction of a coarse
  sample of that box the shape (minus its cut-outs) covers, times the members of a body
  array;
* memory: ``BYTES_PER_PARTICLE`` plus ``BYTES_PER_NEIGHBOUR`` per kernel neighbour for
  the state and the lists, the frames kept in memory (every stored field, twice: the
  frames and the dataset written from them), the per-step diagnostics rows, and the
  bounding-box lattice built while the bodies are cut out. Measured (peak resident
  memory of ``Simulation.run`` on plate_hole/appendix at spacings 0.5 and 0.25, one
  frame): 2.3 kB per particle in 2D, of which about 1.5 kB is the 38 list entries of
  h = 1.5 dx; each stored frame adds 160 B per particle in 2D.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from .catalogue import SpecError
from .spec import Case

BYTES_PER_PARTICLE = 1000.0
BYTES_PER_NEIGHBOUR = 40.0
# the adaptive step is at most cfl h / (c + |v0|); a case estimated above this many
# steps is refused (about three hours at a million steps per second, the fastest small cases)
MAX_STEPS = 1e10
# a lattice coordinate beyond this many spacings from 0 loses the float precision that
# tells neighbouring lattice points apart (and cannot be indexed)
MAX_SPACINGS = 2.0**40
SAMPLES = {2: 64, 3: 24}  # per axis, for the fraction of a bounding box a shape covers


@dataclass(frozen=True)
class Estimate:
    particles: float
    lattice_points: float  # bounding-box lattice points, allocated while the bodies are cut out
    steps: float
    memory_bytes: float
    parts: dict  # field that drives each share of the memory -> bytes
    frames: int  # frames kept in memory (output.frames and the initial one)

    def line(self) -> str:
        mem = f"{_bytes(self.memory_bytes)} of memory" if math.isfinite(self.memory_bytes) else "unbounded memory"
        return (f"about {_count(self.particles)} particles, {_count(self.steps)} steps, "
                f"{mem} (available here: {_bytes(available_memory())})")


def available_memory() -> float:
    """Bytes of memory available to a new run now (MemAvailable), else the physical memory."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return math.inf


def _count(x: float) -> str:
    return f"{x:.0f}" if x < 1e6 else f"{x:.2g}"


def _bytes(b: float) -> str:
    if not math.isfinite(b):
        return "unbounded"
    for unit, size in (("TiB", 2.0**40), ("GiB", 2.0**30), ("MiB", 2.0**20), ("kiB", 2.0**10)):
        if b >= size:
            return f"{b / size:.3g} {unit}" if b < 1024 * 2.0**40 else f"{b / 2.0**40:.2g} TiB"
    return f"{b:.0f} B"


def _fill_fraction(shape, subtract, lo, hi, d: int, spacing: float) -> float:
    """Fraction of the box [lo, hi] inside the shape minus the cut-outs, on a coarse sample
    (membership to within geometry._TOL spacings)."""
    from . import geometry

    n = SAMPLES[d]
    axes = [lo[a] + (np.arange(n) + 0.5) * (hi[a] - lo[a]) / n for a in range(d)]
    pts = np.stack([m.ravel() for m in np.meshgrid(*axes, indexing="ij")], axis=1)
    keep = geometry.inside(shape, pts, spacing)
    for cut in subtract:
        keep &= ~geometry.inside(cut, pts, spacing)
    # a thin shape can fall between the samples: count it as one sample row at least
    return max(float(keep.mean()), 1.0 / n)


def estimate(case: Case) -> Estimate:
    """The estimate of the module docstring; SpecError for a body beyond the lattice's reach."""
    from . import geometry

    d, dx = case.dimension, case.spacing
    particles = lattice = 0.0
    per_body = {}
    for b in case.bodies:
        g = b.geometry
        lo, hi = (np.asarray(a, float)[:d] for a in geometry.bounding_box(g.shape))
        reach = max(float(np.max(np.abs(lo))), float(np.max(np.abs(hi))),
                    max((abs(o) for o in g.lattice_offset or []), default=0.0))
        if reach / dx > MAX_SPACINGS:
            raise SpecError(f"bodies.{b.name}.geometry: coordinates up to {reach:.3g} lie beyond 2^40 spacings "
                            f"of {dx:g} from 0, where the lattice cannot tell its points apart; move the body")
        box = float(np.prod((hi - lo) / dx + 3.0))  # the lattice built over the bounding box, with margins
        cells = float(np.prod(np.maximum((hi - lo) / dx, 1.0)))  # lattice cells in the bounding box
        members = float(np.prod(b.array.count)) if getattr(b, "array", None) is not None else 1.0
        if g.shape.kind == "shell":  # a surface: its points themselves (as many as its area in cells)
            n = float(len(geometry.body_points(g, dx, d))) * members
        else:
            frac = _fill_fraction(g.shape, g.subtract, lo, hi, d, dx) if box < 1e15 else 1.0
            n = cells * frac * members
        per_body[b.name] = n
        particles += n
        lattice = max(lattice, box)
    reach = 2.0 * case.kernel.h_over_dx + 0.5  # support 2h plus a skin, in spacings
    neighbours = math.pi * reach**2 if d == 2 else 4.0 / 3.0 * math.pi * reach**3
    state = particles * (BYTES_PER_PARTICLE + BYTES_PER_NEIGHBOUR * neighbours)
    if case.time.steps is not None:
        steps = float(case.time.steps)
    else:
        dt = case.time.dt or case.time.cfl * case.h / (case.max_sound_speed() + case.max_initial_speed())
        steps = case.time.t_end / dt if dt > 0.0 else math.inf  # a speed beyond 1e308 h leaves dt 0
    per_frame = 8.0 * (2 * d + d * d + 2 + 3)  # position, velocity, stress, density, stress_zz, terms' fields
    frames = 2.0 * (case.output.frames + 1) * particles * per_frame
    columns = 30 + 2 * d * (len(case.conditions) + len(case.bodies))
    diagnostics = 2.0 * 8.0 * columns * steps / case.output.diagnostics_every
    build = 4.0 * 8.0 * d * lattice  # meshgrid, stacked points, sort order, mask
    steps_field = "time.steps" if case.time.steps is not None else "time.t_end"
    parts = {"spacing": max(state, build), "output.frames": frames, steps_field: diagnostics}
    total = max(state, build) + frames + diagnostics
    return Estimate(particles, lattice, steps, total, parts, case.output.frames + 1)


def _culprit(est: Estimate, avail: float) -> str:
    """The field to change: the particle count (spacing) when the particles with two
    frames do not fit, else the larger of the frames and the diagnostics rows."""
    steps_field = next(k for k in est.parts if k.startswith("time."))
    frames = est.parts["output.frames"]
    if est.parts["spacing"] + 2.0 * frames / est.frames > avail:
        return "spacing"
    return "output.frames" if frames >= est.parts[steps_field] else steps_field


def check(case: Case, source: str, allow_large: bool = False) -> Estimate:
    """The estimate, or a SpecError naming the field when the case is too large for this machine."""
    try:
        est = estimate(case)
    except SpecError as e:
        raise SpecError(f"{source}: {e}") from None
    if allow_large:
        return est
    if est.steps > MAX_STEPS:
        field = "time.steps" if case.time.steps is not None else "time.t_end"
        raise SpecError(f"{source}: {field}: about {_count(est.steps)} steps, above the limit {MAX_STEPS:.0e}; "
                        f"shorten the run (or pass --allow-large)")
    avail = available_memory()
    if est.memory_bytes > avail:
        field = _culprit(est, avail)
        raise SpecError(f"{source}: {field}: the case needs about {_bytes(est.memory_bytes)} of memory "
                        f"({_count(est.particles)} particles, {_count(est.steps)} steps, {case.output.frames} "
                        f"frames), above the {_bytes(avail)} available; make it smaller (or pass --allow-large)")
    return est
