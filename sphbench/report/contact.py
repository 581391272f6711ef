"""Contact reports (thesis Ch. 3.3 and 4): ball bounces (A.2 wall_bounce, A.6
penalty_bounce), friction and rolling (A.7 friction, A.8 rolling) and the sliding
slab against Coulomb's law (sliding_block).

Measures, per run (all from the stored frames and per-step diagnostics):

bounce (``analyse_bounce``)
    restitution            -(ball's centre-of-mass velocity along the impact axis,
                           averaged over the last 10% of the frames) / (initial one)
    min_gap                smallest distance between a ball and a wall particle
                           over the frames
    particles_left_behind  ball particles within the kernel support 2h of the wall
                           at the last frame (after the rebound): stuck to it
    contact_time           time during which the wall feels a force
    peak_force             largest force on the wall (force_<wall>_<axis>)
    momentum_drift         max |P(t) - P(0)| / |P(0)| of the total linear momentum
                           (only when no body is fixed or prescribed)
    tracked particle       the ball's leading particle on its centre line (the
                           highlighted particle of Figs 3.5 and 4.7)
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
sliding slab (``analyse_slide`` with no spin)
    deceleration_over_mu_g slope while v falls from 0.9 v0 to 0.1 v0, / (mu g)
    normal_force_over_Mg   mean normal force over the same window / (M g)
"""
from __future__ import annotations

import math

import numpy as np
from pydantic import BaseModel, ConfigDict

from ..catalogue import resolve, spec_dict
from ..runs import case_of, catalogue_runs
from . import register
from .common import pdf_pages, write_json
from .inputs import specified_runs


# ---------------------------------------------------------------- helpers

def _runs(name):
    """Runs of the case's catalogue variants and of its sweeps' points, as specified
    now (report.specified_runs), oldest first."""
    runs = specified_runs(name)
    if not runs:
        raise FileNotFoundError(f"no complete run of {name}: run `sphbench run {name}` first")
    return runs


def _variants(name):
    """variant -> the run of the catalogue's spec (report.catalogue_runs)."""
    out = catalogue_runs(name)
    if not out:
        raise FileNotFoundError(f"no complete run of {name}: run `sphbench run {name}` first")
    return out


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


def _fit_slope(t, v):
    if len(t) < 3:
        return None
    return float(np.polyfit(t, v, 1)[0])


# ---------------------------------------------------------------- bounce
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
        "final_gap": float(gaps[-1]),
        "separated": bool(gaps[-1] > reach),
        "particles_left_behind": int(left),
        "contact_time": float(dts[on].sum()) if fcol in ds else None,
        "peak_force": float(np.abs(f).max()) if fcol in ds else None,
        "momentum_drift": drift,
        "steps": int(ds.attrs["steps"]),
        "wall_seconds": float(ds.attrs["wall_seconds"]),
        "_t": t, "_lead_x": x[:, lead, ax] - x[0, lead, ax], "_lead_v": v[:, lead, ax], "_vc": vc[:, ax],
        "_gap": gaps, "_x": x, "_ball": ball, "_wall": wall, "_ts": ts, "_f": f,
    }


def _bounce_pages(pages, name, res, title):
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(3, 1, figsize=(7.5, 9), sharex=True)
    for v, r in res.items():
        lab = f"{v} ({r['mode']}, XSPH {r['xsph']:g}" + (f", k {r['stiffness']:g}" if r["stiffness"] else "") + ")"
        axs[0].plot(r["_t"], r["_lead_x"], label=lab)
        axs[1].plot(r["_t"], r["_lead_v"], label=f"{v}: e = {r['restitution']:.3f}")
        axs[2].plot(r["_t"], r["_gap"], label=f"{v}: min {r['min_gap']:.2f}, left behind {r['particles_left_behind']}")
    axs[0].set_ylabel("tracked particle\ndisplacement")
    axs[1].set_ylabel("tracked particle\nvelocity")
    axs[2].set_ylabel("gap ball-wall\n(closest particles)")
    axs[2].set_xlabel("time")
    for a in axs:
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    axs[0].set_title(title)
    fig.tight_layout()
    pages.savefig(fig)
    plt.close(fig)
    # particle maps: start, closest approach, end (Fig 3.6 / 4.6)
    nv = len(res)
    fig, axs = plt.subplots(nv, 3, figsize=(9, 2.6 * nv + 0.4), squeeze=False)
    for row, (v, r) in enumerate(res.items()):
        ks = [0, int(np.argmin(r["_gap"])), len(r["_t"]) - 1]
        for col, k in enumerate(ks):
            a = axs[row][col]
            xx = r["_x"][k]
            a.scatter(xx[r["_wall"], 0], xx[r["_wall"], 1], s=2, c="0.5")
            a.scatter(xx[r["_ball"], 0], xx[r["_ball"], 1], s=2, c="C0")
            a.set_aspect("equal")
            a.set_title(f"{v}: t = {r['_t'][k]:.0f}", fontsize=8)
            a.tick_params(labelsize=6)
    fig.tight_layout()
    pages.savefig(fig)
    plt.close(fig)


def _public(r):
    return {k: v for k, v in r.items() if not k.startswith("_")}


def report_bounce(name: str, out_dir):
    import matplotlib.pyplot as plt

    res = {v: analyse_bounce(ds) for v, ds in _variants(name).items()}
    pdf = out_dir / f"{name}.pdf"
    title = {"wall_bounce": "A.2 ball against a fixed wall, kernel interaction (Fig 3.5)",
             "penalty_bounce": "A.6 ball against a fixed wall: kernel against penalty contact (Fig 4.7)"}.get(name, name)
    with pdf_pages(pdf) as pages:
        _bounce_pages(pages, name, res, title)
        # what the penalty stiffness does: the contact variants against the fixed wall
        # with the main variant's XSPH
        xs = res["penalty"]["xsph"] if "penalty" in res else None
        pen = {v: r for v, r in res.items()
               if r["mode"] == "contact" and r["momentum_drift"] is None and (xs is None or r["xsph"] == xs)}
        if len(pen) > 1:
            vs = sorted(pen, key=lambda v: pen[v]["stiffness"])
            k = [pen[v]["stiffness"] for v in vs]
            fig, axs = plt.subplots(1, 3, figsize=(10, 3.4))
            axs[0].plot(k, [pen[v]["restitution"] for v in vs], "o-")
            axs[0].set_ylabel("restitution")
            axs[1].plot(k, [pen[v]["min_gap"] for v in vs], "o-")
            axs[1].axhline(pen[vs[0]]["R_contact"], color="k", lw=0.8, ls="--", label="R_contact")
            axs[1].set_ylabel("minimum gap")
            axs[1].legend(fontsize=7)
            axs[2].plot(k, [pen[v]["contact_time"] if pen[v]["contact_time"] is not None else np.nan for v in vs], "o-")
            axs[2].set_ylabel("contact time")
            from ..spec import Interaction

            k_default = Interaction.model_fields["stiffness"].default
            for a in axs:
                a.axvline(k_default, color="0.5", lw=0.8, ls=":")
                a.set_xscale("log")
                a.set_xticks(k)
                a.set_xticklabels([f"{kk:g}" for kk in k])
                a.minorticks_off()
                a.set_xlabel("stiffness (units of E dx^(d-2))")
                a.grid(alpha=0.3)
            fig.suptitle("Penalty stiffness: a softer contact lets the particles closer, is longer, and bounces "
                         f"better (dotted: the default, {k_default:g})",
                         fontsize=9)
            fig.tight_layout()
            pages.savefig(fig)
            plt.close(fig)
    public = {v: _public(r) for v, r in res.items()}
    out = {"restitution": {v: r["restitution"] for v, r in res.items()}, "variants": public}
    if name == "penalty_bounce" or any(r["mode"] == "contact" for r in res.values()):
        main = "penalty" if "penalty" in res else next((v for v, r in res.items() if r["mode"] == "contact"), None)
        if main is not None:
            out = {"restitution": res[main]["restitution"], "particles_left_behind": res[main]["particles_left_behind"],
                   "min_gap": res[main]["min_gap"], "variant": main,
                   "restitution_by_variant": {v: r["restitution"] for v, r in res.items()},
                   "particles_left_behind_by_variant": {v: r["particles_left_behind"] for v, r in res.items()},
                   "variants": public}
    js = write_json(out_dir / f"{name}.json", out)
    return pdf, js


# ---------------------------------------------------------------- sliding / rolling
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


def _slide_traces(pages, title, res, norm_time=False):
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(2, 1, figsize=(7.5, 7.5), sharex=True)
    for k, r in res.items():
        lab = f"{k}: mean {r['mean_velocity_normalised']:.2f}"
        axs[0].plot(r["_ts"], r["_vx"] / r["v0"], lw=0.8, label=lab)
        axs[1].plot(r["_ts"], r["_slip"] / r["v0"], lw=0.8, label=k)
    axs[0].set_ylabel("centre-of-mass velocity / v0")
    axs[1].set_ylabel("slip (v + omega r) / v0")
    axs[1].set_xlabel("time")
    for a in axs:
        a.grid(alpha=0.3)
        a.legend(fontsize=6, ncol=2)
    axs[0].set_title(title, fontsize=9)
    fig.tight_layout()
    pages.savefig(fig)
    plt.close(fig)


def _snapshots(pages, res, title):
    import matplotlib.pyplot as plt

    keys = list(res)
    if not keys:
        return
    ncol = 2 if len(keys) > 1 else 1
    nrow = (len(keys) + ncol - 1) // ncol
    fig, axs = plt.subplots(nrow, ncol, figsize=(9, 2.4 * nrow + 0.6), squeeze=False)
    for a in axs.ravel()[len(keys):]:
        a.axis("off")
    for a, k in zip(axs.ravel(), keys):
        r = res[k]
        xx = r["_x"][-1]
        a.scatter(xx[~r["_s"], 0], xx[~r["_s"], 1], s=1, c="0.6")
        a.scatter(xx[r["_s"], 0], xx[r["_s"], 1], s=1, c="C0")
        a.set_aspect("equal")
        a.set_title(f"{k} at t = {r['_t'][-1]:.0f}", fontsize=7)
        a.tick_params(labelsize=6)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    pages.savefig(fig)
    plt.close(fig)


def _label(r):
    if r["mode"] != "contact":
        return f"{r['variant']} ({r['mode']})"
    return f"{r['variant']} mu {r['mu']:g}"


def report_friction(name: str, out_dir):
    """friction (A.7) and rolling (A.8): every complete run, grouped by variant and mu."""
    import matplotlib.pyplot as plt

    runs = {}
    for ds in _runs(name):
        r = analyse_slide(ds)
        runs[(r["variant"], r["mode"], r["mu"])] = r  # latest wins
    res = {_label(r): r for r in runs.values()}

    def series(pred):
        items = sorted((r for r in res.values() if pred(r)), key=lambda r: r["mu"])
        return items

    if name == "rolling":
        short = series(lambda r: r["mode"] == "contact" and not r["variant"].startswith("long"))
        long = series(lambda r: r["mode"] == "contact" and r["variant"].startswith("long"))
    else:
        short = series(lambda r: r["mode"] == "contact" and r["variant"] != "long_slide")
        long = series(lambda r: r["mode"] == "contact" and r["variant"] == "long_slide")
    kern = [r for r in res.values() if r["mode"] != "contact"]
    pdf = out_dir / f"{name}.pdf"
    with pdf_pages(pdf) as pages:
        fig, ax = plt.subplots(figsize=(7.5, 5))
        for lab, ser, mk in (("Appendix values (vx 1e-4 c, g 0.01)", short, "o-"), ("resolved slide (vx 0.1, g 0.001)", long, "s-")):
            if ser:
                ax.plot([r["mu"] for r in ser], [r["mean_velocity_normalised"] for r in ser], mk, label=lab)
        for r in kern:
            ax.plot([0.0], [r["mean_velocity_normalised"]], "kx", ms=9, label=f"kernel only ({r['variant']})")
        ref = (long or short or [None])[0]
        if ref is not None:
            ax.axhline(ref["rolling_onset_ratio_reference"], color="k", ls="--", lw=0.8,
                       label=f"Coulomb, rolling without loss: {ref['rolling_onset_ratio_reference']:.3f} (mu > 0)")
            ax.axhline(1.0, color="k", ls=":", lw=0.8, label="Coulomb, mu = 0: 1")
        ax.set_xlabel("coefficient of friction mu")
        ax.set_ylabel("normalised mean velocity")
        ax.set_title(f"{name}: long-term mean velocity against mu (thesis Fig 4.12)", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        pages.savefig(fig)
        plt.close(fig)
        if short:
            _slide_traces(pages, f"{name}, Appendix values: velocity and slip (thesis Fig 4.11)", {_label(r): r for r in short + kern})
        if long:
            _slide_traces(pages, f"{name}, resolved slide: sliding, then rolling", {_label(r): r for r in long})
            fig, axs = plt.subplots(1, 2, figsize=(10, 4))
            lm = [r for r in long if r["mu"]]
            axs[0].plot([r["mu"] for r in lm], [r["deceleration_over_mu_g"] for r in lm], "s-", label="resolved slide: / (mu g)")
            axs[0].plot([r["mu"] for r in lm], [r["deceleration_over_mu_N"] for r in lm], "^--",
                        label="resolved slide: / (mu N/M), N the mean normal force while sliding")
            sm = [r for r in short if r["mu"] and r["deceleration_over_mu_g"] is not None]
            if sm:
                axs[0].plot([r["mu"] for r in sm], [r["deceleration_over_mu_g"] for r in sm], "o",
                            label="Appendix values (sliding lasts < 1 step: unresolved)")
            axs[0].axhline(1.0, color="k", lw=0.8)
            axs[0].axhspan(0.85, 1.15, color="0.9")
            axs[0].set_ylabel("deceleration / (mu g) while sliding")
            axs[1].plot([r["mu"] for r in lm], [r["rolling_onset_ratio"] for r in lm], "s-", label="measured")
            axs[1].axhline(lm[0]["rolling_onset_ratio_reference"] if lm else 2 / 3, color="k", ls="--", lw=0.8,
                           label="Coulomb, this particle disc")
            axs[1].axhline(2.0 / 3.0, color="k", ls=":", lw=0.8, label="continuous disc: 2/3")
            axs[1].set_ylabel("rolling-onset speed / v0")
            for a in axs:
                a.set_xlabel("mu")
                a.grid(alpha=0.3)
                a.legend(fontsize=7)
            fig.suptitle("Coulomb reference (docs/PHYSICS.md 6): deceleration mu g, rolling from 2/3 v0", fontsize=9)
            fig.tight_layout()
            pages.savefig(fig)
            plt.close(fig)
        _snapshots(pages, {_label(r): r for r in ((short + kern) or long)[:10]},
                   f"{name}: particle maps at the end (thesis Fig 4.10)")

    def lists(ser):
        return {"mu": [r["mu"] for r in ser],
                "mean_velocity_normalised": [r["mean_velocity_normalised"] for r in ser],
                "deceleration_over_mu_g": [r["deceleration_over_mu_g"] for r in ser],
                "normal_force_over_Mg": [r["normal_force_over_Mg"] for r in ser],
                "deceleration_over_mu_N": [r["deceleration_over_mu_N"] for r in ser],
                "rolling_onset_ratio": [r["rolling_onset_ratio"] for r in ser],
                "rolling_onset_time": [r["rolling_onset_time"] for r in ser],
                "rolling_onset_time_reference": [r["rolling_onset_time_reference"] for r in ser],
                "sliding_steps": [r["sliding_steps"] for r in ser]}

    out = dict(lists(short))
    out["rolling_onset_ratio_reference"] = (long or short)[0]["rolling_onset_ratio_reference"] if (long or short) else None
    out["dt_median"] = short[0]["dt_median"] if short else None
    out["resolved_slide"] = lists(long)
    out["kernel_only"] = {r["variant"]: {"mean_velocity_normalised": r["mean_velocity_normalised"]} for r in kern}
    out["runs"] = {k: _public(r) for k, r in res.items()}
    js = write_json(out_dir / f"{name}.json", out)
    return pdf, js


# ---------------------------------------------------------------- sliding block
def _differences(case, base) -> str:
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


def report_sliding(name: str, out_dir):
    import matplotlib.pyplot as plt

    base = resolve(name)
    runs = {}
    for ds in _runs(name):
        r = analyse_slide(ds)
        r["label"] = _differences(case_of(ds), base)
        runs[(r["label"], r["mu"])] = r
    main = sorted((r for r in runs.values() if r["label"] == ""), key=lambda r: r["mu"])
    alt = sorted((r for r in runs.values() if r["label"] != ""), key=lambda r: (r["label"], r["mu"]))
    pdf = out_dir / f"{name}.pdf"
    with pdf_pages(pdf) as pages:
        fig, axs = plt.subplots(1, 2, figsize=(10.5, 4.2))
        for r in main:
            tau = r["_ts"] * r["mu"] * r["g"] / r["v0"]
            axs[0].plot(tau, r["_vx"] / r["v0"], lw=0.9, label=f"mu {r['mu']:g}")
        tt = np.linspace(0, 1, 50)
        axs[0].plot(tt, 1 - tt, "k--", lw=0.8, label="Coulomb: 1 - t mu g / v0")
        axs[0].set_xlim(0, 1.4)
        axs[0].set_xlabel("t mu g / v0")
        axs[0].set_ylabel("v / v0")
        axs[0].legend(fontsize=7)
        axs[1].plot([r["mu"] for r in main], [r["deceleration_over_mu_g"] for r in main], "o-", label="measured")
        axs[1].axhline(1.0, color="k", lw=0.8)
        axs[1].axhspan(0.85, 1.15, color="0.9", label="target +-15%")
        for r in alt:
            axs[1].plot([r["mu"]], [r["deceleration_over_mu_g"]], "x", label=r["label"][:40])
        axs[1].set_xlabel("mu")
        axs[1].set_ylabel("deceleration / (mu g)")
        axs[1].legend(fontsize=6)
        for a in axs:
            a.grid(alpha=0.3)
        fig.suptitle("Sliding slab against Coulomb's law (fit while v falls from 0.9 to 0.1 v0)", fontsize=9)
        fig.tight_layout()
        pages.savefig(fig)
        plt.close(fig)
        # what the choices do: normal force and the stop
        fig, axs = plt.subplots(3, 1, figsize=(7.5, 10))
        pick = [r for r in main if r["mu"] == 0.4] + [r for r in alt if r["mu"] == 0.4]
        for r in pick:
            lab = r["label"] or "default (stick 0.5, hat zone, k = 0.3 E, auto zones)"
            axs[0].plot(r["_ts"], r["_N"], lw=0.7, label=lab[:50])
            axs[1].plot(r["_ts"], r["_vx"] / r["v0"], lw=0.7, label=lab[:50])
            axs[2].plot(r["_ts"], r["_vx"] / r["v0"], lw=0.7, label=lab[:50])
        axs[0].set_ylabel("normal force / (M g)")
        axs[0].set_xlim(0, 150)
        stop = pick[0]["stop_time_reference"] if pick else 1.0
        axs[1].set_xlim(0.8 * stop, 1.4 * stop)
        axs[1].set_ylim(-0.05, 0.25)
        axs[1].set_ylabel("v / v0 near the stop")
        axs[2].set_xlim(1.2 * stop, 2.0 * stop)
        axs[2].set_ylim(-0.004, 0.004)
        axs[2].set_ylabel("v / v0 after the stop")
        axs[2].set_xlabel("time")
        for a in axs:
            a.grid(alpha=0.3)
            a.legend(fontsize=6)
        axs[0].set_title("mu 0.4: penalty stiffness, zone weight and friction regularisation", fontsize=9)
        fig.tight_layout()
        pages.savefig(fig)
        plt.close(fig)
        _snapshots(pages, {("mu %g" % r["mu"]) + (" " + r["label"] if r["label"] else ""): r for r in (main + alt)[:10]},
                   "sliding_block: particle maps at the end")
    out = {
        "mu": [r["mu"] for r in main],
        "deceleration_over_mu_g": [r["deceleration_over_mu_g"] for r in main],
        "normal_force_over_Mg": [r["normal_force_over_Mg"] for r in main],
        "sliding_steps": [r["sliding_steps"] for r in main],
        "final_velocity_normalised": [r["final_velocity_normalised"] for r in main],
        "alternatives": [dict(_public(r)) for r in alt],
    }
    js = write_json(out_dir / f"{name}.json", out)
    return pdf, js


class Settings(BaseModel):
    """The [report] table of the contact cases: which report family, the bodies, the axis, the gravity."""

    model_config = ConfigDict(extra="forbid", strict=True)
    family: str | None = None
    slider: str | None = None
    surface: str | None = None
    wall: str | None = None
    ball: str | None = None
    axis: int | None = None
    g: float | None = None

@register("wall_bounce", "rolling", settings=Settings)
@register("penalty_bounce", settings=Settings, sweeps=("penalty_bounce_resolution",))
@register("friction", settings=Settings, sweeps=("friction",))
@register("sliding_block", settings=Settings, sweeps=("sliding_block",))
def report(name: str, out_dir):
    if name in ("wall_bounce", "penalty_bounce"):
        return report_bounce(name, out_dir)
    if name in ("friction", "rolling"):
        return report_friction(name, out_dir)
    return report_sliding(name, out_dir)
