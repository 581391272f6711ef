"""The colliding-balls report (A.3): the runs it reads, its JSON and the order of its pages.

One run is measured in collisions_analysis.py, the pages are drawn in collisions_figures.py.
The report gives the incident and reflected momentum of each body and the
total (thesis Fig 3.9) against the 1D elastic collision, the drift of the total
momentum, and whether the balls parted cleanly (Fig 3.10's "ripped apart" case is
detected and reported, never hidden).

The runs of the catalogue variants and of the points of `sphbench sweep mass_ratio`
(plain, and with ``--set interactions.0.mode=contact``) as they are specified now
are reported (matched by spec hash; runs of older specs are ignored); a run may
hold several independent collisions (bodies paired by
``[[interactions]]`` of mode kernel or contact, the rest ``none``).

Per collision (reports/linear_momentum.json, ``runs``; keyed "<mode> u=<u/c>c MA/MB=<ratio>",
with " no-art-stress" after the mode for runs without artificial stress):
    mode, u_over_c, mass_ratio, incident (A) and target (B) body names
    momentum_incident       M_A u_A
    momentum_A, momentum_B, momentum_total   x-momentum of A, B and both at the last
                            frame, over M_A u_A
    elastic_A, elastic_B    the same from the 1D elastic collision
                            (reference.analytic.elastic_collision_1d)
    velocity_A, velocity_B  final mean velocities over u_A; restitution (V_B - V_A) / u_A
    momentum_drift          max over frames of |P(t) - P(0)| / |P(0)| of the pair's
                            total momentum (all axes); momentum_drift_steps the same
                            from the per-step diagnostics when the run holds one collision
    energy_max_over_initial (KE + SE) max over the run / KE(0), single-collision runs;
                            energy_made: it exceeded 1 + limits.ENERGY_GROWTH (energy
                            made from nothing: the run is numerically unstable even where
                            the balls parted cleanly)
    min_gap_end             closest A-B particle distance at the last frame
    separated               the balls parted cleanly: at the last frame no particle of
                            A is within the kernel support 2h of one of B, and each
                            ball is still one piece (connected within 2h)
    outcome                 "separated", "in contact" (still within 2h), "ripped apart"
                            (a ball is in more than one piece) or "unstable" (the run stopped)
    fragments_A, fragments_B, torn_off_A, torn_off_B (particles outside a ball's largest piece)
Top level: ``max_momentum_drift`` (the largest momentum_drift over all runs) and
``separated`` ({key: bool}).
"""
from __future__ import annotations

from pydantic import BaseModel, ConfigDict

from ..runs import reported, warn_engine
from . import register
from .collisions_analysis import analyse, key_of
from .collisions_figures import drift_page, final_maps_page, momentum_page, velocity_gap_page
from .common import pdf_pages, save_page, write_json


def _specified(name: str) -> list:
    """The catalogue variants of the case and the points of the mass_ratio sweep
    (kernel contact, and with --set interactions.0.mode=contact)."""
    from ..catalogue import load_all

    cases = list(load_all(name))
    if name == "linear_momentum":
        from ..sweep import expand

        for extra in (None, ["interactions.0.mode=contact"]):
            try:
                cases += [p.case for p in expand("mass_ratio", extra)[1]]
            except Exception:  # noqa: BLE001 - a sweep that no longer expands reports nothing
                pass
    return cases


def collect(name: str) -> list[dict]:
    """The runs of the case's current variants and sweep points, analysed."""
    latest = reported(_specified(name))
    warn_engine(name, {f"{ds.attrs.get('variant') or ds.attrs.get('sweep_point') or 'base'}": ds
                       for ds in latest.values()})
    recs = []
    for ds in latest.values():
        recs.extend(analyse(ds))
    # one entry per collision key: the run that went furthest
    best = {}
    for r in recs:
        k = key_of(r)
        if k not in best or r["t_end"] > best[k]["t_end"]:
            best[k] = r
    return sorted(best.values(), key=lambda r: (r["mode"], -r["u_over_c"], -r["mass_ratio"]))


class Settings(BaseModel):
    """The [report] table of linear_momentum: the sound speed the speeds are given in multiples of."""

    model_config = ConfigDict(extra="forbid", strict=True)
    sound_speed: float | None = None


@register("linear_momentum", settings=Settings, sweeps=("mass_ratio",))
def report(name: str, out_dir):
    recs = collect(name)
    if not recs:
        raise FileNotFoundError(f"no run of {name}: run `sphbench run {name}` or `sphbench sweep mass_ratio` first")
    pdf = out_dir / f"{name}.pdf"
    groups = {}
    for r in recs:
        mode = r["mode"] + ("" if r["artificial_stress"] else " no-art-stress")
        groups.setdefault((mode, round(r["u_over_c"], 6)), []).append(r)
    with pdf_pages(pdf) as pages:
        save_page(pages, momentum_page(groups))
        save_page(pages, velocity_gap_page(groups))
        save_page(pages, drift_page(recs))
        save_page(pages, final_maps_page(recs))
    public = [{k: v for k, v in r.items() if not k.startswith("_")} for r in recs]
    out = {
        "max_momentum_drift": max(r["momentum_drift"] for r in public),
        "separated": {key_of(r): r["separated"] for r in public},
        "outcome": {key_of(r): r["outcome"] for r in public},
        "runs": {key_of(r): r for r in public},
    }
    js = write_json(out_dir / f"{name}.json", out)
    return pdf, js
