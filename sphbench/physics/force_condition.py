"""Prescribed forces on selected particles (``kind = "force"`` conditions).

A force condition spreads a total force F over its N selected particles in equal
shares, F(t) = F_full * min(t / ramp_time, 1) (constant when ramp_time is None),
so particle i gains the acceleration F(t) / (N m_i). The scene pre-fills three
arrays (:func:`fill`):

    fc_acc[i, a]   acceleration of particle i at full load (0 for unloaded ones)
    fc_inv[i, 0]   1 / ramp_time of the condition that loads i (0: no ramp)
    fc_clock[0, 0] the current time, written by the step snippet each step

A condition with a ``schedule`` ([[t, factor], ...], piecewise linear, held before the
first and after the last point) takes F(t) = F_full * factor(t) instead; only then the
step also evaluates each schedule once (``fc_fac``) and the particles it loads read
their condition's factor through ``fc_sidx`` (-1 for the others):

    fc_sidx[i, 0]  schedule of the condition that loads i, or -1
    fc_st, fc_sf   (schedules, points) times and factors; fc_sn[k, 0] points of schedule k

The acceleration is added at the ``accel`` insertion point (after the internal
forces are summed into ``acc``, so the per-condition diagnostic still records the
internal force on the loaded particles) and is skipped, as every force is, for
the components a velocity condition prescribes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Term


@dataclass
class ForceConditions(Term):
    scheduled: bool = False  # some condition has a schedule

    def step(self, ctx):
        if not self.scheduled:
            return "fc_clock[0, 0] = t"
        return """fc_clock[0, 0] = t
for fck in range(fc_fac.shape[0]):
    fc_fac[fck, 0] = schedule_factor(t, fc_st[fck], fc_sf[fck], fc_sn[fck, 0])"""

    def accel(self, ctx):
        d = ctx.dim
        lines = [
            "fci = fc_inv[i, 0]",
            "fcs = 1.0",
            "if fci > 0.0:",
            "    fcs = min(fc_clock[0, 0] * fci, 1.0)",
        ]
        if self.scheduled:
            lines += ["fck = fc_sidx[i, 0]", "if fck >= 0:", "    fcs = fc_fac[fck, 0]"]
        lines += [f"ax{a} += fcs * fc_acc[i, {a}]" for a in range(d)]
        return "\n".join(lines)


def build(case):
    forces = [c for c in case.conditions if c.kind == "force"]
    if not forces:
        return None
    if not any(c.schedule for c in forces):
        return ForceConditions("force_condition", arrays=("fc_acc", "fc_inv", "fc_clock"))
    return ForceConditions("force_condition", arrays=("fc_acc", "fc_inv", "fc_clock", "fc_sidx", "fc_fac", "fc_st",
                                                      "fc_sf", "fc_sn"),
                           imports="from sphbench.physics.schedule import schedule_factor", scheduled=True)


def fill(n: int, d: int, m: np.ndarray, loads: list) -> dict:
    """Arrays for the term from ``loads``: (condition index, particle indices, condition).
    Two ramped conditions with different ramp times may not share a particle."""
    acc = np.zeros((n, d))
    inv = np.zeros((n, 1))
    ramp = np.full(n, np.nan)
    for k, pick, c in loads:
        share = np.asarray(c.force, float) / len(pick)
        acc[pick] += share[None, :] / m[pick, None]
        r = 0.0 if c.ramp_time is None else 1.0 / c.ramp_time
        clash = np.isfinite(ramp[pick]) & (ramp[pick] != r)
        if clash.any():
            raise ValueError(f"conditions.{k}.ramp_time: selects particles another force condition "
                             f"ramps differently; force conditions that overlap must share ramp_time")
        ramp[pick] = r
        inv[pick, 0] = r
    out = {"fc_acc": acc, "fc_inv": inv, "fc_clock": np.zeros((1, 1))}
    scheds = [(pick, c.schedule) for _, pick, c in loads if c.schedule]
    if scheds:
        npt = max(len(sc) for _, sc in scheds)
        sidx = np.full((n, 1), -1, np.int64)
        st, sf = np.zeros((len(scheds), npt)), np.zeros((len(scheds), npt))
        sn = np.zeros((len(scheds), 1), np.int64)
        for k, (pick, sc) in enumerate(scheds):
            if np.any(sidx[pick, 0] >= 0):
                raise ValueError("conditions: two scheduled force conditions select one particle; "
                                 "give them one condition")
            sidx[pick, 0] = k
            st[k, : len(sc)] = [p[0] for p in sc]
            sf[k, : len(sc)] = [p[1] for p in sc]
            sn[k, 0] = len(sc)
        out.update(fc_sidx=sidx, fc_fac=np.zeros((len(scheds), 1)), fc_st=st, fc_sf=sf, fc_sn=sn)
    return out
