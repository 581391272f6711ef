"""The stability suite (issue 4): the fracture measure on a hand-made split, each
verdict on a tiny instance, and an unstable run that stops and keeps its frames."""
import json
import math

import numpy as np
import pytest
import xarray as xr

from sphbench import measures
from sphbench.catalogue import resolve_raw
from sphbench.integrate import Simulation
from sphbench.stability import SUITE, assess


def _disc_case(R, spin, t_end, corrected=False, dt=None, frames=20):
    raw = {"name": "tiny", "bodies": [{"name": "ball", "spin": spin, "geometry": {
        "lattice_offset": [0.0, 0.0], "shape": {"kind": "disc", "centre": [0.0, 0.0], "radius": R, "closed": False}}}],
        "physics": {"artificial_stress": {"n": 6, "eps": 0.3, "pairs": "all"}, "gradient_correction": corrected},
        "time": {"t_end": t_end}, "output": {"frames": frames}}
    if dt is not None:
        raw["time"].update(dt=dt, allow_unstable_dt=True)
    return resolve_raw(raw, "test")


def _block_dataset(split_at, shift):
    """A 4 x 4 lattice block, then the same block with the columns x >= split_at
    moved by `shift` along x: two frames of a run dataset."""
    g = np.arange(4.0)
    X, Y = np.meshgrid(g, g, indexing="ij")
    x0 = np.stack([X.ravel(), Y.ravel()], axis=1)
    x1 = x0.copy()
    x1[x0[:, 0] >= split_at, 0] += shift
    n = len(x0)
    ds = xr.Dataset({"position": (("time", "particle", "axis"), np.stack([x0, x1])),
                     "body": (("particle",), np.zeros(n, np.int32)), "mass": (("particle",), np.ones(n))})
    ds.attrs.update(spacing=1.0, h=1.5)
    return ds, x1


def test_fracture_measure_on_a_hand_made_split():
    ds, x1 = _block_dataset(split_at=2.0, shift=5.0)
    fh = measures.fracture_history(ds)
    # pairs closer than 1.5: 4 x 3 per direction (24 edges) + 2 x 3 x 3 diagonals (18)
    assert fh["pairs"] == 42
    # across the cut between columns 1 and 2: 4 horizontal + 2 x 3 diagonal pairs
    assert list(fh["broken"]) == [0, 10]
    assert measures.fragments(x1, ds.body.values, 3.0) == [2]


def test_a_small_opening_is_not_a_fracture():
    ds, x1 = _block_dataset(split_at=2.0, shift=1.0)  # 2 dx apart: still inside the support 2h = 3
    assert list(measures.fracture_history(ds)["broken"]) == [0, 0]
    assert measures.fragments(x1, ds.body.values, 3.0) == [1]


def test_verdict_stable():
    """A small disc spinning with the corrected gradient: nothing fires."""
    ds = Simulation(_disc_case(5.0, 0.02, 150.0, corrected=True)).run(None).dataset
    a = assess(ds)
    assert a["verdict"] == "stable", a
    assert a["step"] is None
    assert a["measures"]["linear_drift_max"] < 1e-12
    assert a["measures"]["angular_drift_max"] < 0.01


def test_verdict_drifted():
    """The same disc with the standard gradient loses its angular momentum first."""
    ds = Simulation(_disc_case(5.0, 0.02, 150.0)).run(None).dataset
    a = assess(ds)
    assert a["verdict"] == "drifted", a
    assert a["measures"]["angular_drift_max"] > 0.1
    L = ds.angular_momentum_z.values
    assert abs(L[a["step"] - 1] / L[0] - 1) > 0.1 >= abs(L[a["step"] - 2] / L[0] - 1)


def test_verdict_fractured():
    """A small disc spun at a rim speed above c flies apart."""
    ds = Simulation(_disc_case(5.0, 0.3, 40.0)).run(None).dataset
    a = assess(ds)
    assert a["verdict"] == "fractured", a
    assert a["measures"]["broken_pairs_end"] > 0


def test_verdict_unstable_run_stops_says_why_and_keeps_its_frames(tmp_path):
    c = 1.16 + 0.05 * 4
    case = _disc_case(4.0, 0.05, 200.0, dt=2.5 * 1.5 / c, frames=40)
    res = Simulation(case).run(tmp_path / "run")
    assert res.status == "unstable"
    assert f"step {res.steps}" in res.message and ("speed" in res.message or "non-finite" in res.message)
    from sphbench import store

    ds = store.read(tmp_path / "run" / "run.nc")  # stored, with the frames written before the trouble
    assert ds.attrs["status"] == "unstable"
    assert 1 <= ds.sizes["time"] < 41
    assert np.all(np.isfinite(ds.position.values))
    assert ds.frame_step.values[-1] < res.steps
    a = assess(ds)
    assert a["verdict"] == "unstable"
    assert a["step"] <= res.steps


def test_verdict_does_not_depend_on_the_name():
    c = _disc_case(5.0, 0.3, 40.0)
    ds = Simulation(c).run(None).dataset
    renamed = ds.copy()
    renamed.attrs["spec"] = ds.attrs["spec"].replace('name = "tiny"', 'name = "perfectly_stable_case"')
    renamed.attrs["case"] = "perfectly_stable_case"
    assert assess(renamed)["verdict"] == assess(ds)["verdict"] == "fractured"


def test_suite_cases_are_named_and_build():
    names = [s.name for s in SUITE]
    for needed in ("slowest_impact", "rings_uncorrected", "dt_above_limit", "large_spin", "high_friction_slide"):
        assert needed in names
    dt_case = [s for s in SUITE if s.name == "dt_above_limit"][0].build()
    assert dt_case.time.dt > dt_case.stable_dt()


def test_cli_stability_json_on_the_dt_case():
    from typer.testing import CliRunner

    from sphbench.cli import app

    r = CliRunner().invoke(app, ["stability", "dt_above_limit", "--json", "--threads", "1"])
    assert r.exit_code == 0, r.output
    start = r.output.index("[")
    rows = json.loads(r.output[start:])
    assert rows[0]["case"] == "dt_above_limit"
    assert rows[0]["verdict"] == "unstable"
    assert isinstance(rows[0]["step"], int) and rows[0]["step"] > 0


def test_cli_stability_unknown_case():
    from typer.testing import CliRunner

    from sphbench.cli import app

    r = CliRunner().invoke(app, ["stability", "no_such_case"])
    assert r.exit_code != 0
    assert "unknown suite case" in r.output
