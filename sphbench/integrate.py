"""The time loop: neighbour rebuilds, frames, diagnostics, checkpoints,
instability and interrupt handling. Plain Python around the generated kernels
(:mod:`sphbench.stack`), which advance many steps per call."""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from . import neighbours, store
from .catalogue import spec_hash, spec_toml
from .scene import Scene, build_scene
from .spec import Case
from .physics.base import Term
from .stack import diag_columns

STATUS_OK, STATUS_REBUILD, STATUS_UNSTABLE = 0, 1, 2


@dataclass
class RunResult:
    status: str
    steps: int
    t: float
    wall_seconds: float
    compile_seconds: float
    particles: int
    path: Path | None
    message: str = ""
    rebuilds: int = 0
    pairs: int = 0
    dataset: object = None

    @property
    def particle_steps_per_second(self) -> float:
        return self.particles * self.steps / max(self.wall_seconds, 1e-12)


@dataclass
class State:
    """Everything the generated step reads and writes."""

    x: np.ndarray
    v: np.ndarray
    rho: np.ndarray
    S: np.ndarray
    P: np.ndarray
    L: np.ndarray
    drho: np.ndarray
    xs: np.ndarray
    sig: np.ndarray
    sr2: np.ndarray
    acc: np.ndarray
    extra: dict = field(default_factory=dict)

    @classmethod
    def initial(cls, sc: Scene) -> "State":
        n, d = sc.n, sc.dim
        st = cls(
            x=sc.x.copy(), v=sc.v.copy(), rho=sc.rho0.copy(), S=np.zeros((n, 3, 3)), P=np.zeros(n),
            L=np.zeros((n, d, d)), drho=np.zeros(n), xs=np.zeros((n, d)), sig=np.zeros((n, d, d)),
            sr2=np.zeros((n, d, d)), acc=np.zeros((n, d)),
        )
        for name in sc.stack.arrays:
            st.extra[name] = sc.extra[name].copy() if name in sc.extra else np.zeros((n, d, d))
        return st


# kernel.skin = "auto": the Verlet skin starts at 0.15 spacings, just under the lattice
# shell at sqrt(10) - 3 = 0.162 beyond the support 3 dx of h = 1.5 dx (a skin of 0.3 takes
# in that shell of 8 neighbours: 36 list entries per lattice particle instead of 28), and
# grows by half, up to 1.0, each time the kernel list lasted fewer than 12 steps (a fast
# impact, where a build every few steps costs more than the extra pairs). It depends on
# step counts only, so a run stays reproducible. Measured in benchmarks/README.md.
AUTO_SKIN = {"start": 0.15, "grow": 1.5, "max": 1.0, "min_steps": 12}


class Simulation:
    """A scene plus its state; ``run`` integrates it and stores the result."""

    def __init__(self, case: Case, scene: Scene | None = None):
        self.case = case
        self.scene = scene or build_scene(case)
        self.state = State.initial(self.scene)
        self.mod = self.scene.stack.module()
        self.prm = self.scene.stack.prm_values()
        # neighbour values read by pass 2, packed one row per particle (stack.py)
        self.Q = np.zeros((self.scene.n, self.scene.stack.packed_columns()))
        self.diag_cols = diag_columns(self.scene.dim, self.scene.cond_names)
        self.t = 0.0
        self.step = 0
        self.amax = 0.0
        self.rebuilds = 0
        sp = case.spacing
        self.auto_skin = case.kernel.skin == "auto"
        self.skin = (AUTO_SKIN["start"] if self.auto_skin else case.kernel.skin) * sp
        self._since_build = 0  # steps advanced on the current lists
        self.nlist = None
        self.nsplit = None  # (mid, mirror) of split rows (neighbours.build_split), or None
        self.F = np.zeros((self.scene.dim, 1))
        self._work: dict = {}  # buffers the rebuilt lists reuse (neighbours._room, _entries)
        self.xref = None
        # lists that follow the motion, rebuilt when a particle has moved half the skin: the
        # kernel list (not in the total form, whose list is that of t = 0) and a term's own
        # (contact)
        self.moving_lists = (not self.scene.stack.total
                             or any(type(t).rebuild is not Term.rebuild for t in self.scene.stack.terms))

    # ------------------------------------------------------------ pieces
    def rebuild(self, adapt: bool = True):
        """Build the lists on the current positions. ``adapt=False``: keep the skin (the
        bench's phase split rebuilds without stepping in between)."""
        sc = self.scene
        if adapt and self.auto_skin and self.nlist is not None and self._since_build < AUTO_SKIN["min_steps"]:
            # the lists lasted only a few steps: a wider skin (more pairs, fewer builds)
            self.skin = min(self.skin * AUTO_SKIN["grow"], AUTO_SKIN["max"] * self.case.spacing)
        self._since_build = 0
        if sc.stack.total:
            self._reference_list()  # made once: a later call only refreshes the terms' lists
        else:
            cutoff = 2.0 * sc.h + self.skin
            # the lists and the per-entry arrays reuse their memory from one build to the
            # next (neighbours._room): every entry is written before it is read
            if sc.stack.split:  # rows [lower | upper]: pass 2 evaluates each pair once (stack.py)
                start, idx, mid, mir = neighbours.build_split(self.state.x, sc.body, sc.kernel_mask, cutoff,
                                                              self._work)
                self.nlist, self.nsplit = (start, idx), (mid, mir)
                self.F = self._entries("F", sc.dim, len(idx))  # each pair's share for j, m_i f_ij
            else:
                self.nlist = neighbours.build(self.state.x, sc.body, sc.kernel_mask, cutoff, self._work)
                self.nsplit = None
            self.pw = self._entries("pw", 2, len(self.nlist[1]))  # per-entry kernel cache, gr and fw (stack.py)
            self.rebuilds += 1
        self.xref = self.state.x.copy()
        for term in sc.stack.terms:  # lists of the terms' own (e.g. contact pairs)
            term.rebuild(self)

    def _entries(self, name: str, rows: int, size: int) -> np.ndarray:
        """A (rows, >= size) float array for per-entry values, kept between rebuilds."""
        buf = self._work.get(name)
        if buf is None or buf.shape[1] < size:
            buf = self._work[name] = np.zeros((rows, int(size * 1.25) + 64))
        return buf

    def _reference_list(self):
        """Total Lagrangian form: the list of the positions at t = 0 (support 2h, no
        skin), its cached grad0 W and W0, and B = M^-1, made once and kept."""
        if self.nlist is not None:
            return
        self.rebuilds += 1
        sc, st = self.scene, self.state
        self.nlist = neighbours.build(sc.x, sc.body, sc.kernel_mask, 2.0 * sc.h)
        self.pw = np.zeros((2 * sc.dim + 1, len(self.nlist[1])))
        self.mod.tl_reference(sc.x, self.nlist[0], self.nlist[1], sc.h, sc.wfac, st.extra["Vtl"], self.pw,
                              st.extra["Btl"])
        # two bodies that interact by the kernel but have no pair at t = 0 never meet here
        start, idx = self.nlist
        bi = np.repeat(sc.body, np.diff(start))
        linked = set(zip(bi.tolist(), sc.body[idx].tolist()))
        nb = len(sc.body_names)
        for a in range(nb):
            for b in range(a + 1, nb):
                if sc.kernel_mask[a, b] and (a, b) not in linked:
                    print(f"warning: bodies {sc.body_names[a]!r} and {sc.body_names[b]!r} are apart at t = 0: "
                          "with physics.formulation = 'total' they never interact (use 'updated' for bodies "
                          "that meet)", file=sys.stderr)

    def lists(self):
        """(nstart, nidx, nmid, nmir) as the generated pass 2 takes them: without split
        rows, nmid is the end of each row and nmir is unused."""
        start, idx = self.nlist
        if self.nsplit is None:
            return start, idx, start[1:], idx
        return start, idx, *self.nsplit

    @property
    def pairs(self) -> int:
        return int(self.nlist[1].shape[0]) if self.nlist is not None else 0

    def advance(self, nsteps: int, t_stop: float, diag: np.ndarray):
        sc, st, c = self.scene, self.state, self.case
        vlimit = 10.0 * float(sc.cs.max()) + 10.0 * (c.max_initial_speed() + 1e-30)
        dt_fixed = c.time.dt or 0.0
        half = 0.5 * self.skin if self.skin > 0 and self.moving_lists else -1.0
        extra = [st.extra[a] for a in sc.stack.arrays]
        out = self.mod.advance(
            nsteps, self.t, t_stop, dt_fixed, c.time.cfl, sc.h, sc.wfac, vlimit, half, self.prm,
            st.x, st.v, sc.m, st.rho, sc.rho0, st.S, sc.K, sc.G, sc.cs, st.P, sc.vmask, sc.vpres, sc.cond,
            len(sc.cond_names), *self.lists(), self.pw, self.F, self.xref, st.L, st.drho, st.xs, st.sig, st.sr2,
            st.acc, self.Q, diag, self.amax, *extra,
        )
        self._since_build += out[0]
        return out

    def frame(self) -> dict:
        st = self.state
        d = self.scene.dim
        out = {"position": st.x.copy(), "velocity": st.v.copy(), "density": st.rho.copy(),
               "stress": st.sig.copy() if self.step > 0 else self._sigma0()}
        if d == 2:
            out["stress_zz"] = st.S[:, 2, 2] - st.P
        stored = [a for t in self.scene.stack.terms for a in t.stored]
        if stored:  # the terms' per-particle state (damage, plastic strain, ...)
            out["extra"] = {a: st.extra[a].copy() for a in stored}
        return out

    def _why_unstable(self) -> str:
        """Which check stopped the run, and where (issue 4): the first non-finite field,
        or the fastest particle against the speed limit of :meth:`advance`."""
        st, sc = self.state, self.scene
        for name, arr in (("position", st.x), ("velocity", st.v), ("density", st.rho), ("stress", st.S)):
            bad = ~np.isfinite(arr.reshape(len(arr), -1)).all(axis=1)
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                return (f"non-finite {name} at particle {i} of body {sc.body_names[sc.body[i]]!r} "
                        f"({int(bad.sum())} particles)")
        speed = np.linalg.norm(st.v, axis=1)
        i = int(np.argmax(speed))
        vlimit = 10.0 * float(sc.cs.max()) + 10.0 * (self.case.max_initial_speed() + 1e-30)
        pos = ", ".join(f"{c:.4g}" for c in st.x[i])
        return (f"speed {speed[i]:.4g} above the limit {vlimit:.4g} (10 c + 10 |v0|) at particle {i} of body "
                f"{sc.body_names[sc.body[i]]!r}, x = ({pos})")

    def _sigma0(self):
        st = self.state
        d = self.scene.dim
        return st.S[:, :d, :d] - st.P[:, None, None] * np.eye(d)

    # ------------------------------------------------------------ the loop
    def run(self, out_dir: Path | None = None, progress: Callable[[float], None] | None = None,
            extra_attrs: dict | None = None) -> RunResult:
        c, sc = self.case, self.scene
        frames = {"time": [], "step": [], "position": [], "velocity": [], "stress": [], "density": [], "stress_zz": []}

        def keep():
            f = self.frame()
            frames["time"].append(self.t)
            frames["step"].append(self.step)
            for k, v in f.items():
                if k == "extra":
                    for a, arr in v.items():
                        frames.setdefault("extra", {}).setdefault(a, []).append(arr)
                else:
                    frames[k].append(v)

        by_steps = c.time.steps is not None
        nf = c.output.frames
        if by_steps:
            marks = [round(k * c.time.steps / nf) for k in range(1, nf + 1)]
        else:
            marks = [k * c.time.t_end / nf for k in range(1, nf + 1)]
        total = c.time.steps if by_steps else c.time.t_end
        diag_rows: list[np.ndarray] = []
        self.rebuild()
        keep()
        status, message = "complete", ""
        path = out_dir / "run.nc" if out_dir else None
        attrs = {
            "case": c.name, "variant": c.variant or "", "spec": spec_toml(c), "spec_hash": spec_hash(c),
            "particles": sc.n, "body_names": list(sc.body_names), "condition_names": list(sc.cond_names),
            "dimension": sc.dim, "h": sc.h, "spacing": c.spacing, "threads": _threads(),
            "engine_version": _engine_version(), "engine_revision": _engine_revision(),
        }
        attrs.update(extra_attrs or {})
        t0 = time.perf_counter()
        compile_s = 0.0
        last_ckpt = t0
        chunk = np.zeros((1, len(self.diag_cols)))
        try:
            for mark in marks:
                while True:
                    if by_steps:
                        todo, t_stop = mark - self.step, math.inf
                    else:
                        todo, t_stop = 1 << 40, mark
                    if todo <= 0 or self.t >= t_stop:
                        break
                    rows = min(todo, 100_000)
                    if chunk.shape[0] < rows:
                        chunk = np.zeros((rows, len(self.diag_cols)))
                    tc = time.perf_counter()
                    done, self.t, code, self.amax = self.advance(rows, t_stop, chunk)
                    if self.step == 0 and compile_s == 0.0:
                        compile_s = time.perf_counter() - tc
                    diag_rows.append(chunk[:done].copy())
                    self.step += done
                    if code == STATUS_REBUILD:
                        self.rebuild()
                    elif code == STATUS_UNSTABLE:
                        raise _Unstable(self.step)
                    if not by_steps and done == 0 and code == STATUS_OK:
                        break
                    if progress:
                        progress((self.step if by_steps else self.t) / total)
                keep()
                if path and time.perf_counter() - last_ckpt > c.output.checkpoint_seconds:
                    self._store(path, frames, diag_rows, attrs, "interrupted", t0, compile_s, "checkpoint")
                    last_ckpt = time.perf_counter()
        except _Unstable as e:
            status = "unstable"
            message = (f"unstable at step {e.step} (t = {self.t:.6g}): {self._why_unstable()}; "
                       f"frames up to the last good one are kept")
        except KeyboardInterrupt:
            status, message = "interrupted", f"interrupted at step {self.step} (t = {self.t:.6g})"
        wall = time.perf_counter() - t0
        ds = self._store(path, frames, diag_rows, attrs, status, t0, compile_s, message)
        return RunResult(status, self.step, self.t, wall - compile_s, compile_s, sc.n, path, message,
                         self.rebuilds, self.pairs, ds)

    def _store(self, path, frames, diag_rows, attrs, status, t0, compile_s, message):
        diag = np.concatenate(diag_rows) if diag_rows else np.zeros((0, len(self.diag_cols)))
        every = self.case.output.diagnostics_every
        if every > 1:
            diag = diag[every - 1 :: every]
        a = dict(attrs)
        a.update(status=status, steps=self.step, wall_seconds=time.perf_counter() - t0 - compile_s,
                 compile_seconds=compile_s, message=message, rebuilds=self.rebuilds,
                 verlet_skin=self.skin / self.case.spacing)  # in spacings, at the end (kernel.skin = 'auto' grows it)
        fr = {k: v for k, v in frames.items() if not (k == "stress_zz" and self.scene.dim != 2)}
        static = {"dim": self.scene.dim, "mass": self.scene.m, "body": self.scene.body}
        ds = store.make_dataset(fr, diag, self.diag_cols, static, a)
        if path is not None:
            store.write(ds, path)
            (path.parent / "spec.toml").write_text(attrs["spec"])
        return ds


def _engine_version() -> str:
    from .stack import GENERATOR_VERSION

    return GENERATOR_VERSION


def _engine_revision() -> str:
    from .stack import GENERATOR_REVISION

    return GENERATOR_REVISION


def _threads() -> int:
    import numba

    return int(numba.get_num_threads())


class _Unstable(Exception):
    def __init__(self, step):
        self.step = step
