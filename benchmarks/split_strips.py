"""A velocity field given by splitting a body into strips, against the same field as a velocity_profile.

    python benchmarks/split_strips.py [--scheme total|thesis] [--strips 4] [--spacing 0.25] [--t-end 600]

The oscillating plate (catalogue/oscillating_plate.toml) twice, in memory: once as the
catalogue has it, one body started in its first cantilever mode (velocity_profile), and
once split by hand into a clamped root and ``--strips`` strips along its length, each
started at the profile's mean velocity over the strip (the stepped field a user gets by
splitting a body to give its parts different velocities; the kernel joins the strips, so
the only difference is the field's steps). ``--scheme total`` is the catalogue's scheme
(total form, quadratic fit); ``thesis`` the thesis's (updated form, viscosity 1.0, XSPH
0.5, artificial stress n 6, eps 0.3). Prints, for each, the energy at the end over the
energy at the start and the tip's largest deflection and its time.
"""
from __future__ import annotations

import argparse

import numpy as np

from sphbench.catalogue import resolve, spec_dict, validate
from sphbench.integrate import Simulation
from sphbench.mode_shapes import cantilever_shape

THESIS = {"viscosity": {"alpha": 1.0, "beta": 0.0}, "xsph": {"eps": 0.5}, "artificial_stress": {"n": 6, "eps": 0.3, "pairs": "all"}}


def measure(d: dict):
    ds = Simulation(validate(d, "split_strips")).run(None).dataset
    e = ds.kinetic_energy.values + ds.strain_energy.values
    x = ds.position.values
    tip = int(np.argmax(x[0, :, 0] + 1e-3 * x[0, :, 1]))  # the free end's top corner
    y = x[:, tip, 1] - x[0, tip, 1]
    k = int(np.argmax(y))
    return e[-1] / e[0], float(y[k]), float(ds.time.values[k])


def stepped(base: dict, strips: int) -> dict:
    """The plate of ``base`` as a root body [-1, 0] (clamped) and ``strips`` strips over [0, L]."""
    plate = base["bodies"][0]
    prof = plate["velocity_profile"]
    length = prof["length"]
    common = {k: v for k, v in plate.items() if k not in ("velocity_profile", "geometry", "name")}
    y0, t = plate["geometry"]["shape"]["origin"][1], plate["geometry"]["shape"]["size"][1]
    x0 = plate["geometry"]["shape"]["origin"][0]
    bodies = [{**common, "name": "root",
               "geometry": {"shape": {"kind": "rectangle", "origin": [x0, y0], "size": [prof["start"] - x0, t]}}}]
    edges = np.linspace(prof["start"], prof["start"] + length, strips + 1)
    for k in range(strips):
        xi = (np.linspace(edges[k], edges[k + 1], 201) - prof["start"]) / length
        vbar = float(prof["amplitude"] * cantilever_shape(xi, prof.get("mode", 1)).mean())
        bodies.append({**common, "name": f"strip{k}", "velocity": [0.0, vbar],
                       "geometry": {"shape": {"kind": "rectangle", "origin": [float(edges[k]), y0],
                                              "size": [float(edges[k + 1] - edges[k]), t]}}})
    d = dict(base)
    d["bodies"] = bodies
    d["conditions"] = [dict(c, body="root") for c in base["conditions"]]
    return d


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scheme", choices=("total", "thesis"), default="total")
    ap.add_argument("--strips", type=int, default=4)
    ap.add_argument("--spacing", type=float, default=0.25)
    ap.add_argument("--t-end", type=float, default=600.0)
    a = ap.parse_args()
    base = spec_dict(resolve("oscillating_plate", None, {"spacing": a.spacing, "time": {"t_end": a.t_end},
                                                           "output": {"frames": 60}}))
    base.pop("variant", None)
    if a.scheme == "thesis":
        base["physics"] = THESIS
    for label, d in (("velocity_profile", base), (f"{a.strips} strips", stepped(base, a.strips))):
        ratio, ymax, tmax = measure(d)
        print(f"{a.scheme} {label}: energy end / start {ratio:.4f}, tip deflection max {ymax:.4g} at t = {tmax:.1f}")


if __name__ == "__main__":
    main()
