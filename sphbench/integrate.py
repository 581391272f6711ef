"""The time loop: neighbour rebuilds, frames, diagnostics, checkpoints,
instability and interrupt handling. Plain Python around the generated kernels
(:mod:`sphbench.stack`), which advance many steps per call."""
from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
from numba import njit

from . import neighbours, store
from .catalogue import spec_hash, spec_toml
from .scene import Scene, build_scene, rigid_members
from .spec import Case
from .physics.base import Term
from .stack import diag_columns
from .stopping import SignalStop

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
# in that shell of 8 neighbours: 36 list entries per lattice particle instead of 28). At
# each rebuild it is set by the product L s of the last list's life L (steps) and its skin
# s (spacings): the optimum of a step whose pair work grows with s and a rebuild that costs
# a few steps' work. With lists that last L = lambda s steps, work per step
# C (1 + d s / 2h) + k C / (lambda s) is least at lambda s^2 = L s = k 2h / d, 4 to 6 for a
# rebuild of k = 4 steps (3D, 2D); a 3D contact list (radius 1.73) grows faster with s, so
# its optimum is lower (docs/CONTACT3D.md, "Revision 2.7"). The skin grows by half, up to 1.0,
# when the list lasted fewer than 12 steps and L s < 7.2 / 1.5^2 = 3.2 (a fast impact,
# where a build every few steps costs more than the extra pairs), and shrinks back by the
# same factor, down to its start, when L s > 7.2 (the motion has slowed: a list of 3D
# contact at skin 1.0 holds 4 times the pairs of one at 0.15). At the start skin the
# bounds are those of lives alone, 12 and 48 steps (revision 2.6 used those at every
# skin, and a skin grown to 1.0 stayed there while lists lasted 12 to 48 steps). A list
# that lasts L steps at skin s lasts 1.5 L at 1.5 s, so L s changes by 1.5^2 at a step of
# the skin and the bounds, 1.5^2 apart, do not alternate. It depends on step counts only,
# so a run stays reproducible. Measured in benchmarks/README.md and docs/CONTACT3D.md.
AUTO_SKIN = {"start": 0.15, "grow": 1.5, "max": 1.0, "min_steps": 12, "max_steps": 48}

# A step that moves some particle further than this fraction of h ends the run as unstable:
# the CFL step moves a particle at most cfl h (its speed is below the signal speed), so only
# a fixed dt far too large, or a particle accelerated beyond any physical speed, gets there.
MAX_STEP_MOVE = 0.5
# A particle whose count of neighbours (within 2h) in other bodies it interacts with has grown
# since t = 0 by more than this fraction of an interior particle's full count has gone into
# another body: pressed flat against a face, a particle has about half a full count of the
# other body's particles within 2h (13 of 24 in 2D at h = 1.5 dx, 0.3 dx from the face). A
# penalty contact lets particles sink further than that and bounce back (the A.8 ball at
# mu 0.6 reaches 22 of 24 and rebounds), so an overlap alone is reported as a warning; the run
# ends unstable when the particle also approaches those neighbours faster than the sound
# speed, which no elastic response can stop within the overlap (the body passes through).
CROSSING_FRACTION = 0.75
# the State arrays a checkpoint stores (its ``extra`` arrays too)
_STATE_FIELDS = ("x", "v", "rho", "S", "P", "L", "drho", "xs", "sig", "sr2", "acc")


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
        # the kernel list's member mask: the kernel mask without the pairs inside members
        # that their conditions move rigidly (scene.rigid_members), whose pairs add exactly
        # zero; kept where a term reads those rows (2D contact's normals) or the list is
        # the total form's reference list (its correction needs every pair)
        self.rigid = np.zeros(len(self.scene.body_names), bool)
        if not (self.scene.stack.total or any(t.reads_rigid_rows for t in self.scene.stack.terms)):
            self.rigid = rigid_members(self.scene)
        self.list_mask = np.array(self.scene.kernel_mask, bool)
        held = np.flatnonzero(self.rigid)
        self.list_mask[held, held] = False
        self.rigid_cache: dict = {}  # what a term worked out once from the rigid members' rows
        # lists that follow the motion, rebuilt when a particle has moved half the skin: the
        # kernel list (not in the total form, whose list is that of t = 0) and a term's own
        # (contact)
        self.moving_lists = (not self.scene.stack.total
                             or any(type(t).rebuild is not Term.rebuild for t in self.scene.stack.terms))
        self._col_dt, self._col_vmax = self.diag_cols.index("dt"), self.diag_cols.index("max_speed")
        self._cross_in_list = False  # the check's counts read from the kernel list (_crossing_setup)
        self._cross = self._crossing_setup()  # the check that no particle passes into another body
        self._overlap_warned = False

    # ------------------------------------------------------------ pieces
    def rebuild(self, adapt: bool = True):
        """Build the lists on the current positions. ``adapt=False``: keep the skin (the
        bench's phase split rebuilds without stepping in between)."""
        sc = self.scene
        if adapt and self.auto_skin and self.nlist is not None:
            life = self._since_build * self.skin / self.case.spacing  # L s, steps times spacings
            most = AUTO_SKIN["max_steps"] * AUTO_SKIN["start"]  # 7.2: 48 steps at the start skin
            if self._since_build < AUTO_SKIN["min_steps"] and life < most / AUTO_SKIN["grow"] ** 2:
                # the lists lasted only a few steps: a wider skin (more pairs, fewer builds)
                self.skin = min(self.skin * AUTO_SKIN["grow"], AUTO_SKIN["max"] * self.case.spacing)
            elif life > most:
                # they last long for their skin: a narrower one (fewer pairs in every step)
                self.skin = max(self.skin / AUTO_SKIN["grow"], AUTO_SKIN["start"] * self.case.spacing)
        self._since_build = 0
        if sc.stack.total:
            self._reference_list()  # made once: a later call only refreshes the terms' lists
        else:
            cutoff = 2.0 * sc.h + self.skin
            # the lists and the per-entry arrays reuse their memory from one build to the
            # next (neighbours._room): every entry is written before it is read
            if sc.stack.split:  # rows [lower | upper]: pass 2 evaluates each pair once (stack.py)
                start, idx, mid, mir = neighbours.build_split(self.state.x, sc.body, self.list_mask, cutoff,
                                                              self._work)
                self.nlist, self.nsplit = (start, idx), (mid, mir)
                self.F = self._entries("F", sc.dim, len(idx))  # each pair's share for j, m_i f_ij
            else:
                self.nlist = neighbours.build(self.state.x, sc.body, self.list_mask, cutoff, self._work)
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

    def arguments(self, nsteps: int, t_stop: float, diag: np.ndarray, **more) -> dict:
        """The generated functions' arguments by name (``more``: others, e.g. the phase
        functions' dt); Stack.call_args puts them in each function's order (stack.ADVANCE_ARGS)."""
        sc, st, c = self.scene, self.state, self.case
        vlimit = 10.0 * float(sc.cs.max()) + 10.0 * (c.max_initial_speed() + 1e-30)
        half = 0.5 * self.skin if self.skin > 0 and self.moving_lists else -1.0
        nstart, nidx, nmid, nmir = self.lists()
        return dict(
            nsteps=nsteps, t=self.t, t_stop=t_stop, dt_fixed=c.time.dt or 0.0, cfl=c.time.cfl, h=sc.h, wfac=sc.wfac,
            vlimit=vlimit, half_skin=half, prm=self.prm,
            x=st.x, v=st.v, m=sc.m, rho=st.rho, rho0=sc.rho0, S=st.S, K=sc.K, G=sc.G, cs=sc.cs, P=st.P,
            vmask=sc.vmask, vpres=sc.vpres, cond=sc.cond, ncond=len(sc.cond_names),
            nstart=nstart, nidx=nidx, nmid=nmid, nmir=nmir, pw=self.pw, F=self.F, xref=self.xref,
            L=st.L, drho=st.drho, xs=st.xs, sig=st.sig, sr2=st.sr2, acc=st.acc, Q=self.Q, diag=diag, amax=self.amax,
            **more,
        )

    def advance(self, nsteps: int, t_stop: float, diag: np.ndarray):
        sc = self.scene
        out = self.mod.advance(*sc.stack.call_args("advance", self.arguments(nsteps, t_stop, diag), self.state.extra))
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
        """Which check stopped the run, and where: the first non-finite field,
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
            extra_attrs: dict | None = None, resume: bool = False) -> RunResult:
        """Integrate to the end and store the run in ``out_dir/run.nc``.

        A finished run already there (complete or unstable, readable) is replaced only
        when this run completes: until then this run is written beside it, as
        ``run.rerun.nc``. ``resume``: continue from the checkpoint of an interrupted
        run of the same spec and engine in ``out_dir``, if there is one; the result is
        the same, bit for bit, as a run that was never interrupted. SIGINT and SIGTERM
        stop the run after the current call of the generated step and store it as
        ``interrupted``, with its checkpoint."""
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

        path = final = None
        if out_dir is not None:
            store.check_writable(out_dir)
            store.clean_stale(out_dir)
            final = Path(out_dir) / "run.nc"
            path = _work_path(final)
        by_steps = c.time.steps is not None
        nf = c.output.frames
        if by_steps:
            marks = [round(k * c.time.steps / nf) for k in range(1, nf + 1)]
        else:
            marks = [k * c.time.t_end / nf for k in range(1, nf + 1)]
        total = c.time.steps if by_steps else c.time.t_end
        diag_rows: list[np.ndarray] = []
        wall_before = 0.0
        ck = self._checkpoint_of(path) if resume and path is not None else None
        before = {}
        if ck is not None:
            wall_before, before = self._restore(ck, path, frames)
            diag_rows.append(ck["diag"])
            if progress:
                progress((self.step if by_steps else self.t) / total)
        else:
            self.rebuild()
            keep()
            self._check_crossing()
        first_mark = len(frames["time"]) - 1
        status, message = "complete", ""
        attrs = {
            "case": c.name, "variant": c.variant or "", "spec": spec_toml(c), "spec_hash": spec_hash(c),
            "particles": sc.n, "body_names": list(sc.body_names), "condition_names": list(sc.cond_names),
            "dimension": sc.dim, "h": sc.h, "spacing": c.spacing, "threads": _threads(),
            "engine_version": _engine_version(), "engine_revision": _engine_revision(),
        }
        attrs.update(extra_attrs or {})
        if ck is not None:  # the steps at which this run was resumed, in order
            attrs["resumed_at_steps"] = f"{before.get('resumed_at_steps', '')} {self.step}".strip()
        t0 = time.perf_counter() - wall_before
        compile_s = 0.0
        first_call = True
        last_ckpt = time.perf_counter()
        chunk = np.zeros((1, len(self.diag_cols)))
        stop = _Stop()
        resumable = False
        try:
            with stop:
                for mark in marks[first_mark:]:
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
                        done, t_new, code, amax = self.advance(rows, t_stop, chunk)
                        if first_call:
                            compile_s, first_call = time.perf_counter() - tc, False
                        self.t, self.amax = t_new, amax
                        diag_rows.append(chunk[:done].copy())
                        self.step += done
                        self._check_step_moves(chunk[:done])
                        if code == STATUS_REBUILD:
                            self.rebuild()
                            self._check_crossing()
                        elif code == STATUS_UNSTABLE:
                            raise _Unstable(self.step)
                        if stop.signal:
                            raise _Stopped()
                        if not by_steps and done == 0 and code == STATUS_OK:
                            break
                        if progress:
                            progress((self.step if by_steps else self.t) / total)
                    keep()
                    if path and time.perf_counter() - last_ckpt > c.output.checkpoint_seconds:
                        self._store(path, frames, diag_rows, attrs, "interrupted", t0, compile_s, "checkpoint",
                                    checkpoint=True)
                        last_ckpt = time.perf_counter()
        except _Unstable as e:
            status = "unstable"
            message = (f"unstable at step {e.step} (t = {self.t:.6g}): {e.cause or self._why_unstable()}; "
                       f"frames up to the last good one are kept")
        except _Stopped:
            status, resumable = "interrupted", True
            message = (f"interrupted ({stop.name}) at step {self.step} (t = {self.t:.6g}); continue it with "
                       f"the same command and --resume")
        except KeyboardInterrupt:  # outside the loop's own handling: stored, but not resumable
            status, message = "interrupted", f"interrupted at step {self.step} (t = {self.t:.6g})"
        wall = time.perf_counter() - t0
        ds = self._store(path, frames, diag_rows, attrs, status, t0, compile_s, message, checkpoint=resumable)
        if path is not None and path != final:
            if status == "complete":
                os.replace(path, final)
                path = final
            elif message:
                message += f"; the finished run in {final} is kept, this one is {path}"
        return RunResult(status, self.step, self.t, wall - compile_s, compile_s, sc.n, path, message,
                         self.rebuilds, self.pairs, ds)

    # ------------------------------------------------------------ checks in the loop
    def _check_step_moves(self, rows: np.ndarray) -> None:
        """Unstable when some particle moved more than MAX_STEP_MOVE h in one step
        (largest speed after the step times its dt, from the step's diagnostics)."""
        if rows.shape[0] == 0:
            return
        move = rows[:, self._col_vmax] * rows[:, self._col_dt]
        bad = np.flatnonzero(~(move <= MAX_STEP_MOVE * self.scene.h))
        if bad.size:
            k = int(bad[0])
            step = self.step - rows.shape[0] + k + 1
            raise _Unstable(step, f"a particle moved {move[k] / self.scene.h:.3g} h in one step (dt = "
                                  f"{rows[k, self._col_dt]:.4g}, speed {rows[k, self._col_vmax]:.4g}; the limit is "
                                  f"{MAX_STEP_MOVE} h)")

    def _check_crossing(self) -> None:
        """Unstable when a particle has gone into another body it interacts with (by
        kernel or contact): more of its neighbours within 2h belong to other bodies
        than at t = 0 by CROSSING_FRACTION of an interior particle's full count. A
        body pressed against another keeps at most about half that; bodies bonded at
        t = 0 keep their initial counts."""
        if self._cross is None:
            return
        mask, count0, limit = self._cross
        # the counts alone (no list) at every rebuild; the list only for a report
        if self._cross_in_list:  # every checked pair is a kernel pair: read the list just built
            start, idx = self.nlist
            cnt = np.empty(self.scene.n, np.int64)
            _other_body_counts(self.state.x, self.scene.body, start, idx, mask, 4.0 * self.scene.h ** 2, cnt)
        else:
            cnt = neighbours.counts(self.state.x, self.scene.body, mask, 2.0 * self.scene.h)
        gain = cnt - count0
        i = int(np.argmax(gain))
        if gain[i] > limit:
            start, idx = neighbours.build(self.state.x, self.scene.body, mask, 2.0 * self.scene.h)
            sc = self.scene
            js = idx[start[i]:start[i + 1]]
            other = np.bincount(sc.body[js], minlength=len(sc.body_names))
            other[sc.body[i]] = 0
            pos = ", ".join(f"{v:.4g}" for v in self.state.x[i])
            # the particle's speed relative to the mean velocity of its other-body neighbours
            closing = float(np.linalg.norm(self.state.v[i] - self.state.v[js].mean(axis=0)))
            what = (f"particle {i} of {sc.body_names[sc.body[i]]!r} at x = ({pos}) has "
                    f"{int(np.diff(start)[i])} neighbours within 2h in other bodies "
                    f"({int(count0[i])} at t = 0)")
            if closing > float(sc.cs[i]):
                raise _Unstable(self.step, f"bodies {sc.body_names[sc.body[i]]!r} and "
                                           f"{sc.body_names[int(np.argmax(other))]!r} pass through each other: "
                                           f"{what}, moving through them at {closing:.3g} against the sound speed "
                                           f"{float(sc.cs[i]):.3g}")
            if not self._overlap_warned:
                self._overlap_warned = True
                print(f"warning: {self.case.name}{'/' + self.case.variant if self.case.variant else ''}: "
                      f"bodies {sc.body_names[sc.body[i]]!r} and {sc.body_names[int(np.argmax(other))]!r} "
                      f"overlap at step {self.step}: {what}", file=sys.stderr)

    def _crossing_setup(self):
        """(mask of body pairs that interact, other-body counts at t = 0, limit), or None
        for a scene whose bodies do not meet (one body, or a total-form scene whose
        lists never follow the motion)."""
        sc = self.scene
        nb = len(sc.body_names)
        if nb < 2 or not self.moving_lists:
            return None
        mask = np.array(sc.kernel_mask, bool).copy()
        for t in sc.stack.terms:
            cm = getattr(t, "cmask", None)
            if cm is not None:
                mask |= np.asarray(cm, bool)
        np.fill_diagonal(mask, False)
        if not mask.any():
            return None
        from .physics.contact import full_count

        start, _ = neighbours.build(sc.x, sc.body, mask, 2.0 * sc.h)
        # the kernel list holds every kernel pair within 2h + skin, built on the positions
        # the check reads: where every checked pair is one, it has the counts
        self._cross_in_list = not (mask & ~self.list_mask).any()
        return mask, np.diff(start), CROSSING_FRACTION * full_count(sc.dim, self.case.kernel.h_over_dx)

    # ------------------------------------------------------------ checkpoints
    def _checkpoint_state(self, diag_rows) -> dict:
        """Everything a resumed run needs to continue bit for bit: every array of the
        state (the terms' included, with their own lists), the neighbour lists with the
        positions they were built on and the skin state, the dt controller's last
        acceleration, the counters, and all diagnostic rows so far."""
        st = self.state
        ck = {f"state_{k}": getattr(st, k) for k in _STATE_FIELDS}
        for k, v in st.extra.items():
            ck[f"extra_{k}"] = v
        start, idx = self.nlist
        ck.update(nlist_start=start, nlist_idx=idx, pw=self.pw, F=self.F, xref=self.xref,
                  diag=np.concatenate(diag_rows) if diag_rows else np.zeros((0, len(self.diag_cols))))
        if self.nsplit is not None:
            ck.update(nsplit_mid=self.nsplit[0], nsplit_mir=self.nsplit[1])
        ck.update(t=float(self.t), step=int(self.step), amax=float(self.amax), skin=float(self.skin),
                  since_build=int(self._since_build), rebuilds=int(self.rebuilds))
        return ck

    def _checkpoint_of(self, path: Path) -> dict | None:
        """The checkpoint in ``path`` when it is an interrupted run of this spec made by
        this engine, else None (with a line saying why, when there is a file)."""
        if not path.exists():
            print(f"{self.case.name}: no interrupted run to resume in {path.parent}: running from the start",
                  file=sys.stderr)
            return None
        why = store.readable(path)
        a = {} if why else store.run_attrs(path)
        if why is None and a.get("status") != "interrupted":
            why = f"{path}: status {a.get('status')!r}, not interrupted"
        elif why is None and (a.get("spec_hash") != spec_hash(self.case)
                              or str(a.get("engine_version")) != _engine_version()):
            why = f"{path}: made with another spec or engine"
        ck = None
        if why is None:
            ck = store.read_checkpoint(path)
            if ck is None:
                why = f"{path}: holds no checkpoint"
        if why:
            print(f"{self.case.name}: cannot resume ({why}): running from the start", file=sys.stderr)
            return None
        return ck

    def _restore(self, ck: dict, path: Path, frames: dict) -> tuple[float, dict]:
        """Put the checkpoint's state in place and the stored frames into ``frames``;
        returns the wall seconds the run had taken before and its stored attributes."""
        st = self.state
        for k in _STATE_FIELDS:
            setattr(st, k, ck[f"state_{k}"])
        for k in list(st.extra):
            st.extra[k] = ck[f"extra_{k}"]
        self.nlist = (ck["nlist_start"], ck["nlist_idx"])
        self.nsplit = (ck["nsplit_mid"], ck["nsplit_mir"]) if "nsplit_mid" in ck else None
        self.pw, self.F, self.xref = ck["pw"], ck["F"], ck["xref"]
        self._work["pw"], self._work["F"] = self.pw, self.F
        self.t, self.step, self.amax, self.skin = ck["t"], int(ck["step"]), ck["amax"], ck["skin"]
        self._since_build, self.rebuilds = int(ck["since_build"]), int(ck["rebuilds"])
        ds = store.read(path)
        frames["time"] = [float(v) for v in ds.time.values]
        frames["step"] = [int(v) for v in ds.frame_step.values]
        for k in ("position", "velocity", "stress", "density") + (("stress_zz",) if self.scene.dim == 2 else ()):
            frames[k] = list(ds[k].values)
        stored = [a for t in self.scene.stack.terms for a in t.stored]
        if stored:
            frames["extra"] = {a: list(ds[a].values) for a in stored}
        return float(ds.attrs.get("wall_seconds", 0.0)) + float(ds.attrs.get("compile_seconds", 0.0)), ds.attrs

    def _store(self, path, frames, diag_rows, attrs, status, t0, compile_s, message, checkpoint=False):
        diag = np.concatenate(diag_rows) if diag_rows else np.zeros((0, len(self.diag_cols)))
        dts = diag[:, self._col_dt]
        every = self.case.output.diagnostics_every
        full = diag
        if every > 1:
            diag = diag[every - 1 :: every]
        a = dict(attrs)
        a.update(status=status, steps=self.step, wall_seconds=time.perf_counter() - t0 - compile_s,
                 compile_seconds=compile_s, message=message, rebuilds=self.rebuilds,
                 verlet_skin=self.skin / self.case.spacing,  # in spacings, at the end (kernel.skin = 'auto' grows it)
                 # the largest resident size of the process so far (of the one that finished a resumed run)
                 peak_memory_bytes=peak_rss())
        if dts.size:  # the time steps actually taken (a fixed dt is shortened to land on frame times)
            a.update(dt_min=float(dts.min()), dt_max=float(dts.max()))
        fr = {k: v for k, v in frames.items() if not (k == "stress_zz" and self.scene.dim != 2)}
        static = {"dim": self.scene.dim, "mass": self.scene.m, "body": self.scene.body}
        ds = store.make_dataset(fr, diag, self.diag_cols, static, a)
        if path is not None:
            store.write(ds, path, self._checkpoint_state([full]) if checkpoint else None)
            store.write_text(attrs["spec"], path.parent / "spec.toml")
        return ds


@njit(cache=True)
def _other_body_counts(x, body, nstart, nidx, mask, supp2, out):
    """out[i]: the entries j of row i of a neighbour list with mask[body_i, body_j] and
    |x_i - x_j|^2 < supp2, the distance summed as neighbours.counts sums it."""
    n, d = x.shape
    for i in range(n):
        c = 0
        bi = body[i]
        for k in range(nstart[i], nstart[i + 1]):
            j = nidx[k]
            if mask[bi, body[j]]:
                r2 = 0.0
                for a in range(d):
                    t = x[i, a] - x[j, a]
                    r2 += t * t
                c += r2 < supp2
        out[i] = c


def peak_rss() -> int:
    """The largest resident size of this process so far, in bytes."""
    import resource

    return int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) * 1024  # Linux counts KiB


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
    def __init__(self, step, cause: str = ""):
        self.step = step
        self.cause = cause


class _Stopped(Exception):
    """A stop asked for by SIGINT or SIGTERM, acted on between calls of the step."""


class _Stop(SignalStop):
    """While entered (in the main thread), SIGINT and SIGTERM only record the signal;
    the loop stops at the next return from the generated step, where the state is
    whole, and stores the run with its checkpoint."""


def _work_path(final: Path) -> Path:
    """Where a run to be stored as ``final`` is written while it runs: ``final`` itself,
    unless it holds a finished run (complete or unstable, readable), which is then
    kept until this one completes (``run.rerun.nc`` beside it)."""
    if final.exists() and store.readable(final) is None \
            and store.run_attrs(final).get("status") in ("complete", "unstable"):
        return final.with_name("run.rerun.nc")
    return final
