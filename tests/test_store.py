import numpy as np

from sphbench import store
from sphbench.integrate import Simulation
from tests.helpers import block_case, block_toml


def test_write_read_round_trip(tmp_path):
    case = block_case(5, 4, velocity=[0.01, 0.0], physics={"viscosity": {"alpha": 1.0}}, steps=6)
    r = Simulation(case).run(tmp_path / "run")
    back = store.read(tmp_path / "run" / "run.nc")
    for v in r.dataset.data_vars:
        np.testing.assert_array_equal(back[v].values, r.dataset[v].values)
    assert back.attrs["status"] == "complete"
    assert back.attrs["steps"] == 6
    assert back.attrs["body_names"] == ["b"]
    assert back.attrs["spec_hash"] and "[[bodies]]" in back.attrs["spec"]
    assert back.position.dims == ("time", "particle", "axis")
    assert back.stress.dims == ("time", "particle", "i", "j")
    assert list(back.i.values) == ["x", "y"]
    assert back.sizes["step"] == 6 and back.sizes["time"] == 3
    assert (tmp_path / "run" / "spec.toml").exists()


def test_unstable_run_stops_and_keeps_frames(tmp_path):
    # dt far above the stable limit: the run must stop, say so, and keep the frames before
    case = block_case(6, 6, steps=400, time={"steps": 400, "dt": 3.0, "allow_unstable_dt": True},
                      output={"frames": 400}, physics={"viscosity": None})
    case = case.model_copy(update={"bodies": [case.bodies[0].model_copy(update={"spin": 0.01})]})
    r = Simulation(case).run(tmp_path / "u")
    assert r.status == "unstable" and "unstable at step" in r.message
    back = store.read(tmp_path / "u" / "run.nc")
    assert back.attrs["status"] == "unstable"
    assert back.sizes["time"] >= 2
    assert np.isfinite(back.position.values).all()


def test_reports_read_the_catalogue_spec_not_a_newer_experiment(tmp_path, capsys):
    """A report reads the run of the spec as the catalogue gives it; a newer run of
    the same variant with other settings (``--set``) stands in only when there is no
    such run, with a warning."""
    from sphbench.catalogue import load_all, resolve
    from sphbench.report.inputs import specified_runs
    from sphbench.runs import catalogue_runs
    from sphbench.runner import run_case

    spec = tmp_path / "selection_probe.toml"
    spec.write_text(block_toml("selection_probe", size=4.0, steps=4, frames=2, more="[variants.a]\n"))
    exp = resolve(str(spec), "a", {"time": {"steps": 6}})
    run_case(exp)  # an experiment only: it stands in, with a warning
    got = catalogue_runs(str(spec))
    assert int(got["a"].attrs["steps"]) == 6
    assert "no run of the catalogue's spec" in capsys.readouterr().err
    (case,) = load_all(str(spec))
    run_case(case)
    run_case(resolve(str(spec), "a", {"time": {"steps": 8}}), force=True)  # a newer experiment
    assert int(catalogue_runs(str(spec))["a"].attrs["steps"]) == 4
    assert [int(ds.attrs["steps"]) for ds in specified_runs(str(spec))] == [4]


def test_contact_parameters_of_a_kernel_interaction_do_not_change_the_hash():
    """Contact parameters are read only by contacts: a kernel-bonded case keeps its
    hash (and its stored runs) whatever they are; a contact case does not."""
    from sphbench.catalogue import resolve, spec_hash

    k = resolve("rubber_rings", "stress_n6")
    assert spec_hash(k) == spec_hash(resolve("rubber_rings", "stress_n6", {"interactions": {"0": {"stiffness": 7.0}}}))
    c = resolve("penalty_bounce", "penalty")
    assert spec_hash(c) != spec_hash(resolve("penalty_bounce", "penalty", {"interactions": {"0": {"stiffness": 7.0}}}))


def test_an_unstable_experiment_stands_in_when_no_complete_one_exists(tmp_path, capsys):
    """With no run of the catalogue's spec and no complete experiment, the latest unstable
    experiment is reported (its frames up to the last good one), with a warning that says so;
    a complete experiment is preferred to it."""
    from sphbench.catalogue import resolve
    from sphbench.runs import catalogue_runs
    from sphbench.runner import run_case

    spec = tmp_path / "unstable_probe.toml"
    spec.write_text(block_toml("unstable_probe", size=6.0, steps=4, frames=2, more="[variants.a]\n"))
    bad = resolve(str(spec), "a", {"time": {"steps": 400, "dt": 30.0, "allow_unstable_dt": True},
                                   "output": {"frames": 400}, "physics": {"viscosity": None},
                                   "bodies": {"0": {"velocity": [0.3, -0.2], "spin": 0.05}}})
    assert run_case(bad).result.status == "unstable"
    got = catalogue_runs(str(spec))
    assert got["a"].attrs["status"] == "unstable"
    assert "other settings, unstable" in capsys.readouterr().err
    run_case(resolve(str(spec), "a", {"time": {"steps": 6}}))
    assert catalogue_runs(str(spec))["a"].attrs["status"] == "complete"
