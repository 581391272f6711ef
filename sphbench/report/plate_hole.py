"""Plate with a hole (A.1): stress map and centre-line profile against Kirsch,
Heywood and a finite-element solution of the same finite plate.

Measures (reports/plate_hole.json), for the Appendix resolution at the top level
and for each other variant under ``variants``:
    sigma_inf                mean sigma_yy over full-width rows halfway between the
                             hole and the loaded edges (equilibrium ties it to the load)
    profile_rms_error_fem    RMS of SPH - FEM of sigma_y/sigma_inf over centre-line
                             particles with R + h <= x <= 3R (x from the hole centre)
    profile_rms_error_kirsch the same against Kirsch's infinite plate
    surface_ratio            sigma_y of the centre-line particles nearest the hole edge
                             over the FEM value at their positions
    profile_rms_error_fem_far  the same RMS over 1.5 R <= x <= 3 R only (clear of the
                             surface layer, whose first particles carry most of the error)
    frame_rms_error_fem_far_median  median over the averaged frames of that RMS taken
                             frame by frame: how far each frame is from the static
                             solution (stress waves from the start of the loading)
    profile_roughness_far    RMS second difference / 4 of the averaged profile over
                             1.5 R <= x <= 3 R: the amplitude of particle-scale noise
    scf_fem                  FEM sigma_y/sigma_inf at the hole edge
    particles
    sigma_inf_from_load      the SPH force on the top row over the width, a check only:
                             the symmetric SPH pair force on a boundary row is not an
                             exact traction, so it differs from sigma_inf by a few %
All SPH values are normalised frame by frame and then averaged over the last
``report.average_last_fraction`` of the frames (the thesis averaged its last 10).
Positions are the particles' initial (Lagrangian) ones, matching the
small-strain FEM model.
"""
from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict

from ..reference.analytic import heywood_kt, kirsch_centreline
from ..reference.fem_plate import plate_hole_fem
from ..runs import case_of, catalogue_runs
from . import register
from .common import pdf_pages, save_page, write_json



def analyse(ds) -> dict:
    """Profile measures of one plate-hole run (see module doc)."""
    case = case_of(ds)
    rep = case.report
    xc, yc = rep.get("hole_centre", [40.0, 40.0])
    R = float(rep.get("hole_radius", 10.0))
    W, H = rep.get("plate_size", [80.0, 80.0])
    sp = case.spacing
    h = case.h
    frac = float(rep.get("average_last_fraction", 0.25))
    x0 = ds.position.values[0]
    dx = x0[:, 0] - xc
    dy = x0[:, 1] - yc
    syy = ds.stress.values[:, :, 1, 1]
    nt = syy.shape[0]
    last = slice(max(1, int(round(nt * (1 - frac)))), nt)
    # full-width cuts halfway between the hole and the loaded edges
    ycut = R + 0.5 * (0.5 * H - R)
    rows = np.abs(np.abs(dy) - ycut)
    cut = rows <= rows.min() + 0.5 * sp
    sinf_t = syy[:, cut].mean(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        norm = syy / sinf_t[:, None]
    prof = norm[last].mean(axis=0)
    # centre-line particles: the row(s) nearest y = 0, both sides
    line = (np.abs(dy) <= np.abs(dy).min() + 1e-6) & (np.abs(dx) > R)
    ax_ = np.abs(dx[line])
    ay_ = np.abs(dy[line])
    fem = plate_hole_fem(W, H, R, nu=case.bodies[0].material.nu, E=case.bodies[0].material.E)
    fem_at = fem.sigma_yy(np.stack([ax_, ay_], axis=1))
    sph = prof[line]
    # merge the symmetric copies (same |x|)
    key = np.round(ax_ / sp * 2).astype(int)
    uk = np.unique(key)
    xs = np.array([ax_[key == k].mean() for k in uk])
    ys = np.array([ay_[key == k].mean() for k in uk])
    s_sph = np.array([sph[key == k].mean() for k in uk])
    s_fem = np.array([fem_at[key == k].mean() for k in uk])
    s_kir = kirsch_centreline(xs, R)
    win = (xs >= R + h) & (xs <= 3 * R)
    rms_fem = float(np.sqrt(np.mean((s_sph[win] - s_fem[win]) ** 2)))
    # away from the surface layer: 1.5 R <= x <= 3 R, time-averaged and frame by frame
    far = (xs >= 1.5 * R) & (xs <= 3 * R)
    rms_far = float(np.sqrt(np.mean((s_sph[far] - s_fem[far]) ** 2)))
    far_p = (ax_ >= 1.5 * R) & (ax_ <= 3 * R)
    per_frame = np.sqrt(np.mean((norm[last][:, line][:, far_p] - fem_at[far_p]) ** 2, axis=1))
    # particle-scale roughness of the averaged profile there: RMS second difference / 4
    # (the amplitude of a +-a alternation from one particle to the next)
    sf = s_sph[far]
    rough = float(np.sqrt(np.mean((sf[2:] - 2.0 * sf[1:-1] + sf[:-2]) ** 2)) / 4.0) if len(sf) > 2 else None
    rms_kir = float(np.sqrt(np.mean((s_sph[win] - s_kir[win]) ** 2)))
    edge = np.argmin(xs)
    hey = heywood_kt(W, 2 * R)
    # equilibrium check: the force on the loaded rows over the width
    force = None
    names = ds.attrs.get("condition_names", [])
    if "top" in names and "force_top_y" in ds:
        f = -ds["force_top_y"].values
        force = float(np.mean(f[-max(1, len(f) // 20):]) / W)
    return {
        "variant": ds.attrs.get("variant") or "base",
        "particles": int(ds.attrs["particles"]),
        "spacing": sp,
        "hole_radius_spacings": R / sp,
        "sigma_inf": float(sinf_t[last].mean()),
        "sigma_inf_from_load": force,
        "profile_rms_error_fem": rms_fem,
        "profile_rms_error_kirsch": rms_kir,
        "surface_ratio": float(s_sph[edge] / s_fem[edge]),
        "profile_rms_error_fem_far": rms_far,
        "frame_rms_error_fem_far_median": float(np.median(per_frame)),
        "profile_roughness_far": rough,
        "surface_position": float(xs[edge]),
        "scf_fem": float(fem.scf),
        "scf_kirsch": 3.0,
        "heywood_kt_gross": float(hey["kt_gross"]),
        "frames_averaged": int(nt - last.start),
        "steps": int(ds.attrs["steps"]),
        "wall_seconds": float(ds.attrs["wall_seconds"]),
        "_profile": {"x": xs, "y": ys, "sph": s_sph, "fem": s_fem, "kirsch": s_kir},
        "_fem": fem,
        "_R": R,
        "_field": (x0, prof, case),
        "_sinf_t": (ds.time.values, sinf_t),
    }


def field_page(v: str, r: dict):
    """The late-time sigma_yy / sigma_inf of one variant over the plate."""
    import matplotlib.pyplot as plt

    x0, prof, case = r["_field"]
    fig, ax = plt.subplots(figsize=(7, 6))
    sc = ax.scatter(x0[:, 0], x0[:, 1], c=prof, s=4 if len(x0) < 10000 else 1, cmap="jet", vmin=0, vmax=3.5)
    fig.colorbar(sc, ax=ax, label=r"$\sigma_{yy}/\sigma_\infty$ (late-time average)")
    ax.set_aspect("equal")
    ax.set_title(f"plate_hole/{v}: $\\sigma_{{yy}}/\\sigma_\\infty$, {r['particles']} particles")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    return fig


def profile_page(results: dict, main_key: str):
    """The centre-line profile of every variant against the FEM, Kirsch and Heywood references."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 5))
    R = results[main_key]["_R"]
    fem = results[main_key]["_fem"]
    xx = np.linspace(R, 4 * R, 400)
    ax.plot(xx / R, fem.centreline(xx), "k-", lw=1.5, label=f"FEM, same finite plate (peak {fem.scf:.3f})")
    ax.plot(xx / R, kirsch_centreline(xx, R), "k--", lw=1, label="Kirsch, infinite plate (peak 3)")
    ax.plot([1], [results[main_key]["heywood_kt_gross"]], "kD", ms=6, label="Heywood finite-width peak")
    marks = ["o", "s", "^", "v"]
    for k, (v, r) in enumerate(results.items()):
        pr = r["_profile"]
        ax.plot(pr["x"] / R, pr["sph"], marks[k % 4], mfc="none",
                label=f"SPH {v} (R = {r['hole_radius_spacings']:.0f} dx): RMS vs FEM {r['profile_rms_error_fem']:.3f}, "
                      f"edge {r['surface_ratio']:.2f} of FEM")
    ax.axvspan(1, 1 + 1.5 / R, color="0.9", zorder=0)
    ax.set_xlim(0.95, 4)
    ax.set_xlabel("x / R on the centre line")
    ax.set_ylabel(r"$\sigma_y(x, 0) / \sigma_\infty$")
    ax.set_title("Centre-line profile (grey: within h of the hole edge, outside the error window)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return fig


def far_field_page(results: dict):
    """The far-field stress of every variant against time."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4))
    for v, r in results.items():
        t, s = r["_sinf_t"]
        ax.plot(t, s, label=f"{v}: mean $\\sigma_{{yy}}$ on the cuts")
    ax.set_xlabel("time")
    ax.set_ylabel(r"$\sigma_\infty$")
    ax.set_title("Far-field stress grows with the imposed displacement")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


class Settings(BaseModel):
    """The [report] table of plate_hole: the hole and plate (length units) and the averaged end fraction."""

    model_config = ConfigDict(extra="forbid", strict=True)
    hole_centre: list[float] | None = None
    hole_radius: float | None = None
    plate_size: list[float] | None = None
    average_last_fraction: float | None = None


@register("plate_hole", settings=Settings)
def report(name: str, out_dir):
    by_var = catalogue_runs(name)
    if not by_var:
        raise FileNotFoundError(f"no complete run of {name}'s catalogue variants: run `sphbench run {name}` first")
    results = {v: analyse(ds) for v, ds in by_var.items()}
    # top-level JSON = the Appendix resolution with sphbench's corrected scheme when
    # it was run, else the thesis's own scheme; every variant is under "variants"
    main_key = next((k for k in ("corrected", "appendix") if k in results), sorted(results)[0])
    pdf = out_dir / f"{name}.pdf"
    with pdf_pages(pdf) as pages:
        for v, r in results.items():
            save_page(pages, field_page(v, r))
        save_page(pages, profile_page(results, main_key))
        save_page(pages, far_field_page(results))
    public = {v: {k: val for k, val in r.items() if not k.startswith("_")} for v, r in results.items()}
    out = dict(public[main_key])
    out["variants"] = public
    js = write_json(out_dir / f"{name}.json", out)
    return pdf, js
