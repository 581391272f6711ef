"""`run --resume`: a run stopped by a signal and resumed from its checkpoint equals, bit
for bit, the same run never interrupted (a plate, a contact case, a damage case)."""
import os
import signal

import numpy as np
import pytest

from sphbench import store
from sphbench.catalogue import resolve
from sphbench.integrate import Simulation

pytestmark = pytest.mark.usefixtures("one_thread")

CASES = {
    "plate": ("plate_hole", "corrected", {"spacing": 4.0, "time": {"t_end": 60.0}, "output": {"frames": 12}}),
    "contact": ("penalty_bounce", "penalty", {"time": {"t_end": 250.0}, "output": {"frames": 5}}),
    "damage": ("grady_kipp_hole", None, {"spacing": 4.0, "output": {"frames": 5},
                                         "conditions": {"0": {"velocity": [-0.004, 0.0]},
                                                        "1": {"velocity": [0.004, 0.0]}}}),
}


def _interrupt_at(fraction):
    """A progress callback that sends this process SIGTERM once the run is past ``fraction``."""
    sent = []

    def prog(f):
        if f >= fraction and not sent:
            sent.append(f)
            os.kill(os.getpid(), signal.SIGTERM)
    return prog


def assert_same_run(a, b):
    assert set(a.data_vars) == set(b.data_vars)
    for v in a.data_vars:
        np.testing.assert_array_equal(a[v].values, b[v].values, err_msg=v)
    for k in ("status", "steps", "rebuilds", "verlet_skin", "spec_hash", "dt_min", "dt_max"):
        assert a.attrs[k] == b.attrs[k], k


@pytest.mark.parametrize("kind", list(CASES))
def test_resumed_run_equals_uninterrupted(kind, tmp_path):
    name, variant, ov = CASES[kind]
    case = resolve(name, variant, ov)
    whole = Simulation(case).run(tmp_path / "whole")
    assert whole.status == "complete"
    if kind == "damage":  # the damage state is exercised: some particle is damaged by the end
        assert whole.dataset["damage"].values[-1].max() > 0.0
    if kind == "contact":  # the ball meets the wall around the interruption and comes back
        ds = whole.dataset
        vx = ds.velocity.values[:, ds.body.values == 1, 0].mean(axis=1)
        assert vx[0] < 0.0 < vx[-1]
    cut = Simulation(case).run(tmp_path / "cut", progress=_interrupt_at(0.4))
    assert cut.status == "interrupted" and "SIGTERM" in cut.message and "--resume" in cut.message
    assert 0 < cut.steps < whole.steps
    assert store.read_checkpoint(tmp_path / "cut" / "run.nc") is not None
    # a second interruption, of the resumed run, then the rest
    again = Simulation(case).run(tmp_path / "cut", progress=_interrupt_at(0.75), resume=True)
    assert again.status == "interrupted" and cut.steps < again.steps < whole.steps
    done = Simulation(case).run(tmp_path / "cut", resume=True)
    assert done.status == "complete" and done.steps == whole.steps
    back = store.read(tmp_path / "cut" / "run.nc")
    assert_same_run(back, store.read(tmp_path / "whole" / "run.nc"))
    assert back.attrs["resumed_at_steps"] == f"{cut.steps} {again.steps}"
    assert store.read_checkpoint(tmp_path / "cut" / "run.nc") is None  # a complete run keeps no state


def test_resume_without_checkpoint_runs_from_the_start(tmp_path, capsys):
    case = resolve(*CASES["plate"])
    r = Simulation(case).run(tmp_path / "r", resume=True)
    assert r.status == "complete"
    assert "no interrupted run to resume" in capsys.readouterr().err
