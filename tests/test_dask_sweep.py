"""A sweep on a Dask cluster (2 local worker processes on loopback) stores what the local process pool stores."""
import numpy as np
import pytest

from sphbench import store
from sphbench.sweep import dask_executor, run_sweep, store_shipped

pytest.importorskip("distributed")

# the friction sweep cut to a few steps each
TINY = ["time.t_end=5", "output.frames=2"]
# attributes that record how a run went on its machine, not what it computed
MACHINE = {"wall_seconds", "compile_seconds", "threads", "sphbench_version"}


def runs_under(root):
    return {str(p.relative_to(root)): p for p in sorted(root.glob("friction/*/run.nc"))}


@pytest.mark.slow
def test_dask_sweep_stores_the_local_sweeps_files(tmp_path, monkeypatch):
    local, remote = tmp_path / "local", tmp_path / "dask"
    monkeypatch.setenv("SPHBENCH_RESULTS", str(local))
    run_sweep("friction", jobs=2, threads=1, extra_set=TINY, echo=lambda m: None)
    points = store.read(local / "sweeps/friction/summary.nc").sizes["point"]
    assert points > 1
    monkeypatch.setenv("SPHBENCH_RESULTS", str(remote))
    lines = []
    with dask_executor(None, workers=2) as ex:
        assert "(2 workers)" in ex.description and "127.0.0.1" in ex.description
        summary = run_sweep("friction", extra_set=TINY, executor=ex, ship=True, threads=1, echo=lines.append)
        a, b = runs_under(local), runs_under(remote)
        assert len(a) == points and list(a) == list(b)  # same paths: same run ids, so same spec hashes
        for rel in a:
            da, db = store.read(a[rel]), store.read(b[rel])
            assert da.attrs["status"] == db.attrs["status"] == "complete"
            assert da.attrs["spec_hash"] == db.attrs["spec_hash"] and da.attrs["spec"] == db.attrs["spec"]
            assert {k: v for k, v in da.attrs.items() if k not in MACHINE} == \
                   {k: v for k, v in db.attrs.items() if k not in MACHINE}
            assert list(da.variables) == list(db.variables)
            for v in da.variables:
                np.testing.assert_array_equal(da[v].values, db[v].values, err_msg=f"{rel}: {v}")
                assert da[v].attrs == db[v].attrs
            assert (a[rel].parent / "spec.toml").read_text() == (b[rel].parent / "spec.toml").read_text()
        sa, sb = store.read(local / "sweeps/friction/summary.nc"), store.read(summary)
        assert list(sa.point.values) == list(sb.point.values)
        assert [str(p).replace(str(local), "") for p in sa.run_path.values] == \
               [str(p).replace(str(remote), "") for p in sb.run_path.values]
        assert set(sb.status.values) == {"complete"}
        # a second pass reuses every complete point here, without sending it to a worker
        mtimes = {rel: p.stat().st_mtime_ns for rel, p in b.items()}
        lines.clear()
        summary = run_sweep("friction", extra_set=TINY, executor=ex, ship=True, threads=1, echo=lines.append)
    assert set(store.read(summary).status.values) == {"reused"}
    assert sum(": reused" in m for m in lines) == points
    assert {rel: p.stat().st_mtime_ns for rel, p in runs_under(remote).items()} == mtimes


def test_a_shipped_run_that_did_not_complete_goes_beside_a_stored_one(tmp_path, monkeypatch):
    monkeypatch.setenv("SPHBENCH_RESULTS", str(tmp_path))
    row = {"status": "complete", "path": "", "steps": 3, "wall_seconds": 0.1, "message": "",
           "relpath": "c/base-0123456789", "files": {"spec.toml": b"name = 'c'\n", "run.nc": b"first"}}
    r = store_shipped(row)
    assert "files" not in r and "relpath" not in r
    assert r["path"] == str(tmp_path / "c/base-0123456789/run.nc")
    assert (tmp_path / "c/base-0123456789/run.nc").read_bytes() == b"first"
    r = store_shipped({**row, "status": "unstable", "files": {"spec.toml": b"name = 'c'\n", "run.nc": b"second"}})
    assert r["path"] == str(tmp_path / "c/base-0123456789/run.rerun.nc")
    assert (tmp_path / "c/base-0123456789/run.nc").read_bytes() == b"first"
    assert (tmp_path / "c/base-0123456789/run.rerun.nc").read_bytes() == b"second"
    r = store_shipped({**row, "files": {"spec.toml": b"name = 'c'\n", "run.nc": b"third"}})
    assert (tmp_path / "c/base-0123456789/run.nc").read_bytes() == b"third"
    assert not list((tmp_path / "c/base-0123456789").glob("*.tmp*"))
    # a point that failed before writing anything ships no files: nothing is stored
    assert store_shipped({**row, "relpath": "c/x", "files": {}})["path"] == ""
    assert not (tmp_path / "c/x").exists()


def test_without_the_dask_extra_the_error_is_one_line(monkeypatch):
    import sys

    from typer.testing import CliRunner

    from sphbench.cli import app

    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    r = CliRunner().invoke(app, ["sweep", "friction", "--dask"])
    assert r.exit_code == 2
    assert r.output == "error: the Dask scheduler needs the dask extra: pip install 'sphbench[dask]'\n"
    r = CliRunner().invoke(app, ["sweep", "friction", "--dask", "--scheduler", "tcp://127.0.0.1:8786"])
    assert r.exit_code == 2 and r.output.startswith("error: --scheduler and --dask: give one")
