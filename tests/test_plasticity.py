"""Radial return (von Mises, elastic-perfectly plastic) in the generated step."""
import numpy as np
import pytest

from sphbench.catalogue import validate
from sphbench.integrate import Simulation
from sphbench.physics.plasticity import radial_return, von_mises
from sphbench.scene import build_scene


def _case(include_szz=True, yield_stress=0.02, bodies=None, extra_body=False):
    bodies_spec = [{"name": "block", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0], "size": [3, 2]}}}]
    if extra_body:
        bodies_spec.append({"name": "hard", "geometry": {"shape": {"kind": "rectangle", "origin": [3, 0], "size": [2, 2]}}})
    pl = {"yield_stress": yield_stress, "include_szz": include_szz}
    if bodies is not None:
        pl["bodies"] = bodies
    return validate({"name": "t", "bodies": bodies_spec, "physics": {"plasticity": pl}, "time": {"steps": 1}}, "test")


def _update(sim, S_trial):
    """Run the generated per-particle update on a hand-set trial stress (L = 0,
    so the Jaumann/Hooke update leaves S unchanged and only the return acts)."""
    sc, st = sim.scene, sim.state
    st.S[:] = S_trial
    st.L[:] = 0.0
    st.drho[:] = 0.0
    extra = [st.extra[a] for a in sc.stack.arrays]
    sim.mod.update(0.1, sim.prm, st.L, st.drho, st.rho, sc.rho0, st.S, sc.K, sc.G, st.P, st.sig, st.sr2, st.x, st.v, sc.m, sc.cs, sim.Q, *extra)
    return st.S.copy()


def _dev(a, b, c, zz):
    S = np.zeros((3, 3))
    S[0, 0], S[1, 1], S[0, 1], S[1, 0], S[2, 2] = a, b, c, c, zz
    return S


@pytest.mark.parametrize("include_szz", [True, False])
def test_radial_return_single_particle(include_szz):
    sim = Simulation(_case(include_szz))
    n = sim.scene.n
    S = _dev(0.03, -0.01, 0.012, -0.02)  # traceless, sqrt(3 J2) well above 0.02
    out = _update(sim, np.broadcast_to(S, (n, 3, 3)))
    ref, lf = radial_return(S, 0.02, include_szz)
    assert lf < 1.0
    np.testing.assert_allclose(out[0], ref, rtol=1e-12, atol=1e-15)
    # by hand: J2 with S_zz = (0.03^2 + 0.01^2 + 0.02^2 + 2 0.012^2) / 2
    j2 = 0.5 * (0.03**2 + 0.01**2 + 2 * 0.012**2 + (0.02**2 if include_szz else 0.0))
    np.testing.assert_allclose(out[0], S * 0.02 / np.sqrt(3 * j2), rtol=1e-12)
    vm = np.sqrt(1.5 * np.sum(out[0] * out[0])) if include_szz else np.sqrt(1.5 * np.sum(out[0, :2, :2] ** 2))
    assert vm == pytest.approx(0.02, rel=1e-12)
    # equivalent plastic strain increment (sqrt(3 J2) - sigma_Y) / (3 G)
    G = sim.scene.G[0]
    assert sim.state.extra["plastic_strain"][0] == pytest.approx((np.sqrt(3 * j2) - 0.02) / (3 * G), rel=1e-12)


def test_j2_with_and_without_szz_differ():
    S = _dev(0.01, 0.0, 0.0, -0.01)  # in-plane J2 = 5e-5, with S_zz 1e-4
    a, la = radial_return(S, 0.015, True)
    b, lb = radial_return(S, 0.015, False)
    assert la == pytest.approx(0.015 / np.sqrt(3e-4))
    assert lb == 1.0  # in-plane sqrt(3 J2) = 0.01225 < 0.015: elastic without S_zz
    sim_with, sim_without = Simulation(_case(True, 0.015)), Simulation(_case(False, 0.015))
    n = sim_with.scene.n
    np.testing.assert_allclose(_update(sim_with, np.broadcast_to(S, (n, 3, 3)))[0], a, rtol=1e-12)
    np.testing.assert_allclose(_update(sim_without, np.broadcast_to(S, (n, 3, 3)))[0], S, rtol=1e-12)


def test_below_yield_untouched_and_body_selection():
    sim = Simulation(_case(yield_stress=0.02, bodies=["block"], extra_body=True))
    sc = sim.scene
    S = _dev(0.03, -0.01, 0.012, -0.02)
    small = S * 0.1
    trial = np.broadcast_to(S, (sc.n, 3, 3)).copy()
    trial[0] = small
    out = _update(sim, trial)
    block = sc.body == 0
    np.testing.assert_array_equal(out[0], small)  # below yield: l = 1
    hard = np.flatnonzero(~block)
    assert len(hard) and np.all(out[hard] == S)  # the body left out of plasticity stays elastic
    assert np.all(np.isinf(sim.state.extra["yield_stress"][hard]))
    assert np.all(von_mises_dev(out[np.flatnonzero(block)[1:]]) <= 0.02 * (1 + 1e-12))


def von_mises_dev(S):
    return np.sqrt(1.5 * np.sum(S * S, axis=(-2, -1)))


def test_von_mises_of_total_stress():
    # uniaxial sigma_xx = 1 in plane strain with sigma_zz = nu: sqrt(1 - nu + nu^2)
    s = np.array([[1.0, 0.0], [0.0, 0.0]])
    assert von_mises(s, 0.3) == pytest.approx(np.sqrt(1 - 0.3 + 0.09))
    # pure shear tau: sqrt(3) tau
    assert von_mises(np.array([[0.0, 0.2], [0.2, 0.0]]), 0.0) == pytest.approx(np.sqrt(3) * 0.2)


def test_plasticity_absent_when_off():
    c = validate({"name": "t", "bodies": [{"name": "b", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0], "size": [3, 2]}}}],
                  "time": {"steps": 1}}, "test")
    src = build_scene(c).stack.source()
    assert "yield_stress" not in src and "pl_vm" not in src
    src_on = build_scene(_case()).stack.source()
    assert "yield_stress" in src_on


def test_plasticity_bodies_validated():
    from sphbench.catalogue import SpecError

    with pytest.raises(SpecError, match="physics.plasticity.bodies"):
        _case(bodies=["nope"])
