"""Thread settings: the OpenMP wait policy set on import (a user's choice kept) and the default thread count."""
import os
import subprocess
import sys

import numba

from sphbench import runner


def _after_import(extra: dict) -> list[str]:
    """GOMP_SPINCOUNT and OMP_WAIT_POLICY in a fresh interpreter after ``import sphbench``."""
    env = {k: v for k, v in os.environ.items() if k not in ("GOMP_SPINCOUNT", "OMP_WAIT_POLICY")}
    env.update(extra)
    code = "import os, sphbench; print(os.environ.get('GOMP_SPINCOUNT'), os.environ.get('OMP_WAIT_POLICY'))"
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          check=True).stdout.split()


def test_import_makes_openmp_threads_wait_passively_unless_the_user_chose():
    assert _after_import({}) == ["None", "passive"]
    assert _after_import({"GOMP_SPINCOUNT": "300000"}) == ["300000", "None"]
    assert _after_import({"OMP_WAIT_POLICY": "active"}) == ["None", "active"]


def test_default_threads_are_the_cores_no_other_process_is_busy_on(monkeypatch):
    cores = min(len(os.sched_getaffinity(0)), numba.config.NUMBA_NUM_THREADS)
    monkeypatch.setattr(runner, "other_busy", lambda: 0)
    assert runner.default_threads() == cores
    monkeypatch.setattr(runner, "other_busy", lambda: cores - 1)
    assert runner.default_threads() == 1
    monkeypatch.setattr(runner, "other_busy", lambda: 10 * cores)
    assert runner.default_threads() == 1


def test_other_busy_reads_the_runnable_count(monkeypatch, tmp_path):
    fake = tmp_path / "loadavg"
    fake.write_text("3.10 2.00 1.50 4/150 12345\n")
    real_open = open
    monkeypatch.setattr("builtins.open", lambda p, *a, **k: real_open(fake if p == "/proc/loadavg" else p, *a, **k))
    assert runner.other_busy(samples=3, gap=0.0) == 3  # 4 runnable, less this process
