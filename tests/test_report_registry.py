"""The report registry (sphbench/report/__init__.py): every report found, its settings validated
with an error naming the field, and `sphbench report` with no argument runs those with runs to read."""
import pytest
from pydantic import BaseModel, ConfigDict

from sphbench import report as rep
from sphbench.catalogue import case_paths, read_toml, resolve


def test_every_report_is_registered_with_what_it_reads():
    regs = rep.reports()
    for name in ("plate_hole", "speed_error", "buckling", "linear_momentum", "friction", "indentation",
                 "waisted_damage", "hard_precipitate", "angular_momentum", "rubber_rings"):
        assert name in regs
    assert regs["speed_error"].cases == () and "plate_hole_resolution" in regs["speed_error"].sweeps
    assert regs["plate_hole"].cases == ("plate_hole",)
    assert regs["friction"].module == "sphbench.report.contact"


def test_catalogue_report_settings_validate():
    regs = rep.reports()
    checked = 0
    for name, path in case_paths().items():
        if name in regs and read_toml(path).get("report"):
            rep.validate_settings(regs[name])
            checked += 1
    assert checked >= 10


def test_a_bad_setting_is_one_error_naming_the_field():
    entry = rep.reports()["plate_hole"]
    case = resolve("plate_hole", "appendix")
    bad = case.model_copy(update={"report": {**case.report, "hole_radius": "ten"}})
    with pytest.raises(ValueError, match=r"^plate_hole.toml: variants.appendix.report.hole_radius: "):
        rep.check_settings(entry, bad, "plate_hole.toml")
    unknown = case.model_copy(update={"report": {**case.report, "hole_radiuss": 10.0}})
    with pytest.raises(ValueError, match=r"report.hole_radiuss: Extra inputs are not permitted"):
        rep.check_settings(entry, unknown, "plate_hole.toml")


def test_a_new_report_registers_with_a_few_lines(tmp_path):
    class Settings(BaseModel):
        model_config = ConfigDict(extra="forbid", strict=True)

    @rep.register("probe_report", settings=Settings, cases=("probe_case",))
    def report(name, out_dir):
        return out_dir / f"{name}.pdf", out_dir / f"{name}.json"

    try:
        assert rep.reports()["probe_report"].cases == ("probe_case",)
        assert rep.report_case("probe_report", tmp_path)[1] == tmp_path / "probe_report.json"
        assert "probe_report" not in rep.with_data()  # no run of probe_case
    finally:
        rep._REGISTRY.pop("probe_report")


def test_with_data_finds_a_sweep_only_report(monkeypatch):
    from sphbench import store

    assert "speed_error" not in rep.with_data()
    summary = store.results_root() / "sweeps" / "plate_hole_resolution" / "summary.nc"
    summary.parent.mkdir(parents=True)
    summary.write_bytes(b"")
    assert rep.with_data() == ["speed_error"]
