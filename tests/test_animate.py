"""Animations of stored runs: MP4 through imageio-ffmpeg's binary, GIF otherwise; decoded back with imageio."""
import imageio
import imageio.v3 as iio
import numpy as np
import pytest
from typer.testing import CliRunner

import sphbench
from sphbench import animate as anim
from sphbench.cli import app

pytestmark = pytest.mark.usefixtures("one_thread")

TINY_PLATE = {"spacing": 4.0, "time": {"t_end": 40.0}, "output": {"frames": 4}}
# the A.5 rings at spacing 2 (2.5 particles across the wall), up to just after they meet
TINY_RINGS = {"spacing": 2.0, "time": {"t_end": 60.0}, "output": {"frames": 5}}


def run_path(case, variant, overrides):
    ds = sphbench.run(case, variant=variant, overrides=overrides)
    assert ds.attrs["status"] == "complete"
    from sphbench import store

    return next((store.results_root() / case).glob("*/run.nc"))


def mp4_frames(path):
    r = imageio.get_reader(path, format="FFMPEG")
    frames = [f for f in r]
    r.close()
    return frames


def test_plate_hole_mp4_plays(tmp_path):
    p = run_path("plate_hole", "corrected", TINY_PLATE)
    out = anim.animate_run(p, "von_mises", tmp_path / "plate.mp4")
    assert out == tmp_path / "plate.mp4" and anim.ffmpeg_path() is not None
    frames = mp4_frames(out)
    assert len(frames) == 5
    first, last = frames[0], frames[-1]
    assert first.shape == last.shape == (480, 640, 3)
    # particles drawn (not a blank figure), and the picture changes as the plate loads
    assert (first.std(axis=2) > 30).sum() > 5000
    assert np.abs(first.astype(int) - last.astype(int)).sum() > 0


def test_rubber_rings_gif_and_the_fallback(tmp_path, monkeypatch):
    p = run_path("rubber_rings", "stress_n6", TINY_RINGS)
    out = anim.animate_run(p, "speed", tmp_path / "rings.gif")
    frames = iio.imread(out, index=None)
    assert frames.shape[0] == 6 and frames.shape[1:3] == (480, 640)
    assert frames[0].shape == frames[-1].shape
    # no encoder: a GIF in place of the MP4 asked for
    monkeypatch.setattr(anim, "ffmpeg_path", lambda: None)
    out = anim.animate_run(p, "von_mises", tmp_path / "rings.mp4", frames="0,-1")
    assert out == tmp_path / "rings.gif"
    frames = iio.imread(out, index=None)
    assert frames.shape[0] == 2 and frames.shape[1:3] == (480, 640)


def test_3d_run_has_a_plan_view_and_a_cut(tmp_path):
    from test_export import block3d

    from sphbench.runner import run_case

    res = run_case(block3d(), save=True)
    out = anim.animate_run(res.path, "speed")  # default: <field>.mp4 beside run.nc
    assert out == res.path.parent / "speed.mp4"
    frames = mp4_frames(out)
    assert len(frames) == 4 and frames[0].shape == frames[-1].shape == (480, 1120, 3)
    # the components of a 3D run: stress_zz is the tensor's [2, 2], velocity_z the third component
    ds = sphbench.open_run(res.path)
    names = anim.field_names(ds)
    assert {"velocity_z", "stress_xz", "stress_zz", "von_mises", "pressure"} <= set(names)
    np.testing.assert_array_equal(anim.field_values(ds, "stress_zz", 3), ds.stress.values[3][:, 2, 2])
    np.testing.assert_array_equal(anim.field_values(ds, "stress_xz", 3), ds.stress.values[3][:, 0, 2])
    np.testing.assert_array_equal(anim.field_values(ds, "velocity_z", 3), ds.velocity.values[3][:, 2])
    np.testing.assert_allclose(anim.field_values(ds, "speed", 3), np.linalg.norm(ds.velocity.values[3], axis=1))
    assert anim.field_label(ds, "stress_zz") == "stress zz [M L-1 T-2]"


def test_cli_animate_and_its_errors(tmp_path, monkeypatch):
    p = run_path("plate_hole", "corrected", TINY_PLATE)
    r = CliRunner().invoke(app, ["animate", str(p.parent), "--field", "stress_yy", "--out", str(tmp_path / "a.gif"),
                                 "--limits", "-0.01", "0.01"])
    assert r.exit_code == 0, r.output
    assert iio.imread(tmp_path / "a.gif", index=None).shape[0] == 5
    r = CliRunner().invoke(app, ["animate", str(p), "--field", "nope"])
    assert r.exit_code == 2 and r.output.count("\n") == 1
    assert r.output.startswith("error: field: 'nope' is not a field of this run (have: von_mises, pressure")
    ds = sphbench.open_run(p)
    assert anim.field_label(ds, "stress_xy") == "stress xy [M L-1 T-2]"
    # in 2D, stress_zz is the stored out-of-plane stress
    assert anim.field_label(ds, "stress_zz") == "out-of-plane Cauchy stress (plane strain) [M L-1 T-2]"
    np.testing.assert_array_equal(anim.field_values(ds, "stress_zz", 2), ds.stress_zz.values[2])
    np.testing.assert_array_equal(anim.field_values(ds, "stress_xy", 2), ds.stress.values[2][:, 0, 1])
    assert "velocity_z" not in anim.field_names(ds)
