"""How much of each pair's motion the deformation gradient misses, in the total
Lagrangian form (physics/total_lagrangian.py), while a case runs.

    python benchmarks/hourglass_error.py indentation elastic_total --set physics.hourglass=false

Every ``--every`` steps it prints, over the particles of ``--body``, the largest and the
median of max_b |F_a X_ab - x_ab| / |X_ab| (X the positions at t = 0, x the current
ones): 0 for any affine motion, growing where zero-energy (hourglass) modes grow.
The README's indentation paragraph quotes this for `elastic_total` without the
hourglass control (0.02 at t = 776, 0.9 at t = 7600, then the blow-up).
"""
from __future__ import annotations

import argparse

import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("case")
    ap.add_argument("variant")
    ap.add_argument("--set", action="append", default=[], help="override key=value (as sphbench run --set)")
    ap.add_argument("--body", default="block")
    ap.add_argument("--every", type=int, default=2000)
    a = ap.parse_args()

    from sphbench.catalogue import parse_set, resolve
    from sphbench.integrate import Simulation

    case = resolve(a.case, a.variant, parse_set(a.set))
    if case.physics.formulation != "total":
        raise SystemExit("the case is not in the total Lagrangian form (physics.formulation = 'total')")
    sim = Simulation(case)
    sim.rebuild()
    sc, st = sim.scene, sim.state
    s, idx = sim.nlist
    rows = np.repeat(np.arange(sc.n), np.diff(s))
    mine = sc.body == sc.body_names.index(a.body)
    diag = np.zeros((a.every, len(sim.diag_cols)))
    t_end = case.time.t_end or np.inf
    while sim.t < t_end:
        done, sim.t, code, sim.amax = sim.advance(a.every, t_end, diag)
        if code == 1:
            sim.rebuild()
            continue
        F = np.einsum("nab,nbc->nac", st.extra["Ftl"], st.extra["Btl"])
        dX = sc.x[idx] - sc.x[rows]
        dx = st.x[idx] - st.x[rows]
        err = np.linalg.norm(np.einsum("kab,kb->ka", F[rows], dX) - dx, axis=1) / np.linalg.norm(dX, axis=1)
        per = np.zeros(sc.n)
        np.maximum.at(per, rows, err)
        k = int(np.argmax(np.where(mine, per, 0.0)))
        print(f"t = {sim.t:9.1f}  largest {per[mine].max():.3f} at ({st.x[k, 0]:.2f}, {st.x[k, 1]:.2f}), "
              f"median {np.median(per[mine]):.4f}", flush=True)
        if code == 2 or done == 0:
            break


if __name__ == "__main__":
    main()
