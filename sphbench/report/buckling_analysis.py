"""Buckling struts, the analysis of one run (the measures are defined in report/buckling.py).

The strut from its spec, the applied load, lateral and modal amplitudes, the critical-load
rule, mode shapes, the elastica."""
from __future__ import annotations

import math

import numpy as np

from ..authoring import euler_load, lateral_period
from ..reference import analytic as an
from ..runs import case_of

LOAD_WINDOW = (0.2, 0.7)  # of P_cr: the loads the Southwell fit uses (iterated)
SEED_WINDOW = (0.02, 0.5)  # of t: the lateral window of the first (seed) Southwell fit
THRESHOLD = 0.01  # of t: the secondary (threshold) rule
MODE_AMPLITUDES = (0.01, 0.05)  # of t: the shapes compared with the Euler modes


def critical_load(load, lateral, t, load_window=LOAD_WINDOW, seed_window=SEED_WINDOW, threshold=THRESHOLD,
                  max_iter=50, min_points=8, min_r2=0.95) -> dict:
    """The critical-load rule of this report, on a loading history (load, lateral):

    1. seed: the Southwell fit of reference.analytic.critical_load_from_curve on the
       samples with seed_window[0] t <= |lateral| <= seed_window[1] t (its default
       rule), P_0;
    2. repeat: the Southwell fit on the samples (before the first one past P_k's
       window) with load_window[0] P_k <= load <= load_window[1] P_k gives P_k+1,
       until the selected samples repeat (a fixed point; or a cycle, whose fits are
       averaged, where a noisy sample moves in and out of the window).

    Step 2 keeps the fit on loads where the strut still follows its static path:
    near P_cr its lateral stiffness, hence its lowest frequency, goes to zero and
    any finite loading rate lags there, which biases a fit on the large deflections
    of step 1 upwards. The rule fails (P_cr = nan, ``converged`` False) when step 2
    does not converge within max_iter or its window holds fewer than min_points
    samples, or when the final fit's R^2 is below min_r2: a curve that is not of the
    Southwell form on those loads (a start-up transient, a strut that goes irregular
    at the particle scale before it buckles) has no fixed point or no straight line.
    Also returned: the threshold load (|lateral| > threshold t).
    Returns ``{"P_cr", "P_cr_seed", "delta0", "r2", "n_fit", "iterations",
    "converged", "P_cr_threshold", "selected"}`` (``selected``: the samples used)."""
    P = np.asarray(load, float)
    d = np.asarray(lateral, float)
    seed = an.critical_load_from_curve(P, d, t, threshold_fraction=threshold, fit_fractions=seed_window)
    Pk = seed["P_cr"]
    res = {"P_cr": float("nan"), "delta0": float("nan"), "r2": float("nan"), "n_fit": 0}
    sel = np.zeros(len(P), bool)
    it = 0
    done = False
    seen = []  # (selection, fit) of every iteration: the samples are discrete, so the
    # iteration ends when a selection comes back (a fixed point, or a cycle whose fits
    # are averaged: noisy samples can move in and out of the window by one)
    while np.isfinite(Pk) and it < max_iter:
        it += 1
        past = np.nonzero(P > load_window[1] * Pk)[0]
        stop = past[0] if past.size else len(P)
        sel = np.zeros(len(P), bool)
        sel[:stop] = (P[:stop] >= load_window[0] * Pk) & (P[:stop] <= load_window[1] * Pk)
        if sel.sum() < min_points:
            break
        key = sel.tobytes()
        back = [k for k, (kk, _) in enumerate(seen) if kk == key]
        if back:
            cyc = [f for _, f in seen[back[0]:]]
            res = dict(cyc[-1])
            for q in ("P_cr", "delta0", "r2"):
                res[q] = float(np.mean([f[q] for f in cyc]))
            res["cycle"] = len(cyc)
            done = all(np.isfinite(f["P_cr"]) for f in cyc)
            break
        r = an.critical_load_from_curve(P[sel], d[sel], t, fit_fractions=(0.0, np.inf))
        seen.append((key, r))
        res = r
        Pk = r["P_cr"]
    done = done and res["r2"] >= min_r2
    nan = float("nan")
    return {"P_cr": res["P_cr"] if done else nan, "P_cr_seed": seed["P_cr"], "delta0": res["delta0"] if done else nan,
            "r2": res["r2"] if done else nan, "n_fit": res["n_fit"], "iterations": it, "converged": bool(done),
            "cycle": res.get("cycle", 0), "P_cr_threshold": seed["P_cr_threshold"], "selected": sel}



def scheme_of(case) -> str:
    """The scheme a run used, from its spec: "thesis" (updated form), "corrected"
    (updated, gradient correction), "total" (B-corrected total form), "quadratic" (total
    form with the quadratic fit), "quadratic_cell" (the same with its cell quadrature)."""
    ph = case.physics
    if ph.formulation == "total":
        if ph.quadratic is None:
            return "total"
        return "quadratic_cell" if ph.quadratic.cell_quadrature else "quadratic"
    return "corrected" if ph.gradient_correction else "thesis"


def strut_of(case):
    """Strut geometry and loading read from a resolved case."""
    b = case.body("strut")
    sh = b.geometry.shape
    rep = case.report
    sp = case.spacing
    crow = int(rep.get("clamp_rows", 3))
    c = crow * sp
    t, total = float(sh.size[0]), float(sh.size[1])
    end = an._end_key(rep.get("end", "fixed-free"))
    load = [k for k in case.conditions if k.kind == "force"]
    return {"t": t, "L": total - 2 * c, "c": c, "spacing": sp, "end": end, "origin": list(sh.origin),
            "E": b.material.E, "nu": b.material.nu, "rho": b.material.rho, "clamp_rows": crow,
            "role": rep.get("role", "sweep"), "force": load[0] if load else None,
            "periods": rep.get("periods"), "drive": rep.get("drive", "")}


def applied_load(st, ds):
    """Axial load at each frame: |F(t)| of the force condition, or for a velocity-driven
    top the reaction force_top_y averaged over the steps since the previous frame."""
    tf = ds.time.values
    f = st["force"]
    if f is not None:
        F = math.hypot(*f.force)
        return F * (np.minimum(tf / f.ramp_time, 1.0) if f.ramp_time else np.ones_like(tf))
    ts = ds.time_of_step.values
    r = ds["force_top_y"].values  # the strut pushes the top rows up: the compressive load
    out = np.zeros_like(tf)
    k = np.searchsorted(ts, tf, side="right")
    for i in range(1, len(tf)):
        a, b = k[i - 1], max(k[i], k[i - 1] + 1)
        out[i] = r[a:b].mean()
    return out


def centreline(st, ds):
    """Rows of the strut (by initial y): s from the clamp face, the rows' mean
    positions per frame (frames, rows, 2) and their initial mean positions."""
    x = ds.position.values
    x0 = x[0]
    y0 = st["origin"][1]
    sp = st["spacing"]
    row = np.floor((x0[:, 1] - y0) / sp).astype(int)
    rows = np.unique(row)
    cnt = np.array([(row == r).sum() for r in rows])
    M = np.zeros((len(rows), len(x0)))
    for k, r in enumerate(rows):
        M[k, row == r] = 1.0 / cnt[k]
    pos = np.einsum("rp,fpa->fra", M, x)
    s = (rows + 0.5) * sp - st["c"]
    return s, pos, pos[0]


def tip_rotation(st, ds):
    """Rotation (radians, counter-clockwise positive) of the top clamp_rows rows
    against their initial positions: the least-squares (Kabsch) angle."""
    x = ds.position.values
    x0 = x[0]
    top = x0[:, 1] > st["origin"][1] + st["L"] + st["c"] - 1e-9
    c0 = x0[top] - x0[top].mean(axis=0)
    c = x[:, top] - x[:, top].mean(axis=1, keepdims=True)
    cross = np.sum(c0[None, :, 0] * c[:, :, 1] - c0[None, :, 1] * c[:, :, 0], axis=1)
    dot = np.sum(c0[None] * c, axis=(1, 2))
    return np.arctan2(cross, dot)


def lateral_of(st, s, pos, pos0):
    """Lateral displacement per frame at the measuring point (module doc)."""
    w = pos[:, :, 0] - pos0[None, :, 0]
    if st["end"] == "fixed-free":
        top = s > st["L"]
        return w[:, top].mean(axis=1)
    k = int(np.argmin(np.abs(s - 0.5 * st["L"])))
    return w[:, k]


def modal_amplitude(st, s, pos, pos0):
    """First-mode amplitude of the lateral displacement per frame: the least-squares
    projection of w(s) on the Euler mode phi (1 at the tip / at mid-span) over the
    rows with 0 < s < L. What the Southwell rule is fitted on: other modes and
    unamplified lateral drift (a load applied off the stiffness centre of a
    jittered strut) stay out of it."""
    w = pos[:, :, 0] - pos0[None, :, 0]
    free = (s > 0) & (s < st["L"])
    phi = an.mode_shape(s[free], st["L"], st["end"])
    return w[:, free] @ phi / (phi @ phi)


def _interp_at(values, target, series):
    """First crossing of |series| >= target: linear interpolation of ``values``
    (frames first) between the bracketing frames; None if never reached."""
    a = np.abs(series)
    hit = np.nonzero(a >= target)[0]
    if hit.size == 0 or hit[0] == 0:
        return None, None
    i = int(hit[0])
    w = (target - a[i - 1]) / (a[i] - a[i - 1])
    return (1 - w) * values[i - 1] + w * values[i], (i - 1 + w)


def mode_shape_at(st, s, pos, pos0, frac):
    """Deflected shape at amplitude frac * t against the Euler mode (module doc)."""
    w = pos[:, :, 0] - pos0[None, :, 0]
    L = st["L"]
    free = (s > 0) & (s < L)
    if st["end"] == "fixed-free":
        amp = np.array([np.interp(L, s, wf) for wf in w])
    else:
        amp = np.array([np.interp(0.5 * L, s, wf) for wf in w])
    shape, fpos = _interp_at(w, frac * st["t"], amp)
    if shape is None:
        return None
    A = float(np.interp(L if st["end"] == "fixed-free" else 0.5 * L, s, shape))
    phi = an.mode_shape(s[free], L, st["end"])
    Af = float(shape[free] @ phi / (phi @ phi))  # least-squares amplitude of the mode
    rms = float(np.sqrt(np.mean((shape[free] - Af * phi) ** 2)) / abs(Af))
    return {"frame": fpos, "amplitude": A, "amplitude_fit": Af, "s": s[free], "w": shape[free], "phi": phi,
            "rms_error": rms}


def analyse_bending(ds, case, st) -> dict:
    """A static bending test (role "bending", bending_overrides): the settled tip
    deflection delta (the loaded top rows' mean lateral displacement, averaged over
    the last 10% of the frames) against Timoshenko's cantilever with a tip load F at
    L_b = L + c/2: delta = F L_b^3 / (3 k^2 E' I) + F L_b / (kappa G A), kappa = 5/6,
    so (t_eff / t)^2 = k^2 = F L_b^3 / (3 E' I (delta - F L_b / (kappa G A)))."""
    s, pos, pos0 = centreline(st, ds)
    lat = lateral_of(st, s, pos, pos0)
    nf = len(lat)
    last = slice(int(0.9 * nf), nf)
    F = float(st["force"].force[0])
    t, L, c = st["t"], st["L"], st["c"]
    Lb = L + 0.5 * c
    Ep = float(an.plane_strain_modulus(st["E"], st["nu"]))
    I = t**3 / 12.0
    G = st["E"] / (2.0 * (1.0 + st["nu"]))
    d = float(np.mean(lat[last]))
    d_shear = F * Lb / (5.0 / 6.0 * G * t)
    k2 = F * Lb**3 / (3.0 * Ep * I * (d - d_shear))
    ts, ke, se = ds.time_of_step.values, ds.kinetic_energy.values, ds.strain_energy.values
    fin = ts > 0.9 * ts[-1]
    return {"variant": ds.attrs.get("variant") or "base", "scheme": scheme_of(case), "role": "bending",
            "end": st["end"], "L": L, "t": t,
            "spacing": st["spacing"], "particles_across": int(round(t / st["spacing"])), "periods": st["periods"],
            "damping": case.physics.damping.rate if case.physics.damping else 0.0, "drive": st["drive"],
            "particles": int(ds.attrs["particles"]), "steps": int(ds.attrs["steps"]),
            "wall_seconds": float(ds.attrs["wall_seconds"]), "force": F, "bending_length": Lb,
            "tip_deflection": d, "tip_deflection_euler_bernoulli": F * Lb**3 / (3.0 * Ep * I),
            "tip_deflection_shear": d_shear, "tip_deflection_drift_last_10pct": float(np.ptp(lat[last]) / abs(d)),
            "ke_over_se_final": float(np.max(ke[fin] / np.maximum(se[fin], 1e-300))),
            "t_eff_ratio": math.sqrt(k2) if k2 > 0 else float("nan"), "P_cr": float("nan"),
            "_lateral": lat, "_time": ds.time.values, "_st": st}


def analyse(ds) -> dict:
    case = case_of(ds)
    st = strut_of(case)
    if st["role"] == "bending":
        return analyse_bending(ds, case, st)
    s, pos, pos0 = centreline(st, ds)
    lat = lateral_of(st, s, pos, pos0)
    a1 = modal_amplitude(st, s, pos, pos0)
    P = applied_load(st, ds)
    t, L = st["t"], st["L"]
    E = float(an.plane_strain_modulus(st["E"], st["nu"]))
    PE = euler_load(L, t, st["E"], st["nu"], st["end"])
    cr = critical_load(P, a1, t)
    lam = float(an.slenderness(L, t))
    out = {
        "variant": ds.attrs.get("variant") or "base", "scheme": scheme_of(case), "role": st["role"],
        "end": st["end"], "L": L, "t": t,
        "spacing": st["spacing"], "particles_across": int(round(t / st["spacing"])), "slenderness": lam,
        "L_over_t": L / t, "particles": int(ds.attrs["particles"]), "steps": int(ds.attrs["steps"]),
        "wall_seconds": float(ds.attrs["wall_seconds"]), "E_plane_strain": E, "P_euler": PE,
        "T1": lateral_period(L, t, st["E"], st["nu"], st["rho"], st["end"]), "periods": st["periods"],
        "P_cr": cr["P_cr"], "P_cr_threshold": cr["P_cr_threshold"], "southwell_delta0": cr["delta0"],
        "southwell_r2": cr["r2"], "southwell_points": cr["n_fit"], "southwell_iterations": cr["iterations"], "rule_converged": cr["converged"],
        "P_cr_lateral_window": cr["P_cr_seed"],
        "P_cr_over_euler": cr["P_cr"] / PE, "sigma_cr": cr["P_cr"] / t,
        "damping": case.physics.damping.rate if getattr(case.physics, "damping", None) else 0.0,
        "drive": st["drive"],
        "_lateral": lat, "_modal": a1, "_load": P, "_time": ds.time.values, "_s": s, "_pos": pos, "_pos0": pos0, "_st": st,
        "_ke": (ds.time_of_step.values, ds.kinetic_energy.values, ds.strain_energy.values),
    }
    sel = cr["selected"]
    out["_southwell_sel"] = sel
    # kinetic over strain energy while the fit window's loads are applied
    ts, ke, se = out["_ke"]
    if sel.any():
        tf = out["_time"][sel]
        win = (ts >= tf.min()) & (ts <= tf.max())
        out["ke_over_se_in_fit_window"] = float(np.max(ke[win] / np.maximum(se[win], 1e-300))) if win.any() else None
    else:
        out["ke_over_se_in_fit_window"] = None
    for frac in MODE_AMPLITUDES:
        ms = mode_shape_at(st, s, pos, pos0, frac)
        out[f"mode_shape_rms_error_{round(100 * frac)}pct"] = ms["rms_error"] if ms else None
        out[f"_mode_{round(100 * frac)}"] = ms
    if st["end"] == "fixed-free":
        rot = tip_rotation(st, ds)
        out["_rotation"] = rot
        out["max_tip_rotation_deg"] = float(np.degrees(np.max(np.abs(rot))))
        if st["role"] == "large_deflection":
            out.update(elastica_compare(st, s, pos, pos0, rot, P))
            fin = ts > ts[-1] * 0.9
            out["ke_over_se_final"] = float(np.max(ke[fin] / np.maximum(se[fin], 1e-300)))
    return out


def elastica_compare(st, s, pos, pos0, rot, P, settle_fraction=0.1):
    """The settled large-deflection strut against the elastica (module doc): the last
    frame's centre line and tip rotation theta; the elastica with the tip rotation
    theta (load ratio elastica_load_for_tip_angle(theta)) over the bending length
    L_b = L + c/2, laid on the side the strut took."""
    L, c = st["L"], st["c"]
    nf = len(rot)
    last = slice(max(1, int(nf * (1 - settle_fraction))), nf)
    theta = float(abs(rot[-1]))
    out = {"tip_rotation_deg": math.degrees(theta),
           "tip_rotation_spread_deg": float(np.degrees(np.ptp(np.abs(rot[last])))),
           "load_final": float(P[-1])}
    if theta < 1e-3:
        out["elastica_shape_error"] = None
        return out
    shape = pos[-1]
    ratio = float(an.elastica_load_for_tip_angle(theta))
    base = np.array([np.interp(0.0, s, pos0[:, 0]), st["origin"][1] + c])  # clamp face, on the centre line
    for key, Lb in (("", L + 0.5 * c), ("_L", L)):
        el = an.elastica_fixed_free(ratio, L=Lb, n=400)
        use = (s > 0) & (s <= Lb)
        # elastica: x along the original axis (up), y lateral; the SPH strut bends to
        # either side, so the elastica is mirrored onto the side it took
        side = np.sign(shape[use][-1, 0] - base[0]) or 1.0
        ex = np.interp(s[use], el["s"], el["y"]) * side + base[0]
        ey = np.interp(s[use], el["s"], el["x"]) + base[1]
        d = np.hypot(shape[use, 0] - ex, shape[use, 1] - ey)
        out[f"elastica_shape_error{key}"] = float(np.sqrt(np.mean(d**2)) / Lb)
        if key == "":
            out["_elastica"] = {"s": s[use], "sph": shape[use], "el": np.stack([ex, ey], 1), "Lb": Lb,
                                "base": base, "side": side}
            out["tip_position_sph"] = ((shape[use][-1] - base) / Lb).tolist()
            out["tip_position_elastica"] = [float(el["y"][-1] / Lb * side), float(el["x"][-1] / Lb)]
    out["elastica_load_ratio_for_this_rotation"] = ratio
    return out
