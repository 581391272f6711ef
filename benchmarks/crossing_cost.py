"""The crossing check's cost per step (integrate.Simulation._check_crossing, run after each
list rebuild) beside the step's own cost, on the cases given.

    python benchmarks/crossing_cost.py plate_hole penalty_bounce:penalty rubber_rings:stress_n6 --threads 1

Each CASE[:VARIANT] is stepped as `sphbench bench` steps it (the generated step, the lists
rebuilt when the Verlet skin asks), with the crossing check after each rebuild as the time
loop runs it; the check is timed on its own. Times are this thread's CPU time
(time.thread_time), so that other processes on a busy machine do not count: use
--threads 1, where the step runs on this thread. Prints, per case, the medians over the
repeats of the CPU seconds per step without the check, of the check per step and per
call, and their ratio.
"""
from __future__ import annotations

import argparse
import statistics
import time

import numpy as np


def measure(case, steps: int, repeats: int) -> dict:
    from sphbench.integrate import STATUS_REBUILD, STATUS_UNSTABLE, Simulation

    sim = Simulation(case)
    sim.rebuild()
    sim._check_crossing()
    diag = np.zeros((steps, len(sim.diag_cols)))
    sim.advance(1, np.inf, diag)  # compiled (or loaded) before timing
    step_s, check_s, call_s, rebuilds = [], [], [], []
    for _ in range(repeats):
        todo, t_check, nreb = steps, 0.0, 0
        t0 = time.thread_time()
        while todo > 0:
            done, sim.t, code, sim.amax = sim.advance(todo, np.inf, diag)
            todo -= done
            if code == STATUS_REBUILD:
                sim.rebuild()
                nreb += 1
                tc = time.thread_time()
                sim._check_crossing()
                t_check += time.thread_time() - tc
            elif code == STATUS_UNSTABLE:
                raise RuntimeError(f"{case.name} went unstable during the measurement")
        total = time.thread_time() - t0
        step_s.append((total - t_check) / steps)
        check_s.append(t_check / steps)
        call_s.append(t_check / max(nreb, 1))
        rebuilds.append(nreb)
    return {"particles": sim.scene.n, "checked": sim._cross is not None, "rebuilds": rebuilds,
            "step": statistics.median(step_s), "check": statistics.median(check_s),
            "call": statistics.median(call_s)}


def main() -> None:
    import numba

    from sphbench.catalogue import load_all

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cases", nargs="+", help="CASE or CASE:VARIANT (default: the case's first variant)")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    numba.set_num_threads(a.threads)
    with open("/proc/loadavg") as f:
        print("loadavg", " ".join(f.read().split()[:4]))
    for spec in a.cases:
        name, _, variant = spec.partition(":")
        case = load_all(name, variant or None, None)[0]
        r = measure(case, a.steps, a.repeats)
        what = "no check (bodies do not meet)" if not r["checked"] else \
            (f"check {r['check'] * 1e3:.4f} ms/step ({r['call'] * 1e3:.3f} ms a call) = "
             f"{r['check'] / r['step']:.1%} of the step")
        print(f"{name}/{case.variant or 'base'}: {r['particles']} particles, rebuilds {r['rebuilds']} in "
              f"{a.steps} steps, step {r['step'] * 1e3:.4f} ms CPU; {what}")


if __name__ == "__main__":
    main()
