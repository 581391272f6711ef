"""The collision, rotation and ring reports (issue 4) on tiny runs: their measures
and the JSON keys the issue names (a contract)."""
import json
import math

import numpy as np
import pytest

from sphbench.catalogue import resolve_raw
from sphbench.integrate import Simulation
from sphbench.report import collisions, rings, rotation


def _disc(R, name, centre, velocity=None, spin=0.0, mass=None):
    b = {"name": name, "spin": spin, "geometry": {"lattice_offset": [0.0, 0.0], "shape": {
        "kind": "disc", "centre": list(centre), "radius": R, "closed": False}}}
    if velocity:
        b["velocity"] = list(velocity)
    if mass:
        b["particle_mass"] = mass
        b["material"] = {"rho": mass}
    return b


@pytest.fixture(scope="module")
def pair_ds():
    raw = {"name": "linear_momentum", "bodies": [_disc(4.0, "A", (-5.0, 0.0), velocity=[0.05, 0.0]),
                                                 _disc(4.0, "B", (6.0, 0.0), mass=0.5)],
           "interactions": [{"bodies": ["A", "B"], "mode": "kernel"}],
           "physics": {"xsph": {"eps": 0.5}, "artificial_stress": {"n": 6, "eps": 0.3, "pairs": "all"}},
           "time": {"t_end": 300.0}, "output": {"frames": 30}, "report": {"sound_speed": 1.16}}
    return Simulation(resolve_raw(raw, "test")).run(None).dataset


@pytest.fixture(scope="module")
def spin_ds():
    raw = {"name": "angular_momentum", "variant": "tiny", "bodies": [_disc(5.0, "ball", (0.0, 0.0), spin=0.02)],
           "physics": {"gradient_correction": True},
           "time": {"t_end": 1.1 * 2 * math.pi / 0.02}, "output": {"frames": 60}}
    return Simulation(resolve_raw(raw, "test")).run(None).dataset


def test_collision_measures(pair_ds):
    (r,) = collisions.analyse(pair_ds)
    assert r["mass_ratio"] == pytest.approx(2.0)
    assert r["u_over_c"] == pytest.approx(0.05 / 1.16)
    assert r["momentum_total"] == pytest.approx(1.0, abs=1e-12)
    assert r["momentum_A"] + r["momentum_B"] == pytest.approx(1.0, abs=1e-12)
    assert r["elastic_A"] == pytest.approx(1 / 3) and r["elastic_B"] == pytest.approx(2 / 3)
    assert r["momentum_drift"] < 1e-12
    # the balls met (B moves) and the outcome is one of the four, consistent with separated
    assert r["momentum_B"] > 0.2
    assert r["outcome"] in ("separated", "in contact", "ripped apart", "unstable")
    assert r["separated"] == (r["outcome"] == "separated")
    if r["separated"]:
        assert r["min_gap_end"] > 3.0 and r["fragments_A"] == r["fragments_B"] == 1


def test_collision_report_json_contract(pair_ds, tmp_path, monkeypatch):
    monkeypatch.setattr(collisions, "_specified", lambda name: [])
    monkeypatch.setattr(collisions, "reported", lambda cases: {"h": pair_ds})
    pdf, js = collisions.report("linear_momentum", tmp_path)
    d = json.loads(js.read_text())
    assert pdf.exists()
    assert d["max_momentum_drift"] < 1e-12
    assert isinstance(d["separated"], dict) and len(d["separated"]) == 1
    assert all(isinstance(v, bool) for v in d["separated"].values())


def test_rotation_measures_and_json(spin_ds, tmp_path, monkeypatch):
    r = rotation.analyse(spin_ds)
    assert r["turn_completed"]
    assert r["time_one_turn"] == pytest.approx(2 * math.pi / 0.02, rel=0.05)
    assert r["l_retained_one_turn"] == pytest.approx(1.0, abs=1e-3)
    assert r["angle_at_l_below"] is None
    monkeypatch.setattr(rotation, "_latest_by_variant", lambda name: {"tiny": spin_ds})
    pdf, js = rotation.report("angular_momentum", tmp_path)
    d = json.loads(js.read_text())
    assert d["l_retained_one_turn"]["tiny"] == pytest.approx(r["l_retained_one_turn"])


def test_rotation_reports_the_angle_where_L_was_lost(tmp_path):
    raw = {"name": "angular_momentum", "bodies": [_disc(5.0, "ball", (0.0, 0.0), spin=0.02)],
           "physics": {"artificial_stress": {"n": 6, "eps": 0.3, "pairs": "all"}},
           "time": {"t_end": 1.1 * 2 * math.pi / 0.02}, "output": {"frames": 60}}
    ds = Simulation(resolve_raw(raw, "test")).run(None).dataset
    r = rotation.analyse(ds)
    assert r["angle_at_l_below"] is not None and 0 < r["angle_at_l_below"] < 360
    k = np.searchsorted(r["_series"]["ts"], r["time_at_l_below"])
    assert r["_series"]["L"][k] < 0.9 <= r["_series"]["L"][k - 1]


def test_rings_fracture_json(tmp_path, monkeypatch):
    def ring(name, cx, vx):
        return {"name": name, "velocity": [vx, 0.0], "geometry": {"lattice_offset": [0.0, 0.25], "shape": {
            "kind": "ring", "centre": [cx, 0.0], "outer": 8.0, "inner": 5.0}}}
    raw = {"name": "rubber_rings", "variant": "tiny", "bodies": [ring("A", -8.0, 0.1), ring("B", 9.0, -0.1)],
           "interactions": [{"bodies": ["A", "B"], "mode": "kernel"}], "physics": {"xsph": {"eps": 0.5}},
           "time": {"t_end": 60.0}, "output": {"frames": 12}}
    ds = Simulation(resolve_raw(raw, "test")).run(None).dataset
    r = rings.analyse(ds)
    assert r["initial_pairs"] > 0 and r["fracture_measure"] >= 0
    assert r["fractured"] == (r["fracture_measure"] > 0)
    monkeypatch.setattr(rings, "catalogue_runs", lambda name: {"tiny": ds})
    monkeypatch.setattr(rings, "sweep_cases", lambda name: [])
    pdf, js = rings.report("rubber_rings", tmp_path)
    d = json.loads(js.read_text())
    assert d["fracture_measure"]["tiny"] == r["fracture_measure"]
    assert d["fractured"]["tiny"] == r["fractured"]
