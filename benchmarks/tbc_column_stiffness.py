"""The load of the coarse 3 x 3 column array of tests/test_tbc.py (tests/helpers.py tbc_coarse) under one scheme, against the columns' elastic load.

The array (2 x 2 x 10 columns held at their 3 base rows, a sphere cap R 5 at 0.01c) is run to t = 60 (delta 0.70):
the load on the indenter at t = 10 ... 60, and each column's top shortening dz and largest lateral displacement;
the columns' elastic load is E A dz / L summed over them (A = 4 cells, L = 7 from the top held row to the top;
docs/CONTACT3D.md compares the schemes).

    python benchmarks/tbc_column_stiffness.py appendix
    python benchmarks/tbc_column_stiffness.py total_quadratic
    python benchmarks/tbc_column_stiffness.py appendix '{"physics": {"gradient_correction": "momentum"}}'
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from sphbench import catalogue
from sphbench.integrate import Simulation

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository: the array is tests/helpers.py's
from tests.helpers import tbc_coarse  # noqa: E402


def coarse(variant: str, extra: dict, t_end: float):
    over = tbc_coarse(0.0, t_end, frames=6)

    def merge(a, b):
        for k, v in b.items():
            if isinstance(v, dict) and isinstance(a.get(k), dict):
                merge(a[k], v)
            else:
                a[k] = v

    merge(over, extra)
    return catalogue.resolve("tbc", variant, over)


def main() -> None:
    variant = sys.argv[1] if len(sys.argv) > 1 else "appendix"
    extra = json.loads(sys.argv[2]) if len(sys.argv) > 2 else {}
    case = coarse(variant, extra, 60.0)
    res = Simulation(case).run(None)
    ds = res.dataset
    t, P = ds.time_of_step.values, ds.force_indenter_z.values
    names, body = list(ds.attrs["body_names"]), ds.body.values
    x0, x = ds.position.values[0], ds.position.values[-1]
    print(f"{variant} {extra}: {res.status}")
    for tt in (10, 20, 30, 40, 50, 60):
        s = np.abs(t - tt) < 2
        print(f"  t {tt} delta {0.0116 * tt:.3f} load {P[s].mean():.4f}")
    elastic = 0.0
    for k, nm in enumerate(names):
        if not nm.startswith("columns"):
            continue
        sel = body == k
        top = sel & (x0[:, 2] > x0[sel, 2].max() - 0.5)
        dz = float((x[top, 2] - x0[top, 2]).mean())
        lat = float(np.hypot(x[sel, 0] - x0[sel, 0], x[sel, 1] - x0[sel, 1]).max())
        elastic += 4.0 * case.body("columns").material.E * -dz / 7.0
        print(f"  {nm}: top dz {dz:+.3f}, largest lateral displacement {lat:.3f}")
    print(f"  elastic load of those shortenings, E A dz / L summed: {elastic:.3f}")


if __name__ == "__main__":
    main()
