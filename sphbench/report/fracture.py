"""Kernel-only fracture: the notched plates with a hard precipitate (A.10) and with
fibres (A.11). No damage model runs; the material comes apart where particles are
pulled beyond each other's kernel support.

Measures (from the stored frames; positions at t = 0 define the bonds):
    bonds            pairs of particles at most 1.5 spacings apart at t = 0 (lattice
                     nearest and diagonal neighbours)
    broken bond      a bond now longer than ``report.broken_length`` (default the kernel
                     support 2h): the two particles no longer interact
    separation       per particle, the fraction of its bonds that are broken (the map)
    cracks           clusters of broken bonds (their midpoints at t = 0, joined when
                     closer than 1.5 spacings); the notch crack is the cluster reaching
                     within 3 spacings of ``report.notch_tip``
    crack_path_length  the notch crack's length measured along itself: the longest
                     shortest path (through the cluster's midpoints) from its point
                     nearest the notch tip; crack_tip is that path's far end
    crack_initiation_time / _load / _stress   first frame with a notch crack, and the
                     load on the top row then (-force_top_y; stress = load / width, the
                     width being the particle columns times the spacing)
    first_failure_time / _position / _load  the first broken bond anywhere, whether or not
                     at the notch (a crack at a loaded row is a failure of the grip)
    other_cracks     clusters not connected to the notch crack at the last frame:
                     count, bonds, and the position of the largest
    peak_load, peak_load_time   largest load on the top row
  composite only (obstacles = fibres):
    renucleation     after the notch crack has reached the first fibre, the first frame
                     with a crack cluster that is not the notch crack, lies within 10
                     spacings beyond the fibre's far face (x > its largest x) and within
                     its height, away from the loaded rows: time, position (its
                     broken-bond midpoint nearest the fibre), load
    crack_reaches_fibre(_time)  the notch crack's tip came within 2 spacings of the
                     first fibre (and when)
  precipitate only:
    crack_max_deflection  largest |y - notch y| along the notch crack
    crack_passes_obstacle the notch crack reaches beyond the precipitate's largest x
"""
from __future__ import annotations


import numpy as np
from pydantic import BaseModel, ConfigDict

from ..runs import case_of, catalogue_runs
from . import register
from .common import pdf_pages, save_page, write_json

BOND_RADIUS = 1.5  # spacings
NOTCH_REACH = 3.0  # spacings
RENUCLEATION_REACH = 10.0  # spacings beyond the fibre's far face



def bonds(x0: np.ndarray, spacing: float) -> np.ndarray:
    from scipy.spatial import cKDTree

    return cKDTree(x0).query_pairs(BOND_RADIUS * spacing + 1e-9, output_type="ndarray")


def broken(pos: np.ndarray, pairs: np.ndarray, length: float) -> np.ndarray:
    d = pos[pairs[:, 0]] - pos[pairs[:, 1]]
    return np.sqrt(np.sum(d * d, axis=1)) > length


def separation(n: int, pairs: np.ndarray, brk: np.ndarray) -> np.ndarray:
    """Fraction of each particle's bonds that are broken."""
    tot = np.bincount(pairs.ravel(), minlength=n).astype(float)
    b = np.bincount(pairs[brk].ravel(), minlength=n).astype(float)
    return np.divide(b, tot, out=np.zeros(n), where=tot > 0)


def clusters(mid: np.ndarray, spacing: float):
    """Connected clusters of points closer than BOND_RADIUS spacings: (labels, graph)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    n = len(mid)
    if n == 0:
        return np.zeros(0, int), None
    pr = cKDTree(mid).query_pairs(BOND_RADIUS * spacing + 1e-9, output_type="ndarray")
    w = np.linalg.norm(mid[pr[:, 0]] - mid[pr[:, 1]], axis=1) if len(pr) else np.zeros(0)
    g = coo_matrix((w + 1e-12, (pr[:, 0], pr[:, 1])), shape=(n, n)).tocsr() if len(pr) else coo_matrix((n, n)).tocsr()
    _, lab = connected_components(g, directed=False)
    return lab, g


def path_length(mid: np.ndarray, g, members: np.ndarray, start: int):
    """Longest shortest path from ``start`` within ``members``: (length, end index)."""
    from scipy.sparse.csgraph import dijkstra

    dist = dijkstra(g, directed=False, indices=start)
    dm = np.where(np.isin(np.arange(len(mid)), members) & np.isfinite(dist), dist, -1.0)
    end = int(np.argmax(dm))
    return float(dm[end]), end


def crack_state(x0, pos_f, pairs, length, tip, spacing):
    """Broken bonds and the notch crack in one frame."""
    brk = broken(pos_f, pairs, length)
    mid = 0.5 * (x0[pairs[brk, 0]] + x0[pairs[brk, 1]])
    out = {"broken": brk, "mid": mid, "notch": np.zeros(0, int), "length": 0.0, "tip": None, "labels": None}
    if not len(mid):
        return out
    lab, g = clusters(mid, spacing)
    out["labels"] = lab
    dtip = np.linalg.norm(mid - np.asarray(tip), axis=1)
    near = dtip <= NOTCH_REACH * spacing
    if near.any():
        start = int(np.argmin(dtip))
        members = np.flatnonzero(lab == lab[start])
        L, end = path_length(mid, g, members, start)
        out.update(notch=members, length=L + float(dtip[start]), tip=mid[end].tolist())
    return out


def analyse(ds) -> dict:
    case = case_of(ds)
    rep = case.report
    sp = case.spacing
    length = float(rep.get("broken_length", 2.0 * case.h))
    tip = rep.get("notch_tip", [1.0, 0.5 * float(ds.position.values[0][:, 1].max())])
    x00 = ds.position.values[0][:, 0]
    W = float(x00.max() - x00.min() + sp)  # width carried by the loaded row (particles x spacing)
    pos = ds.position.values
    t = ds.time.values
    x0 = pos[0]
    n = len(x0)
    pairs = bonds(x0, sp)
    body = ds.body.values
    names = ds.attrs["body_names"]
    obst = [names.index(o) for o in rep.get("obstacles", []) if o in names]
    ts = ds["time_of_step"].values
    load = -ds["force_top_y"].values if "force_top_y" in ds else np.zeros_like(ts)

    def load_at(tt):
        return float(np.interp(tt, ts, load)) if len(ts) else None

    ymin, ymax = x0[:, 1].min(), x0[:, 1].max()
    hist = {"time": [], "crack_length": [], "broken_bonds": [], "load": []}
    seps = []
    init_f = first_f = renuc = reached = None
    first_pos = None
    o1 = None
    if obst:
        m1 = body == obst[0]
        o1 = {"xmin": float(x0[m1, 0].min()), "xmax": float(x0[m1, 0].max()),
              "ymin": float(x0[m1, 1].min()), "ymax": float(x0[m1, 1].max())}
    states = []
    for f in range(len(t)):
        st = crack_state(x0, pos[f], pairs, length, tip, sp)
        states.append(st)
        seps.append(separation(n, pairs, st["broken"]))
        hist["time"].append(float(t[f]))
        hist["crack_length"].append(st["length"])
        hist["broken_bonds"].append(int(st["broken"].sum()))
        hist["load"].append(load_at(t[f]))
        if first_f is None and st["broken"].any():
            first_f = f
            first_pos = st["mid"][0].tolist()
        if init_f is None and len(st["notch"]):
            init_f = f
        if st["tip"] is not None and o1 is not None and reached is None and st["tip"][0] >= o1["xmin"] - 2 * sp:
            reached = f
        if (renuc is None and reached is not None and st["labels"] is not None
                and rep.get("renucleation", False)):
            mid, lab = st["mid"], st["labels"]
            notch_labels = set(lab[st["notch"]].tolist())
            beyond = ((mid[:, 0] > o1["xmax"]) & (mid[:, 0] <= o1["xmax"] + RENUCLEATION_REACH * sp)
                      & (mid[:, 1] >= o1["ymin"]) & (mid[:, 1] <= o1["ymax"])
                      & (mid[:, 1] > ymin + NOTCH_REACH * sp) & (mid[:, 1] < ymax - NOTCH_REACH * sp))
            cand = [k for k in np.flatnonzero(beyond) if lab[k] not in notch_labels]
            if cand:
                k = min(cand, key=lambda k: mid[k, 0])
                renuc = {"time": float(t[f]), "position": mid[k].tolist(), "load": load_at(t[f]),
                         "stress": load_at(t[f]) / W}
    last = states[-1]
    out = {
        "variant": ds.attrs.get("variant") or "base",
        "particles": n,
        "broken_length": length,
        "bonds": int(len(pairs)),
        "crack_initiation_time": float(t[init_f]) if init_f is not None else None,
        "crack_initiation_load": load_at(t[init_f]) if init_f is not None else None,
        "crack_initiation_stress": load_at(t[init_f]) / W if init_f is not None else None,
        "first_failure_time": float(t[first_f]) if first_f is not None else None,
        "first_failure_position": first_pos,
        "first_failure_load": load_at(t[first_f]) if first_f is not None else None,
        "first_failure_at_notch": bool(first_f is not None and init_f == first_f),
        "crack_path_length": last["length"],
        "crack_tip": last["tip"],
        "broken_bonds": int(last["broken"].sum()),
        "peak_load": float(load.max()) if len(load) else None,
        "peak_load_time": float(ts[int(np.argmax(load))]) if len(load) else None,
        "peak_stress": float(load.max()) / W if len(load) else None,
        "t_end": float(t[-1]),
    }
    # cracks not connected to the notch crack at the end
    if last["labels"] is not None:
        lab = last["labels"]
        notch_labels = set(lab[last["notch"]].tolist()) if len(last["notch"]) else set()
        others = [k for k in np.unique(lab) if k not in notch_labels]
        sizes = {k: int(np.sum(lab == k)) for k in others}
        out["other_cracks"] = len(others)
        out["other_crack_bonds"] = int(sum(sizes.values()))
        if others:
            big = max(others, key=lambda k: sizes[k])
            out["largest_other_crack"] = last["mid"][lab == big].mean(axis=0).tolist()
            out["other_cracks_at_loaded_rows"] = int(sum(
                1 for k in others if np.any((last["mid"][lab == k][:, 1] < ymin + NOTCH_REACH * sp)
                                            | (last["mid"][lab == k][:, 1] > ymax - NOTCH_REACH * sp))))
    else:
        out["other_cracks"] = 0
        out["other_crack_bonds"] = 0
    if o1 is not None:
        if rep.get("renucleation", False):
            out["renucleation"] = renuc is not None
            out["renucleation_detail"] = renuc
            out["crack_reaches_fibre"] = reached is not None
            out["crack_reaches_fibre_time"] = float(t[reached]) if reached is not None else None
        else:
            nm = last["mid"][last["notch"]] if len(last["notch"]) else np.zeros((0, 2))
            out["crack_max_deflection"] = float(np.max(np.abs(nm[:, 1] - tip[1]))) if len(nm) else None
            out["crack_passes_obstacle"] = bool(len(nm) and nm[:, 0].max() > o1["xmax"])
        out["obstacle_box"] = o1
    out["_hist"] = hist
    out["_seps"] = seps
    out["_states"] = states
    out["_obst"] = obst
    out["_load"] = (ts, load)
    return out


def separation_page(name: str, v: str, ds, r: dict):
    """Separation maps of one variant at six frames from just before the first broken bond to the end."""
    import matplotlib.pyplot as plt

    pos = ds.position.values
    t = ds.time.values
    nt = len(t)
    f0 = r["_states"] and next((f for f, s in enumerate(r["_states"]) if s["broken"].any()), nt - 1)
    frames = sorted(set(int(round(f)) for f in np.linspace(max(0, f0 - 2), nt - 1, 6)))
    fig, axes = plt.subplots(2, 3, figsize=(12, 8.5), constrained_layout=True)
    body = ds.body.values
    for ax, f in zip(axes.ravel(), frames):
        sep = r["_seps"][f]
        ax.scatter(pos[f, :, 0], pos[f, :, 1], c=sep, s=1.5, cmap="inferno_r", vmin=0, vmax=0.5)
        for k in r["_obst"]:
            m = body == k
            ax.scatter(pos[f, m, 0], pos[f, m, 1], s=1.5, c="tab:blue", alpha=0.35)
        st = r["_states"][f]
        ax.set_title(f"t = {t[f]:.0f}: {int(st['broken'].sum())} broken bonds, notch crack "
                     f"{st['length']:.1f}", fontsize=8)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=6)
    fig.suptitle(f"{name}/{v}: separation (fraction of a particle's bonds beyond {r['broken_length']:.1f}); "
                 f"blue: stiff inclusion", fontsize=9)
    return fig


def load_crack_page(results: dict):
    """The load on the top row and the crack growth of every variant against time."""
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for v, r in results.items():
        ts, load = r["_load"]
        a1.plot(ts, load, lw=0.8, label=v)
        if r["crack_initiation_time"] is not None:
            a1.axvline(r["crack_initiation_time"], ls="--", lw=0.8, color="k")
        if r["first_failure_time"] is not None:
            a1.axvline(r["first_failure_time"], ls=":", lw=0.8, color="r")
        h = r["_hist"]
        a2.plot(h["time"], h["crack_length"], "o-", ms=3, label=f"{v}: notch crack length")
        a2.plot(h["time"], np.asarray(h["broken_bonds"]) / 3.0, "--", label=f"{v}: broken bonds / 3")
    a1.set_xlabel("time")
    a1.set_ylabel("load on the top row")
    a1.set_title("Load (dashed: notch crack starts; dotted red: first broken bond)", fontsize=9)
    a1.legend(fontsize=7)
    a1.grid(alpha=0.3)
    a2.set_xlabel("time")
    a2.set_ylabel("spacings")
    a2.set_title("Crack growth", fontsize=9)
    a2.legend(fontsize=7)
    a2.grid(alpha=0.3)
    return fig


class Settings(BaseModel):
    """The [report] table of hard_precipitate and fibre_composite: notch tip, plate, obstacle bodies, crack rules."""

    model_config = ConfigDict(extra="forbid", strict=True)
    notch_tip: list[float] | None = None
    plate_size: list[float] | None = None
    obstacles: list[str] | None = None
    renucleation: bool | None = None
    broken_length: float | None = None
    main_variant: str | None = None


@register("hard_precipitate", "fibre_composite", settings=Settings)
def report(name: str, out_dir):
    runs = catalogue_runs(name)
    if not runs:
        raise FileNotFoundError(f"no complete run of {name}: run `sphbench run {name}` first")
    results = {v: analyse(ds) for v, ds in runs.items()}
    some = next(iter(runs.values()))
    main = case_of(some).report.get("main_variant")
    main_key = main if main in results else sorted(results)[0]
    pdf = out_dir / f"{name}.pdf"
    with pdf_pages(pdf) as pages:
        for v, ds in runs.items():
            save_page(pages, separation_page(name, v, ds, results[v]))
        save_page(pages, load_crack_page(results))
    public = {v: {k: val for k, val in r.items() if not k.startswith("_")} for v, r in results.items()}
    for v, r in results.items():
        public[v]["crack_length_history"] = {k: r["_hist"][k] for k in ("time", "crack_length", "broken_bonds", "load")}
    out = dict(public[main_key])
    out["main_variant"] = main_key
    out["variants"] = public
    js = write_json(out_dir / f"{name}.json", out)
    return pdf, js
