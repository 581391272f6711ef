"""Indentation (A.9): load-displacement loading and unloading (Figs 5.2, 5.3),
plastic work, residual depth, surface profiles with pile-up (Fig 5.5), the
kernel-only variant's suction, and for the elastic cases the contact width against
load beside the 2D wedge reference.

Definitions (per variant; ``indentation.json`` holds one object per variant name):
    depth               indenter displacement into the block, from the condition's
                        schedule (exact: the indenter is prescribed)
    load                force_<indenter>_y: sum of m a over the indenter particles, the
                        force the block puts on the indenter (positive: pushing it up)
    peak_load           largest load, after a centred moving average over 1% of the
                        stored diagnostics (the raw maximum is peak_load_raw)
    residual_load_ratio smoothed load at full withdrawal (the indenter back at its
                        starting position, depth 0) over peak_load; negative is suction
    plastic_work        area between loading and unloading curves: the net work
                        the indenter does on the block over the cycle from depth 0 back
                        to depth 0, integral of load d(depth) (it also holds what the
                        viscosity dissipates: the elastic variants show that part alone)
    suction_load        most negative smoothed load after the turn, including the
                        withdrawal past the start (final_depth < 0) that shows the
                        kernel-only variant pulling the block up
    plastic_dissipation sum over particles of sigma_Y eps_p V (plastic variants) in the
                        last frame (..._at_withdrawal: at full withdrawal): the plastic
                        work by the material's own record. Where it exceeds plastic_work
                        (the external work) the radial return is also returning the
                        particles' step-to-step stress noise: eps_p then keeps growing
                        with no load on the block, and is no energy measure
    energy_budget       over the cycle to full withdrawal: work_in_loading (= loading
                        work), strain_energy_at_turn, net_work_to_withdrawal (=
                        plastic_work), the strain and kinetic energy and the plastic
                        dissipation at withdrawal, and excess = held + dissipated - net
                        work: energy that no work put in (0 for an exact scheme,
                        negative with viscous losses); excess_over_loading_work
    escaped_particles   block particles further than 2h outside the block's initial
                        bounding box at the last frame (thrown out by the contact);
                        escape_time: the first frame with one
    surface             over each lattice column, the highest block particle within
                        0.75 spacings of it (particles change places under the apex,
                        so the initial top row is not the surface)
    residual_depth      permanent depression of the surface on the indenter axis at
                        full withdrawal: initial height minus the surface over the
                        columns within one spacing of the axis, in the frame nearest
                        depth 0 on the way up (final_residual_depth: the same in the
                        last frame, after the withdrawal past the start)
    pile_up             highest rise of the surface above its initial height then
    contact_loss_depth  depth at which the smoothed load first falls below 2% of
                        peak_load during unloading
    max_von_mises_over_yield  largest von Mises stress (with sigma_zz, plane strain)
                        of any block particle in any frame over sigma_Y (plastic variants;
                        None for elastic ones, which report max_von_mises)
    contact half-width  block particles closer than 1.05 spacings to an indenter particle
                        are in contact; a = (x_max - x_min) / 2 + dx / 2. The wedge
                        reference (analytic.wedge_contact_load) is P = a E* cot(alpha),
                        E* = E / (1 - nu^2) for a rigid indenter on a half-plane
                        (small-slope theory: alpha = 45 degrees is outside its range, and the
                        block is 20 deep, not a half-plane: a guide, not a target)
"""
from __future__ import annotations

import math

import numpy as np
from pydantic import BaseModel, ConfigDict

from ..physics.plasticity import von_mises
from ..physics.schedule import displacement
from ..reference.analytic import wedge_contact_load
from ..runs import case_of, catalogue_runs
from . import register
from .common import pdf_pages, write_json


_trap = getattr(np, "trapezoid", None) or np.trapz
CONTACT_DISTANCE = 1.05  # spacings: block particles this close to the indenter are in contact



def smooth(y: np.ndarray, frac: float = 0.01) -> np.ndarray:
    w = max(1, int(round(frac * len(y))) | 1)
    if w == 1 or len(y) < w:
        return y.copy()
    k = np.ones(w) / w
    pad = w // 2
    yp = np.concatenate([np.full(pad, y[0]), y, np.full(pad, y[-1])])
    return np.convolve(yp, k, mode="valid")


def analyse(ds) -> dict:
    case = case_of(ds)
    rep = case.report
    ind_name = rep.get("indenter", "indenter")
    blk_name = rep.get("block", "block")
    cond = next(c for c in case.conditions if (c.name or "") == ind_name)
    vy = float(cond.velocity[1])
    sched = cond.schedule or [[0.0, 1.0]]
    names = ds.attrs["body_names"]
    body = ds.body.values
    blk = body == names.index(blk_name)
    ind = body == names.index(cond.body)
    sp = case.spacing
    ts = ds["time_of_step"].values
    load = ds[f"force_{ind_name}_y"].values
    depth = -displacement(sched, vy, ts)
    ls = smooth(load)
    turn = int(np.argmax(depth))
    peak = float(ls.max())
    # full withdrawal: back at the starting position (depth 0) on the way up
    back = np.flatnonzero((np.arange(len(depth)) > turn) & (depth <= 0.0))
    iz = int(back[0]) if len(back) else len(depth) - 1
    resid = float(ls[iz])
    cyc = slice(0, iz + 1)
    work = float(_trap(load[cyc], depth[cyc]))
    w_load = float(_trap(load[: turn + 1], depth[: turn + 1]))
    w_unload = float(-_trap(load[turn : iz + 1], depth[turn : iz + 1]))
    unl = np.arange(turn, len(ls))
    below = unl[ls[unl] < 0.02 * peak]
    contact_loss = float(depth[below[0]]) if len(below) else None
    # stresses
    sig = ds.stress.values[:, blk]
    szz = ds.stress_zz.values[:, blk] if "stress_zz" in ds else None
    vm = von_mises(sig, szz)
    pl = case.physics.plasticity
    sy = float(pl.yield_stress) if pl is not None else None
    out = {
        "variant": ds.attrs.get("variant") or "base",
        "contact": case.interaction_mode(blk_name, cond.body),
        "yield_stress": sy,
        "peak_load": peak,
        "peak_load_raw": float(load.max()),
        "peak_depth": float(depth[turn]),
        "depth_at_peak_load": float(depth[int(np.argmax(ls))]),
        "residual_load": resid,
        "residual_load_ratio": resid / peak if peak > 0 else None,
        "plastic_work": work,
        "loading_work": w_load,
        "unloading_work": w_unload,
        "contact_loss_depth": contact_loss,
        "withdrawn_depth": float(depth[iz]),
        "suction_load": float(min(0.0, ls[turn:].min())),
        "final_depth": float(depth[-1]),
        "final_load": float(ls[-1]),
        "max_von_mises": float(vm.max()),
        "max_von_mises_over_yield": float(vm.max() / sy) if sy else None,
        "steps": int(ds.attrs["steps"]),
        "wall_seconds": float(ds.attrs["wall_seconds"]),
    }
    if "plastic_strain" in ds:
        ep = ds["plastic_strain"].values[-1]
        V = ds.mass.values / ds.density.values[-1]
        syp = np.where(blk, sy, 0.0)
        out["plastic_dissipation"] = float(np.sum(syp * ep * V))
        out["plastic_particles"] = int(np.sum(ep > 0))
        out["max_plastic_strain"] = float(ep.max())
    # surface
    pos = ds.position.values
    x0 = pos[0]
    apex_x = float(rep.get("apex_x", x0[ind, 0].mean()))
    top = blk & (x0[:, 1] >= x0[blk, 1].max() - 0.5 * sp)
    t = ds.time.values
    fr_depth = -displacement(sched, vy, t)
    fz = int(np.argmin(np.abs(t - ts[iz])))  # the frame nearest full withdrawal
    if "plastic_strain" in ds:
        ep_z = ds["plastic_strain"].values[fz]
        out["plastic_dissipation_at_withdrawal"] = float(np.sum(np.where(blk, sy, 0.0) * ep_z * ds.mass.values
                                                             / ds.density.values[fz]))
    # block particles thrown out of the block: further than the kernel support 2h
    # outside its initial bounding box, at the last frame
    lo, hi = x0[blk].min(axis=0) - 2.0 * case.h, x0[blk].max(axis=0) + 2.0 * case.h
    outside = ((pos[:, blk] < lo) | (pos[:, blk] > hi)).any(axis=2)
    out["escaped_particles"] = int(outside[-1].sum())
    esc = np.flatnonzero(outside.any(axis=1))
    out["escape_time"] = float(t[esc[0]]) if len(esc) else None
    y_top = float(x0[blk, 1].max())
    cols = x0[top, 0]
    near = np.abs(cols - apex_x) <= sp
    h_z = surface(pos[fz, blk], cols, sp) - y_top
    h_end = surface(pos[-1, blk], cols, sp) - y_top
    # energy budget over the cycle to full withdrawal: what the indenter put in (net
    # work) against what the block holds (strain and kinetic energy) and what the
    # plasticity took; a positive excess is energy the scheme made
    se = ds["strain_energy"].values
    ke = ds["kinetic_energy"].values
    held = float(se[iz] + ke[iz])
    taken = out.get("plastic_dissipation_at_withdrawal", 0.0)
    out["energy_budget"] = {
        "work_in_loading": w_load,
        "strain_energy_at_turn": float(se[turn]),
        "net_work_to_withdrawal": work,
        "strain_energy_at_withdrawal": float(se[iz]),
        "kinetic_energy_at_withdrawal": float(ke[iz]),
        "plastic_dissipation_at_withdrawal": taken,
        "excess": held + taken - work,
        "excess_over_loading_work": (held + taken - work) / w_load if w_load > 0 else None,
    }
    out["residual_depth"] = float(-np.nanmean(h_z[near]))
    out["residual_depth_time"] = float(t[fz])
    out["final_residual_depth"] = float(-np.nanmean(h_end[near]))
    # pile-up: highest rise of the surface above its initial height at full withdrawal
    out["pile_up"] = float(np.nanmax(h_z))
    # contact width against load, per frame
    a_list, p_list, d_list = [], [], []
    from scipy.spatial import cKDTree

    for f in range(len(t)):
        tree = cKDTree(pos[f, ind])
        dmin, _ = tree.query(pos[f, blk])
        touch = dmin < CONTACT_DISTANCE * sp
        if touch.any():
            xb = pos[f, blk, 0][touch]
            a_list.append(0.5 * (xb.max() - xb.min()) + 0.5 * sp)
        else:
            a_list.append(0.0)
        p_list.append(float(np.interp(t[f], ts, ls)))
        d_list.append(float(fr_depth[f]))
    mat = case.body(blk_name).material
    E_star = mat.E / (1.0 - mat.nu**2)
    alpha = math.radians(float(rep.get("half_angle_deg", 45.0)))
    out["_curve"] = (depth, load, ls, turn)
    out["_contact"] = (np.array(d_list), np.array(a_list), np.array(p_list), t, turn_time(sched))
    out["_ref"] = (E_star, alpha)
    out["_surface"] = (pos, x0, top, t, fr_depth, blk)
    out["_vm"] = (vm, sy, pos, blk)
    a_peak = a_list[int(np.argmax(fr_depth))]
    out["contact_half_width_at_peak"] = float(a_peak)
    out["wedge_load_at_that_width"] = float(wedge_contact_load(E_star, alpha, a_peak))
    if "plastic_strain" in ds:
        out["_ep"] = ds["plastic_strain"].values
    return out


def surface(p: np.ndarray, cols: np.ndarray, sp: float) -> np.ndarray:
    """Height of the block's surface over each lattice column: the highest block
    particle whose x lies within 0.75 spacings of the column (windows overlap, so a
    column whose particles have moved aside still sees its neighbours' top; particles
    may have changed places, so the initial top row is not the surface)."""
    out = np.full(len(cols), np.nan)
    for k, c in enumerate(cols):
        sel = np.abs(p[:, 0] - c) <= 0.75 * sp
        if sel.any():
            out[k] = p[sel, 1].max()
    return out


def turn_time(sched):
    """Time at which the schedule's factor changes sign (the withdrawal)."""
    for (t0, f0), (t1, f1) in zip(sched, sched[1:]):
        if f0 > 0 >= f1:
            return float(t1)
    return None


class Settings(BaseModel):
    """The [report] table of indentation: the indenter and block bodies, the wedge half angle and apex."""

    model_config = ConfigDict(extra="forbid", strict=True)
    indenter: str | None = None
    block: str | None = None
    half_angle_deg: float | None = None
    apex_x: float | None = None

@register("indentation", settings=Settings)
def report(name: str, out_dir):
    import matplotlib.pyplot as plt

    runs = catalogue_runs(name)
    if not runs:
        raise FileNotFoundError(f"no complete run of {name}: run `sphbench run {name}` first")
    res = {v: analyse(ds) for v, ds in runs.items()}
    order = sorted(res, key=lambda v: ({"elastic": 0, "plastic": 1, "plastic_text": 2, "elastic_kernel": 3}.get(v, 4), v))
    pdf = out_dir / f"{name}.pdf"
    with pdf_pages(pdf) as pages:
        # load-displacement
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
        pages.savefig(fig)
        plt.close(fig)
        # surface profiles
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
        pages.savefig(fig)
        plt.close(fig)
        # contact width against load, with the wedge reference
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
        pages.savefig(fig)
        plt.close(fig)
        # load against time: suction of the kernel-only variant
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
        pages.savefig(fig)
        plt.close(fig)
        # von Mises / plastic strain at the peak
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
            pages.savefig(fig)
            plt.close(fig)
        # energy budget to full withdrawal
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
        pages.savefig(fig)
        plt.close(fig)
    public = {v: {k: val for k, val in res[v].items() if not k.startswith("_")} for v in order}
    js = write_json(out_dir / f"{name}.json", public)
    return pdf, js
