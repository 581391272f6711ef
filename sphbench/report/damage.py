"""Continuum damage cases: the waisted bar (A.13, linear softening) and the plate
with a hole under Grady-Kipp damage (A.12).

Both: damage maps early and late on the deformed particles (Figs 5.11, 5.12),
damaged fraction against time, and the checks that D never decreases and stays
in [0, 1] (``damage_monotone``: over every stored frame and particle).

``waisted_damage.json`` (top level: the ``report.main_variant`` run; every
variant under ``variants``):
    first_damage_x, first_damage_y   initial position of the particle with the
                                     largest D in the first frame that has any D > 0
    first_damage_time                that frame's time
    first_damage_particles           initial positions of every particle damaged then
    first_damage_width_excess        bar width at first_damage_x minus the narrowest
                                     width (0 at the waist; spacings)
    first_damage_at_waist            first_damage_width_excess <= 1 spacing
    damage_monotone, damage_in_range
    damaged_fraction                 final fraction of particles with D >= 0.5
    separated                        the particles with D < 0.99 no longer join the
                                     two ends (graph of initial neighbours <= 1.5 dx)
    peak_load, peak_load_time        largest tensile grip force (force_right_x)
    first_damaged_x, _y, _time       the same for the first particle to reach D >= 0.5
    first_damaged_width_excess, first_damaged_at_waist
    grip_end_damage, waist_damage    final mean D within 5 spacings of the bar's ends /
                                     within 5 spacings of the waist
    max_rate                         the variant's physics.damage.max_rate (null: none)
    damage_profile                   {x: initial x of each column of particles (one
                                     spacing wide), first / final: the largest D of the
                                     column in the first_damaged frame / the last frame}
    rate_sweep                       (top level, when sweeps/waisted_damage_rate has
                                     runs) {variant: lists over max_rate, sorted:
                                     max_rate, first_damaged_x, first_damaged_time,
                                     first_damaged_at_waist, first_damage_x, grip_end_damage,
                                     waist_damage, damaged_fraction, separated}

``grady_kipp_hole.json`` (top level: the Appendix loading, variants seed_K; the
same keys for the ramped 3-row grips, variants ramped_seed_K, under ``ramped``):
    damaged_fraction    {seed: final fraction of particles with D >= 0.5}
    mean_damage         {seed: final mean D}
    fully_damaged_fraction {seed: D >= 0.99}
    hole_zone_damage / edge_zone_damage {seed: mean D within 3 R of the hole centre /
                        within 5 spacings of the loaded sides}
    damaged_fraction_mean, _std, _min, _max, _spread (max - min) over seeds
    overlap_jaccard_mean  mean over seed pairs of |A & B| / |A | B| for the damaged
                        sets (D >= 0.5): 1 when the seeds damage the same particles
    first_damage_time   {seed: ...}
    damage_monotone, damage_in_range (all seeds)
    sensitivity         (when sweeps/grady_kipp_sensitivity has runs) {loading:
                        {m: [...], k: [...], points: [{m, k, seeds, damaged_fraction_mean,
                        _min, _max, _std, hole_zone_damage_mean, edge_zone_damage_mean,
                        first_damage_time_mean}, ...] over the m x k grid,
                        m_span / k_span: max - min over m (k 1.4e19) / over k (m 8.5) of
                        damaged_fraction_mean, seed_spread: the largest max - min over
                        the seeds of any point, k_reading: damaged_fraction_mean at
                        k 4.1e19 minus at 1.4e19 (m 8.5)}}
"""
from __future__ import annotations


import numpy as np
from pydantic import BaseModel, ConfigDict

from ..runs import case_of, catalogue_runs
from . import register
from .common import pdf_pages, save_page, write_json

DAMAGED = 0.5
FULL = 0.99



def _latest_by_variant(name):
    """variant -> the run of the catalogue's spec (runs.catalogue_runs)."""
    out = catalogue_runs(name)
    if not out:
        raise FileNotFoundError(f"no complete run of {name}: run `sphbench run {name}` first")
    return out


def common(ds) -> dict:
    D = ds["damage"].values
    t = ds.time.values
    mono = bool(np.all(np.diff(D, axis=0) >= 0.0))
    rng = bool(np.all((D >= 0.0) & (D <= 1.0)))
    anyd = (D > 0).any(axis=1)
    f1 = int(np.argmax(anyd)) if anyd.any() else None
    return {
        "damage_monotone": mono,
        "damage_in_range": rng,
        "damaged_fraction": float(np.mean(D[-1] >= DAMAGED)),
        "fully_damaged_fraction": float(np.mean(D[-1] >= FULL)),
        "mean_damage": float(D[-1].mean()),
        "first_damage_time": float(t[f1]) if f1 is not None else None,
        "t_end": float(t[-1]),
        "particles": int(ds.attrs["particles"]),
        "_first_frame": f1,
        "_history": (t, np.mean(D >= DAMAGED, axis=1), D.mean(axis=1), np.mean(D > 0, axis=1)),
    }


def _connected(x0, alive, radius, a, b) -> bool:
    """Do the alive particles of set a and set b share a connected component of
    the graph joining alive particles closer than ``radius`` (initial positions)?"""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    idx = np.flatnonzero(alive)
    if not len(idx):
        return False
    pairs = cKDTree(x0[idx]).query_pairs(radius, output_type="ndarray")
    n = len(idx)
    g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, lab = connected_components(g, directed=False)
    la = set(lab[a[idx]].tolist())
    lb = set(lab[b[idx]].tolist())
    return bool(la & lb)


def _force_at(ds, col):
    if col not in ds:
        return None, None
    f = ds[col].values
    ts = ds["time_of_step"].values
    return ts, f


# ---------------------------------------------------------------- waisted bar
def analyse_waisted(ds) -> dict:
    case = case_of(ds)
    out = common(ds)
    D = ds["damage"].values
    x0 = ds.position.values[0]
    shape = case.bodies[0].geometry.shape
    sp = case.spacing
    f1 = out["_first_frame"]
    from ..kernels import cubic_f

    def width(x):
        q = abs(x - (shape.x0 + 0.5 * shape.length)) / shape.waist_h
        return shape.width - 2.0 * shape.depth * cubic_f(q) / cubic_f(0.0)

    wmin = width(shape.x0 + 0.5 * shape.length)
    if f1 is not None:
        d = D[f1]
        i = int(np.argmax(d))
        out["first_damage_x"] = float(x0[i, 0])
        out["first_damage_y"] = float(x0[i, 1])
        out["first_damage_particles"] = x0[d > 0].tolist()
        excess = width(x0[i, 0]) - wmin
        out["first_damage_width_excess"] = float(excess)
        out["first_damage_at_waist"] = bool(excess <= 1.0 * sp)
    else:
        out.update(first_damage_x=None, first_damage_y=None, first_damage_particles=[],
                   first_damage_width_excess=None, first_damage_at_waist=False)
    # separation: the particles with D < FULL, joined to their initial neighbours
    # (<= 1.5 spacings), no longer connect the two ends of the bar
    out["separated"] = bool(not _connected(x0, D[-1] < FULL, 1.5 * sp,
                                           x0[:, 0] <= x0[:, 0].min() + 0.5 * sp,
                                           x0[:, 0] >= x0[:, 0].max() - 0.5 * sp))
    # the first particle to reach D >= DAMAGED (D > 0 alone can be a trace the rate
    # limit leaves where a strain fluctuation passed)
    dmg = (D >= DAMAGED).any(axis=1)
    fd = int(np.argmax(dmg)) if dmg.any() else None
    if fd is not None:
        i = int(np.argmax(D[fd]))
        out["first_damaged_x"] = float(x0[i, 0])
        out["first_damaged_y"] = float(x0[i, 1])
        out["first_damaged_time"] = float(ds.time.values[fd])
        excess = width(x0[i, 0]) - wmin
        out["first_damaged_width_excess"] = float(excess)
        out["first_damaged_at_waist"] = bool(excess <= 1.0 * sp)
    else:
        out.update(first_damaged_x=None, first_damaged_y=None, first_damaged_time=None,
                   first_damaged_width_excess=None, first_damaged_at_waist=False)
    xs = x0[:, 0]
    ends = (xs <= xs.min() + 5 * sp) | (xs >= xs.max() - 5 * sp)
    waist_x = float(case.report.get("waist_x", shape.x0 + 0.5 * shape.length))
    out["grip_end_damage"] = float(D[-1][ends].mean())
    out["waist_damage"] = float(D[-1][np.abs(xs - waist_x) <= 5 * sp].mean())
    out["max_rate"] = getattr(case.physics.damage, "max_rate", None)
    col = np.round((xs - xs.min()) / sp).astype(int)
    cx = np.array([xs[col == c].mean() for c in range(col.max() + 1)])
    def colmax(d):
        return [float(d[col == c].max()) for c in range(col.max() + 1)]
    out["damage_profile"] = {"x": cx.tolist(), "first": colmax(D[fd]) if fd is not None else None,
                             "final": colmax(D[-1])}
    ts, fr = _force_at(ds, "force_right_x")
    if fr is not None and len(fr):
        # the right grip moves +x; the bar pulls it back: tension = -force
        k = int(np.argmax(-fr))
        out["peak_load"] = float(-fr[k])
        out["peak_load_time"] = float(ts[k])
        out["_load"] = (ts, -fr)
    out["waist_width"] = float(wmin)
    out["variant"] = ds.attrs.get("variant") or "base"
    return out


# ---------------------------------------------------------------- Grady-Kipp plate
def analyse_gk(ds) -> dict:
    case = case_of(ds)
    out = common(ds)
    rep = case.report
    xc, yc = rep.get("hole_centre", [40.0, 40.0])
    R = float(rep.get("hole_radius", 10.0))
    x0 = ds.position.values[0]
    D = ds["damage"].values[-1]
    r = np.hypot(x0[:, 0] - xc, x0[:, 1] - yc)
    xmin, xmax = x0[:, 0].min(), x0[:, 0].max()
    edge = (x0[:, 0] - xmin < 5 * case.spacing) | (xmax - x0[:, 0] < 5 * case.spacing)
    out["hole_zone_damage"] = float(D[r < 3 * R].mean())
    out["edge_zone_damage"] = float(D[edge].mean())
    out["seed"] = int(case.physics.damage.seed)
    out["variant"] = ds.attrs.get("variant") or "base"
    out["_damaged_set"] = D >= DAMAGED
    return out


def maps_page(ds, title, frames):
    """Damage maps of one run at the given frames."""
    import matplotlib.pyplot as plt

    D = ds["damage"].values
    pos = ds.position.values
    t = ds.time.values
    ext = np.ptp(pos[0], axis=0)
    aspect = float(ext[1] / ext[0]) if ext[0] > 0 else 1.0
    fig, axes = plt.subplots(1, len(frames), figsize=(4.2 * len(frames), 4.2 * aspect + 1.0), squeeze=False,
                             constrained_layout=True)
    for ax, f in zip(axes[0], frames):
        sc = ax.scatter(pos[f, :, 0], pos[f, :, 1], c=D[f], s=3, cmap="inferno_r", vmin=0, vmax=1)
        ax.set_aspect("equal")
        ax.set_title(f"t = {t[f]:.0f}", fontsize=9)
        ax.tick_params(labelsize=7)
    fig.colorbar(sc, ax=axes[0].tolist(), label="damage D", shrink=0.8)
    fig.suptitle(title, fontsize=10)
    return fig


def _early_late(r, nt):
    f1 = r["_first_frame"]
    if f1 is None:
        return [nt // 2, nt - 1]
    mid = min(nt - 1, f1 + max(1, (nt - f1) // 6))
    return sorted({f1, mid, nt - 1})


def waisted_history_page(results: dict):
    """The damaged fraction and the load on the right grip of every variant against time."""
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    for v, r in results.items():
        t, frac, mean, anyd = r["_history"]
        a1.plot(t, frac, label=f"{v}: D >= {DAMAGED}")
        a1.plot(t, anyd, "--", label=f"{v}: D > 0")
        if "_load" in r:
            ts, load = r["_load"]
            a2.plot(ts, load, lw=0.8, label=f"{v} (peak {r['peak_load']:.3g} at t = {r['peak_load_time']:.0f})")
    a1.set_xlabel("time")
    a1.set_ylabel("fraction of particles")
    a1.set_title("Damaged fraction")
    a1.legend(fontsize=7)
    a1.grid(alpha=0.3)
    a2.set_xlabel("time")
    a2.set_ylabel("tension on the right grip")
    a2.set_title("Load (falls when the waist separates)")
    a2.legend(fontsize=7)
    a2.grid(alpha=0.3)
    return fig


def profile_page(results: dict, waist_x: float):
    """The largest D of each column of the bar against x, when the first particle
    reaches D >= DAMAGED (solid) and at the end (dashed), every variant."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(results), 1, figsize=(8.5, 1.9 * len(results) + 0.6), sharex=True, squeeze=False)
    for ax, (v, r) in zip(axes[:, 0], results.items()):
        pr = r["damage_profile"]
        lim = f"max_rate {r['max_rate']:g}" if r["max_rate"] is not None else "no rate limit"
        if pr["first"] is not None:
            ax.plot(pr["x"], pr["first"], "-", lw=1.2, label=f"t = {r['first_damaged_time']:.0f} (first D >= {DAMAGED})")
        ax.plot(pr["x"], pr["final"], "--", lw=0.9, label=f"t = {r['t_end']:.0f}")
        ax.axvline(waist_x, color="0.6", lw=0.8)
        ax.set_ylim(-0.03, 1.03)
        ax.set_ylabel("max D")
        ax.set_title(f"{v} ({lim})", fontsize=9)
        ax.legend(fontsize=7, loc="upper center")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("initial x (the grips at the ends, the waist at the grey line)")
    fig.suptitle("Damage profile along the bar: the largest D across it, per column", fontsize=10)
    fig.tight_layout()
    return fig


RATE_KEYS = ("first_damaged_x", "first_damaged_time", "first_damaged_at_waist", "first_damage_x",
             "grip_end_damage", "waist_damage", "damaged_fraction", "separated")


def rate_sweep() -> dict:
    """The points of sweeps/waisted_damage_rate, analysed: variant -> lists over max_rate."""
    from .inputs import sweep_runs
    from ..sweep import sweep_paths

    if "waisted_damage_rate" not in sweep_paths():
        return {}
    rows: dict[str, list] = {}
    for _, ds in sweep_runs("waisted_damage_rate"):
        r = analyse_waisted(ds)
        if r["max_rate"] is not None:
            rows.setdefault(r["variant"], []).append(r)
    out = {}
    for v, items in sorted(rows.items()):
        items.sort(key=lambda r: r["max_rate"])
        out[v] = {"max_rate": [r["max_rate"] for r in items]}
        out[v].update({k: [r[k] for r in items] for k in RATE_KEYS})
    return out


def rate_sweep_page(sweep: dict, results: dict, waist_x: float):
    """Where and when the bar first reaches D >= DAMAGED against max_rate; the runs
    without a limit as horizontal lines."""
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    for (v, s), c in zip(sweep.items(), ["C0", "C1", "C2", "C3"]):
        dist = [abs(x - waist_x) if x is not None else np.nan for x in s["first_damaged_x"]]
        tt = [t if t is not None else np.nan for t in s["first_damaged_time"]]
        a1.semilogx(s["max_rate"], dist, "o-", color=c, label=v)
        a2.semilogx(s["max_rate"], tt, "o-", color=c, label=v)
        base = results.get(v)
        if base is not None and base["first_damaged_x"] is not None:
            a1.axhline(abs(base["first_damaged_x"] - waist_x), color=c, ls=":", label=f"{v}, no limit")
            a2.axhline(base["first_damaged_time"], color=c, ls=":", label=f"{v}, no limit")
    a1.set_xlabel("max_rate (largest dD/dt)")
    a1.set_ylabel("|x - waist| of the first particle with D >= 0.5")
    a1.set_title("Where the bar damages first (0: the waist; 50: a grip)")
    a2.set_xlabel("max_rate (largest dD/dt)")
    a2.set_ylabel("time")
    a2.set_title(f"When the first particle reaches D >= {DAMAGED}")
    rates = sorted({r for s in sweep.values() for r in s["max_rate"]})
    for a in (a1, a2):
        a.set_xticks(rates, [f"{r:g}" for r in rates])
        a.minorticks_off()
        a.legend(fontsize=7)
        a.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def report_waisted(name, out_dir):
    runs = _latest_by_variant(name)
    results = {v: analyse_waisted(ds) for v, ds in runs.items()}
    sweep = rate_sweep()
    some = next(iter(runs.values()))
    main = case_of(some).report.get("main_variant", "ramped")
    main_key = main if main in results else sorted(results)[0]
    pdf = out_dir / f"{name}.pdf"
    with pdf_pages(pdf) as pages:
        for v, ds in runs.items():
            r = results[v]
            where = (f"first damage at ({r['first_damage_x']:.1f}, {r['first_damage_y']:.1f}), t = {r['first_damage_time']:.0f}, "
                     f"{'at' if r['first_damage_at_waist'] else 'NOT at'} the waist" if r["first_damage_time"] is not None
                     else "no damage")
            save_page(pages, maps_page(ds, f"{name}/{v}: {where}", _early_late(r, ds.sizes["time"])))
        save_page(pages, waisted_history_page(results))
        waist_x = float(case_of(some).report.get("waist_x", 50.0))
        save_page(pages, profile_page(results, waist_x))
        if sweep:
            save_page(pages, rate_sweep_page(sweep, results, waist_x))
    public = {v: {k: val for k, val in r.items() if not k.startswith("_")} for v, r in results.items()}
    out = dict(public[main_key])
    out["main_variant"] = main_key
    out["variants"] = public
    if sweep:
        out["rate_sweep"] = sweep
    js = write_json(out_dir / f"{name}.json", out)
    return pdf, js


def _group(variant: str) -> str:
    """'seed_3' -> 'appendix', 'ramped_seed_3' -> 'ramped'."""
    head = variant.rsplit("seed_", 1)[0].rstrip("_")
    return head or "appendix"


def seed_maps_page(group, runs, results, order):
    """The final damage of each flaw seed of one loading."""
    import matplotlib.pyplot as plt

    first = order[0]
    n = len(order)
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 3.6), squeeze=False, constrained_layout=True)
    for ax, v in zip(axes[0], order):
        dsv = runs[v]
        pos = dsv.position.values[-1]
        sc = ax.scatter(pos[:, 0], pos[:, 1], c=dsv["damage"].values[-1], s=1.2, cmap="inferno_r", vmin=0, vmax=1)
        ax.set_aspect("equal")
        ax.set_title(f"seed {results[v]['seed']}: {100 * results[v]['damaged_fraction']:.1f}% damaged", fontsize=8)
        ax.tick_params(labelsize=6)
    fig.colorbar(sc, ax=axes[0].tolist(), label="D", shrink=0.8)
    fig.suptitle(f"{group} loading: final damage for each flaw seed (t = {results[first]['t_end']:.0f})", fontsize=10)
    return fig


def _gk_summary(results, order) -> dict:
    fr = np.array([results[v]["damaged_fraction"] for v in order])
    jac = []
    for a in range(len(order)):
        for b in range(a + 1, len(order)):
            A, B = results[order[a]]["_damaged_set"], results[order[b]]["_damaged_set"]
            u = np.sum(A | B)
            jac.append(float(np.sum(A & B) / u) if u else 1.0)

    def per(key):
        return {str(results[v]["seed"]): results[v][key] for v in order}

    return {
        "damaged_fraction": per("damaged_fraction"),
        "mean_damage": per("mean_damage"),
        "fully_damaged_fraction": per("fully_damaged_fraction"),
        "hole_zone_damage": per("hole_zone_damage"),
        "edge_zone_damage": per("edge_zone_damage"),
        "first_damage_time": per("first_damage_time"),
        "damaged_fraction_mean": float(fr.mean()),
        "damaged_fraction_std": float(fr.std(ddof=1)) if len(fr) > 1 else 0.0,
        "damaged_fraction_min": float(fr.min()),
        "damaged_fraction_max": float(fr.max()),
        "damaged_fraction_spread": float(fr.max() - fr.min()),
        "overlap_jaccard_mean": float(np.mean(jac)) if jac else None,
        "damage_monotone": all(results[v]["damage_monotone"] for v in order),
        "damage_in_range": all(results[v]["damage_in_range"] for v in order),
        "seeds": len(order),
        "variants": list(order),
        "t_end": results[order[0]]["t_end"],
        "damaged_threshold": DAMAGED,
    }


def fraction_page(names, groups, results):
    """The damaged fraction of every seed of every loading against time."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for g, ls in zip(names, ["-", "--", ":", "-."]):
        for v in groups[g]:
            t, frac, mean, anyd = results[v]["_history"]
            ax.plot(t, frac, ls, label=f"{g}, seed {results[v]['seed']}")
    ax.set_xlabel("time")
    ax.set_ylabel(f"fraction of particles with D >= {DAMAGED}")
    ax.set_title("Damaged fraction against time, per flaw seed")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    return fig


M_REF, K_REF, K_OTHER = 8.5, 1.4e19, 4.1e19  # the Appendix's m, k as read, k's other reading


def _close(a, b) -> bool:
    return abs(a - b) <= 1e-6 * abs(b)


def sensitivity() -> dict:
    """The points of sweeps/grady_kipp_sensitivity, analysed: loading -> the m x k grid,
    each point over its seeds (mean, min, max, std), plus the maps' data of seed 0."""
    from .inputs import sweep_runs
    from ..sweep import sweep_paths

    if "grady_kipp_sensitivity" not in sweep_paths():
        return {}
    cells: dict[tuple, list] = {}
    maps: dict[tuple, tuple] = {}
    for _, ds in sweep_runs("grady_kipp_sensitivity"):
        dm = case_of(ds).physics.damage
        r = analyse_gk(ds)
        key = (_group(r["variant"]), float(dm.m), float(dm.k))
        cells.setdefault(key, []).append(r)
        if r["seed"] == min(q["seed"] for q in cells[key]):  # the lowest seed's map
            maps[key] = (ds.position.values[-1], ds["damage"].values[-1])
    out = {}
    for g in sorted({k[0] for k in cells}, key=lambda g: (g != "appendix", g)):
        ms = sorted({k[1] for k in cells if k[0] == g})
        ks = sorted({k[2] for k in cells if k[0] == g})
        pts = []
        for m in ms:
            for k in ks:
                rs = cells.get((g, m, k))
                if not rs:
                    continue
                fr = np.array([r["damaged_fraction"] for r in rs])
                ft = [r["first_damage_time"] for r in rs if r["first_damage_time"] is not None]
                pts.append({"m": m, "k": k, "seeds": len(rs),
                            "damaged_fraction_mean": float(fr.mean()), "damaged_fraction_min": float(fr.min()),
                            "damaged_fraction_max": float(fr.max()),
                            "damaged_fraction_std": float(fr.std(ddof=1)) if len(fr) > 1 else 0.0,
                            "hole_zone_damage_mean": float(np.mean([r["hole_zone_damage"] for r in rs])),
                            "edge_zone_damage_mean": float(np.mean([r["edge_zone_damage"] for r in rs])),
                            "first_damage_time_mean": float(np.mean(ft)) if ft else None})

        def at(m=None, k=None):
            return [p for p in pts if (m is None or _close(p["m"], m)) and (k is None or _close(p["k"], k))]

        def span(rows):
            v = [p["damaged_fraction_mean"] for p in rows]
            return float(max(v) - min(v)) if len(v) > 1 else None

        ref, other = at(M_REF, K_REF), at(M_REF, K_OTHER)
        out[g] = {"m": ms, "k": ks, "points": pts, "m_span": span(at(k=K_REF)), "k_span": span(at(m=M_REF)),
                  "seed_spread": float(max(p["damaged_fraction_max"] - p["damaged_fraction_min"] for p in pts)),
                  "k_reading": (other[0]["damaged_fraction_mean"] - ref[0]["damaged_fraction_mean"]
                                if ref and other else None),
                  "_maps": {(m, k): v for (gg, m, k), v in maps.items() if gg == g}}
    return out


def sensitivity_page(g: str, sens: dict):
    """The damaged fraction against m (a line per k) and against k (a line per m), the
    seeds' min-max drawn as a band."""
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    pts = sens["points"]
    for k, c in zip(sens["k"], ["C0", "C1", "C2", "C3", "C4"]):
        rows = [p for p in pts if _close(p["k"], k)]
        x = [p["m"] for p in rows]
        a1.plot(x, [p["damaged_fraction_mean"] for p in rows], "o-", color=c, label=f"k {k:.2g}")
        a1.fill_between(x, [p["damaged_fraction_min"] for p in rows], [p["damaged_fraction_max"] for p in rows],
                        color=c, alpha=0.2)
    for m, c in zip(sens["m"], ["C5", "C6", "C7", "C8"]):
        rows = [p for p in pts if _close(p["m"], m)]
        x = [p["k"] for p in rows]
        a2.semilogx(x, [p["damaged_fraction_mean"] for p in rows], "o-", color=c, label=f"m {m:g}")
        a2.fill_between(x, [p["damaged_fraction_min"] for p in rows], [p["damaged_fraction_max"] for p in rows],
                        color=c, alpha=0.2)
    a1.axvline(M_REF, color="0.6", lw=0.8)
    a2.axvline(K_REF, color="0.6", lw=0.8)
    a2.axvline(K_OTHER, color="0.6", lw=0.8, ls=":")
    a1.set_xlabel("Weibull m (Appendix 8.5: grey)")
    a2.set_xlabel("Weibull k per cm^2 (grey: 1.4e19, taken; dotted: 4.1e19)")
    for a in (a1, a2):
        a.set_ylabel(f"final fraction with D >= {DAMAGED}")
        a.legend(fontsize=7)
        a.grid(alpha=0.3)
    fig.suptitle(f"grady_kipp_hole, {g} loading: damaged fraction against m and k "
                 f"(mean of {pts[0]['seeds']} seeds, band: seeds' min-max)", fontsize=10)
    fig.tight_layout()
    return fig


def sensitivity_maps_page(g: str, sens: dict):
    """The final damage of the first seed at every (m, k) of the grid."""
    import matplotlib.pyplot as plt

    ms, ks, maps = sens["m"], sens["k"], sens["_maps"]
    fig, axes = plt.subplots(len(ms), len(ks), figsize=(2.6 * len(ks), 2.6 * len(ms) + 0.6), squeeze=False,
                             constrained_layout=True)
    sc = None
    for a, m in enumerate(ms):
        for b, k in enumerate(ks):
            ax = axes[a, b]
            ax.set_xticks([])
            ax.set_yticks([])
            if (m, k) not in maps:
                ax.set_axis_off()
                continue
            pos, D = maps[(m, k)]
            sc = ax.scatter(pos[:, 0], pos[:, 1], c=D, s=0.6, cmap="inferno_r", vmin=0, vmax=1)
            ax.set_aspect("equal")
            ax.set_title(f"m {m:g}, k {k:.2g}: {100 * np.mean(D >= DAMAGED):.1f}%", fontsize=7)
    if sc is not None:
        fig.colorbar(sc, ax=axes.ravel().tolist(), label="D", shrink=0.6)
    fig.suptitle(f"grady_kipp_hole, {g} loading: final damage against m (rows) and k (columns), first seed",
                 fontsize=10)
    return fig


def report_gk(name, out_dir):
    runs = _latest_by_variant(name)
    results = {v: analyse_gk(ds) for v, ds in runs.items()}
    sens = sensitivity()
    groups: dict[str, list[str]] = {}
    for v in sorted(results, key=lambda v: results[v]["seed"]):
        groups.setdefault(_group(v), []).append(v)
    names = sorted(groups, key=lambda g: (g != "appendix", g))
    pdf = out_dir / f"{name}.pdf"
    with pdf_pages(pdf) as pages:
        for g in names:
            first = groups[g][0]
            ds = runs[first]
            save_page(pages, maps_page(ds, f"{name}, {g} loading, seed {results[first]['seed']}: early and late",
                                       _early_late(results[first], ds.sizes["time"])))
            save_page(pages, seed_maps_page(g, runs, results, groups[g]))
        save_page(pages, fraction_page(names, groups, results))
        for g, sg in sens.items():
            save_page(pages, sensitivity_page(g, sg))
            save_page(pages, sensitivity_maps_page(g, sg))
    out = _gk_summary(results, groups[names[0]])
    out["loading"] = names[0]
    for g in names[1:]:
        out[g] = _gk_summary(results, groups[g])
        out[g]["loading"] = g
    if sens:
        out["sensitivity"] = {g: {k: v for k, v in sg.items() if not k.startswith("_")} for g, sg in sens.items()}
    js = write_json(out_dir / f"{name}.json", out)
    return pdf, js


class Settings(BaseModel):
    """The [report] table of waisted_damage and grady_kipp_hole: geometry and the variant the summary leads with."""

    model_config = ConfigDict(extra="forbid", strict=True)
    main_variant: str | None = None
    hole_centre: list[float] | None = None
    hole_radius: float | None = None
    plate_size: list[float] | None = None
    bar_width: float | None = None
    waist_x: float | None = None


@register("waisted_damage", settings=Settings, sweeps=("waisted_damage_rate",))
@register("grady_kipp_hole", settings=Settings, sweeps=("grady_kipp_sensitivity",))
def report(name: str, out_dir):
    if name == "grady_kipp_hole":
        return report_gk(name, out_dir)
    return report_waisted(name, out_dir)
