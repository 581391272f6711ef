"""A sweep stopped by SIGTERM keeps its finished points, stores its running point as a
readable interrupted run, starts no other, and run again with --resume finishes the rest."""
import os
import signal
import subprocess
import sys
import time

import pytest

from sphbench import store, sweep
from sphbench.runs import run_id
from tests.helpers import block_toml

SWEEP = """name = "sigs"
case = "sigs"
jobs = 1
[[points]]
name = "a_short"
set = { "time.steps" = 20 }
[[points]]
name = "b_long"
set = { "time.steps" = 1000, "output.frames" = 100 }
[[points]]
name = "c_later"
set = { "time.steps" = 30 }
"""


def _sweep(env, *more):
    return subprocess.Popen([sys.executable, "-m", "sphbench.cli", "sweep", "sigs", "--jobs", "1", "--threads", "1",
                             *more], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@pytest.mark.slow
def test_sigterm_keeps_finished_points_and_resume_finishes_the_sweep(tmp_path, monkeypatch):
    cat = tmp_path / "cat"
    (cat / "sweeps").mkdir(parents=True)
    # every frame of a point writes a checkpoint, so the long point is seen running
    (cat / "sigs.toml").write_text(block_toml("sigs", size=4.0, steps=20, frames=2, more="checkpoint_seconds = 1e-6\n"))
    (cat / "sweeps" / "sigs.toml").write_text(SWEEP)
    results = tmp_path / "results"
    monkeypatch.setenv("SPHBENCH_CATALOGUE", str(cat))
    monkeypatch.setenv("SPHBENCH_RESULTS", str(results))
    env = dict(os.environ)
    _, points = sweep.expand("sigs")
    path = {p.name: store.run_dir(p.case.name, run_id(p.case)) / "run.nc" for p in points}

    proc = _sweep(env)
    try:
        for _ in range(3000):  # until the long point has stored a checkpoint: it is running
            if path["b_long"].exists() and store.readable(path["b_long"]) is None \
                    and store.run_attrs(path["b_long"]).get("status") == "interrupted":
                break
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.1)
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=300)
    finally:
        proc.kill()
    assert proc.returncode == 1, out + err
    assert "stopped (SIGTERM)" in out
    assert "point c_later: not run" in err and "point b_long: interrupted" in err
    assert store.readable(path["a_short"]) is None and store.run_attrs(path["a_short"])["status"] == "complete"
    finished = path["a_short"].read_bytes()
    assert store.readable(path["b_long"]) is None
    assert store.run_attrs(path["b_long"])["status"] == "interrupted"
    stopped_at = store.read_checkpoint(path["b_long"])["step"]
    assert 0 < stopped_at < 1000
    assert not path["c_later"].exists()
    summary = store.read(results / "sweeps" / "sigs" / "summary.nc")
    assert dict(zip(summary.point.values, summary.status.values)) == {
        "a_short": "complete", "b_long": "interrupted", "c_later": "not run"}

    again = _sweep(env, "--resume")
    out, err = again.communicate(timeout=600)
    assert again.returncode == 0, out + err
    assert "a_short: reused" in out
    assert path["a_short"].read_bytes() == finished
    attrs = store.run_attrs(path["b_long"])
    assert attrs["status"] == "complete" and int(attrs["steps"]) == 1000
    assert str(attrs["resumed_at_steps"]).split() == [str(stopped_at)]
    assert store.run_attrs(path["c_later"])["status"] == "complete"
    summary = store.read(results / "sweeps" / "sigs" / "summary.nc")
    assert set(summary.status.values) <= {"complete", "reused"}


def test_a_point_asked_to_stop_before_it_starts_is_not_run(monkeypatch):
    monkeypatch.setattr(sweep, "_STOP_ASKED", True)
    r = sweep._run_point(None, 1, False, "s", "p")
    assert r["status"] == sweep.NOT_RUN and "stopped" in r["message"]


def test_resume_is_refused_for_shipped_points():
    with pytest.raises(ValueError, match="--resume"):
        sweep.run_sweep("friction", resume=True, ship=True)
