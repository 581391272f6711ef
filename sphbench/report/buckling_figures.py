"""Buckling struts, the PDF pages: one function per page, in the order of :data:`PAGES`.

Each returns its figure, or None where its runs are absent."""
from __future__ import annotations

import math

import numpy as np

from ..reference import analytic as an
from .buckling_analysis import MODE_AMPLITUDES


def by_role(res: dict) -> dict:
    """The analysed runs (collect's values) grouped as the pages read them."""
    runs = list(res.values())
    return {
        "runs": runs,
        "sweep": sorted([r for r in runs if r["role"] == "sweep"], key=lambda r: (r["end"], -r["L"])),
        "t8": sorted([r for r in runs if r["role"] == "t8"], key=lambda r: (r["end"], -r["L"])),
        "large": [r for r in runs if r["role"] == "large_deflection"],
        "appx": [r for r in runs if r["role"] == "appendix"],
        "rate": [r for r in runs if r["role"] == "rate_check"],
    }


def summary_page(g: dict, summ: dict):
    """The summary: every key figure of the JSON, each point, the checks beside them."""
    import matplotlib.pyplot as plt

    E = summ["plane_strain_modulus"]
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
    return fig


def mode_shapes_page(g: dict, summ: dict):
    """Deformed shapes at 1% and 5% of t against the Euler modes (thesis Figs 6.5, 6.6)."""
    import matplotlib.pyplot as plt

    sweep = g["sweep"]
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
    return fig


def lateral_load_page(g: dict, summ: dict):
    """Lateral displacement against axial load (thesis Fig 6.8) and the rule's Southwell fits."""
    import matplotlib.pyplot as plt

    sweep = g["sweep"]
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
    return fig


def critical_stress_page(g: dict, summ: dict):
    """Critical stress against slenderness (thesis Fig 6.9) and the inverse-square fits."""
    import matplotlib.pyplot as plt

    sweep = g["sweep"]
    E = summ["plane_strain_modulus"]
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
    return fig


def large_deflection_page(g: dict, summ: dict):
    """The settled large deflection against the elastica (thesis Fig 6.7); None without that run."""
    import matplotlib.pyplot as plt

    large = g["large"]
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
        return fig


def double_resolution_page(g: dict, summ: dict):
    """t_eff / t against the particles across the strut (t = 4 and 8: buckling, bending test, Wendland); None without those runs."""
    import matplotlib.pyplot as plt

    runs = g["runs"]
    t8 = g["t8"]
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
        return fig


def appendix_loading_page(g: dict, summ: dict):
    """The Appendix's loading (top rows moved at 0.001); None without that run."""
    import matplotlib.pyplot as plt

    sweep = g["sweep"]
    appx = g["appx"]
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
        return fig


PAGES = (summary_page, mode_shapes_page, lateral_load_page, critical_stress_page, large_deflection_page,
         double_resolution_page, appendix_loading_page)


def figures(res: dict, summ: dict) -> list:
    """The figures of every page that has its runs, in order."""
    import matplotlib

    matplotlib.use("Agg")
    g = by_role(res)
    return [f for f in (page(g, summ) for page in PAGES) if f is not None]
