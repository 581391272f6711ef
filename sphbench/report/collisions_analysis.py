"""Colliding balls, the analysis of one run (the measures are listed in report/collisions.py).

Each collision's momenta, velocities, drift, energy and outcome."""
from __future__ import annotations

import numpy as np

from .. import measures
from ..limits import ENERGY_GROWTH
from ..reference.analytic import elastic_collision_1d
from ..runs import case_of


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
    """A collision's name: mode (and " no-art-stress"), speed over c and mass ratio."""
    tag = "" if r.get("artificial_stress", True) else " no-art-stress"
    return f"{r['mode']}{tag} u={r['u_over_c']:.4g}c MA/MB={r['mass_ratio']:.3g}"
