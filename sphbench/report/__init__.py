"""Report stage: one module per case family, each turning the stored runs of a case,
as the catalogue specifies it now (catalogue_runs, specified_runs), into
``reports/<case>.pdf`` and ``reports/<case>.json``.

A report module exposes ``report(case_name, out_dir) -> (pdf_path, json_path)``
and registers itself in :data:`REPORTS`."""
from __future__ import annotations

import importlib
import json
import math
from pathlib import Path

import numpy as np

# case name -> module (under sphbench.report) that reports it
REPORTS = {
    "plate_hole": "plate_hole",
    # issue 7: speed against error (reads the plate_hole_resolution sweep)
    "speed_error": "speed_error",
    # issue 5: non-linear materials
    "waisted_damage": "damage",
    "grady_kipp_hole": "damage",
    "hard_precipitate": "fracture",
    "fibre_composite": "fracture",
    "indentation": "indentation",
    # issue 4: conservation and stability
    "linear_momentum": "collisions",
    "angular_momentum": "rotation",
    "rubber_rings": "rings",
    # issue 3: contact and friction
    "wall_bounce": "contact",
    "penalty_bounce": "contact",
    "friction": "contact",
    "rolling": "contact",
    "sliding_block": "contact",
    # issue 6: buckling struts
    "buckling": "buckling",
}


def report_case(name: str, out_dir: Path):
    if name not in REPORTS:
        raise ValueError(f"no report for case {name!r} (reports: {', '.join(REPORTS)})")
    mod = importlib.import_module(f"sphbench.report.{REPORTS[name]}")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return mod.report(name, out_dir)


def case_of(ds):
    """The resolved case a stored run was made with (its spec attribute, validated)."""
    import tomllib

    from ..catalogue import resolve_raw

    return resolve_raw(tomllib.loads(ds.attrs["spec"]), "run.nc")


def current_runs(cases) -> dict:
    """The stored runs of these resolved cases as they are specified now, that ran to
    their end or stopped unstable (an unstable run keeps its frames up to the trouble
    and is reported as such): spec hash -> dataset, the newest run of each spec.

    A stored run matches when its own spec, read back with the current spec models,
    has the case's spec hash: a field added to the models later with a default (that
    leaves behaviour as it was) does not orphan the runs made before it; a run of an
    older or different setting (an experiment with ``--set``) does not match."""
    from .. import store
    from ..catalogue import spec_hash
    from ..runner import stored_spec_hash

    want = {spec_hash(c) for c in cases}
    out = {}
    for name in sorted({c.name for c in cases}):
        for p in store.runs(name, status=None):  # oldest first: a newer run replaces an older
            if store.run_attrs(p).get("status") not in ("complete", "unstable"):
                continue
            h = stored_spec_hash(p)
            if h in want:
                out[h] = store.read(p)
    return out


def sweep_cases(name: str) -> list:
    """The resolved points of every catalogue sweep of case ``name``."""
    from ..sweep import expand, sweep_paths

    from ..catalogue import read_toml

    cases = []
    for sweep, path in sorted(sweep_paths().items()):
        if read_toml(path).get("case") != name:
            continue
        cases += [p.case for p in expand(sweep)[1]]
    return cases


def warn_engine(name: str, runs: dict) -> None:
    """Warn (stderr) about runs made by an older engine."""
    import sys

    from ..stack import GENERATOR_VERSION

    for key, ds in runs.items():
        if str(ds.attrs.get("engine_version")) != GENERATOR_VERSION:
            print(f"warning: {name}/{key}: this run was made by an older engine (version "
                  f"{ds.attrs.get('engine_version', '1')}, now {GENERATOR_VERSION}); rerun it",
                  file=sys.stderr)


def _stand_in(name: str, variant, key: str):
    """The latest complete non-sweep run of a variant, with a warning that it is not
    the catalogue's setting (None when there is none)."""
    import sys

    from .. import store

    for q in reversed(store.runs(name, variant)):
        ds = store.read(q)
        if not ds.attrs.get("sweep"):
            print(f"warning: {name}/{key}: no run of the catalogue's spec; reporting {q.parent.name}, "
                  f"run with other settings (`sphbench run {name}"
                  f"{'' if variant is None else ' --variant ' + variant}` makes the catalogue's)",
                  file=sys.stderr)
            return ds
    return None


def specified_runs(name: str, sweeps: bool = True) -> list:
    """Runs of the case's catalogue variants and (with ``sweeps``) of the points of its
    catalogue sweeps, each exactly as specified now (current_runs): a list of
    datasets, oldest first. Experiments run with ``--set`` are left out, except that
    a catalogue variant with no run of its own (and no sweep point of it) is stood in
    for by its latest non-sweep run, with a warning."""
    from ..catalogue import load_all

    variants = list(load_all(name))
    runs = current_runs(variants + (sweep_cases(name) if sweeps else []))
    have = {ds.attrs.get("variant") or None for ds in runs.values()}
    out = list(runs.values())
    for case in variants:
        if case.variant not in have:
            ds = _stand_in(case.name, case.variant, case.variant or "base")
            if ds is not None:
                out.append(ds)
    warn_engine(name, {f"{ds.attrs.get('variant') or 'base'} ({ds.attrs.get('spec_hash', '')[:10]})": ds
                       for ds in out})
    return out


def catalogue_runs(name: str) -> dict:
    """The stored run of each catalogue variant of a case: variant name -> dataset.

    The run of the variant exactly as the catalogue specifies it now (current_runs)
    comes first; failing that, the latest complete run of that variant made by
    `sphbench run` (with --set, say), never a sweep point, with a warning that it is
    not the catalogue's setting. Variants never run are absent."""
    from ..catalogue import load_all, spec_hash

    out = {}
    cases = list(load_all(name))
    cur = current_runs(cases)
    for case in cases:
        key = case.variant or "base"
        h = spec_hash(case)
        if h in cur:
            out[key] = cur[h]
            continue
        ds = _stand_in(case.name, case.variant, key)
        if ds is not None:
            out[key] = ds
    warn_engine(name, out)
    return out


def clean(obj):
    """JSON-safe copy: numpy scalars/arrays to Python, non-finite floats to None."""
    if isinstance(obj, dict):
        return {str(k): clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return clean(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return f if math.isfinite(f) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def write_json(path: Path, data: dict) -> Path:
    path.write_text(json.dumps(clean(data), indent=2) + "\n")
    return path


def pdf_pages(path: Path):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.backends.backend_pdf import PdfPages

    return PdfPages(path)


def finish_page(pages, fig, axes, xlabel: str, title: str, fontsize: int = 9) -> None:
    """The common end of a page of line plots: x label, grid and legend on each axes,
    a title, tight layout, saved to the PDF and closed."""
    import matplotlib.pyplot as plt

    for a in np.atleast_1d(axes).ravel():
        a.set_xlabel(xlabel)
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.suptitle(title, fontsize=fontsize)
    fig.tight_layout()
    pages.savefig(fig)
    plt.close(fig)
