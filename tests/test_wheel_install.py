"""Packaging: the wheel, installed into a fresh venv, runs the main job from an empty folder; user catalogues and init."""
import os
import site
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from typer.testing import CliRunner

from sphbench.cli import app

ROOT = Path(__file__).resolve().parents[1]
runner = CliRunner()


def test_every_package_and_the_catalogue_are_listed_for_the_build():
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "sphbench").rglob("__init__.py")}
    assert found - set(cfg["packages"]) == set(), "add the package to [tool.setuptools] packages"
    assert cfg["package-dir"]["sphbench._catalogue"] == "catalogue"
    assert cfg["package-data"]["sphbench._catalogue"] == ["*.toml", "sweeps/*.toml"]


def fresh_venv(where: Path) -> Path:
    """A new venv that sees this environment's packages (a .pth line with its site-packages:
    a path, so its own .pth files, the editable install of sphbench among them, are not run)."""
    subprocess.run([sys.executable, "-m", "venv", str(where)], check=True)
    py = where / "bin" / "python"
    own = subprocess.run([py, "-c", "import site; print(site.getsitepackages()[0])"], check=True,
                         capture_output=True, text=True).stdout.strip()
    Path(own, "parent_env.pth").write_text("\n".join(site.getsitepackages()) + "\n")
    return py


@pytest.mark.slow
def test_wheel_runs_the_main_job_from_an_empty_folder(tmp_path):
    pytest.importorskip("setuptools")
    pytest.importorskip("wheel")
    dist = tmp_path / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", "-w", str(dist),
                    str(ROOT)], check=True)
    wheel = next(dist.glob("sphbench-*.whl"))
    py = fresh_venv(tmp_path / "venv")
    subprocess.run([py, "-m", "pip", "install", "-q", "--no-deps", "--no-index", str(wheel)], check=True)
    exe = tmp_path / "venv" / "bin" / "sphbench"
    work = tmp_path / "empty"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("SPHBENCH_RESULTS", "SPHBENCH_CATALOGUE", "PYTHONPATH")}

    def sph(*args):
        r = subprocess.run([str(exe), *args], cwd=work, env=env, capture_output=True, text=True)
        assert r.returncode == 0, (args, r.stdout, r.stderr)
        return r.stdout

    where = subprocess.run([py, "-c", "import sphbench, sphbench.catalogue as c; print(sphbench.__file__); "
                            "print(c.CATALOGUE)"], cwd=work, env=env, capture_output=True, text=True, check=True)
    pkg, cat = where.stdout.split()
    installed = Path(pkg).parent
    assert ROOT not in Path(pkg).parents and installed.parent.name == "site-packages"
    assert Path(cat) == installed / "_catalogue"
    listed = sph("list")
    for name in ("plate_hole", "friction", "rubber_rings"):
        assert name in listed
    assert "ok    sweep rings_stress: 14 points" in sph("validate", "rings_stress")  # the sweeps ship too
    from sphbench.sweep import expand  # the checkout's sweep file, against the installed one
    assert len(sph("sweep", "friction", "--dry-run").splitlines()) == len(expand("friction")[1])
    # the main job, at a size for a test: a run of the case and its report
    sph("run", "plate_hole", "--variant", "corrected", "--set", "spacing=4.0", "--set", "time.t_end=40.0",
        "--threads", "1", "--quiet")
    sph("report", "plate_hole")
    assert (work / "reports" / "plate_hole.json").stat().st_size > 100
    assert (work / "reports" / "plate_hole.pdf").stat().st_size > 10_000
    assert next((work / "results" / "plate_hole").glob("corrected-*/run.nc")).is_file()


def test_init_and_a_user_catalogue(tmp_path, monkeypatch):
    from sphbench.catalogue import CATALOGUE

    # --catalogue sets SPHBENCH_CATALOGUE in this process: unset again after the test
    monkeypatch.delenv("SPHBENCH_CATALOGUE", raising=False)
    mine = tmp_path / "mine"
    r = runner.invoke(app, ["init", str(mine)])
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in mine.glob("*.toml")) == sorted(p.name for p in CATALOGUE.glob("*.toml"))
    assert sorted(p.name for p in mine.glob("sweeps/*.toml")) == sorted(p.name for p in CATALOGUE.glob("sweeps/*.toml"))
    assert (mine / "plate_hole.toml").read_bytes() == (CATALOGUE / "plate_hole.toml").read_bytes()
    r = runner.invoke(app, ["init", str(mine)])
    assert r.exit_code == 2 and "--force overwrites them" in r.output and r.output.count("\n") == 1
    # a case of the user's own, and a built-in one edited: found by name before the built-in catalogue
    (mine / "block.toml").write_text('name = "block"\ndescription = "my block"\n[[bodies]]\nname = "b"\n'
                                     'geometry = {shape = {kind = "rectangle", origin = [0, 0], size = [4, 4]}}\n'
                                     '[time]\nsteps = 3\n')
    text = (mine / "wall_bounce.toml").read_text()
    (mine / "wall_bounce.toml").write_text(text.replace('description = "', 'description = "EDITED ', 1))
    (mine / "sweeps" / "blocks.toml").write_text('name = "blocks"\ncase = "block"\n[grid]\nspacing = [1.0, 0.5]\n')
    r = runner.invoke(app, ["--catalogue", str(mine), "list"])
    assert r.exit_code == 0 and "my block" in r.output and "EDITED" in r.output
    r = runner.invoke(app, ["--catalogue", str(mine), "validate", "block", "blocks"])
    assert r.exit_code == 0, r.output
    assert "ok    block: 1 variant(s), 16 particles" in r.output and "ok    sweep blocks: 2 points" in r.output
    (mine / "sweeps" / "bad.toml").write_text('name = "bad"\ncase = "block"\n[grid]\nspacing = [1.0, -1.0]\n')
    r = runner.invoke(app, ["--catalogue", str(mine), "validate", "bad"])
    assert r.exit_code == 1 and "bad.toml: sweep bad, point spacing=-1.0" in r.output
    monkeypatch.setenv("SPHBENCH_CATALOGUE", str(mine))
    r = runner.invoke(app, ["run", "block", "--quiet"])
    assert r.exit_code == 0 and "complete" in r.output, r.output
    monkeypatch.setenv("SPHBENCH_CATALOGUE", str(tmp_path / "nowhere"))
    r = runner.invoke(app, ["list"])
    assert r.exit_code == 2 and r.output.strip() == f"error: SPHBENCH_CATALOGUE: {tmp_path / 'nowhere'} is not a folder"
    monkeypatch.delenv("SPHBENCH_CATALOGUE")
    r = runner.invoke(app, ["--catalogue", str(tmp_path / "nowhere"), "list"])
    assert r.exit_code == 2 and r.output.strip() == f"error: --catalogue: {tmp_path / 'nowhere'} is not a folder"
