"""Speed against error: the plate-hole resolution sweep.

Reads the runs of the points of ``sphbench sweep plate_hole_resolution`` (each
matched by its spec, as the catalogue gives it now), measures every point with the plate-hole
analysis, and plots the profile error against the FEM reference and the hole-edge
ratio against wall time and particle count. ``speed_error.json``:

    radius, particles, wall_seconds, profile_rms_error_fem, surface_ratio
        lists over the main series (cubic spline, CFL 0.3), finest last
    convergence_order
        slope of log(profile_rms_error_fem) against log(spacing) over that series
    ramped
        the same far-field measures for the points with the loading ramped up, and
        profile_roughness_far (the amplitude of particle-scale noise, report/plate_hole.py)
    total
        the ramped points run in the total Lagrangian form (physics/total_lagrangian.py):
        radius, particles, wall_seconds, both errors, surface_ratio, roughness and
        both orders
    profile_rms_error_fem_far, frame_rms_error_fem_far_median, convergence_order_far
        the error clear of the surface layer (1.5 R <= x <= 3 R), time-averaged and
        frame by frame (report/plate_hole.py), and its order
    points
        every point of the sweep (other kernels and CFL numbers too), by name
    dynamic
        the same for the A.6 penalty bounce (sweep penalty_bounce_resolution), when
        run: restitution per resolution, its Richardson extrapolation from the three
        finest, the observed order, and each point's error against the extrapolation
"""
from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict

from . import register
from .common import pdf_pages, save_page, write_json
from .inputs import sweep_runs

SWEEP = "plate_hole_resolution"
DYNAMIC = "penalty_bounce_resolution"


def _sweep_runs(sweep: str) -> list:
    """(point name, dataset) for every point of the sweep whose run as the catalogue
    specifies it now (inputs.sweep_runs) is complete, in the sweep's order."""
    return [(n, ds) for n, ds in sweep_runs(sweep) if ds.attrs.get("status") == "complete"]


def _points():
    out = {}
    from .plate_hole import analyse

    for name, ds in _sweep_runs(SWEEP):
        a = analyse(ds)
        import tomllib

        spec = tomllib.loads(ds.attrs["spec"])
        out[str(name)] = {
            "spacing": float(spec.get("spacing", 1.0)),
            "radius": a["hole_radius_spacings"],
            "kernel": spec.get("kernel", {}).get("kind", "cubic_spline"),
            "cfl": float(spec.get("time", {}).get("cfl", 0.3)),
            "loading": "ramped" if any(c.get("schedule") for c in spec.get("conditions", [])) else "step",
            "formulation": spec.get("physics", {}).get("formulation", "updated"),
            "particles": a["particles"],
            "steps": a["steps"],
            "wall_seconds": float(ds.attrs["wall_seconds"]),
            "threads": ds.attrs.get("threads"),
            "profile_rms_error_fem": a["profile_rms_error_fem"],
            "profile_rms_error_kirsch": a["profile_rms_error_kirsch"],
            "surface_ratio": a["surface_ratio"],
            "profile_rms_error_fem_far": a["profile_rms_error_fem_far"],
            "frame_rms_error_fem_far_median": a["frame_rms_error_fem_far_median"],
            "profile_roughness_far": a["profile_roughness_far"],
        }
    if not out:
        raise FileNotFoundError(f"sweep {SWEEP} has no complete point: run `sphbench sweep {SWEEP}` first")
    return out


def _dynamic():
    """Restitution against resolution, or None when the sweep was not run."""
    from .contact import analyse_bounce

    runs = _sweep_runs(DYNAMIC)
    if not runs:
        return None
    rows = []
    for _, ds in runs:
        a = analyse_bounce(ds)
        rows.append({"spacing": float(ds.attrs["spacing"]), "particles": a["particles"],
                     "radius": 10.0 / float(ds.attrs["spacing"]), "wall_seconds": float(ds.attrs["wall_seconds"]),
                     "restitution": a["restitution"], "particles_left_behind": a["particles_left_behind"]})
    rows.sort(key=lambda r: -r["spacing"])
    out = {"radius": [r["radius"] for r in rows], "particles": [r["particles"] for r in rows],
           "wall_seconds": [r["wall_seconds"] for r in rows], "restitution": [r["restitution"] for r in rows]}
    if len(rows) >= 3 and all(abs(rows[i]["spacing"] / rows[i + 1]["spacing"] - 2) < 1e-9 for i in range(len(rows) - 1)):
        e1, e2, e3 = (r["restitution"] for r in rows[-3:])
        if (e1 - e2) * (e2 - e3) > 0:
            p = float(np.log((e1 - e2) / (e2 - e3)) / np.log(2.0))
            ext = e3 + (e3 - e2) / (2.0**p - 1.0)
        else:
            p, ext = float("nan"), float("nan")
        out.update(convergence_order=p, restitution_extrapolated=ext,
                   restitution_error=[abs(r["restitution"] - ext) for r in rows])
    return out


def convergence_order(spacing, err) -> float:
    """Least-squares slope of log(err) against log(spacing)."""
    s, e = np.log(np.asarray(spacing, float)), np.log(np.asarray(err, float))
    if len(s) < 2:
        return float("nan")
    return float(np.polyfit(s, e, 1)[0])


_ORDER_OF = {"convergence_order": "profile_rms_error_fem", "convergence_order_far": "profile_rms_error_fem_far"}


def _columns(points, keys, orders=()) -> dict:
    """A series of sweep points (coarsest first) as lists per measure, plus the observed
    order of each named error (``_ORDER_OF``) against the spacing."""
    out = {k: [p[k] for p in points] for k in keys}
    for name in orders:
        out[name] = convergence_order([p["spacing"] for p in points], [p[_ORDER_OF[name]] for p in points])
    return out


def cost_page(series: dict, data: dict, xkey: str, xlabel: str):
    """Profile error and surface ratio of every series against wall time or particles."""
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 2, figsize=(10, 4.2))
    for label, ps in series.items():
        ps = sorted(ps, key=lambda p: p[xkey])
        axs[0].loglog([p[xkey] for p in ps], [p["profile_rms_error_fem"] for p in ps], "o-", label=label)
        axs[1].semilogx([p[xkey] for p in ps], [p["surface_ratio"] for p in ps], "o-", label=label)
        for p in ps:
            axs[0].annotate(f"R={p['radius']:.0f}dx", (p[xkey], p["profile_rms_error_fem"]), fontsize=6)
    axs[0].set_xlabel(xlabel)
    axs[0].set_ylabel(r"RMS of SPH - FEM, $\sigma_y/\sigma_\infty$")
    axs[0].set_title(f"profile error (order {data['convergence_order']:.2f} in dx)")
    axs[1].set_xlabel(xlabel)
    axs[1].set_ylabel("hole-edge particle / FEM")
    axs[1].axhline(1.0, color="k", lw=0.8)
    axs[1].set_title("surface ratio")
    for ax in axs:
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.suptitle("A.1 plate with a hole: accuracy against cost")
    fig.tight_layout()
    return fig


def error_layers_page(data: dict, ramped: list, total: list):
    """Where the error lives: the surface layer, the far field, and each frame, against particles."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    n = data["particles"]
    ax.loglog(n, data["profile_rms_error_fem"], "o-", label="R + h <= x <= 3R (profile_rms_error_fem)")
    ax.loglog(n, data["profile_rms_error_fem_far"], "s-", label="1.5R <= x <= 3R, time-averaged")
    ax.loglog(n, data["frame_rms_error_fem_far_median"], "x:", label="1.5R <= x <= 3R, single frames (median)")
    if ramped:
        nr = [p["particles"] for p in ramped]
        ax.loglog(nr, data["ramped"]["profile_rms_error_fem_far"], "s--", label="ramped loading: 1.5R..3R, time-averaged")
        ax.loglog(nr, data["ramped"]["frame_rms_error_fem_far_median"], "x--", label="ramped loading: single frames")
        ax.loglog(nr, data["ramped"]["profile_roughness_far"], "d:", label="ramped loading: particle-scale roughness")
    if total:
        nt = data["total"]["particles"]
        ax.loglog(nt, data["total"]["profile_rms_error_fem_far"], "s-", color="k",
                  label="total Lagrangian, ramped: 1.5R..3R, time-averaged")
        ax.loglog(nt, data["total"]["profile_roughness_far"], "d-", color="0.5",
                  label="total Lagrangian, ramped: particle-scale roughness")
    for x_, e_, r_ in zip(n, data["profile_rms_error_fem"], data["radius"]):
        ax.annotate(f"R={r_:.0f}dx", (x_, e_), fontsize=6)
    ax.set_xlabel("particles")
    ax.set_ylabel(r"RMS of SPH - FEM, $\sigma_y/\sigma_\infty$")
    ax.set_title("A.1 plate: the time-averaged error against what one frame is off by (stress waves)", fontsize=9)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def dynamic_page(dyn: dict):
    """The A.6 penalty bounce: restitution error against wall time and restitution against particles."""
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 2, figsize=(10, 4.2))
    axs[0].loglog(dyn["wall_seconds"], dyn["restitution_error"], "o-")
    for w, e, r in zip(dyn["wall_seconds"], dyn["restitution_error"], dyn["radius"]):
        axs[0].annotate(f"R={r:.0f}dx", (w, e), fontsize=7)
    axs[0].set_xlabel("wall time [s]")
    axs[0].set_ylabel("|e - e_extrapolated|")
    axs[0].set_title(f"restitution error (order {dyn['convergence_order']:.2f})")
    axs[1].semilogx(dyn["particles"], dyn["restitution"], "o-")
    axs[1].axhline(dyn["restitution_extrapolated"], color="k", lw=0.8, label="Richardson extrapolation")
    axs[1].set_xlabel("particles")
    axs[1].set_ylabel("coefficient of restitution")
    axs[1].legend(fontsize=7)
    for ax in axs:
        ax.grid(alpha=0.3, which="both")
    fig.suptitle("A.6 penalty bounce: a dynamic case, accuracy against cost")
    fig.tight_layout()
    return fig


class Settings(BaseModel):
    """speed_error reads sweeps only: no [report] settings."""

    model_config = ConfigDict(extra="forbid", strict=True)


@register("speed_error", settings=Settings, cases=(), sweeps=("plate_hole_resolution", "penalty_bounce_resolution"))
def report(name, out_dir):
    pts = _points()

    def is_main(p, loading="step", formulation="updated"):
        return (p["kernel"] == "cubic_spline" and abs(p["cfl"] - 0.3) < 1e-12 and p["loading"] == loading
                and p["formulation"] == formulation)

    main = sorted((p for p in pts.values() if is_main(p)), key=lambda p: -p["spacing"])
    ramped = sorted((p for p in pts.values() if is_main(p, "ramped")), key=lambda p: -p["spacing"])
    total = sorted((p for p in pts.values() if is_main(p, "ramped", "total")), key=lambda p: -p["spacing"])
    data = {
        **_columns(main, ("radius", "particles", "wall_seconds", "profile_rms_error_fem", "surface_ratio",
                          "profile_rms_error_fem_far", "frame_rms_error_fem_far_median"),
                   ("convergence_order", "convergence_order_far")),
        "points": pts,
        "dynamic": _dynamic(),
    }
    if ramped:
        data["ramped"] = _columns(ramped, ("radius", "profile_rms_error_fem", "profile_rms_error_fem_far",
                                           "frame_rms_error_fem_far_median", "profile_roughness_far"),
                                  ("convergence_order_far",))
    if total:
        data["total"] = _columns(total, ("radius", "particles", "wall_seconds", "profile_rms_error_fem",
                                         "surface_ratio", "profile_rms_error_fem_far",
                                         "frame_rms_error_fem_far_median", "profile_roughness_far"),
                                 ("convergence_order", "convergence_order_far"))
    pdf = out_dir / "speed_error.pdf"
    series = {}
    for nm, p in pts.items():
        label = (f"{'Wendland C2' if p['kernel'] == 'wendland_c2' else 'cubic spline'}, CFL {p['cfl']}"
                 + (", ramped loading" if p["loading"] == "ramped" else "")
                 + (", total Lagrangian" if p["formulation"] == "total" else ""))
        series.setdefault(label, []).append(p)
    with pdf_pages(pdf) as pages:
        for xkey, xlabel in (("wall_seconds", "wall time [s]"), ("particles", "particles")):
            save_page(pages, cost_page(series, data, xkey, xlabel))
        save_page(pages, error_layers_page(data, ramped, total))
        dyn = data["dynamic"]
        if dyn and dyn.get("restitution_error"):
            save_page(pages, dynamic_page(dyn))
    js = write_json(out_dir / "speed_error.json", data)
    return pdf, js
