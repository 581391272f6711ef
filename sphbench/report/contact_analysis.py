"""Contact reports, one run: the measures of a bounce and of a slide from its stored frames and per-step
diagnostics (thesis Ch. 3.3 and 4; the reports are registered in report/contact.py).

Measures, per run (all from the stored frames and per-step diagnostics):

bounce (``analyse_bounce``)
    restitution            -(ball's centre-of-mass velocity along the impact axis,
                           averaged over the last 10% of the frames) / (initial one)
    min_gap                smallest distance between a ball and a wall particle
                           over the frames (the closest approach)
    penetration            spacing - min_gap: how far the closest ball-wall pair
                           came inside one lattice spacing (negative: never that close)
    disorder               particle disorder after the bounce: the RMS distance, in
                           spacings, of the ball's particles from the best affine
                           map (rigid motion + uniform strain) of their positions at
                           t = 0, fitted by least squares frame by frame
                           (:func:`non_affine_rms`) and averaged over the last 10% of
                           the frames (those of the restitution); 0 for a lattice
                           that only moved, rotated and strained uniformly
    particles_left_behind  ball particles within the kernel support 2h of the wall
                           at the last frame (after the rebound): stuck to it
    contact_time           time during which the wall feels a force
    peak_force             largest force on the wall (force_<wall>_<axis>)
    momentum_drift         max |P(t) - P(0)| / |P(0)| of the total linear momentum
                           (only when no body is fixed or prescribed)
    dt_fixed               the spec's fixed time step (time.dt), None where it steps
                           adaptively
    tracked particle       the ball's leading particle on its centre line (the
                           highlighted particle of Figs 3.5 and 4.7)
    wall_bounce also reads the sweep xsph_eps: its JSON adds, over the points in order
    of eps, the lists xsph_eps, restitution_vs_eps, min_gap_vs_eps, penetration_vs_eps,
    disorder_vs_eps and particles_left_behind_vs_eps (contact_summary.xsph_eps_summary)
friction / rolling (``analyse_slide``)
    mean_velocity_normalised  time average of the ball's centre-of-mass velocity
                           over the run / v0 (Fig 4.12)
    deceleration_over_mu_g slope of the centre-of-mass velocity while the ball
                           slides (slip between 0.9 v0 and 0.1 v0, before rolling
                           starts) / (mu g); Coulomb: 1
    rolling_onset_ratio    centre-of-mass speed / v0 when the slip v + omega r
                           first reaches zero (r: centre of mass to the ball's
                           lowest particle); Coulomb: 1 / (1 + I / (M r^2)), 2/3
                           for a continuous disc rolling on its rim
    runs with no interaction between slider and surface (mode none) go under the JSON
    key no_interaction: mean_velocity_normalised, below_surface (the slider's highest
    particle below the surface's lowest at the last frame) and t_end
sliding slab (``analyse_slide`` with no spin)
    deceleration_over_mu_g slope while v falls from 0.9 v0 to 0.1 v0, / (mu g)
    normal_force_over_Mg   mean normal force over the same window / (M g)
"""
from __future__ import annotations

import math

import numpy as np

from ..catalogue import spec_dict
from ..runs import case_of


def _body(ds, name):
    return ds.body.values == ds.attrs["body_names"].index(name)


def _interaction(case, a, b):
    for it in case.interactions:
        if set(it.bodies) == {a, b}:
            return it
    return None


def _min_distance(p, q):
    """Smallest distance between point sets p and q (n x d, m x d)."""
    best = np.inf
    for k in range(0, len(p), 256):
        d2 = ((p[k:k + 256, None, :] - q[None, :, :]) ** 2).sum(-1)
        best = min(best, float(d2.min()))
    return math.sqrt(best)


def _near(p, q, r):
    """How many points of p lie within r of some point of q."""
    cnt = 0
    for k in range(0, len(p), 256):
        d2 = ((p[k:k + 256, None, :] - q[None, :, :]) ** 2).sum(-1)
        cnt += int((d2.min(axis=1) < r * r).sum())
    return cnt


def non_affine_rms(x0: np.ndarray, x: np.ndarray) -> float:
    """RMS distance of the points x (n x d) from the least-squares affine map
    x ~ b + A x0 of their initial positions x0 (n x d): the part of the motion that no
    translation, rotation or uniform strain describes."""
    basis = np.column_stack([x0 - x0.mean(axis=0), np.ones(len(x0))])
    coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
    r = x - basis @ coef
    return float(np.sqrt((r ** 2).sum(axis=1).mean()))


def _fit_slope(t, v):
    if len(t) < 3:
        return None
    return float(np.polyfit(t, v, 1)[0])


def public(r):
    """The measures of a run without its series (the keys that start with _)."""
    return {k: v for k, v in r.items() if not k.startswith("_")}


def label(r):
    """A slide run's name in the friction report: its variant and mu (or its mode)."""
    if r["mode"] != "contact":
        return f"{r['variant']} ({r['mode']})"
    return f"{r['variant']} mu {r['mu']:g}"


def analyse_bounce(ds) -> dict:
    case = case_of(ds)
    rep = case.report
    wall_name, ball_name = rep.get("wall", "wall"), rep.get("ball", "ball")
    ax = int(rep.get("axis", 0))
    wall, ball = _body(ds, wall_name), _body(ds, ball_name)
    t = ds.time.values
    x = ds.position.values
    v = ds.velocity.values
    m = ds.mass.values
    M = m[ball].sum()
    vc = (v[:, ball, :] * m[ball, None]).sum(1) / M
    xc = (x[:, ball, :] * m[ball, None]).sum(1) / M
    v_in = vc[0, ax]
    tail = max(1, len(t) // 10)
    v_out = float(vc[-tail:, ax].mean())
    gaps = np.array([_min_distance(x[k, ball], x[k, wall]) for k in range(len(t))])
    disorder = np.array([non_affine_rms(x[0, ball], x[k, ball]) for k in range(len(t))]) / case.spacing
    reach = 2.0 * case.h
    left = _near(x[-1, ball], x[-1, wall], reach)
    # the ball's leading particle on its centre line
    x0 = x[0]
    other = 1 - ax
    bidx = np.flatnonzero(ball)
    line = bidx[np.abs(x0[bidx, other] - xc[0, other]) <= np.abs(x0[bidx, other] - xc[0, other]).min() + 1e-9]
    lead = line[np.argmin(x0[line, ax] * np.sign(-v_in))] if v_in != 0 else line[0]
    it = _interaction(case, wall_name, ball_name)
    mode = it.mode if it is not None else case.interaction_mode(wall_name, ball_name)
    fcol = f"force_{wall_name}_{'xyz'[ax]}"
    ts = ds.time_of_step.values
    f = ds[fcol].values if fcol in ds else np.zeros_like(ts)
    dts = ds.dt.values
    on = np.abs(f) > 1e-9 * max(np.abs(f).max(), 1e-300)
    # total linear momentum: conserved only when no body is held
    free = all(b.motion == "free" for b in case.bodies) and not case.conditions
    p = np.stack([ds[f"momentum_{a}"].values for a in "xyz"[:x.shape[2]]], 1)
    drift = float(np.abs(p - p[0]).max() / np.linalg.norm(p[0])) if free and np.linalg.norm(p[0]) > 0 else None
    return {
        "variant": ds.attrs.get("variant") or "base",
        "mode": mode,
        "xsph": case.physics.xsph.eps if case.physics.xsph is not None else 0.0,
        "stiffness": it.stiffness if (it is not None and mode == "contact") else None,
        "R_contact": it.R_contact if (it is not None and mode == "contact") else None,
        "damping": it.damping if (it is not None and mode == "contact") else None,
        "particles": int(ds.attrs["particles"]),
        "ball_particles": int(ball.sum()),
        "impact_speed": float(abs(v_in)),
        "restitution": float(-v_out / v_in) if v_in != 0 else None,
        "min_gap": float(gaps.min()),
        "penetration": float(case.spacing - gaps.min()),
        "disorder": float(disorder[-tail:].mean()),
        "final_gap": float(gaps[-1]),
        "separated": bool(gaps[-1] > reach),
        "particles_left_behind": int(left),
        "contact_time": float(dts[on].sum()) if fcol in ds else None,
        "peak_force": float(np.abs(f).max()) if fcol in ds else None,
        "momentum_drift": drift,
        "steps": int(ds.attrs["steps"]),
        "dt_fixed": case.time.dt,
        "wall_seconds": float(ds.attrs["wall_seconds"]),
        "_t": t, "_lead_x": x[:, lead, ax] - x[0, lead, ax], "_lead_v": v[:, lead, ax], "_vc": vc[:, ax],
        "_gap": gaps, "_disorder": disorder, "_x": x, "_ball": ball, "_wall": wall, "_ts": ts, "_f": f,
    }


def analyse_slide(ds) -> dict:
    """Centre-of-mass motion of the slider (ball or block) on a fixed surface."""
    case = case_of(ds)
    rep = case.report
    sname, fname = rep.get("slider", "ball"), rep.get("surface", "surface")
    g = float(rep.get("g", abs((case.physics.body_force or [0.0, 0.0])[1])))
    it = _interaction(case, sname, fname)
    mode = it.mode if it is not None else case.interaction_mode(sname, fname)
    mu = it.mu if (it is not None and mode == "contact") else None
    s = _body(ds, sname)
    m = ds.mass.values
    M = float(m[s].sum())
    t = ds.time.values
    x = ds.position.values
    v = ds.velocity.values
    xc = (x[:, s, :] * m[s, None]).sum(1) / M
    vcf = (v[:, s, :] * m[s, None]).sum(1) / M
    r = x[:, s, :] - xc[:, None, :]
    I = (m[s] * (r ** 2).sum(-1)).sum(1)
    rr = xc[:, 1] - x[:, s, 1].min(1)  # rolling radius: to the lowest particle
    # per step: the surface is fixed (v = 0), so the totals are the slider's
    ts = ds.time_of_step.values
    dts = ds.dt.values
    vx = ds["momentum_x"].values / M
    vy = ds["momentum_y"].values / M
    xci = np.interp(ts, t, xc[:, 0])
    yci = np.interp(ts, t, xc[:, 1])
    Ii = np.interp(ts, t, I)
    rri = np.interp(ts, t, rr)
    Lc = ds["angular_momentum_z"].values - M * (xci * vy - yci * vx)
    om = Lc / Ii
    slip = vx + om * rri
    v0 = float(vcf[0, 0])
    N = -ds[f"force_{fname}_y"].values if f"force_{fname}_y" in ds else np.full_like(ts, np.nan)
    Ft = -ds[f"force_{fname}_x"].values if f"force_{fname}_x" in ds else np.full_like(ts, np.nan)
    mean_v = float((vx * dts).sum() / dts.sum() / v0)
    # rolling onset: the slip first reaches zero
    onset_t = onset_ratio = None
    neg = np.flatnonzero(slip <= 0.0)
    rolls = rep.get("family") != "sliding"  # a sliding slab has no rolling onset
    if rolls and mu and len(neg) and neg[0] > 0:
        k = neg[0]
        f = slip[k - 1] / (slip[k - 1] - slip[k])
        onset_t = float(ts[k - 1] + f * (ts[k] - ts[k - 1]))
        onset_ratio = float((vx[k - 1] + f * (vx[k] - vx[k - 1])) / v0)
    # sliding window: slip between 0.9 and 0.1 v0, before the onset
    end = neg[0] if len(neg) else len(ts)
    win = np.zeros(len(ts), bool)
    win[:end] = (slip[:end] < 0.9 * v0) & (slip[:end] > 0.1 * v0)
    slope = _fit_slope(ts[win], vx[win]) if win.sum() >= 3 else None
    I0, r0 = float(I[0]), float(rr[0])
    ref_ratio = 1.0 / (1.0 + I0 / (M * r0 * r0))
    out = {
        "variant": ds.attrs.get("variant") or "base",
        "mode": mode,
        "mu": mu,
        "g": g,
        "v0": v0,
        "xsph": case.physics.xsph.eps if case.physics.xsph is not None else 0.0,
        "particles": int(ds.attrs["particles"]),
        "mean_velocity_normalised": mean_v,
        "deceleration_over_mu_g": (-slope / (mu * g)) if (slope is not None and mu) else None,
        "sliding_steps": int(win.sum()),
        "normal_force_over_Mg": float(N[win].mean() / (M * g)) if win.sum() and g else None,
        # the friction law alone: deceleration against mu times the mean normal force
        # actually carried while sliding (the contact bounces after gravity is switched on)
        "deceleration_over_mu_N": (-slope / (mu * N[win].mean() / M)) if (slope is not None and mu and win.sum()) else None,
        "rolling_onset_ratio": onset_ratio,
        "rolling_onset_time": onset_t,
        "rolling_onset_ratio_reference": ref_ratio,
        "rolling_onset_time_reference": (v0 / (mu * g * (1.0 + M * r0 * r0 / I0))) if mu and g else None,
        "stop_time_reference": (v0 / (mu * g)) if mu and g else None,
        "dt_median": float(np.median(dts)),
        "final_velocity_normalised": float(vx[-max(1, len(vx) // 20):].mean() / v0),
        "steps": int(ds.attrs["steps"]),
        "wall_seconds": float(ds.attrs["wall_seconds"]),
        "_ts": ts, "_vx": vx, "_slip": slip, "_omr": om * rri, "_N": N / (M * g) if g else N, "_Ft": Ft, "_win": win,
        "_t": t, "_x": x, "_s": s,
    }
    return out


def differences(case, base) -> str:
    """The spec keys in which a run differs from the base case (mu, run length and
    output aside): the physics that sets a run apart from the mu series."""
    a, b = spec_dict(case), spec_dict(base)

    def flat(d, pre=""):
        out = {}
        if isinstance(d, dict):
            for k, v in d.items():
                out.update(flat(v, f"{pre}{k}."))
        elif isinstance(d, list) and d and all(isinstance(e, dict) for e in d):
            for i, e in enumerate(d):
                out.update(flat(e, f"{pre}{e.get('name', i)}."))
        else:
            out[pre[:-1]] = d
        return out

    fa, fb = flat(a), flat(b)
    skip = {"interactions.0.mu", "variant"}
    diff = [f"{k.split('.')[-1] if 'interactions' in k else k}={fa.get(k)}" for k in sorted(set(fa) | set(fb))
            if k not in skip and not k.startswith(("time.", "output.")) and fa.get(k) != fb.get(k)]
    return ", ".join(diff)
