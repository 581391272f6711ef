"""The Python API (sphbench.run, sphbench.open_run) and the self-describing (CF-style) datasets."""
import os

import matplotlib
import numpy as np
import pytest

import sphbench
from sphbench import store

matplotlib.use("Agg")
pytestmark = pytest.mark.usefixtures("one_thread")

TINY_PLATE = {"spacing": 4.0, "time": {"t_end": 40.0}, "output": {"frames": 4}}


def test_run_returns_the_stored_dataset_and_reuses_it():
    ds = sphbench.run("plate_hole", variant="corrected", overrides=TINY_PLATE)
    assert ds.attrs["status"] == "complete" and ds.attrs["variant"] == "corrected"
    assert ds.sizes["particle"] == 384 and ds.sizes["time"] == 5
    assert ds.attrs["body_names"] == ["plate"]
    runs = list((store.results_root() / "plate_hole").glob("*/run.nc"))
    assert len(runs) == 1
    mtime = runs[0].stat().st_mtime_ns
    # the same spec through --set strings: the stored run is reused, not run again
    again = sphbench.run("plate_hole", variant="corrected",
                         set=["spacing=4.0", "time.t_end=40.0", "output.frames=4"])
    assert runs[0].stat().st_mtime_ns == mtime
    np.testing.assert_array_equal(again.stress.values, ds.stress.values)
    opened = sphbench.open_run(runs[0].parent)  # a run folder or its run.nc
    np.testing.assert_array_equal(opened.position.values, ds.position.values)
    assert opened.attrs["spec_hash"] == ds.attrs["spec_hash"]


def test_run_in_memory_and_errors(tmp_path):
    ds = sphbench.run("plate_hole", variant="corrected", overrides=TINY_PLATE, save=False)
    assert ds.attrs["status"] == "complete" and "units" in ds.stress.attrs
    assert not (store.results_root() / "plate_hole").exists()
    with pytest.raises(sphbench.SpecError, match="variant: case 'plate_hole' has variants"):
        sphbench.run("plate_hole")
    with pytest.raises(sphbench.SpecError, match="variant: unknown variant 'nope'"):
        sphbench.run("plate_hole", variant="nope")
    with pytest.raises(sphbench.SpecError, match="spacing"):
        sphbench.run("plate_hole", variant="corrected", overrides={"spacing": -1.0})
    with pytest.raises(FileNotFoundError, match="no run at"):
        sphbench.open_run(tmp_path / "nothing")


def test_every_variable_and_coordinate_describes_itself():
    sphbench.run("plate_hole", variant="corrected", overrides=TINY_PLATE)
    path = next((store.results_root() / "plate_hole").glob("*/run.nc"))
    import xarray as xr

    with xr.open_dataset(path, engine="h5netcdf") as ds:  # as a user opens it, without sphbench
        assert ds.time.dtype == np.float64  # the case's time unit, not decoded as a date or duration
        for name in ds.variables:
            assert ds[name].attrs.get("long_name"), name
            if name not in ("axis", "i", "j"):  # string coordinates have no units
                assert ds[name].attrs.get("units"), name
        assert ds.stress.attrs == {"long_name": "Cauchy stress", "units": "M L-1 T-2"}
        assert ds.time.attrs["units"] == "T" and ds.momentum_y.attrs["units"] == "M L T-1"
        assert ds.force_top_y.attrs == {"long_name": "force on top, y component", "units": "M L T-2"}
        assert "M the mass unit" in ds.attrs["units_convention"]
        ax = ds.density.isel(particle=0).plot()[0].axes
        assert ax.get_xlabel() == "time [T]" and ax.get_ylabel() == "density [M L-3]"
        import matplotlib.pyplot as plt

        plt.close("all")
