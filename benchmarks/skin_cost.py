"""What a wider Verlet skin costs per step: from a stored frame of a run, the lists rebuilt at each
skin in turn (kernel and contact lists), their entries, and the wall time of a step (median of
--calls calls of 4 steps), of a rebuild and of its crossing check, in --rounds rounds over the
skins (the first round also warms the caches). Wall time, --threads threads.

    python benchmarks/skin_cost.py --run results/tbc/<run>/run.nc --frame 20 --threads 2

docs/CONTACT3D.md ("Revision 2.7") reads it with the lives of the lists (benchmarks/skin_history.py):
a step's work at skin s against a rebuild's.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from contact3d_phases import _from_frame, _step_cpu  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", default="tbc")
    ap.add_argument("--variant", default=None)
    ap.add_argument("--run", required=True, help="a stored run.nc of the case")
    ap.add_argument("--frame", type=int, default=20)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--skins", type=float, nargs="+", default=[0.15, 0.225, 0.3375, 0.50625, 0.759375, 1.0])
    ap.add_argument("--calls", type=int, default=6)
    ap.add_argument("--rounds", type=int, default=2)
    a = ap.parse_args()
    numba.set_num_threads(a.threads)

    from sphbench.catalogue import resolve
    from sphbench.integrate import Simulation

    sim = Simulation(resolve(a.case, a.variant))
    _from_frame(sim, a.run, a.frame)
    sim.rebuild(adapt=False)
    diag = np.zeros((8, len(sim.diag_cols)))
    sim.advance(1, np.inf, diag)
    contact = "c_index" in sim.state.extra
    print(f"{a.case}: {sim.scene.n:,} particles, frame {a.frame}, {a.threads} thread(s); wall ms")
    for rnd in range(a.rounds):
        print(f"round {rnd + 1}")
        for s in a.skins:
            sim.skin = s * sim.case.spacing
            t0 = time.perf_counter()
            sim.rebuild(adapt=False)
            tr = time.perf_counter() - t0
            t0 = time.perf_counter()
            sim._check_crossing()
            tc = time.perf_counter() - t0
            step = _step_cpu(sim, diag, a.calls, clock=time.perf_counter)
            ce = f"  contact entries {len(sim.state.extra['c_index']):9,d}" if contact else ""
            print(f"  skin {s:.4f}: kernel entries {len(sim.nlist[1]):9,d}{ce}  step {step:6.1f}"
                  f"  rebuild {1e3 * tr:5.0f}  crossing check {1e3 * tc:5.0f}")


if __name__ == "__main__":
    main()
