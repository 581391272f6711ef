"""Static bending test of the A.14 strut (a point of catalogue/sweeps/bending.toml) under another scheme: its effective thickness t_eff / t.

    python benchmarks/strut_bending.py bend_t4_L42 quadratic   # or quadratic_cell, total, thesis

quadratic_cell: the quadratic form with physics.quadratic.cell_quadrature (each particle's
strain energy integrated over its cell with the fit's strain gradient, docs/BENDING.md).
"""
import sys, json, time

from sphbench.sweep import expand
from sphbench.integrate import Simulation
from sphbench.spec import ClampCondition
from sphbench.report.buckling_analysis import analyse_bending, strut_of
point = sys.argv[1]; scheme = sys.argv[2]
sets = {"quadratic": ["physics.formulation=\"total\"", "physics.quadratic={}", "physics.artificial_stress=false", "physics.xsph=false"],
        "quadratic_cell": ["physics.formulation=\"total\"", "physics.quadratic={cell_quadrature=true}",
                           "physics.artificial_stress=false", "physics.xsph=false"],
        "total": ["physics.formulation=\"total\"", "physics.artificial_stress=false", "physics.xsph=false"],
        "thesis": []}[scheme]
_, pts = expand("bending", sets)
p = [q for q in pts if q.name == point][0]
case = p.case
if scheme.startswith("quadratic"):  # the clamp rows as a clamp condition (the fit sees them on the clamp face)
    c0 = case.conditions[0]
    conds = [ClampCondition(kind="clamp", name=c0.name, body=c0.body, select=c0.select)] + list(case.conditions[1:])
    case = case.model_copy(update={"conditions": conds})
t0 = time.time()
r = Simulation(case).run(None)
res = analyse_bending(r.dataset, case, strut_of(case))
print(json.dumps({"point": point, "scheme": scheme, "status": r.status, "t_eff_ratio": res["t_eff_ratio"],
                  "drift": res["tip_deflection_drift_last_10pct"], "wall": time.time() - t0}))
