"""The A.15 column alone (catalogue/tbc_column.toml, report/buckling_column.py): the case's loads from their generator, and a short 2 x 2 column bent by both schemes against beam theory."""
import pytest

from sphbench.catalogue import resolve
from sphbench.integrate import Simulation
from sphbench.report.buckling_column import analyse_column, bending_overrides, column_of
from sphbench.sweep import _nest

pytestmark = pytest.mark.usefixtures("one_thread")


def test_catalogue_column_is_the_generated_bending_test():
    """The case's tip force, ramp, end and damping are bending_overrides(80): F gives an
    Euler-Bernoulli tip deflection of 1% of t at L_b = 75.5 with I = b t^3 / 12 = 4/3."""
    case = resolve("tbc_column", "quadratic")
    col = column_of(case)
    assert (col["b"], col["t"], col["L"], col["c"], col["L_b"]) == (2.0, 2.0, 74.0, 3.0, 75.5)
    ov = bending_overrides(80.0)
    assert list(case.conditions[1].force) == ov["conditions.1.force"]
    assert case.conditions[1].ramp_time == ov["conditions.1.ramp_time"]
    assert case.time.t_end == ov["time.t_end"] and case.physics.damping.rate == ov["physics.damping"]["rate"]
    F = ov["conditions.1.force"][0]
    assert F * 75.5**3 / (3.0 * 4.0 / 3.0) == pytest.approx(0.02, rel=1e-5)
    assert resolve("tbc_column", "buckle").conditions[1].force[2] == pytest.approx(
        -3.14159265**2 * (4.0 / 3.0) / (4 * 75.5**2), rel=1e-5)


@pytest.mark.slow  # compiles two 3D steps: minutes on a loaded machine
def test_short_column_bending_stiffness_by_scheme():
    """A 2 x 2 x 24 column (L_b = 19.5) bent by a tip load to rest. The recommended scheme
    is within 15% of E I: 1.10, because with two particles across the fit cannot hold the
    lateral contraction's variation across the section (x^2), which stiffens bending
    towards E / (1 - nu^2) = 1.099 (docs/BENDING.md). The thesis scheme is shear-locked:
    its uncorrected gradient reads a rotation of the 2-particle section as shear, 4.8
    times E I here (66 times at the full length 80)."""
    out = {}
    for v in ("quadratic", "thesis"):
        case = resolve("tbc_column", v, _nest(bending_overrides(24.0)))
        r = Simulation(case).run(None)
        assert r.status == "complete"
        res = analyse_column(r.dataset, case)
        assert res["tip_deflection_drift_last_10pct"] < 1e-4  # at rest
        out[v] = res["stiffness_ratio"]
    assert 0.9 < out["quadratic"] < 1.15
    assert out["thesis"] > 3.0
