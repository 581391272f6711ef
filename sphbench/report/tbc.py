"""The thermal barrier coating report (A.15, thesis Ch. 7; docs/CONTACT3D.md): load against indenter
displacement of the column array, its solid-block baseline and the Hertz sphere check, the gap and friction
sweeps, and plan and side views of the columns at peak load.

JSON keys (reports/tbc.json), lists in sweep order:
    gap_ratio, load_at_one_width_gap        w/t of the tbc_gap points and their load at a depth of one column width
    mu, load_at_one_width_mu                 mu of the tbc_friction points and their load at one column width
    dissipated_energy_mu                     the load-unload loop's area (integral of P d delta, loading minus
                                             unloading) of each tbc_friction point
    gap_load_change                          the largest relative change of the load at one width from the
                                             smallest gap ratio (the thesis: a fall of up to 50% to w/t 0.2)
    mu_load_change                           the same from mu 0 over 0 < mu <= 0.4 (the thesis: a rise of up to 25%)
    mu_recommended, load_at_one_width_mu_recommended, mu_load_change_recommended
                                             the same for the sweep tbc_friction_quadratic: the scheme recommended
                                             for slender bodies (total form, quadratic fit), loading only
    gap_ratio_recommended, load_at_one_width_gap_recommended, gap_load_change_recommended
                                             the same for the sweep tbc_gap_quadratic (that scheme, mu 0)
    tbc_over_block_at_one_width              the tbc case's load at one column width over tbc_block's (both
                                             the thesis's scheme: tbc/appendix over tbc_block/thesis)
    tbc_over_block_at_depth_1_5              the same at a depth of 1.5
    tbc_over_block_at_one_width_recommended  the same at one width with the scheme recommended for slender
                                             bodies (tbc/total_quadratic over tbc_block/total_quadratic)
    residual_load_ratio                      the tbc case (mu 0): mean load over the last 2% of the cycle (back at
                                             the start) over the peak load
    hertz_sphere_error                       hertz_sphere: RMS of (P - P_Hertz) over the RMS of P_Hertz, loading,
                                             delta up to 1 spacing; P_Hertz = 4/3 E* sqrt(R) delta^1.5, E* = E/(1-nu^2)
    hertz_sphere_error_block                 the same with delta the depression of the block's top particle on the
                                             indenter's axis (the stored frames): the block's response without the
                                             penalty's own compliance
                                             (both of the case as written: its first variant, thesis; every
                                             variant's in hertz_sphere_error_variants,
                                             hertz_sphere_error_block_variants)
    particles, cycle_wall_seconds, cycle_particle_steps_per_second   of the tbc case's run
    cycle_steps                              its number of steps (cfl 0.3)
    thesis_dt_cycle_wall_seconds, thesis_dt_cycle_particle_steps_per_second, thesis_dt_cycle_steps
                                             the same of its variant thesis_dt: the thesis's own time step, a
                                             fixed dt = 1 (docs/PHYSICS.md 2.9)
    thesis_dt_load_difference                that variant's load against the case's (tbc/appendix, cfl 0.3):
                                             RMS over the bins of the difference of the mean loads in bins of
                                             0.1 spacings of indenter travel (loading and unloading apart), over
                                             the RMS of the case's binned load
    large_particles, large_columns, large_cycle_wall_seconds, large_cycle_particle_steps_per_second,
    large_peak_load, large_load_at_one_width, large_residual_load_ratio, large_columns_pressed,
    large_peak_memory_bytes                  the same of the tbc_large case (beyond the thesis: 2,025 columns
                                             under a sphere R 80): its columns pressed, those whose top particle
                                             is more than 0.1 spacings lower than at t = 0 in the stored frame
                                             nearest the peak load; its peak memory the run's own record of
                                             its largest resident size (None where the run has none)
    runs                                     per run (the cases' variants, then the sweep points, named
                                             tbc_gap/w_t=<g>, tbc_friction/mu=<m>, tbc_friction_quadratic/mu=<m>,
                                             tbc_gap_quadratic/w_t=<g>):
                                             peak load and its depth, load at depths 1 and 1.5
                                             (load_at_depth_1, load_at_depth_1_5), load at one
                                             width, residual ratio, loop area
Loads are the contact force on the indenter (the force_indenter_<axis> of the run, the indenter's particles'
sum of m a before its velocity is prescribed); the displacement is the prescribed motion integrated from the
spec. A load "at one width" is the mean over the loading branch for delta within 0.1 spacings of the width.
"""
from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict

from ..catalogue import load_all
from ..reference.analytic import hertz_sphere_load
from ..runs import case_of, catalogue_runs
from . import register
from .common import pdf_pages, save_page, write_json
from .inputs import sweep_runs


class Settings(BaseModel):
    """The [report] table of the tbc cases: the indenter and the indented body, the column width, the depth."""

    model_config = ConfigDict(extra="forbid", strict=True)
    indenter: str = "indenter"
    columns: str = "columns"
    column_width: float = 2.0
    depth: float = 3.0
    radius: float | None = None


def _settings(case) -> Settings:
    return Settings(**(case.report or {}))


def displacement(case, t: np.ndarray) -> np.ndarray:
    """The indenter's displacement into the body (along -axis of the last dimension) at times t,
    from its velocity condition and schedule."""
    s = _settings(case)
    cond = next(c for c in case.conditions if c.kind == "velocity" and c.body == s.indenter)
    v = -float(cond.velocity[case.dimension - 1])
    sched = cond.schedule or [(0.0, 1.0)]
    grid = np.linspace(0.0, float(np.max(t)) if len(t) else 0.0, 20001)
    ts = np.array([p[0] for p in sched])
    fs = np.array([p[1] for p in sched])
    # a repeated time is a jump: evaluate just after it (np.interp takes the last value at a repeated x)
    fac = np.interp(grid, ts, fs, left=fs[0], right=fs[-1])
    d = np.concatenate([[0.0], np.cumsum(0.5 * (fac[1:] + fac[:-1]) * np.diff(grid))]) * v
    return np.interp(t, grid, d)


def analyse(ds) -> dict:
    """Measures of one run: the load-displacement curve and what the keys need."""
    case = case_of(ds)
    s = _settings(case)
    ax = "xyz"[case.dimension - 1]
    t = ds.time_of_step.values
    P = ds[f"force_{s.indenter}_{ax}"].values
    d = displacement(case, t)
    k = int(np.argmax(d))
    load, unload = slice(0, k + 1), slice(k, None)
    def at(depth):  # the mean load on loading within 0.1 spacings of a depth
        near = np.abs(d[load] - depth) < 0.1
        return float(P[load][near].mean()) if near.any() else float("nan")

    at_width = at(s.column_width)
    kp = int(np.argmax(P[load]))  # the peak of the loading
    peak = float(P[load][kp]) if k > 0 else float("nan")
    tail = t >= t[-1] - 0.02 * (t[-1] - t[0])
    back = bool(d[-1] < 0.05 * max(d[k], 1e-12))
    area = float(np.trapezoid(P[load], d[load]) - np.trapezoid(P[unload][::-1], d[unload][::-1])) if back else float("nan")
    out = {
        "variant": case.variant, "particles": int(ds.attrs.get("particles", len(ds.mass))),
        "steps": int(ds.attrs.get("steps", 0)), "wall_seconds": float(ds.attrs.get("wall_seconds", float("nan"))),
        "status": ds.attrs.get("status"), "peak_load": peak, "depth_reached": float(d[k]),
        "load_at_one_width": at_width,
        "load_at_depth_1": at(1.0), "load_at_depth_1_5": at(1.5),
        "peak_depth": float(d[load][kp]) if k > 0 else float("nan"),
        "residual_load_ratio": float(P[tail].mean() / peak) if back and peak > 0 else float("nan"),
        "loop_area": area,
        "_t": t, "_d": d, "_P": P, "_k": k,
    }
    ps = out["particles"] * out["steps"] / out["wall_seconds"] if out["wall_seconds"] > 0 else float("nan")
    out["particle_steps_per_second"] = ps
    return out


def binned_load(r: dict, width: float = 0.1) -> np.ndarray:
    """The mean load in bins of ``width`` of indenter travel, loading then unloading, from 0 to the
    depth reached (NaN in a bin without a sample): curves sampled at different steps compared."""
    d, P, k = r["_d"], r["_P"], r["_k"]
    edges = np.arange(0.0, r["depth_reached"] + 1e-9, width)
    out = []
    for branch in (slice(0, k + 1), slice(k, None)):
        dd, pp = d[branch], P[branch]
        for a, b in zip(edges[:-1], edges[1:]):
            inside = (dd >= a) & (dd < b)
            out.append(float(pp[inside].mean()) if inside.any() else float("nan"))
    return np.array(out)


def load_difference(r: dict, ref: dict, width: float = 0.1) -> float | None:
    """Relative RMS difference of r's binned load (binned_load) from ref's, over the bins both have."""
    a, b = binned_load(r, width), binned_load(ref, width)
    if a.shape != b.shape:
        return None
    ok = np.isfinite(a) & np.isfinite(b)
    if not ok.any():
        return None
    return float(np.sqrt(np.mean((a[ok] - b[ok]) ** 2)) / np.sqrt(np.mean(b[ok] ** 2)))


def hertz_error(res: dict, case) -> tuple[float, np.ndarray, np.ndarray]:
    """(relative RMS error against Hertz for delta <= 1 on loading, delta, P_Hertz)."""
    s = _settings(case)
    body = case.body(s.columns)
    E, nu = body.material.E, body.material.nu
    d, P, k = res["_d"], res["_P"], res["_k"]
    sel = (np.arange(len(d)) <= k) & (d > 0) & (d <= 1.0)
    ph = hertz_sphere_load(E / (1.0 - nu * nu), s.radius, d[sel])
    return float(np.sqrt(np.mean((P[sel] - ph) ** 2)) / np.sqrt(np.mean(ph ** 2))), d[sel], ph


def hertz_block_error(ds, res: dict, case) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """The same comparison against the block's own approach: (relative RMS error, delta_block, P, P_Hertz) over
    the stored frames of the loading branch with delta_block in (0, 1]. delta_block is the depression of the
    block's top particle under the indenter's axis (the indenter's displacement less the penalty's penetration
    there); the difference between the two errors is the contact law's own compliance."""
    s = _settings(case)
    names = list(ds.attrs.get("body_names", []))
    body = ds.body.values
    x0, pos, ft = ds.position.values[0], ds.position.values, ds.time.values
    blk, ind = body == names.index(s.columns), body == names.index(s.indenter)
    axis = x0[ind][np.argmin(x0[ind, -1])]
    top = np.flatnonzero(blk)[np.argmin(np.sum((x0[blk, :-1] - axis[:-1]) ** 2, axis=1) - 1e-6 * x0[blk, -1])]
    db = x0[top, -1] - pos[:, top, -1]
    P = np.interp(ft, res["_t"], res["_P"])
    sel = (ft <= res["_t"][res["_k"]]) & (db > 0) & (db <= 1.0)
    mat = case.body(s.columns).material
    ph = hertz_sphere_load(mat.E / (1.0 - mat.nu ** 2), s.radius, db[sel])
    err = float(np.sqrt(np.mean((P[sel] - ph) ** 2)) / np.sqrt(np.mean(ph ** 2))) if sel.any() else float("nan")
    return err, db[sel], P[sel], ph


def _column_members(ds, s) -> list[int]:
    """The member indices of the column array's members (named columns[i,j,k])."""
    return [i for i, nm in enumerate(ds.attrs.get("body_names", [])) if nm.startswith(s.columns + "[")]


def columns_pressed(ds, r, drop: float = 0.1) -> tuple[int, int]:
    """(columns whose top particle is more than ``drop`` lower than at t = 0 in the stored frame
    nearest the run's peak load, columns): how many columns the indenter pushes down."""
    case = case_of(ds)
    s = _settings(case)
    cols = np.array(_column_members(ds, s), np.int64)
    if cols.size == 0 or not np.isfinite(r["peak_load"]):
        return 0, int(cols.size)
    k = int(np.argmax(r["_P"][:r["_k"] + 1]))
    f = int(np.argmin(np.abs(ds.time.values - r["_t"][k])))
    body = ds.body.values
    z0 = ds.position[0, :, -1].values
    z = ds.position[f, :, -1].values
    inc = np.isin(body, cols)
    idx = np.flatnonzero(inc)
    order = idx[np.lexsort((-z0[idx], body[idx]))]  # by column, its highest particle first
    first = np.r_[True, body[order][1:] != body[order][:-1]]
    tops = order[first]
    return int(np.sum(z0[tops] - z[tops] > drop)), int(cols.size)


def _gap_ratio(ds) -> float:
    case = case_of(ds)
    s = _settings(case)
    return float(case.body(s.columns).array.gap[0] / s.column_width)


def _mu(ds) -> float:
    case = case_of(ds)
    return float(case.body(_settings(case).columns).array.mu)


def _change(points, upto) -> float | None:
    """The largest (by size) relative change of the load at one width from the sweep's
    smallest x (gap ratio or mu) over the points with x <= upto (every point when None)."""
    pts = sorted((x, r["load_at_one_width"]) for x, r in points if np.isfinite(r["load_at_one_width"]))
    if len(pts) < 2:
        return None
    base = pts[0][1]
    ch = [y / base - 1.0 for x, y in pts[1:] if upto is None or x <= upto + 1e-12]
    return float(max(ch, key=abs)) if ch else None


# ---------------------------------------------------------------- pages
def _curve_page(curves, title):
    import matplotlib.pyplot as plt

    if not curves:
        return None
    fig, axs = plt.subplots(1, 1, figsize=(7, 5))
    for label, r, extra in curves:
        k = r["_k"]
        line, = axs.plot(r["_d"][:k + 1], r["_P"][:k + 1], lw=0.8, label=f"{label} loading")
        if len(r["_d"]) - k > 1:  # a loading-only run has no unloading branch
            axs.plot(r["_d"][k:], r["_P"][k:], lw=0.8, ls="--", color=line.get_color(), label=f"{label} unloading")
        if extra is not None:
            axs.plot(extra[0], extra[1], "k:", lw=1.5, label=extra[2])
    axs.set_xlabel("indenter displacement delta (spacings)")
    axs.set_ylabel("load P")
    axs.grid(alpha=0.3)
    axs.legend(fontsize=7)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig


def _hertz_page(curves, hz, hzb, err, err_block):
    """hertz_sphere: the load against the indenter's displacement and against the block's own approach, with Hertz."""
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.5))
    for label, r in curves:
        k = r["_k"]
        a1.plot(r["_d"][:k + 1], r["_P"][:k + 1], lw=0.8, label=f"{label} loading")
        a1.plot(r["_d"][k:], r["_P"][k:], lw=0.8, ls="--", label=f"{label} unloading")
    a1.plot(hz[0], hz[1], "k:", lw=1.5, label=hz[2])
    a1.set_xlabel("indenter displacement past first touch delta (spacings)")
    a1.set_title(f"against the indenter: relative RMS error for delta <= 1: {err:.3f}", fontsize=8)
    db, pb, E_star, R = hzb
    a2.plot(db, pb, "o", ms=3, label="SPH (stored frames, loading)")
    dd = np.linspace(0.0, 1.0, 50)
    a2.plot(dd, hertz_sphere_load(E_star, R, dd), "k:", lw=1.5, label=hz[2])
    a2.set_xlabel("depression of the block's top particle on the axis (spacings)")
    a2.set_title(f"against the block's own approach: relative RMS error {err_block:.3f}", fontsize=8)
    for ax in (a1, a2):
        ax.set_ylabel("load P")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"{curves[0][0]}: a rigid sphere (a shell of particles) into an elastic block, against Hertz",
                 fontsize=9)
    fig.tight_layout()
    return fig


def _trend_page(series, xlabel, ylabel, title):
    """One line per (label, x, y) of series that has points."""
    import matplotlib.pyplot as plt

    series = [sr for sr in series if sr[1]]
    if not series:
        return None
    fig, axs = plt.subplots(1, 1, figsize=(6, 4.5))
    for label, x, y in series:
        axs.plot(x, y, "o-", label=label)
    axs.legend(fontsize=7)
    axs.set_xlabel(xlabel)
    axs.set_ylabel(ylabel)
    axs.grid(alpha=0.3)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig


def _views_page(ds, r, title):
    """Plan view (one square per column, coloured by its largest lateral displacement) and side view
    (the particles of the central row of columns, coloured by their lateral displacement) at peak load."""
    import matplotlib.pyplot as plt

    case = case_of(ds)
    s = _settings(case)
    ft = ds.time.values
    f = int(np.argmin(np.abs(ft - r["_t"][r["_k"]])))
    x0, x = ds.position.values[0], ds.position.values[f]
    lat = np.hypot(x[:, 0] - x0[:, 0], x[:, 1] - x0[:, 1])
    names = list(ds.attrs.get("body_names", []))
    body = ds.body.values
    cols = _column_members(ds, s)
    if not cols:
        return None
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 5), gridspec_kw={"width_ratios": [1, 1.3]})
    cx = np.array([x0[body == c, 0].mean() for c in cols])
    cy = np.array([x0[body == c, 1].mean() for c in cols])
    cm = np.array([lat[body == c].max() for c in cols])
    nx = len(np.unique(np.round(cx, 6)))  # columns along x: squares 60 points^2 at A.15's 15
    sc = a1.scatter(cx, cy, c=cm, marker="s", s=60.0 * (15.0 / max(nx, 1)) ** 2, cmap="viridis")
    fig.colorbar(sc, ax=a1, label="largest lateral displacement of the column")
    a1.set_aspect("equal")
    a1.set_xlabel("x")
    a1.set_ylabel("y")
    a1.set_title(f"plan view at peak load (t = {ft[f]:.0f})", fontsize=8)
    ymid = np.median(cy)
    row = np.isin(body, [c for c, yy in zip(cols, cy) if abs(yy - ymid) < 1.5])
    sc2 = a2.scatter(x[row, 0], x[row, 2], c=lat[row], s=3, cmap="viridis")
    ind = np.isin(body, [i for i, nm in enumerate(names) if nm == s.indenter])
    a2.scatter(x[ind, 0], x[ind, 2], s=2, color="0.6")
    fig.colorbar(sc2, ax=a2, label="lateral displacement")
    a2.set_xlabel("x")
    a2.set_ylabel("z")
    a2.set_title("side view: the central row of columns", fontsize=8)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig


@register("tbc", settings=Settings, cases=["tbc", "tbc_block", "hertz_sphere", "tbc_large"],
          sweeps=["tbc_gap", "tbc_friction", "tbc_friction_quadratic", "tbc_gap_quadratic"])
def report(name: str, out_dir):
    tbc = catalogue_runs("tbc")
    block = catalogue_runs("tbc_block")
    hertz = catalogue_runs("hertz_sphere")
    large = catalogue_runs("tbc_large")
    gaps = sweep_runs("tbc_gap")
    fric = sweep_runs("tbc_friction")
    fric_q = sweep_runs("tbc_friction_quadratic")
    gaps_q = sweep_runs("tbc_gap_quadratic")
    if not (tbc or block or hertz or gaps or fric or fric_q or gaps_q):
        raise FileNotFoundError("no complete run of tbc, tbc_block, hertz_sphere or their sweeps: "
                                "run `sphbench run hertz_sphere` (or tbc, tbc_block, `sphbench sweep tbc_gap`) first")
    seen = {}  # a sweep point with the case's own spec is the case's run: analysed once

    def once(ds):
        key = ds.encoding.get("source") or id(ds)
        if key not in seen:
            seen[key] = analyse(ds)
        return seen[key]

    res = {f"tbc/{v}": once(ds) for v, ds in tbc.items()}
    res.update({f"tbc_block/{v}": once(ds) for v, ds in block.items()})
    res.update({f"hertz_sphere/{v}": once(ds) for v, ds in hertz.items()})
    res.update({f"tbc_large/{v}": once(ds) for v, ds in large.items()})
    gap_res = [(_gap_ratio(ds), once(ds)) for _, ds in gaps]
    mu_res = [(_mu(ds), once(ds)) for _, ds in fric]
    mu_q = [(_mu(ds), once(ds)) for _, ds in fric_q]
    gap_q = [(_gap_ratio(ds), once(ds)) for _, ds in gaps_q]
    base = res.get("tbc/appendix")

    def over_block(col, block, q):
        a, b = res.get(col), res.get(block)
        return a[q] / b[q] if a and b else None

    out = {
        "gap_ratio": [g for g, _ in gap_res],
        "load_at_one_width_gap": [r["load_at_one_width"] for _, r in gap_res],
        "mu": [m for m, _ in mu_res],
        "load_at_one_width_mu": [r["load_at_one_width"] for _, r in mu_res],
        "dissipated_energy_mu": [r["loop_area"] for _, r in mu_res],
        "gap_load_change": _change(gap_res, None),
        "mu_load_change": _change(mu_res, 0.4),
        "mu_recommended": [m for m, _ in mu_q],
        "load_at_one_width_mu_recommended": [r["load_at_one_width"] for _, r in mu_q],
        "mu_load_change_recommended": _change(mu_q, 0.4),
        "gap_ratio_recommended": [g for g, _ in gap_q],
        "load_at_one_width_gap_recommended": [r["load_at_one_width"] for _, r in gap_q],
        "gap_load_change_recommended": _change(gap_q, None),
        "tbc_over_block_at_one_width": over_block("tbc/appendix", "tbc_block/thesis", "load_at_one_width"),
        "tbc_over_block_at_depth_1_5": over_block("tbc/appendix", "tbc_block/thesis", "load_at_depth_1_5"),
        "tbc_over_block_at_one_width_recommended": over_block("tbc/total_quadratic", "tbc_block/total_quadratic",
                                                              "load_at_one_width"),
        "residual_load_ratio": base["residual_load_ratio"] if base else None,
        "hertz_sphere_error": None,
        "hertz_sphere_error_block": None,
        "hertz_sphere_error_variants": {},
        "hertz_sphere_error_block_variants": {},
        "particles": base["particles"] if base else None,
        "cycle_wall_seconds": base["wall_seconds"] if base else None,
        "cycle_particle_steps_per_second": base["particle_steps_per_second"] if base else None,
        "cycle_steps": base["steps"] if base else None,
    }
    tdt = res.get("tbc/thesis_dt")
    out.update({
        "thesis_dt_cycle_wall_seconds": tdt["wall_seconds"] if tdt else None,
        "thesis_dt_cycle_particle_steps_per_second": tdt["particle_steps_per_second"] if tdt else None,
        "thesis_dt_cycle_steps": tdt["steps"] if tdt else None,
        "thesis_dt_load_difference": load_difference(tdt, base) if tdt and base else None,
    })
    big, big_ds = res.get("tbc_large/appendix"), large.get("appendix")
    pressed, ncols = columns_pressed(big_ds, big) if big else (None, None)
    def of_big(q):
        return big[q] if big else None

    out.update({
        "large_particles": of_big("particles"), "large_columns": ncols,
        "large_cycle_wall_seconds": of_big("wall_seconds"),
        "large_cycle_particle_steps_per_second": of_big("particle_steps_per_second"),
        "large_peak_load": of_big("peak_load"), "large_load_at_one_width": of_big("load_at_one_width"),
        "large_residual_load_ratio": of_big("residual_load_ratio"), "large_columns_pressed": pressed,
        "large_peak_memory_bytes": (int(big_ds.attrs["peak_memory_bytes"])
                                    if big and "peak_memory_bytes" in big_ds.attrs else None),
    })
    hertz_pages = []
    first = next((c.variant or "base" for c in load_all("hertz_sphere")), None)  # the case as written
    for v, ds in hertz.items():
        case = case_of(ds)
        r = res[f"hertz_sphere/{v}"]
        err, dh, ph = hertz_error(r, case)
        eb, db, pb, _ = hertz_block_error(ds, r, case)
        r["hertz_error"], r["hertz_error_block"] = err, eb
        mat = case.body(_settings(case).columns).material
        hertz_pages.append((v, r, (dh, ph, "Hertz 4/3 E* sqrt(R) delta^1.5"),
                            (db, pb, mat.E / (1.0 - mat.nu ** 2), _settings(case).radius), err, eb))
        if v == first:
            out["hertz_sphere_error"], out["hertz_sphere_error_block"] = err, eb
        out["hertz_sphere_error_variants"][v] = err
        out["hertz_sphere_error_block_variants"][v] = eb
    swept = ([(f"tbc_gap/w_t={g:g}", r) for g, r in gap_res] + [(f"tbc_friction/mu={m:g}", r) for m, r in mu_res]
             + [(f"tbc_friction_quadratic/mu={m:g}", r) for m, r in mu_q]
             + [(f"tbc_gap_quadratic/w_t={g:g}", r) for g, r in gap_q])
    out["runs"] = {k: {q: val for q, val in r.items() if not q.startswith("_")} for k, r in [*res.items(), *swept]}
    pdf = out_dir / f"{name}.pdf"
    with pdf_pages(pdf) as pages:
        save_page(pages, _curve_page([(k, r, None) for k, r in res.items() if k.startswith(("tbc/", "tbc_block/"))],
                                     "A.15 load against indenter displacement: each tbc variant run\n(appendix: mu 0; "
                                     "mu0.2; total_quadratic; thesis_dt: appendix at dt = 1)\nand the solid block with each "
                                     "scheme (tbc_block: thesis, total_quadratic; Figs 7.5a, 7.7)"))
        save_page(pages, _curve_page([(f"tbc_friction mu {m:g}", r, None) for m, r in mu_res],
                                     "A.15 load against displacement at each mu, w/t 0.01 (tbc_friction; Fig. 7.7)"))
        save_page(pages, _curve_page([(f"tbc_friction_quadratic mu {m:g}", r, None) for m, r in mu_q],
                                     "A.15 loading to one column width at each mu, w/t 0.01,\nthe total form with the "
                                     "quadratic fit (tbc_friction_quadratic)"))
        save_page(pages, _curve_page([(f"tbc_gap w/t {g:g}", r, None) for g, r in gap_res],
                                     "A.15 loading to one column width at each gap ratio, mu 0 (sweep tbc_gap)"))
        save_page(pages, _curve_page([(f"tbc_gap_quadratic w/t {g:g}", r, None) for g, r in gap_q],
                                     "A.15 loading to one column width at each gap ratio, mu 0,\nthe total form with "
                                     "the quadratic fit (tbc_gap_quadratic)"))
        for v, r, hz, hzb, err, eb in hertz_pages:
            save_page(pages, _hertz_page([(f"hertz_sphere/{v}", r)], hz, hzb, err, eb))
        thesis, recommended = "thesis scheme (appendix)", "total form, quadratic fit (total_quadratic)"
        save_page(pages, _trend_page([(thesis, out["gap_ratio"], out["load_at_one_width_gap"]),
                                      (recommended, out["gap_ratio_recommended"],
                                       out["load_at_one_width_gap_recommended"])], "gap ratio w/t",
                                     "load at a depth of one column width", "Fig. 7.6: load against gap ratio (mu 0)"))
        save_page(pages, _trend_page([(thesis, out["mu"], out["load_at_one_width_mu"]),
                                      (recommended, out["mu_recommended"], out["load_at_one_width_mu_recommended"])],
                                     "mu", "load at a depth of one column width",
                                     "Fig. 7.8: load against mu (w/t 0.01)"))
        save_page(pages, _trend_page([(thesis, out["mu"], out["dissipated_energy_mu"])], "mu",
                                     "energy dissipated per cycle", "loop area against mu (w/t 0.01)"))
        for v, ds in tbc.items():
            save_page(pages, _views_page(ds, res[f"tbc/{v}"], f"tbc/{v}: columns at peak load (Fig. 7.4)"))
        if big:
            save_page(pages, _curve_page([("tbc_large", big, None)] + ([("tbc (15 x 11)", base, None)] if base else []),
                                         f"beyond the thesis: tbc_large, {ncols:,} columns ({big['particles']:,} "
                                         f"particles) under a sphere R 80, loaded and withdrawn,\n{pressed} columns "
                                         f"pressed down at peak load; with the A.15 array (tbc, 15 x 11)"))
            save_page(pages, _views_page(big_ds, big, "tbc_large: columns at peak load"))
        for (m, r), (_, ds) in zip(mu_q, fric_q):
            save_page(pages, _views_page(ds, r, f"tbc_friction_quadratic mu {m:g} (total form, quadratic fit): columns "
                                                f"at the deepest point of its loading (Fig. 7.4)"))
    js = write_json(out_dir / f"{name}.json", out)
    return pdf, js
