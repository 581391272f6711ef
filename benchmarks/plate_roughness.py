"""Particle-scale roughness of the A.1 plate's centre-line stress, frame by frame.

    python benchmarks/plate_roughness.py results/plate_hole/<run>/run.nc [...]

For each frame: sigma_yy / sigma_inf on the centre-line particles at 1.5 R..3 R
from the hole centre (both sides merged, as report/plate_hole.py does), and its RMS
second difference / 4, the amplitude of a +-a alternation from one particle to the
next (``profile_roughness_far`` of the plate report, there of the time average).
A tensile instability shows as this number growing through the run; see README
("Speed against error") for the runs it was used on.
"""
from __future__ import annotations

import sys

import numpy as np
import xarray as xr


def frame_roughness(path):
    import tomllib

    ds = xr.open_dataset(path)
    spec = tomllib.loads(ds.attrs["spec"])
    rep = spec.get("report", {})
    xc, yc = rep.get("hole_centre", [40.0, 40.0])
    R = float(rep.get("hole_radius", 10.0))
    H = rep.get("plate_size", [80.0, 80.0])[1]
    sp = float(spec.get("spacing", 1.0))
    x0 = ds.position.values[0]
    dx, dy = x0[:, 0] - xc, x0[:, 1] - yc
    syy = ds.stress.values[:, :, 1, 1]
    ycut = R + 0.5 * (0.5 * H - R)
    rows = np.abs(np.abs(dy) - ycut)
    sinf = syy[:, rows <= rows.min() + 0.5 * sp].mean(axis=1)
    line = (np.abs(dy) <= np.abs(dy).min() + 1e-6) & (np.abs(dx) >= 1.5 * R) & (np.abs(dx) <= 3 * R)
    key = np.round(np.abs(dx[line]) / sp * 2).astype(int)
    uk = np.unique(key)
    out = []
    for t, s, si in zip(ds.time.values, syy, sinf):
        if not si:
            continue
        prof = np.array([s[line][key == k].mean() for k in uk]) / si
        out.append((float(t), float(np.sqrt(np.mean((prof[2:] - 2 * prof[1:-1] + prof[:-2]) ** 2)) / 4.0)))
    return ds.attrs.get("variant", ""), int(ds.attrs["particles"]), out


if __name__ == "__main__":
    for p in sys.argv[1:]:
        variant, n, rows = frame_roughness(p)
        print(f"{p}: variant {variant!r}, {n} particles")
        for t, r in rows:
            print(f"  t = {t:8.1f}   roughness {r:.4f}")
