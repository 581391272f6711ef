"""A tiny indentation that loads and unloads (the A.9 case, shrunk), and the
velocity schedule that drives it."""
import math

import numpy as np
import pytest

from sphbench import store
from sphbench.catalogue import find_case, read_toml, resolve_raw
from sphbench.integrate import Simulation
from sphbench.physics.schedule import displacement, factor
from sphbench.report import report_case

V = 1e-3  # faster than the Appendix's 1e-4 (still 1e-3 of the sound speed)
TURN = 600.0  # down 0.6 spacings, then back


def tiny(variant, v=V, turn=TURN, **over):
    """The catalogue case on a 12 x 6 block with a 9-particle indenter (rows 1, 3, 5),
    driven down at v for ``turn`` time units and back for 1.5 turn."""
    raw = read_toml(find_case("indentation"))
    raw["bodies"][0]["geometry"]["shape"]["size"] = [12.0, 6.0]
    raw["bodies"][1]["geometry"]["shape"]["vertices"] = [[6.0, 6.0], [9.0, 9.0], [3.0, 9.0]]
    raw["conditions"][0]["velocity"] = [0.0, -v]
    raw["conditions"][0]["schedule"] = [[0.0, 1.0], [turn, 1.0], [turn, -1.0], [2.5 * turn, -1.0]]
    raw["time"]["t_end"] = 2.5 * turn
    raw["output"]["frames"] = 12
    raw["output"]["diagnostics_every"] = 1
    raw["report"]["apex_x"] = 6.0
    for k, v in over.items():
        raw[k] = v
    return resolve_raw(raw, "indentation.toml", variant)


def test_schedule_factor_and_displacement():
    s = [[0.0, 1.0], [10.0, 1.0], [10.0, -1.0], [20.0, -1.0]]
    assert factor(s, 5.0) == 1.0 and factor(s, 10.0) == -1.0 and factor(s, 25.0) == -1.0
    ramp = [[0.0, 0.0], [4.0, 1.0]]
    assert factor(ramp, 1.0) == pytest.approx(0.25)
    np.testing.assert_allclose(displacement(s, -2.0, [5.0, 10.0, 15.0, 20.0, 30.0]), [-10.0, -20.0, -10.0, 0.0, 20.0])
    np.testing.assert_allclose(displacement(ramp, 1.0, [2.0, 4.0, 6.0]), [0.5, 2.0, 4.0])


def test_tiny_indenter_geometry():
    c = tiny("elastic_kernel")
    sim = Simulation(c)
    sc = sim.scene
    ind = sc.x[sc.body == 1]
    assert len(ind) == 9  # rows 1, 3, 5
    assert ind[:, 1].min() == pytest.approx(6.5)  # apex one spacing above the top row (5.5)
    # the prescribed speed starts at the schedule's value
    np.testing.assert_allclose(sc.vpres[sc.body == 1], [[0.0, -V]] * 9)


def test_schedule_moves_the_indenter_down_and_back():
    c = tiny("elastic_kernel")
    res = Simulation(c).run(None)
    ds = res.dataset
    ind = ds.body.values == 1
    y = ds.position.values[:, ind, 1].mean(axis=1)
    expect = y[0] + displacement(c.conditions[0].schedule, -V, ds.time.values)
    np.testing.assert_allclose(y, expect, atol=1e-9)  # exact, the turn inside a step included
    assert np.any(np.diff(y) > 0) and np.any(np.diff(y) < 0)


def test_tiny_plastic_indentation_loads_and_unloads(tmp_path, monkeypatch):
    from sphbench.runner import run_case

    c = tiny("plastic_kernel")
    res = run_case(c)
    assert res.status == "complete"
    pdf, js = report_case("indentation", tmp_path / "rep")
    import json

    r = json.loads(js.read_text())["plastic_kernel"]
    assert r["peak_load"] > 0
    assert r["peak_depth"] == pytest.approx(V * TURN, abs=V * 0.5)  # within a step (dt < 0.5)
    # the load rises while the indenter goes down
    ds = store.read(res.path)
    load = ds["force_indenter_y"].values
    q = np.flatnonzero(ds["time_of_step"].values < TURN)
    assert 0 < load[q[len(q) // 4]] < load[q[len(q) // 2]] < load[q[-1]]
    # radial return holds on every particle of every frame (von Mises with sigma_zz)
    assert r["max_von_mises_over_yield"] <= 1.0 + 1e-6
    assert r["max_von_mises_over_yield"] > 0.99  # and the block did yield
    assert r["plastic_particles"] > 0 and r["plastic_dissipation"] > 0
    # the cycle dissipates: the area between the curves is positive
    assert r["plastic_work"] > 0
    assert r["plastic_work"] > r["plastic_dissipation"] * 0.5


@pytest.mark.parametrize("variant", ["elastic", "elastic_corrected", "plastic"])
def test_tiny_contact_indentation_unloads(variant, tmp_path):
    """Penalty contact (issue 3) at the Appendix's speed: the indenter leaves the
    block by full withdrawal; the plastic block keeps a dent.

    The 9-particle indenter (rows of 1, 3, 5) is a body one to five particles across: its
    apex carries the normals of its two faces (+-48 degrees from straight down), as the
    Appendix-size indenter's does (docs/PHYSICS.md section 3). Before, every particle kept
    its own normal, the apex's straight down; the elastic block's two particles under it
    then closed up during the withdrawal and stayed in the apex's zone (44% of the peak
    load left at depth 0: this test failed for `elastic`). Now it unloads (1.6% left,
    measured). The plastic block is pressed to a depth of 1.0 (to 0.6 the two top particles
    either side of the apex are parted sideways, by 0.43 each, and hardly lowered: a dent of
    0.04, below the lattice's resolution); it keeps a dent of 1.03 (measured)."""
    import json

    from sphbench.runner import run_case

    turn = 10000.0 if variant == "plastic" else 6000.0
    res = run_case(tiny(variant, v=1e-4, turn=turn))
    assert res.status == "complete"
    _, js = report_case("indentation", tmp_path / "rep")
    r = json.loads(js.read_text())[variant]
    assert r["contact"] == "contact"
    assert r["peak_load"] > 0
    assert abs(r["residual_load_ratio"]) <= 0.02  # no residual contact at full withdrawal
    assert r["final_load"] == 0.0  # and none after it
    if variant == "elastic_corrected":
        assert abs(r["residual_depth"]) < 0.05  # and springs back: no dent
    if variant == "plastic":
        assert r["max_von_mises_over_yield"] <= 1.0 + 1e-6
        assert r["residual_depth"] > 0.5  # a permanent dent (1.03 of a 1.0 indentation)
        assert r["plastic_work"] > 0 and r["plastic_dissipation"] > 0


def test_hertz_line_load_inverts_the_half_width():
    from sphbench.reference.analytic import hertz_cylinder_half_width
    from sphbench.report.indentation_hertz import hertz_line_load

    # P = pi a^2 E* / (4 R): a = 2, R = 10, E* = 1.1 gives 0.34558 (by hand: pi * 4 * 1.1 / 40)
    assert hertz_line_load(2.0, 10.0, 1.1) == pytest.approx(math.pi * 4.0 * 1.1 / 40.0, rel=1e-14)
    assert hertz_cylinder_half_width(hertz_line_load(2.0, 10.0, 1.1), 10.0, 1.1) == pytest.approx(2.0, rel=1e-14)


def tiny_round(v=1e-3, turn=600.0):
    """The round indenter on a 12 x 6 block: the lower arc of a shell R 4 over x = 6.5."""
    raw = read_toml(find_case("indentation_round"))
    raw["bodies"][0]["geometry"]["shape"]["size"] = [13.0, 6.0]
    raw["bodies"][1]["geometry"]["shape"].update(centre=[6.5, 10.5], radius=4.0)
    raw["bodies"][1]["geometry"]["subtract"][0].update(origin=[0.0, 9.0])
    raw["conditions"][0]["velocity"] = [0.0, -v]
    raw["conditions"][0]["schedule"] = [[0.0, 1.0], [turn, 1.0], [turn, -1.0], [2.0 * turn, -1.0]]
    raw["time"]["t_end"] = 2.0 * turn
    raw["output"]["frames"] = 12
    raw["output"]["diagnostics_every"] = 1
    return resolve_raw(raw, "indentation_round.toml", "thesis")


@pytest.mark.slow
def test_round_indenter_page_and_key(tmp_path):
    import json

    from sphbench.runner import run_case

    case = tiny_round()
    sc = Simulation(case).scene
    ind = sc.x[sc.body == 1]
    # the shell's lowest point R_contact above the block's top particle under it, the
    # points near the apex over the block's columns
    assert ind[:, 1].min() == pytest.approx(6.5)
    low = ind[ind[:, 1] < 7.5]
    np.testing.assert_allclose(np.mod(low[:, 0] - 0.5, 1.0), 0.0, atol=1e-9)
    res = run_case(case)
    assert res.status == "complete"
    _, js = report_case("indentation", tmp_path / "rep")
    out = json.loads(js.read_text())
    r = out["round_indenter"]
    assert r["frames_compared"] >= 3 and r["peak_load"] > 0
    # the penalty forces the half-width is measured from add up to the load
    assert r["contact_force_sum_over_load"] == pytest.approx(1.0, abs=0.1)
    assert r["peak_depth"] == pytest.approx(0.6, abs=1e-6)
    # the key is the relative RMS of the load against Hertz's at the measured half-width
    assert math.isfinite(out["round_indenter_error"]) and out["round_indenter_error"] >= 0.0
    assert r["hertz_load_at_that_width"] == pytest.approx(
        math.pi * r["contact_half_width_at_peak_depth"] ** 2 * r["E_star"] / (4.0 * r["radius"]))
