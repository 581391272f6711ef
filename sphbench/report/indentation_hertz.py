"""The round indenter on the A.9 block (catalogue/indentation_round.toml) against Hertz line contact: its measures and its page.

Hertz line contact (a rigid cylinder of radius R on an elastic half-plane, plane strain) ties the load per unit
thickness to the contact half-width, P = pi a^2 E* / (4 R), E* = E / (1 - nu^2) (reference/analytic.py
hertz_cylinder_half_width). It gives no load-depth relation: in plane strain a half-plane's surface displacement
is defined only against a datum at depth, so the curve of load against the indenter's displacement is compared
with Hertz through the contact half-width measured at the same displacement.

Measures (``indentation.json``: ``round_indenter_error`` and the object ``round_indenter``):
    load, depth          as the indentation report: force_<indenter>_y, and the indenter's displacement from its
                         condition's schedule
    contact forces       per stored frame, the penalty force on each indenter particle from the block particles
                         under it, k w max(R_contact - (y_i - y_j), 0) with the hat weight w = 1 - |x_i - x_j| / dx
                         over the block particles j within one spacing across and R_contact below (the contact law
                         with the block's normals taken vertical: the slope is small where the indenter touches);
                         their sum is checked against the load (``contact_force_sum_over_load``)
    contact half-width   from the second moment of those forces about the axis, a = 2 sqrt(sum F x^2 / sum F),
                         which is Hertz's half-width for Hertz's pressure p0 sqrt(1 - x^2 / a^2) (<x^2> = a^2 / 4);
                         the particles' touching rule of the indentation report counts whole spacings (a moves
                         in steps of dx / 2: 0.5, 1.5, 2.5 on this case) and so is no measure of a of 1 to 3
    round_indenter_error relative RMS of the load against Hertz's at the measured half-width,
                         sqrt(mean (P - P_H(a))^2) / sqrt(mean P_H(a)^2), over the stored frames of the loading
                         branch with a contact (P the 1%-smoothed load at the frame's time)
"""
from __future__ import annotations

import math

import numpy as np

from ..physics.schedule import displacement
from ..reference.analytic import hertz_cylinder_half_width
from ..runs import case_of
from .indentation_analysis import smooth


def hertz_line_load(a, R, E_star):
    """Load per unit thickness of Hertz line contact at half-width a: P = pi a^2 E* / (4 R)."""
    return np.pi * np.asarray(a, float) ** 2 * E_star / (4.0 * R)


def analyse(ds) -> dict:
    """The measures of one run of the round indenter (the module docstring)."""
    from scipy.spatial import cKDTree

    case = case_of(ds)
    rep = case.report
    ind_name, blk_name = rep.get("indenter", "indenter"), rep.get("block", "block")
    R = float(rep["radius"])
    cond = next(c for c in case.conditions if (c.name or "") == ind_name)
    vy = float(cond.velocity[1])
    sched = cond.schedule or [[0.0, 1.0]]
    names = list(ds.attrs["body_names"])
    body = ds.body.values
    blk, ind = body == names.index(blk_name), body == names.index(cond.body)
    sp = case.spacing
    ts = ds["time_of_step"].values
    load = ds[f"force_{ind_name}_y"].values
    ls = smooth(load)
    depth = -displacement(sched, vy, ts)
    turn = int(np.argmax(depth))
    t = ds.time.values
    pos = ds.position.values
    fd = -displacement(sched, vy, t)
    it = next(i for i in case.interactions if set(i.bodies) == {blk_name, cond.body})
    Ea, Eb = case.body(blk_name).material.E, case.body(cond.body).material.E
    k = it.stiffness * 2.0 * Ea * Eb / (Ea + Eb)
    x_axis = float(pos[0, ind][np.argmin(pos[0, ind, 1]), 0])
    a = np.zeros(len(t))
    fsum = np.zeros(len(t))
    for f in range(len(t)):
        xi, xb = pos[f, ind], pos[f, blk]
        tree = cKDTree(xb)
        F = np.zeros(len(xi))
        for i, nb in enumerate(tree.query_ball_point(xi, math.hypot(sp, it.R_contact))):
            for j in nb:
                dxa, dya = abs(xi[i, 0] - xb[j, 0]), xi[i, 1] - xb[j, 1]
                if dxa < sp and 0.0 < dya < it.R_contact:
                    F[i] += k * (1.0 - dxa / sp) * (it.R_contact - dya)
        fsum[f] = F.sum()
        if fsum[f] > 0:
            a[f] = 2.0 * math.sqrt(np.sum(F * (xi[:, 0] - x_axis) ** 2) / fsum[f])
    P = np.interp(t, ts, ls)
    mat = case.body(blk_name).material
    E_star = mat.E / (1.0 - mat.nu ** 2)
    ph = hertz_line_load(a, R, E_star)
    loading = (t <= ts[turn]) & (a > 0)
    err = float(np.sqrt(np.mean((P[loading] - ph[loading]) ** 2)) / np.sqrt(np.mean(ph[loading] ** 2))) \
        if loading.any() else float("nan")
    fpk = int(np.argmax(np.where(t <= ts[turn], fd, -np.inf)))
    out = {
        "variant": case.variant or "base", "radius": R, "E_star": E_star,
        "peak_depth": float(depth[turn]), "peak_load": float(ls[:turn + 1].max()),
        "load_at_peak_depth": float(P[fpk]), "contact_half_width_at_peak_depth": float(a[fpk]),
        "hertz_load_at_that_width": float(ph[fpk]),
        "hertz_half_width_at_that_load": float(hertz_cylinder_half_width(max(P[fpk], 0.0), R, E_star)),
        "frames_compared": int(loading.sum()),
        "contact_force_sum_over_load": float(np.median(fsum[loading] / np.where(P[loading] > 0, P[loading], np.nan)))
        if loading.any() else None,
        "steps": int(ds.attrs["steps"]), "wall_seconds": float(ds.attrs["wall_seconds"]),
        "error": err, "_curve": (depth, load, ls, turn), "_frames": (fd, a, P, ph, loading),
    }
    return out


def page(r: dict):
    """Load against displacement with Hertz's load at the measured half-width, and the half-width against load."""
    import matplotlib.pyplot as plt

    depth, load, ls, turn = r["_curve"]
    fd, a, P, ph, loading = r["_frames"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.5), constrained_layout=True)
    a1.plot(depth, load, color="0.8", lw=0.5)
    a1.plot(depth[: turn + 1], ls[: turn + 1], "b-", label="SPH loading")
    a1.plot(depth[turn:], ls[turn:], "r--", label="SPH unloading")
    a1.plot(fd[loading], ph[loading], "ko", ms=3, label=r"Hertz $\pi a^2 E^*/(4R)$ at the measured a")
    a1.set_xlabel("indenter displacement (spacings)")
    a1.set_ylabel("load per unit thickness")
    a1.legend(fontsize=7)
    a1.grid(alpha=0.3)
    pp = np.linspace(0.0, max(float(P.max()), 1e-9), 100)
    a2.plot(P[loading], a[loading], "bo", ms=3, label="SPH (loading frames)")
    a2.plot(pp, hertz_cylinder_half_width(pp, r["radius"], r["E_star"]), "k-",
            label=r"Hertz $a = \sqrt{4PR/(\pi E^*)}$")
    a2.set_xlabel("load per unit thickness")
    a2.set_ylabel("contact half-width a (spacings)")
    a2.legend(fontsize=7)
    a2.grid(alpha=0.3)
    fig.suptitle(f"indentation_round/{r['variant']}: disc R {r['radius']:g} on the A.9 block against Hertz line contact; "
                 f"relative RMS load error (loading) {r['error']:.3f}", fontsize=9)
    return fig
