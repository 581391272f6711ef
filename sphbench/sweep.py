"""Sweeps: a grid of overrides over a base case, every point validated before
any runs, points run on a ``concurrent.futures`` executor (local processes, or a Dask
cluster's: dask_executor, with the results shipped back and stored here).

A sweep file (``catalogue/sweeps/NAME.toml``)::

    name = "friction"
    case = "friction"            # base case
    variant = "long_slide"       # optional: base variant
    description = "..."
    [grid]                       # cartesian product; keys are dotted override paths
    "interactions.0.mu" = [0.0, 0.2, 0.4]
    [[points]]                   # optional extra points with their own overrides
    name = "kernel_only"
    set = { "interactions.0.mode" = "kernel" }
    variant = "appendix"         # optional: this point's base variant

A grid key ``variant`` runs the grid over several base variants of the case.

Each point is stored as its own run (results/<case>/<run-id>/run.nc) and the
sweep writes ``results/sweeps/<name>/summary.nc``: one row per point with its
parameters, status, steps, wall time and run path.
"""
from __future__ import annotations

import itertools
import multiprocessing
import os
import signal
import time
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .catalogue import CATALOGUE, SpecError, find_case, parse_set, read_toml, resolve_raw
from .spec import Case
from .stopping import SignalStop

SWEEPS = CATALOGUE / "sweeps"


@dataclass
class Point:
    name: str
    overrides: dict
    params: dict
    case: Case


def sweep_paths() -> dict[str, Path]:
    """Sweep files by name: ``sweeps/*.toml`` of the user catalogues
    (catalogue.user_catalogues, first wins), then of the built-in catalogue (SWEEPS)."""
    from .catalogue import user_catalogues

    out = {p.stem: p for p in sorted(SWEEPS.glob("*.toml"))}
    for d in reversed(user_catalogues()):
        out.update({p.stem: p for p in sorted((d / "sweeps").glob("*.toml"))})
    return dict(sorted(out.items()))


def _nest(flat: dict) -> dict:
    return parse_set([f"{k}={_lit(v)}" for k, v in flat.items()])


def _lit(v) -> str:
    from .catalogue import _toml_value

    return _toml_value(v)


def expand(name: str, extra_set: list[str] | None = None, allow_large: bool = False) -> tuple[dict, list[Point]]:
    """Read a sweep and resolve + validate every point (raises SpecError on the
    first bad point, naming it)."""
    paths = sweep_paths()
    if name not in paths:
        raise SpecError(f"sweep: unknown sweep {name!r} (known: {', '.join(paths) or 'none'})")
    raw = read_toml(paths[name])
    for key in raw:
        if key not in ("name", "case", "variant", "description", "grid", "points", "jobs"):
            raise SpecError(f"{paths[name].name}: {key}: unknown key")
    if "case" not in raw:
        raise SpecError(f"{paths[name].name}: case: missing")
    base_path = find_case(raw["case"])
    base = read_toml(base_path)
    grid = raw.get("grid", {})
    keys = list(grid)
    combos = list(itertools.product(*[grid[k] if isinstance(grid[k], list) else [grid[k]] for k in keys])) if keys else []
    extra = parse_set(extra_set or [])
    points = []
    for combo in combos:
        flat = dict(zip(keys, combo))
        label = ",".join(f"{k.split('.')[-1]}={v}" for k, v in flat.items())
        points.append((label, flat))
    for p in raw.get("points", []):
        if "name" not in p:
            raise SpecError(f"{paths[name].name}: points: every point needs a name")
        extra_keys = set(p) - {"name", "set", "variant"}
        if extra_keys:
            raise SpecError(f"{paths[name].name}: points.{p['name']}: unknown key {sorted(extra_keys)[0]!r}")
        flat = dict(p.get("set", {}))
        if "variant" in p:
            flat["variant"] = p["variant"]
        points.append((p["name"], flat))
    out = []
    from .catalogue import merge
    from .scene import build_scene
    from .sizes import check as check_size

    for label, flat in points:
        # "variant" (a grid key or a point's key) picks the base variant of a point
        variant = flat.get("variant", raw.get("variant"))
        ov = merge(_nest({k: v for k, v in flat.items() if k != "variant"}), extra, "")
        try:
            case = resolve_raw(base, base_path.name, variant, ov)
            check_size(case, base_path.name, allow_large)
            build_scene(case)
        except (SpecError, ValueError) as e:
            raise SpecError(f"sweep {name}, point {label}: {e}") from None
        out.append(Point(label, ov, flat, case))
    return raw, out


# set in a worker process of a local sweep by SIGTERM or SIGINT (_worker_init): the point
# running stops as `sphbench run` does, and a point not yet started is not started
_STOP_ASKED = False
NOT_RUN = "not run"


def _worker_init():
    """Start of a local sweep's worker process: SIGTERM and SIGINT only record the
    request, so that a worker between points, or building its scene, is not killed (a
    killed worker breaks the pool, and the pool then kills the others while they store
    their interrupted runs); the time loop takes over both signals while it runs."""
    def ask(signum, frame):
        global _STOP_ASKED
        _STOP_ASKED = True

    for s in (signal.SIGTERM, signal.SIGINT):
        signal.signal(s, ask)


def _stop_if_asked(fraction: float) -> None:
    """The run's progress callback in a worker: a stop asked for before the time loop
    took over the signals is passed on to the loop, which stores the interrupted run."""
    if _STOP_ASKED:
        os.kill(os.getpid(), signal.SIGTERM)


def _run_point(case, threads: int, force: bool, sweep: str = "", point: str = "", resume: bool = False):
    """Run one point in a worker process. ``case`` is the validated Case itself (pickled
    on the way, so every value arrives as it was), or its JSON. ``resume``: continue the
    point's interrupted run from its checkpoint, where it has one."""
    global _STOP_ASKED
    import numba

    from .runner import run_case
    from .spec import Case

    if _STOP_ASKED:
        return {"status": NOT_RUN, "path": "", "steps": -1, "wall_seconds": 0.0,
                "message": "not started: the sweep was stopped"}
    numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    if not isinstance(case, Case):  # a resolved case's dump: no `pairs` in it is Gray's form, as stored
        case = Case.model_validate_json(case, context={"stored": True})
    t0 = time.perf_counter()
    res = run_case(case, force=force, extra_attrs={"sweep": sweep, "sweep_point": point}, resume=resume,
                   progress=_stop_if_asked)
    if res.status == "interrupted":  # the time loop had the signal: no later point starts here
        _STOP_ASKED = True
    if res.reused:
        return {"status": "reused", "path": str(res.path), "steps": -1, "wall_seconds": 0.0, "message": ""}
    r = res.result
    return {"status": r.status, "path": str(r.path), "steps": r.steps, "wall_seconds": r.wall_seconds,
            "message": r.message, "elapsed": time.perf_counter() - t0}


def _run_point_shipped(case, threads: int, sweep: str = "", point: str = ""):
    """Run one point on a worker that need not share a filesystem with the caller: the run
    goes into a scratch folder, and its files come back as bytes (``files``) with the
    folder they belong in (``relpath``, ``<case>/<run-id>``), for store_shipped."""
    import tempfile

    import numba

    from .integrate import Simulation
    from .runner import run_id

    numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="sphbench-point-") as tmp:
        out = Path(tmp) / case.name / run_id(case)
        r = Simulation(case).run(out, extra_attrs={"sweep": sweep, "sweep_point": point})
        files = {f.name: f.read_bytes() for f in (out / "spec.toml", out / "run.nc") if f.is_file()}
    return {"status": r.status, "path": "", "steps": r.steps, "wall_seconds": r.wall_seconds, "message": r.message,
            "elapsed": time.perf_counter() - t0, "relpath": f"{case.name}/{run_id(case)}", "files": files}


def store_shipped(r: dict) -> dict:
    """Write the files of a shipped point into this machine's results folder, at the path
    a local run would have (``results/<case>/<run-id>/``), each through a temporary file
    and a rename. A run that did not complete does not replace a stored one: it goes
    beside it as ``run.rerun.nc``. Returns the row without the bytes, ``path`` set."""
    from . import store

    r = dict(r)
    files = r.pop("files", None) or {}
    rel = r.pop("relpath", "")
    if "run.nc" not in files:
        return r
    dest = store.results_root() / rel
    dest.mkdir(parents=True, exist_ok=True)
    names = {"spec.toml": "spec.toml", "run.nc": "run.nc"}
    if (dest / "run.nc").exists() and r["status"] != "complete":
        names = {"run.nc": "run.rerun.nc"}  # same run id, so the same spec.toml
    for key in ("spec.toml", "run.nc"):  # run.nc last: its presence marks a stored run
        if key in files and key in names:
            target = dest / names[key]
            tmp = target.with_name(target.name + f".tmp{os.getpid()}")
            with open(tmp, "wb") as f:
                f.write(files[key])
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, target)
    r["path"] = str(dest / names["run.nc"])
    return r


@contextmanager
def dask_executor(scheduler: str | None = None, workers: int | None = None):
    """A ``concurrent.futures`` executor on a Dask distributed cluster (the ``dask`` extra):
    the running scheduler at ``scheduler`` (``tcp://HOST:PORT``), or, when None, a local
    cluster of ``workers`` processes (default: the cores) of one thread each, started here
    and closed on exit. Use it with ``run_sweep(..., executor=ex, ship=True)``."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ImportError("the Dask scheduler needs the dask extra: pip install 'sphbench[dask]'") from None
    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(scheduler, timeout="30s")
    try:
        ex = client.get_executor(pure=False)
        n = len(client.scheduler_info().get("workers", {}))
        ex.description = f"Dask scheduler {client.scheduler.address} ({n} workers)"
        yield ex
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def point_failed(case: Case, status: str) -> bool:
    """Whether a point's outcome is a failure: not complete (or reused), unless it ended as
    its case expects (expect = "unstable")."""
    return status not in ("complete", "reused") and status != case.expect


class _SweepStop(SignalStop):
    """While entered (main thread, local process pool): SIGTERM and SIGINT are recorded and
    passed on to the pool's worker processes as SIGTERM, where the running points store
    their interrupted runs (_worker_init) and the points not started are not started."""

    def _handle(self, signum, frame):
        super()._handle(signum, frame)
        for child in multiprocessing.active_children():
            try:
                os.kill(child.pid, signal.SIGTERM)
            except (OSError, TypeError):  # gone already, or not started
                pass


def run_sweep(name: str, jobs: int | None = None, force: bool = False, extra_set=None,
              executor: Executor | None = None, echo=print, only: list[str] | None = None,
              failed: list | None = None, allow_large: bool = False, ship: bool = False,
              threads: int | None = None, resume: bool = False) -> Path:
    """Run the points (all, or those matching ``only``) and write the summary; the points that
    failed (point_failed) are appended to ``failed`` as (name, status, message).

    ``executor``: any ``concurrent.futures.Executor`` (default: a local process pool of
    ``jobs`` processes); a Dask cluster's is ``dask_executor``. ``ship``: the workers may
    not share this machine's filesystem: reuse of complete points is decided here, each
    point runs in a scratch folder on its worker and its files come back and are stored
    here (store_shipped), at the paths a local run uses. ``threads``: numba threads per
    point (default: the cores over ``jobs``).

    On the local pool, SIGTERM or SIGINT stops the sweep as `sphbench run` stops a run
    (_SweepStop): the finished points keep their runs, the running ones are stored as
    interrupted with their checkpoints, the others are not started (status ``not run``),
    and the summary holds them all. Run again, the sweep reuses the complete points and
    runs the others; ``resume`` continues the interrupted ones from their checkpoints."""
    if resume and (ship or executor is not None):
        raise ValueError("--resume: only for a sweep on local processes (a shipped point's checkpoint "
                         "stays on its worker)")
    raw, points = expand(name, extra_set, allow_large)
    every = points
    if only:  # run a subset of the (all validated) points: names matching any glob pattern
        from fnmatch import fnmatchcase

        points = [p for p in points if any(fnmatchcase(p.name, pat) for pat in only)]
        if not points:
            raise SpecError(f"sweep {name}: --points {' '.join(only)} matches no point")
    ncpu = os.cpu_count() or 1
    jobs = jobs or raw.get("jobs") or ncpu
    jobs = max(1, min(jobs, len(points)))
    threads = threads or max(1, ncpu // jobs)
    where = f"{jobs} processes" if executor is None else getattr(executor, "description", type(executor).__name__)
    echo(f"sweep {name}: {len(points)} points validated; {where} x {threads} threads")
    own = executor is None
    # spawned, not forked: a fork of a process whose numba threads already ran (OpenMP)
    # is terminated at once, and every point would fail
    ex = executor or ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"),
                                         initializer=_worker_init)
    results = {}
    stop = _SweepStop() if own else None
    try:
        if stop is not None:
            stop.__enter__()
        if ship:
            from .runner import existing

            for p in points:  # reuse is decided where the results are stored
                q = None if force else existing(p.case)
                if q is not None:
                    results[p.name] = {"status": "reused", "path": str(q), "steps": -1, "wall_seconds": 0.0,
                                       "message": ""}
                    echo(f"  {p.name}: reused (0.0 s) {q}")
            futs = {ex.submit(_run_point_shipped, p.case, threads, name, p.name): p
                    for p in points if p.name not in results}
        else:
            futs = {ex.submit(_run_point, p.case, threads, force, name, p.name, resume): p for p in points}
        from concurrent.futures import CancelledError, as_completed

        cancelled = False
        for f in as_completed(futs):
            p = futs[f]
            if stop is not None and stop.signal and not cancelled:  # the points not yet sent to a worker
                cancelled = True
                for g in futs:
                    g.cancel()
            try:
                r = f.result()
                if ship:
                    r = store_shipped(r)
            except CancelledError:
                r = {"status": NOT_RUN, "path": "", "steps": -1, "wall_seconds": 0.0,
                     "message": "not started: the sweep was stopped"}
            except Exception as e:  # keep the other points going; record the failure
                r = {"status": "failed", "path": "", "steps": -1, "wall_seconds": 0.0,
                     "message": f"{type(e).__name__}: {e}".replace("\n", " ")}
            results[p.name] = r
            if r["status"] == NOT_RUN:
                continue
            bad = point_failed(p.case, r["status"])
            echo(f"  {p.name}: {r['status']} ({r['wall_seconds']:.1f} s) {r['path']}"
                 + (f": {r['message']}" if r["message"] and r["status"] not in ("complete", "reused") else ""))
            if bad and failed is not None:
                failed.append((p.name, r["status"], r["message"]))
    finally:
        if own:
            ex.shutdown()
        if stop is not None:
            stop.__exit__()
    if stop is not None and stop.signal:
        counts = {}
        for r in results.values():
            counts[r["status"]] = counts.get(r["status"], 0) + 1
        echo(f"sweep {name}: stopped ({stop.name}): "
             + ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
             + "; the same command runs the rest (with --resume the interrupted points continue)")
        if failed is not None:
            failed.extend((n, NOT_RUN, r["message"]) for n, r in results.items() if r["status"] == NOT_RUN)
    if only:  # the summary keeps the rows of the points not run this time
        results = {**_previous_rows(name, [p.name for p in every if p.name not in results]), **results}
        points = [p for p in every if p.name in results]
    return write_summary(name, raw, points, results)


def _previous_rows(name: str, wanted: list[str]) -> dict:
    """Rows of the sweep's stored summary for these points (those it has)."""
    from . import store

    path = store.results_root() / "sweeps" / name / "summary.nc"
    if not path.exists():
        return {}
    old = store.read(path)
    have = [str(p) for p in old.point.values]
    out = {}
    for n in wanted:
        if n in have:
            k = have.index(n)
            out[n] = {"status": str(old.status.values[k]), "path": str(old.run_path.values[k]),
                      "steps": int(old.steps.values[k]), "wall_seconds": float(old.wall_seconds.values[k]),
                      "message": str(old.message.values[k])}
    return out


def write_summary(name, raw, points, results) -> Path:
    import xarray as xr

    from . import store

    names = [p.name for p in points]
    ds = xr.Dataset(coords={"point": names})
    ds["status"] = ("point", [results[n]["status"] for n in names])
    ds["run_path"] = ("point", [results[n]["path"] for n in names])
    ds["steps"] = ("point", np.array([results[n]["steps"] for n in names], np.int64))
    ds["wall_seconds"] = ("point", np.array([results[n]["wall_seconds"] for n in names]))
    ds["message"] = ("point", [results[n]["message"] for n in names])
    keys = sorted({k for p in points for k in p.params})
    for k in keys:
        vals = [p.params.get(k) for p in points]
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
            ds[f"param:{k}"] = ("point", np.array(vals, float))
        else:
            ds[f"param:{k}"] = ("point", [str(v) for v in vals])
    ds.attrs.update(sweep=name, case=raw["case"], variant=raw.get("variant", ""), description=raw.get("description", ""))
    path = store.results_root() / "sweeps" / name / "summary.nc"
    store.write(ds, path)
    return path
