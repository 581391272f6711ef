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

from ..runs import catalogue_runs, case_of, reported as current_runs, specified_runs, sweep_cases, warn_engine  # noqa: F401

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
