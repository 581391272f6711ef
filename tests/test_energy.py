"""Energy of undriven elastic bodies: the artificial stress's pair factor on a few particles
by hand, a free ball that must not gain energy, the viscosity's Balsara switch, and the
oscillating plate's energy over several periods (docs/PHYSICS.md 2.4, 2.6; docs/BENDING.md)."""
import math

import numpy as np
import pytest

from sphbench.catalogue import load_all
from sphbench.integrate import Simulation
from sphbench.stability import _derived, _light_ball
from sphbench.sweep import _nest

from helpers import block_case

H = 1.5  # h / dx of block_case
C2 = 10.0 / (7.0 * math.pi * H * H)  # 2D cubic spline factor


def _f(q):
    """The cubic spline's shape function (docs/PHYSICS.md 1)."""
    return 1 - 1.5 * q * q + 0.75 * q ** 3 if q < 1 else 0.25 * (2 - q) ** 3


def _df(q):
    return -3 * q + 2.25 * q * q if q < 1 else -0.75 * (2 - q) ** 2


def _accelerations(case, s_xx, shift=0.0):
    """One evaluation of pass 1, the stress update (dt 0) and pass 2 for particles at rest
    with a uniform stress sigma_xx = s_xx; particle 1 first moved by ``shift`` along x."""
    sim = Simulation(case)
    st, sc = sim.state, sim.scene
    st.S[:, 0, 0] = s_xx
    st.x[1, 0] += shift
    sim.rebuild()
    args = sim.arguments(1, 1.0, np.zeros((1, 16)), dt=0.0)
    for fname in ("pass1", "update", "pass2"):
        getattr(sim.mod, fname)(*sc.stack.call_args(fname, {k: args[k] for k in _names(fname)}, st.extra))
    return st.acc.copy(), st.x.copy()


def _names(fname):
    from sphbench.stack import GENERATED_ARGS

    return GENERATED_ARGS[fname]


@pytest.mark.parametrize("pairs", ["all", "relative", "closer"])
def test_artificial_stress_pair_force_by_hand(pairs):
    """Two particles 1 apart (h 1.5, m 1, rho 1) under a uniform tension sigma_xx = s,
    R_xx = -0.3 s on both. The term's acceleration of particle 0 along x is
    m phi(r) (R_0 + R_1) dW/dr (x_0 - x_1) / r = 0.6 s (C / h) phi(r) f'(r / h), f' the
    shape function's derivative (f'(2/3) = -1), with phi = f^n = (W(r) / W(dx))^6 for
    pairs = "all", phi = f^n - f0^n (f0 of the initial distance 1) for "relative" and
    phi = max(f^n - 1, 0) for "closer". At r = 1 "all" gives -0.6 s C / h and the other
    two exactly 0; at r = 0.8 (particle 1 moved by -0.2) f > 1 and all three repel, the
    other two by f^6 - 1."""
    s = 1e-3
    phys = {"viscosity": False, "artificial_stress": {"n": 6, "eps": 0.3, "pairs": pairs}}
    off = {"viscosity": False}
    for shift in (0.0, -0.2):
        a_on, x = _accelerations(block_case(2, 1, physics=phys), s, shift)
        a_off, _ = _accelerations(block_case(2, 1, physics=off), s, shift)
        r = x[1, 0] - x[0, 0]
        q, q0 = r / H, 1.0 / H
        fn = (_f(q) / _f(q0)) ** 6 - (0.0 if pairs == "all" else 1.0)
        want = fn * 2 * (-0.3 * s) * (C2 / H) * _df(q) * (-r) / r
        got = a_on[0, 0] - a_off[0, 0]
        assert abs(got - want) <= 1e-12 * abs(s), (shift, got, want)
        np.testing.assert_allclose(a_on[:, 1], 0.0, atol=1e-18)
        if pairs != "all" and shift == 0.0:
            assert got == 0.0  # at the initial distance the term is exactly absent
        if shift:
            assert got < 0  # closer than the spacing: repulsion of the pair
    assert abs(want) > 1e-5 * s  # the hand value is not vacuous


@pytest.mark.slow
def test_free_ball_with_artificial_stress_keeps_its_energy():
    """The stability suite's light ball (A.3's ball B, density 0.1, turning at 1e-4,
    corrected gradient, viscosity 1): its stress is a centrifugal tension of ~1e-7.
    With the Gray et al. pair factor f^n on every pair the artificial stress answers any
    tension with a force through f^n-weighted pairs that the stress's own kernel sum
    does not read back, so modes that the SPH gradient barely sees grow from round-off:
    E / E0 above 2 by t = 3200. With pairs = "relative" (f^n - f0^n) it stays put."""
    base = _light_ball(True)
    out = {}
    for pairs in ("all", "relative"):
        c = _derived(base, "energy_" + pairs, {"time": {"t_end": 3200.0}, "output": {"frames": 8},
                                                "physics": {"artificial_stress": {"n": 6, "eps": 0.3, "pairs": pairs}}})
        ds = Simulation(c).run(None).dataset
        E = ds.kinetic_energy.values + ds.strain_energy.values
        out[pairs] = E.max() / E[0]
    assert out["all"] > 2.0  # the defect is there ...
    assert out["relative"] < 1.001  # ... and gone


@pytest.mark.parametrize("grad, want", [
    # v = (a x, b x): div v = a, |curl v| = |b|; B = |a| / (|a| + |b| + 1e-4 c / h)
    ((1e-3, 0.0), None), ((1e-3, 3e-3), None),
    # a rigid rotation v = w (-y, x): div 0, B = 0
    ((0.0, 2e-3), 0.0)])
def test_balsara_factor_by_hand(grad, want):
    """The switch's factor on the interior particles of a block moving with a linear
    velocity field (corrected gradient: L exact), from one evaluation of pass 1 and the
    update (dt 0)."""
    a, b = grad
    case = block_case(6, 6, physics={"viscosity": {"alpha": 1.0, "switch": "balsara"}, "gradient_correction": True})
    sim = Simulation(case)
    st, sc = sim.state, sim.scene
    x, y = st.x[:, 0] - st.x[:, 0].mean(), st.x[:, 1] - st.x[:, 1].mean()
    st.v[:, 0] = a * x
    st.v[:, 1] = b * x
    if want == 0.0:  # rotation: v = w (-y, x)
        st.v[:, 0], st.v[:, 1] = -b * y, b * x
    sim.rebuild()
    args = sim.arguments(1, 1.0, np.zeros((1, 16)), dt=0.0)
    for fname in ("pass1", "update"):
        getattr(sim.mod, fname)(*sc.stack.call_args(fname, {k: args[k] for k in _names(fname)}, st.extra))
    bal = st.extra["bal"]
    inner = (np.abs(x) < 1.0) & (np.abs(y) < 1.0)
    floor = 1e-4 * sc.cs[0] / sc.h
    if want is None:
        want = abs(a) / (abs(a) + abs(b) + floor)
    np.testing.assert_allclose(bal[inner], want, rtol=1e-9, atol=1e-12)
    assert inner.sum() == 4


def test_balsara_scales_the_pair_viscosity():
    """Two approaching particles: with the switch the viscous acceleration is the one
    without it times the pair mean of the factors B the update computed."""
    acc, bal = {}, None
    for key, visc in (("on", {"alpha": 1.0, "switch": "balsara"}), ("off", {"alpha": 1.0}), ("none", False)):
        sim = Simulation(block_case(2, 1, physics={"viscosity": visc}))
        st, sc = sim.state, sim.scene
        st.v[0, 0], st.v[1, 0] = 1e-3, -1e-3
        sim.rebuild()
        args = sim.arguments(1, 1.0, np.zeros((1, 16)), dt=0.0)
        for fname in ("pass1", "update", "pass2"):
            getattr(sim.mod, fname)(*sc.stack.call_args(fname, {k: args[k] for k in _names(fname)}, st.extra))
        acc[key] = st.acc[0, 0]
        if key == "on":
            bal = st.extra["bal"].copy()
    visc = acc["off"] - acc["none"]
    assert visc < 0  # the viscosity brakes the approach
    assert 0.5 < bal.mean() < 1.0  # a compression keeps most of it
    assert abs((acc["on"] - acc["none"]) - bal.mean() * visc) < 1e-12 * abs(visc)


@pytest.mark.slow
def test_undriven_plate_keeps_its_energy_with_the_catalogue_terms():
    """The oscillating plate as the catalogue has it (total form, quadratic fit, viscosity
    alpha 1 with the Balsara switch) at 4 particles through the thickness, 3 periods:
    E / E0 stays within [0.975, 1.002]. Measured: 0.983 .. 1.0005, -1.1% at the end; without
    the switch 0.963 .. 1.0001, -3.2% (outside the band). The band's width is that of the energy reading itself: the diagnostics
    sum the strain energy of the stress, not the residual energy of the quadratic form's
    hourglass control, so E / E0 swings by about 1.6% within a period at 4 across
    (docs/BENDING.md, Energy)."""
    case = load_all("oscillating_plate", None, _nest({"spacing": 0.25, "time.t_end": 3 * 568.03,
                                                      "output.frames": 12}))[0]
    assert case.physics.viscosity.switch == "balsara" and case.physics.viscosity.alpha == 1.0
    ds = Simulation(case).run(None).dataset
    E = ds.kinetic_energy.values + ds.strain_energy.values
    assert 0.975 < E.min() / E[0] and E.max() / E[0] < 1.002
