"""The total Lagrangian form (physics/total_lagrangian.py) on a few particles."""
import numpy as np
import pytest

from sphbench.catalogue import validate
from sphbench.integrate import Simulation
from tests.helpers import block_case

pytestmark = pytest.mark.usefixtures("one_thread")

A = np.array([[1.01, 0.004], [-0.003, 0.995]])  # x = A X
W = np.array([[0.002, -0.001], [0.003, 0.0005]])  # v = W X


def _affine(case, A, W):
    """The scene of case moved to x = A X with v = W X, after one pass 1."""
    sim = Simulation(case)
    sim.rebuild()
    st, sc = sim.state, sim.scene
    st.x[:] = sc.x @ A.T
    st.v[:] = sc.x @ W.T
    extra = [st.extra[a] for a in sc.stack.arrays]
    sim.mod.pass1(st.x, st.v, sc.m, st.rho, *sim.nlist, sim.pw, sc.h, sc.wfac, sim.prm, st.L, st.drho, st.xs, *extra)
    return sim


def _moved(physics=None):
    return _affine(block_case(8, 8, physics={"formulation": "total", **(physics or {})}), A, W)


def test_deformation_gradient_and_velocity_gradient_exact_for_an_affine_motion():
    """F = Fr B is A at every particle, surface and corners included, and
    L = dF F^-1 = W A^-1; the density rate is -rho tr L."""
    sim = _moved()
    st = sim.state
    F = np.einsum("nab,nbc->nac", st.extra["Ftl"], st.extra["Btl"])
    np.testing.assert_allclose(F, np.broadcast_to(A, F.shape), atol=1e-12)
    L = W @ np.linalg.inv(A)
    np.testing.assert_allclose(st.L, np.broadcast_to(L, st.L.shape), atol=1e-12)
    np.testing.assert_allclose(st.drho, -st.rho * np.trace(L), atol=1e-12)


def test_pair_tensor_is_the_first_piola_kirchhoff_stress_on_the_reference_gradient():
    """After the update, sr2 = P B / rho0^2 with P = J sigma F^-T (J = det F)."""
    sim = _moved()
    st, sc = sim.state, sim.scene
    st.S[:, 0, 0], st.S[:, 0, 1], st.S[:, 1, 0], st.S[:, 1, 1] = 0.01, 0.002, 0.002, -0.004
    zero = np.zeros_like(st.L)
    extra = [st.extra[a] for a in sc.stack.arrays]
    sim.mod.update(0.0, sim.prm, zero, np.zeros(sc.n), st.rho, sc.rho0, st.S, sc.K, sc.G, st.P, st.sig, st.sr2,
                   st.x, st.v, sc.m, sc.cs, sim.Q, *extra)
    sig = st.S[0, :2, :2]  # rho = rho0: no pressure
    P = np.linalg.det(A) * sig @ np.linalg.inv(A).T
    want = np.einsum("ab,nbc->nac", P, st.extra["Btl"]) / sc.rho0[:, None, None] ** 2
    np.testing.assert_allclose(st.sr2, want, rtol=1e-12, atol=1e-18)


def test_lists_are_kept_and_momentum_is_conserved():
    """A spinning, shearing disc: the reference list is never rebuilt and the linear
    momentum stays at its initial value to round-off (viscosity on)."""
    d = {
        "name": "tl_disc", "spacing": 1.0,
        "bodies": [{"name": "a", "geometry": {"shape": {"kind": "disc", "centre": [0, 0], "radius": 5}},
                    "velocity": [0.01, -0.02]}],
        "physics": {"formulation": "total", "viscosity": {"alpha": 1.0, "beta": 1.0}},
        "time": {"steps": 200}, "output": {"frames": 2},
    }
    case = validate(d, "test")
    sim = Simulation(case)
    sim.rebuild()
    rng = np.random.default_rng(2)
    sim.state.v += 0.003 * rng.normal(size=sim.state.v.shape)
    p0 = (sim.scene.m[:, None] * sim.state.v).sum(0)
    r = sim.run(None)
    assert r.status == "complete" and r.rebuilds == 1
    ds = r.dataset
    p = np.stack([ds.momentum_x.values, ds.momentum_y.values], 1)
    assert np.abs(p - p0).max() < 1e-14
    assert ds.kinetic_energy.values[-1] < ds.kinetic_energy.values[0]  # the viscosity did work


@pytest.mark.parametrize("physics,field", [
    ({"artificial_stress": {"n": 4}}, "physics.artificial_stress"),
    ({"gradient_correction": True}, "physics.gradient_correction"),
])
def test_spec_rejects_terms_the_total_form_does_not_use(physics, field):
    with pytest.raises(Exception, match=field.replace(".", r"\.")):
        block_case(4, 4, physics={"formulation": "total", **physics})


def test_deformation_gradient_exact_in_3d():
    A3 = np.array([[1.01, 0.004, -0.002], [-0.003, 0.995, 0.001], [0.002, 0.0, 1.003]])
    W3 = np.array([[0.002, -0.001, 0.0], [0.003, 0.0005, -0.001], [0.0, 0.001, -0.002]])
    case = validate({
        "name": "block3", "dimension": 3, "spacing": 1.0,
        "bodies": [{"name": "b", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0, 0], "size": [5, 5, 5]}}}],
        "physics": {"formulation": "total"}, "time": {"steps": 1}, "output": {"frames": 1},
    }, "test")
    st = _affine(case, A3, W3).state
    F = np.einsum("nab,nbc->nac", st.extra["Ftl"], st.extra["Btl"])
    np.testing.assert_allclose(F, np.broadcast_to(A3, F.shape), atol=1e-12)
    np.testing.assert_allclose(st.L, np.broadcast_to(W3 @ np.linalg.inv(A3), st.L.shape), atol=1e-12)


def test_bodies_apart_at_the_start_are_warned_about(capsys):
    d = {
        "name": "two", "spacing": 1.0,
        "bodies": [{"name": "a", "geometry": {"shape": {"kind": "disc", "centre": [0, 0], "radius": 3}}},
                   {"name": "b", "geometry": {"shape": {"kind": "disc", "centre": [20, 0], "radius": 3}}}],
        "physics": {"formulation": "total"}, "time": {"steps": 1}, "output": {"frames": 1},
    }
    Simulation(validate(d, "test")).rebuild()
    assert "'a' and 'b' are apart at t = 0" in capsys.readouterr().err


def test_viscosity_acts_in_the_current_configuration_of_a_spinning_disc():
    """A disc spinning at omega 0.01 with Monaghan viscosity: the pair pressure enters
    through G = F^-T B / J, so energy stays put (applied along the reference gradient
    as it stands, the disc blew up at step 631, within half a turn)."""
    d = {
        "name": "tl_spin", "spacing": 1.0,
        "bodies": [{"name": "a", "geometry": {"shape": {"kind": "disc", "centre": [0, 0], "radius": 10}}, "spin": 0.01}],
        "physics": {"formulation": "total", "viscosity": {"alpha": 1.0, "beta": 1.0}},
        "time": {"steps": 1000}, "output": {"frames": 2},
    }
    r = Simulation(validate(d, "test")).run(None)
    E = r.dataset.kinetic_energy.values + r.dataset.strain_energy.values
    assert r.status == "complete" and abs(E[-1] / E[0] - 1) < 0.05


def test_bodies_in_contact_meet_through_the_contact_term():
    """Total form with penalty contact: the contact lists follow the motion (rebuilt on
    the skin), so a disc thrown at another one pushes it; the kernel list of t = 0 has
    no pair between them (contact bodies are not kernel-bonded), so no warning either."""
    d = {
        "name": "tl_contact", "spacing": 1.0,
        "bodies": [{"name": "a", "geometry": {"shape": {"kind": "disc", "centre": [0, 0], "radius": 4}}, "velocity": [0.05, 0]},
                   {"name": "b", "geometry": {"shape": {"kind": "disc", "centre": [10, 0], "radius": 4}}}],
        "interactions": [{"bodies": ["a", "b"], "mode": "contact"}],
        "physics": {"formulation": "total", "viscosity": {"alpha": 1.0}},
        "time": {"t_end": 120.0}, "output": {"frames": 4},
    }
    r = Simulation(validate(d, "test")).run(None)
    ds = r.dataset
    b = ds.body.values == 1
    vb = ds.velocity.values[-1][b, 0].mean()
    assert r.status == "complete" and vb > 0.02  # b was pushed along
    xa = ds.position.values[-1][~b, 0].max()
    xb = ds.position.values[-1][b, 0].min()
    assert xb - xa > 0.5  # and a did not pass into it


def test_hourglass_control_pulls_a_displaced_particle_back():
    """One particle moved off an unstressed block: F (fitted to its neighbours) barely
    sees it, so the stress does little; the hourglass pair force points back to where
    it came from, and the forces sum to zero."""
    sim = Simulation(block_case(8, 8, physics={"formulation": "total", "viscosity": False,
                                               "hourglass": {"alpha": 10.0}}))
    sim.rebuild()
    st, sc = sim.state, sim.scene
    k = 27
    shift = np.array([0.1, 0.05])
    st.x[k] += shift
    sim.advance(1, np.inf, np.zeros((1, len(sim.diag_cols))))
    a = st.acc[k]
    assert a @ shift < -0.9 * np.linalg.norm(a) * np.linalg.norm(shift)  # back along the shift
    np.testing.assert_allclose((sc.m[:, None] * st.acc).sum(0), 0.0, atol=1e-15)


def test_hourglass_control_needs_the_total_form():
    with pytest.raises(Exception, match=r"physics\.hourglass"):
        block_case(4, 4, physics={"hourglass": {"alpha": 5.0}})
