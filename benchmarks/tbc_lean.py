"""What holds the outer columns of a stored A.15 run leaned: for chosen columns at chosen frames,
the lateral displacement of the column's top (its top layer's mean), the mean shear stress of
its middle (10 < z < 70, the column's elastic response to the lean), the mean lateral velocity
of the column and the net contact force on it (the contact term evaluated on the frame's
positions and velocities, with normals picked afresh: the run's own normal history is not
stored). A column held out by a steady push carries a steady contact force equal to its
restoring force; one that swings moves with a velocity that changes sign from frame to frame.

    python benchmarks/tbc_lean.py results/tbc/<run>/run.nc                 # row 5, frames 20 to 40
    python benchmarks/tbc_lean.py RUN.nc --columns 0,5 1,5 7,0 --frames 20 32 40

Prints one JSON line per frame.
"""
import argparse
import json
import sys
from pathlib import Path

import numba
import numpy as np
import xarray as xr

sys.path.insert(0, str(Path(__file__).resolve().parent))
from contact3d_phases import _from_frame  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run")
    ap.add_argument("--columns", nargs="+", default=[f"{k},5" for k in range(8)],
                    help="columns as i,j (the body array's member indices)")
    ap.add_argument("--frames", nargs="+", type=int, default=[20, 26, 32, 36, 40])
    a = ap.parse_args()
    numba.set_num_threads(1)

    from sphbench.integrate import Simulation
    from sphbench.physics import contact as C
    from sphbench.runs import case_of

    ds = xr.open_dataset(a.run)
    sim = Simulation(case_of(ds))
    sc = sim.scene
    names = list(sc.body_names)
    cols = [names.index(f"columns[{c},0]") for c in a.columns]
    x0 = ds.position[0].values
    for f in a.frames:
        _from_frame(sim, a.run, f)
        sim.nlist = None
        st, ex = sim.state, sim.state.extra
        ex["c_nn"][:] = 0  # normals picked afresh at this state
        sim.rebuild(adapt=False)
        ns, ni = sim.nlist
        acc = np.zeros_like(st.x)
        dt = float(ds.dt.values[min(int(ds.frame_step.values[f]), len(ds.dt) - 1)]) if "dt" in ds else 0.3
        # the contact term's own step: own normals, turned, tangents and boxes, forces
        C.contact_step3(st.x, st.v, sc.m, sc.h, dt, acc, ns, ni, ex["c_body"], ex["c_grp"], ex["c_flag"],
                        ex["c_own"], ex["c_own0"], ex["c_ref"], ex["c_nrm"], ex["c_tan"], ex["c_nn"], ex["c_box"],
                        ex["c_start"], ex["c_mid"], ex["c_mir"], ex["c_index"], ex["c_f"], ex["c_par"])
        stress = ds.stress[f].values
        row = {"frame": f, "t": float(ds.time.values[f]), "columns": {}}
        for c, b in zip(a.columns, cols):
            sel = np.flatnonzero(sc.body == b)
            z0 = x0[sel, 2]
            top, mid = sel[z0 > z0.max() - 0.5], sel[(z0 > 10) & (z0 < 70)]
            lean = st.x[top, :2].mean(0) - x0[top, :2].mean(0)
            row["columns"][c] = {
                "lean": [round(float(u), 4) for u in lean],
                "shear_xz_yz": [float(stress[mid, 0, 2].mean()), float(stress[mid, 1, 2].mean())],
                "velocity": [float(u) for u in st.v[sel, :2].mean(0)],
                "contact_force": [float(u) for u in (sc.m[sel, None] * acc[sel, :2]).sum(0)],
            }
        print(json.dumps(row))


if __name__ == "__main__":
    main()
