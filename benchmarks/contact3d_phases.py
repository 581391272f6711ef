"""CPU time of each piece of a 3D contact case's step and rebuild (the tbc scene by default).

Each generated function of the step (pass 1, the stress update, pass 2 and its reverse sums),
each piece of the contact term (own normals, turning the edge and corner normals, their tangents,
the forces), the fused step, and the rebuild's pieces (kernel list, contact list, surface flags,
the whole rebuild, the crossing check) are called on their own on the scene at t = 0 after one
step, and timed with time.process_time (CPU time: on a shared machine wall times measure the
other jobs), median of --repeats calls each. With --threads above 1, CPU time adds the threads'.

    python benchmarks/contact3d_phases.py                  # tbc, one thread
    python benchmarks/contact3d_phases.py --case tbc_large --repeats 3
    python benchmarks/contact3d_phases.py --run results/tbc/appendix-*/run.nc --frame 20   # at peak load

With --run, the state is a stored frame of a run of the case (positions, velocities, density,
stress; the deviatoric stress and pressure from it) instead of t = 0: the stress update and
the contact forces cost more once the columns are loaded.
"""
from __future__ import annotations

import argparse
import json
import statistics
import time

import numba
import numpy as np


def _from_frame(sim, path, k):
    import xarray as xr

    with xr.open_dataset(path) as ds:
        st = sim.state
        st.x[:] = ds.position.values[k]
        st.v[:] = ds.velocity.values[k]
        st.rho[:] = ds.density.values[k]
        sig = ds.stress.values[k]
        sim.t = float(ds.time.values[k])
    p = -np.trace(sig, axis1=1, axis2=2) / 3.0
    st.P[:] = p
    st.S[:] = sig + p[:, None, None] * np.eye(3)
    st.sig[:] = sig


def _step_cpu(sim, diag, reps, clock=time.process_time):
    """CPU ms of one step (Simulation.advance), median over reps calls of 4 steps; a list
    rebuild that a call asks for is made outside the timing. ``clock``: time.perf_counter
    for wall time (benchmarks/skin_cost.py)."""
    ts = []
    while len(ts) < reps:
        t0 = clock()
        done, _, code, _ = sim.advance(4, np.inf, diag)
        dt = clock() - t0
        if done == 4:
            ts.append(dt / 4)
        if code == 1:
            sim.rebuild(adapt=False)
    return 1e3 * statistics.median(ts)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", default="tbc")
    ap.add_argument("--variant", default=None)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--run", default=None, help="a stored run.nc of the case: start from one of its frames")
    ap.add_argument("--frame", type=int, default=-1, help="the frame of --run (default the last)")
    a = ap.parse_args()
    numba.set_num_threads(a.threads)

    from sphbench import neighbours
    from sphbench.catalogue import resolve
    from sphbench.integrate import Simulation
    from sphbench.physics import contact as C

    sim = Simulation(resolve(a.case, a.variant))
    if a.run:
        _from_frame(sim, a.run, a.frame)
    sim.rebuild()
    diag = np.zeros((8, len(sim.diag_cols)))
    sim.advance(1, np.inf, diag)
    sim._check_crossing()
    sc, st, m = sim.scene, sim.state, sim.mod
    ex = st.extra
    ct = next(t for t in sc.stack.terms if isinstance(t, C.Contact))

    def cpu(f, reps=a.repeats):
        ts = []
        for _ in range(reps):
            t0 = time.process_time()
            f()
            ts.append(time.process_time() - t0)
        return 1e3 * statistics.median(ts)

    dt = 0.3 * sc.h / float(sc.cs.max())
    vals = sim.arguments(1, np.inf, None, dt=dt)
    args = {f: sc.stack.call_args(f, vals, ex) for f in ("pass1", "update", "pass2", "integrate")}
    ns, ni = sim.nlist
    acc = st.acc.copy()
    flag = ex["c_flag"].copy()
    out = {
        "pass1": cpu(lambda: m.pass1(*args["pass1"])),
        "stress_update": cpu(lambda: m.update(*args["update"])),
        "pass2": cpu(lambda: m.pass2(*args["pass2"])),
        "pass2_reverse": cpu(lambda: m.pass2_reverse(vals["nstart"], vals["nmid"], vals["nmir"], sim.F, st.acc)),
        "own_normals": cpu(lambda: C.own_normals3(st.x, ex["c_body"], ex["c_flag"], ns, ni, sc.h, ex["c_own"])),
        "turn_normals": cpu(lambda: C.turn_normals3(st.x, ex["c_flag"], ex["c_own"], ex["c_own0"], ex["c_ref"],
                                                    ex["c_nrm"], ex["c_nn"])),
        "tangents": cpu(lambda: C.tangent_frames3(ex["c_nrm"], ex["c_nn"], ex["c_tan"], ex["c_box"],
                                                  ex["c_par"][:, :, C.P_R].max(), ex["c_par"][:, :, C.P_DX].max())),
        "contact_forces": cpu(lambda: C.contact_forces3(st.x, st.v, sc.m, dt, acc, ex["c_grp"], ex["c_nrm"],
                                                        ex["c_tan"], ex["c_nn"], ex["c_box"], ex["c_start"], ex["c_mid"],
                                                        ex["c_mir"], ex["c_index"], ex["c_f"], ex["c_par"])),
        "step": _step_cpu(sim, diag, a.repeats),
        "kernel_list": cpu(lambda: neighbours.build_split(st.x, sc.body, sim.list_mask, 2.0 * sc.h + sim.skin,
                                                          sim._work), 3),
        "contact_list": cpu(lambda: C.pair_list(st.x, sc.body, ct.cmask, ct.cutoff + sim.skin, split=True), 3),
        "surface_flags": cpu(lambda: C.surface_flags3(st.x, ex["c_body"], ns, ni, 4.0 * sc.h ** 2, float(ct.full),
                                                      flag), 3),
        "rebuild": cpu(lambda: sim.rebuild(adapt=False), 3),
        "crossing_check": cpu(lambda: sim._check_crossing(), 3),
    }
    info = {"particles": sc.n, "kernel_entries": int(len(sim.nlist[1])), "contact_entries": int(len(ex["c_index"])),
            "threads": a.threads}
    if a.json:
        print(json.dumps({"ms": out, **info}))
        return
    print(f"{a.case}: {sc.n:,} particles, {info['kernel_entries']:,} kernel entries, "
          f"{info['contact_entries']:,} contact entries, {a.threads} thread(s); CPU ms, median of {a.repeats}")
    for k, v in out.items():
        print(f"  {k:16s} {v:9.2f}")


if __name__ == "__main__":
    main()
