"""Static bending test of the A.14 strut (a point of catalogue/sweeps/bending.toml) under another scheme: its effective thickness t_eff / t.

    python benchmarks/strut_bending.py bend_t4_L42 quadratic   # or quadratic_cell, total, thesis

quadratic_cell: the quadratic form with physics.quadratic.cell_quadrature (each particle's
strain energy integrated over its cell with the fit's strain gradient, docs/BENDING.md).

    python benchmarks/strut_bending.py --fem   # the plane-strain continuum, same clamp and load

--fem: the same test on the continuum (scikit-fem, 8-node quadrilaterals, 2, 4 and 8 per
unit length): the strut t x (L + 3) with its face s = 0 fully clamped (the SPH clamp face)
and the force spread over the top 3 length units, its mean lateral displacement there read
through the same Timoshenko formula (report/buckling_analysis.analyse_bending).
"""
import sys, json, time, math

import numpy as np


def fem_t_eff(L, t=4.0, c=3.0, per=4, E=1.0, nu=0.3):
    from skfem import Basis, ElementQuad2, ElementVector, LinearForm, MeshQuad, asm, condense, solve
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    H = L + c
    m = MeshQuad.init_tensor(np.linspace(0, t, int(per * t) + 1), np.linspace(0, H, int(per * H) + 1))
    ib = Basis(m, ElementVector(ElementQuad2()), intorder=4)
    K = asm(linear_elasticity(*lame_parameters(E, nu)), ib)  # plane strain
    load = LinearForm(lambda v, w: (w.x[1] > L) * v[0] / (t * c))  # total force 1 over the top c
    u = solve(*condense(K, asm(load, ib), D=ib.get_dofs(lambda x: np.isclose(x[1], 0.0)).all()))
    d = asm(load, ib) @ u  # the mean lateral displacement over the loaded part
    Lb = L + 0.5 * c
    Ep, I, G = E / (1 - nu**2), t**3 / 12, E / (2 * (1 + nu))
    return math.sqrt(Lb**3 / (3 * Ep * I * (d - Lb / (5 / 6 * G * t))))


if sys.argv[1:] == ["--fem"]:
    for per in (2, 4, 8):
        print(json.dumps({"elements_per_length": per, "t_eff_ratio_L42": fem_t_eff(42, per=per),
                          "t_eff_ratio_L24": fem_t_eff(24, per=per)}))
    sys.exit(0)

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
