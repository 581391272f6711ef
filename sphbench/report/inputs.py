"""The runs a report reads: the specs of a case's catalogue variants and sweep points.

sphbench/runs.py decides which stored runs count for them."""
from __future__ import annotations

import sys

from .. import runs
from ..catalogue import SpecError, read_toml, spec_hash
from ..sweep import expand, sweep_paths

_WARNED: set = set()


def _points(sweep: str, extra_set: list[str] | None) -> list:
    """The sweep's resolved points; none, with one warning line, when they no longer resolve
    against the case as the catalogue has it now (a case of one's own, edited from the
    built-in one, without the variant a built-in sweep names): the report then leaves the
    sweep's figures out, as for a sweep not run."""
    try:
        return expand(sweep, extra_set)[1]
    except SpecError as e:
        if sweep not in _WARNED:
            _WARNED.add(sweep)
            print(f"warning: report: sweep {sweep} does not resolve against its case as it is now ({e}): "
                  f"its figures are left out", file=sys.stderr)
        return []


def sweep_cases(name: str, extra_set: list[str] | None = None) -> list:
    """The resolved points of every catalogue sweep of case ``name`` (each with the
    overrides ``extra_set`` applied to every point)."""
    cases = []
    for sweep, path in sorted(sweep_paths().items()):
        if read_toml(path).get("case") != name:
            continue
        cases += [p.case for p in _points(sweep, extra_set)]
    return cases


def specified_cases(name: str, sweeps: bool = True) -> list:
    """The case's catalogue variants and (with ``sweeps``) the points of its catalogue sweeps."""
    from ..catalogue import load_all

    return list(load_all(name)) + (sweep_cases(name) if sweeps else [])


def specified_runs(name: str, sweeps: bool = True) -> list:
    """Datasets of the runs of the case's catalogue variants and (with ``sweeps``) of its
    sweep points, as runs.specified_runs selects them (oldest first)."""
    return runs.specified_runs(name, sweep_cases(name) if sweeps else ())


def sweep_runs(sweep: str, extra_set: list[str] | None = None, statuses=runs.REPORT_STATUSES) -> list:
    """(point name, dataset) of every point of a sweep whose spec has a run that counts
    for a report (runs.reported), in the sweep's order."""
    points = _points(sweep, extra_set)
    cur = runs.reported([p.case for p in points], statuses)
    out = [(p.name, cur[spec_hash(p.case)]) for p in points if spec_hash(p.case) in cur]
    runs.warn_engine(f"sweep {sweep}", dict(out))
    return out
