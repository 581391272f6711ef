"""Shared output helpers of the reports: JSON-safe values, the JSON file, the PDF, the end of a page."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np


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


def save_page(pages, fig) -> None:
    """Save a page's figure to the PDF and close it (nothing for None: a page with nothing to draw)."""
    if fig is None:
        return
    import matplotlib.pyplot as plt

    pages.savefig(fig)
    plt.close(fig)


def finish(fig, axes, xlabel: str, title: str, fontsize: int = 9):
    """The common end of a page of line plots: x label, grid and legend on each axes,
    a title, tight layout; returns the figure."""
    for a in np.atleast_1d(axes).ravel():
        a.set_xlabel(xlabel)
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.suptitle(title, fontsize=fontsize)
    fig.tight_layout()
    return fig


def finish_page(pages, fig, axes, xlabel: str, title: str, fontsize: int = 9) -> None:
    """finish, then the page saved to the PDF and closed."""
    save_page(pages, finish(fig, axes, xlabel, title, fontsize))
