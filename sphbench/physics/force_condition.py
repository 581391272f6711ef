"""Prescribed forces on selected particles (``kind = "force"`` conditions).

A force condition spreads a total force F over its N selected particles in equal
shares, F(t) = F_full * min(t / ramp_time, 1) (constant when ramp_time is None),
so particle i gains the acceleration F(t) / (N m_i). The scene pre-fills three
arrays (:func:`fill`):

    fc_acc[i, a]   acceleration of particle i at full load (0 for unloaded ones)
    fc_inv[i, 0]   1 / ramp_time of the condition that loads i (0: no ramp)
    fc_clock[0, 0] the current time, written by the step snippet each step

The acceleration is added at the ``accel`` insertion point (after the internal
forces are summed into ``acc``, so the per-condition diagnostic still records the
internal force on the loaded particles) and is skipped, as every force is, for
the components a velocity condition prescribes.
"""
from __future__ import annotations

import numpy as np

from .base import Term


class ForceConditions(Term):
    def step(self, ctx):
        return "fc_clock[0, 0] = t"

    def accel(self, ctx):
        d = ctx.dim
        lines = [
            "fci = fc_inv[i, 0]",
            "fcs = 1.0",
            "if fci > 0.0:",
            "    fcs = min(fc_clock[0, 0] * fci, 1.0)",
        ]
        lines += [f"ax{a} += fcs * fc_acc[i, {a}]" for a in range(d)]
        return "\n".join(lines)


def build(case):
    if not any(c.kind == "force" for c in case.conditions):
        return None
    return ForceConditions("force_condition", arrays=("fc_acc", "fc_inv", "fc_clock"))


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
    return {"fc_acc": acc, "fc_inv": inv, "fc_clock": np.zeros((1, 1))}
