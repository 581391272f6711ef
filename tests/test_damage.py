"""Damage on tension only: linear softening and Grady-Kipp in the generated step."""
import math

import numpy as np
import pytest

from sphbench.catalogue import validate
from sphbench.integrate import Simulation
from sphbench.physics.damage import linear_softening, seed_flaws
from sphbench.scene import build_scene

K0, KC = 0.001, 0.01


def _case(damage, size=(3, 2)):
    return validate({"name": "t", "bodies": [{"name": "b", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0], "size": list(size)}}}],
                     "physics": {"damage": damage}, "time": {"steps": 1}}, "test")


def _lin():
    return Simulation(_case({"kind": "linear_softening", "kappa0": K0, "kappa_c": KC}))


def _set_strain(sim, eps, dt=0.1):
    """Put every particle in the plane-strain state of the 2x2 strain ``eps``
    (S from Hooke, P through the density) and run the per-particle update with
    L = 0, so S and P stay as set and only the damage acts."""
    sc, st = sim.scene, sim.state
    G, K = sc.G[0], sc.K[0]
    e = np.zeros((3, 3))
    e[:2, :2] = eps
    tr = np.trace(e)
    st.S[:] = 2 * G * (e - tr / 3 * np.eye(3))
    st.rho[:] = sc.rho0 * (1.0 - tr)  # P = K (rho / rho0 - 1) = -K tr(eps)
    st.L[:] = 0.0
    st.drho[:] = 0.0
    extra = [st.extra[a] for a in sc.stack.arrays]
    sim.mod.update(dt, sim.prm, st.L, st.drho, st.rho, sc.rho0, st.S, sc.K, sc.G, st.P, st.sig, st.sr2, st.x, st.v, sc.m, sc.cs, sim.Q, *extra)
    undamaged = st.S[0, :2, :2] - st.P[0] * np.eye(2)
    return st.sig[0].copy(), undamaged


def test_law_three_branches_by_hand():
    assert linear_softening(0.0005, K0, KC) == 0.0
    # kappa = 0.004: D = 0.01 (0.003) / (0.004 * 0.009) = 5/6
    assert linear_softening(0.004, K0, KC) == pytest.approx(5.0 / 6.0)
    assert linear_softening(0.01, K0, KC) == 1.0
    assert linear_softening(0.02, K0, KC) == 1.0
    # stress E kappa (1 - D) falls linearly from E kappa0 to 0 at kappa_c
    k = np.linspace(K0, KC, 7)
    np.testing.assert_allclose(k * (1 - linear_softening(k, K0, KC)), K0 * (KC - k) / (KC - K0), atol=1e-15)


@pytest.mark.parametrize("e,expected", [(0.0005, 0.0), (0.004, 5.0 / 6.0), (0.02, 1.0)])
def test_generated_linear_softening_branches(e, expected):
    sim = _lin()
    sig, und = _set_strain(sim, np.diag([e, 0.0]))
    assert sim.state.extra["kappa"][0] == pytest.approx(e, rel=1e-9)
    assert sim.state.extra["damage"][0] == pytest.approx(expected, rel=1e-9, abs=1e-15)
    # uniaxial strain: both in-plane principal stresses tensile, both scaled
    assert und[0, 0] > 0 and und[1, 1] > 0
    np.testing.assert_allclose(sig, und * (1 - expected), rtol=1e-9, atol=1e-15)


def test_tension_only_weakening():
    """Pure shear: principal stresses +-2 G g. Only the tensile one is weakened."""
    sim = _lin()
    g = 0.004
    sig, und = _set_strain(sim, np.array([[0.0, g], [g, 0.0]]))
    D = sim.state.extra["damage"][0]
    assert D == pytest.approx(5.0 / 6.0, rel=1e-9)
    ev, vec = np.linalg.eigh(und)
    assert ev[0] < 0 < ev[1]
    ev_d = np.where(ev > 0, ev * (1 - D), ev)
    np.testing.assert_allclose(sig, vec @ np.diag(ev_d) @ vec.T, atol=1e-12)
    ev_sig = np.linalg.eigvalsh(sig)
    assert ev_sig[0] == pytest.approx(ev[0], rel=1e-9)  # compression carried in full
    # pure compression: damaged particles carry it untouched
    sig_c, und_c = _set_strain(sim, np.diag([-0.003, -0.003]))
    assert sim.state.extra["damage"][0] == pytest.approx(5.0 / 6.0)  # history kept
    np.testing.assert_allclose(sig_c, und_c, rtol=1e-12)


def test_damage_never_decreases():
    sim = _lin()
    seq = [0.002, 0.006, 0.003, 0.0, 0.005, 0.012, 0.001]
    Ds = []
    for e in seq:
        _set_strain(sim, np.diag([e, 0.0]))
        Ds.append(sim.state.extra["damage"][0])
    assert all(b >= a for a, b in zip(Ds, Ds[1:]))
    assert Ds[-1] == 1.0 and min(Ds) >= 0.0
    assert sim.state.extra["kappa"][0] == pytest.approx(0.012, rel=1e-9)


def test_flaw_thresholds_reproducible():
    a, na = seed_flaws(500, 500.0, 1.4e19, 8.5, math.log(500), seed=3)
    b, nb = seed_flaws(500, 500.0, 1.4e19, 8.5, math.log(500), seed=3)
    c, nc = seed_flaws(500, 500.0, 1.4e19, 8.5, math.log(500), seed=4)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(na, nb)
    assert not np.array_equal(a[:, 0], c[:, 0])
    assert na.min() >= 1 and na.sum() >= round(math.log(500) * 500)
    # thresholds are the Weibull sequence eps_j = (j / (k V))^(1/m), j = 1..N, each used once
    flat = np.sort(a[np.isfinite(a)])
    j = np.arange(1, na.sum() + 1)
    np.testing.assert_allclose(flat, (j / (1.4e19 * 500.0)) ** (1 / 8.5), rtol=1e-12)
    # sorted per particle
    assert np.all(np.diff(np.where(np.isfinite(a), a, 1e9), axis=1) >= 0)


def test_grady_kipp_growth_capped_by_active_flaws():
    dm = {"kind": "grady_kipp", "m": 8.5, "k": 1.4e19, "seed": 1}
    sim = Simulation(_case(dm, size=(6, 6)))
    st, sc = sim.state, sim.scene
    fe, fn = st.extra["flaw_eps"], st.extra["flaw_n"]
    # a strain between the first and second threshold of particle 0
    i = int(np.argmax(fn))
    assert fn[i] >= 2
    e = 0.5 * (fe[i, 0] + fe[i, 1])
    rate = st.extra["gk_rate"][i]
    assert rate == pytest.approx(0.4 * sc.cs[i] / sc.h)
    dt = 0.1
    _set_strain(sim, np.diag([e, 0.0]), dt)
    D = st.extra["damage"]
    assert D[i] == pytest.approx(min(dt * rate, (1 / fn[i]) ** (1 / 3)) ** 3, rel=1e-9)
    for _ in range(200):
        _set_strain(sim, np.diag([e, 0.0]), dt)
    assert D[i] == pytest.approx(1.0 / fn[i], rel=1e-9)  # capped at n_act / n_tot
    # no active flaw: no damage, whatever the time
    weak = fe[:, 0] > e
    assert np.all(D[weak] == 0.0)


def test_damage_absent_when_off_and_frames_store_it():
    c = validate({"name": "t", "bodies": [{"name": "b", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0], "size": [3, 2]}}}],
                  "time": {"steps": 1}}, "test")
    assert "damage" not in build_scene(c).stack.source()
    sim = _lin()
    res = sim.run(None)
    assert "damage" in res.dataset and res.dataset["damage"].dims == ("time", "particle")
    assert "kappa" in res.dataset


def _limited(max_rate, **kw):
    dm = {"kind": "linear_softening", "kappa0": K0, "kappa_c": KC, "max_rate": max_rate}
    return Simulation(_case(dm, **kw))


def test_rate_limit_linear_softening_by_hand():
    """max_rate 0.1, dt 0.1: D rises by 0.01 a step towards the law at the present
    strain and stops rising when the strain falls; never decreases."""
    sim = _limited(0.1)
    D = sim.state.extra["damage"]
    for n in range(1, 4):
        sig, und = _set_strain(sim, np.diag([0.004, 0.0]), dt=0.1)
        assert D[0] == pytest.approx(0.01 * n, rel=1e-9)
    np.testing.assert_allclose(sig, und * (1 - 0.03), rtol=1e-9)
    # strain below kappa0: the law gives 0, D keeps 0.03 (kappa keeps the history)
    _set_strain(sim, np.diag([0.0005, 0.0]), dt=0.1)
    assert D[0] == pytest.approx(0.03, rel=1e-9)
    assert sim.state.extra["kappa"][0] == pytest.approx(0.004, rel=1e-9)
    # a one-step spike to 2 kappa_c adds 0.01, where the law alone gives full damage
    _set_strain(sim, np.diag([0.02, 0.0]), dt=0.1)
    assert D[0] == pytest.approx(0.04, rel=1e-9)
    # held long enough, D reaches the law's value at that strain and stays there
    for _ in range(120):
        _set_strain(sim, np.diag([0.004, 0.0]), dt=0.1)
    assert D[0] == pytest.approx(5.0 / 6.0, rel=1e-9)
    # a large limit is the unlimited law
    fast = _limited(1e9)
    _set_strain(fast, np.diag([0.004, 0.0]), dt=0.1)
    assert fast.state.extra["damage"][0] == pytest.approx(5.0 / 6.0, rel=1e-9)


def test_rate_limit_grady_kipp_by_hand():
    dm = {"kind": "grady_kipp", "m": 8.5, "k": 1.4e19, "seed": 1, "max_rate": 0.002}
    sim = Simulation(_case(dm, size=(6, 6)))
    st = sim.state
    fe, fn = st.extra["flaw_eps"], st.extra["flaw_n"]
    i = int(np.argmax(fn))
    e = 0.5 * (fe[i, 0] + fe[i, 1])
    rate = st.extra["gk_rate"][i]
    dt = 0.1
    # first step: the crack growth's (dt c_g / R_s)^3 = (0.1 * 0.4 * 1.16 / 1.5)^3 = 2.9e-5,
    # below the limit's dt * max_rate = 2e-4
    _set_strain(sim, np.diag([e, 0.0]), dt)
    assert st.extra["damage"][i] == pytest.approx((dt * rate) ** 3, rel=1e-9)
    assert (dt * rate) ** 3 < dt * 0.002
    for _ in range(30):
        before = st.extra["damage"][i]
        _set_strain(sim, np.diag([e, 0.0]), dt)
        assert st.extra["damage"][i] - before <= dt * 0.002 * (1 + 1e-12)
    # after 31 steps the growth alone gives min((31 dt c_g / R_s)^3, 1 / n_tot) = min(0.88,
    # 1 / n_tot); the limit holds D to 2e-4 a step once the cube's steps exceed it
    assert min((31 * dt * rate) ** 3, 1.0 / fn[i]) > 0.1
    assert 0.0 < st.extra["damage"][i] <= 31 * dt * 0.002 * (1 + 1e-12)


def test_damage_keeps_the_momentum_correction():
    """With gradient_correction = "momentum" the pass-2 stress is (sigma / rho^2) B;
    a damaged particle's softened stress carries B too."""
    dm = {"kind": "linear_softening", "kappa0": K0, "kappa_c": KC}
    c = validate({"name": "t", "bodies": [{"name": "b", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0], "size": [3, 2]}}}],
                  "physics": {"damage": dm, "gradient_correction": "momentum"}, "time": {"steps": 1}}, "test")
    sim = Simulation(c)
    B = np.array([[1.2, 0.1], [-0.05, 0.9]])
    sim.state.extra["Bc"][:] = B
    rho = 1.0 - 0.004  # _set_strain: rho = rho0 (1 - tr eps), rho0 = 1
    for e, D in ((0.0005, 0.0), (0.004, 5.0 / 6.0)):
        sig, und = _set_strain(sim, np.diag([e, 0.0]))
        assert sim.state.extra["damage"][0] == pytest.approx(D, rel=1e-9, abs=1e-15)
        np.testing.assert_allclose(sig, und * (1 - D), rtol=1e-9, atol=1e-15)
        rho = sim.state.rho[0]
        np.testing.assert_allclose(sim.state.sr2[0], sig @ B / rho**2, rtol=1e-12, atol=1e-18)
    # by hand at D = 5/6: sigma_xx = (K + 4G/3) eps / 6 with eps_xx = 0.004, B_00 = 1.2
    G, K = sim.scene.G[0], sim.scene.K[0]
    sxx = (K + 4 * G / 3) * 0.004 / 6
    assert sim.state.sr2[0][0, 0] == pytest.approx((sxx * 1.2 + sig[0, 1] * -0.05) / rho**2, rel=1e-9)


@pytest.mark.parametrize("kind", ["linear_softening", "grady_kipp"])
def test_max_rate_validated(kind):
    from sphbench.catalogue import SpecError

    dm = {"kind": kind, "max_rate": -0.01}
    dm.update({"kappa0": K0, "kappa_c": KC} if kind == "linear_softening" else {"m": 8.5, "k": 1.4e19})
    with pytest.raises(SpecError, match=r"^test: physics\.damage\.max_rate: Input should be greater than 0$"):
        _case(dm)


@pytest.mark.parametrize("corrected", [False, True])
def test_damage_3d_softened_stress_and_pass2_stress(corrected):
    """3D: uniaxial strain 0.004 gives D = 5/6; every tensile principal stress is scaled
    by 1 - D and sr2 is sigma / rho^2 (times B with the momentum-form correction)."""
    physics = {"damage": {"kind": "linear_softening", "kappa0": K0, "kappa_c": KC}}
    if corrected:
        physics["gradient_correction"] = "momentum"
    c = validate({"name": "t", "dimension": 3,
                  "bodies": [{"name": "b", "geometry": {"shape": {"kind": "box", "origin": [0, 0, 0], "size": [2, 2, 2]}}}],
                  "physics": physics, "time": {"steps": 1}}, "test")
    sim = Simulation(c)
    sc, st = sim.scene, sim.state
    B = np.array([[1.1, 0.05, 0.0], [0.0, 0.95, -0.02], [0.03, 0.0, 1.0]])
    if corrected:
        st.extra["Bc"][:] = B
    e = np.diag([0.004, 0.0, 0.0])
    G = sc.G[0]
    st.S[:] = 2 * G * (e - np.trace(e) / 3 * np.eye(3))
    st.rho[:] = sc.rho0 * (1.0 - np.trace(e))
    st.L[:] = 0.0
    st.drho[:] = 0.0
    extra = [st.extra[a] for a in sc.stack.arrays]
    sim.mod.update(0.1, sim.prm, st.L, st.drho, st.rho, sc.rho0, st.S, sc.K, sc.G, st.P, st.sig, st.sr2, st.x, st.v, sc.m,
                   sc.cs, sim.Q, *extra)
    D = st.extra["damage"][0]
    assert D == pytest.approx(5.0 / 6.0, rel=1e-9)
    und = st.S[0] - st.P[0] * np.eye(3)
    assert np.all(np.diag(und) > 0)  # all three principal stresses tensile
    np.testing.assert_allclose(st.sig[0], und * (1 - D), rtol=1e-9, atol=1e-15)
    want = st.sig[0] @ (B if corrected else np.eye(3)) / st.rho[0] ** 2
    np.testing.assert_allclose(st.sr2[0], want, rtol=1e-9, atol=1e-15)
