"""Exit codes that mean something: a sweep with a failed point exits non-zero and keeps
each point's reason; a variant that demonstrates a failure (expect = "unstable") succeeds
when it fails as declared; every catalogue variant, in its cheapest form, exits 0."""
import pytest
from typer.testing import CliRunner

from sphbench.catalogue import case_paths, load_all, to_toml
from sphbench.cli import app

pytestmark = pytest.mark.usefixtures("one_thread")

SPIN = {
    "name": "spin",
    "bodies": [{"name": "ball", "spin": 0.2,
                "geometry": {"shape": {"kind": "disc", "centre": [0.0, 0.0], "radius": 4.0}}}],
    "time": {"steps": 60},
    "output": {"frames": 2},
}


def cli(*args):
    r = CliRunner().invoke(app, [str(a) for a in args])
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    assert "Traceback" not in r.output
    return r


def test_sweep_exits_non_zero_and_keeps_each_failed_points_reason(tmp_path, monkeypatch):
    from sphbench import store, sweep

    spec = tmp_path / "spin.toml"
    spec.write_text(to_toml(SPIN))
    # 'boom' takes 3 times the stable dt and flies apart; 'shown' does the same but says so
    (tmp_path / "probe.toml").write_text(
        f'name = "probe"\ncase = "{spec}"\n'
        '[[points]]\nname = "calm"\n'
        '[[points]]\nname = "boom"\nset = { "time.dt" = 3.0, "time.allow_unstable_dt" = true }\n'
        '[[points]]\nname = "shown"\nset = { "time.dt" = 3.0, "time.allow_unstable_dt" = true, '
        '"expect" = "unstable" }\n')
    monkeypatch.setattr(sweep, "SWEEPS", tmp_path)
    r = cli("sweep", "probe", "--jobs", "1")
    assert r.exit_code == 1, r.output
    err = r.stderr.strip().splitlines()
    assert err[0] == "error: sweep probe: 1 point(s) failed"
    assert len(err) == 2 and err[1].startswith("error: sweep probe, point boom: unstable: unstable at step "), err
    summ = store.read(store.results_root() / "sweeps" / "probe" / "summary.nc")
    rows = {str(p): (str(s), str(m)) for p, s, m in zip(summ.point.values, summ.status.values, summ.message.values)}
    assert rows["calm"] == ("complete", "")
    assert rows["boom"][0] == "unstable" and rows["boom"][1].startswith("unstable at step ")
    assert rows["shown"][0] == "unstable"
    # rerun: calm is reused, boom still fails; a sweep of calm alone exits 0
    assert cli("sweep", "probe", "--jobs", "1").exit_code == 1
    assert cli("sweep", "probe", "--jobs", "1", "--points", "calm").exit_code == 0


def test_expect_unstable_decides_the_exit_code(tmp_path):
    spec = tmp_path / "spin.toml"
    spec.write_text(to_toml(SPIN))
    boom = ["--set", "time.dt=3.0", "--set", "time.allow_unstable_dt=true"]
    r = cli("run", "x", "--spec", spec, "--quiet", *boom)
    assert r.exit_code == 1 and "spin: unstable" in r.stdout
    r = cli("run", "x", "--spec", spec, "--quiet", *boom, "--set", "expect=unstable")
    assert r.exit_code == 0 and "unstable as expected" in r.stderr
    r = cli("run", "x", "--spec", spec, "--quiet", "--set", "expect=unstable")
    assert r.exit_code == 1 and "expected to end unstable, but it ended complete" in r.stderr
    assert cli("run", "x", "--spec", spec, "--quiet").exit_code == 0


def _variants():
    return [(name, c.variant) for name in case_paths() for c in load_all(name)]


# variants that declare expect = "unstable" and fail within a second: run as they are.
# angular_momentum/appendix_xsph0_corrected blows up at step 450. tbc_block/thesis fails
# only after 4,937 steps of 55,876 particles (about 10 minutes): it runs in the cheap form,
# its expectation set to complete for these few steps (its failure is in its stored run,
# docs/RESULTS.md)
QUICK_FAILURES = {("angular_momentum", "appendix_xsph0_corrected")}


@pytest.mark.slow
@pytest.mark.parametrize("name, variant", _variants())
def test_every_catalogue_variant_exits_0_in_its_cheapest_form(name, variant):
    """A few steps of each variant (one frame); a variant of QUICK_FAILURES runs as it is
    and must go unstable."""
    (case,) = load_all(name, variant)
    args = ["run", name, "--quiet", "--threads", "1"] + (["--variant", variant] if variant else [])
    quick_failure = case.expect == "unstable" and (name, variant) in QUICK_FAILURES
    if case.expect == "unstable" and not quick_failure:
        args += ["--set", "expect=complete"]
        case = case.model_copy(update={"expect": "complete"})
    if not quick_failure:
        dt = case.time.dt or case.time.cfl * case.h / (case.max_sound_speed() + case.max_initial_speed())
        end = ["time.steps=3"] if case.time.steps is not None else [f"time.t_end={3 * dt!r}"]
        for s in end + ["output.frames=1"]:
            args += ["--set", s]
    r = cli(*args)
    assert r.exit_code == 0, r.output
    status = case.expect or "complete"
    assert f": {status}, " in r.stdout, r.output
