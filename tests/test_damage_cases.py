"""The damage cases at reduced size: the waisted bar damages first at its waist,
Grady-Kipp runs are reproducible for a seed and differ between seeds."""
import json

import numpy as np
import pytest

from sphbench.catalogue import find_case, read_toml, resolve_raw
from sphbench.integrate import Simulation
from sphbench.report import report_case
from sphbench.runner import run_case


def small_waisted(variant):
    """A.13 at 0.4 scale: bar 40 x 16, waist depth 3.54, waist h 10 (spacing 1)."""
    raw = read_toml(find_case("waisted_damage"))
    sh = raw["bodies"][0]["geometry"]["shape"]
    sh.update(length=40.0, width=16.0, depth=3.54, waist_h=10.0)
    raw["report"]["waist_x"] = 20.0
    raw["time"]["t_end"] = 250.0
    raw["output"]["frames"] = 50
    for var in raw["variants"].values():
        for side in ("left", "right"):
            if side in var.get("conditions", {}):
                var["conditions"][side]["schedule"] = [[0.0, 0.0], [80.0, 1.0]]
    return resolve_raw(raw, "waisted_damage.toml", variant)


@pytest.mark.slow
def test_small_waisted_bar_damages_first_at_the_waist(tmp_path):
    res = run_case(small_waisted("ramped"))
    assert res.status == "complete"
    _, js = report_case("waisted_damage", tmp_path / "rep")
    r = json.loads(js.read_text())
    assert r["main_variant"] == "ramped"
    assert r["first_damage_time"] is not None
    assert r["first_damage_at_waist"], (r["first_damage_x"], r["first_damage_y"])
    assert abs(r["first_damage_x"] - 20.0) <= 4.0
    assert r["damage_monotone"] and r["damage_in_range"]


def small_gk(seed):
    raw = read_toml(find_case("grady_kipp_hole"))
    raw["bodies"][0]["geometry"]["shape"]["size"] = [30.0, 30.0]
    raw["bodies"][0]["geometry"]["subtract"][0].update(centre=[15.0, 15.0], radius=4.0)
    raw["report"].update(hole_centre=[15.0, 15.0], hole_radius=4.0, plate_size=[30.0, 30.0])
    raw["time"]["t_end"] = 160.0
    raw["output"]["frames"] = 8
    raw["physics"]["damage"]["seed"] = seed
    raw.pop("variants")
    return resolve_raw(raw, "grady_kipp_hole.toml")


def test_grady_kipp_reproducible_for_a_seed():
    a = Simulation(small_gk(7))
    b = Simulation(small_gk(7))
    c = Simulation(small_gk(8))
    np.testing.assert_array_equal(a.state.extra["flaw_eps"], b.state.extra["flaw_eps"])
    assert not np.array_equal(a.state.extra["flaw_eps"][:, 0], c.state.extra["flaw_eps"][:, 0])
    # every particle holds a flaw; the weakest flaws are the Weibull law's first ones
    n = a.scene.n
    fn = a.state.extra["flaw_n"]
    assert fn.min() >= 1 and fn.sum() >= round(np.log(n) * n)


@pytest.mark.slow
def test_grady_kipp_runs_damage_monotone_and_seed_dependent():
    ra = Simulation(small_gk(1)).run(None).dataset
    rb = Simulation(small_gk(1)).run(None).dataset
    rc = Simulation(small_gk(2)).run(None).dataset
    Da, Db, Dc = (r["damage"].values for r in (ra, rb, rc))
    np.testing.assert_array_equal(Da, Db)  # bit for bit for a seed
    assert Da[-1].max() > 0.0
    assert np.all(np.diff(Da, axis=0) >= 0) and Da.min() >= 0 and Da.max() <= 1
    assert not np.array_equal(Da[-1], Dc[-1])


@pytest.mark.slow
def test_small_waisted_bar_rate_limit(tmp_path):
    """The rate-limited variant: between two frames no particle's D rises by more than
    max_rate x the time between them, and the report gives its first D >= 0.5 and
    its damage profile along the bar."""
    case = small_waisted("ramped_max_rate")
    rate = case.physics.damage.max_rate
    assert rate == 0.01
    res = run_case(case)
    assert res.status == "complete"
    import xarray as xr

    ds = xr.open_dataset(res.path)
    D, t = ds["damage"].values, ds.time.values
    rise = np.diff(D, axis=0).max(axis=1)
    assert np.all(rise <= rate * np.diff(t) * (1 + 1e-9))
    assert D[-1].max() > 0.5  # the limit delays damage; it does not stop it
    _, js = report_case("waisted_damage", tmp_path / "rep")
    r = json.loads(js.read_text())["variants"]["ramped_max_rate"]
    assert r["max_rate"] == rate
    assert r["first_damaged_time"] is not None and r["first_damaged_time"] >= r["first_damage_time"]
    prof = r["damage_profile"]
    assert len(prof["x"]) == len(prof["final"]) == len(prof["first"]) == 40  # one column per spacing
    assert max(prof["first"]) >= 0.5 and max(prof["final"]) == pytest.approx(D[-1].max())
    assert 0.0 <= r["grip_end_damage"] <= 1.0 and 0.0 <= r["waist_damage"] <= 1.0


@pytest.mark.slow
def test_grady_kipp_sensitivity_summary(monkeypatch):
    """The sensitivity summary over a small m grid: each point's seed band holds its
    mean; a smaller m lowers every flaw threshold (k V is far above 1), so it damages more."""
    from sphbench.report import damage as rd
    from sphbench.report import inputs

    pts = []
    for m in (6.375, 8.5):
        for seed in (1, 2):
            c = small_gk(seed)
            c = c.model_copy(update={"physics": c.physics.model_copy(update={
                "damage": c.physics.damage.model_copy(update={"m": m})})})
            pts.append((f"m={m},seed={seed}", Simulation(c).run(None).dataset))
    for name, ds in pts:
        ds.attrs["variant"] = f"seed_{name[-1]}"
    monkeypatch.setattr(inputs, "sweep_runs", lambda sweep: pts)
    sens = rd.sensitivity()["appendix"]
    assert sens["m"] == [6.375, 8.5] and sens["k"] == [1.4e19]
    for p in sens["points"]:
        assert p["seeds"] == 2
        assert p["damaged_fraction_min"] <= p["damaged_fraction_mean"] <= p["damaged_fraction_max"]
    lo, ref = sens["points"]
    assert lo["damaged_fraction_mean"] > ref["damaged_fraction_mean"]
    assert sens["m_span"] == pytest.approx(lo["damaged_fraction_mean"] - ref["damaged_fraction_mean"])
    assert sens["k_span"] is None and sens["k_reading"] is None  # one k only
    assert set(sens["_maps"]) == {(6.375, 1.4e19), (8.5, 1.4e19)}
