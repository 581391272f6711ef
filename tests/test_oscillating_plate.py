"""The oscillating plate case: its spec (velocity profile, clamp), its sweep, and its report's period reading."""
import numpy as np
import pytest

from sphbench.catalogue import SpecError, load_all, read_toml
from sphbench.mode_shapes import CANTILEVER_KL, cantilever_shape, plate_omega
from sphbench.report import oscillating_plate as rep
from sphbench.scene import build_scene
from sphbench.sweep import _nest, sweep_paths


def _plate(**over):
    return load_all("oscillating_plate", None, _nest({"spacing": 0.25, **over}))[0]


def test_mode_shape_is_the_clamped_free_beam_mode():
    """f(0) = f'(0) = 0, f''(1) = f'''(1) = 0 (free end), f(1) = 1; 1 + cos kL cosh kL = 0."""
    for mode, kl in enumerate(CANTILEVER_KL, 1):
        assert abs(1 + np.cos(kl) * np.cosh(kl)) < 1e-9
        e = 1e-3
        f = lambda x: cantilever_shape(np.array(x, float), mode)  # noqa: E731
        assert f([0.0])[0] == 0 and abs(f([1.0])[0] - 1) < 1e-12
        assert abs(f([e])[0]) / e < kl * kl * e  # f'(0) = 0: f grows as x^2
        # one-sided differences at the free end: f''(1) = 0 and f'''(1) = 0
        y = f([1.0, 1 - e, 1 - 2 * e, 1 - 3 * e])
        assert abs(y[0] - 2 * y[1] + y[2]) / e**2 < 1e-2 * kl**2
        assert abs(y[0] - 3 * y[1] + 3 * y[2] - y[3]) / e**3 < 2e-2 * kl**4
    assert cantilever_shape(np.array([-0.2]))[0] == 0.0


def test_thin_plate_period_by_hand():
    """E = 1, nu = 0.3975, rho = 1, t = 1, L = 10: E' = 1 / (1 - 0.158) = 1.18763,
    k = 0.18751, omega^2 = E' k^4 / 12 = 1.2235e-4, T = 568.03."""
    assert abs(2 * np.pi / plate_omega(1.0, 0.3975, 1.0, 1.0, 10.0) - 568.03) < 0.01


def test_velocity_profile_and_clamp_in_the_scene():
    """The plate's particles start with v_y = V0 f(x / L) (V0 at the tip, 0 in the clamp),
    and the clamp holds every component of the particles behind the clamp face."""
    case = _plate()
    sc = build_scene(case)
    x = sc.x[:, 0]
    want = 0.001 * cantilever_shape(x / 10.0)
    np.testing.assert_allclose(sc.v[:, 1], want, atol=1e-15)
    assert np.all(sc.v[:, 0] == 0)
    tip = x == x.max()
    assert abs(sc.v[tip, 1].mean() - 0.001 * cantilever_shape(np.array([x.max() / 10]))[0]) < 1e-15
    held = x < 0
    assert held.sum() == 4 * 4 and np.all(sc.vmask[held]) and not sc.vmask[~held].any()
    assert np.all(sc.v[held] == 0)
    # the quadratic form sees the clamped particles on the clamp face x = 0
    S = sc.extra["Sq"]
    np.testing.assert_allclose(x[held] + S[held, 0], 0.0, atol=1e-12)
    assert np.all(S[~held] == 0) and np.all(sc.extra["eq"][held] == 0)


def test_profile_and_clamp_errors_name_the_field():
    with pytest.raises(SpecError, match="bodies.plate.velocity_profile"):
        _plate(**{"bodies.plate.velocity_profile.axis": 2})
    with pytest.raises(SpecError, match="velocity_profile.shape"):
        _plate(**{"bodies.plate.velocity_profile.shape": "sine"})
    with pytest.raises(SpecError, match="conditions.clamp.select"):
        _plate(**{"conditions.0.select": {"kind": "rows"}})


def test_force_schedule_is_validated():
    from sphbench.spec import ForceCondition

    f = ForceCondition(kind="force", body="b", force=[1.0, 0.0], schedule=[[0, 0], [10, 1], [20, 1], [20, 0]])
    assert f.schedule[-1] == (20.0, 0.0)
    with pytest.raises(ValueError, match="non-decreasing"):
        ForceCondition(kind="force", body="b", force=[1.0, 0.0], schedule=[[5, 0], [1, 1]])
    with pytest.raises(ValueError, match="not both"):
        ForceCondition(kind="force", body="b", force=[1.0, 0.0], ramp_time=3.0, schedule=[[0, 1]])


def test_sweep_file_matches_its_generator():
    text = sweep_paths()["oscillating_plate"].read_text()
    assert text.strip() == rep.sweep_text().strip()
    raw = read_toml(sweep_paths()["oscillating_plate"])
    names = [p["name"] for p in raw["points"]]
    assert len(names) == (len(rep.SCHEMES) * (len(rep.RESOLUTIONS) + 1) + len(rep.ENERGY_ONLY)
                          + len(rep.RELATIVE) * (len(rep.RELATIVE_RESOLUTIONS) + 1))


def test_period_from_zero_crossings():
    """A sampled sine of period 7.3 (40 samples a period): the crossings' period to 1e-5."""
    t = np.linspace(0, 2.1 * 7.3, 85)
    y = 0.09 * np.sin(2 * np.pi * t / 7.3) + 1e-4 * np.sin(2 * np.pi * t / 1.1)
    tc = rep.crossings(t, y)
    assert len(tc) == 4
    assert abs(2 * np.mean(np.diff(tc)) / 7.3 - 1) < 2e-3
    tc = rep.crossings(t, 0.09 * np.sin(2 * np.pi * t / 7.3))
    assert abs(2 * np.mean(np.diff(tc)) / 7.3 - 1) < 1e-5


@pytest.mark.slow
def test_a_coarse_plate_has_the_period_of_its_modal_analysis():
    """4 particles through the thickness, 1.1 periods, the quadratic form: the measured
    period is that of the linear modal analysis of the same discrete system
    (benchmarks/plate_modal.py: 1.0512 T_theory), within the reading's 0.3%."""
    from sphbench.integrate import Simulation

    case = _plate(**{"time.t_end": 625.0, "output.frames": 44})
    r = Simulation(case).run(None)
    assert r.status == "complete"
    ds = r.dataset
    x0 = ds.position.values[0]
    tip = np.flatnonzero(x0[:, 0] == x0[:, 0].max())
    y = ds.position.values[:, tip, 1].mean(axis=1) - x0[tip, 1].mean()
    tc = rep.crossings(ds.time.values, y)
    T = 2 * np.mean(np.diff(tc))
    assert abs(T / 568.034 - 1.0512) < 0.003


def test_force_schedule_ramps_holds_and_releases_the_load():
    """A force [F, 0] on every particle of a free block, scheduled [[0, 0], [3, 1], [4.65, 1],
    [4.65, 0]]: the total momentum gains dt F factor(t_n) per step (internal forces sum to
    zero), so after the release it is F dt sum_n factor(t_n) and stays there."""
    from sphbench.integrate import Simulation
    from sphbench.physics.schedule import factor
    from tests.helpers import block_case

    sched = [[0.0, 0.0], [3.0, 1.0], [4.65, 1.0], [4.65, 0.0]]  # breaks between steps
    F = 0.02
    case = block_case(4, 4, physics={"viscosity": False}, steps=24,
                      extra={"time": {"steps": 24, "dt": 0.3},
                             "conditions": [{"kind": "force", "body": "b", "force": [F, 0.0], "schedule": sched}]})
    sim = Simulation(case)
    r = sim.run(None)
    assert r.status == "complete"
    ts = 0.3 * np.arange(24)
    want = F * 0.3 * sum(factor(sched, t) for t in ts)
    p = (sim.scene.m[:, None] * sim.state.v).sum(axis=0)
    assert abs(p[0] - want) < 1e-12 and abs(p[1]) < 1e-15
    assert want > 0 and factor(sched, 4.8) == 0.0


def test_run_takes_a_spec_file_without_a_case_name(tmp_path):
    """`sphbench run --spec FILE` runs the file; with neither a name nor --spec, one error line."""
    from typer.testing import CliRunner

    from sphbench.cli import app

    spec = tmp_path / "plate.toml"
    spec.write_text((sweep_paths()["oscillating_plate"].parent.parent / "oscillating_plate.toml").read_text())
    r = CliRunner().invoke(app, ["run", "--spec", str(spec), "--set", "spacing=0.5", "--set", "time.t_end=1.0",
                                 "--quiet", "--threads", "1"])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(app, ["run"])
    assert r.exit_code != 0 and "give a case name" in r.output
