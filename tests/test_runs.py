"""Which stored runs count (sphbench/runs.py): reuse only of the current engine's runs of
the same spec, reports warn about older ones, unreadable runs are skipped with a warning."""
from pathlib import Path

import pytest

from sphbench import runs, store
from sphbench.catalogue import spec_hash
from sphbench.runner import run_case
from tests.helpers import block_case

pytestmark = pytest.mark.usefixtures("one_thread")


def _case(steps=4):
    return block_case(4, 4, velocity=[0.01, 0.0], steps=steps)


def _as_older_engine(path):
    """Rewrite a stored run as if an older engine had made it."""
    ds = store.read(path)
    ds.attrs["engine_version"] = "0"
    store.write(ds, path)


def test_run_case_reuses_only_a_current_engine_run_of_the_same_spec():
    case = _case()
    first = run_case(case)
    assert not first.reused and first.result.status == "complete" and first.path.exists()
    again = run_case(case)
    assert again.reused and again.path == first.path and again.result is None
    assert again.dataset.attrs["spec_hash"] == spec_hash(case)
    other = run_case(_case(steps=6))  # another spec is not taken for this one
    assert not other.reused and other.path != first.path
    _as_older_engine(first.path)
    assert runs.reusable(case) is None
    rerun = run_case(case)
    assert not rerun.reused and rerun.result.status == "complete"
    assert runs.is_current(store.run_attrs(rerun.path))


def test_stability_never_judges_an_older_engine_run_as_fresh():
    from sphbench.stability import run_one

    case = _case()
    path = run_case(case).path
    _as_older_engine(path)
    ds, msg = run_one(case)
    assert msg != "reused"
    assert runs.is_current(ds.attrs)
    ds2, msg2 = run_one(case)
    assert msg2 == "reused"


def test_report_selection_warns_about_an_older_engine_run(capsys):
    case = _case()
    path = run_case(case).path
    _as_older_engine(path)
    got = runs.reported([case])
    assert list(got) == [spec_hash(case)]
    runs.warn_engine(case.name, {"base": got[spec_hash(case)]})
    assert "made by an older engine (version 0" in capsys.readouterr().err


def test_a_current_engine_run_beats_a_newer_older_engine_run():
    case = _case()
    old = run_case(case).path
    new = run_case(case, force=True).path  # same folder: copy it aside as an older engine's
    assert new == old
    other = store.run_dir(case.name, "older-copy") / "run.nc"
    ds = store.read(new)
    ds.attrs["engine_version"] = "0"
    store.write(ds, other)  # written last: the newest file
    (s,) = runs.matching([case]).values()
    assert s.path == new and s.current


def test_counts_is_the_one_rule():
    want = {"h"}
    now = runs.engine_version()
    ok = {"status": "complete", "engine_version": now}
    assert runs.counts(ok, "h", want)
    assert not runs.counts(ok, "other", want)
    assert not runs.counts(None, "h", want)
    assert not runs.counts({**ok, "status": "unstable"}, "h", want)
    assert runs.counts({**ok, "status": "unstable"}, "h", want, statuses=runs.REPORT_STATUSES)
    assert not runs.counts({**ok, "engine_version": "0"}, "h", want)
    assert runs.counts({**ok, "engine_version": "0"}, "h", want, any_engine=True)


def test_an_unreadable_run_is_skipped_with_one_warning(capsys):
    case = _case()
    good = run_case(case).path
    bad = store.run_dir(case.name, "truncated") / "run.nc"
    bad.parent.mkdir(parents=True)
    bad.write_bytes(good.read_bytes()[:200])  # a truncated copy
    assert runs.reusable(case) == good
    assert list(runs.reported([case])) == [spec_hash(case)]
    assert runs.reported([case])[spec_hash(case)].attrs["spec_hash"] == spec_hash(case)
    err = capsys.readouterr().err
    assert err.count(str(bad)) == 1 and "cannot be read" in err


def test_a_sweep_that_no_longer_resolves_leaves_its_figures_out(tmp_path, monkeypatch, capsys):
    """A case of one's own under a built-in name, without the variant a built-in sweep of it
    names (tbc without `appendix`): the report's sweep inputs are empty, with one warning
    line per sweep, instead of the whole report failing on the sweep's first point."""
    from sphbench.report import inputs

    src = (Path(__file__).resolve().parents[1] / "catalogue" / "tbc.toml").read_text()
    cut = src.index("[variants.appendix]")
    (tmp_path / "tbc.toml").write_text(src[:cut])  # the case with no variants
    monkeypatch.setenv("SPHBENCH_CATALOGUE", str(tmp_path))
    monkeypatch.setattr(inputs, "_WARNED", set())
    assert inputs.sweep_runs("tbc_gap") == []
    assert inputs.sweep_runs("tbc_gap") == []
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("warning: report: sweep tbc_gap does not resolve")
    assert "unknown variant 'appendix'" in err[0]
