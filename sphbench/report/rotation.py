"""Spinning ball (A.4): rotation angle and angular momentum against time, with and
without XSPH, the thesis's dissipation fit (3.4), and how far the body turns
before it loses 10% of its angular momentum.

Measures (reports/angular_momentum.json, one entry per variant under ``variants``;
``l_retained_one_turn`` is also collected at the top level, by variant):
    omega0                  initial spin (L / I of frame 0, about the centre of mass)
    rim_speed_over_c        omega0 * (largest initial radius) / sound speed
    turn_completed          the measured rotation reached ``report.turn_degrees``
    l_retained_one_turn     L / L0 when the body has turned one full turn (measured
                            angle); when it never does, at the nominal turn time
                            2 pi / omega0 (turn_completed = false says so), or at the
                            end of the run if that comes first
    time_one_turn           the time at which that was read
    angle_at_l_below        rotation (degrees) reached when L first fell below
                            ``report.l_threshold`` L0 (null: never), and time_at_l_below
    l_min, l_end, angle_end_deg
    dissipation_linear      D of the thesis's form (3.4), rim spin omega(t) = omega0 - D t,
                            least squares over the first ``report.fit_degrees`` of rotation
                            (the thesis: D = 0.0025 for the Appendix spin)
    dissipation_exp         k of omega(t) = omega0 exp(-k t) (reference.analytic.fit_rotation_dissipation)
                            over the same window
    radius_of_gyration_growth  r_g(end) / r_g(0): the disc flying apart shows here
    broken_pairs_end, fragments_end   integrity at the last frame (measures.py)
    kinetic_energy_change   KE(end) / KE(0) - 1 ; strain_energy_max / KE(0)
L is the per-step diagnostic ``angular_momentum_z`` (about the origin; the ball's
linear momentum is zero to round-off, so it equals L about the centre of mass) over
L0 from frame 0; the angle is the best-fit rigid rotation of all particles
(measures.rotation_angle), interpolated between frames.
"""
from __future__ import annotations

import math

import numpy as np
from pydantic import BaseModel, ConfigDict

from .. import measures
from ..reference.analytic import fit_rotation_dissipation
from ..runs import case_of, reported
from . import register
from .common import pdf_pages, save_page, write_json



def analyse(ds) -> dict:
    case = case_of(ds)
    rep = case.report
    turn = float(rep.get("turn_degrees", 360.0))
    thr = float(rep.get("l_threshold", 0.9))
    fit_deg = float(rep.get("fit_degrees", 150.0))
    x = ds.position.values
    v = ds.velocity.values
    m = ds.mass.values
    tf = ds.time.values
    ang = np.degrees(measures.rotation_angle(x, m))
    omega, Lf, inertia = measures.spin_rate(x, v, m)
    L0 = float(Lf[0])
    w0 = float(omega[0])
    ts = np.concatenate([[0.0], ds.time_of_step.values])
    Ls = np.concatenate([[L0], ds.angular_momentum_z.values]) / L0
    r0 = np.linalg.norm(x[0] - x[0].mean(axis=0), axis=1)
    c = case.bodies[0].material.sound_speed
    t_nominal = 2 * math.pi / abs(w0)
    done = np.flatnonzero(ang >= turn)
    if len(done):
        k = done[0]
        t1 = float(np.interp(turn, [ang[k - 1], ang[k]], [tf[k - 1], tf[k]])) if k > 0 else float(tf[0])
        completed = True
    else:
        t1 = min(t_nominal, float(ts[-1]))
        completed = False
    l_turn = float(np.interp(t1, ts, Ls))
    t_low = measures.first_crossing(ts, Ls, thr)
    a_low = float(np.interp(t_low, tf, ang)) if t_low is not None else None
    # rim spin: particles on the outermost initial ring
    rim = r0 >= r0.max() - 1.0 * case.spacing
    cen = np.einsum("p,tpa->ta", m / m.sum(), x)
    rr = x[:, rim] - cen[:, None, :]
    vv = v[:, rim] - np.einsum("p,tpa->ta", m / m.sum(), v)[:, None, :]
    w_rim = np.mean((rr[..., 0] * vv[..., 1] - rr[..., 1] * vv[..., 0]) / np.sum(rr**2, axis=2), axis=1)
    win = ang <= fit_deg
    if win.sum() >= 3:
        A = np.stack([np.ones(win.sum()), -tf[win]], axis=1)
        (w0_fit, D), *_ = np.linalg.lstsq(A, w_rim[win], rcond=None)
        try:
            kexp = fit_rotation_dissipation(tf[win], w_rim[win])
        except ValueError:
            kexp = None
    else:
        w0_fit, D, kexp = None, None, None
    ke = ds.kinetic_energy.values
    se = ds.strain_energy.values
    ke0 = 0.5 * float(np.sum(m * np.sum(v[0] ** 2, axis=1)))
    rg = np.sqrt(inertia / m.sum())
    frac = measures.fracture_history(ds)
    frag = measures.fragments(x[-1], ds.body.values, 2.0 * case.h)
    return {
        "variant": ds.attrs.get("variant") or "base",
        "status": ds.attrs.get("status"),
        "particles": int(ds.attrs["particles"]),
        "xsph": case.physics.xsph.eps if case.physics.xsph else 0.0,
        "gradient_correction": bool(getattr(case.physics, "gradient_correction", False)),
        "viscosity_alpha": case.physics.viscosity.alpha if case.physics.viscosity else 0.0,
        "omega0": w0,
        "rim_speed_over_c": abs(w0) * float(r0.max()) / c,
        "turn_completed": completed,
        "time_one_turn": t1,
        "nominal_turn_time": t_nominal,
        "l_retained_one_turn": l_turn,
        "l_threshold": thr,
        "time_at_l_below": t_low,
        "angle_at_l_below": a_low,
        "l_min": float(Ls.min()),
        "l_end": float(Ls[-1]),
        "angle_end_deg": float(ang[-1]),
        "t_end": float(ts[-1]),
        "dissipation_linear": None if D is None else float(D),
        "dissipation_linear_omega0": None if w0_fit is None else float(w0_fit),
        "dissipation_exp": kexp,
        "fit_degrees": fit_deg,
        "thesis_dissipation": rep.get("thesis_dissipation"),
        "radius_of_gyration_growth": float(rg[-1] / rg[0]),
        "broken_pairs_end": int(frac["broken"][-1]),
        "initial_pairs": frac["pairs"],
        "fragments_end": int(frag[0]),
        "kinetic_energy_change": float(ke[-1] / ke0 - 1.0),
        "strain_energy_max_over_ke0": float(se.max() / ke0),
        "steps": int(ds.attrs["steps"]),
        "_series": {"tf": tf, "angle": ang, "omega": omega, "w_rim": w_rim, "ts": ts, "L": Ls, "rg": rg,
                    "T": t_nominal, "x": x, "r0": r0},
    }


def _latest_by_variant(name):
    """The run of each catalogue variant as specified now that ran to its end or
    stopped unstable (runs.reported)."""
    from ..catalogue import load_all

    return {ds.attrs.get("variant") or "base": ds for ds in reported(load_all(name)).values()}


def rotation_page(res: dict, groups: list):
    """Rotation and L / L0 against time of each variant, the Appendix spin and the elastic one side by side."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    for col, (label, vs) in enumerate(groups):
        for v in vs:
            s = res[v]["_series"]
            axes[0, col].plot(s["tf"] / s["T"], s["angle"], label=v)
            axes[1, col].plot(s["ts"] / s["T"], s["L"], label=v)
        if vs:
            w0 = res[vs[0]]["omega0"]
            axes[0, col].plot([0, 1.1], [0, 396], "k:", lw=0.8, label="rigid, no loss")
            axes[0, col].set_title(f"{label}: omega0 = {w0:g}, rim speed {res[vs[0]]['rim_speed_over_c']:.2f} c")
        axes[0, col].axhline(360, color="0.6", lw=0.6)
        axes[1, col].axhline(res[vs[0]]["l_threshold"] if vs else 0.9, color="r", lw=0.6, ls="--")
        axes[0, col].set_ylabel("rotation (degrees, best-fit rigid)")
        axes[1, col].set_ylabel("L / L0")
        axes[1, col].set_xlabel("t / (2 pi / omega0)")
        for a in axes[:, col]:
            a.grid(alpha=0.3)
            if vs:
                a.legend(fontsize=7)
    fig.suptitle("Spinning ball (A.4): rotation and angular momentum (XSPH eps 0 / 0.5; corrected = kernel gradient correction)",
                 fontsize=9)
    fig.tight_layout()
    return fig


def dissipation_page(res: dict, groups: list):
    """The rim angular velocity against time and the dissipation fit (3.4) of each variant."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for col, (label, vs) in enumerate(groups):
        ax = axes[col]
        for v in vs:
            r = res[v]
            s = r["_series"]
            line, = ax.plot(s["tf"], s["w_rim"], label=f"{v}: rim spin")
            if r["dissipation_linear"] is not None:
                win = s["angle"] <= r["fit_degrees"]
                tt = s["tf"][win]
                ax.plot(tt, r["dissipation_linear_omega0"] - r["dissipation_linear"] * tt, "--", color=line.get_color(),
                        label=f"(3.4) fit over {r['fit_degrees']:.0f} deg: D = {r['dissipation_linear']:.2e}")
        if label == "appendix" and vs:
            w0 = res[vs[0]]["omega0"]
            tt = np.linspace(0, w0 / 0.0025, 50)
            ax.plot(tt, w0 - 0.0025 * tt, "k:", label="thesis D = 0.0025")
        ax.set_xlabel("time")
        ax.set_ylabel("rim angular velocity")
        ax.set_title(f"{label}: the dissipation fit (3.4)")
        ax.grid(alpha=0.3)
        if vs:
            ax.legend(fontsize=6)
    fig.tight_layout()
    return fig


def snapshots_page(v: str, r: dict):
    """One variant at 0, 1/3, 2/3 and the end of its run, particles coloured by their initial angle."""
    import matplotlib.pyplot as plt

    s = r["_series"]
    x = s["x"]
    th0 = np.arctan2(x[0, :, 1] - x[0, :, 1].mean(), x[0, :, 0] - x[0, :, 0].mean())
    ks = [0, len(x) // 3, 2 * len(x) // 3, len(x) - 1]
    fig, axes = plt.subplots(1, 4, figsize=(11, 3.2))
    lim = max(np.abs(x[ks][np.isfinite(x[ks])]).max(), 1.0) * 1.05
    for a, k in zip(axes, ks):
        a.scatter(x[k, :, 0], x[k, :, 1], c=th0, cmap="hsv", s=3)
        a.set_aspect("equal")
        a.set_xlim(-lim, lim)
        a.set_ylim(-lim, lim)
        a.set_title(f"t = {s['tf'][k]:.0f}, {s['angle'][k]:.0f} deg", fontsize=8)
        a.tick_params(labelsize=6)
    fig.suptitle(f"{v}: particles coloured by initial angle; L/L0 after one turn {r['l_retained_one_turn']:.3f}"
                 f"{'' if r['turn_completed'] else ' (turn not completed: at the nominal turn time)'}", fontsize=9)
    fig.tight_layout()
    return fig


class Settings(BaseModel):
    """The [report] table of angular_momentum: one turn, the L threshold, the fit range, the thesis figure."""

    model_config = ConfigDict(extra="forbid", strict=True)
    turn_degrees: float | None = None
    l_threshold: float | None = None
    fit_degrees: float | None = None
    thesis_dissipation: float | None = None


@register("angular_momentum", settings=Settings)
def report(name: str, out_dir):
    by_var = _latest_by_variant(name)
    if not by_var:
        raise FileNotFoundError(f"no complete run of {name}: run `sphbench run {name}` first")
    res = {v: analyse(ds) for v, ds in sorted(by_var.items())}
    pdf = out_dir / f"{name}.pdf"
    groups = [("appendix", [v for v in res if res[v]["rim_speed_over_c"] > 0.5]),
              ("elastic", [v for v in res if res[v]["rim_speed_over_c"] <= 0.5])]
    with pdf_pages(pdf) as pages:
        save_page(pages, rotation_page(res, groups))
        save_page(pages, dissipation_page(res, groups))
        for v, r in res.items():
            save_page(pages, snapshots_page(v, r))
    public = {v: {k: val for k, val in r.items() if not k.startswith("_")} for v, r in res.items()}
    out = {"l_retained_one_turn": {v: r["l_retained_one_turn"] for v, r in public.items()},
           "angle_at_l_below": {v: r["angle_at_l_below"] for v, r in public.items()},
           "variants": public}
    js = write_json(out_dir / f"{name}.json", out)
    return pdf, js
