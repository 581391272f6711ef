"""Report of the oscillating plate (Gray et al. 2001): each scheme's bending period against thin-plate theory at 4, 6, 10 and 20 particles through the thickness, the tip trace and the energy over time.

Reads the points of the sweep ``oscillating_plate`` (catalogue/sweeps/oscillating_plate.toml,
written by :func:`sweep_text`): for every scheme of :data:`SCHEMES` a run of about two
periods at each resolution (``report.role = "period"``) and one of ten periods at 6
particles through the thickness (``report.role = "energy"``), all with the case's terms
(the thesis scheme with its XSPH and artificial stress). JSON (``reports/oscillating_plate.json``):
``period_ratio`` {scheme: {"4": T/T_theory, "6": .., "10": .., "20": ..}}, ``energy_drift``
{scheme: (E_end - E_0) / E_0 of the energy run; also total_quadratic_unswitched and
total_quadratic_inviscid, the recommended scheme without the viscosity's Balsara switch and
without artificial viscosity, and thesis_relative, the thesis scheme with the relative
artificial stress, whose periods are in period_ratio too}, ``energy_range`` {scheme:
[min, max] of E / E_0 over it}, ``period_energy_drift`` {scheme: {"4": (E_end - E_0) / E_0 of the period run,
..}}, ``recommended_scheme`` (docs/BENDING.md).
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np
from pydantic import BaseModel, ConfigDict

from . import register
from .common import finish_page, pdf_pages, write_json
from .inputs import sweep_runs

RESOLUTIONS = (4, 6, 10, 20)
ENERGY_RESOLUTION = 6
PERIODS = 2.1  # run length of a period point, in theoretical periods
ENERGY_PERIODS = 10.0
RECOMMENDED = "total_quadratic"
# the viscosity of the compared schemes: alpha 1 on every approaching pair (the base case
# adds the Balsara switch, docs/PHYSICS.md 2.4)
PLAIN_VISCOSITY = {"physics.viscosity": {"alpha": 1.0, "switch": "none"}}
# the schemes compared: overrides of the catalogue case (whose base is the recommended one);
# pairs "all": Gray et al.'s form of the artificial stress, as the thesis ran it (docs/PHYSICS.md 2.6)
GRAY = {"physics.artificial_stress": {"n": 6.0, "eps": 0.3, "pairs": "all"}}
SCHEMES = {
    "thesis": {"physics.formulation": "updated", "physics.quadratic": False, "physics.xsph": {"eps": 0.5},
               **GRAY, **PLAIN_VISCOSITY},
    "corrected": {"physics.formulation": "updated", "physics.quadratic": False, "physics.xsph": {"eps": 0.5},
                  **GRAY, "physics.gradient_correction": "momentum", **PLAIN_VISCOSITY},
    "total": {"physics.quadratic": False, **PLAIN_VISCOSITY},
    "total_hourglass": {"physics.quadratic": False, "physics.hourglass": {"alpha": 10.0}, **PLAIN_VISCOSITY},
    "total_quadratic": {},
}
# energy only: the recommended scheme without the Balsara switch and without the artificial
# viscosity (which, unswitched, dissipates in bending; docs/BENDING.md)
ENERGY_ONLY = {"total_quadratic_unswitched": PLAIN_VISCOSITY, "total_quadratic_inviscid": {"physics.viscosity": False}}
# the thesis scheme with the artificial stress's relative pair factor (docs/PHYSICS.md 2.6):
# period at RELATIVE_RESOLUTIONS and the energy run
RELATIVE = {"thesis_relative": {**SCHEMES["thesis"], "physics.artificial_stress": {"n": 6.0, "eps": 0.3,
                                                                                    "pairs": "relative"}}}
RELATIVE_RESOLUTIONS = (6, 10)


class Settings(BaseModel):
    model_config = ConfigDict(extra="forbid")
    thickness: float = 1.0
    length: float = 10.0
    scheme: str = RECOMMENDED
    role: str = "period"
    particles: Optional[int] = None  # through the thickness


def theory_period(E, nu, rho, t, L) -> float:
    from ..mode_shapes import plate_omega

    return 2.0 * math.pi / plate_omega(E, nu, rho, t, L)


def point_set(scheme: str, n: int, role: str, E=1.0, nu=0.3975, rho=1.0, t=1.0, L=10.0) -> dict:
    """The overrides of one sweep point."""
    T = theory_period(E, nu, rho, t, L)
    periods = ENERGY_PERIODS if role == "energy" else PERIODS
    out = {"spacing": t / n, "time.t_end": round(periods * T, 1),
           "output.frames": 20 if role == "energy" else int(round(38 * periods))}
    out.update({**SCHEMES, **ENERGY_ONLY, **RELATIVE}[scheme])
    out.update({"report.scheme": scheme, "report.role": role, "report.particles": n})
    return out


def sweep_points() -> list[dict]:
    # the costly 20-particle points last
    pts = [{"name": f"{s}_n{n}", "set": point_set(s, n, "period")} for n in RESOLUTIONS[:-1] for s in SCHEMES]
    pts += [{"name": f"energy_{s}", "set": point_set(s, ENERGY_RESOLUTION, "energy")} for s in {**SCHEMES, **ENERGY_ONLY}]
    pts += [{"name": f"{s}_n{n}", "set": point_set(s, n, "period")} for s in RELATIVE for n in RELATIVE_RESOLUTIONS]
    pts += [{"name": f"energy_{s}", "set": point_set(s, ENERGY_RESOLUTION, "energy")} for s in RELATIVE]
    pts += [{"name": f"{s}_n{RESOLUTIONS[-1]}", "set": point_set(s, RESOLUTIONS[-1], "period")} for s in SCHEMES]
    return pts


def sweep_text() -> str:
    from ..catalogue import _toml_value

    head = ["# The oscillating plate's schemes and resolutions (sphbench report oscillating_plate).",
            "# Generated by sphbench.report.oscillating_plate.sweep_text(); tests/test_oscillating_plate.py",
            "# checks that this file still matches it. Run: sphbench sweep oscillating_plate --jobs 1",
            "# pairs \"all\": Gray et al.'s form of the artificial stress, as the thesis ran it (docs/PHYSICS.md 2.6)",
            'name = "oscillating_plate"', 'case = "oscillating_plate"',
            'description = "Oscillating plate: period against thin-plate theory per scheme at 4, 6, 10, 20 '
            'particles through the thickness; energy over 10 periods"', "jobs = 1", ""]
    for p in sweep_points():
        head += ["[[points]]", f'name = "{p["name"]}"',
                 "set = { " + ", ".join(f'"{k}" = {_toml_value(v)}' for k, v in p["set"].items()) + " }", ""]
    return "\n".join(head)


def crossings(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Times where y changes sign (after t = 0), each from the cubic through the four
    samples around it."""
    out = []
    for i in range(1, len(y) - 1):
        if (y[i] <= 0.0 < y[i + 1]) or (y[i] >= 0.0 > y[i + 1]):
            lo, hi = max(i - 1, 0), min(i + 3, len(t))
            c = np.polyfit(t[lo:hi] - t[i], y[lo:hi], min(3, hi - lo - 1))
            r = np.roots(c)
            r = r[np.isreal(r)].real
            r = r[(r >= -1e-12) & (r <= t[i + 1] - t[i] + 1e-12)]
            out.append(t[i] + (r[0] if len(r) else 0.0))
    return np.array(out)


def analyse(ds) -> dict:
    """Tip trace, measured period against theory and energy of one run."""
    from ..runs import case_of

    case = case_of(ds)
    st = Settings(**case.report)
    body = case.bodies[0]
    mat = body.material
    T0 = theory_period(mat.E, mat.nu, mat.rho, st.thickness, st.length)
    x0 = ds.position.values[0]
    tip = np.flatnonzero(x0[:, 0] > x0[:, 0].max() - 1e-9)
    y = ds.position.values[:, tip, 1].mean(axis=1) - x0[tip, 1].mean()
    t = ds.time.values
    # an energy run keeps 2 frames a period: too few to read a period from
    tc = crossings(t, y) if st.role == "period" else np.zeros(0)
    period = 2.0 * float(np.mean(np.diff(tc))) if len(tc) > 1 else float("nan")
    E = ds.kinetic_energy.values + ds.strain_energy.values
    ts = ds.time_of_step.values
    return {"scheme": st.scheme, "role": st.role, "particles": st.particles, "status": ds.attrs.get("status"),
            "period": period, "theory": T0, "ratio": period / T0, "half_periods": int(len(tc)),
            "t": t, "tip": y, "t_energy": ts, "energy": E / E[0] if len(E) and E[0] > 0 else E,
            "energy_drift": float(E[-1] / E[0] - 1.0) if len(E) else float("nan"),
            "energy_range": [float(E.min() / E[0]), float(E.max() / E[0])] if len(E) else None}


@register("oscillating_plate", settings=Settings, sweeps=["oscillating_plate"])
def report(name: str, out_dir):
    import matplotlib.pyplot as plt

    runs = sweep_runs("oscillating_plate")
    if not runs:
        raise FileNotFoundError("no run of the sweep oscillating_plate: run `sphbench sweep oscillating_plate --jobs 1`")
    res = [analyse(ds) for _, ds in runs]
    ratio = {s: {} for s in {**SCHEMES, **RELATIVE}}
    pdrift = {s: {} for s in ratio}
    drift, erange = {}, {}
    for r in res:
        if r["role"] == "period" and r["status"] == "complete":
            ratio[r["scheme"]][str(r["particles"])] = r["ratio"]
            pdrift[r["scheme"]][str(r["particles"])] = r["energy_drift"]
        elif r["role"] == "energy":
            drift[r["scheme"]] = r["energy_drift"]
            erange[r["scheme"]] = r["energy_range"]
    pdf = out_dir / f"{name}.pdf"
    with pdf_pages(pdf) as pages:
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for s, row in ratio.items():
            ns = sorted(int(k) for k in row)
            ax.plot(ns, [row[str(n)] for n in ns], "o-", label=s)
        ax.axhline(1.0, color="k", lw=0.8)
        ax.set_xscale("log")
        ax.set_xticks(RESOLUTIONS, [str(n) for n in RESOLUTIONS])
        ax.set_ylabel("period / thin-plate theory")
        finish_page(pages, fig, ax, "particles through the thickness",
                    "Oscillating plate (L/t = 10, plane strain): period against Euler-Bernoulli theory")
        fig, axes = plt.subplots(len(SCHEMES), 1, figsize=(7, 9), sharex=True)
        for ax, s in zip(axes, SCHEMES):
            for r in res:
                if r["scheme"] == s and r["role"] == "period":
                    ax.plot(r["t"] / r["theory"], r["tip"], lw=0.8, label=f"{r['particles']} across")
            ax.set_ylabel(f"{s}\ntip y", fontsize=7)
        finish_page(pages, fig, axes, "t / T_theory", "Tip displacement")
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for r in res:
            if r["role"] == "energy":
                ax.plot(r["t_energy"] / r["theory"], r["energy"], lw=0.8, label=r["scheme"])
        ax.set_ylabel("E / E(0)")
        ax.set_yscale("log")
        finish_page(pages, fig, ax, "t / T_theory",
                    f"Energy (kinetic + strain) of the undriven plate, {ENERGY_RESOLUTION} particles through the thickness")
    out = {"case": name, "theory_period": res[0]["theory"] if res else None,
           "period_ratio": ratio, "energy_drift": drift, "energy_range": erange,
           "period_energy_drift": pdrift,
           "recommended_scheme": RECOMMENDED,
           "runs": [{k: r[k] for k in ("scheme", "role", "particles", "status", "period", "ratio", "half_periods",
                                        "energy_drift")} for r in res]}
    return pdf, write_json(out_dir / f"{name}.json", out)
