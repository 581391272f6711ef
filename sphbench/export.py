"""Export a stored run to ParaView: one VTK ``.vtu`` file per frame (meshio) and a ``.pvd`` time series.

Each frame is an unstructured grid of vertex cells, one per particle, at the frame's
positions (2D runs at z = 0), with point data

    velocity (3 components), stress (3 x 3 Cauchy tensor; in 2D the in-plane block and
    sigma_zz), von_mises, pressure (-trace / 3 of the 3 x 3 tensor), density, mass,
    body (index into the run's body_names), and every other per-particle variable the
    run stores (damage, kappa, plastic_strain, stress_zz, ...)

The ``.pvd`` file lists the frames with their times; ParaView opens the whole series
from it in one step (File > Open, then Apply).
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import xarray as xr

from . import store
from .physics.plasticity import von_mises

# (time, particle) variables written under their own name, besides those derived below
SKIP = {"position", "velocity", "stress", "density", "frame_step"}


def full_stress(ds: xr.Dataset, k: int) -> np.ndarray:
    """(n, 3, 3) Cauchy stress of frame k: the stored tensor, in 2D with sigma_zz at [2, 2]."""
    s = np.asarray(ds.stress.values[k], float)
    if s.shape[-1] == 3:
        return s
    full = np.zeros((s.shape[0], 3, 3))
    full[:, :2, :2] = s
    if "stress_zz" in ds:
        full[:, 2, 2] = ds.stress_zz.values[k]
    return full


def pressure(full: np.ndarray) -> np.ndarray:
    """-trace / 3 of (n, 3, 3) stresses (positive in compression)."""
    return -np.trace(full, axis1=-2, axis2=-1) / 3.0


def pad3(a: np.ndarray) -> np.ndarray:
    """(n, d) vectors as (n, 3), zeros in the missing components."""
    a = np.asarray(a, float)
    if a.shape[1] == 3:
        return a
    out = np.zeros((a.shape[0], 3))
    out[:, : a.shape[1]] = a
    return out


def frame_fields(ds: xr.Dataset, k: int) -> dict[str, np.ndarray]:
    """The point data of frame k (names as in the module doc)."""
    full = full_stress(ds, k)
    out = {
        "velocity": pad3(ds.velocity.values[k]),
        "stress": full,
        "von_mises": von_mises(full),
        "pressure": pressure(full),
        "density": np.asarray(ds.density.values[k], float),
        "mass": np.asarray(ds.mass.values, float),
        "body": np.asarray(ds.body.values, np.int32),
    }
    for name, var in ds.data_vars.items():
        if name not in SKIP and var.dims == ("time", "particle"):
            out[name] = np.asarray(var.values[k])
    return out


def parse_frames(text: str | None, nframes: int) -> list[int]:
    """Frame indices from ``--frames``: None -> all; "0,10,-1" -> those (negative from the
    end); "a:b:c" -> a Python slice of the frames."""
    every = list(range(nframes))
    if not text:
        return every
    text = text.strip()
    try:
        if ":" in text:
            parts = [int(p) if p.strip() else None for p in text.split(":")]
            if len(parts) > 3:
                raise ValueError
            picked = every[slice(*parts)]
        else:
            picked = []
            for p in text.split(","):
                i = int(p)
                if not -nframes <= i < nframes:
                    raise IndexError(i)
                picked.append(every[i])
    except IndexError as e:
        raise ValueError(f"--frames: frame {e.args[0]} out of range (the run has {nframes} frames)") from None
    except ValueError:
        raise ValueError(f"--frames: {text!r} is neither a comma list of frame numbers nor a start:stop:step slice") from None
    if not picked:
        raise ValueError(f"--frames: {text!r} selects no frame (the run has {nframes} frames)")
    return picked


def load_run(run) -> tuple[xr.Dataset, Path | None]:
    """(dataset, run.nc path) of a run.nc path or run folder; (dataset, None) of a dataset."""
    if isinstance(run, xr.Dataset):
        return run, None
    p = Path(run)
    if p.is_dir():
        p = p / "run.nc"
    if not p.is_file():
        raise FileNotFoundError(f"no run at {run} (expected a run.nc file or a folder holding one)")
    return store.read(p), p


def export_vtk(run, out: str | Path | None = None, frames: str | list[int] | None = None) -> Path:
    """Write ``<stem>_NNNN.vtu`` per frame and ``<stem>.pvd`` into ``out`` (default: a
    ``vtk`` folder beside the run's ``run.nc``); returns the ``.pvd`` path.

    ``run`` is a ``run.nc`` path, its folder, or a dataset (then ``out`` is needed);
    ``frames`` a list of frame indices or a ``--frames`` string (``parse_frames``)."""
    import meshio

    ds, path = load_run(run)
    if out is None:
        if path is None:
            raise ValueError("out: needed when exporting a dataset that has no file")
        out = path.parent / "vtk"
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    nt = ds.sizes["time"]
    picked = parse_frames(",".join(map(str, frames)) if isinstance(frames, list) else frames, nt)
    stem = ds.attrs.get("case", "run") + (f"_{ds.attrs['variant']}" if ds.attrs.get("variant") else "")
    n = ds.sizes["particle"]
    cells = [("vertex", np.arange(n, dtype=np.int64)[:, None])]
    # the .pvd index (file names and times) through the standard library's XML writer: meshio
    # writes the frames but no collection file
    collection = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
    series = ET.SubElement(collection, "Collection")
    times = ds.time.values
    for k in picked:
        name = f"{stem}_{k:04d}.vtu"
        fields = frame_fields(ds, k)
        pd = {key: (v.reshape(n, 9) if key == "stress" else v) for key, v in fields.items()}
        mesh = meshio.Mesh(pad3(ds.position.values[k]), cells, point_data=pd)
        meshio.write(out / name, mesh, file_format="vtu")
        ET.SubElement(series, "DataSet", timestep=repr(float(times[k])), group="", part="0", file=name)
    pvd = out / f"{stem}.pvd"
    ET.indent(collection)
    ET.ElementTree(collection).write(pvd, encoding="utf-8", xml_declaration=True)
    return pvd


def read_pvd(pvd: str | Path) -> list[tuple[float, Path]]:
    """(time, .vtu path) of every frame a ``.pvd`` file lists, in order."""
    pvd = Path(pvd)
    root = ET.parse(pvd).getroot()
    return [(float(d.get("timestep")), pvd.parent / d.get("file")) for d in root.iter("DataSet")]
