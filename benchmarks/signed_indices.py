"""What numba's signed indices cost in the 3D contact forces and the crossing check's count.

numba wraps a negative index (a[-1] is the last element), so every load through a signed
integer index carries a select. The pair loops of the generated step index with unsigned
values for that reason (stack.py), and so do `contact.contact_forces3` and
`neighbours._count` (the crossing check). This script times each of the two against a copy
of itself whose indices are made signed again (the np.uint64(...) casts removed from its
source), alternately in one process, on one thread, from a stored frame of an A.15 run:

    python benchmarks/signed_indices.py --run results/tbc/appendix-*/run.nc --frame 20

It first checks that both copies give the same accelerations and counts, bit for bit, then
prints the CPU time (time.process_time) per call, the median of --repeats calls, for each of
--rounds rounds.
"""
from __future__ import annotations

import argparse
import inspect
import re
import statistics
import time

import numba
import numpy as np

from contact3d_phases import _from_frame


def _signed_copy(fn, mod):
    """fn compiled again from its source with its np.uint64(...) casts removed."""
    name = fn.py_func.__name__
    src = inspect.getsource(fn.py_func)
    src = src.replace(f"def {name}(", f"def {name}_signed(", 1).replace("@njit(parallel=True, cache=True)\n", "")
    body = re.sub(r"np\.uint64\(([^()]*(?:\([^()]*\))?[^()]*)\)", r"\1", src)
    if "np.uint64(" in body:
        raise RuntimeError(f"{name}: a cast was left")
    scope = dict(vars(mod))
    exec(body, scope)
    return numba.njit(parallel=True)(scope[f"{name}_signed"])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--run", required=True, help="a stored run.nc of tbc/appendix")
    ap.add_argument("--frame", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--rounds", type=int, default=4)
    a = ap.parse_args()
    numba.set_num_threads(1)

    from sphbench import neighbours as N
    from sphbench.catalogue import resolve
    from sphbench.integrate import Simulation
    from sphbench.physics import contact as C

    sim = Simulation(resolve("tbc", "appendix"))
    _from_frame(sim, a.run, a.frame)
    sim.rebuild()
    sim.advance(1, np.inf, np.zeros((8, len(sim.diag_cols))))
    sim._check_crossing()
    st, ex, sc = sim.state, sim.state.extra, sim.scene
    forces_s = _signed_copy(C.contact_forces3, C)
    count_s = _signed_copy(N._count, N)
    dt = 0.3 * sc.h / float(sc.cs.max())

    def forces(fn):
        acc = np.zeros_like(st.acc)
        fn(st.x, st.v, sc.m, dt, acc, ex["c_grp"], ex["c_nrm"], ex["c_tan"], ex["c_nn"], ex["c_box"], ex["c_start"],
           ex["c_mid"], ex["c_mir"], ex["c_index"], ex["c_f"], ex["c_par"])
        return acc

    mask = sim._cross[0]

    def counts(fn):
        pts, grid, order = N._prepare(st.x, sc.body, mask, 2.0 * sc.h)
        rank = np.empty(sc.n, np.int64)
        rank[order] = np.arange(sc.n)
        cnt = np.empty(sc.n, np.int64)
        fn(*pts, *grid, rank, cnt)
        return cnt

    same_f = np.array_equal(forces(C.contact_forces3), forces(forces_s))
    same_c = np.array_equal(counts(N._count), counts(count_s))
    print(f"same accelerations: {same_f}; same counts: {same_c}")

    def cpu(f):
        ts = []
        for _ in range(a.repeats):
            t0 = time.process_time()
            f()
            ts.append(time.process_time() - t0)
        return 1e3 * statistics.median(ts)

    rows = {"contact forces, signed": [], "contact forces, unsigned": [], "crossing count, signed": [],
            "crossing count, unsigned": []}
    for _ in range(a.rounds):
        rows["contact forces, signed"].append(cpu(lambda: forces(forces_s)))
        rows["contact forces, unsigned"].append(cpu(lambda: forces(C.contact_forces3)))
        rows["crossing count, signed"].append(cpu(lambda: counts(count_s)))
        rows["crossing count, unsigned"].append(cpu(lambda: counts(N._count)))
    print(f"CPU ms per call, one thread, median of {a.repeats}, per round:")
    for k, v in rows.items():
        print(f"  {k:26s} " + "  ".join(f"{x:7.2f}" for x in v))


if __name__ == "__main__":
    main()
