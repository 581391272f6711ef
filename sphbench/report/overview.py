"""The overview of a case that has no report of its own: what every run can be checked by.

`sphbench report NAME` writes it for a case (of a catalogue folder of one's own, or a
case file: `sphbench report my_case.toml`) that no registered report reads. It knows
nothing of the case's reference; it shows what holds for every run:

* energy: kinetic, strain and their sum against time (with dissipation off and no
  condition doing work, the sum is constant);
* linear momentum against time: constant when no condition or body force acts;
* the largest particle speed (an instability shows as its sudden growth) and the step;
* each condition's force (the sum of m a over its particles, the per-step diagnostic
  ``force_<condition>_<axis>``) against time and, for a condition whose particles move,
  against their mean displacement from frame 0 (a load-displacement curve);
* the particles at the last frame and at the frame of the largest condition force,
  coloured by von Mises stress (3D: a plan view and a side view).

Measures (reports/<name>.json, one entry per variant under ``variants``):
    status, message, particles, steps, t_end, wall_seconds, dt_min, dt_max
    energy_start, energy_end        KE + SE at the first and last diagnostic row
    energy_change                   (energy_end - energy_start) / the largest KE + SE
    kinetic_energy_max, strain_energy_max
    momentum_drift                  max over the diagnostic rows of |p - p(first row)|, over
                                    sum m |v| at t = 0 (the momentum's scale); null where a
                                    condition or a body force acts (momentum is not conserved)
    max_speed_max, max_speed_end
    conditions                      condition -> {force_peak (the row of largest |F|),
                                    force_end, displacement_end (mean of its particles,
                                    last frame)}
    von_mises_max_end               the largest von Mises stress at the last frame
    fields_max_end                  each stored per-particle field (damage, plastic
                                    strain, ...) -> its largest value at the last frame
"""
from __future__ import annotations

import textwrap

import numpy as np

from ..runs import case_of
from .common import finish, pdf_pages, save_page, write_json


def _von_mises(sig: np.ndarray) -> np.ndarray:
    """(..., 3, 3) stress -> von Mises stress sqrt(3/2 s:s), s the deviator."""
    p = np.trace(sig, axis1=-2, axis2=-1) / 3.0
    s = sig - p[..., None, None] * np.eye(3)
    return np.sqrt(1.5 * np.sum(s * s, axis=(-2, -1)))


def _stress3(ds, k: int) -> np.ndarray:
    """The frame's stress as (particle, 3, 3): a 2D run's in-plane tensor with its stored
    out-of-plane component."""
    sig = ds.stress.values[k]
    if sig.shape[-1] == 3:
        return sig
    out = np.zeros(sig.shape[:-2] + (3, 3))
    out[..., :2, :2] = sig
    if "stress_zz" in ds:
        out[..., 2, 2] = ds.stress_zz.values[k]
    return out


def _condition_particles(case) -> tuple[list[str], np.ndarray]:
    """Names of the run's conditions and each particle's condition index (-1: none), as
    the scene that ran it assigns them."""
    from ..scene import build_scene

    sc = build_scene(case)
    return list(sc.cond_names), np.asarray(sc.cond)


def analyse(ds, case, cnames: list[str], cidx: np.ndarray | None) -> dict:
    """The measures of one run of ``case`` (case_of(ds)); cnames, cidx from
    :func:`_condition_particles`."""
    axes = list(ds.axis.values)
    t = ds.time_of_step.values
    ke = ds.kinetic_energy.values
    se = ds.strain_energy.values
    e = ke + se
    x = ds.position.values
    v0 = ds.velocity.values[0]
    m = ds.mass.values
    p = np.stack([ds[f"momentum_{a}"].values for a in axes], axis=1) if len(t) else np.zeros((0, len(axes)))
    names = list(ds.attrs.get("condition_names", []))
    external = bool(names) or case.physics.body_force is not None
    p_scale = float(np.sum(m * np.linalg.norm(v0, axis=1)))
    drift = None
    if not external and len(t) and p_scale > 0:
        drift = float(np.max(np.linalg.norm(p - p[0], axis=1)) / p_scale)
    conds = {}
    for c in names:
        cols = [f"force_{c}_{a}" for a in axes]
        if not all(col in ds for col in cols) or not len(t):
            continue
        f = np.stack([ds[col].values for col in cols], axis=1)
        k = int(np.argmax(np.linalg.norm(f, axis=1)))
        sel = cidx == cnames.index(c) if c in cnames else np.zeros(len(m), bool)
        disp = (x[-1, sel] - x[0, sel]).mean(axis=0) if sel.any() else np.zeros(len(axes))
        conds[c] = {"force_peak": f[k].tolist(), "time_of_peak": float(t[k]), "force_end": f[-1].tolist(),
                    "displacement_end": disp.tolist()}
    fields = {a: float(np.nanmax(ds[a].values[-1])) for a in _fields(ds)}
    emax = float(np.max(e)) if len(e) else 0.0
    return {
        "variant": ds.attrs.get("variant") or "base",
        "status": ds.attrs.get("status"),
        "message": ds.attrs.get("message") or "",
        "particles": int(ds.attrs["particles"]),
        "dimension": int(ds.attrs.get("dimension", len(axes))),
        "steps": int(ds.attrs.get("steps", len(t))),
        "t_end": float(t[-1]) if len(t) else 0.0,
        "wall_seconds": float(ds.attrs.get("wall_seconds", float("nan"))),
        "dt_min": ds.attrs.get("dt_min"),
        "dt_max": ds.attrs.get("dt_max"),
        "energy_start": float(e[0]) if len(e) else None,
        "energy_end": float(e[-1]) if len(e) else None,
        "energy_change": float((e[-1] - e[0]) / emax) if emax > 0 else None,
        "kinetic_energy_max": float(np.max(ke)) if len(ke) else None,
        "strain_energy_max": float(np.max(se)) if len(se) else None,
        "external_forces": external,
        "momentum_drift": drift,
        "max_speed_max": float(np.max(ds.max_speed.values)) if len(t) else None,
        "max_speed_end": float(ds.max_speed.values[-1]) if len(t) else None,
        "conditions": conds,
        "von_mises_max_end": float(np.max(_von_mises(_stress3(ds, -1)))),
        "fields_max_end": fields,
    }


def _series_page(ds, label: str):
    import matplotlib.pyplot as plt

    axes_names = list(ds.axis.values)
    t = ds.time_of_step.values
    fig, ax = plt.subplots(2, 2, figsize=(10, 7))
    ke, se = ds.kinetic_energy.values, ds.strain_energy.values
    ax[0, 0].plot(t, ke, label="kinetic")
    ax[0, 0].plot(t, se, label="strain")
    ax[0, 0].plot(t, ke + se, "k", lw=1.2, label="sum")
    ax[0, 0].set_ylabel("energy")
    for a in axes_names:
        ax[0, 1].plot(t, ds[f"momentum_{a}"].values, label=f"p_{a}")
    ax[0, 1].set_ylabel("linear momentum")
    ax[1, 0].semilogy(t, np.maximum(ds.max_speed.values, 1e-300), label="largest speed")
    ax[1, 0].set_ylabel("speed")
    ax[1, 1].plot(t, ds.dt.values, label="dt")
    ax[1, 1].set_ylabel("time step")
    return finish(fig, ax, "time", f"{label}: energy, momentum, largest speed and step "
                  f"({ds.attrs.get('status')}, {int(ds.attrs.get('steps', len(t)))} steps)")


def _conditions_page(ds, label: str, measures: dict, cnames, cidx):
    import matplotlib.pyplot as plt

    conds = measures["conditions"]
    if not conds:
        return None
    axes_names = list(ds.axis.values)
    t = ds.time_of_step.values
    tf = ds.time.values
    x = ds.position.values
    fig, ax = plt.subplots(len(conds), 2, figsize=(10, 3.2 * len(conds)), squeeze=False)
    for r, c in enumerate(conds):
        f = np.stack([ds[f"force_{c}_{a}"].values for a in axes_names], axis=1)
        for k, a in enumerate(axes_names):
            ax[r, 0].plot(t, f[:, k], label=f"F_{a}")
        ax[r, 0].set_ylabel(f"force on {c}")
        ax[r, 0].set_xlabel("time")
        sel = cidx == cnames.index(c)
        u = (x[:, sel] - x[0, sel]).mean(axis=1)  # (frame, axis)
        a = int(np.argmax(np.abs(u).max(axis=0)))
        if np.abs(u[:, a]).max() > 0:
            # the frames' mean displacement, interpolated to the diagnostic rows; drawn
            # along the way the condition moves, against the force that resists it (an
            # indenter pushed down: -u_z against F_z; rows pulled in +x: u_x against -F_x)
            ua = np.interp(t, tf, u[:, a])
            sgn = 1.0 if ua[np.argmax(np.abs(ua))] >= 0 else -1.0
            an = axes_names[a]
            ax[r, 1].plot(sgn * ua, -sgn * f[:, a], label=f"{'-' if sgn > 0 else ''}F_{an}")
            ax[r, 1].set_xlabel(f"{'' if sgn > 0 else '-'}mean displacement of {c} along {an} (frames, interpolated)")
            ax[r, 1].set_ylabel("force resisting the motion")
        else:
            ax[r, 1].text(0.5, 0.5, f"{c}: its particles do not move", ha="center", va="center",
                          transform=ax[r, 1].transAxes)
            ax[r, 1].set_xlabel("displacement")
        for q in ax[r]:
            q.grid(alpha=0.3)
            if q.get_legend_handles_labels()[0]:
                q.legend(fontsize=7)
    fig.suptitle(f"{label}: the conditions' forces (sum of m a over their particles)", fontsize=9)
    fig.tight_layout()
    return fig


def _fields(ds) -> list[str]:
    """The run's stored per-particle fields (damage, plastic strain, ...): not the density,
    nor a 2D run's out-of-plane stress (part of the von Mises stress)."""
    return [a for a in ds.data_vars if ds[a].dims == ("time", "particle") and a not in ("density", "stress_zz")]


def _views_page(ds, label: str, measures: dict, cidx):
    """The particles at the largest condition force's frame and at the last, coloured by
    von Mises stress; then the last frame coloured by each stored field."""
    import matplotlib.pyplot as plt

    nf = len(ds.time)
    frames = [nf - 1]
    conds = measures["conditions"]
    if conds:  # the frame nearest the largest force of any condition
        top = max(conds.values(), key=lambda c: float(np.linalg.norm(c["force_peak"])))
        k = int(np.argmin(np.abs(ds.time.values - top["time_of_peak"])))
        if 0 < k < nf - 1:  # frame 0 is the unstressed start
            frames.insert(0, k)
    rows = [(k, "von Mises stress", _von_mises(_stress3(ds, k))) for k in frames]
    rows += [(nf - 1, a.replace("_", " "), ds[a].values[-1]) for a in _fields(ds)]
    dim = ds.position.shape[-1]
    xall = ds.position.values
    # particles a condition moves (an indenter, a punch, pulled rows) are drawn in grey
    # behind the rest, so that they hide nothing they press on
    moved = np.zeros(xall.shape[1], bool)
    if cidx is not None:
        moved = (cidx >= 0) & (np.abs(xall[-1] - xall[0]).max(axis=1) > 0)
        moved |= (cidx >= 0) & (np.abs(xall[frames[0]] - xall[0]).max(axis=1) > 0)
    cols = 1 if dim == 2 else 2
    width = 5.2
    fig, ax = plt.subplots(len(rows), cols, figsize=(width * cols, 4.0 * len(rows)), squeeze=False)
    dx = float(ds.attrs.get("spacing", 1.0))
    views = [(0, 1, "x", "y")] if dim == 2 else [(0, 1, "x", "y"), (0, 2, "x", "z")]
    rest0 = np.flatnonzero(~moved)
    mv = np.flatnonzero(moved)
    span = np.ptp(xall, axis=(0, 1))  # each axis's extent over all frames
    # per view, a marker about a spacing across
    sizes = [(0.6 * width * 72.0 * dx / (max(float(span[i]), float(span[j]), dx) + 2 * dx)) ** 2
             for i, j, _, _ in views]
    for r, (k, what, val) in enumerate(rows):
        x = xall[k]
        for c, (i, j, a, b) in enumerate(views):
            q = ax[r, c]
            size = sizes[c]
            rest = rest0
            if dim == 3:  # the particles nearest the viewer last: highest z (plan), lowest y (side)
                depth = 3 - i - j
                key = x[rest, depth] if depth == 2 else -x[rest, depth]
                rest = rest[np.argsort(key, kind="stable")]
            if len(mv):
                q.scatter(x[mv, i], x[mv, j], s=size, c="0.82", linewidths=0)
            im = q.scatter(x[rest, i], x[rest, j], c=val[rest], s=size, cmap="viridis", linewidths=0)
            q.set_aspect("equal")
            q.set_xlabel(a)
            q.set_ylabel(b)
            view = "plan" if dim == 3 and j == 1 else ("side" if dim == 3 else "particles")
            q.set_title(f"{view}, t = {float(ds.time.values[k]):.4g}: {what}", fontsize=8)
            fig.colorbar(im, ax=q, shrink=0.8, label=what)
    grey = "; grey: particles a condition moves" if len(mv) else ""
    title = f"{label}: the particles at the largest condition force and at the end{grey}"
    fig.suptitle(textwrap.fill(title, 60 * cols), fontsize=9)  # one panel wide in 2D: wrapped to fit
    fig.tight_layout()
    return fig


def report(name: str, out_dir, runs: dict):
    """Write <out_dir>/<name>.pdf and .json for ``runs`` (variant -> dataset)."""
    from pathlib import Path

    out_dir = Path(out_dir)
    measures = {}
    pdf = out_dir / f"{name}.pdf"
    with pdf_pages(pdf) as pages:
        for key, ds in runs.items():
            label = f"{name}/{key}" if key != "base" else name
            case = case_of(ds)
            cnames, cidx = _condition_particles(case) if ds.attrs.get("condition_names") else ([], None)
            mm = analyse(ds, case, cnames, cidx)
            measures[key] = mm
            save_page(pages, _series_page(ds, label))
            if mm["conditions"]:
                save_page(pages, _conditions_page(ds, label, mm, cnames, cidx))
            save_page(pages, _views_page(ds, label, mm, cidx))
    js = write_json(out_dir / f"{name}.json", {"case": name, "report": "overview", "variants": measures})
    return pdf, js
