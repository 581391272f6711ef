"""How close stored runs come to the loop's instability checks (integrate.MAX_STEP_MOVE,
CROSSING_FRACTION): the largest move in one step in units of h, from the per-step
diagnostics, and the largest gain since t = 0 of a particle's neighbours within 2h in
other bodies it interacts with, on every stored frame.

    python benchmarks/check_margins.py results/*/*/run.nc
"""
from __future__ import annotations

import sys

import numpy as np

from sphbench import neighbours, store
from sphbench.integrate import MAX_STEP_MOVE, Simulation
from sphbench.runs import case_of


def margins(path) -> str:
    ds = store.read(path)
    move = float((ds.max_speed.values * ds.dt.values).max() / ds.attrs["h"]) if ds.sizes["step"] else 0.0
    line = f"{path}: {ds.attrs['status']}, largest move {move:.3g} h per step (limit {MAX_STEP_MOVE})"
    sim = Simulation(case_of(ds))
    if sim._cross is None:
        return line + "; bodies do not meet"
    mask, count0, limit = sim._cross
    gain = 0
    for k in range(ds.sizes["time"]):
        start, _ = neighbours.build(ds.position.values[k], sim.scene.body, mask, 2.0 * sim.scene.h)
        gain = max(gain, int((np.diff(start) - count0).max()))
    return line + f"; largest gain of other-body neighbours {gain} (limit {limit:g})"


def main() -> None:
    for p in sys.argv[1:]:
        try:
            print(margins(p), flush=True)
        except Exception as e:  # noqa: BLE001 - one line per file that cannot be checked
            print(f"{p}: not checked ({type(e).__name__}: {e})")


if __name__ == "__main__":
    main()
