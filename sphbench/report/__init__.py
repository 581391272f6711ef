"""The report registry: each report, the cases and sweeps it reads, the model of its settings.

A report turns the stored runs of a case (as the catalogue specifies it now: see
sphbench/runs.py for which stored runs count) into ``reports/<name>.pdf`` and
``reports/<name>.json``. ``sphbench report NAME`` runs one; ``sphbench report`` with no
argument runs every registered report that has runs to read (:func:`with_data`). A case
that no report reads (one of a catalogue folder of one's own, or a case file) gets the
overview of its runs instead (report/overview.py: energy, momentum, the conditions'
forces, the particles).

How to add a report
-------------------
Write a module ``sphbench/report/<family>.py`` (for a large family, split the work into
``<family>_analysis.py`` (one run -> measures), ``<family>_summary.py`` (measures of
all runs -> the JSON dict) and ``<family>_figures.py`` (one function per PDF page); the
module itself then only registers and wires them). In it::

    from pydantic import BaseModel, ConfigDict

    from ..runs import catalogue_runs   # or .inputs: specified_runs, sweep_runs
    from . import register
    from .common import pdf_pages, save_page, write_json

    class Settings(BaseModel):          # the case's [report] table
        model_config = ConfigDict(extra="forbid")
        plate_size: list[float] | None = None

    @register("my_case", settings=Settings)                      # reads runs of my_case
    # @register("my_summary", settings=Settings, cases=["a"], sweeps=["a_sweep"])
    def report(name: str, out_dir):
        runs = catalogue_runs(name)     # variant -> dataset
        ...                             # with pdf_pages(pdf) as pages: save_page(pages, a_page(...))
        return pdf_path, json_path

Nothing else to edit: the registry finds every module of this package. ``cases``
(default: the report's own name) and ``sweeps`` name the runs it reads, so that a
report is run by ``sphbench report`` only when one of them has a stored run. Before a
report runs, the ``[report]`` table of every catalogue variant of those cases is
validated against ``settings`` (an unknown key or a value of the wrong type is one
error line naming ``<case>.toml: [variants.V.]report.FIELD``). Shared output helpers
(JSON-safe values, the PDF, the common end of a page) are in ``report/common.py``.
"""
from __future__ import annotations

import importlib
import pkgutil
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from pydantic import BaseModel, ValidationError

# modules of this package that are helpers, not reports
_HELPERS = {"common", "inputs", "overview"}


@dataclass(frozen=True)
class Entry:
    """One registered report."""

    name: str
    run: Callable
    settings: type[BaseModel]
    cases: tuple[str, ...]
    sweeps: tuple[str, ...] = field(default=())

    @property
    def module(self) -> str:
        return self.run.__module__


_REGISTRY: dict[str, Entry] = {}


def register(*names: str, settings: type[BaseModel], cases=None, sweeps=()):
    """Register ``fn(name, out_dir) -> (pdf, json)`` as the report of each of ``names``.
    ``cases``: the cases whose runs it reads (default: the report's own name);
    ``sweeps``: the catalogue sweeps it reads; ``settings``: the model of the
    ``[report]`` table of those cases."""

    def deco(fn):
        for n in names:
            if n in _REGISTRY and _REGISTRY[n].run.__module__ != fn.__module__:
                raise ValueError(f"report {n!r} registered twice ({_REGISTRY[n].module}, {fn.__module__})")
            _REGISTRY[n] = Entry(n, fn, settings, (n,) if cases is None else tuple(cases), tuple(sweeps))
        return fn

    return deco


def _discover() -> None:
    for m in pkgutil.iter_modules(__path__):
        if m.name not in _HELPERS and not m.name.startswith("_"):
            importlib.import_module(f"{__name__}.{m.name}")


def reports() -> dict[str, Entry]:
    """Every registered report, by name (in the order of their modules)."""
    _discover()
    return dict(_REGISTRY)


def check_settings(entry: Entry, case, source: str) -> None:
    """Check one resolved case's ``[report]`` table against a report's settings model: a
    ValueError naming ``<source>: [variants.V.]report.FIELD`` otherwise."""
    try:
        entry.settings.model_validate(case.report)
    except ValidationError as e:
        err = e.errors()[0]
        where = ".".join(str(p) for p in err["loc"])
        var = f"variants.{case.variant}." if case.variant else ""
        raise ValueError(f"{source}: {var}report.{where}: {err['msg']}") from None


def validate_settings(entry: Entry) -> None:
    """Check the ``[report]`` table of every catalogue variant of the cases a report reads."""
    from ..catalogue import case_paths, load_all

    known = case_paths()
    for name in entry.cases:
        if name in known:
            for c in load_all(name):
                check_settings(entry, c, known[name].name)


def with_data() -> list[str]:
    """The registered reports with a stored run of a case they read, or a sweep summary;
    then the catalogues' cases that no report reads and that have a stored run (each gets
    its overview, report/overview.py)."""
    from .. import store
    from ..catalogue import case_paths
    from ..runs import has_runs

    out = []
    regs = reports()
    for name, e in regs.items():
        sweeps = [store.results_root() / "sweeps" / s / "summary.nc" for s in e.sweeps]
        if has_runs(e.cases) or any(p.exists() for p in sweeps):
            out.append(name)
    read = {c for e in regs.values() for c in e.cases}
    out += [c for c in case_paths() if c not in read and c not in regs and has_runs([c])]
    return out


def report_case(name: str, out_dir: Path):
    """Run the report ``name`` into ``out_dir``: (pdf path, json path). A case (a name in
    the catalogues, or a case file) that no report reads gets the overview
    (report/overview.py) of its stored runs."""
    regs = reports()
    if name not in regs:
        return _overview(name, regs, Path(out_dir))
    entry = regs[name]
    validate_settings(entry)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return entry.run(name, out_dir)


def _overview(name: str, regs: dict, out_dir: Path):
    """The overview report of a case with no report of its own: energy, momentum, the
    conditions' forces and the particles of each of its stored runs."""
    from ..catalogue import SpecError, find_case, load_all
    from ..runs import catalogue_runs
    from . import overview

    try:
        find_case(name)
    except SpecError:
        raise ValueError(f"no report or case {name!r} (reports: {', '.join(regs)}; a case of your own: its "
                         f"name with sphbench --catalogue FOLDER, or its file, sphbench report FILE.toml)") from None
    case_name = load_all(name)[0].name
    runs = catalogue_runs(name)
    if not runs:
        raise FileNotFoundError(f"no stored run of {case_name!r} to report: run it first (sphbench run "
                                f"{'--spec ' + name if name.endswith('.toml') else name})")
    print(f"{case_name}: no report of its own; writing its overview (energy, momentum, the conditions' "
          f"forces, the particles)", file=sys.stderr)
    out_dir.mkdir(parents=True, exist_ok=True)
    return overview.report(case_name, out_dir, runs)
