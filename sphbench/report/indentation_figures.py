"""Indentation, the PDF pages: one function per page.

Each returns its figure (None where it has nothing to draw)."""
from __future__ import annotations

import numpy as np

from ..reference.analytic import wedge_contact_load
from .indentation_analysis import surface


def load_displacement_page(res: dict, order: list):
    """Load against depth of each variant, loading and unloading (raw and 1% moving average)."""
    import matplotlib.pyplot as plt

    n = len(order)
    cols = min(n, 3)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5 * cols, 4 * rows), squeeze=False, constrained_layout=True)
    for ax, v in zip(axes.ravel(), order):
        r = res[v]
        d, l, ls, turn = r["_curve"]
        ax.plot(d[: turn + 1], l[: turn + 1], color="0.8", lw=0.5)
        ax.plot(d[turn:], l[turn:], color="0.8", lw=0.5)
        ax.plot(d[: turn + 1], ls[: turn + 1], "b-", label="loading")
        ax.plot(d[turn:], ls[turn:], "r--", label="unloading")
        ax.axhline(0, color="k", lw=0.5)
        sy = f", $\\sigma_Y$ {r['yield_stress']:g}" if r["yield_stress"] else ", elastic"
        ax.set_title(f"{v} ({r['contact']}{sy})\npeak {r['peak_load']:.3g}, residual/peak {r['residual_load_ratio']:.3f}, "
                     f"work {r['plastic_work']:.3g}", fontsize=8)
        ax.set_xlabel("depth (spacings)")
        ax.set_ylabel("load")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    fig.suptitle("Load-displacement, loading and unloading (grey: raw, lines: 1% moving average)", fontsize=10)
    return fig


def surface_profiles_page(res: dict, order: list):
    """Top-surface profiles of each variant (Fig 5.5): loading, peak, unloading, withdrawn."""
    import matplotlib.pyplot as plt

    n = len(order)
    cols = min(n, 3)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5 * cols, 3.6 * rows), squeeze=False, constrained_layout=True)
    for ax, v in zip(axes.ravel(), order):
        pos, x0, top, t, fd, blk = res[v]["_surface"]
        cols = np.sort(x0[top, 0])
        y_top = float(x0[blk, 1].max())
        sp = float(cols[1] - cols[0]) if len(cols) > 1 else 1.0
        kpk = int(np.argmax(fd))
        picks = sorted({max(1, kpk // 3), kpk, (kpk + len(t) - 1) // 2, len(t) - 1})
        for f in picks:
            ax.plot(cols, surface(pos[f, blk], cols, sp) - y_top, ".-", ms=3,
                    label=f"t = {t[f]:.0f}, depth {fd[f]:.2f}")
        ax.set_xlim(cols.min(), cols.max())
        ax.set_title(f"{v}: residual depth {res[v]['residual_depth']:.3f}, pile-up {res[v]['pile_up']:.3f}", fontsize=8)
        ax.set_xlabel("x")
        ax.set_ylabel("surface displacement (y)")
        ax.legend(fontsize=6)
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    fig.suptitle("Top-surface profiles (Fig 5.5): loading, peak, unloading, withdrawn", fontsize=10)
    return fig


def contact_width_page(res: dict, order: list):
    """The measured contact half-width against load, with the rigid wedge on a half-plane."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    amax = 0.0
    for v in order:
        d, a, p, t, tt = res[v]["_contact"]
        load_phase = t <= (tt if tt is not None else t[-1])
        ax.plot(a[load_phase], p[load_phase], "o", ms=3, label=f"{v} (loading)")
        amax = max(amax, a.max())
    E_star, alpha = res[order[0]]["_ref"]
    aa = np.linspace(0, max(amax, 1.0), 50)
    ax.plot(aa, wedge_contact_load(E_star, alpha, aa), "k-", label=r"rigid wedge on a half-plane: $P = a E^* \cot\alpha$")
    ax.set_xlabel("contact half-width a (spacings)")
    ax.set_ylabel("load")
    ax.set_title("Measured contact width against load", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return fig


def load_time_page(res: dict, order: list, runs: dict):
    """Load against time of each variant (negative: the block pulls the indenter: suction)."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4))
    for v in order:
        d, l, ls, turn = res[v]["_curve"]
        ds = runs[v]
        ax.plot(ds["time_of_step"].values, ls, label=f"{v}: most negative {res[v]['suction_load']:.3g}")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("time")
    ax.set_ylabel("load")
    ax.set_title("Load against time (negative: the block pulls the indenter: suction)", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return fig


def plastic_zone_page(res: dict, order: list):
    """von Mises stress at the peak depth and the plastic zone after withdrawal of each plastic variant; None without one."""
    import matplotlib.pyplot as plt

    plastic = [v for v in order if res[v]["yield_stress"]]
    if plastic:
        fig, axes = plt.subplots(len(plastic), 2, figsize=(11, 3.3 * len(plastic)), squeeze=False, constrained_layout=True)
        for row, v in zip(axes, plastic):
            vm, sy, pos, blk = res[v]["_vm"]
            fd = res[v]["_surface"][4]
            f = int(np.argmax(fd))
            s0 = row[0].scatter(pos[f, blk, 0], pos[f, blk, 1], c=vm[f] / sy, s=4, cmap="viridis", vmin=0, vmax=1.01)
            fig.colorbar(s0, ax=row[0], label=r"$\sigma_{vM} / \sigma_Y$")
            row[0].set_title(f"{v} at peak depth: max {res[v]['max_von_mises_over_yield']:.4f} over all frames", fontsize=8)
            ep = res[v].get("_ep")
            if ep is not None:
                e = ep[-1][blk]
                top = float(np.percentile(e[e > 0], 95)) if np.any(e > 0) else 1.0
                s1 = row[1].scatter(pos[-1, blk, 0], pos[-1, blk, 1], c=e, s=4, cmap="magma_r", vmin=0, vmax=top)
                fig.colorbar(s1, ax=row[1], label="eps_p (colour scale: 95th percentile)")
                row[1].set_title(f"{v} withdrawn: plastic zone", fontsize=8)
            for ax in row:
                ax.set_aspect("equal")
                ax.tick_params(labelsize=6)
        return fig


def energy_budget_page(res: dict, order: list):
    """The energy budget of each variant at full withdrawal."""
    import matplotlib.pyplot as plt

    parts = (("work_in_loading", "work in (loading)"), ("net_work_to_withdrawal", "net work in (cycle)"),
             ("strain_energy_at_withdrawal", "strain energy held"),
             ("kinetic_energy_at_withdrawal", "kinetic energy held"),
             ("plastic_dissipation_at_withdrawal", "plastic dissipation"), ("excess", "excess (made)"))
    fig, ax = plt.subplots(figsize=(10, 4))
    wdt = 0.8 / len(parts)
    xs_ = np.arange(len(order))
    for k, (key, lab) in enumerate(parts):
        ax.bar(xs_ + (k - len(parts) / 2 + 0.5) * wdt, [res[v]["energy_budget"][key] for v in order], wdt, label=lab)
    ax.set_xticks(xs_)
    ax.set_xticklabels([f"{v}\n({res[v]['escaped_particles']} escaped)" for v in order], fontsize=7)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_ylabel("energy (per unit depth)")
    ax.set_title("Energy budget at full withdrawal: excess = held + dissipated - net work in "
                 "(0 for an exact scheme)", fontsize=9)
    ax.legend(fontsize=7, ncol=3)
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    return fig
