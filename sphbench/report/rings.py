"""Colliding rubber rings (A.5): snapshots before, during and after contact, and a
fracture measure with the tensile-instability correction off and on.

Measures (reports/rubber_rings.json, per variant under ``variants``; the contract
keys ``fracture_measure`` and ``fractured`` also at the top level, by variant):
    fracture_measure    pairs of particles of the same ring that were first or second
                        lattice neighbours at t = 0 (closer than 1.5 dx) and at the
                        last frame are further apart than the kernel support 2h (they
                        no longer interact: a crack or a torn-off particle)
    fracture_fraction   the same over the number of such pairs
    fracture_max        the largest count over the run, and fracture_onset_time, the
                        first frame with a broken pair
    fractured           fracture_measure > 0
    stretched_pairs     first neighbours (1 dx apart at t = 0) now more than 2 dx apart
                        (local strain above 100%: voids the kernel still bridges)
    fragments           connected pieces of each ring at the last frame (within 2h)
    rebounded           the rings are apart (closest distance > 2h) at the last frame
    restitution         relative x-velocity of the rings' centres of mass after / before
    min_gap, contact_time (first and last frame within 2h)
    stress_sweep        (when sweeps/rings_stress has runs) per variant, lists over the
                        artificial-stress eps of fracture_measure, fracture_max,
                        rebounded and restitution
"""
from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict

from .. import measures
from ..runs import case_of, catalogue_runs, reported
from . import register
from .common import finish, pdf_pages, save_page, write_json
from .inputs import sweep_cases



def analyse(ds) -> dict:
    case = case_of(ds)
    x = ds.position.values
    body = ds.body.values
    t = ds.time.values
    cutoff = 2.0 * case.h
    sp = case.spacing
    fh = measures.fracture_history(ds, radius=1.5 * sp, cutoff=cutoff)
    near = measures.initial_pairs(x[0], body, 1.0 * sp)
    stretched = int(measures.broken_pairs(x[-1], near, 2.0 * sp).sum())
    gaps = np.array([measures.min_distance(x[k, body == 0], x[k, body == 1]) for k in range(len(t))])
    touching = np.flatnonzero(gaps < cutoff)
    P = measures.body_momenta(ds)
    M = measures.body_masses(ds)
    v_rel0 = P[0, 0, 0] / M[0] - P[0, 1, 0] / M[1]
    v_rel1 = P[-1, 0, 0] / M[0] - P[-1, 1, 0] / M[1]
    broken = fh["broken"]
    onset = np.flatnonzero(broken > 0)
    frag = measures.fragments(x[-1], body, cutoff)
    a = case.physics.artificial_stress
    return {
        "variant": ds.attrs.get("variant") or "base",
        "status": ds.attrs.get("status"),
        "artificial_stress": None if a is None else {"n": a.n, "eps": a.eps},
        "particles_per_ring": [int((body == k).sum()) for k in range(int(body.max()) + 1)],
        "fracture_measure": int(broken[-1]),
        "fracture_fraction": float(broken[-1] / max(fh["pairs"], 1)),
        "initial_pairs": fh["pairs"],
        "fracture_max": int(broken.max()),
        "fracture_onset_time": float(t[onset[0]]) if len(onset) else None,
        "fractured": bool(broken[-1] > 0),
        "stretched_pairs": stretched,
        "fragments": frag,
        "rebounded": bool(gaps[-1] > cutoff),
        "restitution": float(-v_rel1 / v_rel0),
        "min_gap": float(gaps.min()),
        "contact_time": [float(t[touching[0]]), float(t[touching[-1]])] if len(touching) else None,
        "t_end": float(t[-1]),
        "steps": int(ds.attrs["steps"]),
        "_t": t,
        "_x": x,
        "_body": body,
        "_gaps": gaps,
        "_broken": broken,
        "_cutoff": cutoff,
    }


def _snap_frames(r):
    """Frames before, during (closest approach) and after contact, and the last."""
    g, t = r["_gaps"], r["_t"]
    touch = np.flatnonzero(g < r["_cutoff"])
    if len(touch) == 0:
        return [0, len(t) // 2, len(t) - 1]
    before = max(touch[0] - 1, 0)
    during = int(touch[0] + (touch[-1] - touch[0]) // 2)
    after = touch[-1] + 1 if touch[-1] + 1 < len(t) else len(t) - 1
    return sorted({before, during, after, len(t) - 1})


def stress_sweep(name: str) -> dict:
    """The points of the case's sweeps that vary the artificial stress (sweeps/
    rings_stress.toml), analysed: variant -> lists over eps, sorted."""
    rows = {}
    for ds in reported(sweep_cases(name)).values():
        a = case_of(ds).physics.artificial_stress
        if a is None:
            continue
        r = analyse(ds)
        rows.setdefault(r["variant"], []).append((a.eps, r))
    out = {}
    for v, items in sorted(rows.items()):
        items.sort(key=lambda e: e[0])
        out[v] = {"eps": [e for e, _ in items],
                  "fracture_measure": [r["fracture_measure"] for _, r in items],
                  "fracture_max": [r["fracture_max"] for _, r in items],
                  "rebounded": [r["rebounded"] for _, r in items],
                  "restitution": [r["restitution"] for _, r in items]}
    return out


def snapshots_page(v: str, r: dict):
    """One variant's rings at the snapshot frames, the particles of broken initial-neighbour pairs circled."""
    import matplotlib.pyplot as plt

    ks = _snap_frames(r)
    x, b = r["_x"], r["_body"]
    # particles whose initial-neighbour pairs broke, marked
    pairs = measures.initial_pairs(x[0], b, 1.5)
    fig, axes = plt.subplots(len(ks), 1, figsize=(8.5, 2.6 * len(ks)))
    axes = np.atleast_1d(axes)
    for ax, k in zip(axes, ks):
        br = pairs[measures.broken_pairs(x[k], pairs, r["_cutoff"])]
        mark = np.zeros(len(b), bool)
        mark[br.ravel()] = True
        for kk, colr in ((0, "tab:blue"), (1, "tab:red")):
            p = x[k, b == kk]
            ax.scatter(p[:, 0], p[:, 1], s=0.6, c=colr)
        ax.scatter(x[k, mark, 0], x[k, mark, 1], s=5, facecolors="none", edgecolors="k", lw=0.4)
        ax.set_aspect("equal")
        ax.set_title(f"{v}: t = {r['_t'][k]:.0f}, closest distance {r['_gaps'][k]:.2f}, "
                     f"broken neighbour pairs {r['_broken'][k]} (circled)", fontsize=8)
        ax.tick_params(labelsize=6)
    fig.tight_layout()
    return fig


def fracture_page(res: dict):
    """Broken initial-neighbour pairs and the closest A-B distance of every variant against time."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for v, r in res.items():
        axes[0].plot(r["_t"], r["_broken"], label=f"{v}: {r['fracture_measure']} at the end")
        axes[1].plot(r["_t"], r["_gaps"], label=f"{v}: {'rebounded' if r['rebounded'] else 'not apart'}")
    axes[1].axhline(3.0, color="k", lw=0.6, ls=":")
    axes[0].set_ylabel("broken initial-neighbour pairs (beyond 2h)")
    axes[1].set_ylabel("closest A-B distance")
    axes[1].set_yscale("log")
    return finish(fig, axes, "time", "Fracture measure and contact, artificial stress off / on")


def stress_sweep_page(sweep: dict):
    """Fracture and restitution against the artificial-stress coefficient (sweeps/rings_stress)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for v, s in sweep.items():
        axes[0].plot(s["eps"], s["fracture_measure"], "o-", label=f"{v}: at the end")
        axes[0].plot(s["eps"], s["fracture_max"], "x:", label=f"{v}: largest over the run")
        axes[1].plot(s["eps"], s["restitution"], "o-", label=v)
    axes[0].set_ylabel("broken initial-neighbour pairs")
    axes[1].set_ylabel("restitution (relative x-velocity out / in)")
    return finish(fig, axes, "artificial stress eps (n = 6)",
                  "sweeps/rings_stress: fracture against the artificial-stress coefficient")


class Settings(BaseModel):
    """rubber_rings has no [report] settings."""

    model_config = ConfigDict(extra="forbid", strict=True)


@register("rubber_rings", settings=Settings, sweeps=("rings_stress",))
def report(name: str, out_dir):
    by_var = catalogue_runs(name)
    if not by_var:
        raise FileNotFoundError(f"no run of {name}: run `sphbench run {name}` first")
    res = {v: analyse(ds) for v, ds in sorted(by_var.items())}
    pdf = out_dir / f"{name}.pdf"
    with pdf_pages(pdf) as pages:
        for v, r in res.items():
            save_page(pages, snapshots_page(v, r))
        save_page(pages, fracture_page(res))
        sweep = stress_sweep(name)
        if sweep:
            save_page(pages, stress_sweep_page(sweep))
    public = {v: {k: val for k, val in r.items() if not k.startswith("_")} for v, r in res.items()}
    out = {"fracture_measure": {v: r["fracture_measure"] for v, r in public.items()},
           "fractured": {v: r["fractured"] for v, r in public.items()},
           "variants": public}
    if sweep:
        out["stress_sweep"] = sweep
    js = write_json(out_dir / f"{name}.json", out)
    return pdf, js
