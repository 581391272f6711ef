"""Run cases by name: variants, run ids, reuse of complete results, progress."""
from __future__ import annotations

import os
from pathlib import Path
from typing import Callable

from . import store
from .catalogue import load_all, spec_hash
from .integrate import RunResult, Simulation
from .spec import Case


def run_id(case: Case) -> str:
    return f"{case.variant or 'base'}-{spec_hash(case)[:10]}"


def existing(case: Case) -> Path | None:
    """A complete run of exactly this spec made by the current engine, if any: the
    run folder of its id, or else a run of the same variant whose stored spec, read
    with the current models, has the same hash (a run made before a spec field was
    added with a default that leaves behaviour as it was)."""
    import tomllib

    import xarray as xr

    from .catalogue import resolve_raw
    from .stack import GENERATOR_VERSION

    want = spec_hash(case)

    def ok(p, rehash):
        with xr.open_dataset(p, engine="h5netcdf") as ds:
            if ds.attrs.get("status") != "complete" or str(ds.attrs.get("engine_version")) != GENERATOR_VERSION:
                return False
            if not rehash:
                return True
            try:
                return spec_hash(resolve_raw(tomllib.loads(ds.attrs["spec"]), str(p))) == want
            except Exception:  # noqa: BLE001 - a spec the current models reject is not this one
                return False

    p = store.run_dir(case.name, run_id(case)) / "run.nc"
    if p.exists() and ok(p, False):
        return p
    for q in reversed(store.runs(case.name, case.variant)):
        if q != p and ok(q, True):
            return q
    return None


def run_case(case: Case, force: bool = False, progress: Callable[[float], None] | None = None,
             save: bool = True, extra_attrs: dict | None = None) -> RunResult | Path:
    """Run one resolved case; returns the path of an existing complete run with the
    same spec hash instead, unless ``force``."""
    if save and not force:
        p = existing(case)
        if p is not None:
            return p
    sim = Simulation(case)
    out = store.run_dir(case.name, run_id(case)) if save else None
    return sim.run(out, progress=progress, extra_attrs=extra_attrs)


def set_threads(threads: int | None) -> None:
    if threads:
        import numba

        numba.set_num_threads(threads)


def cases_for(name: str, variant: str | None, overrides: dict | None) -> list[Case]:
    return load_all(name, variant, overrides)


def default_threads() -> int:
    return int(os.environ.get("NUMBA_NUM_THREADS", os.cpu_count() or 1))
