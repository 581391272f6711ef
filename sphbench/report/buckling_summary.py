"""Buckling struts, all runs: the sweep-level fits and the summary the JSON holds.

The effective thickness and inverse-square fits per end condition and jointly."""
from __future__ import annotations

import math

import numpy as np

from ..reference import analytic as an
from .buckling_analysis import LOAD_WINDOW, SEED_WINDOW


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


def _public(r):
    return {k: v for k, v in r.items() if not k.startswith("_")}


RECOMMENDED = "quadratic_cell"  # the scheme docs/BENDING.md recommends for slender bodies (scheme_of)


def recommended(runs: list[dict]) -> dict | None:
    """The recommended scheme's sweep and bending-test runs, with the thesis scheme's
    fit applied to them (fit_sweep): t_eff_ratio from the fixed-free points,
    critical_load_error_raw over every point that has a critical load."""
    mine = [r for r in runs if r["scheme"] == RECOMMENDED]
    if not mine:
        return None
    sweep = sorted([r for r in mine if r["role"] == "sweep"], key=lambda r: (r["end"], -r["L"]))
    bend = sorted([r for r in mine if r["role"] == "bending"], key=lambda r: (r["spacing"], -r["L"]))
    fit = fit_sweep(sweep) if sweep else {}
    ok = [p for p in sweep if np.isfinite(p["P_cr"])]
    out = {"scheme": RECOMMENDED, "sweep": "slenderness_quadratic (buckling variant quadratic)",
           "n_sweep_runs": len(sweep), "points_run": [f"{'ff' if r['end'] == 'fixed-free' else 'cc'}_L{r['L']:g}"
                                                       for r in sweep]}
    out.update({k: fit.get(k) for k in ("t_eff_ratio", "t_eff_ratio_from", "fit_r2", "critical_load_error_raw",
                                          "critical_load_error_fitted", "t_eff_ratio_bending_length",
                                          "t_eff_ratio_joint_least_squares")})
    out["fits_per_end"] = fit.get("per_end")
    out["points"] = fit.get("per_point")
    out["points_without_P_cr"] = fit.get("excluded")
    # a single point's own effective thickness, sqrt(P_cr / P_E): with one fixed-free point no fit is made
    out["t_eff_ratio_per_point"] = {f"{'ff' if p['end'] == 'fixed-free' else 'cc'}_L{p['L']:g}":
                                    math.sqrt(p["P_cr"] / p["P_euler"]) for p in ok}
    out["bending"] = [{k: r[k] for k in ("particles_across", "L", "bending_length", "force", "tip_deflection",
                                         "tip_deflection_euler_bernoulli", "tip_deflection_shear",
                                         "tip_deflection_drift_last_10pct", "ke_over_se_final", "t_eff_ratio")}
                      for r in bend]
    ks = [r["t_eff_ratio"] for r in bend if r["particles_across"] == 4 and np.isfinite(r["t_eff_ratio"])]
    out["t_eff_ratio_bending_t4"] = float(np.mean(ks)) if ks else None
    out["targets"] = {"t_eff_ratio_at_least_0.95": (out["t_eff_ratio"] or 0.0) >= 0.95 if sweep else None,
                      "critical_load_error_raw_at_most_0.15":
                          (out["critical_load_error_raw"] if out["critical_load_error_raw"] is not None else 1e9)
                          <= 0.15 if sweep else None}
    return out


def summarise(res: dict) -> dict:
    every = list(res.values())
    # every key but recommended_scheme is the thesis scheme's (the catalogue's base case)
    runs = [r for r in every if r["scheme"] == "thesis"]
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
    out["recommended_scheme"] = recommended(every)
    out["runs"] = [_public(r) for r in every]
    return out
