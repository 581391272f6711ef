"""Animate a stored run: the particle map coloured by one field, frame by frame, as MP4 (or GIF).

Each frame shows the particles at their positions, coloured by the field with limits
fixed over the whole run, a colour bar labelled with the field's name and units, and
the time. 2D runs are one map; 3D runs show a plan view (x-y, seen from +z: the upper
particles drawn over the lower ones) and a cut (x-z, the particles that start within
half a spacing of the middle y).

MP4 is written by matplotlib's FFMpegWriter with the ffmpeg binary that the
``imageio-ffmpeg`` package ships (no system ffmpeg needed); where that package or its
binary is missing, or the output name ends in ``.gif``, matplotlib's PillowWriter writes
a GIF instead.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from .export import frame_fields, parse_frames

COMPONENTS = "xyz"


def field_names(ds: xr.Dataset) -> list[str]:
    """The fields a run can be animated by."""
    d = ds.sizes["axis"]
    scalar = [k for k, v in frame_fields(ds, 0).items() if np.ndim(v) == 1]
    comp = [f"velocity_{a}" for a in COMPONENTS[:d]] + ["speed"]
    comp += [f"stress_{a}{b}" for i, a in enumerate(COMPONENTS[:d]) for b in COMPONENTS[i:d]]
    return scalar + comp


def _component(ds: xr.Dataset, field: str) -> tuple[str, tuple[int, ...]] | None:
    """("velocity", (a,)) or ("stress", (a, b)) for a component field such as velocity_x or
    stress_xy (in 2D, stress_zz is the stored variable, not a component); else None."""
    d = ds.sizes["axis"]
    base, _, comp = field.partition("_")
    if field in ds or base not in ("velocity", "stress") or len(comp) != (1 if base == "velocity" else 2):
        return None
    if any(c not in COMPONENTS[:d] for c in comp):
        return None
    return base, tuple(COMPONENTS.index(c) for c in comp)


def field_values(ds: xr.Dataset, field: str, k: int) -> np.ndarray:
    """(n,) values of ``field`` (one of field_names) at frame k."""
    if field == "speed":
        return np.linalg.norm(ds.velocity.values[k], axis=-1)
    comp = _component(ds, field)
    if comp is not None:
        return np.asarray(ds[comp[0]].values[k][(slice(None), *comp[1])], float)
    return np.asarray(frame_fields(ds, k)[field], float)


def field_label(ds: xr.Dataset, field: str) -> str:
    labels = {"von_mises": ("von Mises stress", "M L-1 T-2"), "pressure": ("pressure", "M L-1 T-2"),
              "speed": ("speed", "L T-1")}
    comp = _component(ds, field)
    if field in labels:
        name, units = labels[field]
    elif comp is not None:
        name, units = field.replace("_", " "), ds[comp[0]].attrs.get("units", "")
    else:
        a = ds[field].attrs if field in ds else {}
        name, units = a.get("long_name", field), a.get("units", "")
    return f"{name} [{units}]" if units else name


def ffmpeg_path() -> str | None:
    """The ffmpeg binary of the imageio-ffmpeg package, or None where it is missing."""
    try:
        import imageio_ffmpeg

        return imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError):
        return None


def animate_run(run, field: str = "von_mises", out: str | Path | None = None, fps: int = 10,
                frames: str | list[int] | None = None, limits: tuple[float, float] | None = None,
                dpi: int = 100) -> Path:
    """Write the animation of ``field`` and return its path.

    ``run``: a ``run.nc`` path, its folder or a dataset (then ``out`` is needed).
    ``out``: default ``<field>.mp4`` beside the run's ``run.nc``; a ``.gif`` name, or no
    encoder available, gives a GIF (the suffix becomes ``.gif``).
    ``frames``: frame indices or a ``--frames`` string (``export.parse_frames``).
    ``limits``: the colour range; default the field's range over the frames shown."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib import animation

    from .export import load_run

    ds, path = load_run(run)
    names = field_names(ds)
    if field not in names:
        raise ValueError(f"field: {field!r} is not a field of this run (have: {', '.join(names)})")
    if out is None:
        if path is None:
            raise ValueError("out: needed when animating a dataset that has no file")
        out = path.parent / f"{field}.mp4"
    out = Path(out)
    exe = ffmpeg_path()
    gif = out.suffix.lower() == ".gif" or exe is None
    if gif:
        out = out.with_suffix(".gif")
    picked = parse_frames(",".join(map(str, frames)) if isinstance(frames, list) else frames, ds.sizes["time"])
    vals = [field_values(ds, field, k) for k in picked]
    if limits is None:
        lo = min(float(np.nanmin(v)) for v in vals)
        hi = max(float(np.nanmax(v)) for v in vals)
        if not hi > lo:
            lo, hi = lo - 0.5 * max(abs(lo), 1.0), hi + 0.5 * max(abs(hi), 1.0)
    else:
        lo, hi = map(float, limits)
    d = ds.sizes["axis"]
    pos = ds.position.values
    sp = float(ds.attrs.get("spacing", 1.0))
    case = ds.attrs.get("case", "run") + (f"/{ds.attrs['variant']}" if ds.attrs.get("variant") else "")
    # the views: (axes title, x axis, y axis, particle mask or None, depth axis or None)
    if d == 2:
        views = [("", 0, 1, None, None)]
    else:
        y0 = pos[0][:, 1]
        mid = 0.5 * (y0.min() + y0.max())
        cut = np.abs(y0 - mid) <= 0.5 * sp + 1e-9 * sp
        views = [("plan view (x-y)", 0, 1, None, 2), (f"cut at y = {mid:.3g} (x-z)", 0, 2, cut, None)]
    figsize = (6.4, 4.8) if d == 2 else (11.2, 4.8)
    fig, axes = plt.subplots(1, len(views), figsize=figsize, dpi=dpi, squeeze=False)
    axes = axes[0]
    allpos = pos[picked]
    arts = []
    for ax, (title, ix, iy, mask, depth) in zip(axes, views):
        sel = allpos if mask is None else allpos[:, mask]
        x0, x1 = float(sel[..., ix].min()) - sp, float(sel[..., ix].max()) + sp
        y0_, y1 = float(sel[..., iy].min()) - sp, float(sel[..., iy].max()) + sp
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0_, y1)
        ax.set_aspect("equal")
        ax.set_xlabel(COMPONENTS[ix])
        ax.set_ylabel(COMPONENTS[iy])
        if title:
            ax.set_title(title, fontsize=9)
        sc = ax.scatter(np.zeros(1), np.zeros(1), c=np.zeros(1), cmap="viridis", vmin=lo, vmax=hi, marker="s",
                        linewidths=0)
        arts.append((sc, ix, iy, mask, depth))
    fig.colorbar(arts[0][0], ax=list(axes), label=field_label(ds, field), shrink=0.9)
    fig.canvas.draw()
    for ax, (sc, *_) in zip(axes, arts):
        # markers about one spacing across: the axes' size in points over its span in data units
        bb = ax.get_window_extent()
        (x0, x1), (y0_, y1) = ax.get_xlim(), ax.get_ylim()
        pts_per_unit = min(bb.width / (x1 - x0), bb.height / (y1 - y0_)) * 72.0 / dpi
        sc.set_sizes([(pts_per_unit * sp) ** 2])
    stamp = fig.suptitle("", fontsize=10)
    times = ds.time.values
    tunits = ds.time.attrs.get("units", "")
    if gif:
        writer = animation.PillowWriter(fps=fps)
    else:
        matplotlib.rcParams["animation.ffmpeg_path"] = exe
        writer = animation.FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.stem + ".part" + out.suffix)
    with writer.saving(fig, str(tmp), dpi):
        for k, v in zip(picked, vals):
            for sc, ix, iy, mask, depth in arts:
                p, c = pos[k], v
                if mask is not None:
                    p, c = p[mask], c[mask]
                if depth is not None:
                    order = np.argsort(p[:, depth], kind="stable")
                    p, c = p[order], c[order]
                sc.set_offsets(p[:, [ix, iy]])
                sc.set_array(c)
            stamp.set_text(f"{case}: {field}, t = {times[k]:.4g} {tunits}".rstrip())
            writer.grab_frame()
    plt.close(fig)
    tmp.replace(out)
    return out
