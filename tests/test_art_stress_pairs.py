"""The artificial stress's pair form by default (spec.ArtificialStress, docs/PHYSICS.md 2.6):
"relative" in a spec one writes, Gray et al.'s form ("all", stored as None) in a stored
run's spec, which lacks the key when it ran that form; the catalogue writes "all" out, so
its run ids are those of before the default changed."""
import tomllib
from types import SimpleNamespace

import pytest

from sphbench.catalogue import case_paths, explicit_dict, load_all, resolve, resolve_raw, spec_dict, spec_hash, \
    spec_toml, to_toml
from sphbench.runs import _rehash, case_of, run_id
from sphbench.spec import Case
from sphbench.stability import SUITE
from sphbench.sweep import expand


def _raw(art):
    return {"name": "tiny", "bodies": [{"name": "b", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0],
                                                                             "size": [4, 4]}}}],
            "physics": {"artificial_stress": art}, "time": {"steps": 1}, "output": {"frames": 1}}


def _old_spec_text(case):
    """The spec attribute a run of `case` got before pairs = "all" was written out."""
    d = spec_dict(case)
    if case.physics.viscosity is None:
        d.setdefault("physics", {})["viscosity"] = False
    return to_toml(d)


def test_a_written_spec_without_pairs_gets_the_relative_form():
    assert resolve_raw(_raw({"n": 6}), "t").physics.artificial_stress.pairs == "relative"
    assert resolve_raw(_raw({"n": 6, "pairs": "all"}), "t").physics.artificial_stress.pairs is None
    assert resolve_raw(_raw({"n": 6, "pairs": "closer"}), "t").physics.artificial_stress.pairs == "closer"


def test_a_stored_spec_without_pairs_is_gray():
    a = resolve_raw(_raw({"n": 6}), "run.nc", stored=True).physics.artificial_stress
    assert a.pairs is None and a.n == 6
    assert resolve_raw(_raw({"n": 6, "pairs": "relative"}), "run.nc", stored=True).physics.artificial_stress.pairs \
        == "relative"


def test_a_stored_gray_run_round_trips():
    gray = resolve_raw(_raw({"n": 6, "eps": 0.3, "pairs": "all"}), "t")
    assert gray.physics.artificial_stress.pairs is None
    # the hash of a Gray run is that of before: no pairs in the dump it hashes
    assert "pairs" not in spec_dict(gray)["physics"]["artificial_stress"]
    assert spec_hash(gray) == spec_hash(resolve_raw(_raw({"n": 6, "eps": 0.3}), "t", stored=True))
    for text in (spec_toml(gray), _old_spec_text(gray)):  # a run stored now, and one stored before
        back = case_of(SimpleNamespace(attrs={"spec": text}))
        assert back.physics.artificial_stress.pairs is None
        assert spec_hash(back) == spec_hash(gray) == _rehash(text)
        assert back == gray
    assert 'pairs = "all"' in spec_toml(gray)
    # a resolved case's JSON (a sweep worker's), with pairs null or without it
    assert Case.model_validate_json(gray.model_dump_json()) == gray
    assert Case.model_validate_json(gray.model_dump_json(exclude_none=True), context={"stored": True}) == gray
    # the suite's derived cases keep the form of their base
    assert resolve_raw(explicit_dict(gray), "t") == gray


def test_a_run_folders_spec_toml_is_read_as_stored(tmp_path):
    gray = resolve_raw(_raw({"n": 6, "eps": 0.3, "pairs": "all"}), "t")
    old = tmp_path / "old" / "spec.toml"
    old.parent.mkdir()
    old.write_text(_old_spec_text(gray))
    assert resolve(str(old)).physics.artificial_stress.pairs == "relative"  # no run beside it: a written spec
    (old.parent / "run.nc").write_bytes(b"")
    assert resolve(str(old)) == gray and load_all(str(old)) == [gray]
    new = tmp_path / "new.toml"
    new.write_text(spec_toml(gray))
    assert resolve(str(new)) == gray


# run ids before the default changed (sphbench.runs.run_id): a change here means the case
# now resolves to another spec
FROZEN = {
    ("angular_momentum", "elastic_xsph0_corrected"): "elastic_xsph0_corrected-b434675067",
    ("angular_momentum", "appendix_xsph0"): "appendix_xsph0-4e78a39771",
    ("plate_hole", "appendix"): "appendix-e9b6894a97",
    ("hertz_sphere", "thesis"): "thesis-b12e77e419",
    ("rubber_rings", "stress_n6"): "stress_n6-23db874e36",
    ("rubber_rings", "stress_off"): "stress_off-c96ef4a833",
}
FROZEN_POINTS = {
    ("oscillating_plate", "thesis_n4"): "base-a468fb8e39",
    ("oscillating_plate", "corrected_n6"): "base-8b4d1e3dc5",
    ("oscillating_plate", "thesis_relative_n6"): "base-fbafa5c5aa",
    ("rings_stress", "variant=half_speed_stress_n6,eps=0.4"): "half_speed_stress_n6-b8b454e09d",
}


@pytest.mark.parametrize("case,variant", list(FROZEN))
def test_catalogue_run_ids_are_those_of_before(case, variant):
    assert run_id(resolve(case, variant)) == FROZEN[case, variant]


def test_sweep_run_ids_are_those_of_before():
    points = {}
    for sweep in sorted({s for s, _ in FROZEN_POINTS}):
        points.update({(sweep, p.name): p.case for p in expand(sweep)[1]})
    assert {k: run_id(points[k]) for k in FROZEN_POINTS} == FROZEN_POINTS
    light_ball = next(s for s in SUITE if s.name == "light_ball_art_stress").build()
    assert run_id(light_ball) == "light_ball_artificial_stress-4c76a358d4"


def test_every_catalogue_variant_keeps_grays_form():
    """No catalogue case had another form before: each one with the term writes pairs = "all"."""
    for name in case_paths():
        for c in load_all(name):
            a = c.physics.artificial_stress
            assert a is None or a.pairs is None, (name, c.variant)
