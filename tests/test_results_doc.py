"""docs/RESULTS.md is what its template renders from the committed JSON snapshot; the renderer's rules."""
import json

import pytest

from sphbench import results_doc as rd

DATA = {
    "plate_hole": {
        "particles": 6084,
        "variants": {"appendix": {"profile_rms_error_fem": 0.11949, "particles": 6084},
                     "corrected": {"profile_rms_error_fem": 0.04012, "particles": 6084}},
        "radius": [5.0, 10.0, 20.0],
        "ok": True,
        "bad": None,
    },
    "linear_momentum": {"runs": {"kernel u=0.01c MA/MB=10/1": {"restitution": 0.27},
                                 "kernel u=0.01c MA/MB=10/2": {"restitution": 0.331},
                                 "contact u=0.001c MA/MB=10/1": {"restitution": 0.921}}},
    "buckling": {"points": [{"end": "fixed-free", "L": 80.0, "ratio": 0.52}, {"end": "fixed-fixed", "L": 80.0, "ratio": 0.42},
                            {"end": "fixed-free", "L": 42.0, "ratio": 0.45}]},
}


def value(body):
    text, _, why = rd.placeholder_value(body, DATA)
    return text, why


def test_values_formats_and_paths():
    assert value("plate_hole:particles ,") == ("6,084", None)
    assert value("plate_hole:variants.corrected.profile_rms_error_fem .3f") == ("0.040", None)
    assert value("plate_hole:radius[-1] .0f") == ("20", None)
    assert value("plate_hole:radius .0f") == ("5, 10, 20", None)
    assert value('plate_hole:radius .0f "sep= / "') == ("5 / 10 / 20", None)
    assert value("plate_hole:ok") == ("yes", None)
    assert value("plate_hole:bad .3f") == ("n/a", None)
    assert value('linear_momentum:"runs[contact u=0.001c MA/MB=10/1].restitution" .2f') == ("0.92", None)


def test_functions_over_wildcards():
    assert value("plate_hole:variants.*.profile_rms_error_fem .3f") == ("0.119, 0.040", None)
    assert value("max plate_hole:variants.*.profile_rms_error_fem .3f") == ("0.119", None)
    assert value("min plate_hole:variants.*.profile_rms_error_fem .2f") == ("0.04", None)
    assert value("len linear_momentum:runs") == ("3", None)
    assert value("max plate_hole:variants .0f") == ("6084", None)  # every number under a dict
    assert value("range linear_momentum:runs.*.restitution .2f") == ("0.27-0.92", None)
    # both ends the same once formatted: one number
    assert value("range plate_hole:variants.*.particles ,") == ("6,084", None)
    # a filter keeps the entries whose key prints as the value, in their order
    assert value('buckling:"points[?end=fixed-free].ratio" .2f') == ("0.52, 0.45", None)
    assert value('buckling:"points[?L=42].end"') == ("fixed-free", None)
    assert value('buckling:"points[?L~80.2&end=fixed-fixed].ratio"') == ("0.42", None)
    text, why = value('buckling:"points[?L~81].ratio"')
    assert text == rd.NOT_MEASURED and "matches [?L~81]" in why


def test_missing_is_marked_and_named():
    text, why = value("plate_hole:variants.double.particles")
    assert text == rd.NOT_MEASURED and "no key 'double'" in why
    text, why = value("plate_hole:variants .3f")
    assert text == rd.NOT_MEASURED and "is a table" in why
    text, why = value("speed_error:radius")
    assert text == rd.NOT_MEASURED and "speed_error.json" in why
    out = rd.render("a {{plate_hole:particles}} b\nc {{plate_hole:nothing}} d\n", DATA, "t.md.in")
    assert out.text == "a 6084 b\nc (not measured) d\n"
    assert out.used == ["plate_hole"]
    assert len(out.missing) == 1 and out.missing[0].startswith("t.md.in:2:")


@pytest.mark.parametrize("body", ["plate_hole", "plate_hole:particles .3q",
                                  "plate_hole:particles .3f extra", 'plate_hole:"radius[0 .1f'])
def test_bad_placeholders_raise(body):
    with pytest.raises(rd.TemplateError):
        rd.placeholder_value(body, DATA, "t.md.in:1")


def test_snapshot_copies_only_named_reports_and_keeps_old_ones(tmp_path):
    docs, reports = tmp_path / "docs", tmp_path / "reports"
    docs.mkdir(), reports.mkdir()
    (docs / "RESULTS.md.in").write_text("{{plate_hole:particles ,}} {{max linear_momentum:runs.*.restitution}}\n")
    (reports / "plate_hole.json").write_text(json.dumps(DATA["plate_hole"]))
    (reports / "other.json").write_text("{}")
    (docs / "data").mkdir()
    (docs / "data" / "linear_momentum.json").write_text(json.dumps(DATA["linear_momentum"]))
    copied, absent = rd.snapshot(reports, docs)
    assert copied == ["plate_hole"] and absent == ["linear_momentum"]
    assert sorted(p.name for p in (docs / "data").iterdir()) == ["linear_momentum.json", "plate_hole.json"]
    out = rd.build(docs)
    assert out.text == "6,084 0.921\n" and not out.missing


def test_results_md_is_rendered_from_the_snapshot():
    """Every figure in docs/RESULTS.md is the figure in docs/data/*.json (`sphbench docs` rewrites it)."""
    docs = rd.docs_dir()
    out = rd.build(docs)
    assert (docs / "RESULTS.md").read_text() == out.text, "docs/RESULTS.md is stale: run `sphbench docs`"
    for name in out.used:
        p = docs / "data" / f"{name}.json"
        if p.exists():
            json.loads(p.read_text())


def test_cli_check(tmp_path):
    from typer.testing import CliRunner

    from sphbench.cli import app

    res = CliRunner().invoke(app, ["docs", "--check"])
    assert res.exit_code == 0, res.output
    assert "matches" in res.output
