"""Colliding balls, the PDF pages: one function per page, each returning its figure."""
from __future__ import annotations

import numpy as np

from .collisions_analysis import key_of


def ordered(groups: dict) -> list:
    """The (mode, speed) groups in page order: by mode, fastest first."""
    return sorted(groups, key=lambda k: (k[0], -k[1]))


def momentum_page(groups: dict):
    """Incident and reflected momentum against the mass ratio (thesis Fig 3.9), one panel per mode and speed."""
    import matplotlib.pyplot as plt

    keys = ordered(groups)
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
    return fig


def velocity_gap_page(groups: dict):
    """Mean velocities of A and B and the closest A-B distance against time, one column per group."""
    import matplotlib.pyplot as plt

    keys = ordered(groups)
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
    return fig


def drift_page(recs: list):
    """The total momentum drift per step of each single-collision run."""
    import matplotlib.pyplot as plt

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
    return fig


def final_maps_page(recs: list):
    """The last frame of each collision (thesis Fig 3.10: the rip-apart case)."""
    import matplotlib.pyplot as plt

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
    return fig
