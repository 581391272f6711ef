"""ParaView export: every field of a stored run, at every frame, read back from the .vtu files with meshio."""
import os

import meshio
import numpy as np
import pytest
from typer.testing import CliRunner

from sphbench.catalogue import validate
from sphbench.cli import app
from sphbench.export import export_vtk, parse_frames, pressure, read_pvd
from sphbench.physics.plasticity import von_mises

pytestmark = pytest.mark.usefixtures("one_thread")

# the A.1 plate at spacing 4 (hole radius 2.5 spacings, 384 particles), 4 frames over t = 40
TINY_PLATE = {"spacing": 4.0, "time": {"t_end": 40.0}, "output": {"frames": 4}}


@pytest.fixture(scope="module")
def plate_run(tmp_path_factory):
    import sphbench

    root = tmp_path_factory.mktemp("plate")
    old = os.environ.get("SPHBENCH_RESULTS")
    os.environ["SPHBENCH_RESULTS"] = str(root / "results")
    try:
        ds = sphbench.run("plate_hole", variant="corrected", overrides=TINY_PLATE, threads=1)
    finally:
        if old is None:
            del os.environ["SPHBENCH_RESULTS"]
        else:
            os.environ["SPHBENCH_RESULTS"] = old
    assert ds.attrs["status"] == "complete"
    return next((root / "results" / "plate_hole").glob("*/run.nc"))


def block3d(plastic=False):
    """A 4 x 4 x 3 block in 3D, sheared by its initial velocity, 12 steps, 3 frames."""
    d = {"name": "block3d", "dimension": 3,
         "bodies": [{"name": "b", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0, 0], "size": [4, 4, 3]}},
                     "velocity": [0.01, 0.0, 0.0]}],
         "conditions": [{"name": "base", "body": "b", "select": {"kind": "rows", "side": "bottom", "count": 1},
                         "velocity": [0.0, 0.0, 0.0]}],
         "physics": {"viscosity": {"alpha": 1.0}, **({"plasticity": {"yield_stress": 1e-4}} if plastic else {})},
         "time": {"steps": 12}, "output": {"frames": 3}}
    return validate(d, "test")


def check_against_netcdf(ds, pvd, frames=None):
    listed = read_pvd(pvd)
    frames = list(range(ds.sizes["time"])) if frames is None else frames
    assert [t for t, _ in listed] == [float(ds.time.values[k]) for k in frames]
    d = ds.sizes["axis"]
    per_particle = [v for v in ds.data_vars if ds[v].dims == ("time", "particle")]
    for (t, f), k in zip(listed, frames):
        m = meshio.read(f)
        n = ds.sizes["particle"]
        assert m.points.shape == (n, 3)
        np.testing.assert_array_equal(m.points[:, :d], ds.position.values[k])
        pd = m.point_data
        np.testing.assert_array_equal(pd["velocity"][:, :d], ds.velocity.values[k])
        sig = pd["stress"].reshape(n, 3, 3)
        np.testing.assert_array_equal(sig[:, :d, :d], ds.stress.values[k])
        if d == 2:
            assert not pd["velocity"][:, 2].any() and not m.points[:, 2].any()
            np.testing.assert_array_equal(sig[:, 2, 2], ds.stress_zz.values[k])
            assert not sig[:, :2, 2].any() and not sig[:, 2, :2].any()
        szz = ds.stress_zz.values[k] if d == 2 else None
        np.testing.assert_allclose(pd["von_mises"], von_mises(ds.stress.values[k], szz), rtol=1e-12, atol=0)
        tr = np.trace(ds.stress.values[k], axis1=1, axis2=2) + (szz if d == 2 else 0.0)
        np.testing.assert_allclose(pd["pressure"], -tr / 3, rtol=1e-12, atol=1e-300)
        np.testing.assert_array_equal(pd["density"], ds.density.values[k])
        np.testing.assert_array_equal(pd["mass"], ds.mass.values)
        np.testing.assert_array_equal(pd["body"], ds.body.values)
        for v in per_particle:  # stress_zz, damage, plastic_strain, ...: under their own names
            if v != "density":
                np.testing.assert_array_equal(pd[v], ds[v].values[k])


def test_plate_hole_exports_every_field_at_every_frame(plate_run, tmp_path):
    import sphbench

    ds = sphbench.open_run(plate_run)
    assert ds.sizes["time"] == 5 and ds.sizes["particle"] == 384
    pvd = export_vtk(plate_run, tmp_path / "vtk")
    assert pvd.name == "plate_hole_corrected.pvd"
    assert len(list((tmp_path / "vtk").glob("*.vtu"))) == 5
    check_against_netcdf(ds, pvd)
    # a loaded plate has stresses: the comparison is not between zeros
    assert np.abs(ds.stress.values[-1]).max() > 1e-4


def test_export_default_folder_frames_and_cli(plate_run, tmp_path, monkeypatch):
    import sphbench

    ds = sphbench.open_run(plate_run)
    monkeypatch.setenv("SPHBENCH_RESULTS", str(plate_run.parent.parent.parent))
    r = CliRunner().invoke(app, ["export", "plate_hole", "--variant", "corrected", "--frames", "0,-1"])
    assert r.exit_code == 0, r.output
    pvd = plate_run.parent / "vtk" / "plate_hole_corrected.pvd"
    assert str(pvd) in r.output and "2 frame files" in r.output
    check_against_netcdf(ds, pvd, frames=[0, 4])
    r = CliRunner().invoke(app, ["export", str(plate_run), "--frames", "7", "--out", str(tmp_path)])
    assert r.exit_code == 2 and r.output.strip() == "error: --frames: frame 7 out of range (the run has 5 frames)"
    r = CliRunner().invoke(app, ["export", "no_such_case"])
    assert r.exit_code == 2 and r.output.count("\n") == 1 and "no complete run of case 'no_such_case'" in r.output


def test_a_3d_run_exports(tmp_path):
    from sphbench import store
    from sphbench.runner import run_case

    res = run_case(block3d(plastic=True), save=True)
    assert res.status == "complete"
    ds = store.read(res.path)
    assert "plastic_strain" in ds and ds.plastic_strain.values[-1].max() > 0
    pvd = export_vtk(res.path, tmp_path / "vtk3")
    check_against_netcdf(ds, pvd)
    assert meshio.read(read_pvd(pvd)[-1][1]).point_data["plastic_strain"].max() > 0


def test_a_damaging_run_exports_damage_and_kappa(tmp_path):
    from sphbench import store
    from sphbench.runner import run_case

    # a 6 x 6 block whose top row is pulled at 0.01 per time unit: damage starts at strain 1e-4
    d = {"name": "pulled", "bodies": [{"name": "b", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0],
                                                                          "size": [6, 6]}}}],
         "conditions": [{"name": "top", "body": "b", "select": {"kind": "rows", "side": "top", "count": 1},
                         "velocity": [0.0, 0.01]},
                        {"name": "base", "body": "b", "select": {"kind": "rows", "side": "bottom", "count": 1},
                         "velocity": [0.0, 0.0]}],
         "physics": {"viscosity": {"alpha": 1.0}, "damage": {"kind": "linear_softening", "kappa0": 1e-4, "kappa_c": 1e-2}},
         "time": {"steps": 40}, "output": {"frames": 2}}
    res = run_case(validate(d, "test"), save=True)
    ds = store.read(res.path)
    assert {"damage", "kappa"} <= set(ds.data_vars) and ds.damage.values[-1].max() > 0
    pvd = export_vtk(res.path, tmp_path / "vtk")
    check_against_netcdf(ds, pvd)
    assert meshio.read(read_pvd(pvd)[-1][1]).point_data["damage"].max() > 0


def test_derived_fields_by_hand():
    s = np.zeros((3, 3, 3))
    s[0, 0, 0] = 2.0  # uniaxial: von Mises = |sigma|, pressure = -sigma / 3
    s[1, 0, 1] = s[1, 1, 0] = 1.0  # pure shear tau: von Mises = sqrt(3) tau, no pressure
    s[2] = -5.0 * np.eye(3)  # hydrostatic compression 5: no von Mises, pressure 5
    np.testing.assert_allclose(von_mises(s), [2.0, np.sqrt(3.0), 0.0], atol=1e-15)
    np.testing.assert_allclose(pressure(s), [-2.0 / 3.0, 0.0, 5.0], atol=1e-15)


def test_parse_frames():
    assert parse_frames(None, 4) == [0, 1, 2, 3]
    assert parse_frames("::2", 5) == [0, 2, 4]
    assert parse_frames("1:", 3) == [1, 2]
    assert parse_frames("0,-1", 5) == [0, 4]
    for bad, msg in (("5", "out of range"), ("a,b", "neither"), ("3:1", "selects no frame"), ("1:2:3:4", "neither")):
        with pytest.raises(ValueError, match=msg):
            parse_frames(bad, 5)
