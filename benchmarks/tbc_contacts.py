"""How hard the columns of a stored A.15 run bear on each other: at the first frame, half-way
down and at the deepest frame, the particle pairs of different columns closer than R_contact
(the penalty acts on them), their deepest overlap, and the column particles within R_contact of
the indenter. Friction between columns can only act through those pairs' normal forces
(stiffness times overlap).

    python benchmarks/tbc_contacts.py results/tbc/<run>/run.nc [more runs]
    python benchmarks/tbc_contacts.py --sweep tbc_friction     # every complete point of a sweep

Prints one JSON line per run.
"""
import argparse
import json

import numpy as np
import xarray as xr
from scipy.spatial import cKDTree

from sphbench.report.inputs import sweep_runs
from sphbench.report.tbc import _settings, analyse
from sphbench.runs import case_of


def contacts(ds) -> dict:
    case = case_of(ds)
    s = _settings(case)
    arr = case.body(s.columns).array
    R = arr.R_contact if arr is not None else 1.0
    names = ds.attrs["body_names"]
    names = json.loads(names) if isinstance(names, str) else list(names)
    body = ds.body.values
    ind = body == names.index(s.indenter)
    r = analyse(ds)
    t_peak = r["_t"][r["_k"]]
    ft = ds.time.values
    frames = sorted({0, int(np.argmin(np.abs(ft - t_peak / 2))), int(np.argmin(np.abs(ft - t_peak)))})
    out = {"case": case.name, "variant": case.variant, "R_contact": R,
           "mu": arr.mu if arr is not None else None, "frames": []}
    for f in frames:
        x = ds.position.isel(time=f).values
        xc, bc = x[~ind], body[~ind]
        p = cKDTree(xc).query_pairs(R, output_type="ndarray")
        p = p[bc[p[:, 0]] != bc[p[:, 1]]]
        d = np.linalg.norm(xc[p[:, 0]] - xc[p[:, 1]], axis=1) if len(p) else np.array([])
        near = cKDTree(x[ind]).query_ball_point(xc, R, return_length=True)
        out["frames"].append({"t": float(ft[f]), "column_pairs_within_R": int(len(p)),
                              "deepest_overlap": float(R - d.min()) if len(d) else 0.0,
                              "column_particles_near_indenter": int(np.count_nonzero(near))})
    return out


ap = argparse.ArgumentParser()
ap.add_argument("runs", nargs="*")
ap.add_argument("--sweep")
a = ap.parse_args()
sets = [xr.open_dataset(p) for p in a.runs] + ([ds for _, ds in sweep_runs(a.sweep)] if a.sweep else [])
for ds in sets:
    print(json.dumps(contacts(ds)))
