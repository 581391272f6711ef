"""Colliding balls (A.3): the incident and reflected momentum of each body and the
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

import numpy as np
from pydantic import BaseModel, ConfigDict

from .. import measures
from ..limits import ENERGY_GROWTH
from ..reference.analytic import elastic_collision_1d
from ..runs import case_of, reported as current_runs, warn_engine
from . import register
from .common import pdf_pages, write_json



def _pieces(x, cutoff):
    """(number of pieces, particles outside the largest piece) of one body."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    if not np.all(np.isfinite(x)):
        return len(x), len(x)
    e = cKDTree(x).query_pairs(cutoff, output_type="ndarray")
    g = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(len(x), len(x)))
    n, lab = connected_components(g, directed=False)
    return int(n), int(len(x) - np.bincount(lab).max())


def collisions_of(case) -> list[tuple[int, int, str]]:
    """(incident body index, target body index, mode) of each collision of a case:
    the body pairs with an interaction of mode kernel or contact; the incident body
    is the one that moves at t = 0."""
    names = [b.name for b in case.bodies]
    out = []
    for it in case.interactions:
        a, b = it.bodies
        if a == b or it.mode not in ("kernel", "contact"):
            continue
        ia, ib = names.index(a), names.index(b)
        va = case.bodies[ia].velocity or [0.0] * case.dimension
        vb = case.bodies[ib].velocity or [0.0] * case.dimension
        if np.linalg.norm(vb) > np.linalg.norm(va):
            ia, ib = ib, ia
        out.append((ia, ib, it.mode))
    return out


def analyse(ds) -> list[dict]:
    case = case_of(ds)
    c_ref = float(case.report.get("sound_speed", case.bodies[0].material.sound_speed))
    cutoff = 2.0 * case.h
    x = ds.position.values
    body = ds.body.values
    P = measures.body_momenta(ds)  # (time, body, axis)
    M = measures.body_masses(ds)
    t = ds.time.values
    cols = collisions_of(case)
    out = []
    for ia, ib, mode in cols:
        ma, mb = M[ia], M[ib]
        ua = float(P[0, ia, 0] / ma)
        ea, eb = elastic_collision_1d(ma, mb, ua)
        pin = ma * ua
        pair = P[:, ia, :] + P[:, ib, :]
        drift = measures.relative_drift(pair)
        xa, xb = x[-1, body == ia], x[-1, body == ib]
        gap = measures.min_distance(xa, xb)
        gaps = np.array([measures.min_distance(x[k, body == ia], x[k, body == ib]) for k in range(len(t))])
        fa, ta = _pieces(xa, cutoff)
        fb, tb = _pieces(xb, cutoff)
        unstable = ds.attrs.get("status") == "unstable"
        apart = bool(gap > cutoff)
        intact = fa == 1 and fb == 1
        if unstable:
            outcome = "unstable"
        elif not intact:
            outcome = "ripped apart"
        elif not apart:
            outcome = "in contact"
        else:
            outcome = "separated"
        rec = {
            "run": ds.attrs.get("variant") or "base",
            "spec_hash": ds.attrs.get("spec_hash"),
            "status": ds.attrs.get("status"),
            "mode": mode,
            "artificial_stress": case.physics.artificial_stress is not None,
            "xsph": case.physics.xsph.eps if case.physics.xsph else 0.0,
            "incident": case.bodies[ia].name,
            "target": case.bodies[ib].name,
            "u": ua,
            "u_over_c": ua / c_ref,
            "mass_ratio": float(ma / mb),
            "momentum_incident": float(pin),
            "momentum_A": float(P[-1, ia, 0] / pin),
            "momentum_B": float(P[-1, ib, 0] / pin),
            "momentum_total": float(pair[-1, 0] / pin),
            "elastic_A": float(ma * ea / pin),
            "elastic_B": float(mb * eb / pin),
            "velocity_A": float(P[-1, ia, 0] / ma / ua),
            "velocity_B": float(P[-1, ib, 0] / mb / ua),
            "elastic_velocity_A": float(ea / ua),
            "elastic_velocity_B": float(eb / ua),
            "restitution": float((P[-1, ib, 0] / mb - P[-1, ia, 0] / ma) / ua),
            "momentum_drift": float(drift.max()),
            "min_gap_end": gap,
            "min_gap_run": float(np.nanmin(gaps)),
            "separated": bool(apart and intact and not unstable),
            "outcome": outcome,
            "fragments_A": fa,
            "fragments_B": fb,
            "torn_off_A": ta,
            "torn_off_B": tb,
            "t_end": float(t[-1]),
            "steps": int(ds.attrs["steps"]),
            "_t": t,
            "_va": P[:, ia, 0] / ma / ua,
            "_vb": P[:, ib, 0] / mb / ua,
            "_gap": gaps,
            "_x": x[-1],
            "_body": body,
            "_pair": (ia, ib),
        }
        if len(cols) == 1:
            ps = measures.step_momentum(ds)
            p0 = pair[0]
            rec["momentum_drift_steps"] = float(np.max(np.linalg.norm(ps - p0, axis=1)) / np.linalg.norm(p0)) if len(ps) else 0.0
            E = ds.kinetic_energy.values + ds.strain_energy.values
            ke0 = 0.5 * float(np.sum(ds.mass.values * np.sum(ds.velocity.values[0] ** 2, axis=1)))
            rec["energy_max_over_initial"] = float(np.nanmax(E) / ke0) if len(E) else None
            rec["energy_end_over_initial"] = float(E[-1] / ke0) if len(E) else None
            # energy made from nothing (the stability suite's limit): the collision may
            # still have separated cleanly, but its velocities are not to be trusted
            rec["energy_made"] = bool(rec["energy_max_over_initial"] is not None
                                      and rec["energy_max_over_initial"] > 1.0 + ENERGY_GROWTH)
            rec["momentum_drift"] = max(rec["momentum_drift"], rec["momentum_drift_steps"])
            rec["_steps"] = (ds.time_of_step.values, np.linalg.norm(ps - p0, axis=1) / np.linalg.norm(p0))
        out.append(rec)
    return out


def key_of(r) -> str:
    tag = "" if r.get("artificial_stress", True) else " no-art-stress"
    return f"{r['mode']}{tag} u={r['u_over_c']:.4g}c MA/MB={r['mass_ratio']:.3g}"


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
    latest = current_runs(_specified(name))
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
    import matplotlib.pyplot as plt

    recs = collect(name)
    if not recs:
        raise FileNotFoundError(f"no run of {name}: run `sphbench run {name}` or `sphbench sweep mass_ratio` first")
    pdf = out_dir / f"{name}.pdf"
    groups = {}
    for r in recs:
        mode = r["mode"] + ("" if r["artificial_stress"] else " no-art-stress")
        groups.setdefault((mode, round(r["u_over_c"], 6)), []).append(r)
    with pdf_pages(pdf) as pages:
        # Fig 3.9: incident and reflected momentum against the mass ratio
        keys = sorted(groups, key=lambda k: (k[0], -k[1]))
        modes = sorted({k[0] for k in keys})
        speeds = sorted({k[1] for k in keys}, reverse=True)
        fig, axes = plt.subplots(len(modes), len(speeds), figsize=(4.2 * len(speeds), 4.0 * len(modes)),
                                 squeeze=False)
        for ax in axes.ravel():
            ax.axis("off")
        for k in keys:
            ax = axes[modes.index(k[0]), speeds.index(k[1])]
            ax.axis("on")
            g = sorted(groups[k], key=lambda r: r["mass_ratio"])
            mr = np.array([r["mass_ratio"] for r in g])
            ax.plot(mr, [r["momentum_A"] for r in g], "bo", label="A after")
            ax.plot(mr, [r["momentum_B"] for r in g], "rs", label="B after")
            ax.plot(mr, [r["momentum_total"] for r in g], "k^", label="total after")
            mm = np.linspace(min(mr.min(), 1.0), max(mr.max(), 10.0), 100)
            ax.plot(mm, (mm - 1) / (mm + 1), "b--", lw=0.8, label="A, elastic 1D")
            ax.plot(mm, 2 / (mm + 1), "r--", lw=0.8, label="B, elastic 1D")
            ax.axhline(1.0, color="k", lw=0.8, ls=":", label="incident M_A u_A")
            for r in g:
                note = [] if r["separated"] else [r["outcome"]]
                if r.get("energy_made"):
                    note.append(f"E x{r['energy_max_over_initial']:.3g}")
                if note:
                    ax.annotate(", ".join(note), (r["mass_ratio"], r["momentum_B"]), fontsize=6, color="r",
                                xytext=(3, 3), textcoords="offset points")
            ax.set_xlabel("M_A / M_B")
            ax.set_ylabel("momentum / (M_A u_A)")
            ax.set_title(f"{k[0]}, u_A = {k[1]:g} c", fontsize=9)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=6)
        fig.suptitle("Incident and reflected momentum (thesis Fig 3.9)", fontsize=10)
        fig.tight_layout()
        pages.savefig(fig)
        plt.close(fig)

        # velocities and gap against time
        fig, axes = plt.subplots(2, len(keys), figsize=(4.2 * len(keys), 7), squeeze=False)
        for col, k in enumerate(keys):
            for r in sorted(groups[k], key=lambda r: r["mass_ratio"]):
                l1, = axes[0, col].plot(r["_t"], r["_va"], lw=1, label=f"{r['mass_ratio']:.3g}")
                axes[0, col].plot(r["_t"], r["_vb"], lw=1, ls="--", color=l1.get_color())
                axes[1, col].plot(r["_t"], r["_gap"], lw=1, color=l1.get_color(), label=f"{r['mass_ratio']:.3g}: {r['outcome']}")
            axes[1, col].axhline(2 * 1.5, color="k", lw=0.6, ls=":")
            axes[0, col].set_title(f"{k[0]}, u_A = {k[1]:g} c: V_A (solid), V_B (dashed) / u_A", fontsize=8)
            axes[1, col].set_title("closest A-B distance (dotted: kernel support)", fontsize=8)
            axes[1, col].set_xlabel("time")
            for a in axes[:, col]:
                a.grid(alpha=0.3)
                a.legend(fontsize=6, title="M_A/M_B", title_fontsize=6, loc="upper left")
        fig.tight_layout()
        pages.savefig(fig)
        plt.close(fig)

        # momentum drift
        fig, ax = plt.subplots(figsize=(8, 4.5))
        for r in recs:
            if "_steps" in r:
                ts, d = r["_steps"]
                ax.semilogy(ts, np.maximum(d, 1e-18), lw=0.7, label=key_of(r))
        ax.axhline(1e-10, color="r", ls="--", lw=0.8, label="target 1e-10")
        ax.set_xscale("log")
        ax.set_xlabel("time")
        ax.set_ylabel("|P(t) - P(0)| / |P(0)|")
        ax.set_title(f"Total momentum drift, per step (largest over all runs: {max(r['momentum_drift'] for r in recs):.2e})",
                     fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=5, ncol=2, loc="lower right")
        fig.tight_layout()
        pages.savefig(fig)
        plt.close(fig)

        # final particle maps (Fig 3.10: the rip-apart case)
        n = len(recs)
        ncol = 6
        nrow = (n + ncol - 1) // ncol
        fig, axes = plt.subplots(nrow, ncol, figsize=(2.0 * ncol, 2.1 * nrow), squeeze=False)
        for ax in axes.ravel():
            ax.axis("off")
        for ax, r in zip(axes.ravel(), recs):
            ia, ib = r["_pair"]
            x, b = r["_x"], r["_body"]
            for kk, colr in ((ia, "tab:blue"), (ib, "tab:red")):
                p = x[b == kk]
                ax.scatter(p[:, 0], p[:, 1], s=0.5, c=colr)
            ax.set_aspect("equal")
            ax.set_title(f"{key_of(r)}\n{r['outcome']} (t = {r['t_end']:.0f})", fontsize=5)
        fig.suptitle("Last frame of each collision (A blue, B red)", fontsize=9)
        fig.tight_layout()
        pages.savefig(fig)
        plt.close(fig)
    public = [{k: v for k, v in r.items() if not k.startswith("_")} for r in recs]
    out = {
        "max_momentum_drift": max(r["momentum_drift"] for r in public),
        "separated": {key_of(r): r["separated"] for r in public},
        "outcome": {key_of(r): r["outcome"] for r in public},
        "runs": {key_of(r): r for r in public},
    }
    js = write_json(out_dir / f"{name}.json", out)
    return pdf, js
