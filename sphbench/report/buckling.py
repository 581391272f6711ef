"""The buckling report (A.14, thesis 6.3): the runs it reads, its JSON and the order of its pages.

SPH struts against Euler theory and the elastica, and the effective thickness of an SPH
strut. This module registers the report and collects its runs; one
run is analysed in buckling_analysis.py, all runs summarised in buckling_summary.py, the PDF drawn
in buckling_figures.py (one function per page); the sweeps are written by sphbench/authoring.py.

Runs are classified by their own spec (``report.role`` and ``report.end``, the
strut rectangle, the clamp rows), never by run names, so a point of the
``slenderness`` sweep and a variant of ``buckling`` with the same spec are the
same run.

Geometry. The strut is a rectangle t x (L + 2 c), c = clamp rows x spacing (3 x 1
at the Appendix resolution): the bottom c is clamped (velocity 0), the top c
carries the load; L, the Appendix's unsupported length, runs between the two.
s is the distance along the strut from the clamp face (y = c). Fixed-fixed: the
top rows are held sideways, so they are a second clamp and the bending length is
L. Fixed-free: the top rows are free and loaded in equal shares, so the strut
bends over s in [0, L + c] with the load's centroid at s = L + c/2; the Euler
comparison uses the Appendix's L (as the thesis did, and as the contract keys
do) and the report also gives the effective thickness with the bending length
L + c/2 (``t_eff_ratio_bending_length``).

Measures (reports/buckling.json):
    lateral          fixed-free: the mean x displacement of the loaded top rows
                     (the tip); fixed-fixed: the mean x displacement of the row
                     nearest mid-span. Displacements are from the initial
                     (perturbed) positions, so they are those the load adds.
    load             the applied force |F(t)| of the force condition (exact); for
                     a velocity-driven run (the Appendix's loading) the reaction
                     force_top_y (the strut pushing the top rows up) averaged over
                     each frame interval.
    P_cr rule        Southwell plot (reference.analytic.critical_load_from_curve)
                     on the samples with SOUTHWELL_WINDOW[0] t <= |lateral| <=
                     SOUTHWELL_WINDOW[1] t taken before |lateral| first exceeds the
                     upper bound; the threshold load (|lateral| > 1% t) is reported
                     beside it.
    t_eff_ratio      k from sigma_cr = k^2 alpha pi^2 E' / lambda^2 fitted through
                     the origin over the fixed-free sweep points (the thesis's Fig
                     6.9 and its 0.83), sigma_cr = P_cr / t, lambda = L sqrt(12) / t,
                     E' = E/(1-nu^2) (plane strain): k^2 is the SPH bending stiffness
                     over the nominal one, t_eff = k t through the radius of gyration.
                     The fixed-fixed fit, the joint least-squares fit and the fits of
                     the seed window's critical loads are given beside it.
    fit_r2           R^2 of the free inverse-square fit sigma = A / lambda^2, the
                     lower of the two end conditions (each fitted alone).
    critical_load_error_raw / _fitted
                     max over every sweep point (both end conditions) of
                     |P_cr / P_E - 1| with P_E the Euler load of the nominal strut /
                     of the fitted one (k^2 P_E, k = t_eff_ratio).
    mode_shape_rms_error
                     at the frame where the amplitude (fixed-free: lateral at
                     s = L; fixed-fixed: at s = L/2, read by linear interpolation
                     between rows) reaches 5% of t (shapes interpolated between the
                     bracketing frames), the RMS over the rows with 0 < s < L of
                     (w(s) - A phi(s)) / A, phi the Euler mode and A its least-squares
                     amplitude in w; the larger of the two end conditions (L = 80).
    elastica_shape_error
                     large-deflection fixed-free run (variant large_deflection: the
                     load ramped to the elastica's 90 degree load, 1.3932 P_cr with
                     the sweep's P_cr, then held, with velocity damping, until the
                     strut has settled): at the last frame, RMS over the rows with
                     s <= L_b of the distance between the SPH centre line and the
                     elastica with the same tip rotation, at the same arc length,
                     over L_b = L + c/2 (the load's centroid). The tip rotation is
                     the least-squares rotation of the top rows.
    t_eff_ratio_t8   t_eff_ratio of the sweep at double resolution (t = 8
                     particles, spacing 0.5, same strut in length units), over the
                     points where the rule found a critical load; ``t8`` also gives
                     the t = 4 fit over the same points. Where the rule rejected
                     every t = 8 strut, the static bending test (role "bending",
                     sweep ``bending``) gives it instead, and
                     ``t_eff_ratio_t8_method`` says so; ``t_eff_ratio_bending_t4``
                     is the same test at t = 4, to set beside t_eff_ratio.
    recommended_scheme
                     the same fit (t_eff_ratio, fit_r2, critical_load_error_raw and
                     _fitted, per point with its Southwell fit) and the bending tests
                     of the runs of the scheme docs/BENDING.md recommends for slender
                     bodies (sweep ``slenderness_quadratic``: buckling variant
                     ``quadratic``); every key above is the thesis scheme's.
A point whose rule fails (``rule_converged`` false: no fixed point, fewer than 8
samples in the window, or a Southwell R^2 below 0.95) has P_cr = nan and is left
out of every fit; the JSON lists it with the reason visible in its fields.
"""
from __future__ import annotations

from pydantic import BaseModel, ConfigDict

from ..runs import load, matching, warn_engine
from . import register
from .buckling_analysis import analyse
from .buckling_figures import figures
from .buckling_summary import summarise
from .common import pdf_pages, write_json
from .inputs import specified_cases


class Settings(BaseModel):
    """The [report] table of buckling: what a run is for (role), the end condition, clamp rows, the ramp."""

    model_config = ConfigDict(extra="forbid", strict=True)
    role: str | None = None
    end: str | None = None
    clamp_rows: int | None = None
    periods: float | None = None
    drive: str | None = None


def _group_key(r):
    return (r["scheme"], r["role"], r["end"], r["L"], r["spacing"], r["periods"], r["damping"], r["drive"])


def collect(name: str) -> dict:
    """Analyse every complete run of the case's catalogue variants and sweep points as
    they are specified now (runs.specified_runs; a run of an older engine only with a
    warning); the latest run of each (role, end, L, spacing, periods, damping, drive)
    wins (and of each scheme, ``scheme`` of buckling_analysis.scheme_of)."""
    res = {}
    runs = {}
    for s in matching(specified_cases(name), statuses=("complete",)).values():
        ds = load(s.path)
        if ds is None:
            continue
        runs[f"{ds.attrs.get('variant') or ds.attrs.get('sweep_point') or 'base'} ({s.spec_hash[:10]})"] = ds
        r = analyse(ds)
        r["path"] = str(s.path)
        res[_group_key(r)] = r
    warn_engine(name, runs)
    if not res:
        raise FileNotFoundError(f"no complete run of {name}: run `sphbench sweep slenderness` and "
                                f"`sphbench run {name}` first")
    return res


@register("buckling", settings=Settings,
          sweeps=("slenderness", "slenderness_t8", "slenderness_rate", "slenderness_wendland", "bending",
                  "slenderness_quadratic"))
def report(name: str, out_dir):
    res = collect(name)
    summ = summarise(res)
    pdf = out_dir / f"{name}.pdf"
    with pdf_pages(pdf) as pages:
        import matplotlib.pyplot as plt

        # the pages draw the thesis scheme's runs; the recommended scheme's are in the JSON
        thesis = {k: r for k, r in res.items() if r["scheme"] == "thesis"}
        figs = figures(thesis, summ) if thesis else []
        if not figs:
            fig = plt.figure(figsize=(8.27, 3))
            fig.text(0.05, 0.5, "No run of the thesis scheme: its pages are left out (the recommended\n"
                     "scheme's figures are under recommended_scheme in the JSON).", va="center")
            figs = [fig]
        for fig in figs:
            pages.savefig(fig)
            plt.close(fig)
    js = write_json(out_dir / f"{name}.json", summ)
    return pdf, js
