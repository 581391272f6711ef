"""Run cases by name: variants, run ids, reuse of complete results, progress."""
from __future__ import annotations

import functools
import os
from pathlib import Path
from typing import Callable

from . import store
from .catalogue import load_all, spec_hash
from .integrate import RunResult, Simulation
from .spec import Case


def run_id(case: Case) -> str:
    return f"{case.variant or 'base'}-{spec_hash(case)[:10]}"


def stored_spec_hash(path: Path) -> str | None:
    """The spec hash of a stored run's spec, read back with the current spec models
    (None when they reject it): a field added later with a default that leaves
    behaviour as it was does not change it."""
    try:
        return _rehash(store.run_attrs(path)["spec"])
    except Exception:  # noqa: BLE001 - a spec the current models reject matches nothing
        return None


@functools.lru_cache(maxsize=4096)
def _rehash(spec_text: str) -> str:
    import tomllib

    from .catalogue import resolve_raw

    return spec_hash(resolve_raw(tomllib.loads(spec_text), "run.nc"))


def existing(case: Case) -> Path | None:
    """A complete run of exactly this spec made by the current engine, if any: the
    run folder of its id, or else a run of the same variant whose stored spec has
    the same hash (stored_spec_hash)."""
    from .stack import GENERATOR_VERSION

    def current(p):
        a = store.run_attrs(p)
        return a.get("status") == "complete" and str(a.get("engine_version")) == GENERATOR_VERSION

    p = store.run_dir(case.name, run_id(case)) / "run.nc"
    if p.exists() and current(p):
        return p
    want = spec_hash(case)
    for q in reversed(store.runs(case.name, case.variant)):
        if q != p and current(q) and stored_spec_hash(q) == want:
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
