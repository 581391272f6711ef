"""Time schedules of prescribed velocities (``schedule`` of a velocity condition).

A velocity condition with ``schedule = [[t0, f0], [t1, f1], ...]`` prescribes
``velocity * f(t)``, f piecewise linear through the points (held at f0 before
t0 and at the last value after the last time; two points at the same time make
a jump). An indenter driven down and then withdrawn is
``[[0, 1], [T, 1], [T, -1], [2T, -1]]``.

Each step prescribes the factor's mean over the step, [t, t + dt] (the exact
integral of the piecewise-linear f), so the prescribed particles move by exactly
the scheduled displacement, breaks inside a step included. The step snippet
touches only the scheduled particles; a scene without schedules has no such term.

Arrays (pre-filled by :meth:`Schedule.scene_arrays`):
    sched_idx (m,)       scheduled particles
    sched_k (m,)         which schedule each follows
    sched_v0 (m, d)      the condition's velocity (NaN for a free component)
    sched_t, sched_f     (schedules, points) times and factors, padded
    sched_np (schedules,) number of points of each
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..geometry import select
from .base import Term


@njit(cache=True)
def schedule_factor(t, ts, fs, npts):
    if t < ts[0]:
        return fs[0]
    for k in range(npts - 1):
        t0 = ts[k]
        t1 = ts[k + 1]
        if t < t1:
            if t1 > t0:
                return fs[k] + (fs[k + 1] - fs[k]) * (t - t0) / (t1 - t0)
            return fs[k + 1]
    return fs[npts - 1]


@njit(cache=True)
def schedule_integral(t, ts, fs, npts):
    """Integral of the factor from 0 to t (times >= 0)."""
    acc = 0.0
    ta = 0.0
    fa = fs[0]
    for k in range(npts):
        tb = ts[k]
        fb = fs[k]
        if tb > ta:
            if t <= tb:
                return acc + 0.5 * (fa + fa + (fb - fa) * (t - ta) / (tb - ta)) * (t - ta)
            acc += 0.5 * (fa + fb) * (tb - ta)
            ta = tb
        fa = fb
    return acc + fa * (t - ta)


@njit(cache=True)
def schedule_mean(t0, t1, ts, fs, npts):
    """Mean factor over [t0, t1]: a step moves the particles by exactly the
    scheduled displacement, breaks inside the step included."""
    if t1 > t0:
        return (schedule_integral(t1, ts, fs, npts) - schedule_integral(t0, ts, fs, npts)) / (t1 - t0)
    return schedule_factor(t0, ts, fs, npts)


def factor(schedule, t: float) -> float:
    """Plain-Python value of a schedule at time t (for reports and tests)."""
    ts = np.array([p[0] for p in schedule], float)
    fs = np.array([p[1] for p in schedule], float)
    return float(schedule_factor(float(t), ts, fs, len(ts)))


def displacement(schedule, velocity: float, t) -> np.ndarray:
    """Integral of velocity * f over [0, t] (vectorised over t; times >= 0)."""
    ts = [float(p[0]) for p in schedule]
    fs = [float(p[1]) for p in schedule]
    if ts[0] > 0.0:
        ts, fs = [0.0] + ts, [fs[0]] + fs
    t = np.atleast_1d(np.asarray(t, float))
    out = np.zeros_like(t)
    for a, b, fa, fb in zip(ts[:-1], ts[1:], fs[:-1], fs[1:]):
        if b <= a:
            continue  # a jump
        lo = np.clip(t, a, b)
        flo = fa + (fb - fa) * (lo - a) / (b - a)
        out += 0.5 * (fa + flo) * (lo - a)
    out += fs[-1] * np.clip(t - ts[-1], 0.0, None)
    return velocity * out


class Schedule(Term):
    def step(self, ctx):
        d = ctx.dim
        return f"""for sc_q in range(sched_idx.shape[0]):
    sc_i = sched_idx[sc_q]
    sc_k = sched_k[sc_q]
    sc_f = schedule_mean(t, t + dt, sched_t[sc_k], sched_f[sc_k], sched_np[sc_k])
    for sc_a in range({d}):
        if vmask[sc_i, sc_a] and not np.isnan(sched_v0[sc_q, sc_a]):
            vpres[sc_i, sc_a] = sched_v0[sc_q, sc_a] * sc_f"""

    def scene_arrays(self, scene) -> dict:
        case = scene.case
        d = scene.dim
        idx, ks, v0 = [], [], []
        scheds = []
        for k, c in enumerate(case.conditions):
            if getattr(c, "kind", "velocity") != "velocity" or not getattr(c, "schedule", None):
                continue
            bi = scene.body_names.index(c.body)
            members = np.flatnonzero(scene.body == bi)
            pick = members[select(case.spacing, c.select, scene.x[members])]
            f0 = factor(c.schedule, 0.0)
            vel = np.array([np.nan if e is None else float(e) for e in c.velocity])
            for i in pick:
                idx.append(i)
                ks.append(len(scheds))
                v0.append(vel)
                # start with the scheduled velocity
                for a in range(d):
                    if not np.isnan(vel[a]):
                        scene.v[i, a] = vel[a] * f0
                        scene.vpres[i, a] = vel[a] * f0
            scheds.append(c.schedule)
        npt = max(len(s) for s in scheds)
        st = np.zeros((len(scheds), npt))
        sf = np.zeros((len(scheds), npt))
        for k, s in enumerate(scheds):
            st[k, : len(s)] = [p[0] for p in s]
            sf[k, : len(s)] = [p[1] for p in s]
        return {"sched_idx": np.array(idx, np.int64), "sched_k": np.array(ks, np.int64),
                "sched_v0": np.array(v0, float).reshape(len(idx), d), "sched_t": st, "sched_f": sf,
                "sched_np": np.array([len(s) for s in scheds], np.int64)}


def build(case):
    # velocity schedules only (a force condition's schedule is physics/force_condition.py's)
    if not any(getattr(c, "kind", "velocity") == "velocity" and getattr(c, "schedule", None) for c in case.conditions):
        return None
    return Schedule("schedule", imports="from sphbench.physics.schedule import schedule_mean", arrays=("sched_idx", "sched_k", "sched_v0", "sched_t", "sched_f", "sched_np"))
