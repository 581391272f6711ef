"""SIGKILL at random moments of `sphbench run` and `sphbench sweep` (subprocesses, killed
with their workers): no completed result is lost or changed, no file reads as complete
unless it is, an interrupted run resumes to the same bits as an uninterrupted one, and a
sweep run again finishes the points that remain, reusing those already complete."""
import hashlib
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from sphbench import store

STEPS = 20000
FRAMES = 120
CASE = f"""name = "killme"
description = "a small block for the kill test"
[[bodies]]
name = "b"
velocity = [0.01, 0.005]
spin = 0.002
[bodies.geometry.shape]
kind = "rectangle"
origin = [0.0, 0.0]
size = [8.0, 8.0]
[physics]
viscosity = {{ alpha = 1.0, beta = 0.0 }}
[time]
steps = {STEPS}
[output]
frames = {FRAMES}
checkpoint_seconds = 0.2
"""
SWEEP = """name = "killme"
case = "killme"
description = "four points of the kill test"
[grid]
"physics.viscosity.alpha" = [0.5, 1.0, 1.5, 2.0]
"time.steps" = [1500]
"""
ROOT = Path(__file__).resolve().parents[1]


def _env(tmp):
    cat = tmp / "catalogue"
    (cat / "sweeps").mkdir(parents=True, exist_ok=True)
    (cat / "killme.toml").write_text(CASE)
    (cat / "sweeps" / "killme.toml").write_text(SWEEP)
    return {**os.environ, "SPHBENCH_CATALOGUE": str(cat), "SPHBENCH_RESULTS": str(tmp / "results"),
            "NUMBA_NUM_THREADS": "2", "PYTHONPATH": str(ROOT)}


def _cli(env, *args):
    return [sys.executable, "-m", "sphbench.cli", *args]


def _start(env, *args):
    return subprocess.Popen(_cli(env, *args), env=env, cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, start_new_session=True)


def _kill_after(proc, seconds):
    """SIGKILL the process and its workers after ``seconds`` (or when it ends); its return code."""
    try:
        proc.wait(timeout=seconds)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    try:
        os.killpg(proc.pid, signal.SIGKILL)  # workers left behind by an ended parent
    except ProcessLookupError:
        pass
    proc.stderr.close()
    return proc.returncode


def _complete(results: Path) -> dict:
    """Check every stored file and return path -> digest of the complete runs. A file
    reads as complete only when it is whole: all its steps and frames."""
    out = {}
    for p in sorted(results.rglob("*.nc")):
        why = store.readable(p) if p.name != "summary.nc" else None
        assert why is None, why
        if p.name == "summary.nc":
            store.read(p)
            continue
        a = store.run_attrs(p)
        assert a["status"] in ("complete", "interrupted"), (p, a["status"])
        if a["status"] == "complete":
            ds = store.read(p)
            want = STEPS if "sweep" not in a else 1500
            assert int(a["steps"]) == want and int(ds.frame_step.values[-1]) == want, p
            assert ds.sizes["time"] == FRAMES + 1, p
            out[p] = _digest(ds)
    return out


def _digest(ds) -> str:
    """What a complete result is: its spec and every value (not its timing attributes,
    which a forced rerun that completes changes)."""
    h = hashlib.sha256(ds.attrs["spec_hash"].encode())
    for v in sorted(ds.data_vars):
        h.update(v.encode())
        h.update(np.ascontiguousarray(ds[v].values).tobytes())
    return h.hexdigest()


def _check_kept(before: dict, after: dict):
    for p, digest in before.items():
        assert after.get(p) == digest, f"{p}: a complete result was lost or changed"


def _timed(env, *args):
    t = time.perf_counter()
    r = subprocess.run(_cli(env, *args), env=env, cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    return time.perf_counter() - t


def _kills(tmp_path, run_kills: int, sweep_kills: int, seed: int = 16):
    """Kill moments are drawn uniformly over the whole life of the process (start-up,
    compilation or cache loading, the time loop, checkpoint and final writes), scaled by
    the wall time of an uninterrupted run of the same command measured first."""
    rnd = random.Random(seed)
    env = _env(tmp_path)
    results = tmp_path / "results"
    ref_env = {**env, "SPHBENCH_RESULTS": str(tmp_path / "reference")}
    wall = _timed(ref_env, "run", "killme", "--quiet", "--threads", "1")  # the reference, never interrupted
    (ref_path,) = (tmp_path / "reference").glob("killme/base-*/run.nc")
    ref = store.read(ref_path)
    kept: dict = {}
    finished = False
    resumable = 0  # kills after which a checkpoint further on than before was there to resume from
    last_step = 0
    for k in range(run_kills):
        args = ["run", "killme", "--quiet", "--threads", "1"] + (["--force"] if finished else ["--resume"])
        rc = _kill_after(_start(env, *args), rnd.uniform(0.1, 1.0) * wall)
        finished = finished or rc == 0
        for p in results.glob("killme/base-*/run*.nc"):
            ck = store.read_checkpoint(p) if store.run_attrs(p)["status"] == "interrupted" else None
            if ck is not None and ck["step"] > last_step:
                resumable, last_step = resumable + 1, ck["step"]
        now = _complete(results)
        _check_kept(kept, now)
        kept = now
    if not finished:
        _timed(env, "run", "killme", "--quiet", "--threads", "1", "--resume")
    (final,) = results.glob("killme/base-*/run.nc")
    got = store.read(final)
    assert got.attrs["status"] == "complete"
    for v in ref.data_vars:  # resumed after kills, the same bits as never interrupted
        np.testing.assert_array_equal(got[v].values, ref[v].values, err_msg=v)
    kept = _complete(results)
    sweep_wall = _timed(ref_env, "sweep", "killme", "--jobs", "2")
    for k in range(sweep_kills):
        _kill_after(_start(env, "sweep", "killme", "--jobs", "2"), rnd.uniform(0.1, 1.0) * sweep_wall)
        now = _complete(results)
        _check_kept(kept, now)
        kept = now
    last = subprocess.run(_cli(env, "sweep", "killme", "--jobs", "2"), env=env, cwd=ROOT, capture_output=True,
                          text=True, timeout=900)
    assert last.returncode == 0, last.stderr
    summary = store.read(results / "sweeps" / "killme" / "summary.nc")
    assert summary.sizes["point"] == 4
    assert set(summary.status.values) <= {"complete", "reused"}
    done_before = {str(p) for p in kept}
    for st, path in zip(summary.status.values, summary.run_path.values):
        if str(path) in done_before:
            assert st == "reused", path  # a point complete before is not run again
    _check_kept(kept, _complete(results))
    return resumable


def test_sigkill_during_run_and_sweep(tmp_path):
    """A light form: a few kills of each."""
    _kills(tmp_path, run_kills=2, sweep_kills=1)


@pytest.mark.slow
def test_twenty_sigkills(tmp_path):
    resumed = _kills(tmp_path, run_kills=10, sweep_kills=10, seed=1616)
    assert resumed >= 1  # some kills fell in the time loop, after a checkpoint
