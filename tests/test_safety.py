"""Results that cannot be lost or silently wrong: corrupt files named and recomputed, reruns
beside the old result, stale temporary files removed, an unwritable folder refused before
the run, SIGTERM kept like Ctrl-C, and runs that end unstable instead of passing a body
through another."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from sphbench import store
from sphbench.catalogue import resolve
from sphbench.integrate import Simulation
from sphbench.runner import run_case, run_id
from tests.helpers import block_case, block_toml

pytestmark = pytest.mark.usefixtures("one_thread")


@pytest.fixture
def results(tmp_path, monkeypatch):
    monkeypatch.setenv("SPHBENCH_RESULTS", str(tmp_path / "results"))
    return tmp_path / "results"


def _case(steps=8):
    return block_case(4, 4, velocity=[0.01, 0.0], steps=steps)


def test_truncated_run_is_named_skipped_and_recomputed(results, capsys):
    case = _case()
    first = run_case(case)
    p = first.path
    assert store.readable(p) is None
    data = p.read_bytes()
    p.write_bytes(data[: len(data) // 2])
    why = store.readable(p)
    assert why is not None and str(p) in why and "\n" not in why
    again = run_case(case)  # not reused: recomputed over the broken file
    assert not again.reused and again.status == "complete" and again.path == p
    assert "cannot be read" in capsys.readouterr().err
    assert store.readable(p) is None
    np.testing.assert_array_equal(store.read(p).position.values, first.dataset.position.values)


def test_garbage_run_file_is_not_readable(tmp_path):
    p = tmp_path / "run.nc"
    p.write_bytes(os.urandom(4096))
    assert "cannot be read" in store.readable(p)
    assert store.runs("nothing") == []


def test_force_writes_beside_and_replaces_only_when_complete(results):
    case = _case(steps=40)
    first = run_case(case)
    final = first.path
    before = final.read_bytes()

    def stop(_):
        os.kill(os.getpid(), signal.SIGINT)

    cut = run_case(case, force=True, progress=stop)
    assert cut.status == "interrupted"
    assert cut.path == final.with_name("run.rerun.nc") and str(final) in cut.result.message
    assert final.read_bytes() == before  # the complete result is untouched
    assert store.run_attrs(final)["status"] == "complete"
    done = run_case(case, force=True, resume=True)
    assert done.status == "complete" and done.path == final
    assert not final.with_name("run.rerun.nc").exists()
    np.testing.assert_array_equal(store.read(final).position.values, first.dataset.position.values)


def test_stale_temporary_files_are_removed(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    pid = int(dead.stdout)
    stale = tmp_path / f"run.nc.tmp{pid}"
    stale.write_bytes(b"partial")
    live = tmp_path / f"run.nc.tmp{os.getppid()}"  # a writer that still runs
    live.write_bytes(b"being written")
    r = Simulation(_case()).run(tmp_path)
    assert r.status == "complete"
    assert not stale.exists() and live.exists()


def test_unwritable_results_folder_refused_before_the_run(tmp_path):
    blocker = tmp_path / "a_file"  # a results folder that cannot be made: a file is in its way
    blocker.write_text("")
    folders = [blocker / "case" / "run"]
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    if os.geteuid() != 0:  # root writes into read-only folders
        folders.append(ro / "case" / "run")
    try:
        for folder in folders:
            sim = Simulation(_case())
            with pytest.raises(store.StoreError, match="not writable") as e:
                sim.run(folder)
            assert "\n" not in str(e.value) and str(folder) in str(e.value)
            assert sim.step == 0  # nothing ran
    finally:
        ro.chmod(0o700)


def test_sigterm_keeps_a_resumable_interrupted_run(tmp_path):
    """`sphbench run` sent SIGTERM (as `timeout` and batch schedulers do) stores the
    interrupted run with its checkpoint, like Ctrl-C."""
    out = tmp_path / "results"
    spec = tmp_path / "long.toml"
    spec.write_text(block_toml("long", size=6.0, steps=100000000, frames=100000))
    env = {**os.environ, "SPHBENCH_RESULTS": str(out)}
    proc = subprocess.Popen([sys.executable, "-m", "sphbench.cli", "run", "long", "--spec", str(spec), "--quiet",
                             "--threads", "1", "--allow-large"], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        for _ in range(6000):  # until the run has started: its results folder exists
            if list(out.glob("long/*")) or proc.poll() is not None:
                break
            time.sleep(0.1)
        time.sleep(3.0)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 1, err
    assert "interrupted (SIGTERM)" in err and "--resume" in err
    (p,) = out.glob("long/*/run.nc")
    assert store.run_attrs(p)["status"] == "interrupted"
    assert store.read_checkpoint(p)["step"] > 0


def test_ball_through_a_wall_ends_unstable(tmp_path):
    """The ball of wall_bounce at 26 times the sound speed: it would pass through the
    fixed wall; the run ends unstable at the step the bodies overlap, naming them."""
    case = resolve("wall_bounce", "no_xsph", {"bodies": {"1": {"velocity": [-26.0, 0.0]}},
                                              "time": {"t_end": 3.0}, "output": {"frames": 5}})
    r = Simulation(case).run(None)
    assert r.status == "unstable"
    assert "'wall' and 'ball' pass through each other" in r.message or "'ball' and 'wall'" in r.message
    assert r.steps < 20


def test_a_step_moving_a_particle_too_far_ends_unstable():
    """A fixed dt that moves the block by more than half of h in one step."""
    case = block_case(4, 4, velocity=[0.5, 0.0], steps=5,
                      time={"steps": 5, "dt": 2.0, "allow_unstable_dt": True}, physics={"viscosity": None})
    r = Simulation(case).run(None)
    assert r.status == "unstable" and "moved" in r.message and "in one step" in r.message
    assert r.message.startswith("unstable at step 1 ")


def test_the_dt_actually_used_is_stored(tmp_path):
    case = block_case(4, 4, velocity=[0.01, 0.0], extra={"time": {"t_end": 1.0, "dt": 0.3}},
                      output={"frames": 2})
    ds = Simulation(case).run(tmp_path).dataset
    assert ds.attrs["dt_max"] == pytest.approx(0.3)
    assert ds.attrs["dt_min"] < 0.3  # shortened to land on the frame times
    np.testing.assert_allclose(ds.dt.values.sum(), 1.0)


def test_corrupt_kernel_cache_entries_are_rebuilt(tmp_path, capsys):
    """Garbage in a cached generated kernel, or a numba cache file that cannot be read,
    is replaced with a warning; readable cache files are kept."""
    import pickle

    from sphbench.stack import repair_cache

    src = "x = 1\n"
    path = tmp_path / "sphbench_step_k.py"
    cache = tmp_path / "__pycache__"
    cache.mkdir()
    path.write_bytes(b"\xff\xfe garbage (")
    (cache / "sphbench_step_k.f-1.py311.nbi").write_bytes(b"old")
    repair_cache(path, src)
    assert path.read_text() == src and "does not hold its generated source" in capsys.readouterr().err
    assert not list(cache.iterdir())  # the numba files of the old source went with it

    def index(name, data):
        with open(cache / f"{name}.nbi", "wb") as f:
            pickle.dump("0.60", f)
            f.write(pickle.dumps(((1.0, 6), {"sig": f"{name}.1.nbc"})))
        (cache / f"{name}.1.nbc").write_bytes(data)

    index("sphbench_step_k.good-1.py311", pickle.dumps(("whole", b"\x00" * 100)))
    index("sphbench_step_k.bad-5.py311", pickle.dumps(("cut off", b"\x00" * 100))[:-20])
    (cache / "sphbench_step_k.junk-9.py311.nbi").write_bytes(os.urandom(64))
    repair_cache(path, src)
    err = capsys.readouterr().err
    assert "sphbench_step_k.bad-5.py311" in err and "sphbench_step_k.junk-9.py311" in err
    assert "good" not in err and "does not hold" not in err
    assert sorted(p.name for p in cache.iterdir()) == ["sphbench_step_k.good-1.py311.1.nbc",
                                                       "sphbench_step_k.good-1.py311.nbi"]


@pytest.mark.slow
def test_garbage_in_numba_cache_files_of_a_run_is_repaired(tmp_path):
    """End to end: a run, its numba cache files overwritten with garbage, the run again
    in a fresh process: a warning, then the same result."""
    cache = tmp_path / "cache"
    env = {**os.environ, "SPHBENCH_CACHE": str(cache), "SPHBENCH_RESULTS": str(tmp_path / "r")}
    code = ("from tests.helpers import block_case; from sphbench.integrate import Simulation; "
            "r = Simulation(block_case(4, 4, velocity=[0.01, 0.0], steps=5)).run(None); "
            "print(r.status, repr(r.dataset.position.values.sum()))")
    cwd = Path(__file__).resolve().parents[1]
    first = subprocess.run([sys.executable, "-c", code], env=env, cwd=cwd, capture_output=True, text=True)
    assert first.returncode == 0, first.stderr
    files = list(cache.glob("kernels/__pycache__/*.nb[ic]"))
    assert files
    for f in files:
        f.write_bytes(b"garbage" * 10)
    again = subprocess.run([sys.executable, "-c", code], env=env, cwd=cwd, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    assert "numba cache of" in again.stderr and "cannot be read" in again.stderr
    assert again.stdout == first.stdout


def test_crossing_counts_read_from_the_kernel_list():
    """The check's other-body counts from a neighbour list, by hand on four particles (2h = 3):
    particle 0 of body 0 has body-1 neighbours at 1.0 and 2.9 (not 3.1); particle 1 (body 1,
    at 1.0) has particle 0 and none of its own body; a kernel scene's counts from its list
    equal neighbours.counts over all particles."""
    from sphbench import neighbours
    from sphbench.integrate import _other_body_counts

    x = np.array([[0.0, 0.0], [1.0, 0.0], [2.9, 0.0], [3.1, 0.0]])
    body = np.array([0, 1, 1, 1])
    mask = np.array([[False, True], [True, False]])
    start, idx = neighbours.build(x, body, np.ones((2, 2), bool), 4.0)  # every pair, as a skin would add
    out = np.empty(4, np.int64)
    _other_body_counts(x, body, start, idx, mask, 9.0, out)
    assert out.tolist() == [2, 1, 1, 0]

    case = resolve("wall_bounce", "no_xsph", {"bodies": {"1": {"velocity": [-1.0, 0.0]}}})
    sim = Simulation(case)
    assert sim._cross_in_list
    sim.state.x[sim.scene.body == 1, 0] -= 3.0  # the ball pressed into the wall
    sim.rebuild()
    cnt = np.empty(sim.scene.n, np.int64)
    _other_body_counts(sim.state.x, sim.scene.body, *sim.nlist, sim._cross[0], 4.0 * sim.scene.h ** 2, cnt)
    full = neighbours.counts(sim.state.x, sim.scene.body, sim._cross[0], 2.0 * sim.scene.h)
    assert full.sum() > 0 and np.array_equal(cnt, full)
