"""The 2 x 2 x 80 column of A.15 alone (catalogue/tbc_column.toml), bent or buckled, against beam theory: E I_eff / E I.

    python benchmarks/column_bending.py quadratic          # bending, recommended scheme
    python benchmarks/column_bending.py thesis             # bending, thesis scheme
    python benchmarks/column_bending.py buckle_quadratic   # axial load, Southwell critical load
    python benchmarks/column_bending.py quadratic --set physics.quadratic.cell_quadrature=false

Runs the variant (threads from NUMBA_NUM_THREADS) and prints the analysis of
sphbench/report/buckling_column.py as one JSON line.
"""
import argparse
import json
import time

from sphbench.catalogue import resolve
from sphbench.catalogue import parse_set
from sphbench.integrate import Simulation
from sphbench.report.buckling_column import analyse_column

ap = argparse.ArgumentParser()
ap.add_argument("variant")
ap.add_argument("--set", nargs="*", default=[])
a = ap.parse_args()
case = resolve("tbc_column", a.variant, parse_set(a.set) if a.set else None)
t0 = time.time()
r = Simulation(case).run(None)
res = analyse_column(r.dataset, case)
print(json.dumps({"variant": a.variant, "set": a.set, "status": r.status, "wall": time.time() - t0,
                  **{k: v for k, v in res.items() if not k.startswith("_")}}))
