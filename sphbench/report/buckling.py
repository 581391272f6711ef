"""Buckling struts (A.14, thesis 6.3): SPH struts against Euler theory and the
elastica, and the effective thickness of an SPH strut.

Runs are classified by their own spec (``report.role`` and ``report.end``, the
strut rectangle, the clamp rows), never by run names, so a point of the
``slenderness`` sweep and a variant of ``buckling`` with the same spec are the
same run.

Geometry. The strut is a rectangle t x (L + 2 c), c = clamp rows x spacing (3 x 1
at the Appendix resolution): the bottom c is clamped (velocity 0), the top c
carries the load; L, the Appendix's unsupported length, runs between the two.
s is the distance along the strut from the clamp face (y = c). Fixed-fixed: the
top rows are held sideways, so they are a second clamp and the bending length is
L. Fixed-free: the top rows are free and loaded in equal shares, so the strut
bends over s in [0, L + c] with the load's centroid at s = L + c/2; the Euler
comparison uses the Appendix's L (as the thesis did, and as the contract keys
do) and the report also gives the effective thickness with the bending length
L + c/2 (``t_eff_ratio_bending_length``).

Measures (reports/buckling.json):
    lateral          fixed-free: the mean x displacement of the loaded top rows
                     (the tip); fixed-fixed: the mean x displacement of the row
                     nearest mid-span. Displacements are from the initial
                     (perturbed) positions, so they are those the load adds.
    load             the applied force |F(t)| of the force condition (exact); for
                     a velocity-driven run (the Appendix's loading) the reaction
                     force_top_y (the strut pushing the top rows up) averaged over
                     each frame interval.
    P_cr rule        Southwell plot (reference.analytic.critical_load_from_curve)
                     on the samples with SOUTHWELL_WINDOW[0] t <= |lateral| <=
                     SOUTHWELL_WINDOW[1] t taken before |lateral| first exceeds the
                     upper bound; the threshold load (|lateral| > 1% t) is reported
                     beside it.
    t_eff_ratio      k from sigma_cr = k^2 alpha pi^2 E' / lambda^2 fitted through
                     the origin over the fixed-free sweep points (the thesis's Fig
                     6.9 and its 0.83), sigma_cr = P_cr / t, lambda = L sqrt(12) / t,
                     E' = E/(1-nu^2) (plane strain): k^2 is the SPH bending stiffness
                     over the nominal one, t_eff = k t through the radius of gyration.
                     The fixed-fixed fit, the joint least-squares fit and the fits of
                     the seed window's critical loads are given beside it.
    fit_r2           R^2 of the free inverse-square fit sigma = A / lambda^2, the
                     lower of the two end conditions (each fitted alone).
    critical_load_error_raw / _fitted
                     max over every sweep point (both end conditions) of
                     |P_cr / P_E - 1| with P_E the Euler load of the nominal strut /
                     of the fitted one (k^2 P_E, k = t_eff_ratio).
    mode_shape_rms_error
                     at the frame where the amplitude (fixed-free: lateral at
                     s = L; fixed-fixed: at s = L/2, read by linear interpolation
                     between rows) reaches 5% of t (shapes interpolated between the
                     bracketing frames), the RMS over the rows with 0 < s < L of
                     (w(s) - A phi(s)) / A, phi the Euler mode and A its least-squares
                     amplitude in w; the larger of the two end conditions (L = 80).
    elastica_shape_error
                     large-deflection fixed-free run (variant large_deflection: the
                     load ramped to the elastica's 90 degree load, 1.3932 P_cr with
                     the sweep's P_cr, then held, with velocity damping, until the
                     strut has settled): at the last frame, RMS over the rows with
                     s <= L_b of the distance between the SPH centre line and the
                     elastica with the same tip rotation, at the same arc length,
                     over L_b = L + c/2 (the load's centroid). The tip rotation is
                     the least-squares rotation of the top rows.
    t_eff_ratio_t8   t_eff_ratio of the sweep at double resolution (t = 8
                     particles, spacing 0.5, same strut in length units), over the
                     points where the rule found a critical load; ``t8`` also gives
                     the t = 4 fit over the same points. Where the rule rejected
                     every t = 8 strut, the static bending test (role "bending",
                     sweep ``bending``) gives it instead, and
                     ``t_eff_ratio_t8_method`` says so; ``t_eff_ratio_bending_t4``
                     is the same test at t = 4, to set beside t_eff_ratio.
A point whose rule fails (``rule_converged`` false: no fixed point, fewer than 8
samples in the window, or a Southwell R^2 below 0.95) has P_cr = nan and is left
out of every fit; the JSON lists it with the reason visible in its fields.
"""
from __future__ import annotations

import math

import numpy as np
from pydantic import BaseModel, ConfigDict

from ..reference import analytic as an
from ..runs import case_of
from . import register
from .common import pdf_pages, write_json

LOAD_WINDOW = (0.2, 0.7)  # of P_cr: the loads the Southwell fit uses (iterated)
SEED_WINDOW = (0.02, 0.5)  # of t: the lateral window of the first (seed) Southwell fit
THRESHOLD = 0.01  # of t: the secondary (threshold) rule
MODE_AMPLITUDES = (0.01, 0.05)  # of t: the shapes compared with the Euler modes
EULER_BETA = {"fixed-free": 1.8751040687, "fixed-fixed": 4.7300407449}  # first lateral mode, beta L


# ---------------------------------------------------------------- design of the loading
def euler_load(L, t, E, nu, end):
    """Euler load per unit depth of a plane-strain strut (I = t^3/12, E' = E/(1-nu^2))."""
    return float(an.euler_critical_load(an.plane_strain_modulus(E, nu), t**3 / 12.0, L, end))


def lateral_period(L, t, E, nu, rho, end):
    """Lowest lateral period of the unloaded strut (Euler-Bernoulli, E' I, rho A):
    omega = (beta L)^2 sqrt(E' I / (rho A L^4)), beta L = 1.8751 (clamped-free),
    4.7300 (clamped-clamped)."""
    Ep = float(an.plane_strain_modulus(E, nu))
    w = EULER_BETA[an._end_key(end)] ** 2 * math.sqrt(Ep * t**3 / 12.0 / (rho * t * L**4))
    return 2.0 * math.pi / w


def loading(L, end, t=4.0, E=1.0, nu=0.3, rho=1.0, periods=20.0, stop=1.0):
    """Force ramp for a quasi-static buckle: F(t) = P_E t / (periods T1), growing
    linearly through the Euler load P_E at ``periods`` lowest lateral periods T1 of
    the unloaded strut; the run ends at F = ``stop`` P_E. Returns what a spec needs
    (force at the end of the ramp, ramp_time, t_end) and P_E, T1."""
    PE = euler_load(L, t, E, nu, end)
    T1 = lateral_period(L, t, E, nu, rho, end)
    return {"P_E": PE, "T1": T1, "force": stop * PE, "ramp_time": stop * periods * T1,
            "t_end": stop * periods * T1}


def _num(v):
    return float(f"{v:.6g}")


def point_overrides(L, end, t=4.0, spacing=1.0, clamp_rows=3, periods=20.0, stop=1.0, role="sweep",
                    frames=400) -> dict:
    """Overrides of the base case (catalogue/buckling.toml) for one strut."""
    ld = loading(L, end, t=t, periods=periods, stop=stop)
    c = clamp_rows * spacing
    return {
        "spacing": spacing,
        "bodies.strut.geometry.shape.size": [float(t), float(L + 2 * c)],
        "bodies.strut.geometry.jitter": _num(0.001 * t / spacing),
        "bodies.strut.geometry.bow": {"shape": "clamped_free" if an._end_key(end) == "fixed-free" else "clamped_clamped",
                                      "amplitude": _num(0.001 * t), "start": float(c), "length": float(L)},
        "conditions.0.select.count": clamp_rows,
        "conditions.1.select.count": clamp_rows,
        "conditions.2.select.count": clamp_rows,
        "conditions.1.velocity": ["free", "free"] if an._end_key(end) == "fixed-free" else [0.0, "free"],
        "conditions.2.force": [0.0, -_num(ld["force"])],
        "conditions.2.ramp_time": _num(ld["ramp_time"]),
        "time.t_end": _num(ld["t_end"]),
        "output.frames": frames,
        "report.end": an._end_key(end),
        "report.role": role,
        "report.clamp_rows": clamp_rows,
        "report.periods": periods,
    }


SWEEP_LENGTHS = (80, 72, 64, 56, 50, 42)  # L; the Appendix's totals L + 6 = 86 ... 48


def sweep_points(lengths=SWEEP_LENGTHS, ends=("fixed-free", "fixed-fixed"), **kw) -> list[dict]:
    """Every point of a slenderness sweep, as catalogue/sweeps/*.toml hold them."""
    return [{"name": f"{'ff' if end == 'fixed-free' else 'cc'}_L{L}", "set": point_overrides(L, end, **kw)}
            for end in ends for L in lengths]


def t8_points() -> list[dict]:
    """catalogue/sweeps/slenderness_t8.toml: t = 8 (spacing 0.5, 6 clamp rows)."""
    kw = dict(spacing=0.5, clamp_rows=6, role="t8", frames=300)
    pts = {p["name"]: p for p in sweep_points(**kw)}
    return [pts[k] for k in ("cc_L42", "ff_L42")]


def rate_points() -> list[dict]:
    """catalogue/sweeps/slenderness_rate.toml: 40-period ramps of three sweep struts."""
    return (sweep_points(lengths=(42,), periods=40.0, role="rate_check")
            + sweep_points(lengths=(80,), ends=("fixed-fixed", "fixed-free"), periods=40.0, role="rate_check"))


def bending_overrides(L, t=4.0, spacing=1.0, clamp_rows=3, tip=0.01, periods=2.0, settle=6.0, zeta=1.0, frames=100):
    """A static bending test of the fixed-free strut (role "bending"): a lateral force F
    on the top rows, ramped over ``periods`` T1 and held, with velocity damping of
    ``zeta`` times critical for the first lateral mode of a strut of bending stiffness
    0.5 E'I (about the SPH one), until ``periods + settle`` T1. F gives an
    Euler-Bernoulli tip deflection of ``tip`` t at the load's centroid, L_b = L + c/2:
    F = 3 E' I tip t / L_b^3. No axial load, so nothing buckles."""
    c = clamp_rows * spacing
    Lb = L + 0.5 * c
    Ep = float(an.plane_strain_modulus(1.0, 0.3))
    F = 3.0 * Ep * t**3 / 12.0 * tip * t / Lb**3
    T1 = lateral_period(Lb, t, 1.0, 0.3, 1.0, "fixed-free") / math.sqrt(0.5)
    rate = 2.0 * zeta * 2.0 * math.pi / T1
    ov = point_overrides(L, "fixed-free", t=t, spacing=spacing, clamp_rows=clamp_rows, role="bending", frames=frames)
    ov.update({"conditions.2.force": [_num(F), 0.0], "conditions.2.ramp_time": _num(periods * T1),
               "time.t_end": _num((periods + settle) * T1), "physics.damping": {"rate": _num(rate)},
               "report.periods": periods})
    return ov


def bending_points() -> list[dict]:
    """catalogue/sweeps/bending.toml: the bending test at t = 4 and t = 8, L = 42 and 24."""
    out = []
    for sp, crow, tag in ((1.0, 3, "t4"), (0.5, 6, "t8")):
        for L in (42, 24):
            out.append({"name": f"bend_{tag}_L{L}", "set": bending_overrides(L, spacing=sp, clamp_rows=crow)})
    return out


def wendland_points() -> list[dict]:
    """catalogue/sweeps/slenderness_wendland.toml: fixed-free L = 42 at t = 4 and t = 8 with the
    Wendland C2 kernel (same h = 1.5 dx), whose nearest neighbours sit where W'' > 0."""
    out = []
    for sp, crow, tag in ((1.0, 3, "t4"), (0.5, 6, "t8")):
        ov = point_overrides(42, "fixed-free", spacing=sp, clamp_rows=crow, role="wendland",
                             frames=400 if sp == 1.0 else 300)
        ov["kernel.kind"] = "wendland_c2"
        out.append({"name": f"wendland_{tag}_ff_L42", "set": ov})
    return out


SWEEPS = {"slenderness": sweep_points, "slenderness_t8": t8_points, "slenderness_rate": rate_points,
          "bending": bending_points, "slenderness_wendland": wendland_points}


def sweep_toml(name, description, points, jobs=2) -> str:
    from ..catalogue import _toml_value

    out = [f'name = "{name}"', 'case = "buckling"', f"description = {_toml_value(description)}", f"jobs = {jobs}", ""]
    for p in points:
        out.append("[[points]]")
        out.append(f'name = "{p["name"]}"')
        out.append("set = { " + ", ".join(f'"{k}" = {_toml_value(v)}' for k, v in p["set"].items()) + " }")
        out.append("")
    return "\n".join(out)


# ---------------------------------------------------------------- one run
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
    return {"variant": ds.attrs.get("variant") or "base", "role": "bending", "end": st["end"], "L": L, "t": t,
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
        "variant": ds.attrs.get("variant") or "base", "role": st["role"], "end": st["end"], "L": L, "t": t,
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


# ---------------------------------------------------------------- sweep-level fits
def fit_sweep(points: list[dict]) -> dict:
    """Effective thickness and inverse-square fits over sweep points (module doc).

    t_eff_ratio is the thesis's (Fig 6.9): the fit over the fixed-free struts, used
    for every point's fitted error (both end conditions); also given: each end
    condition's own fit, the least-squares fit through both (dominated by the
    fixed-fixed points, whose stresses are 16 times larger), and the same fits with
    the critical load read by the seed window alone (2%-50% of t lateral), the
    large-deflection part of the curve where the strut lags its static path."""
    ok = [p for p in points if p["P_cr"] is not None and np.isfinite(p["P_cr"])]
    excluded = [{"end": p["end"], "L": p["L"], "spacing": p["spacing"], "rule_converged": p.get("rule_converged"),
                 "southwell_r2_last_iteration": p.get("southwell_r2"), "P_cr_seed": p.get("P_cr_lateral_window"),
                 "P_cr_seed_over_euler": (p.get("P_cr_lateral_window") or float("nan")) / p["P_euler"],
                 "P_cr_threshold_over_euler": (p.get("P_cr_threshold") or float("nan")) / p["P_euler"],
                 "mode_shape_rms_error_5pct": p.get("mode_shape_rms_error_5pct")}
                for p in points if p not in ok]
    if not ok:
        return {"excluded": excluded}
    E = ok[0]["E_plane_strain"]
    lam = np.array([p["slenderness"] for p in ok])
    sig = np.array([p["sigma_cr"] for p in ok])
    alpha = np.array([an.euler_alpha(p["end"]) for p in ok])
    joint = an.fit_effective_thickness(lam, sig, E, alpha)
    out = {"n_points": len(ok), "per_end": {}, "excluded": excluded,
           "t_eff_ratio_joint_least_squares": joint["t_eff_ratio"], "r2_eff": joint["r2_eff"]}
    r2s = []
    for end in ("fixed-free", "fixed-fixed"):
        sel = np.array([p["end"] == end for p in ok])
        if sel.sum() >= 2:
            f = an.fit_effective_thickness(lam[sel], sig[sel], E, an.euler_alpha(end))
            k2e = f["t_eff_ratio"] ** 2
            out["per_end"][end] = {"t_eff_ratio": f["t_eff_ratio"], "A": f["A"], "r2": f["r2"],
                                   "A_euler": an.euler_alpha(end) * math.pi**2 * E, "n": f["n"],
                                   "critical_load_error_fitted_own": max(abs(p["P_cr"] / (k2e * p["P_euler"]) - 1)
                                                                         for p, q in zip(ok, sel) if q)}
            sw = np.array([p["P_cr_lateral_window"] / p["t"] for p, q in zip(ok, sel) if q])
            if np.all(np.isfinite(sw)):
                out["per_end"][end]["t_eff_ratio_seed_window"] = an.fit_effective_thickness(
                    lam[sel], sw, E, an.euler_alpha(end))["t_eff_ratio"]
            r2s.append(f["r2"])
    out["fit_r2"] = min(r2s) if r2s else None
    ff = out["per_end"].get("fixed-free")
    k = ff["t_eff_ratio"] if ff else joint["t_eff_ratio"]
    out["t_eff_ratio"] = k
    out["t_eff_ratio_from"] = "fixed-free fit (thesis Fig 6.9)" if ff else "both end conditions"
    k2 = k**2
    kj2 = joint["t_eff_ratio"] ** 2
    out["critical_load_error_raw"] = max(abs(p["P_cr"] / p["P_euler"] - 1) for p in ok)
    out["critical_load_error_fitted"] = max(abs(p["P_cr"] / (k2 * p["P_euler"]) - 1) for p in ok)
    out["critical_load_error_fitted_joint_least_squares"] = max(abs(p["P_cr"] / (kj2 * p["P_euler"]) - 1) for p in ok)
    out["per_point"] = [{"end": p["end"], "L": p["L"], "slenderness": p["slenderness"], "P_cr": p["P_cr"],
                         "P_euler": p["P_euler"], "P_cr_over_euler": p["P_cr"] / p["P_euler"],
                         "error_raw": abs(p["P_cr"] / p["P_euler"] - 1),
                         "error_fitted": abs(p["P_cr"] / (k2 * p["P_euler"]) - 1),
                         "P_cr_seed_window_over_euler": p["P_cr_lateral_window"] / p["P_euler"],
                         "P_cr_threshold_over_euler": p["P_cr_threshold"] / p["P_euler"],
                         "southwell_r2": p["southwell_r2"], "southwell_delta0": p["southwell_delta0"],
                         "ke_over_se_in_fit_window": p["ke_over_se_in_fit_window"],
                         "mode_shape_rms_error_5pct": p["mode_shape_rms_error_5pct"]} for p in ok]
    # fixed-free with the bending length L + c/2 (the load's centroid)
    sel = np.array([p["end"] == "fixed-free" for p in ok])
    if sel.sum() >= 2:
        lamb = np.array([an.slenderness(p["L"] + 0.5 * p["_st"]["c"], p["t"]) for p, q in zip(ok, sel) if q])
        out["t_eff_ratio_bending_length"] = an.fit_effective_thickness(lamb, sig[sel], E, 0.25)["t_eff_ratio"]
    return out


# ---------------------------------------------------------------- the report
def _group_key(r):
    return (r["role"], r["end"], r["L"], r["spacing"], r["periods"], r["damping"], r["drive"])


def collect(name: str) -> dict:
    """Analyse every complete run of the case's catalogue variants and sweep points as
    they are specified now (runs.specified_runs; a run of an older engine only with a
    warning); the latest run of each (role, end, L, spacing, periods, damping, drive)
    wins."""
    from ..runs import load, matching, warn_engine
    from .inputs import specified_cases

    res = {}
    runs = {}
    for s in matching(specified_cases(name), statuses=("complete",)).values():
        ds = load(s.path)
        if ds is None:
            continue
        runs[f"{ds.attrs.get('variant') or ds.attrs.get('sweep_point') or 'base'} ({s.spec_hash[:10]})"] = ds
        r = analyse(ds)
        r["path"] = str(s.path)
        res[_group_key(r)] = r
    warn_engine(name, runs)
    if not res:
        raise FileNotFoundError(f"no complete run of {name}: run `sphbench sweep slenderness` and "
                                f"`sphbench run {name}` first")
    return res


def _public(r):
    return {k: v for k, v in r.items() if not k.startswith("_")}


def summarise(res: dict) -> dict:
    runs = list(res.values())
    sweep = sorted([r for r in runs if r["role"] == "sweep"], key=lambda r: (r["end"], -r["L"]))
    t8 = sorted([r for r in runs if r["role"] == "t8"], key=lambda r: (r["end"], -r["L"]))
    rate = [r for r in runs if r["role"] == "rate_check"]
    large = [r for r in runs if r["role"] == "large_deflection"]
    appx = [r for r in runs if r["role"] == "appendix"]
    E = sweep[0]["E_plane_strain"] if sweep else float(an.plane_strain_modulus(1.0, 0.3))
    out = {
        "euler_curve": "sigma_cr = alpha pi^2 E' / lambda^2, lambda = L / r, r = t / sqrt(12), alpha = 4 "
                       "(fixed-fixed), 1/4 (fixed-free), L the unsupported length (total - 6 at t = 4)",
        "plane_strain_modulus": E,
        "modulus_used": "plane strain E' = E / (1 - nu^2)",
        "critical_load_rule": (f"Southwell fit of the first-mode lateral amplitude on the loads "
                               f"{LOAD_WINDOW[0]}-{LOAD_WINDOW[1]} P_cr (iterated from a Southwell fit on "
                               f"{SEED_WINDOW[0]}-{SEED_WINDOW[1]} t lateral)"),
    }
    fit = fit_sweep(sweep)
    out.update({k: fit.get(k) for k in ("t_eff_ratio", "t_eff_ratio_from", "fit_r2", "critical_load_error_fitted",
                                          "critical_load_error_raw", "t_eff_ratio_bending_length",
                                          "t_eff_ratio_joint_least_squares",
                                          "critical_load_error_fitted_joint_least_squares", "r2_eff")})
    out["fits_per_end"] = fit.get("per_end")
    out["points"] = fit.get("per_point")
    out["points_without_P_cr"] = fit.get("excluded")
    ms = {}
    for r in sweep:
        if r["L"] == max(p["L"] for p in sweep if p["end"] == r["end"]):
            ms[r["end"]] = {"L": r["L"], "rms_1pct": r["mode_shape_rms_error_1pct"],
                            "rms_5pct": r["mode_shape_rms_error_5pct"]}
    vals = [v["rms_5pct"] for v in ms.values() if v["rms_5pct"] is not None]
    out["mode_shape_rms_error"] = max(vals) if vals else None
    out["mode_shapes"] = ms
    if large:
        # the run that settled nearest 90 degrees first
        large = sorted(large, key=lambda r: abs((r.get("tip_rotation_deg") or 0.0) - 90.0))
        lr = large[0]
        out["elastica_shape_error"] = lr.get("elastica_shape_error")
        out["large_deflection"] = []
        for q in large:
            ref = [r for r in sweep if r["end"] == "fixed-free" and r["L"] == q["L"]]
            Pc = ref[0]["P_cr"] if ref else float("nan")
            out["large_deflection"].append({
                "drive": q["drive"] or "1.3932 P_cr", "L": q["L"], "damping": q["damping"],
                "tip_rotation_deg": q.get("tip_rotation_deg"),
                "tip_rotation_spread_last_10pct_deg": q.get("tip_rotation_spread_deg"),
                "ke_over_se_final": q.get("ke_over_se_final"),
                "elastica_shape_error": q.get("elastica_shape_error"),
                "elastica_shape_error_with_L": q.get("elastica_shape_error_L"),
                "bending_length": q["L"] + 0.5 * q["_st"]["c"],
                "tip_position_sph_over_Lb": q.get("tip_position_sph"),
                "tip_position_elastica_over_Lb": q.get("tip_position_elastica"),
                "load_held": q.get("load_final"), "P_cr_sweep": Pc, "load_held_over_P_cr": q.get("load_final", 0) / Pc,
                "elastica_load_ratio_for_this_rotation": q.get("elastica_load_ratio_for_this_rotation"),
                "elastica_load_ratio_at_90deg": float(an.elastica_load_for_tip_angle(0.5 * math.pi))})
    else:
        out["elastica_shape_error"] = None
    if t8:
        f8 = fit_sweep(t8)
        out["t_eff_ratio_t8"] = f8.get("t_eff_ratio")
        same = [r for r in sweep if any(q["end"] == r["end"] and q["L"] == r["L"] for q in t8)]
        f4 = fit_sweep(same)
        out["t8"] = {"t_eff_ratio": f8.get("t_eff_ratio"), "t_eff_ratio_t4_same_points": f4.get("t_eff_ratio"),
                     "fit_r2": f8.get("fit_r2"), "fits_per_end": f8.get("per_end"),
                     "critical_load_error_raw": f8.get("critical_load_error_raw"),
                     "critical_load_error_fitted": f8.get("critical_load_error_fitted"),
                     "t_eff_ratio_bending_length": f8.get("t_eff_ratio_bending_length"),
                     "points": f8.get("per_point"), "points_without_P_cr": f8.get("excluded")}
    else:
        out["t_eff_ratio_t8"] = None
    bend = sorted([r for r in runs if r["role"] == "bending"], key=lambda r: (r["spacing"], -r["L"]))
    if bend:
        out["bending"] = [{k: r[k] for k in ("particles_across", "L", "bending_length", "force", "tip_deflection",
                                             "tip_deflection_euler_bernoulli", "tip_deflection_shear",
                                             "tip_deflection_drift_last_10pct", "ke_over_se_final", "t_eff_ratio")}
                          for r in bend]
        for n in (4, 8):
            ks = [r["t_eff_ratio"] for r in bend if r["particles_across"] == n and np.isfinite(r["t_eff_ratio"])]
            out[f"t_eff_ratio_bending_t{n}"] = float(np.mean(ks)) if ks else None
        # buckling-based t_eff at t = 8 failed (points_without_P_cr); the contract value
        # then comes from the bending test, and says so
        if out.get("t_eff_ratio_t8") is None and out.get("t_eff_ratio_bending_t8") is not None:
            out["t_eff_ratio_t8"] = out["t_eff_ratio_bending_t8"]
            out["t_eff_ratio_t8_method"] = "bending test (the critical-load rule rejected every t = 8 strut)"
        elif out.get("t_eff_ratio_t8") is not None:
            out["t_eff_ratio_t8_method"] = "critical-load rule on the slenderness_t8 sweep"
    wend = sorted([r for r in runs if r["role"] == "wendland"], key=lambda r: r["spacing"], reverse=True)
    if wend:
        out["kernel_check_wendland"] = [
            {"particles_across": r["particles_across"], "end": r["end"], "L": r["L"], "P_cr_over_euler": r["P_cr_over_euler"],
             "t_eff_ratio": math.sqrt(r["P_cr_over_euler"]) if np.isfinite(r["P_cr_over_euler"]) else None,
             "rule_converged": r["rule_converged"], "southwell_r2": r["southwell_r2"],
             "P_cr_seed_over_euler": r["P_cr_lateral_window"] / r["P_euler"],
             "mode_shape_rms_error_5pct": r["mode_shape_rms_error_5pct"]} for r in wend]
    rc = []
    for r in rate:
        ref = [q for q in sweep if q["end"] == r["end"] and q["L"] == r["L"]]
        if ref:
            rc.append({"end": r["end"], "L": r["L"], "periods": r["periods"], "P_cr": r["P_cr"],
                       "periods_sweep": ref[0]["periods"], "P_cr_sweep": ref[0]["P_cr"],
                       "relative_change": ref[0]["P_cr"] / r["P_cr"] - 1})
    out["rate_check"] = rc
    if appx:
        a = appx[-1]
        ref = [q for q in sweep if q["end"] == a["end"] and q["L"] == a["L"]]
        out["appendix_loading"] = {"end": a["end"], "L": a["L"], "P_cr": a["P_cr"], "P_euler": a["P_euler"],
                                   "P_cr_over_euler": a["P_cr_over_euler"],
                                   "P_cr_force_loading": ref[0]["P_cr"] if ref else None,
                                   "P_cr_threshold": a["P_cr_threshold"], "southwell_r2": a["southwell_r2"],
                                   "P_cr_threshold_over_euler": a["P_cr_threshold"] / a["P_euler"],
                                   "rule_converged": a["rule_converged"]}
    out["quasi_static"] = {"max_ke_over_se_in_fit_window": max(
        [r["ke_over_se_in_fit_window"] for r in sweep + t8 if r["ke_over_se_in_fit_window"] is not None], default=None)}
    out["targets"] = {
        "critical_load_error_fitted_below_0.2": (out["critical_load_error_fitted"] or 1e9) < 0.2,
        "fit_r2_at_least_0.95": (out["fit_r2"] or -1e9) >= 0.95,
        "mode_shape_rms_error_below_0.1": (out["mode_shape_rms_error"] or 1e9) < 0.1}
    out["runs"] = [_public(r) for r in runs]
    return out


class Settings(BaseModel):
    """The [report] table of buckling: what a run is for (role), the end condition, clamp rows, the ramp."""

    model_config = ConfigDict(extra="forbid", strict=True)
    role: str | None = None
    end: str | None = None
    clamp_rows: int | None = None
    periods: float | None = None
    drive: str | None = None

@register("buckling", settings=Settings, sweeps=("slenderness", "slenderness_t8", "slenderness_rate", "slenderness_wendland", "bending"))
def report(name: str, out_dir):
    res = collect(name)
    summ = summarise(res)
    pdf = out_dir / f"{name}.pdf"
    with pdf_pages(pdf) as pages:
        for fig in figures(res, summ):
            pages.savefig(fig)
            import matplotlib.pyplot as plt

            plt.close(fig)
    js = write_json(out_dir / f"{name}.json", summ)
    return pdf, js


# ---------------------------------------------------------------- figures
def figures(res: dict, summ: dict):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = list(res.values())
    sweep = sorted([r for r in runs if r["role"] == "sweep"], key=lambda r: (r["end"], -r["L"]))
    t8 = sorted([r for r in runs if r["role"] == "t8"], key=lambda r: (r["end"], -r["L"]))
    large = [r for r in runs if r["role"] == "large_deflection"]
    appx = [r for r in runs if r["role"] == "appendix"]
    rate = [r for r in runs if r["role"] == "rate_check"]
    E = summ["plane_strain_modulus"]
    figs = []

    # ---- summary page
    fig = plt.figure(figsize=(8.27, 11.0))
    fig.text(0.06, 0.96, "buckling (A.14): SPH struts against Euler and the elastica", fontsize=13, weight="bold")

    def f3(v, fmt="{:.3f}"):
        return "n/a" if v is None or (isinstance(v, float) and not math.isfinite(v)) else fmt.format(v)

    lines = [
        f"Euler curve: {summ['euler_curve']};",
        f"  modulus: {summ['modulus_used']} = {E:.4f} (E = 1, nu = 0.3).",
        f"Critical-load rule: {summ['critical_load_rule']}.",
        "",
        f"t_eff / t ({summ.get('t_eff_ratio_from')}, through the origin) = {f3(summ.get('t_eff_ratio'))}"
        f"   [thesis: 0.83]",
        f"  with the fixed-free bending length L + c/2: {f3(summ.get('t_eff_ratio_bending_length'))}; "
        f"least squares through both end conditions: {f3(summ.get('t_eff_ratio_joint_least_squares'))} "
        f"(max fitted error with it {f3(summ.get('critical_load_error_fitted_joint_least_squares'))})",
    ]
    for end, f in (summ.get("fits_per_end") or {}).items():
        lines.append(f"  {end}: t_eff/t = {f3(f['t_eff_ratio'])}, sigma = A/lambda^2 with A = {f['A']:.3f} "
                     f"(Euler {f['A_euler']:.3f}), R^2 = {f['r2']:.4f}; max error with its own t_eff "
                     f"{f3(f['critical_load_error_fitted_own'])}; t_eff/t from the seed window (2-50% t lateral, "
                     f"the lagging large deflections) {f3(f.get('t_eff_ratio_seed_window'))}")
    lines += [
        f"fit_r2 (lower of the two inverse-square fits) = {f3(summ.get('fit_r2'), '{:.4f}')}   [target >= 0.95]",
        f"critical-load error, raw (nominal t) = {f3(summ.get('critical_load_error_raw'))}, "
        f"fitted (t_eff) = {f3(summ.get('critical_load_error_fitted'))}   [target < 0.2 fitted] (max over points)",
        f"mode-shape RMS error at 5% t = {f3(summ.get('mode_shape_rms_error'), '{:.4f}')} of the amplitude"
        f"   [target < 0.1]",
        f"elastica shape error (RMS distance / L_b, settled large deflection) = "
        f"{f3(summ.get('elastica_shape_error'), '{:.4f}')}",
        f"t_eff / t at t = 8 particles = {f3(summ.get('t_eff_ratio_t8'))} ({summ.get('t_eff_ratio_t8_method')}); "
        f"bending test: t = 4 {f3(summ.get('t_eff_ratio_bending_t4'))}, t = 8 {f3(summ.get('t_eff_ratio_bending_t8'))}",
        "",
        "Per point (L, P_cr / P_E, error raw / fitted, Southwell R^2):",
    ]
    for p in summ.get("points") or []:
        lines.append(f"  {p['end']:11s} L = {p['L']:4.0f}  lambda = {p['slenderness']:5.1f}  "
                     f"P_cr/P_E = {p['P_cr_over_euler']:.3f}  raw {p['error_raw']:.3f}  fitted {p['error_fitted']:.3f}"
                     f"  R^2 {p['southwell_r2']:.4f}")
    for q in summ.get("large_deflection") or []:
        lines.append(f"  large deflection ({q['drive']}): load held at {q['load_held_over_P_cr']:.4f} P_cr -> tip "
                     f"{f3(q['tip_rotation_deg'], '{:.1f}')} deg (elastica at that load: "
                     f"{math.degrees(float(an.elastica_tip_angle_for_load(q['load_held_over_P_cr']))):.1f} deg); "
                     f"shape error {f3(q['elastica_shape_error'], '{:.4f}')} L_b")
    for q in (summ.get("t8") or {}).get("points_without_P_cr") or []:
        lines.append(f"  t = 8 {q['end']} L = {q['L']:.0f}: rule rejected (seed window {q['P_cr_seed_over_euler']:.3f} P_E, "
                     f"threshold {q['P_cr_threshold_over_euler']:.3f} P_E, mode-shape error at 5% t "
                     f"{f3(q['mode_shape_rms_error_5pct'])})")
    for q in summ.get("bending") or []:
        lines.append(f"  bending test t = {q['particles_across']} L = {q['L']:.0f}: tip deflection {q['tip_deflection']:.5f} "
                     f"(Euler-Bernoulli {q['tip_deflection_euler_bernoulli']:.5f}, shear {q['tip_deflection_shear']:.1e}) "
                     f"-> t_eff/t = {f3(q['t_eff_ratio'])}")
    for q in summ.get("kernel_check_wendland") or []:
        lines.append(f"  Wendland C2 kernel, t = {q['particles_across']} {q['end']} L = {q['L']:.0f}: P_cr/P_E = "
                     f"{f3(q['P_cr_over_euler'])} -> t_eff/t = {f3(q['t_eff_ratio'])} (rule converged: {q['rule_converged']}, "
                     f"Southwell R^2 {f3(q['southwell_r2'], '{:.3f}')}, seed window {f3(q['P_cr_seed_over_euler'])} P_E, "
                     f"mode-shape error at 5% t {f3(q['mode_shape_rms_error_5pct'])})")
    if summ.get("rate_check"):
        lines += ["", "Rate check (P_cr at the sweep's 20-period ramp over P_cr at a 40-period ramp, - 1):"]
        for rc in summ["rate_check"]:
            lines.append(f"  {rc['end']:11s} L = {rc['L']:4.0f}: {rc['relative_change']:+.4f}")
    if summ.get("appendix_loading"):
        a = summ["appendix_loading"]
        lines += ["", f"Appendix loading (top rows moved at 0.001), {a['end']} L = {a['L']:.0f}: rule P_cr/P_E = "
                      f"{f3(a['P_cr_over_euler'])}; lateral passes 1% of t at {f3(a['P_cr_threshold_over_euler'])} P_E "
                      f"(reaction of the top rows); the force-loaded sweep's P_cr: "
                      f"{f3(a['P_cr_force_loading'] / a['P_euler'] if a['P_cr_force_loading'] else None)} P_E"]
    import textwrap

    wrapped = []
    for ln in lines:
        ind = len(ln) - len(ln.lstrip())
        wrapped += textwrap.wrap(ln, 112, subsequent_indent=" " * (ind + 4)) or [""]
    fig.text(0.04, 0.93, "\n".join(wrapped), fontsize=6.6, va="top", family="monospace")
    figs.append(fig)

    # ---- mode shapes (Figs 6.5, 6.6)
    fig, axes = plt.subplots(1, 2, figsize=(10, 5.5))
    for ax, end in zip(axes, ("fixed-fixed", "fixed-free")):
        cand = [r for r in sweep if r["end"] == end]
        if not cand:
            continue
        r = max(cand, key=lambda q: q["L"])
        L = r["L"]
        for frac, mk in zip(MODE_AMPLITUDES, ("o", "s")):
            ms = r.get(f"_mode_{round(100 * frac)}")
            if not ms:
                continue
            ax.plot(ms["w"] / L, ms["s"] / L, mk, mfc="none", ms=4,
                    label=f"SPH, amplitude {100 * frac:.0f}% t (RMS err {ms['rms_error']:.3f})")
            ss = np.linspace(0, L, 200)
            ax.plot(ms["amplitude"] * an.mode_shape(ss, L, end) / L, ss / L, "k-", lw=1)
        ax.plot([], [], "k-", label="Euler mode, same amplitude")
        ax.set_title(f"{end}, L = {L:.0f}, t = {r['t']:.0f}")
        ax.set_xlabel("lateral displacement / L")
        ax.set_ylabel("s / L (from the clamp face)")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.suptitle("Deformed shapes at 1% and 5% of t against the Euler modes (thesis Figs 6.5, 6.6)")
    figs.append(fig)

    # ---- lateral vs load (Fig 6.8) and Southwell plots
    fig, axes = plt.subplots(2, 2, figsize=(11, 9))
    for col, end in enumerate(("fixed-free", "fixed-fixed")):
        ax = axes[0, col]
        axs = axes[1, col]
        pts = [r for r in sweep if r["end"] == end]
        cmap = plt.get_cmap("viridis")
        for k, r in enumerate(pts):
            colr = cmap(k / max(1, len(pts) - 1))
            P, lat = r["_load"], r["_lateral"]
            ax.plot(P, np.abs(lat) / r["t"], "-", color=colr, lw=1.2, label=f"L = {r['L']:.0f}")
            if np.isfinite(r["P_cr"]):
                ax.axvline(r["P_cr"], color=colr, ls=":", lw=1)
            ax.plot([r["P_euler"]], [0.0], "v", color=colr, ms=6)
            sel = r["_southwell_sel"]
            a1 = np.abs(r["_modal"])
            if sel.any():
                axs.plot(a1[sel] / r["t"], a1[sel] / P[sel] / r["t"] * r["P_euler"], ".", color=colr, ms=3)
                xx = np.linspace(0, a1[sel].max(), 10)
                axs.plot(xx / r["t"], (xx + r["southwell_delta0"]) / r["P_cr"] / r["t"] * r["P_euler"], "-",
                         color=colr, lw=0.8, label=f"L = {r['L']:.0f}: P_cr = {r['P_cr_over_euler']:.3f} P_E")
        ax.set_ylim(0, 1.0)
        ax.set_xlabel("axial load P")
        ax.set_ylabel("|lateral| / t  (" + ("tip" if end == "fixed-free" else "mid-span") + ")")
        ax.set_title(f"{end}: dotted = P_cr (rule), triangles = Euler P_E")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        axs.set_xlabel("first-mode amplitude a / t")
        axs.set_ylabel("(a / P) P_E / t")
        axs.set_title(f"{end}: Southwell plots on the fitted loads (slope P_E / P_cr)")
        axs.legend(fontsize=6)
        axs.grid(alpha=0.3)
    fig.suptitle("Lateral displacement against axial load (thesis Fig 6.8); the rule's Southwell fits")
    fig.tight_layout()
    figs.append(fig)

    # ---- critical stress against slenderness (Fig 6.9)
    fig, axes = plt.subplots(1, 2, figsize=(11, 5))
    k_all = summ.get("t_eff_ratio") or float("nan")
    for end, mk in (("fixed-free", "o"), ("fixed-fixed", "s")):
        pts = [r for r in sweep if r["end"] == end and np.isfinite(r["P_cr"])]
        if not pts:
            continue
        lam = np.array([r["slenderness"] for r in pts])
        sig = np.array([r["sigma_cr"] for r in pts])
        alpha = an.euler_alpha(end)
        ll = np.linspace(lam.min() * 0.9, lam.max() * 1.1, 100)
        f = (summ.get("fits_per_end") or {}).get(end, {})
        ax = axes[0]
        ax.plot(lam, sig, mk, label=f"SPH {end}")
        ax.plot(ll, alpha * np.pi**2 * E / ll**2, "k--", lw=1)
        ax.plot(ll, k_all**2 * alpha * np.pi**2 * E / ll**2, "r-", lw=1)
        ax2 = axes[1]
        ax2.plot(1 / lam**2, sig, mk, label=f"SPH {end}: A = {f.get('A', float('nan')):.3f}, "
                                           f"R^2 = {f.get('r2', float('nan')):.4f} (Euler A = {alpha * np.pi**2 * E:.3f})")
        if f:
            xx = np.linspace(0, 1 / lam.min()**2 * 1.05, 10)
            ax2.plot(xx, f["A"] * xx, "-", lw=1)
    axes[0].plot([], [], "k--", label="Euler, nominal t, plane strain E'")
    axes[0].plot([], [], "r-", label=f"Euler with t_eff = {k_all:.3f} t")
    axes[0].set_xscale("log")
    axes[0].set_yscale("log")
    axes[0].set_xlabel("slenderness lambda = L sqrt(12) / t")
    axes[0].set_ylabel("critical stress P_cr / t")
    axes[0].legend(fontsize=7)
    axes[0].grid(alpha=0.3, which="both")
    axes[1].set_xlabel("1 / lambda^2")
    axes[1].set_ylabel("critical stress")
    axes[1].set_title("inverse-square fits through the origin")
    axes[1].legend(fontsize=7)
    axes[1].grid(alpha=0.3)
    fig.suptitle("Critical stress against slenderness (thesis Fig 6.9)")
    figs.append(fig)

    # ---- large deflection
    large = sorted(large, key=lambda r: abs((r.get("tip_rotation_deg") or 0.0) - 90.0))
    if large and large[0].get("_elastica"):
        r = large[0]
        el = r["_elastica"]
        fig, axes = plt.subplots(1, 2, figsize=(11, 6))
        ax = axes[0]
        ax.plot(el["sph"][:, 0] - el["base"][0], el["sph"][:, 1] - el["base"][1], "o", mfc="none", ms=3,
                label="SPH centre line (row means), settled")
        ax.plot(el["el"][:, 0] - el["base"][0], el["el"][:, 1] - el["base"][1], "k-",
                label=f"elastica, tip rotation {r['tip_rotation_deg']:.1f} deg (sphbench, solve_bvp)")
        ax.set_aspect("equal")
        ax.set_xlabel("lateral, from the clamp face centre")
        ax.set_ylabel("axial")
        ax.set_title(f"fixed-free L = {r['L']:.0f}: shape error {r['elastica_shape_error']:.4f} L_b")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        ax = axes[1]
        for q, ls in zip(large, summ.get("large_deflection") or []):
            ax.plot(q["_time"], np.degrees(np.abs(q["_rotation"])), "-",
                    label=f"held at {ls['load_held_over_P_cr']:.4f} P_cr: {ls['tip_rotation_deg']:.1f} deg "
                          f"(elastica: {np.degrees(an.elastica_tip_angle_for_load(ls['load_held_over_P_cr'])):.1f})")
        ax.axhline(90.0, color="k", ls=":", lw=1)
        ax.set_xlabel("time")
        ax.set_ylabel("tip rotation (deg)")
        ax.set_title("tip rotation; P_cr from the sweep, elastica 90 deg at 1.3932 P_cr", fontsize=9)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        fig.suptitle("Large deflection (thesis Fig 6.7) against the elastica")
        figs.append(fig)

    # ---- t = 8: effective thickness against the particles across the strut
    bend = [r for r in runs if r["role"] == "bending"]
    wend = [r for r in runs if r["role"] == "wendland"]
    if t8 or bend:
        fig, ax = plt.subplots(figsize=(8.5, 5.5))
        for end, mk, colr in (("fixed-free", "o", "C0"), ("fixed-fixed", "s", "C1")):
            f = (summ.get("fits_per_end") or {}).get(end)
            if f:
                ax.plot([4], [f["t_eff_ratio"]], mk, color=colr, ms=8, label=f"buckling sweep, {end} fit (t = 4)")
        for r in bend:
            ax.plot([r["particles_across"] + (0.08 if r["L"] < 30 else -0.08)], [r["t_eff_ratio"]], "D", color="C2",
                    label=f"bending test, L = {r['L']:.0f}")
        for r in wend:
            if np.isfinite(r["P_cr_over_euler"]):
                ax.plot([r["particles_across"] + 0.15], [math.sqrt(r["P_cr_over_euler"])], "^", color="C4",
                        label=f"buckling, Wendland C2, ff L = {r['L']:.0f}")
        for r in t8 + [w for w in wend if not np.isfinite(w["P_cr_over_euler"])]:
            for val, mk2, what in ((r["P_cr_lateral_window"], "x", "seed window"), (r["P_cr_threshold"], "+", "threshold")):
                if np.isfinite(val):
                    ax.plot([r["particles_across"] + 0.25], [math.sqrt(val / r["P_euler"])], mk2, color="0.4",
                            label=f"t = 8 {r['end']} L = {r['L']:.0f}{' (Wendland)' if r['role'] == 'wendland' else ''}: "
                                  f"rule rejected; {what} (not quasi-static)")
        ax.axhline(1.0, color="k", lw=0.8)
        ax.axhline(0.83, color="k", ls=":", lw=0.8, label="thesis (t = 4): 0.83")
        ax.set_xlim(3, 9.5)
        ax.set_xticks([4, 8])
        ax.set_xlabel("particles across the strut (t / spacing)")
        ax.set_ylabel("t_eff / t")
        ax.set_title(f"Double resolution: t_eff / t = {summ.get('t_eff_ratio') or float('nan'):.3f} (t = 4, buckling) -> "
                     f"{summ.get('t_eff_ratio_t8') or float('nan'):.3f} (t = 8, {'bending' if summ.get('t_eff_ratio_t8_method', '').startswith('bending') else 'buckling'})",
                     fontsize=9)
        h, l = ax.get_legend_handles_labels()
        seen = {}
        for hh, ll in zip(h, l):
            seen.setdefault(ll, hh)
        ax.legend(seen.values(), seen.keys(), fontsize=6, loc="lower right")
        ax.grid(alpha=0.3)
        figs.append(fig)

    # ---- appendix loading and rate check
    if appx:
        a = appx[-1]
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.8))
        ax = axes[0]
        ax.plot(a["_time"] * 0.001, a["_load"], "-", lw=1, label="reaction of the top rows (frame means)")
        ref = [r for r in sweep if r["end"] == a["end"] and r["L"] == a["L"]]
        if ref:
            ax.axhline(ref[0]["P_cr"], color="k", ls=":", label="P_cr, force loading (sweep)")
        ax.axhline(a["P_euler"], color="k", ls="--", lw=0.8, label="Euler P_E")
        ax.set_xlabel("top displacement")
        ax.set_ylabel("axial load")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        ax = axes[1]
        ax.plot(a["_load"], np.abs(a["_lateral"]) / a["t"], "-", lw=1)
        ax.set_xlabel("axial load (reaction)")
        ax.set_ylabel("|mid-span lateral| / t")
        ax.grid(alpha=0.3)
        rule = (f"rule: {a['P_cr_over_euler']:.3f} P_E" if np.isfinite(a["P_cr_over_euler"])
                else "the rule finds no static critical load")
        fig.suptitle(f"Appendix loading: {a['end']} L = {a['L']:.0f}, top rows moved down at 0.001 ({rule}; "
                     f"lateral 1% of t at {a['P_cr_threshold'] / a['P_euler']:.2f} P_E)", fontsize=10)
        figs.append(fig)
    return figs
