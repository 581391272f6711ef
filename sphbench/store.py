"""Runs as xarray datasets in NetCDF files (h5netcdf engine).

One folder per run: ``results/<case>/<run-id>/`` with ``run.nc`` and
``spec.toml``. Writes go to a temporary file then ``os.replace``: an
interrupted write never leaves a half-written file that looks complete.

Dataset schema:
    dims      time, particle, axis, i, j, step
    position(time, particle, axis), velocity(time, particle, axis)
    stress(time, particle, i, j)   total in-plane (3D: full) Cauchy stress
    stress_zz(time, particle)      2D plane strain only: out-of-plane sigma_zz
    density(time, particle), mass(particle), body(particle)
    frame_step(time)               step index of each frame
    per-step diagnostics on `step`: time_of_step, dt, kinetic_energy,
    strain_energy, momentum_<a>, angular_momentum_<a>, max_speed,
    force_<condition>_<a> (sum of m a on the particles of a prescribed body or
    condition: the load the rest of the scene puts on it)
    attrs: case, variant, spec (resolved TOML), spec_hash, sphbench_version,
    status (complete / interrupted / unstable), steps, wall_seconds, particles,
    body_names, condition_names, message
"""
from __future__ import annotations

import functools

import json
import os
from pathlib import Path

import numpy as np
import xarray as xr

from . import __version__

LIST_ATTRS = ("body_names", "condition_names")


def results_root() -> Path:
    return Path(os.environ.get("SPHBENCH_RESULTS", Path.cwd() / "results"))


def run_dir(case: str, run_id: str) -> Path:
    return results_root() / case / run_id


def make_dataset(frames: dict, diag: np.ndarray, diag_cols: list[str], static: dict, attrs: dict) -> xr.Dataset:
    dim = static["dim"]
    axes = list("xyz"[:dim])
    t = np.asarray(frames["time"])
    ds = xr.Dataset(
        {
            "position": (("time", "particle", "axis"), np.asarray(frames["position"])),
            "velocity": (("time", "particle", "axis"), np.asarray(frames["velocity"])),
            "stress": (("time", "particle", "i", "j"), np.asarray(frames["stress"])),
            "density": (("time", "particle"), np.asarray(frames["density"])),
            "frame_step": (("time",), np.asarray(frames["step"], np.int64)),
            "mass": (("particle",), static["mass"]),
            "body": (("particle",), static["body"].astype(np.int32)),
        },
        coords={"time": t, "particle": np.arange(len(static["mass"])), "axis": axes, "i": axes, "j": axes},
    )
    if dim == 2:
        ds["stress_zz"] = (("time", "particle"), np.asarray(frames["stress_zz"]))
    for name, arr in frames.get("extra", {}).items():
        ds[name] = (("time", "particle"), np.asarray(arr))
    ds = ds.assign_coords(step=np.arange(diag.shape[0]))
    for k, col in enumerate(diag_cols):
        ds[col if col != "time" else "time_of_step"] = (("step",), diag[:, k])
    for k, v in attrs.items():
        ds.attrs[k] = v
    ds.attrs["sphbench_version"] = __version__
    describe(ds)
    return ds


# CF-style metadata. Cases have no unit system of their own: lengths are in the unit of
# `spacing`, stresses in that of the materials' E, densities in that of rho; the units
# below are written in those base units, L (length), M (mass) and T (time: the unit in
# which E = M L-1 T-2). 2D cases are plane strain per unit thickness.
UNITS_CONVENTION = ("case units: L the length unit of the spec (spacing, sizes), M the mass unit, T the time "
                    "unit, with E in M L-1 T-2 and rho in M L-3 as the spec gives them; 2D is per unit thickness")
ATTRS: dict[str, tuple[str, str]] = {  # name -> (long_name, units)
    "time": ("time", "T"),
    "particle": ("particle index", "1"),
    "step": ("step index", "1"),
    "position": ("position", "L"),
    "velocity": ("velocity", "L T-1"),
    "stress": ("Cauchy stress", "M L-1 T-2"),
    "stress_zz": ("out-of-plane Cauchy stress (plane strain)", "M L-1 T-2"),
    "density": ("density", "M L-3"),
    "frame_step": ("step index of the frame", "1"),
    "mass": ("particle mass", "M"),
    "body": ("body index (into the body_names attribute)", "1"),
    "damage": ("damage", "1"),
    "kappa": ("damage history variable (equivalent strain)", "1"),
    "plastic_strain": ("equivalent plastic strain", "1"),
    "time_of_step": ("time at the end of the step", "T"),
    "dt": ("time step", "T"),
    "kinetic_energy": ("kinetic energy", "M L2 T-2"),
    "strain_energy": ("strain energy", "M L2 T-2"),
    "max_speed": ("largest particle speed", "L T-1"),
}
STRING_COORDS = {"axis": "spatial axis", "i": "stress tensor row", "j": "stress tensor column"}


def describe(ds: xr.Dataset) -> xr.Dataset:
    """Set ``long_name`` and ``units`` on every variable and coordinate of a run
    (``long_name`` only on the string coordinates), in place; returns ``ds``."""
    for name in ds.variables:
        if name in STRING_COORDS:
            ds[name].attrs["long_name"] = STRING_COORDS[name]
            continue
        if name in ATTRS:
            long_name, units = ATTRS[name]
        elif name.startswith("momentum_"):
            long_name, units = f"momentum, {name[-1]} component", "M L T-1"
        elif name.startswith("angular_momentum_"):
            long_name, units = f"angular momentum, {name[-1]} component", "M L2 T-1"
        elif name.startswith("force_"):
            cond, a = name[len("force_"):].rsplit("_", 1)
            long_name, units = f"force on {cond}, {a} component", "M L T-2"
        else:
            ds[name].attrs.setdefault("long_name", name.replace("_", " "))
            continue
        ds[name].attrs.update(long_name=long_name, units=units)
    ds["time"].attrs["standard_name"] = "time"
    ds["time"].attrs["axis"] = "T"
    ds.attrs["units_convention"] = UNITS_CONVENTION
    return ds


class StoreError(OSError):
    """A results file or folder that cannot be used; the message is one line naming it."""


def write(ds: xr.Dataset, path: Path, checkpoint: dict | None = None) -> None:
    """Write ``ds`` to ``path`` atomically: into ``<name>.tmp<pid>`` beside it, flushed
    to disk, then renamed over ``path``. A kill at any moment leaves either the old
    file or the new one, never a partial file under the final name; the temporary
    files of killed writers are removed by the next write (:func:`clean_stale`).
    ``checkpoint``: arrays and scalars of the whole simulation state, stored in the
    same file (group ``checkpoint``, :func:`read_checkpoint`), so frames and state
    always belong to the same step."""
    path.parent.mkdir(parents=True, exist_ok=True)
    clean_stale(path.parent)
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    ds = ds.copy()
    # lists (body and condition names) are stored as JSON text attributes
    ds.attrs = {k: (json.dumps(list(v)) if isinstance(v, (list, tuple)) else v) for k, v in ds.attrs.items()}
    try:
        ds.to_netcdf(tmp, engine="h5netcdf", invalid_netcdf=True)
        if checkpoint is not None:
            _write_checkpoint(tmp, checkpoint)
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text(text: str, path: Path) -> None:
    """Write a small text file atomically (temporary file, then rename)."""
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


def clean_stale(folder: Path) -> list[Path]:
    """Remove the temporary files (``*.tmp<pid>``) of writers that no longer run:
    what a kill during a write leaves behind. Returns the removed paths."""
    out = []
    for p in Path(folder).glob("*.tmp*"):
        pid = p.name.rsplit(".tmp", 1)[-1]
        if not pid.isdigit() or _alive(int(pid)):
            continue
        try:
            p.unlink()
            out.append(p)
        except OSError:
            pass
    return out


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def check_writable(folder: Path) -> None:
    """Raise StoreError (one line naming the folder) unless files can be created in
    ``folder`` (made if missing): checked before a run starts, so that a result is
    never computed only to be lost."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / f".write-probe.tmp{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as e:
        raise StoreError(f"results folder {folder} is not writable ({e.strerror or type(e).__name__}); "
                         "set SPHBENCH_RESULTS to a writable folder") from None


REQUIRED = ("position", "velocity", "stress", "density", "frame_step", "mass", "body")


def readable(path: Path) -> str | None:
    """None when ``path`` is a whole, readable run file; else the reason, one line.

    Opens the file (a truncated HDF5 file fails here: its end-of-file address lies
    beyond the file), checks the attributes every run has, the run variables and the
    consistency of their sizes, and reads the last frame, so a file cut short or
    overwritten with garbage is found. Cached on (path, modification time, size)."""
    try:
        st = Path(path).stat()
    except OSError as e:
        return f"{path}: {e.strerror or type(e).__name__}"
    return _readable(str(path), st.st_mtime_ns, st.st_size)


@functools.lru_cache(maxsize=4096)
def _readable(path: str, mtime_ns: int, size: int) -> str | None:
    import h5py

    try:
        with h5py.File(path, "r") as f:
            for a in ("status", "spec", "steps"):
                if a not in f.attrs:
                    return f"{path}: not a run file (no {a!r} attribute)"
            for v in REQUIRED:
                if v not in f:
                    return f"{path}: not a run file (no {v!r} variable)"
            nt = f["frame_step"].shape[0]
            if nt == 0 or f["position"].shape[0] != nt or f["density"].shape[0] != nt:
                return f"{path}: frames of inconsistent length"
            f["frame_step"][()]
            f["position"][nt - 1]
            f["density"][nt - 1]
            f["mass"][()]
    except Exception as e:  # noqa: BLE001 - any failure to read means the file cannot be used
        return f"{path}: cannot be read ({type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''})"
    return None


def _write_checkpoint(path: Path, ck: dict) -> None:
    import h5py

    with h5py.File(path, "a") as f:
        g = f.create_group("checkpoint")
        for k, v in ck.items():
            if isinstance(v, np.ndarray):
                g.create_dataset(k, data=v)
            else:
                g.attrs[k] = v


def read_checkpoint(path: Path) -> dict | None:
    """The simulation state stored with a run by :func:`write` (arrays and scalars),
    or None when the file has none."""
    import h5py

    with h5py.File(path, "r") as f:
        if "checkpoint" not in f:
            return None
        g = f["checkpoint"]
        out = {k: g[k][()] for k in g}
        for k, v in g.attrs.items():
            out[k] = v.item() if isinstance(v, np.generic) else v
        return out


def read(path: Path) -> xr.Dataset:
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        out = ds.load()
    for k in LIST_ATTRS:
        if k in out.attrs:
            out.attrs[k] = json.loads(out.attrs[k])
    return out


def runs(case: str, variant: str | None = "*", status: str | None = "complete") -> list[Path]:
    """run.nc files of a case, newest last; optionally only one variant and status."""
    root = results_root() / case
    out = []
    for p in sorted(root.glob("*/run.nc"), key=lambda p: p.stat().st_mtime):
        if variant != "*" or status is not None:
            if readable(p) is not None:  # a truncated or corrupt file has no variant or status
                continue
            a = run_attrs(p)
            v = a.get("variant", "") or None
            st = a.get("status")
            if variant != "*" and v != variant:
                continue
            if status is not None and st != status:
                continue
        out.append(p)
    return out


def latest(case: str, variant: str | None = "*") -> Path | None:
    r = runs(case, variant)
    return r[-1] if r else None


def run_attrs(path: Path) -> dict:
    """The attributes of a stored run (status, engine_version, spec, ...), read once
    per file version: cached on (path, modification time, size), so the reports and
    the reuse check that scan every run of a case do not reopen unchanged files."""
    st = Path(path).stat()
    return dict(_run_attrs(str(path), st.st_mtime_ns, st.st_size))


@functools.lru_cache(maxsize=4096)
def _run_attrs(path: str, mtime_ns: int, size: int) -> tuple:
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return tuple(ds.attrs.items())
