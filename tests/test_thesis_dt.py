"""The thesis's time step: the thesis_dt variants step at a fixed dt = 1 (docs/PHYSICS.md section 2.9)."""
import numpy as np
import pytest

from sphbench.api import run
from sphbench.catalogue import resolve, spec_dict


def _without_time(case) -> dict:
    d = spec_dict(case)
    d.pop("time")
    d.pop("variant", None)
    return d


def test_thesis_dt_variants_change_the_step_only():
    for name, ref in (("plate_hole", "appendix"), ("penalty_bounce", "penalty"), ("tbc", "appendix")):
        c, r = resolve(name, "thesis_dt"), resolve(name, ref)
        assert c.time.dt == 1.0 and r.time.dt is None
        assert _without_time(c) == _without_time(r), name


def test_thesis_step_is_courant_077_and_accepted():
    # the Appendix's c = 1.16 "particles/timestep" with dt = 1 on h = 1.5: c dt / h = 0.77
    for name in ("plate_hole", "penalty_bounce", "tbc"):
        c = resolve(name, "thesis_dt")
        assert round(c.max_sound_speed(), 2) == 1.16
        assert round(c.max_sound_speed() * c.time.dt / c.h, 2) == 0.77
        assert c.time.dt < c.stable_dt()


def test_fixed_dt_run_takes_unit_steps():
    ds = run("penalty_bounce", "thesis_dt", set=["time.t_end=12", "output.frames=3"], save=False)
    assert ds.attrs["status"] == "complete"
    assert int(ds.attrs["steps"]) == 12
    assert np.all(ds.dt.values == 1.0)


def test_stiffness_page_leaves_out_a_fixed_step_variant():
    from sphbench.report.contact_figures import penalty_stiffness_page

    def r(k, dt=None):
        return {"mode": "contact", "momentum_drift": None, "xsph": 0.5, "stiffness": k, "R_contact": 1.0,
                "restitution": 0.9, "min_gap": 0.7, "contact_time": 100.0, "dt_fixed": dt}

    res = {"penalty": r(0.3), "penalty_k1": r(1.0), "thesis_dt": r(0.3, 1.0)}
    fig = penalty_stiffness_page(res)
    assert list(fig.axes[0].lines[0].get_xdata()) == [0.3, 1.0]
    # with the fixed-step variant as the only other contact run there is no series to draw
    assert penalty_stiffness_page({"penalty": r(0.3), "thesis_dt": r(0.3, 1.0)}) is None


@pytest.mark.slow
def test_thesis_step_changes_the_bounce_by_under_two_per_cent():
    """docs/RESULTS.md ("The thesis's time step"): the A.6 figures at dt = 1 against cfl 0.3."""
    from sphbench.report.contact_analysis import analyse_bounce

    a, b = (analyse_bounce(run("penalty_bounce", v, save=False, threads=1)) for v in ("penalty", "thesis_dt"))
    assert b["dt_fixed"] == 1.0 and a["dt_fixed"] is None
    assert b["steps"] < a["steps"] / 2.5
    for key in ("restitution", "min_gap", "contact_time", "peak_force"):
        assert b[key] == pytest.approx(a[key], rel=0.02), key


@pytest.mark.slow
def test_thesis_courant_on_a_coarse_plate_changes_its_profile_under_two_per_cent():
    """The A.1 plate at spacing 2 (h = 3) with dt = 2: the thesis's Courant number 0.77."""
    from sphbench.report.plate_hole import analyse

    small = {"spacing": 2.0, "output": {"frames": 20}}
    a = analyse(run("plate_hole", "appendix", overrides=small, save=False, threads=1))
    b = analyse(run("plate_hole", "thesis_dt", overrides={**small, "time": {"dt": 2.0}}, save=False, threads=1))
    for key in ("profile_rms_error_fem", "surface_ratio", "sigma_inf"):
        assert b[key] == pytest.approx(a[key], rel=0.02), key
