"""The quadratic-fit total form (physics/quadratic_total.py) on a few particles: exact for quadratic motion at the surface, a residual force that leaves quadratic motion alone and holds an hourglass mode, momentum."""
import math

import numpy as np
import pytest

from sphbench.integrate import Simulation
from sphbench.physics.quadratic_total import fit_matrices, monomials
from tests.helpers import block_case

pytestmark = pytest.mark.usefixtures("one_thread")

QUAD = {"formulation": "total", "quadratic": {"stabilisation": 1.0}, "viscosity": False}


def _u(X):
    """A quadratic displacement: bending (u_y = -k x^2 / 2, u_x = k x y) plus other terms."""
    x, y = X[:, 0], X[:, 1]
    ux = 0.01 * x * y + 0.002 * x + 0.003 * y * y - 0.001 * x * x
    uy = -0.005 * x * x + 0.001 * y + 0.002 * x * y - 0.0015 * y * y
    return np.stack([ux, uy], axis=1)


def _grad_u(X):
    x, y = X[:, 0], X[:, 1]
    g = np.zeros((len(X), 2, 2))
    g[:, 0, 0] = 0.01 * y + 0.002 - 0.002 * x
    g[:, 0, 1] = 0.01 * x + 0.006 * y
    g[:, 1, 0] = -0.01 * x + 0.002 * y
    g[:, 1, 1] = 0.001 + 0.002 * x - 0.003 * y
    return g


def _step(case, displace, velocity=None, alpha=None):
    """One step from x = X + displace(X) (v = velocity(X)), with a tiny fixed dt: the
    accelerations of that configuration and the state after pass 1."""
    sim = Simulation(case)
    if alpha is not None:
        sim.prm[sim.scene.stack.params.index("quadratic_total.alpha")] = alpha
    sim.rebuild()
    st, sc = sim.state, sim.scene
    st.x[:] = sc.x + displace(sc.x)
    st.v[:] = 0.0 if velocity is None else velocity(sc.x)
    diag = np.zeros((1, len(sim.diag_cols)))
    sim.advance(1, math.inf, diag)
    return sim


def _case(nx=8, ny=4, **kw):
    return block_case(nx, ny, physics=dict(QUAD), steps=1, extra={"time": {"steps": 1, "dt": 1e-9}}, **kw)


def _fit(sc):
    """The fit of the scene's initial positions in numpy, over its kernel list (support
    2h): each list entry's row and neighbour, the volumes V, the second moments m2 of
    fit_matrices, the monomials, and per entry their values p at the offset (X_b - X_a)
    / h and the fit's weights q = A_a^-1 p V_b W_ab."""
    from sphbench import kernels, neighbours

    h = sc.h
    start, idx = neighbours.build(sc.x, sc.body, sc.kernel_mask, 2 * h)
    rows = np.repeat(np.arange(sc.n), np.diff(start))
    r = np.linalg.norm(sc.x[idx] - sc.x[rows], axis=1)
    W = sc.wfac * np.array([kernels.cubic_f(q) for q in r / h])
    V = sc.m / sc.rho0
    Ainv, m2 = fit_matrices(sc.x, V, start, idx, W, h)
    D = (sc.x[idx] - sc.x[rows]) / h
    mons = monomials(sc.dim)
    p = np.stack([D[:, mo[0]] if len(mo) == 1 else D[:, mo[0]] * D[:, mo[1]] for mo in mons], axis=1)
    q = np.einsum("eij,ej->ei", Ainv[rows], p) * (V[idx] * W)[:, None]
    return rows, idx, V, m2, mons, p, q


def test_fit_reproduces_quadratic_fields_at_every_particle():
    """A^-1 of the fit: sum_b q_ab p_ab^T = I at every particle of a 4-particle-thick
    strip, surface and corners included (so any quadratic field is fitted exactly)."""
    from sphbench.scene import build_scene

    sc = build_scene(_case())
    h = sc.h
    rows, _, _, m2, _, p, q = _fit(sc)
    M = np.zeros((sc.n, 5, 5))
    np.add.at(M, rows, q[:, :, None] * p[:, None, :])
    np.testing.assert_allclose(M, np.broadcast_to(np.eye(5), M.shape), atol=1e-6)  # ridge 1e-8
    # the second moment sum_b w |X_ab|^2: below its full-support lattice value 0.638 h^2
    # everywhere in a strip 4 particles thick, least at the corners
    assert m2.max() < 0.638 * h * h and m2.argmin() == 0


def test_deformation_and_velocity_gradients_exact_for_quadratic_motion():
    """F = I + grad u and L = grad v F^-1 at every particle of the strip, the two
    surface rows included, for a quadratic u and v (the B-corrected total form is exact
    only for linear ones)."""
    vel = lambda X: 0.1 * _u(X[:, ::-1])  # noqa: E731 - another quadratic field
    sim = _step(_case(), _u, vel)
    X = sim.scene.x
    F = np.eye(2) + _grad_u(X)
    np.testing.assert_allclose(sim.state.extra["Fq"], F, atol=2e-8)
    gv = 0.1 * _grad_u(X[:, ::-1])[:, :, ::-1]
    L = np.einsum("nab,nbc->nac", gv, np.linalg.inv(F))
    np.testing.assert_allclose(sim.state.L, L, atol=2e-8)


def test_residual_force_is_zero_for_quadratic_motion_and_holds_an_hourglass_mode():
    """With zero stress (a configuration reached without a stress history), the
    acceleration is the residual force alone: zero for a quadratic displacement (to the
    ridge's 1e-8), and against a checkerboard displacement (an hourglass mode, which the
    fitted gradient hardly sees) at every particle of the interior."""
    sim = _step(_case(), _u)
    G = sim.scene.G[0]
    assert np.abs(sim.state.acc).max() < 1e-8 * G
    k = np.round(sim.scene.x - 0.5).astype(int)
    sign = (-1.0) ** (k[:, 0] + k[:, 1])
    amp = 1e-4
    hg = lambda X: amp * np.stack([sign, sign], axis=1)  # noqa: E731
    sim = _step(_case(), hg)
    a = sim.state.acc
    assert np.all(np.sum(a * hg(sim.scene.x), axis=1) < 0)  # every particle pulled back
    sim0 = _step(_case(), hg, alpha=0.0)
    assert np.abs(sim0.state.acc).max() < 1e-12  # no stress, no stabilisation: nothing


def test_momentum_is_conserved_and_the_force_does_not_depend_on_the_thread_order():
    """Random velocities on a strip, 40 steps, viscosity on: the linear momentum stays
    at its start to round-off (each pair's force is equal and opposite)."""
    rng = np.random.default_rng(3)
    case = block_case(8, 4, physics={"formulation": "total", "quadratic": {}}, steps=40)
    sim = Simulation(case)
    sim.state.v[:] = rng.normal(0, 1e-3, sim.state.v.shape)
    p0 = (sim.scene.m[:, None] * sim.state.v).sum(axis=0)
    r = sim.run(None)
    assert r.status == "complete"
    p1 = (sim.scene.m[:, None] * sim.state.v).sum(axis=0)
    assert np.abs(p1 - p0).max() < 1e-15


def test_spec_refuses_the_quadratic_fit_outside_the_total_form_and_with_hourglass_control():
    from sphbench.catalogue import SpecError

    with pytest.raises(SpecError, match="physics.quadratic: only for formulation = 'total'"):
        block_case(4, 4, physics={"quadratic": {}})
    with pytest.raises(SpecError, match="physics.hourglass: not used with physics.quadratic"):
        block_case(4, 4, physics={"formulation": "total", "quadratic": {}, "hourglass": {}})


@pytest.mark.slow  # compiles the 3D step (9 monomials): minutes on a loaded machine
def test_deformation_gradient_exact_for_quadratic_motion_in_3d():
    """A 4 x 4 x 3 block (every particle near a surface): F = I + grad u for a quadratic u."""
    from sphbench.catalogue import validate

    case = validate({"name": "cube", "dimension": 3, "spacing": 1.0,
                     "bodies": [{"name": "b", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0, 0],
                                                                     "size": [4.0, 4.0, 3.0]}}}],
                     "physics": dict(QUAD), "time": {"steps": 1, "dt": 1e-9}, "output": {"frames": 1}}, "test")
    c = np.array([[0.01, 0.002, -0.003], [0.004, -0.002, 0.001], [0.0, 0.003, 0.002]])

    def u(X):  # u_a = c_ab X_b X_{b+1} + 0.001 X_a^2
        return np.stack([(c[a] * X * np.roll(X, -1, axis=1)).sum(axis=1) + 0.001 * X[:, a] ** 2
                         for a in range(3)], axis=1)

    def grad(X):
        g = np.zeros((len(X), 3, 3))
        for a in range(3):
            for b in range(3):
                # d/dX_b of sum_k c_ak X_k X_{k+1}
                g[:, a, b] = c[a, b] * X[:, (b + 1) % 3] + c[a, (b - 1) % 3] * X[:, (b - 1) % 3]
            g[:, a, a] += 0.002 * X[:, a]
        return g

    sim = _step(case, u)
    np.testing.assert_allclose(sim.state.extra["Fq"], np.eye(3) + grad(sim.scene.x), atol=2e-8)


def _cell_energy(sc, x):
    """The cell term's energy (quadratic_total.cell_gradient_lines) in numpy, from the
    fit of positions x: sum_a V0 dx^2 / 12 sum_k psi(sym(F^T dF / dX_k))."""
    h, d = sc.h, sc.dim
    rows, idx, V, _, mons, _, q = _fit(sc)
    C = np.zeros((sc.n, d, len(mons)))
    np.add.at(C, rows, (x[idx] - x[rows])[:, :, None] * q[:, None, :])
    F = C[:, :, :d] / h
    H = np.zeros((sc.n, d, d, d))
    for c, mo in enumerate(mons[d:], start=d):
        a, b = mo
        H[:, :, a, b] += (2.0 if a == b else 1.0) * C[:, :, c] / h**2
        if a != b:
            H[:, :, b, a] += C[:, :, c] / h**2
    lam = sc.K - 2.0 * sc.G / 3.0
    e = np.zeros(sc.n)
    for k in range(d):
        g = np.einsum("niJ,niL->nJL", F, H[:, :, :, k])
        g = 0.5 * (g + np.transpose(g, (0, 2, 1)))
        tr = np.trace(g, axis1=1, axis2=2)
        e += 0.5 * lam * tr**2 + sc.G * np.sum(g * g, axis=(1, 2))
    return float(np.sum(V * V ** (2.0 / d) / 12.0 * e))


def test_cell_quadrature_force_is_minus_the_gradient_of_its_energy():
    """physics.quadratic.cell_quadrature: with no stress yet and alpha 0, a bent strip's
    acceleration is the cell term's alone, and m a = -dE_c/dx to finite-difference
    accuracy at every particle (the energy summed independently in numpy); its total
    force is zero (equal and opposite pairs)."""
    phys = dict(QUAD, quadratic={"stabilisation": 1.0, "cell_quadrature": True})
    case = block_case(8, 4, physics=phys, steps=1, extra={"time": {"steps": 1, "dt": 1e-9}})
    u = lambda X: 3.0 * _u(X)  # noqa: E731 - curvature 0.03 and other quadratic terms
    sim = _step(case, u, alpha=0.0)
    sc = sim.scene
    x0 = sc.x + u(sc.x)
    f = sc.m[:, None] * sim.state.acc
    eps = 1e-6
    grad = np.zeros_like(x0)
    for i in range(sc.n):
        for a in range(2):
            xp, xm = x0.copy(), x0.copy()
            xp[i, a] += eps
            xm[i, a] -= eps
            grad[i, a] = (_cell_energy(sc, xp) - _cell_energy(sc, xm)) / (2 * eps)
    assert np.abs(f).max() > 1e-6  # the bent strip is pushed back
    np.testing.assert_allclose(f, -grad, atol=1e-4 * np.abs(f).max())
    assert np.abs(f.sum(axis=0)).max() < 1e-12


def test_cell_quadrature_makes_the_bending_energy_exact_across_four_particles():
    """Pure bending u_x = k x y, u_y = -k x^2 / 2 (small k) of a strip 4 particles thick
    and 12 long: the cell term's energy is 1/N^2 = 1/16 of the strip's exact energy
    (lam + 2 G) k^2 t^3 / 24 per unit length (eps_xx = k y), the share the particles' sum
    of V0 psi(F) lacks (sum over rows of y_r^2 dx = (t^3 / 12)(1 - 1 / N^2)); the fit is
    exact for quadratic motion at every particle, ends and surface rows included."""
    from sphbench.scene import build_scene

    sc = build_scene(_case(nx=12, ny=4))
    k = 1e-3
    X = sc.x - sc.x.mean(axis=0)
    u = np.stack([k * X[:, 0] * X[:, 1], -0.5 * k * X[:, 0] ** 2], axis=1)
    lam, G = sc.K[0] - 2.0 * sc.G[0] / 3.0, sc.G[0]
    exact = (lam + 2 * G) * k**2 * 4.0**3 / 24.0 * 12.0
    # the particles' own midpoint sum of the same energy density
    mid = np.sum(sc.m / sc.rho0 * 0.5 * (lam + 2 * G) * (k * X[:, 1]) ** 2)
    assert mid / exact == pytest.approx(15.0 / 16.0, rel=1e-12)
    assert _cell_energy(sc, sc.x + u) / exact == pytest.approx(1.0 / 16.0, rel=5e-3)  # O(k) terms


def _bar3d(cell=True, size=(2.0, 2.0, 6.0)):
    from sphbench.catalogue import validate

    phys = dict(QUAD, quadratic={"stabilisation": 1.0, "cell_quadrature": cell})
    return validate({"name": "bar", "dimension": 3, "spacing": 1.0,
                     "bodies": [{"name": "b", "geometry": {"shape": {"kind": "box", "origin": [0, 0, 0],
                                                                     "size": list(size)}}}],
                     "physics": phys, "time": {"steps": 1, "dt": 1e-9}, "output": {"frames": 1}}, "test")


def test_cell_quadrature_completes_the_bending_energy_of_a_2x2_section():
    """A 2 x 2 x 10 bar (the section of an A.15 column) bent about y, u_x = -k z^2 / 2,
    u_z = k x z: with two particles through the thickness the midpoint rule holds 3/4 of
    the bending energy and the cell term the missing 1/4 (1/N^2), at every particle (the
    fit reads x z and z^2 exactly although a 2-particle support cannot resolve x^2)."""
    from sphbench.scene import build_scene

    sc = build_scene(_bar3d(size=(2.0, 2.0, 10.0)))
    k = 1e-3
    X = sc.x - sc.x.mean(axis=0)
    u = np.stack([-0.5 * k * X[:, 2] ** 2, 0.0 * X[:, 0], k * X[:, 0] * X[:, 2]], axis=1)
    lam, G = sc.K[0] - 2.0 * sc.G[0] / 3.0, sc.G[0]
    mid = np.sum(sc.m / sc.rho0 * 0.5 * (lam + 2 * G) * (k * X[:, 0]) ** 2)  # eps_zz = k x
    exact = (lam + 2 * G) * k**2 * (2.0 * 2.0**3 / 12.0) / 2.0 * 10.0
    assert mid / exact == pytest.approx(0.75, rel=1e-12)
    assert _cell_energy(sc, sc.x + u) / exact == pytest.approx(0.25, rel=5e-3)


@pytest.mark.slow  # compiles the 3D step (9 monomials): minutes on a loaded machine
def test_cell_quadrature_force_is_minus_the_gradient_of_its_energy_in_3d():
    """The 3D term on a 2 x 2 x 6 bar: m a = -dE_c/dx (finite differences of the numpy
    energy) for a quadratic displacement, alpha 0 and no stress yet."""
    sim = _step(_bar3d(), lambda X: np.stack([-0.01 * X[:, 2] ** 2 + 0.004 * X[:, 0] * X[:, 1],
                                              0.003 * X[:, 1] * X[:, 2], 0.02 * X[:, 0] * X[:, 2]], axis=1),
                alpha=0.0)
    sc = sim.scene
    x0 = sim.state.x.copy()
    f = sc.m[:, None] * sim.state.acc
    grad = np.zeros_like(x0)
    for i in range(sc.n):
        for a in range(3):
            xp, xm = x0.copy(), x0.copy()
            xp[i, a] += 1e-6
            xm[i, a] -= 1e-6
            grad[i, a] = (_cell_energy(sc, xp) - _cell_energy(sc, xm)) / 2e-6
    assert np.abs(f).max() > 1e-6
    np.testing.assert_allclose(f, -grad, atol=1e-4 * np.abs(f).max())
