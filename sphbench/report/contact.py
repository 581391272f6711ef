"""The contact reports (thesis Ch. 3.3 and 4): the runs each reads, its JSON and the order of its pages.

Ball bounces (A.2 wall_bounce, A.6
penalty_bounce), friction and rolling (A.7 friction, A.8 rolling) and the sliding
slab against Coulomb's law (sliding_block). This module registers them and wires each:
one run is measured in contact_analysis.py, the series and JSON are in contact_summary.py,
the PDF pages in contact_figures.py; contact_analysis.py lists the measures of each run.
"""
from __future__ import annotations

from pydantic import BaseModel, ConfigDict

from ..catalogue import resolve
from ..runs import case_of, catalogue_runs
from . import contact_figures as pages_of
from . import register
from .common import pdf_pages, save_page, write_json
from .contact_analysis import analyse_bounce, analyse_slide, differences, label
from .contact_summary import (bounce_summary, friction_series, friction_summary, no_interaction_runs,
                              sliding_series, sliding_summary, xsph_eps_summary)
from .inputs import specified_runs, sweep_runs

# the sweep of XSPH eps a bounce report reads beside its variants
XSPH_SWEEPS = {"wall_bounce": "xsph_eps"}


def _runs(name):
    """Runs of the case's catalogue variants and of its sweeps' points, as specified
    now (inputs.specified_runs), oldest first."""
    runs = specified_runs(name)
    if not runs:
        raise FileNotFoundError(f"no complete run of {name}: run `sphbench run {name}` first")
    return runs


def _variants(name):
    """variant -> the run of the catalogue's spec (runs.catalogue_runs)."""
    out = catalogue_runs(name)
    if not out:
        raise FileNotFoundError(f"no complete run of {name}: run `sphbench run {name}` first")
    return out


def report_bounce(name: str, out_dir):
    """wall_bounce (A.2) and penalty_bounce (A.6): every catalogue variant, and the
    points of the case's XSPH eps sweep that have runs (XSPH_SWEEPS)."""
    res = {v: analyse_bounce(ds) for v, ds in _variants(name).items()}
    sweep = XSPH_SWEEPS.get(name)
    pts = sorted((analyse_bounce(ds) for _, ds in sweep_runs(sweep)), key=lambda r: r["xsph"]) if sweep else []
    pdf = out_dir / f"{name}.pdf"
    title = {"wall_bounce": "A.2 ball against a fixed wall, kernel interaction (Fig 3.5)",
             "penalty_bounce": "A.6 ball against a fixed wall: kernel against penalty contact (Fig 4.7)"}.get(name, name)
    with pdf_pages(pdf) as pages:
        save_page(pages, pages_of.bounce_traces_page(res, title))
        save_page(pages, pages_of.bounce_maps_page(res))
        save_page(pages, pages_of.penalty_stiffness_page(res))
        save_page(pages, pages_of.xsph_eps_page(pts))
        if pts:
            save_page(pages, pages_of.bounce_maps_page({f"eps {r['xsph']:g}": r for r in pts}))
    summary = bounce_summary(name, res)
    if pts:
        summary.update(xsph_eps_summary(pts))
    js = write_json(out_dir / f"{name}.json", summary)
    return pdf, js


def report_friction(name: str, out_dir):
    """friction (A.7) and rolling (A.8): every complete run, grouped by variant and mu."""
    runs = {}
    for ds in _runs(name):
        r = analyse_slide(ds)
        runs[(r["variant"], r["mode"], r["mu"])] = r  # latest wins
    res = {label(r): r for r in runs.values()}
    short, long, kern = friction_series(name, res)
    none = no_interaction_runs(res)
    pdf = out_dir / f"{name}.pdf"
    with pdf_pages(pdf) as pages:
        save_page(pages, pages_of.mean_velocity_page(name, short, long, kern, none))
        if short:
            save_page(pages, pages_of.slide_traces_page(f"{name}, Appendix values: velocity and slip (thesis Fig 4.11)",
                                                        {label(r): r for r in short + kern}))
        if long:
            save_page(pages, pages_of.slide_traces_page(f"{name}, resolved slide: sliding, then rolling",
                                                        {label(r): r for r in long}))
            save_page(pages, pages_of.coulomb_page(short, long))
        # Fig 4.10's order: kernel only, mu 0 .. 1.2, no surface interaction
        save_page(pages, pages_of.snapshots_page({label(r): r for r in ((kern + short + none) or long)[:10]},
                                                 f"{name}: particle maps at the end (thesis Fig 4.10)"))
    js = write_json(out_dir / f"{name}.json", friction_summary(short, long, kern, res, none))
    return pdf, js


def report_sliding(name: str, out_dir):
    """sliding_block: the mu series of the base case and the runs that change other keys."""
    base = resolve(name)
    runs = {}
    for ds in _runs(name):
        r = analyse_slide(ds)
        r["label"] = differences(case_of(ds), base)
        runs[(r["label"], r["mu"])] = r
    main, alt = sliding_series(runs)
    pdf = out_dir / f"{name}.pdf"
    with pdf_pages(pdf) as pages:
        save_page(pages, pages_of.sliding_coulomb_page(main, alt))
        save_page(pages, pages_of.sliding_choices_page(main, alt))
        save_page(pages, pages_of.snapshots_page(
            {("mu %g" % r["mu"]) + (" " + r["label"] if r["label"] else ""): r for r in (main + alt)[:10]},
            "sliding_block: particle maps at the end"))
    js = write_json(out_dir / f"{name}.json", sliding_summary(main, alt))
    return pdf, js


class Settings(BaseModel):
    """The [report] table of the contact cases: which report family, the bodies, the axis, the gravity."""

    model_config = ConfigDict(extra="forbid", strict=True)
    family: str | None = None
    slider: str | None = None
    surface: str | None = None
    wall: str | None = None
    ball: str | None = None
    axis: int | None = None
    g: float | None = None


@register("wall_bounce", settings=Settings, sweeps=("xsph_eps",))
@register("rolling", settings=Settings)
@register("penalty_bounce", settings=Settings, sweeps=("penalty_bounce_resolution",))
@register("friction", settings=Settings, sweeps=("friction",))
@register("sliding_block", settings=Settings, sweeps=("sliding_block",))
def report(name: str, out_dir):
    if name in ("wall_bounce", "penalty_bounce"):
        return report_bounce(name, out_dir)
    if name in ("friction", "rolling"):
        return report_friction(name, out_dir)
    return report_sliding(name, out_dir)
