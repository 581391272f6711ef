"""The Python API for notebooks and scripts: run a catalogue case, open a stored run.

    import sphbench
    ds = sphbench.run("plate_hole", variant="corrected", overrides={"spacing": 2.0})
    ds.stress.sel(i="y", j="y").isel(time=-1).plot()      # labels come from the dataset
    ds = sphbench.open_run("results/plate_hole/corrected-0123456789/run.nc")

Runs are stored exactly as ``sphbench run`` stores them (``results/<case>/<run-id>/``
under ``$SPHBENCH_RESULTS`` or ``./results``), and a complete run of the same spec is
reused rather than run again.
"""
from __future__ import annotations

from pathlib import Path

import xarray as xr

from . import store
from .catalogue import load_all, parse_set


def open_run(path: str | Path) -> xr.Dataset:
    """A stored run as an in-memory ``xarray.Dataset``.

    ``path`` is a ``run.nc`` file or its run folder. Every variable and coordinate has
    ``long_name`` and ``units`` (case units, see the ``units_convention`` attribute);
    ``body_names`` and ``condition_names`` are lists. Raises FileNotFoundError when
    there is no run there."""
    p = Path(path)
    if p.is_dir():
        p = p / "run.nc"
    if not p.is_file():
        raise FileNotFoundError(f"no run at {path} (expected a run.nc file or a folder holding one)")
    return store.read(p)


def find_run(run: str | Path, variant: str | None = None) -> Path:
    """The ``run.nc`` that ``run`` names: a ``run.nc`` file, a run folder, or a case name
    (its newest complete run; of ``variant`` when given). Raises FileNotFoundError."""
    p = Path(run)
    if p.is_dir() and (p / "run.nc").is_file():
        return p / "run.nc"
    if p.is_file():
        return p
    if p.suffix or len(p.parts) > 1:
        raise FileNotFoundError(f"run: no run at {run} (expected a run.nc file or a folder holding one)")
    latest = store.latest(str(run), variant if variant is not None else "*")
    if latest is None:
        which = f" (variant {variant})" if variant else ""
        raise FileNotFoundError(f"run: no complete run of case {run!r}{which} under {store.results_root()} "
                                f"(run it first: sphbench run {run})")
    return latest


def run(case: str, variant: str | None = None, overrides: dict | None = None, set: list[str] | None = None,
        force: bool = False, threads: int | None = None, save: bool = True) -> xr.Dataset:
    """Run one catalogue case (or a TOML file's case) and return its dataset.

    case       a catalogue name (``sphbench list``) or a path to a ``.toml`` case file
    variant    the variant to run; a case with variants needs one (``sphbench show CASE``
               lists them), a case without variants takes None
    overrides  nested dict applied over the spec, e.g. ``{"spacing": 2.0,
               "time": {"t_end": 100.0}}`` (the rules of ``--set``: tables merge, lists
               of named tables are addressed by name)
    set        the same as ``--set`` strings: ``["time.t_end=100", "output.frames=10"]``
               (applied after ``overrides``)
    force      run again even if a complete run with this spec is stored
    threads    numba threads (default: all cores)
    save       store the run (default); False runs in memory only

    Returns the run's dataset (``open_run`` of the stored file when an identical complete
    run already exists). A run that ends unstable still returns its frames; its
    ``status`` attribute says so. Raises ``sphbench.SpecError`` (one line per problem,
    naming the field) on a bad spec or an unknown case or variant.
    """
    from .catalogue import SpecError, merge
    from .runner import run_case, set_threads

    ov = dict(overrides or {})
    if set:
        ov = merge(ov, parse_set(list(set)), "")
    cases = load_all(str(case), variant, ov or None)
    if len(cases) > 1:
        names = ", ".join(c.variant for c in cases)
        raise SpecError(f"variant: case {cases[0].name!r} has variants ({names}); pass variant=")
    set_threads(threads)
    res = run_case(cases[0], force=force, save=save)  # runner.Outcome: reused or ran
    return open_run(res.path) if save else res.dataset
