"""Conservation (issue 4): linear momentum in a collision, angular momentum of a
spinning disc, the Jaumann rotation of stress, and the measures the reports use."""
import math

import numpy as np
import pytest

from sphbench import measures
from sphbench.catalogue import load_all, resolve, resolve_raw
from sphbench.integrate import Simulation
from sphbench.stack import Stack


def _disc(R, spin=0.0, velocity=None, centre=(0.0, 0.0), name="ball", mass=None):
    b = {"name": name, "spin": spin,
         "geometry": {"lattice_offset": [0.0, 0.0],
                      "shape": {"kind": "disc", "centre": list(centre), "radius": R, "closed": False}}}
    if velocity is not None:
        b["velocity"] = list(velocity)
    if mass is not None:
        b["particle_mass"] = mass
        b["material"] = {"rho": mass}
    return b


def _pair(u=0.05, mb=0.5, steps=300, mode="kernel"):
    raw = {"name": "pair", "bodies": [_disc(4.0, velocity=[u, 0.0], centre=(-5.0, 0.0), name="A"),
                                      _disc(4.0, centre=(6.0, 0.0), name="B", mass=mb)],
           "interactions": [{"bodies": ["A", "B"], "mode": mode}],
           "physics": {"xsph": {"eps": 0.5}, "artificial_stress": {"n": 6, "eps": 0.3, "pairs": "all"}},
           "time": {"steps": steps}, "output": {"frames": 10}}
    return resolve_raw(raw, "test")


def test_collision_conserves_total_momentum_and_exchanges_it():
    res = Simulation(_pair()).run(None)
    ds = res.dataset
    assert res.status == "complete"
    P = measures.body_momenta(ds)  # (time, body, axis)
    p0 = P[0].sum(axis=0)
    # momentum really moved from A to B (the test is not vacuous) ...
    assert P[-1, 1, 0] > 0.2 * p0[0]
    assert P[-1, 0, 0] < 0.8 * p0[0]
    # ... and the total, per step and per frame, stayed put to round-off
    drift_steps = np.linalg.norm(measures.step_momentum(ds) - p0, axis=1) / np.linalg.norm(p0)
    assert drift_steps.max() < 1e-12
    assert measures.relative_drift(P.sum(axis=1)).max() < 1e-12


def test_per_body_momenta_sum_to_the_diagnostic_total():
    ds = Simulation(_pair(steps=50)).run(None).dataset
    P = measures.body_momenta(ds).sum(axis=1)
    k = np.searchsorted(ds.time_of_step.values, ds.time.values[-1])
    assert np.allclose(P[-1], measures.step_momentum(ds)[k], rtol=0, atol=1e-14)


def test_independent_bodies_do_not_exchange_momentum():
    c = _pair(steps=300, mode="none")
    ds = Simulation(c).run(None).dataset
    P = measures.body_momenta(ds)
    assert np.all(P[:, 1, :] == 0.0)  # B never feels A


def _spin(R, spin, corrected, steps=None, t_end=None, xsph=None, viscosity=True):
    raw = {"name": "spin", "bodies": [_disc(R, spin=spin)],
           "physics": {"gradient_correction": corrected, "xsph": {"eps": xsph} if xsph else None,
                       "viscosity": {"alpha": 1.0} if viscosity else None},
           "time": {"steps": steps} if steps else {"t_end": t_end}, "output": {"frames": 10}}
    return resolve_raw(raw, "test")


def test_rigid_rotation_reads_as_strain_at_the_surface_without_the_correction():
    """The root cause of the thesis's lost rotation: the SPH velocity gradient of a
    rigid spin is not antisymmetric where the kernel is cut off by the free surface."""
    w = 0.01
    out = {}
    for corrected in (False, True):
        sim = Simulation(_spin(12.0, w, corrected, steps=1))
        sim.run(None)
        L = sim.state.L
        e = 0.5 * (L + L.transpose(0, 2, 1))
        spin = 0.5 * (L[:, 1, 0] - L[:, 0, 1])
        r = np.linalg.norm(sim.scene.x, axis=1)
        out[corrected] = (np.sqrt((e**2).sum(axis=(1, 2))) / w, spin / w, r)
    e_std, s_std, r = out[False]
    e_cor, s_cor, _ = out[True]
    assert e_std[r < 8].max() < 1e-12  # the interior is fine either way
    assert e_std.max() > 0.1  # the rim sees a spurious strain rate of ~0.19 omega
    assert s_std.min() < 0.6  # and under-reads the spin
    assert e_cor.max() < 1e-12
    assert np.allclose(s_cor, 1.0, atol=1e-12)


def test_spinning_disc_keeps_angular_momentum_with_dissipation_off():
    """XSPH and viscosity off, corrected gradient: L is kept over a quarter turn."""
    c = _spin(6.0, 0.02, True, t_end=0.25 * 2 * math.pi / 0.02, viscosity=False)
    ds = Simulation(c).run(None).dataset
    L = ds.angular_momentum_z.values
    x0, v0, m = ds.position.values[0], ds.velocity.values[0], ds.mass.values
    L0 = np.sum(m * (x0[:, 0] * v0[:, 1] - x0[:, 1] * v0[:, 0]))
    assert np.max(np.abs(L / L0 - 1.0)) < 1e-3
    ang = np.degrees(measures.rotation_angle(ds.position.values, m))
    assert abs(ang[-1] - 90.0) < 3.0  # it really turned


def test_standard_gradient_loses_angular_momentum_of_a_small_disc():
    """The same disc with the standard gradient loses more than 10% over the same
    quarter turn (the measured defect, kept available as written)."""
    c = _spin(5.0, 0.02, False, t_end=0.5 * 2 * math.pi / 0.02)
    ds = Simulation(c).run(None).dataset
    L = ds.angular_momentum_z.values
    assert L[-1] / L[0] < 0.9


def test_jaumann_terms_rotate_a_prestressed_particle():
    """dS/dt = 2G(eps_dot - tr/3) + S Omega^T + Omega S for a rigid spin W: with
    S = diag(a, b), dS_xy/dt = omega (a - b) and the diagonal stays."""
    mod = Stack(2, "cubic_spline", []).module()
    w, a, b, dt = 0.3, 2.0, -1.0, 1e-3
    L = np.zeros((1, 2, 2))
    L[0, 0, 1], L[0, 1, 0] = -w, w  # v = w (-y, x)
    S = np.zeros((1, 3, 3))
    S[0, 0, 0], S[0, 1, 1] = a, b
    one = np.ones(1)
    P, sig, sr2 = np.zeros(1), np.zeros((1, 2, 2)), np.zeros((1, 2, 2))
    x, v, Q = np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((1, 8))
    mod.update(dt, np.zeros(1), L, np.zeros(1), one.copy(), one.copy(), S, one, 0.5 * one, P, sig, sr2, x, v, one, one, Q)
    assert S[0, 0, 1] == pytest.approx(dt * w * (a - b), rel=1e-12)
    assert S[0, 1, 0] == S[0, 0, 1]
    assert S[0, 0, 0] == a and S[0, 1, 1] == b


def test_rotation_angle_of_a_rigidly_rotated_set():
    rng = np.random.default_rng(0)
    x0 = rng.normal(size=(50, 2)) + [3.0, -1.0]
    m = rng.uniform(0.5, 1.5, 50)
    angles = np.radians([0, 100, 200, 300, 400])
    c = np.sum(m[:, None] * x0, axis=0) / m.sum()
    frames = []
    for th in angles:
        R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
        frames.append((x0 - c) @ R.T + c + [th, 2 * th])  # plus a translation
    got = measures.rotation_angle(np.array(frames), m)
    assert np.allclose(got, angles, atol=1e-12)


def test_spin_rate_of_a_rigid_spin():
    x = np.array([[[1.0, 0.0], [-1.0, 0.0], [0.0, 2.0], [0.0, -2.0]]])
    w = 0.7
    v = w * np.stack([-x[..., 1], x[..., 0]], axis=-1) + [0.3, 0.1]
    om, L, inertia = measures.spin_rate(x, v, np.ones(4))
    assert om[0] == pytest.approx(w)
    assert inertia[0] == pytest.approx(10.0)


def test_catalogue_cases_validate():
    for name in ("linear_momentum", "angular_momentum", "rubber_rings"):
        cases = load_all(name)
        assert cases
    from sphbench.scene import build_scene

    assert build_scene(resolve("angular_momentum", "appendix_xsph0")).n == 437
    assert build_scene(resolve("linear_momentum", "u0.01c")).n == 2 * 437
    assert build_scene(resolve("rubber_rings", "stress_off")).n == 2 * 1018


def test_mass_ratio_sweep_expands_to_the_appendix_grid():
    from sphbench.sweep import expand

    raw, points = expand("mass_ratio")
    assert len(points) == 18
    ratios = sorted({round(p.case.bodies[0].particle_mass or 1.0, 9) / p.case.body("B").particle_mass for p in points})
    assert np.allclose(ratios, [10 / 6, 2.0, 2.5, 10 / 3, 5.0, 10.0])
    for p in points:  # B's density follows its particle mass
        assert p.case.body("B").material.rho == p.case.body("B").particle_mass


def test_sweep_points_filter_on_the_cli():
    from typer.testing import CliRunner

    from sphbench.cli import app

    r = CliRunner().invoke(app, ["sweep", "mass_ratio", "--dry-run", "--points", "u0.001c*"])
    assert r.exit_code == 0, r.output
    lines = [ln for ln in r.output.splitlines() if ln.strip()]
    assert len(lines) == 6 and all(ln.startswith("u0.001c_ratio10:") for ln in lines)
    r = CliRunner().invoke(app, ["sweep", "mass_ratio", "--points", "no_such_point"])
    assert r.exit_code != 0 and "matches no point" in r.output
