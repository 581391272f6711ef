"""Run resolved cases: a stored run that counts is reused (runs.reusable), else the case runs and is stored."""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from . import store
from .catalogue import load_all
from .integrate import RunResult, Simulation
from .runs import reusable, run_id
from .spec import Case


def existing(case: Case) -> Path | None:
    """A stored run that may be taken instead of running ``case`` (runs.reusable:
    complete, same spec, current engine)."""
    return reusable(case)


@dataclass(frozen=True)
class Outcome:
    """What ``run_case`` did: the stored run's path (None when not saved), whether an
    existing run was reused instead of running, and the run's result when it ran."""

    path: Path | None
    reused: bool
    result: RunResult | None = None

    @property
    def status(self) -> str:
        return "complete" if self.result is None else self.result.status

    @property
    def message(self) -> str:
        return "reused" if self.result is None else self.result.message

    @property
    def dataset(self):
        """The run's dataset: the one in memory when it ran unsaved, else read from its file."""
        if self.result is not None and self.result.dataset is not None:
            return self.result.dataset
        return None if self.path is None else store.read(self.path)


def run_case(case: Case, force: bool = False, progress: Callable[[float], None] | None = None,
             save: bool = True, extra_attrs: dict | None = None, resume: bool = False) -> Outcome:
    """Run one resolved case, or (unless ``force``) reuse a stored run that counts
    for it (runs.reusable: never one of an older engine). ``resume``: continue the
    interrupted run of this spec from its checkpoint, if it has one (Simulation.run)."""
    if save and not force:
        p = existing(case)
        if p is not None:
            return Outcome(p, True)
    sim = Simulation(case)
    out = store.run_dir(case.name, run_id(case)) if save else None
    res = sim.run(out, progress=progress, extra_attrs=extra_attrs, resume=resume)
    return Outcome(res.path, False, res)


def set_threads(threads: int | None) -> None:
    if threads:
        import numba

        numba.set_num_threads(threads)


def cases_for(name: str, variant: str | None, overrides: dict | None) -> list[Case]:
    return load_all(name, variant, overrides)


def default_threads() -> int:
    return int(os.environ.get("NUMBA_NUM_THREADS", os.cpu_count() or 1))
