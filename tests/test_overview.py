"""The overview report (sphbench/report/overview.py): what `sphbench report` writes for a case of
one's own that no report reads, checked against values known without the report."""
import json
import re

import numpy as np
import pytest

from sphbench import api
from sphbench import report as rep
from tests.helpers import block_toml

pytestmark = pytest.mark.usefixtures("one_thread")

PULLED = """[[conditions]]
name = "right"
body = "b"
select = { kind = "rows", side = "right", count = 1 }
velocity = [0.002, 0.0]
[[conditions]]
name = "left"
body = "b"
select = { kind = "rows", side = "left", count = 1 }
velocity = [0.0, 0.0]
"""


def _pages(pdf) -> int:
    return len(re.findall(rb"/Type\s*/Page\b(?!s)", pdf.read_bytes()))


def test_a_free_block_keeps_its_momentum_and_energy(tmp_path):
    spec = tmp_path / "drifting_block.toml"
    spec.write_text(block_toml("drifting_block", size=6.0, steps=20, frames=3, velocity=(0.01, 0.005)))
    ds = api.run(str(spec), threads=1)
    pdf, js = rep.report_case(str(spec), tmp_path / "reports")
    m = json.loads(js.read_text())
    assert m["case"] == "drifting_block" and m["report"] == "overview"
    base = m["variants"]["base"]
    assert base["status"] == "complete" and base["steps"] == 20 and base["particles"] == 36
    # a block in uniform translation: no stress, so its energy is 1/2 M |v|^2 throughout
    ke = 0.5 * float(ds.mass.values.sum()) * (0.01 ** 2 + 0.005 ** 2)
    assert base["energy_start"] == pytest.approx(ke, rel=1e-9)
    assert abs(base["energy_change"]) < 1e-9
    assert base["external_forces"] is False and base["momentum_drift"] < 1e-12
    assert base["conditions"] == {} and base["fields_max_end"] == {}
    assert _pages(pdf) == 2  # energy and momentum; the particles (no conditions: no force page)


def test_a_pulled_block_reports_its_conditions(tmp_path):
    spec = tmp_path / "pulled_block.toml"
    spec.write_text(block_toml("pulled_block", size=8.0, steps=60, frames=4, velocity=(0.0, 0.0), more=PULLED))
    ds = api.run(str(spec), threads=1)
    pdf, js = rep.report_case(str(spec), tmp_path / "reports")
    base = json.loads(js.read_text())["variants"]["base"]
    t_end = float(ds.time.values[-1])
    right = base["conditions"]["right"]
    # the prescribed rows move by their velocity times the time run
    assert right["displacement_end"] == pytest.approx([0.002 * t_end, 0.0], abs=1e-12)
    assert base["conditions"]["left"]["displacement_end"] == [0.0, 0.0]
    # the peak is the diagnostic row of the largest force
    f = np.stack([ds["force_right_x"].values, ds["force_right_y"].values], axis=1)
    k = int(np.argmax(np.linalg.norm(f, axis=1)))
    assert right["force_peak"] == pytest.approx(f[k].tolist(), rel=1e-12)
    assert right["force_peak"][0] < 0  # the block holds the pulled rows back
    assert base["external_forces"] is True and base["momentum_drift"] is None
    assert base["von_mises_max_end"] > 0
    assert _pages(pdf) == 3


def test_a_name_that_is_no_case_nor_report_is_one_error():
    with pytest.raises(ValueError, match=r"^no report or case 'no_such_case' \(reports: .*plate_hole"):
        rep.report_case("no_such_case", "reports")


def test_a_case_never_run_says_how_to_run_it(tmp_path):
    spec = tmp_path / "never_run.toml"
    spec.write_text(block_toml("never_run"))
    with pytest.raises(FileNotFoundError, match=r"no stored run of 'never_run' to report: run it first "
                                                r"\(sphbench run --spec .*never_run.toml\)"):
        rep.report_case(str(spec), tmp_path / "reports")


def test_sphbench_report_with_no_argument_includes_a_case_of_ones_own(tmp_path, monkeypatch):
    """`sphbench report` alone writes the overview of a case of a catalogue folder of one's own
    that has a run; a case of that folder never run is not listed."""
    from typer.testing import CliRunner

    from sphbench.cli import app

    own = tmp_path / "cases"
    own.mkdir()
    (own / "my_block.toml").write_text(block_toml("my_block", size=4.0, steps=4, frames=2))
    (own / "my_other_block.toml").write_text(block_toml("my_other_block", size=4.0, steps=4, frames=2))
    monkeypatch.setenv("SPHBENCH_CATALOGUE", str(own))
    api.run("my_block", threads=1)
    assert rep.with_data() == ["my_block"]
    res = CliRunner().invoke(app, ["report", "--out", str(tmp_path / "reports")])
    assert res.exit_code == 0, res.output
    assert json.loads((tmp_path / "reports" / "my_block.json").read_text())["variants"]["base"]["steps"] == 4
    assert not (tmp_path / "reports" / "my_other_block.json").exists()


def test_a_3d_case_of_ones_own_gets_plan_and_side_views(tmp_path):
    """A 3D case (columns of a body array under a sphere moved down at 0.02): the indenter's
    displacement is its velocity times the time run, and the views page is drawn."""
    from tests.test_similarity import _columns_under_a_sphere
    from sphbench.catalogue import to_toml

    spec = _columns_under_a_sphere(1.0)
    spec["time"] = {"steps": 180, "cfl": 0.3}  # the sphere, 2 above the columns, touches at t = 50
    spec["output"] = {"frames": 4}
    path = tmp_path / "columns_of_my_own.toml"
    path.write_text(to_toml(spec))
    ds = api.run(str(path), threads=1)
    pdf, js = rep.report_case(str(path), tmp_path / "reports")
    base = json.loads(js.read_text())["variants"]["base"]
    assert base["dimension"] == 3 and base["particles"] == int(ds.attrs["particles"])
    t_end = float(ds.time.values[-1])
    assert base["conditions"]["ind"]["displacement_end"] == pytest.approx([0.0, 0.0, -0.02 * t_end], abs=1e-12)
    assert base["conditions"]["ind"]["force_peak"][2] > 0  # the columns push the sphere back up
    assert _pages(pdf) == 3
