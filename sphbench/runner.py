"""Run resolved cases: reuse a stored run that counts (runs.reusable), else run and store."""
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


def set_threads(threads: int | None) -> int:
    """Use ``threads`` numba threads, or (None) the :func:`default_threads`; returns the count."""
    import numba

    n = threads or default_threads()
    numba.set_num_threads(n)
    return n


def cases_for(name: str, variant: str | None, overrides: dict | None) -> list[Case]:
    return load_all(name, variant, overrides)


def default_threads() -> int:
    """The cores this process may use that no other process is busy on, at least 1.

    Every parallel region of the step waits for its slowest thread, and a thread that
    shares a core with another busy process runs at its share of that core; the cores
    no one else uses are the ones a run can count on. (With libgomp's default spin
    count a waiting thread also took the other's time slice and 2 threads ran 10 to 20
    times slower than 1; ``import sphbench`` makes it sleep at once, see sphbench/__init__.py
    and benchmarks/README.md, "under_load.py".) The busy cores are the processes the
    kernel counts as runnable (/proc/loadavg), less this one, as the median of five
    readings 20 ms apart, taken once at start; results do not depend on the thread count."""
    import numba

    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    cores = min(cores, numba.config.NUMBA_NUM_THREADS)
    return max(1, min(cores, cores - other_busy()))


def other_busy(samples: int = 5, gap: float = 0.02) -> int:
    """Runnable processes other than this one (median of ``samples`` readings of
    /proc/loadavg's running count; 0 where there is no /proc)."""
    import statistics
    import time

    counts = []
    for k in range(samples):
        try:
            with open("/proc/loadavg") as f:
                counts.append(int(f.read().split()[3].split("/")[0]) - 1)
        except (OSError, ValueError, IndexError):
            return 0
        if k + 1 < samples:
            time.sleep(gap)
    return max(0, int(statistics.median(counts)))
