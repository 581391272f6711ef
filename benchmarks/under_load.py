"""`sphbench bench` throughput with other CPU-bound processes running: the default thread
count (runner.default_threads, chosen from the load) against fixed 1 and 2 threads.

    python benchmarks/under_load.py --competitors 1 --rounds 3 --steps 100 --repeats 3

The setting ``2-spin`` is 2 threads with libgomp's own spin count (GOMP_SPINCOUNT=300000,
its default when nothing sets it) instead of the passive wait (OMP_WAIT_POLICY=passive)
that ``import sphbench`` sets: the behaviour of numba's OpenMP layer without that setting,
for comparison; ``2-spin10k`` and ``2-spin1k`` are shorter spins.

Starts ``--competitors`` busy-loop processes, then runs ``sphbench bench CASE --json`` once
per thread setting per round, the settings interleaved so that a change of the machine's
other load hits each alike, and prints each setting's median particle-steps/s with the
threads it ran on and /proc/loadavg before each bench (how busy the machine was).
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

# name -> (bench arguments, environment)
SETTINGS = {"default": ([], {}), "1": (["--threads", "1"], {}), "2": (["--threads", "2"], {}),
            "2-spin": (["--threads", "2"], {"GOMP_SPINCOUNT": "300000"}),
            "2-spin10k": (["--threads", "2"], {"GOMP_SPINCOUNT": "10000"}),
            "2-spin1k": (["--threads", "2"], {"GOMP_SPINCOUNT": "1000"})}


def loadavg() -> str:
    try:
        with open("/proc/loadavg") as f:
            return " ".join(f.read().split()[:4])
    except OSError:
        return "?"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="plate_hole")
    ap.add_argument("--competitors", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--settings", default="default,1,2,2-spin", help="comma-separated of: " + ", ".join(SETTINGS))
    a = ap.parse_args()
    settings = a.settings.split(",")
    busy = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(a.competitors)]
    env = {**os.environ, "SPHBENCH_RESULTS": os.environ.get("SPHBENCH_RESULTS", tempfile.mkdtemp())}
    rates: dict = {s: [] for s in settings}
    threads: dict = {s: [] for s in settings}
    try:
        for r in range(a.rounds):
            for s in settings:
                before = loadavg()
                args, more = SETTINGS[s]
                out = subprocess.run([sys.executable, "-m", "sphbench.cli", "bench", a.case, "--json", "--steps",
                                      str(a.steps), "--repeats", str(a.repeats), *args],
                                     env={**env, **more}, capture_output=True, text=True, check=True)
                res = json.loads(out.stdout)
                rates[s].append(res["particle_steps_per_second"])
                threads[s].append(res["threads"])
                print(f"round {r + 1} {s:8s} threads {res['threads']}  {res['particle_steps_per_second']:.3g} "
                      f"particle-steps/s  (loadavg before: {before})", flush=True)
    finally:
        for p in busy:
            p.kill()
    for s in settings:
        print(f"{s:8s} threads {threads[s]}  median {statistics.median(rates[s]):.3g} particle-steps/s  "
              f"({', '.join(f'{x:.3g}' for x in rates[s])})")


if __name__ == "__main__":
    main()
