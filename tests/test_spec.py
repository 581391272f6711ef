"""Bad input gets one clear line naming the field."""
import copy

import pytest

from sphbench.catalogue import SpecError, load_all, merge, parse_set, resolve, spec_toml, validate
from sphbench.spec import CFL_LIMIT

BASE = {
    "name": "t",
    "bodies": [{"name": "plate", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0], "size": [10, 10]}}}],
    "conditions": [{"body": "plate", "select": {"side": "top"}, "velocity": [0, 0.001]}],
    "time": {"steps": 10},
}


def err(over):
    with pytest.raises(SpecError) as e:
        validate(merge(BASE, over), "case.toml")
    msg = str(e.value)
    assert "\n" not in msg, msg
    return msg


def test_base_is_valid():
    validate(copy.deepcopy(BASE), "case.toml")


def test_unknown_key():
    assert err({"physics": {"xsp": {"eps": 0.5}}}) == "case.toml: physics.xsp: unknown key"


def test_nu_half():
    m = err({"bodies": {"plate": {"material": {"nu": 0.5}}}})
    assert m.startswith("case.toml: bodies.plate.material.nu:") and "0.5" in m


@pytest.mark.parametrize("E", [0.0, -1.0])
def test_non_positive_E(E):
    assert err({"bodies": {"plate": {"material": {"E": E}}}}).startswith("case.toml: bodies.plate.material.E: E must be > 0")


def test_non_positive_spacing():
    assert err({"spacing": 0.0}).startswith("case.toml: spacing: spacing must be > 0")


def test_dt_above_stable_limit():
    m = err({"time": {"dt": 5.0}})
    assert m.startswith("case.toml: time.dt: 5 is above the stable limit")
    # the limit itself is accepted, and the override flag lets a test of instability through
    c = validate(merge(BASE, {}), "x")
    validate(merge(BASE, {"time": {"dt": c.stable_dt()}}), "x")
    validate(merge(BASE, {"time": {"dt": 5.0, "allow_unstable_dt": True}}), "x")
    assert c.stable_dt() == pytest.approx(CFL_LIMIT * 1.5 / 1.1602387, rel=1e-6)


def test_missing_body():
    m = err({"conditions": {"0": {"body": "plat"}}})
    assert m == "case.toml: conditions.0.body: no body named 'plat' (bodies: plate)"


def test_wrong_vector_length():
    assert "needs 2 components" in err({"conditions": {"0": {"velocity": [0, 0, 1]}}})


def test_time_needs_one_end():
    assert "exactly one of t_end or steps" in err({"time": {"t_end": 5.0}})


def test_catalogue_round_trip_and_overrides():
    c = resolve("plate_hole", "appendix", parse_set(["time.t_end=10", "physics.xsph=false"]))
    assert c.time.t_end == 10 and c.physics.xsph is None
    import tomllib

    again = validate(tomllib.loads(spec_toml(c)), "resolved")
    assert again == c


def test_unknown_case_and_variant():
    with pytest.raises(SpecError, match="unknown case 'nope'"):
        load_all("nope")
    with pytest.raises(SpecError, match="unknown variant 'x'"):
        load_all("plate_hole", "x")


def test_catalogue_validates():
    from sphbench.catalogue import case_paths

    for name in case_paths():
        assert load_all(name)


def test_switched_off_default_term_survives_round_trip():
    import tomllib

    c = resolve("plate_hole", "appendix", parse_set(["physics.viscosity=false"]))
    assert c.physics.viscosity is None
    again = validate(tomllib.loads(spec_toml(c)), "resolved")
    assert again.physics.viscosity is None and again == c


def test_skin_is_auto_by_default_or_a_non_negative_number():
    assert validate(copy.deepcopy(BASE), "case.toml").kernel.skin == "auto"
    assert validate(merge(BASE, {"kernel": {"skin": 0.3}}), "case.toml").kernel.skin == 0.3
    assert "kernel.skin" in err({"kernel": {"skin": -0.1}})
    assert "kernel.skin" in err({"kernel": {"skin": "wide"}})
