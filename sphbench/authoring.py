"""Sweep authoring: the generated catalogue/sweeps/*.toml of the buckling struts.

The loading design, the points of each sweep and the TOML they are written as.

``python -c "from sphbench import authoring as A; print(A.sweep_toml('slenderness', '...', A.sweep_points()))"``
prints a sweep file; tests/test_buckling.py checks that every file of :data:`SWEEPS` holds
the points its generator makes.
"""
from __future__ import annotations

import math

from .reference import analytic as an

EULER_BETA = {"fixed-free": 1.8751040687, "fixed-fixed": 4.7300407449}  # first lateral mode, beta L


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


def quadratic_points() -> list[dict]:
    """catalogue/sweeps/slenderness_quadratic.toml: the slenderness sweep and the t = 4
    bending tests with the scheme docs/BENDING.md recommends (buckling variant
    ``quadratic``)."""
    pts = sweep_points() + [p for p in bending_points() if p["name"].startswith("bend_t4")]
    return [{"name": p["name"], "variant": "quadratic", "set": p["set"]} for p in pts]


SWEEPS = {"slenderness": sweep_points, "slenderness_t8": t8_points, "slenderness_rate": rate_points,
          "bending": bending_points, "slenderness_wendland": wendland_points,
          "slenderness_quadratic": quadratic_points}


def sweep_toml(name, description, points, jobs=2) -> str:
    from .catalogue import _toml_value

    out = [f'name = "{name}"', 'case = "buckling"', f"description = {_toml_value(description)}", f"jobs = {jobs}", ""]
    for p in points:
        out.append("[[points]]")
        out.append(f'name = "{p["name"]}"')
        if "variant" in p:
            out.append(f'variant = "{p["variant"]}"')
        out.append("set = { " + ", ".join(f'"{k}" = {_toml_value(v)}' for k, v in p["set"].items()) + " }")
        out.append("")
    return "\n".join(out)
