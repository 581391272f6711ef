"""Contact cases end to end (issue 3): the accuracy targets on the catalogue's own
cases, and the reports' JSON contract. Marked slow: a few seconds each on one
thread (plus a first compilation of each term set)."""
import json

import numpy as np
import pytest

from sphbench.catalogue import resolve
from sphbench.report import report_case
from sphbench.runner import run_case


pytestmark = pytest.mark.usefixtures("one_thread")


@pytest.mark.slow
def test_penalty_bounce_restitution_and_nothing_left_behind(tmp_path):
    from sphbench.report.contact_analysis import analyse_bounce

    out = {}
    for v in ("penalty", "penalty_k1", "free_wall"):
        res = run_case(resolve("penalty_bounce", v))
        assert res.status == "complete"
        out[v] = analyse_bounce(res.dataset)
    # the penalty contact never holds on to the ball: it comes back whole
    for v in out:
        assert out[v]["particles_left_behind"] == 0 and out[v]["separated"], v
    # the default contact (k = 0.3 E) bounces at >= 0.9 (the target) and lets
    # the particles come to no less than 0.7 of R_contact; with k = E the ball's flat
    # lattice facets are stopped abruptly and the energy left in its vibrations is
    # lost to the artificial viscosity: restitution 0.87, closest approach 0.97
    assert out["penalty"]["restitution"] >= 0.9
    assert out["penalty"]["min_gap"] > 0.7
    assert 0.85 < out["penalty_k1"]["restitution"] < out["penalty"]["restitution"]
    assert out["penalty_k1"]["min_gap"] > 0.9
    # two free bodies in contact: total linear momentum kept to round-off
    assert out["free_wall"]["momentum_drift"] < 1e-10


@pytest.mark.slow
def test_sliding_block_decelerates_at_mu_g():
    from sphbench.report.contact_analysis import analyse_slide

    res = run_case(resolve("sliding_block", overrides={"interactions": {"0": {"mu": 0.4}}}))
    r = analyse_slide(res.dataset)
    assert r["sliding_steps"] > 500
    assert r["deceleration_over_mu_g"] == pytest.approx(1.0, abs=0.15)
    assert r["final_velocity_normalised"] == pytest.approx(0.0, abs=0.02)


@pytest.mark.slow
def test_friction_ball_with_no_surface_interaction_falls_through(tmp_path):
    # Fig 4.10's last panel: mode none, the ball feels only gravity
    res = run_case(resolve("friction", "no_interaction"))
    assert res.status == "complete"
    assert np.abs(res.dataset["force_surface_y"].values).max() == 0.0
    pdf, js = report_case("friction", tmp_path)
    assert pdf.stat().st_size > 1000
    data = json.loads(js.read_text())
    run = data["no_interaction"]["no_interaction"]
    assert run["below_surface"] and run["t_end"] == 100.0
    # nothing acts along x: the ball keeps its initial speed
    assert run["mean_velocity_normalised"] == pytest.approx(1.0, abs=1e-9)
    # it is not a kernel-only run, and no contact series holds it
    assert data["kernel_only"] == {} and data["mu"] == [] and data["resolved_slide"]["mu"] == []


@pytest.mark.slow
@pytest.mark.parametrize("case, variant, t_end, keys", [
    ("penalty_bounce", "penalty", 150.0, ["restitution", "particles_left_behind"]),
    ("wall_bounce", "xsph", 60.0, ["restitution"]),
    ("friction", "long_slide", 60.0, ["mu", "mean_velocity_normalised", "rolling_onset_ratio"]),
    ("rolling", "long_mu0.6", 60.0, ["mu", "rolling_onset_ratio"]),
    ("sliding_block", None, 60.0, ["mu", "deceleration_over_mu_g"]),
])
def test_reports_write_the_named_keys(tmp_path, case, variant, t_end, keys):
    c = resolve(case, variant, {"time": {"t_end": t_end}, "output": {"frames": 20}})
    run_case(c)
    pdf, js = report_case(case, tmp_path)
    assert pdf.stat().st_size > 1000
    data = json.loads(js.read_text())
    for k in keys:
        assert k in data, k
    if case == "wall_bounce":
        assert set(data["restitution"]) == {"xsph"}
    if case in ("friction", "rolling"):
        # the top-level lists are the Appendix-value runs; a resolved slide goes under
        # resolved_slide
        assert data["mu"] == [] and data["resolved_slide"]["mu"] == [0.6]
        assert len(data["resolved_slide"]["rolling_onset_ratio"]) == 1
    if case == "sliding_block":
        assert data["mu"] == [0.4]
    if case == "sliding_block":
        assert len(data["deceleration_over_mu_g"]) == 1
