"""Where a run's time goes by Verlet skin: the whole run of a case, with each list rebuild's step,
time and skin (kernel.skin = "auto", integrate.AUTO_SKIN) recorded, then per skin the number of
lists, the steps run on them, their wall time and the wall time per step (rebuilds included).

    python benchmarks/skin_history.py tbc --variant appendix --threads 2 --out /tmp/skin_run
    python benchmarks/skin_history.py tbc --variant thesis_dt --threads 2 --out /tmp/skin_run --json skins.json

The run is the one `sphbench run` makes (Simulation.run), stored in --out/run.nc (not in
results/); only the rebuilds are timed besides (the first list's time holds the compilation). Wall times measure whatever else the machine
runs: compare skins within one run, and runs only side by side.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numba
import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("case")
    ap.add_argument("--variant", default=None)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", required=True, help="folder for the run's run.nc")
    ap.add_argument("--json", default=None, help="also write the rebuilds (step, t, skin, wall) here")
    a = ap.parse_args()
    numba.set_num_threads(a.threads)

    from sphbench.catalogue import resolve
    from sphbench.integrate import Simulation

    sim = Simulation(resolve(a.case, a.variant))
    log = []
    rebuild = sim.rebuild

    def logged(adapt=True):
        rebuild(adapt)
        log.append((sim.step, sim.t, sim.skin / sim.case.spacing, time.perf_counter()))

    sim.rebuild = logged  # the instance's: Simulation.run calls self.rebuild
    res = sim.run(Path(a.out))
    end = time.perf_counter()
    rows = np.array(log + [(res.steps, res.t, np.nan, end)])
    steps, wall, skin = np.diff(rows[:, 0]), np.diff(rows[:, 3]), np.round(rows[:-1, 2], 4)
    print(f"{a.case}/{a.variant or ''}: {res.status}, {res.steps} steps, {res.wall_seconds:.1f} s wall (compilation apart), "
          f"{len(log)} lists")
    print("skin (spacings)  lists   steps   wall s  ms/step  t from-to")
    for s in np.unique(skin):
        m = skin == s
        t = rows[:-1, 1][m]
        print(f"{s:15.4f} {m.sum():6d} {int(steps[m].sum()):7d} {wall[m].sum():8.1f} "
              f"{1e3 * wall[m].sum() / max(steps[m].sum(), 1):8.1f}  {t.min():.0f}-{t.max():.0f}")
    if a.json:
        Path(a.json).write_text(json.dumps({"rebuilds": log, "steps": res.steps, "wall_seconds": res.wall_seconds}))


if __name__ == "__main__":
    main()
