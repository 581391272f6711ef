"""hertz_sphere at another indenter radius and block size than the catalogue's (shell R 10 on a
32 x 32 x 32 block): the check of 3D contact against Hertz off the catalogue. The block is
`--block` spacings on a side, the shell of radius `--radius` is centred over the block's middle
column with its apex R_contact above the top row (just touching, as the case), and the cap keeps
its lowest 6.5 spacings (as the case). Each variant is run over its loading to delta 1.02 and
measured as `sphbench report tbc` measures the case (report.tbc.analyse, hertz_error,
hertz_block_error): the relative RMS error of the load against Hertz for delta <= 1, against
the indenter's displacement and against the block's own approach, and P / P_Hertz at six depths.
Nothing is stored (the runs are made in memory).

    python benchmarks/hertz_radius.py --radius 8 --block 24 --threads 2
    python benchmarks/hertz_radius.py --radius 8 --block 24 --variants total thesis_corrected thesis
"""
from __future__ import annotations

import argparse

import numba
import numpy as np

DEPTHS = (0.1, 0.2, 0.3, 0.5, 0.75, 1.0)


def overrides(radius: float, block: int) -> dict:
    top = block - 0.5  # the block's top row (cell centres)
    c = block / 2.0 + 0.5 if block % 2 == 0 else block / 2.0  # a particle's column, as the case's 16.5
    zc = top + 1.0 + radius
    return {
        "bodies": {
            "block": {"geometry": {"shape": {"size": [float(block)] * 3}}},
            "indenter": {"geometry": {"shape": {"centre": [c, c, zc], "radius": float(radius)},
                                      "subtract": [{"kind": "box", "origin": [0.0, 0.0, zc - radius + 6.5],
                                                    "size": [2.0 * block, 2.0 * block, 2.0 * radius]}]}},
        },
        "report": {"radius": float(radius)},
        "time": {"t_end": 880.0},
        "output": {"diagnostics_every": 5},
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--radius", type=float, default=8.0)
    ap.add_argument("--block", type=int, default=24)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--variants", nargs="+", default=["total", "thesis_corrected", "thesis"])
    a = ap.parse_args()
    numba.set_num_threads(a.threads)

    from sphbench import catalogue
    from sphbench.integrate import Simulation
    from sphbench.report.tbc import analyse, hertz_block_error, hertz_error

    print(f"hertz_sphere, shell R {a.radius:g} on a {a.block}^3 block, loading to delta 1.02")
    print(f"  {'variant':18s} {'error':>7s} {'block':>7s}  P / P_Hertz at delta " + " / ".join(f"{d:g}" for d in DEPTHS)
          + "   largest speed")
    for v in a.variants:
        case = catalogue.resolve("hertz_sphere", v, overrides(a.radius, a.block))
        ds = Simulation(case).run(None).dataset
        r = analyse(ds)
        err, d, ph = hertz_error(r, case)
        err_block = hertz_block_error(ds, r, case)[0]
        k = r["_k"] + 1
        ratio = [np.interp(q, r["_d"][:k], r["_P"][:k]) / np.interp(q, d, ph) for q in DEPTHS]
        print(f"  {v:18s} {err:7.3f} {err_block:7.3f}  " + " / ".join(f"{q:.3f}" for q in ratio)
              + f"   {float(ds.max_speed.max()):.4f}")


if __name__ == "__main__":
    main()
