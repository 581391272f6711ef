"""The indentation report (A.9): its registration and the order of its pages.

One run is measured in indentation_analysis.py (its docstring lists the measures and the
JSON keys), the PDF pages are drawn in indentation_figures.py. The round indenter
(catalogue/indentation_round.toml) against Hertz line contact is measured and drawn in
indentation_hertz.py: its last pages (one per variant), and the keys round_indenter_error and
round_indenter (of its first variant, the case as written), round_indenter_error_variants and
round_indenter_variants (every variant)."""
from __future__ import annotations

from pydantic import BaseModel, ConfigDict

from ..catalogue import load_all
from ..runs import catalogue_runs
from . import indentation_figures as F
from . import indentation_hertz as H
from . import register
from .common import pdf_pages, save_page, write_json
from .indentation_analysis import analyse


class Settings(BaseModel):
    """The [report] table of indentation: the indenter and block bodies, the wedge half angle and apex."""

    model_config = ConfigDict(extra="forbid", strict=True)
    indenter: str | None = None
    block: str | None = None
    half_angle_deg: float | None = None
    apex_x: float | None = None
    radius: float | None = None


@register("indentation", settings=Settings, cases=["indentation", "indentation_round"])
def report(name: str, out_dir):
    runs = catalogue_runs(name)
    round_runs = catalogue_runs("indentation_round")
    if not runs and not round_runs:
        raise FileNotFoundError(f"no complete run of {name} or indentation_round: run `sphbench run {name}` first")
    res = {v: analyse(ds) for v, ds in runs.items()}
    rounds = {v: H.analyse(ds) for v, ds in round_runs.items()}
    first = next((c.variant or "base" for c in load_all("indentation_round")), None)  # the case as written
    rnd = rounds.get(first)
    order = sorted(res, key=lambda v: ({"elastic": 0, "plastic": 1, "plastic_text": 2, "elastic_kernel": 3}.get(v, 4), v))
    pdf = out_dir / f"{name}.pdf"
    with pdf_pages(pdf) as pages:
        if res:
            save_page(pages, F.load_displacement_page(res, order))
            save_page(pages, F.surface_profiles_page(res, order))
            save_page(pages, F.contact_width_page(res, order))
            save_page(pages, F.load_time_page(res, order, runs))
            save_page(pages, F.plastic_zone_page(res, order))
            save_page(pages, F.energy_budget_page(res, order))
        for r in rounds.values():
            save_page(pages, H.page(r))
    public = {v: {k: val for k, val in res[v].items() if not k.startswith("_")} for v in order}
    if rounds:
        public["round_indenter_error"] = rnd["error"] if rnd is not None else None
        public["round_indenter"] = ({k: val for k, val in rnd.items() if not k.startswith("_") and k != "error"}
                                    if rnd is not None else None)
        public["round_indenter_error_variants"] = {v: r["error"] for v, r in rounds.items()}
        public["round_indenter_variants"] = {v: {k: val for k, val in r.items() if not k.startswith("_")}
                                             for v, r in rounds.items()}
    js = write_json(out_dir / f"{name}.json", public)
    return pdf, js
