"""Bodies split by hand: a touching pair with no interaction declared warns (one line naming both) where the default does what the split did not ask for."""
import numpy as np
import pytest
from typer.testing import CliRunner

from sphbench.catalogue import to_toml, validate
from sphbench.cli import app
from sphbench.integrate import Simulation
from sphbench.scene import build_scene

THESIS = {"viscosity": {"alpha": 1.0}, "xsph": {"eps": 0.5}, "artificial_stress": {"n": 6, "eps": 0.3, "pairs": "all"}}


def _rect(o, s):
    return {"shape": {"kind": "rectangle", "origin": o, "size": s}}


def _split(name="split", left=(0.0, 0.01), right=(0.0, 0.0), gap=0.0, **kw):
    """A 20 x 6 plate as two bodies, [0, 10] and [10 + gap, 20 + gap] along x."""
    bodies = [{"name": "left", "geometry": _rect([0, 0], [10, 6]), "velocity": list(left)},
              {"name": "right", "geometry": _rect([10 + gap, 0], [10, 6]), "velocity": list(right)}]
    for b, extra in zip(bodies, kw.pop("body_extra", [{}, {}])):
        b.update(extra)
    d = {"name": name, "spacing": 1.0, "bodies": bodies, "physics": THESIS, "time": {"steps": 10},
         "output": {"frames": 2}}
    d.update(kw)
    return validate(d, "test")


def test_split_body_moves_as_the_one_body():
    """The default kernel interaction joins touching bodies exactly: the parts of a sheared plate
    move as the whole plate does, to round-off."""
    def plate(split):
        bodies = ([{"name": "left", "geometry": _rect([0, 0], [10, 6])},
                   {"name": "right", "geometry": _rect([10, 0], [10, 6])}] if split
                  else [{"name": "b", "geometry": _rect([0, 0], [20, 6])}])
        conds = [c for b in bodies for c in (
            {"body": b["name"], "select": {"kind": "rows", "side": "top", "count": 1}, "velocity": [0.01, 0.01]},
            {"body": b["name"], "select": {"kind": "rows", "side": "bottom", "count": 1}, "velocity": [0.0, 0.0]})]
        return validate({"name": "shear", "spacing": 1.0, "bodies": bodies, "conditions": conds, "physics": THESIS,
                         "time": {"steps": 300}, "output": {"frames": 2}}, "test")

    runs = [Simulation(plate(s)).run(None).dataset.position.values for s in (False, True)]
    order = [np.lexsort((x[0, :, 1], x[0, :, 0])) for x in runs]
    one, two = (x[-1][o] for x, o in zip(runs, order))
    assert np.abs(one - runs[0][0][order[0]]).max() > 0.5  # it did deform
    assert np.abs(one - two).max() < 1e-12


def test_split_only_by_velocity_warns_naming_both():
    w = build_scene(_split()).warnings
    assert len(w) == 1
    assert w[0].startswith("bodies 'left' and 'right' touch (6 particles of 'left' within 1.5 spacings")
    assert "differ only in their initial velocity" in w[0] and "velocity jump of 0.01 " in w[0]
    assert "velocity_profile" in w[0] and "mode = 'kernel'" in w[0]


@pytest.mark.parametrize("kw", [
    {"left": (0.0, 0.0)},                                                # same velocity: a plain split
    {"interactions": [{"bodies": ["left", "right"], "mode": "kernel"}]},  # the join declared
    {"interactions": [{"bodies": ["left", "right"], "mode": "none"}]},    # apart, declared
    {"body_extra": [{}, {"material": {"E": 2.0}}]},                      # a bonded composite
    {"body_extra": [{}, {"motion": "fixed"}]},                           # a hand-made clamp
    {"gap": 2.0},                                                        # one empty row between them
])
def test_declared_or_different_pairs_are_silent(kw):
    assert build_scene(_split(**kw)).warnings == []


def test_default_none_touching_pair_warns():
    w = build_scene(_split(left=(0.0, 0.0), default_interaction="none")).warnings
    assert len(w) == 1 and w[0].startswith("bodies 'left' and 'right' touch")
    assert "do not interact (default_interaction = 'none'" in w[0] and "pass through each other" in w[0]
    assert build_scene(_split(default_interaction="none", gap=2.0)).warnings == []
    declared = [{"bodies": ["left", "right"], "mode": "none"}]
    assert build_scene(_split(default_interaction="none", interactions=declared)).warnings == []


def test_warning_is_one_stderr_line_once(capsys):
    case = _split(name="split_once")
    build_scene(case)
    build_scene(case)
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("warning: split_once: bodies 'left' and 'right' touch")


def test_validate_warns_and_accepts(tmp_path):
    d = {"name": "split_cli", "spacing": 1.0,
         "bodies": [{"name": "left", "geometry": _rect([0, 0], [10, 6]), "velocity": [0.0, 0.01]},
                    {"name": "right", "geometry": _rect([10, 0], [10, 6])}],
         "time": {"steps": 10}, "output": {"frames": 2}}
    spec = tmp_path / "split_cli.toml"
    spec.write_text(to_toml(d))
    r = CliRunner().invoke(app, ["validate", str(spec)])
    assert r.exit_code == 0, r.output
    assert "ok " in r.stdout
    assert [ln for ln in r.stderr.splitlines() if ln.startswith("warning: split_cli: bodies 'left' and 'right'")]
