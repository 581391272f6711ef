"""One slender column in 3D (catalogue/tbc_column.toml): its bending stiffness and critical load from a run, against beam theory.

The column is a box b x t x H along z, its base rows a clamp condition, its top rows
loaded by the force condition ``load`` (report/buckling.py's strut, in 3D): L is the
length between the clamped and the loaded rows, L_b = L + c/2 the load's centroid from
the clamp face (c: the loaded rows' depth). E I with I = b t^3 / 12 of the box's section
(the bending about y, displacement along x), E itself (laterally free, not plane strain).

    bending   the settled tip deflection delta (the loaded rows' mean x displacement
              over the last 10% of the frames) against Timoshenko's cantilever,
              E I_eff / E I = F L_b^3 / (3 E I (delta - F L_b / (kappa G A))), kappa 5/6;
    buckling  the critical load of the Southwell rule of the buckling report
              (buckling_analysis.critical_load) on the tip's x displacement under the
              axial load |F_z(t)|, against P_E = pi^2 E I / (4 L_b^2).
"""
from __future__ import annotations

import math

import numpy as np

from ..geometry import select
from .buckling_analysis import critical_load, scheme_of


def bending_overrides(H=80.0, b=2.0, t=2.0, clamp=3.0, E=1.0, nu=0.3, rho=1.0, tip=0.01) -> dict:
    """Overrides of catalogue/tbc_column.toml for the bending test of a column of length H
    (its base case at H = 80): the tip force F = 3 E I tip t / L_b^3, ramped over one lowest
    lateral period T of a column of stiffness 0.5 E I and held to 3 T, with velocity
    damping critical for that column (4 pi / T)."""
    I = b * t**3 / 12.0
    Lb = H - 2 * clamp + 0.5 * clamp
    F = 3.0 * E * I * tip * t / Lb**3
    T = 2.0 * math.pi / (1.8751040687**2 * math.sqrt(0.5 * E * I / (rho * b * t * Lb**4)))
    num = lambda v: float(f"{v:.6g}")  # noqa: E731
    return {"bodies.column.geometry.shape.size": [b, t, H],
            "conditions.1.select.lo": [-1.0, -1.0, H - clamp], "conditions.1.select.hi": [b + 1.0, t + 1.0, H + 1.0],
            "conditions.1.force": [num(F), 0.0, 0.0], "conditions.1.ramp_time": num(T),
            "time.t_end": num(3 * T), "physics.damping": {"rate": num(4.0 * math.pi / T)}}


def column_of(case) -> dict:
    """Geometry, material and load of the column from a resolved case."""
    b = case.bodies[0]
    sh = b.geometry.shape
    clamp = [c for c in case.conditions if c.kind == "clamp"][0]
    load = [c for c in case.conditions if c.kind == "force"][0]
    z0 = float(sh.origin[2])
    H = float(sh.size[2])
    zc = float(clamp.select.hi[2]) - z0  # the clamp face (the box's top) from the base
    zl = float(load.select.lo[2]) - z0  # the loaded rows' lower edge
    c = H - zl
    L = zl - zc
    return {"b": float(sh.size[0]), "t": float(sh.size[1]), "H": H, "L": L, "c": c, "L_b": L + 0.5 * c,
            "E": b.material.E, "nu": b.material.nu, "load": load, "spacing": case.spacing}


def applied(col, tf) -> np.ndarray:
    """The load's factor at the frame times (its ramp, then held)."""
    f = col["load"]
    return np.minimum(tf / f.ramp_time, 1.0) if f.ramp_time else np.ones_like(tf)


def analyse_column(ds, case) -> dict:
    col = column_of(case)
    x = ds.position.values
    x0 = x[0]
    top = select(case.spacing, col["load"].select, x0)
    lat = (x[:, top, 0] - x0[None, top, 0]).mean(axis=1)
    tf = ds.time.values
    b, t, Lb, E = col["b"], col["t"], col["L_b"], col["E"]
    I = b * t**3 / 12.0
    A = b * t
    G = E / (2.0 * (1.0 + col["nu"]))
    Fx, Fz = float(col["load"].force[0]), float(col["load"].force[2])
    out = {"scheme": scheme_of(case), "variant": ds.attrs.get("variant") or "base", "b": b, "t": t,
           "L": col["L"], "L_b": Lb, "I": I, "particles": int(ds.attrs["particles"]),
           "steps": int(ds.attrs["steps"]), "wall_seconds": float(ds.attrs["wall_seconds"])}
    if Fz == 0.0:
        nf = len(lat)
        last = slice(int(0.9 * nf), nf)
        d = float(np.mean(lat[last]))
        d_eb = Fx * Lb**3 / (3.0 * E * I)
        d_sh = Fx * Lb / (5.0 / 6.0 * G * A)
        out.update({"test": "bending", "force": Fx, "tip_deflection": d, "tip_deflection_euler_bernoulli": d_eb,
                    "tip_deflection_shear": d_sh, "tip_deflection_drift_last_10pct": float(np.ptp(lat[last]) / abs(d)),
                    "stiffness_ratio": d_eb / (d - d_sh)})
    else:
        P = abs(Fz) * applied(col, tf)
        PE = math.pi**2 * E * I / (4.0 * Lb**2)
        cr = critical_load(P, lat, t)
        out.update({"test": "buckling", "P_euler": PE, "P_cr": cr["P_cr"], "P_cr_over_euler": cr["P_cr"] / PE,
                    "southwell_r2": cr["r2"], "southwell_points": cr["n_fit"], "rule_converged": cr["converged"],
                    "P_cr_threshold_over_euler": cr["P_cr_threshold"] / PE,
                    "P_cr_seed_over_euler": cr["P_cr_seed"] / PE})
    out["_lateral"] = lat
    out["_time"] = tf
    return out
