"""Short struts that buckle (issue 6), at coarse tolerances: the light form runs two
small struts with a fast ramp (10 lateral periods to the Euler load, which reads
critical loads up to ~15% high, see the rate check); the slow form checks that the
sweep's 20-period ramp is quasi-static on an Appendix strut."""
import json
import math

import numpy as np
import pytest

from sphbench import store
from sphbench.catalogue import resolve
from sphbench.integrate import Simulation
from sphbench import authoring as A
from sphbench.report import buckling_analysis as B
from sphbench.report import report_case
from sphbench.sweep import _nest


def _run(L, end, periods=10.0, frames=200, variant=None):
    case = resolve("buckling", variant, overrides=_nest(A.point_overrides(L, end, periods=periods, frames=frames)))
    res = Simulation(case).run(None)
    assert res.status == "complete"
    return res.dataset


@pytest.fixture(scope="module")
def small_struts():
    return {"fixed-free": _run(24, "fixed-free"), "fixed-fixed": _run(32, "fixed-fixed")}


def test_small_struts_buckle(small_struts):
    ks = {}
    for end, ds in small_struts.items():
        r = B.analyse(ds)
        # it buckled: the lateral displacement grew from 0.1% of t to beyond half of t
        assert np.max(np.abs(r["_lateral"])) > 0.5 * r["t"]
        # the rule found a critical load well below Euler's for the nominal strut
        assert r["rule_converged"] and r["southwell_r2"] > 0.95
        assert 0.3 < r["P_cr_over_euler"] < 0.7
        ks[end] = np.sqrt(r["P_cr_over_euler"])
        if end == "fixed-free":
            assert r["mode_shape_rms_error_5pct"] < 0.1
    # both end conditions see about the same effective thickness (alpha 1/4 vs 4 apart)
    assert abs(ks["fixed-free"] / ks["fixed-fixed"] - 1) < 0.2


def test_report_end_to_end(small_struts, tmp_path, monkeypatch):
    from sphbench.report import buckling
    from sphbench.runs import case_of

    for end, ds in small_struts.items():
        store.write(ds, store.run_dir("buckling", f"test-{end}") / "run.nc")
    # the report reads the runs of the specs it is given: here the two small struts'
    monkeypatch.setattr(buckling, "specified_cases", lambda name, sweeps=True: [case_of(ds) for ds in
                                                                                 small_struts.values()])
    pdf, js = report_case("buckling", tmp_path / "reports")
    out = json.loads(js.read_text())
    for key in ("t_eff_ratio", "fit_r2", "critical_load_error_fitted", "critical_load_error_raw",
                "mode_shape_rms_error", "elastica_shape_error", "t_eff_ratio_t8"):
        assert key in out
    # one point per end condition: the per-end inverse-square fits need two, so no R^2
    assert out["fit_r2"] is None
    assert 0.5 < out["t_eff_ratio"] < 0.9
    # k fitted through both points: each within 20% of it
    assert out["critical_load_error_fitted"] < 0.2 < out["critical_load_error_raw"]
    assert pdf.stat().st_size > 10_000


def test_recommended_scheme_strut_in_the_report(small_struts, tmp_path, monkeypatch):
    """The buckling variant ``quadratic`` (total form, quadratic fit with cell quadrature)
    on the small fixed-free strut: the report keeps the thesis scheme's keys from the
    thesis runs and gives the recommended scheme's under recommended_scheme. Its critical
    load is well above the thesis scheme's: its bending test gives (t_eff / t)^2 = 0.89
    with the bending length L + 1.5 (docs/BENDING.md), 0.79 with L, and the 10-period ramp
    reads up to 15% high."""
    from sphbench.report import buckling
    from sphbench.runs import case_of

    q = _run(24, "fixed-free", variant="quadratic")
    rq = B.analyse(q)
    assert rq["scheme"] == "quadratic_cell" and rq["rule_converged"]
    rt = B.analyse(small_struts["fixed-free"])
    assert rt["scheme"] == "thesis"
    assert 0.75 < rq["P_cr_over_euler"] < 1.0 and rq["P_cr_over_euler"] > 1.3 * rt["P_cr_over_euler"]
    runs = dict(small_struts, quadratic=q)
    for key, ds in runs.items():
        store.write(ds, store.run_dir("buckling", f"test-{key}") / "run.nc")
    monkeypatch.setattr(buckling, "specified_cases", lambda name, sweeps=True: [case_of(ds) for ds in runs.values()])
    out = json.loads(report_case("buckling", tmp_path / "reports")[1].read_text())
    # the thesis keys hold the two thesis struts only
    assert sorted(p["P_cr_over_euler"] for p in out["points"]) == pytest.approx(
        sorted(B.analyse(ds)["P_cr_over_euler"] for ds in small_struts.values()))
    rec = out["recommended_scheme"]
    assert rec["scheme"] == "quadratic_cell" and rec["points_run"] == ["ff_L24"]
    assert rec["t_eff_ratio_per_point"]["ff_L24"] == pytest.approx(math.sqrt(rq["P_cr_over_euler"]))
    assert rec["critical_load_error_raw"] == pytest.approx(abs(rq["P_cr_over_euler"] - 1))


@pytest.mark.slow
def test_sweep_ramp_is_quasi_static():
    # L = 42 fixed-free (an Appendix strut, 192 particles): the 20-period ramp of the sweep
    # and a 40-period one give the same critical load to within 2%
    r20 = B.analyse(_run(42, "fixed-free", periods=20.0, frames=400))
    r40 = B.analyse(_run(42, "fixed-free", periods=40.0, frames=400))
    assert r20["rule_converged"] and r40["rule_converged"]
    assert abs(r20["P_cr"] / r40["P_cr"] - 1) < 0.02
    assert 0.35 < r20["P_cr_over_euler"] < 0.6
