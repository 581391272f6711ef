"""Indentation (A.9), the measures of one run: load-displacement loading and unloading (Figs 5.2, 5.3),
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

from ..physics.plasticity import von_mises
from ..physics.schedule import displacement
from ..reference.analytic import wedge_contact_load
from ..runs import case_of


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
