"""Core SPH terms on small particle sets against values worked out by hand."""
import numba
import numpy as np
import pytest

from sphbench.integrate import Simulation
from sphbench.catalogue import validate
from tests.helpers import block_case

A = np.array([[0.01, 0.003], [-0.002, 0.005]])  # dv^a/dx^b of the linear field

# lattice sum of (x_b - x_a) (x) grad_a W over a square lattice, cubic spline, h = 1.5 dx:
# 1.006725 I (worked out by summing the 24 neighbours within 3 dx; see test_lattice_sum)
LATTICE_SUM = 1.006725


def _pass1(case):
    sim = Simulation(case)
    sim.rebuild()
    st, sc = sim.state, sim.scene
    st.v[:] = sc.x @ A.T
    extra = [st.extra[a] for a in sc.stack.arrays]
    sim.mod.pass1(st.x, st.v, sc.m, st.rho, *sim.nlist, sim.pw, sc.h, sc.wfac, sim.prm, st.L, st.drho, st.xs, *extra)
    interior = np.all((sc.x > 3) & (sc.x < 9), axis=1)
    return sim, interior


def _lattice_sum():
    from sphbench import kernels as k

    g = np.arange(-3, 4.0)
    p = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    p = p[(p**2).sum(1) > 0]
    r = np.linalg.norm(p, axis=1)
    grad = np.array([k.dwdr("cubic_spline", rr, 1.5, 2) for rr in r])[:, None] * (-p) / r[:, None]
    return np.einsum("ka,kb->ab", p, grad)


def test_lattice_sum():
    np.testing.assert_allclose(_lattice_sum(), LATTICE_SUM * np.eye(2), atol=1e-6)


def test_velocity_gradient_and_continuity_linear_field():
    sim, inner = _pass1(block_case(12, 12))
    L = sim.state.L[inner]
    M = _lattice_sum()[0, 0]
    np.testing.assert_allclose(L, np.broadcast_to(M * A, L.shape), rtol=0, atol=1e-13)
    # continuity: d rho / dt = sum m_b (v_a - v_b).grad W = -rho tr(L) in the interior
    np.testing.assert_allclose(sim.state.drho[inner], -M * np.trace(A), atol=1e-13)


def test_gradient_correction_exact_everywhere():
    sim, _ = _pass1(block_case(12, 12, physics={"gradient_correction": True}))
    np.testing.assert_allclose(sim.state.L, np.broadcast_to(A, sim.state.L.shape), atol=1e-12)
    np.testing.assert_allclose(sim.state.drho, -np.trace(A), atol=1e-12)


def test_xsph_zero_for_uniform_velocity():
    case = block_case(8, 8, velocity=[0.1, -0.2], physics={"xsph": {"eps": 0.5}})
    sim = Simulation(case)
    sim.rebuild()
    st, sc = sim.state, sim.scene
    sim.mod.pass1(st.x, st.v, sc.m, st.rho, *sim.nlist, sim.pw, sc.h, sc.wfac, sim.prm, st.L, st.drho, st.xs)
    assert np.abs(st.xs).max() < 1e-15


def _collision(physics, threads=None, steps=60):
    if threads:
        numba.set_num_threads(threads)
    d = {
        "name": "two_blocks",
        "bodies": [
            {"name": "a", "geometry": {"shape": {"kind": "disc", "centre": [0, 0], "radius": 4}}, "velocity": [0.05, 0.01]},
            {"name": "b", "geometry": {"shape": {"kind": "disc", "centre": [9.2, 1.0], "radius": 4}}, "velocity": [-0.02, 0.0],
             "particle_mass": 0.5},
        ],
        "physics": physics,
        "time": {"steps": steps},
        "output": {"frames": 3},
    }
    try:
        return Simulation(validate(d, "test")).run()
    finally:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)


@pytest.mark.parametrize("correction", [False, "momentum"])
def test_linear_momentum_conserved_with_viscosity(correction):
    r = _collision({"viscosity": {"alpha": 1.0, "beta": 1.0}, "artificial_stress": {"n": 4},
                    "gradient_correction": correction})
    ds = r.dataset
    p = np.stack([ds.momentum_x.values, ds.momentum_y.values], 1)
    m, b = ds.mass.values, ds.body.values
    p0 = np.array([(m * ds.velocity.values[0, :, a]).sum() for a in range(2)])
    # the bodies did interact: body a slowed down
    va = (m[b == 0, None] * ds.velocity.values[-1][b == 0]).sum(0) / m[b == 0].sum()
    assert va[0] < 0.049
    drift = np.abs(p - p0).max() / np.linalg.norm(p0)
    assert drift < 1e-13


def test_same_arrays_on_one_and_two_threads():
    phys = {"viscosity": {"alpha": 1.0}, "xsph": {"eps": 0.5}, "artificial_stress": {"n": 6}}
    r1 = _collision(phys, threads=1, steps=40)
    r2 = _collision(phys, threads=2, steps=40)
    for var in ("position", "velocity", "stress", "density"):
        np.testing.assert_array_equal(r1.dataset[var].values, r2.dataset[var].values)


def test_artificial_stress_principal_frame():
    """A particle under uniaxial tension sigma_yy > 0 at 30 degrees: R = -eps sigma'/rho^2
    on the tensile principal direction only."""
    case = block_case(3, 3, physics={"artificial_stress": {"n": 6, "eps": 0.3, "pairs": "all"}})
    sim = Simulation(case)
    st, sc = sim.state, sim.scene
    th = np.radians(30)
    nvec = np.array([np.cos(th), np.sin(th)])
    s1 = 0.02  # tension along nvec, compression -0.01 across
    sig = s1 * np.outer(nvec, nvec) - 0.01 * np.outer([-nvec[1], nvec[0]], [-nvec[1], nvec[0]])
    # set the deviatoric part so that -p + S = sig in plane; p = 0 at rest density
    st.S[:, :2, :2] = sig
    zero = np.zeros_like(st.L)
    sim.mod.update(0.0, sim.prm, zero, np.zeros(sc.n), st.rho, sc.rho0, st.S, sc.K, sc.G, st.P, st.sig, st.sr2,
                   st.x, st.v, sc.m, sc.cs, sim.Q, st.extra["R"])
    expect = -0.3 * s1 * np.outer(nvec, nvec)  # rho = 1
    np.testing.assert_allclose(st.extra["R"][0], expect, atol=1e-15)


def test_jaumann_rotation_of_stress():
    """Rigid spin w: dS/dt = S W^T + W S; for S = diag(s, -s) and spin rate w (v = w(-y, x)),
    dS_xy/dt = S_xx W_yx + W_xy S_yy = s w + (-w)(-s) = 2 s w (hand-derived)."""
    case = block_case(3, 3)
    sim = Simulation(case)
    st, sc = sim.state, sim.scene
    s, w, dt = 0.01, 0.003, 0.5
    st.S[:, 0, 0], st.S[:, 1, 1] = s, -s
    L = np.zeros_like(st.L)
    L[:, 0, 1], L[:, 1, 0] = -w, w  # dvx/dy = -w, dvy/dx = w
    sim.mod.update(dt, sim.prm, L, np.zeros(sc.n), st.rho, sc.rho0, st.S, sc.K, sc.G, st.P, st.sig, st.sr2, st.x, st.v, sc.m, sc.cs, sim.Q)
    np.testing.assert_allclose(st.S[:, 0, 1], dt * 2 * s * w, rtol=1e-14)
    np.testing.assert_allclose(st.S[:, 0, 0], s, rtol=1e-14)


def test_hooke_plane_strain_increment():
    """A strain increment e_xx = e: sigma_xx = (lambda + 2 mu) e, sigma_yy = sigma_zz = lambda e."""
    case = block_case(3, 3)
    sim = Simulation(case)
    st, sc = sim.state, sim.scene
    e, dt = 1e-4, 1.0
    L = np.zeros_like(st.L)
    L[:, 0, 0] = e
    drho = -st.rho * e  # continuity for the same strain rate
    sim.mod.update(dt, sim.prm, L, drho, st.rho, sc.rho0, st.S, sc.K, sc.G, st.P, st.sig, st.sr2, st.x, st.v, sc.m, sc.cs, sim.Q)
    E, nu = 1.0, 0.3
    lam, mu = E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))
    assert st.sig[0, 0, 0] == pytest.approx((lam + 2 * mu) * e, rel=1e-12)
    assert st.sig[0, 1, 1] == pytest.approx(lam * e, rel=1e-12)
    assert st.S[0, 2, 2] - st.P[0] == pytest.approx(lam * e, rel=1e-12)


def test_three_dimensional_collision_conserves_momentum():
    """The same engine in 3D: a cube meets a ball (kernel interaction), full physics."""
    d = {"name": "cubes", "dimension": 3,
         "bodies": [{"name": "a", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0, 0], "size": [4, 4, 4]}},
                     "velocity": [0.05, 0.0, 0.01]},
                    {"name": "b", "geometry": {"shape": {"kind": "disc", "centre": [7.5, 2.0, 2.0], "radius": 2.5}}}],
         "physics": {"viscosity": {"alpha": 1.0}, "xsph": {"eps": 0.5}, "artificial_stress": {"n": 4},
                     "gradient_correction": "momentum"},
         "time": {"steps": 40}, "output": {"frames": 2}}
    r = Simulation(validate(d, "t")).run()
    ds = r.dataset
    assert r.status == "complete" and ds.stress.shape[2:] == (3, 3)
    p = np.stack([ds[f"momentum_{a}"].values for a in "xyz"], 1)
    p0 = (ds.mass.values[:, None] * ds.velocity.values[0]).sum(0)
    assert np.abs(p - p0).max() / np.linalg.norm(p0) < 1e-13
    # the ball was pushed: the bodies interacted
    b = ds.body.values == 1
    assert (ds.mass.values[b] * ds.velocity.values[-1][b, 0]).sum() > 0


def test_terms_keep_their_own_parameters():
    """XSPH and artificial stress both have an `eps`: each term must see its own
    (regression: XSPH once ran with artificial stress's 0.3)."""
    def xs_of(physics):
        sim = Simulation(block_case(8, 8, physics=physics))
        sim.rebuild()
        st, sc = sim.state, sim.scene
        st.v[:] = 0.01 * np.sin(sc.x[:, ::-1])  # a non-uniform field
        extra = [st.extra[a] for a in sc.stack.arrays]
        sim.mod.pass1(st.x, st.v, sc.m, st.rho, *sim.nlist, sim.pw, sc.h, sc.wfac, sim.prm, st.L, st.drho, st.xs, *extra)
        return st.xs.copy()

    alone = xs_of({"xsph": {"eps": 0.5}})
    both = xs_of({"xsph": {"eps": 0.5}, "artificial_stress": {"n": 6, "eps": 0.3}})
    assert np.abs(alone).max() > 0
    np.testing.assert_array_equal(both, alone)


def test_pass2_neighbour_reads_are_packed_into_one_row():
    """Every neighbour value pass 2 reads comes from Q[j]; the update writes those
    columns from the arrays themselves, so pass 2 sees the same numbers."""
    from sphbench.stack import _pack_neighbour_reads

    body = "t00 = sr2i00 + sr2[j, 0, 0]\nvr = (vi0 - v[j, 0]) * d0\nz = R[i, 0, 0] + R[j, 0, 0] + rho[j] + rho[j]"
    out, cols = _pack_neighbour_reads(body, ("sr2", "v", "rho", "R"))
    assert cols == ["sr2[j, 0, 0]", "v[j, 0]", "R[j, 0, 0]", "rho[j]"]
    assert "[j" not in out.replace("Q[j", "")
    assert "R[i, 0, 0] + Q[j, 2] + Q[j, 3] + Q[j, 3]" in out
    # in a real step: Q's columns hold the arrays' values after the update
    case = block_case(6, 6, physics={"viscosity": {"alpha": 1.0}, "artificial_stress": {"n": 4, "pairs": "all"}})
    sim = Simulation(case)
    sim.rebuild()
    sim.state.v[:] = np.random.default_rng(1).normal(size=sim.state.v.shape) * 1e-3
    sim.advance(2, np.inf, np.zeros((2, len(sim.diag_cols))))
    st, sc = sim.state, sim.scene
    arrays = {"x": st.x, "v": st.v, "m": sc.m, "rho": st.rho, "cs": sc.cs, "sr2": st.sr2, "R": st.extra["R"]}
    # x (2), sr2 (3), v (2), rho, R (3): m and cs are one value each here (Stack.uniform)
    assert sim.scene.stack.uniform == ("m", "cs")
    assert len(sim.scene.stack.packed) == 11
    for c, ref in enumerate(sim.scene.stack.packed):
        name, _, rest = ref.partition("[j")
        idx = tuple(int(t) for t in rest.strip("]").split(",")[1:] if t.strip())
        want = arrays[name][(slice(None),) + idx]
        if name in ("x", "v"):  # the update packs them before the step's drift
            continue
        np.testing.assert_array_equal(sim.Q[:, c], want)
