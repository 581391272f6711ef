"""Contact reports, the PDF pages: one function per page.

Each returns its figure (None where it has nothing to draw)."""
from __future__ import annotations

import numpy as np


# ---------------------------------------------------------------- bounce
def bounce_traces_page(res: dict, title: str):
    """The tracked particle's displacement and velocity and the ball-wall gap against time (Figs 3.5, 4.7)."""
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
    return fig


def bounce_maps_page(res: dict):
    """Particle maps of each variant at the start, the closest approach and the end (Figs 3.6, 4.6)."""
    import matplotlib.pyplot as plt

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
    return fig


def xsph_eps_page(pts: list):
    """The XSPH eps sweep (thesis 3.3.1): restitution, penetration and particle disorder
    against eps, and the disorder of each run against time (None with no run)."""
    import matplotlib.pyplot as plt

    if not pts:
        return None
    eps = [r["xsph"] for r in pts]
    fig, axs = plt.subplots(2, 2, figsize=(9, 7))
    axs[0, 0].plot(eps, [r["restitution"] for r in pts], "o-")
    axs[0, 0].set_ylabel("restitution")
    axs[0, 1].plot(eps, [r["penetration"] for r in pts], "o-")
    axs[0, 1].set_ylabel("penetration: spacing - closest approach")
    axs[1, 0].plot(eps, [r["disorder"] for r in pts], "o-")
    axs[1, 0].set_ylabel("disorder after the bounce\n(non-affine RMS / spacing)")
    for a in (axs[0, 0], axs[0, 1], axs[1, 0]):
        a.axvline(0.1, color="0.5", lw=0.8, ls=":", label="thesis: 0.1")
        a.set_xlabel("XSPH eps")
        a.set_xticks(eps)
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    for r in pts:
        axs[1, 1].plot(r["_t"], r["_disorder"], lw=0.9, label=f"eps {r['xsph']:g}")
    axs[1, 1].set_xlabel("time")
    axs[1, 1].set_ylabel("disorder (non-affine RMS / spacing)")
    axs[1, 1].grid(alpha=0.3)
    axs[1, 1].legend(fontsize=7)
    fig.suptitle("A.2 ball against the fixed wall: XSPH eps against energy kept, penetration and disorder "
                 "(sphbench sweep xsph_eps)", fontsize=9)
    fig.tight_layout()
    return fig


def penalty_stiffness_page(res: dict):
    """What the penalty stiffness does: restitution, minimum gap and contact time of the contact
    variants against the fixed wall with the main variant's XSPH and adaptive time step (None
    with fewer than two)."""
    import matplotlib.pyplot as plt

    from ..spec import Interaction

    xs = res["penalty"]["xsph"] if "penalty" in res else None
    pen = {v: r for v, r in res.items()
           if r["mode"] == "contact" and r["momentum_drift"] is None and (xs is None or r["xsph"] == xs)
           and r.get("dt_fixed") is None}
    if len(pen) <= 1:
        return None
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
    return fig


# ---------------------------------------------------------------- friction and rolling
def mean_velocity_page(name: str, short: list, long: list, kern: list, none: list = ()):
    """The long-term mean velocity against mu (thesis Fig 4.12), both series, the kernel-only
    runs and the runs with no surface interaction."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 5))
    for lab, ser, mk in (("Appendix values (vx 1e-4 c, g 0.01)", short, "o-"), ("resolved slide (vx 0.1, g 0.001)", long, "s-")):
        if ser:
            ax.plot([r["mu"] for r in ser], [r["mean_velocity_normalised"] for r in ser], mk, label=lab)
    for r in kern:
        ax.plot([0.0], [r["mean_velocity_normalised"]], "kx", ms=9, label=f"kernel only ({r['variant']})")
    for r in none:
        ax.plot([0.0], [r["mean_velocity_normalised"]], "k+", ms=11,
                label=f"no surface interaction ({r['variant']}): falls through")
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
    return fig


def slide_traces_page(title: str, res: dict):
    """Centre-of-mass velocity and slip against time of each run (thesis Fig 4.11)."""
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
    return fig


def coulomb_page(short: list, long: list):
    """The resolved slide against Coulomb: deceleration over mu g (and mu N/M) and the rolling-onset speed."""
    import matplotlib.pyplot as plt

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
    return fig


def snapshots_page(res: dict, title: str):
    """Particle maps of each run at its end (thesis Fig 4.10); None when there is no run."""
    import matplotlib.pyplot as plt

    keys = list(res)
    if not keys:
        return None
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
    return fig


# ---------------------------------------------------------------- sliding block
def sliding_coulomb_page(main: list, alt: list):
    """The sliding slab against Coulomb's law: v / v0 against t mu g / v0, and deceleration / (mu g)."""
    import matplotlib.pyplot as plt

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
    return fig


def sliding_choices_page(main: list, alt: list):
    """What the contact choices do at mu 0.4: the normal force, the stop and after the stop."""
    import matplotlib.pyplot as plt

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
    return fig
