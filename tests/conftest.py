import os
from pathlib import Path

import pytest


@pytest.fixture(autouse=True)
def _results_dir(tmp_path, monkeypatch):
    """Every test writes its runs and reports into its own temporary folder."""
    monkeypatch.setenv("SPHBENCH_RESULTS", str(tmp_path / "results"))
    yield


@pytest.fixture
def one_thread():
    """Run a test on one numba thread (restored after): the machines the tests run on
    are shared, and a parallel region per loop waits for every thread at each step.
    Modules that want it for every test say ``pytestmark = pytest.mark.usefixtures("one_thread")``."""
    import numba

    n = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(n)


def pytest_configure(config):
    # one shared kernel/FEM cache for the whole session (compiled code is reused)
    os.environ.setdefault("SPHBENCH_CACHE", str(Path.home() / ".cache" / "sphbench"))
