"""What the leaned columns of a stored A.15 run do once the sphere has let them go.

Three views, each printing the lateral displacement (x, y) of the chosen columns' tops (their
top layer's mean against t = 0):
    * ``--contact``: for each chosen column, the frames in which its top is within the contact
      radius (R_contact) of the indenter, i.e. the last frame the sphere still pushes it;
    * ``--t-end T``: the whole scene continued from ``--frame`` to the time T, past the end of
      the cycle (the indenter goes on withdrawing at its last velocity), printed every
      ``--every`` time units;
    * ``--alone I,J``: column (I, J) alone from ``--frame`` (its particles' positions,
      velocities, densities and stresses; no other column, no indenter), for ``--time`` time
      units: how fast the column's own lean mode returns it.

The contact normals start afresh at the chosen frame (a run stores no normal history).

    python benchmarks/tbc_release.py RUN.nc --contact --columns 3,5 4,5 5,5
    python benchmarks/tbc_release.py RUN.nc --frame 40 --t-end 8000 --threads 2
    python benchmarks/tbc_release.py RUN.nc --frame 36 --alone 4,5 --time 3000
"""
import argparse
import json
import sys
import tomllib
from pathlib import Path

import numba
import numpy as np
import xarray as xr

sys.path.insert(0, str(Path(__file__).resolve().parent))
from contact3d_phases import _from_frame  # noqa: E402


def _tops(body, names, x0, cols):
    out = {}
    for c in cols:
        sel = np.flatnonzero(body == names.index(f"columns[{c},0]"))
        out[c] = sel[x0[sel, 2] > x0[sel, 2].max() - 0.5]
    return out


def _lean(x, x0, top):
    """The top layer's mean lateral displacement (x, y) against t = 0."""
    return [round(float(u), 3) for u in x[top, :2].mean(0) - x0[top, :2].mean(0)]


def _advance_to(sim, t_stop, diag):
    while sim.t < t_stop - 1e-9:
        done, t_new, code, amax = sim.advance(diag.shape[0], t_stop, diag)
        sim.t, sim.amax = t_new, amax
        sim.step += done
        if code == 1:
            sim.rebuild()
        elif code == 2:
            raise SystemExit(f"unstable at t = {sim.t:.6g}")


def contact_frames(ds, names, cols, R):
    body, x0 = ds.body.values, ds.position[0].values
    ind = np.flatnonzero(body == names.index("indenter"))
    tops = _tops(body, names, x0, cols)
    for f in range(ds.sizes["time"]):
        x = ds.position[f].values
        row = {"frame": f, "t": round(float(ds.time[f]), 1)}
        for c, top in tops.items():
            d = np.sqrt(((x[top, None, :] - x[None, ind, :]) ** 2).sum(-1)).min()
            row[c] = {"lean": _lean(x, x0, top),
                      "gap_to_indenter": round(float(d), 3), "touching": bool(d <= R)}
        print(json.dumps(row))


def continued(path, ds, names, cols, frame, t_end, every):
    from sphbench.integrate import Simulation
    from sphbench.runs import case_of

    case = case_of(ds)
    sim = Simulation(case.model_copy(update={"time": case.time.model_copy(update={"t_end": t_end})}))
    _from_frame(sim, path, frame)
    x0 = sim.scene.x
    tops = _tops(sim.scene.body, names, x0, cols)
    sim.rebuild()
    diag = np.zeros((100_000, len(sim.diag_cols)))
    t0, k = sim.t, 0
    while sim.t < t_end - 1e-9:
        k += 1
        _advance_to(sim, min(t0 + every * k, t_end), diag)
        x = sim.state.x
        print(json.dumps({"t": round(sim.t, 1), **{c: _lean(x, x0, top) for c, top in tops.items()}}))


def alone(path, ds, names, col, frame, time, every):
    """Column col alone: the run's spec with its body array cut to that one column at its
    place, without the indenter, its contact and its condition."""
    from sphbench.catalogue import resolve_raw
    from sphbench.integrate import Simulation

    raw = tomllib.loads(ds.attrs["spec"])
    raw.pop("variants", None)
    arr = next(b for b in raw["bodies"] if b.get("array"))
    i, j = (int(u) for u in col.split(","))
    origin = list(arr["geometry"]["shape"]["origin"])
    size = arr["geometry"]["shape"]["size"]
    # on the lattice at the member's place less its gaps (a member is its box's particles
    # shifted by the gaps before it): the same particles, shifted by a constant
    origin[0] += i * size[0]
    origin[1] += j * size[1]
    one = {k: v for k, v in arr.items() if k != "array"}
    one["geometry"] = {**arr["geometry"], "shape": {**arr["geometry"]["shape"], "origin": origin}}
    raw["bodies"] = [one]
    raw["interactions"] = []
    raw["conditions"] = [c for c in raw.get("conditions", []) if c["body"] == one["name"]]
    raw["report"] = {}
    t_start = float(ds.time.values[frame])
    raw["time"] = {**raw["time"], "t_end": t_start + time}
    sim = Simulation(resolve_raw(raw, "alone", stored=True))
    sel = np.flatnonzero(ds.body.values == names.index(f"columns[{col},0]"))
    x0 = ds.position[0].values[sel]
    shift = x0 - sim.scene.x
    if not np.allclose(shift, shift[0], atol=1e-9):
        raise SystemExit("the column alone does not have the run's particles")
    st = sim.state
    st.x[:] = ds.position.values[frame][sel]
    st.v[:] = ds.velocity.values[frame][sel]
    st.rho[:] = ds.density.values[frame][sel]
    sig = ds.stress.values[frame][sel]
    p = -np.trace(sig, axis1=1, axis2=2) / 3.0
    st.P[:] = p
    st.S[:] = sig + p[:, None, None] * np.eye(3)
    st.sig[:] = sig
    sim.t = t_start
    top = np.flatnonzero(x0[:, 2] > x0[:, 2].max() - 0.5)  # positions are the run's, absolute
    sim.rebuild()
    diag = np.zeros((100_000, len(sim.diag_cols)))
    k = 0
    while sim.t < t_start + time - 1e-9:
        k += 1
        _advance_to(sim, min(t_start + every * k, t_start + time), diag)
        print(json.dumps({"after": round(sim.t - t_start, 1), col: _lean(st.x, x0, top)}))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run")
    ap.add_argument("--columns", nargs="+", default=["0,5", "2,5", "4,5", "5,5", "4,3", "4,7", "7,0"],
                    help="columns as i,j (the body array's member indices)")
    ap.add_argument("--frame", type=int, default=-1, help="the frame to start from (default the last)")
    ap.add_argument("--contact", action="store_true", help="the frames in which each column touches the indenter")
    ap.add_argument("--t-end", type=float, default=None, help="continue the whole scene to this time")
    ap.add_argument("--alone", default=None, help="one column, I,J, alone from --frame")
    ap.add_argument("--time", type=float, default=3000.0, help="--alone: how long")
    ap.add_argument("--every", type=float, default=130.0, help="print every this many time units")
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    numba.set_num_threads(a.threads)
    ds = xr.open_dataset(a.run)
    names = json.loads(ds.attrs["body_names"])
    frame = a.frame % ds.sizes["time"]
    if a.contact:
        R = max(float(i.get("R_contact", 0.0)) for i in tomllib.loads(ds.attrs["spec"]).get("interactions", []))
        contact_frames(ds, names, a.columns, R)
    elif a.alone:
        alone(a.run, ds, names, a.alone, frame, a.time, a.every)
    elif a.t_end is not None:
        continued(a.run, ds, names, a.columns, frame, a.t_end, a.every)
    else:
        ap.error("one of --contact, --t-end, --alone")


if __name__ == "__main__":
    main()
