"""Bad input, the spec side: every non-finite or absurd value, contradiction and unreadable
file ends in one line naming the file and the field, and a non-zero exit; no traceback."""
import copy
import math

import pytest
from typer.testing import CliRunner

from sphbench.catalogue import SpecError, merge, resolve, to_toml, validate
from sphbench.cli import app

PLATE = {
    "name": "t",
    "bodies": [{"name": "plate", "geometry": {"shape": {"kind": "rectangle", "origin": [0.0, 0.0],
                                                        "size": [10.0, 10.0]}}}],
    "time": {"t_end": 1.0},
}
TWO = {
    "name": "t2",
    "bodies": [{"name": "a", "geometry": {"shape": {"kind": "disc", "centre": [0.0, 0.0], "radius": 3.0}}},
               {"name": "b", "geometry": {"shape": {"kind": "disc", "centre": [10.0, 0.0], "radius": 3.0}}}],
    "time": {"t_end": 1.0},
}
INF, NAN = math.inf, math.nan


def one_line(base, over, field, source="case.toml"):
    """The spec is refused with one line that starts with the source and the field."""
    with pytest.raises(SpecError) as e:
        validate(merge(base, over), source)
    msg = str(e.value)
    assert "\n" not in msg, msg
    assert msg.startswith(f"{source}: {field}:"), msg
    return msg


@pytest.mark.parametrize("over, field", [
    ({"bodies": {"plate": {"material": {"E": INF}}}}, "bodies.plate.material.E"),
    ({"bodies": {"plate": {"material": {"rho": INF}}}}, "bodies.plate.material.rho"),
    ({"bodies": {"plate": {"material": {"nu": NAN}}}}, "bodies.plate.material.nu"),
    ({"bodies": {"plate": {"velocity": [NAN, 0.0]}}}, "bodies.plate.velocity.0"),
    ({"physics": {"body_force": [0.0, -INF]}}, "physics.body_force.1"),
    ({"time": {"t_end": INF}}, "time.t_end"),
    ({"bodies": {"plate": {"geometry": {"shape": {"size": [NAN, 30.0]}}}}}, "bodies.plate.geometry.shape.size.0"),
    ({"spacing": INF}, "spacing"),
    ({"bodies": {"plate": {"geometry": {"shape": {"origin": [INF, 0.0]}}}}}, "bodies.plate.geometry.shape.origin.0"),
    ({"kernel": {"skin": INF}}, "kernel.skin"),
    ({"interactions": [], "report": {"x": [1.0, NAN]}}, "report"),
])
def test_non_finite_numbers_name_their_field(over, field):
    msg = one_line(PLATE, over, field)
    assert "finite" in msg


@pytest.mark.parametrize("value", ["2.0", True, "inf"])
def test_strings_and_bools_do_not_become_numbers(value):
    one_line(PLATE, {"bodies": {"plate": {"material": {"E": value}}}}, "bodies.plate.material.E")


def test_ints_stay_valid_floats_and_numbers_do_not_become_ints_or_bools():
    c = validate(merge(PLATE, {"bodies": {"plate": {"material": {"E": 2}}}}), "x")
    assert c.bodies[0].material.E == 2.0 and isinstance(c.bodies[0].material.E, float)
    one_line(PLATE, {"output": {"frames": 2.0}}, "output.frames")
    one_line(PLATE, {"output": {"frames": True}}, "output.frames")
    one_line(PLATE, {"output": {"frames": 2**70}}, "output.frames")
    one_line(PLATE, {"dimension": 2.0}, "dimension")
    one_line(PLATE, {"time": {"allow_unstable_dt": 1}}, "time.allow_unstable_dt")


@pytest.mark.parametrize("over, field", [
    ({"bodies": {"plate": {"geometry": {"shape": {"kind": "polygon", "vertices": [[0.0, 0.0], [4.0, 0.0, 0.0],
                                                                                   [0.0, 4.0]]}}}}},
     "bodies.plate.geometry.shape.vertices.1"),
    ({"bodies": {"plate": {"geometry": {"lattice_offset": [0.5]}}}}, "bodies.plate.geometry.lattice_offset"),
    ({"bodies": {"plate": {"velocity": [1.0, 0.0, 0.0]}}}, "bodies.plate.velocity"),
])
def test_vectors_need_the_case_dimension(over, field):
    base = copy.deepcopy(PLATE)
    if "vertices" in str(over):
        base["bodies"][0]["geometry"]["shape"] = {}
    assert "needs 2 components for a 2D case" in one_line(base, over, field)


@pytest.mark.parametrize("name", ["../../x", "", "a/b", ".hidden", "  ", "a\\b", "x\ny"])
def test_case_and_variant_names_cannot_leave_the_results_folder(name):
    msg = one_line(PLATE, {"name": name}, "name")
    assert "cannot be a folder name" in msg
    one_line(PLATE, {"variant": name}, "variant")


def test_body_interacting_with_itself_and_two_interactions_for_one_pair():
    one_line(TWO, {"interactions": [{"bodies": ["a", "a"], "mode": "kernel"}]}, "interactions.0.bodies")
    msg = one_line(TWO, {"interactions": [{"bodies": ["a", "b"], "mode": "contact"},
                                          {"bodies": ["b", "a"], "mode": "none"}]}, "interactions.1.bodies")
    assert "interactions.0 is the first" in msg


def test_coinciding_bodies_are_refused_with_the_body_named():
    from sphbench.scene import build_scene

    twin = merge(TWO, {"bodies": {"b": {"geometry": {"shape": {"centre": [1.0, 0.0]}}}}})
    with pytest.raises(ValueError, match=r"^bodies\.a: \d+ of its particles coincide with particles of body 'b'"):
        build_scene(validate(twin, "x"))
    # the same bodies passing through each other are fine, and so are bodies apart
    build_scene(validate(merge(twin, {"interactions": [{"bodies": ["a", "b"], "mode": "none"}]}), "x"))
    build_scene(validate(copy.deepcopy(TWO), "x"))


def test_fixed_dt_above_the_frame_interval_is_refused():
    msg = one_line(PLATE, {"time": {"t_end": 10.0, "dt": 0.5}, "output": {"frames": 50}}, "time.dt")
    assert "frame interval 0.2" in msg
    validate(merge(PLATE, {"time": {"t_end": 10.0, "dt": 0.2}, "output": {"frames": 50}}), "x")


def test_expect_is_not_part_of_the_spec_hash():
    from sphbench.catalogue import spec_hash

    a = validate(copy.deepcopy(PLATE), "x")
    b = validate(merge(PLATE, {"expect": "unstable"}), "x")
    assert b.expect == "unstable" and spec_hash(a) == spec_hash(b)
    one_line(PLATE, {"expect": "exploded"}, "expect")


# ---------------------------------------------------------------- sizes
def test_size_estimate_refuses_an_absurd_spacing_before_allocating():
    from sphbench import sizes

    plate = resolve("plate_hole", "appendix")
    est = sizes.estimate(plate)
    assert est.particles == pytest.approx(6084, rel=0.05)  # 80 x 80 minus the hole: 6084 particles
    huge = resolve("plate_hole", "appendix", {"spacing": 1e-4})
    assert sizes.estimate(huge).particles > 5e11
    with pytest.raises(SpecError, match=r"^plate_hole.toml: spacing: the case needs about .* of memory"):
        sizes.check(huge, "plate_hole.toml")
    assert sizes.check(huge, "plate_hole.toml", allow_large=True).particles > 5e11
    with pytest.raises(SpecError, match=r"^p.toml: time.t_end: about .* steps, above the limit"):
        sizes.check(resolve("plate_hole", "appendix", {"time": {"t_end": 1e300}}), "p.toml")
    with pytest.raises(SpecError, match=r"^p.toml: output.frames: the case needs"):
        sizes.check(resolve("plate_hole", "appendix", {"output": {"frames": 10**9}}), "p.toml")
    with pytest.raises(SpecError, match=r"^p.toml: bodies.plate.geometry: coordinates up to 1e\+300"):
        sizes.check(resolve("plate_hole", "appendix", {"bodies": {"plate": {"geometry": {"shape": {
            "origin": [1e300, 0.0]}}}}}), "p.toml")


# ---------------------------------------------------------------- through the command line
def cli(*args):
    r = CliRunner().invoke(app, [str(a) for a in args])
    assert r.exception is None or isinstance(r.exception, SystemExit), r.exception
    return r


def refused(r, *needles, code=None):
    """Non-zero exit, every error line one line, and the needles in them."""
    assert r.exit_code != 0, r.output
    if code is not None:
        assert r.exit_code == code, r.output
    err = r.stderr.strip().splitlines()
    assert err and all(line.startswith("error") for line in err), r.stderr
    assert "Traceback" not in r.output
    for n in needles:
        assert n in r.stderr, (n, r.stderr)
    return err


def write(path, spec):
    path.write_text(to_toml(spec))
    return path


def test_cli_refuses_non_finite_and_absurd_values(tmp_path):
    refused(cli("run", "plate_hole", "--variant", "appendix", "--set", "bodies.plate.material.E=inf"),
            "plate_hole.toml: bodies.plate.material.E: Input should be a finite number")
    refused(cli("run", "plate_hole", "--variant", "appendix", "--set", "spacing=1e-4"),
            "plate_hole.toml: spacing: the case needs about")
    refused(cli("run", "--spec", write(tmp_path / "t.toml", merge(PLATE, {"time": {"t_end": INF}})), "x"),
            "t.toml: time.t_end: Input should be a finite number")


@pytest.mark.parametrize("args, needle", [
    (["run", "plate_hole", "--threads", "99"], "--threads: must be between 1 and"),
    (["run", "plate_hole", "--threads", "-1"], "--threads: must be between 1 and"),
    (["run", "plate_hole", "--threads", "0"], "--threads: must be between 1 and"),
    (["bench", "plate_hole", "--steps", "0"], "--steps: must be >= 1 (got 0)"),
    (["bench", "plate_hole", "--steps", "-5"], "--steps: must be >= 1 (got -5)"),
    (["bench", "plate_hole", "--repeats", "0"], "--repeats: must be >= 1 (got 0)"),
    (["stability", "--threads", "0"], "--threads: must be between 1 and"),
    (["sweep", "friction", "--jobs", "0"], "--jobs: must be >= 1 (got 0)"),
])
def test_cli_numbers_are_checked(args, needle):
    refused(cli(*args), needle, code=2)


def test_unreadable_spec_files_name_the_file(tmp_path):
    folder = tmp_path / "x.toml"
    folder.mkdir()
    refused(cli("run", "--spec", folder, "x"), f"{folder}: is a folder, not a case file")
    refused(cli("validate", folder), f"{folder}: is a folder")
    binary = tmp_path / "bin.toml"
    binary.write_bytes(b"\x00\x9f\x92\x96garbage\xff")
    refused(cli("validate", binary), f"{binary}: not a UTF-8 text file")
    latin = tmp_path / "latin.toml"
    latin.write_bytes('name = "caf\u00e9"\n'.encode("latin-1"))
    refused(cli("show", latin), f"{latin}: not a UTF-8 text file (byte 0xe9")
    broken = tmp_path / "broken.toml"
    broken.write_text("name = [\n")
    refused(cli("validate", broken), f"{broken}: TOML syntax error")
    refused(cli("run", "--spec", tmp_path / "absent.toml", "x"), "absent.toml: no such file")


def test_validate_of_several_files_names_the_file_of_each_error(tmp_path):
    good = write(tmp_path / "good.toml", PLATE)
    bad1 = write(tmp_path / "bad1.toml", merge(PLATE, {"bodies": {"plate": {"material": {"E": -1.0}}}}))
    sub = tmp_path / "sub"
    sub.mkdir()
    bad2 = write(sub / "bad1.toml", merge(TWO, {"bodies": {"b": {"geometry": {"shape": {"centre": [1.0, 0.0]}}}}}))
    r = cli("validate", good, bad1, bad2)
    assert r.exit_code == 1
    assert f"ok    {good}" in r.stdout
    err = r.stderr.strip().splitlines()
    assert len(err) == 2, err
    assert err[0].startswith(f"error {bad1}: bodies.plate.material.E:")
    assert err[1].startswith(f"error {bad2}: bodies.a:") and "coincide" in err[1]


def test_show_prints_the_estimate():
    r = cli("show", "plate_hole", "--variant", "appendix")
    assert r.exit_code == 0
    assert r.stdout.splitlines()[1].startswith("# estimate: about ") and "particles" in r.stdout.splitlines()[1]
    r = cli("show", "plate_hole", "--variant", "appendix", "--set", "spacing=1e-4")
    assert r.exit_code == 0 and "about 6.1e+11 particles" in r.stdout


# ---------------------------------------------------------------- the examples of the issue
def _spec(over, base=PLATE):
    return merge(base, over)


TWIN = merge(TWO, {"bodies": {"b": {"geometry": {"shape": {"centre": [1.0, 0.0]}}}}})
POLY3 = merge(PLATE, {"bodies": {"plate": {"geometry": {"shape": {"kind": "polygon", "vertices": [
    [0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 4.0, 0.0]]}}}}})
del POLY3["bodies"][0]["geometry"]["shape"]["origin"], POLY3["bodies"][0]["geometry"]["shape"]["size"]
ISSUE_SPECS = {  # a spec file each, run as `sphbench run x --spec FILE`: (spec, what the error line says)
    "E=inf": (_spec({"bodies": {"plate": {"material": {"E": INF}}}}), "bodies.plate.material.E: Input should be a finite"),
    "rho=inf": (_spec({"bodies": {"plate": {"material": {"rho": INF}}}}), "bodies.plate.material.rho: Input should be a finite"),
    "velocity=[nan,0]": (_spec({"bodies": {"plate": {"velocity": [NAN, 0.0]}}}), "bodies.plate.velocity.0: Input should be a finite"),
    "body_force=[0,-inf]": (_spec({"physics": {"body_force": [0.0, -INF]}}), "physics.body_force.1: Input should be a finite"),
    "t_end=inf": (_spec({"time": {"t_end": INF}}), "time.t_end: Input should be a finite"),
    "size=[nan,30]": (_spec({"bodies": {"plate": {"geometry": {"shape": {"size": [NAN, 30.0]}}}}}),
                      "bodies.plate.geometry.shape.size.0: Input should be a finite"),
    "spacing=inf": (_spec({"spacing": INF}), "spacing: Input should be a finite"),
    "origin=[inf,0]": (_spec({"bodies": {"plate": {"geometry": {"shape": {"origin": [INF, 0.0]}}}}}),
                       "bodies.plate.geometry.shape.origin.0: Input should be a finite"),
    "polygon 3D vertices": (POLY3, "bodies.plate.geometry.shape.vertices.0: needs 2 components"),  # and .1, .2
    "lattice_offset 1 component": (_spec({"bodies": {"plate": {"geometry": {"lattice_offset": [0.5]}}}}),
                                   "bodies.plate.geometry.lattice_offset: needs 2 components"),
    "name ../../x": (_spec({"name": "../../x"}), "name: '../../x' cannot be a folder name"),
    "name empty": (_spec({"name": ""}), "name: '' cannot be a folder name"),
    "coinciding bodies": (TWIN, "bodies.a: 26 of its particles coincide with particles of body 'b'"),
    "body with itself": (_spec({"interactions": [{"bodies": ["a", "a"], "mode": "kernel"}]}, TWO),
                         "interactions.0.bodies: an interaction needs two different bodies"),
    "two interactions for a pair": (_spec({"interactions": [{"bodies": ["a", "b"], "mode": "contact"},
                                                            {"bodies": ["b", "a"], "mode": "contact"}]}, TWO),
                                    "interactions.1.bodies: a second interaction for 'b' and 'a'"),
    "E='2.0'": (_spec({"bodies": {"plate": {"material": {"E": "2.0"}}}}), "bodies.plate.material.E: Input should be a valid number"),
    "E=true": (_spec({"bodies": {"plate": {"material": {"E": True}}}}), "bodies.plate.material.E: Input should be a valid number"),
    "dt above the frame interval": (_spec({"time": {"t_end": 1.0, "dt": 0.1}}), "time.dt: 0.1 is above the frame interval 0.02"),
}


@pytest.mark.parametrize("example", list(ISSUE_SPECS))
def test_each_spec_example_of_the_issue_gives_one_line(tmp_path, example):
    spec, says = ISSUE_SPECS[example]
    path = write(tmp_path / "case.toml", spec)
    err = refused(cli("run", "x", "--spec", path), f"{path}: {says}", code=2)
    assert len(err) == (3 if example == "polygon 3D vertices" else 1), err  # one line per wrong vertex


@pytest.mark.parametrize("args, says", [
    (["run", "plate_hole", "--variant", "appendix", "--set", "bodies.plate.material.E=inf"],
     "plate_hole.toml: bodies.plate.material.E: Input should be a finite number"),
    (["run", "plate_hole", "--variant", "appendix", "--set", "spacing=1e-4"], "plate_hole.toml: spacing: the case needs"),
    (["run", "plate_hole", "--threads", "99"], "--threads: must be between 1 and"),
    (["run", "plate_hole", "--threads", "-1"], "--threads: must be between 1 and"),
    (["run", "plate_hole", "--threads", "0"], "--threads: must be between 1 and"),
    (["bench", "--steps", "0"], "--steps: must be >= 1"),
    (["bench", "--steps", "-5"], "--steps: must be >= 1"),
    (["bench", "--repeats", "0"], "--repeats: must be >= 1"),
])
def test_each_command_line_example_of_the_issue_gives_one_line(args, says):
    assert len(refused(cli(*args), says, code=2)) == 1
