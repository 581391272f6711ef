"""Speed measurements: throughput after compilation, and a per-phase split.

``bench_case`` times the fused step (``advance``, what a run executes) over
``repeats`` x ``steps`` steps and reports the median. The phase split then calls
the same generated functions one at a time (neighbour search, pass 1, stress
update, pass 2, integration, diagnostics reduction), each timed on its own;
``phase_sum_over_total`` compares their sum with the fused step, so the split is
checked rather than made to add up. Work the split cannot call on its own (a
term's ``step`` code such as contact, dt control) shows as the difference.

``compile_seconds`` is the time from building the simulation to the end of its
first step, less one steady step: the numba compilation of the scene's kernels,
or their load from the on-disk cache on a second start.
"""
from __future__ import annotations

import datetime
import statistics
import time

import numpy as np

from . import __version__
from .diagnostics import layout, nblocks, reduce_state
from .integrate import Simulation, peak_rss
from .spec import Case


def _timed_steps(sim, steps, diag):
    todo = steps
    t0 = time.perf_counter()
    while todo > 0:
        done, sim.t, code, sim.amax = sim.advance(todo, np.inf, diag)
        todo -= done
        if code == 1:
            sim.rebuild()
        elif code == 2:
            raise RuntimeError("the case went unstable during the benchmark")
    return time.perf_counter() - t0


def bench_case(case: Case, steps: int = 200, repeats: int = 5) -> dict:
    import numba

    t0 = time.perf_counter()
    sim = Simulation(case)
    sim.rebuild()
    diag = np.zeros((max(steps, 1), len(sim.diag_cols)))
    sim.advance(1, np.inf, diag)
    first = time.perf_counter() - t0
    rebuilds0 = sim.rebuilds
    times = [_timed_steps(sim, steps, diag) for _ in range(repeats)]
    med = statistics.median(times)
    per_step = med / steps
    rebuild_rate = (sim.rebuilds - rebuilds0) / (steps * repeats)
    n = sim.scene.n
    phases = phase_split(sim, max(steps // 4, 10), rebuild_rate, blocks=repeats)
    total_phase = sum(phases.values())
    # least-disturbed estimates on both sides of the comparison
    fastest = min(times) / steps
    return {
        "case": case.name,
        "variant": case.variant or "base",
        "sphbench_version": __version__,
        "date": datetime.datetime.now().isoformat(timespec="seconds"),
        "particles": n,
        "threads": numba.get_num_threads(),
        "steps": steps,
        "repeats": repeats,
        "seconds_per_step": per_step,
        "particle_steps_per_second": n * steps / med,
        "pairs": sim.pairs,
        "pairs_per_second": sim.pairs * steps / med,
        "compile_seconds": max(first - per_step, 0.0),
        "peak_memory_bytes": peak_rss(),
        "rebuilds_per_step": rebuild_rate,
        "phase_seconds_per_step": phases,
        "phase_sum_over_total": total_phase / fastest,
        "repeat_seconds": times,
    }


def phase_split(sim: Simulation, steps: int, rebuild_rate: float, blocks: int = 3) -> dict:
    """Seconds per step of each phase, each called on its own: the mean over a
    block of ``steps`` steps, the fastest of ``blocks`` blocks (the fused step is
    compared by its fastest repeat, so both sides are the least disturbed)."""
    sc, st, m = sim.scene, sim.state, sim.mod
    dt = 0.1 * sc.h / float(sc.cs.max())
    lay = layout(sc.dim, len(sc.cond_names))
    part = np.zeros((nblocks(sc.n), lay["ncols"]))
    red = np.zeros(lay["ncols"])
    names = ("pass1_gradient_density", "stress_update", "pass2_acceleration", "integration", "diagnostics")
    best = {k: np.inf for k in names + ("neighbour_search",)}
    for _ in range(blocks):
        acc_t = dict.fromkeys(names, 0.0)
        for _ in range(steps):
            vals = sim.arguments(1, np.inf, None, dt=dt)
            args = {f: sc.stack.call_args(f, vals, st.extra) for f in ("pass1", "update", "pass2", "integrate")}
            t = time.perf_counter()
            m.pass1(*args["pass1"])
            t1 = time.perf_counter()
            m.update(*args["update"])
            t2 = time.perf_counter()
            m.pass2(*args["pass2"])
            if sc.stack.split:  # each pair's share for j: part of the acceleration pass
                m.pass2_reverse(vals["nstart"], vals["nmid"], vals["nmir"], sim.F, st.acc)
            t3 = time.perf_counter()
            m.integrate(*args["integrate"])
            t4 = time.perf_counter()
            reduce_state(st.x, st.v, sc.m, st.rho, st.S, sc.K, sc.G, st.P, st.acc, sc.cs, sim.xref, sc.cond,
                         len(sc.cond_names), part, red)
            t5 = time.perf_counter()
            for k, dtk in zip(names, (t1 - t, t2 - t1, t3 - t2, t4 - t3, t5 - t4)):
                acc_t[k] += dtk
        for k in names:
            best[k] = min(best[k], acc_t[k] / steps)
        t = time.perf_counter()
        sim.rebuild(adapt=False)  # no steps since the last build: not a reason to widen an auto skin
        best["neighbour_search"] = min(best["neighbour_search"], time.perf_counter() - t)
    # a rebuild happens once every so many steps: its cost per step is amortised
    best["neighbour_search"] *= rebuild_rate
    return {"neighbour_search": best.pop("neighbour_search"), **best}


def save(result: dict, root) -> "Path":
    """Append a benchmark to results/bench/ as a one-row dataset."""
    import xarray as xr

    from . import store

    ds = xr.Dataset()
    for k, v in result.items():
        if isinstance(v, dict):
            for kk, vv in v.items():
                ds[f"{k}.{kk}"] = ((), float(vv))
        elif isinstance(v, list):
            ds[k] = (("repeat",), np.asarray(v, float))
        elif isinstance(v, (int, float)):
            ds[k] = ((), v)
        else:
            ds.attrs[k] = str(v)
    stamp = result["date"].replace(":", "")
    path = root / "bench" / f"{result['case']}-{result['variant']}-{stamp}-t{result['threads']}.nc"
    store.write(ds, path)
    return path
