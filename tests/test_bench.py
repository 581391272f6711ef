"""The bench command and the resolution sweep (issue 7). No speed target is
asserted here: targets are checked with `sphbench bench` on a quiet machine."""
import json

from typer.testing import CliRunner

from sphbench.cli import app
from sphbench.sweep import expand


def test_bench_fields_are_sane(tmp_path):
    r = CliRunner().invoke(app, ["bench", "plate_hole", "--steps", "5", "--repeats", "1", "--threads", "1",
                                 "--set", "spacing=4.0", "--json"])
    assert r.exit_code == 0, r.output
    res = json.loads(r.output)
    assert res["particles"] == 384 and res["threads"] == 1
    for k in ("particle_steps_per_second", "pairs_per_second", "compile_seconds", "peak_memory_bytes"):
        assert res[k] > 0, k
    assert res["pairs_per_second"] > res["particle_steps_per_second"]  # many pairs per particle
    assert set(res["phase_seconds_per_step"]) >= {"neighbour_search", "pass1_gradient_density", "stress_update",
                                                   "pass2_acceleration", "integration", "diagnostics"}
    assert list((tmp_path / "results" / "bench").glob("plate_hole-*.nc"))


def test_resolution_sweep_expands():
    raw, points = expand("plate_hole_resolution")
    names = [p.name for p in points]
    assert names[:4] == ["spacing=2.0", "spacing=1.0", "spacing=0.5", "spacing=0.25"]
    assert all(p.case.variant == "corrected" for p in points)
    radii = [p.case.report["hole_radius"] / p.case.spacing for p in points[:4]]
    assert radii == [5, 10, 20, 40]
    kinds = {p.name: p.case.kernel.kind for p in points}
    assert kinds["wendland,spacing=1.0"] == "wendland_c2" and kinds["spacing=1.0"] == "cubic_spline"
    assert {p.case.time.cfl for p in points} == {0.3, 0.15}
    ramped = [p for p in points if p.name.startswith("ramped")]
    assert [p.case.spacing for p in ramped] == [1.0, 0.5, 0.25, 0.125]
    assert all([list(s) for s in c.schedule] == [[0.0, 0.0], [100.0, 1.0]] for p in ramped for c in p.case.conditions)
    total = [p for p in points if p.name.startswith("total")]
    assert [p.case.spacing for p in total] == [1.0, 0.5, 0.25, 0.125]
    for p in total:
        ph = p.case.physics
        assert ph.formulation == "total" and ph.artificial_stress is None and ph.xsph is None
        assert not ph.gradient_correction and all(c.schedule for c in p.case.conditions)


def test_speed_error_report_writes_the_named_keys(tmp_path, monkeypatch):
    """speed_error.json carries the issue's keys as lists over the main series, from
    the sweep's runs (two coarse plate runs stand in for the sweep here)."""
    from sphbench.catalogue import resolve
    from sphbench.report import speed_error
    from sphbench.runner import run_case

    runs = []
    for sp in (4.0, 2.0):
        c = resolve("plate_hole", "corrected", {"spacing": sp, "time": {"t_end": 40.0}, "output": {"frames": 8}})
        runs.append((f"spacing={sp}", run_case(c).dataset))
    monkeypatch.setattr(speed_error, "_sweep_runs", lambda sweep: runs if sweep == speed_error.SWEEP else [])
    pdf, js = speed_error.report("speed_error", tmp_path)
    d = json.loads(js.read_text())
    for k in ("radius", "particles", "wall_seconds", "profile_rms_error_fem", "surface_ratio"):
        assert isinstance(d[k], list) and len(d[k]) == 2, k
    assert d["radius"] == [2.5, 5.0] and d["particles"][1] > d["particles"][0]
    assert isinstance(d["convergence_order"], float)
    assert d["dynamic"] is None and pdf.stat().st_size > 1000


def test_a_partial_sweep_keeps_the_other_points_in_its_summary(tmp_path, monkeypatch):
    from concurrent.futures import ThreadPoolExecutor

    from sphbench import store, sweep

    (tmp_path / "probe.toml").write_text('name = "probe"\ncase = "sliding_block"\n'
                                         '[grid]\n"interactions.0.mu" = [0.2, 0.4]\n')
    monkeypatch.setattr(sweep, "SWEEPS", tmp_path)
    fake = {"status": "complete", "path": "p", "steps": 1, "wall_seconds": 0.1, "message": ""}
    monkeypatch.setattr(sweep, "_run_point", lambda *a, **k: dict(fake))
    with ThreadPoolExecutor(1) as ex:
        sweep.run_sweep("probe", executor=ex, echo=lambda *a: None)
        sweep.run_sweep("probe", executor=ex, echo=lambda *a: None, only=["*0.4*"])
    summ = store.read(store.results_root() / "sweeps" / "probe" / "summary.nc")
    assert [str(p) for p in summ.point.values] == ["mu=0.2", "mu=0.4"]


def test_second_process_loads_the_compiled_step_from_the_cache(tmp_path):
    """The compiled step of a scene is written once and loaded by the next process,
    whatever its string hash seed (fast-math flags used to enter numba's cache entries
    in set order, which follows the seed, so every process compiled again)."""
    import os
    import subprocess
    import sys

    code = ("from sphbench.integrate import Simulation; from tests.helpers import block_case; "
            "import numpy as np; s = Simulation(block_case(4, 4, physics={'viscosity': {'alpha': 1.0}, "
            "'xsph': {'eps': 0.5}, 'artificial_stress': {'n': 4}})); s.rebuild(); "
            "s.advance(1, np.inf, np.zeros((1, len(s.diag_cols))))")
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

    def run(seed):
        env = dict(os.environ, PYTHONHASHSEED=str(seed), NUMBA_CACHE_DIR=str(tmp_path / "numba"),
                   SPHBENCH_CACHE=str(tmp_path / "sphbench"), NUMBA_NUM_THREADS="1")
        subprocess.run([sys.executable, "-c", code], cwd=root, env=env, check=True)
        return {p: p.stat().st_mtime_ns for p in tmp_path.rglob("*") if p.is_file()}

    first = run(1)
    assert any(p.suffix == ".nbc" for p in first)
    assert run(2) == first  # nothing compiled, nothing written
