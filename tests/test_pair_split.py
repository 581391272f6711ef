"""Pass 2 on split rows (each pair once, its share handed to j) against full rows."""
import numpy as np
import pytest

from sphbench.integrate import Simulation
from sphbench.stack import Stack
from tests.helpers import block_case

PHYSICS = {
    "viscous_stress": {"viscosity": {"alpha": 1.0, "beta": 1.0}, "xsph": {"eps": 0.5},
                       "artificial_stress": {"n": 4.0, "eps": 0.3}},
    "corrected_momentum": {"viscosity": {"alpha": 1.0, "beta": 1.0}, "gradient_correction": "momentum"},
}


def _accelerations(case, split, uniform=None):
    """One step from a perturbed state; ``split=False`` or ``uniform=()`` rebuild the
    scene's step with full rows or with per-neighbour reads of m and cs."""
    sim = Simulation(case)
    sc = sim.scene
    if not split or uniform is not None:
        sc.stack = Stack(sc.stack.dim, sc.stack.kernel, sc.stack.terms, split=split,
                         uniform=sc.stack.uniform if uniform is None else uniform)
        sim.mod = sc.stack.module()
        sim.Q = np.zeros((sc.n, sc.stack.packed_columns()))
    st = sim.state
    rng = np.random.default_rng(7)
    st.v[:] = 0.01 * rng.normal(size=st.v.shape)  # approaching pairs: viscosity acts
    st.x[:] += 0.05 * rng.normal(size=st.x.shape)
    st.S[:, :2, :2] = 0.01 * rng.normal(size=(sc.n, 2, 2))  # tension somewhere: artificial stress acts
    st.S[:, 1, 0] = st.S[:, 0, 1]
    sim.rebuild()  # on the moved positions: the step below runs on these lists
    diag = np.zeros((1, len(sim.diag_cols)))
    assert sim.advance(1, np.inf, diag)[0] == 1
    return sim.scene.stack.split, st.acc.copy(), sc.m


@pytest.mark.parametrize("physics", sorted(PHYSICS))
def test_split_rows_give_the_full_row_accelerations(physics):
    case = block_case(12, 10, physics=PHYSICS[physics], steps=1, spacing=1.0)
    split, a_split, m = _accelerations(case, True)
    full, a_full, _ = _accelerations(case, False)
    assert split and not full
    scale = np.abs(a_full).max()
    assert scale > 0
    np.testing.assert_allclose(a_split, a_full, rtol=0, atol=1e-12 * scale)
    # and momentum: the pair shares cancel to round-off
    assert np.abs((m[:, None] * a_split).sum(0)).max() < 1e-12 * scale * m.sum()


def test_total_form_with_hourglass_keeps_full_rows():
    case = block_case(6, 6, physics={"formulation": "total", "hourglass": {"alpha": 10.0}}, steps=1)
    sim = Simulation(case)
    assert not sim.scene.stack.split


def test_uniform_mass_and_sound_speed_are_read_once_with_the_same_result():
    """A one-material lattice scene has one mass and one sound speed: the pair loops read
    them once (Stack.uniform) and give the accelerations of the per-neighbour reads."""
    case = block_case(12, 10, physics=PHYSICS["viscous_stress"], steps=1, spacing=1.0)
    sim = Simulation(case)
    assert sim.scene.stack.uniform == ("m", "cs")
    assert "U_m" in sim.scene.stack.source() and "m[j]" not in sim.scene.stack.source()
    _, a_uniform, _ = _accelerations(case, True)
    _, a_each, _ = _accelerations(case, True, uniform=())
    np.testing.assert_allclose(a_uniform, a_each, rtol=0, atol=1e-13 * np.abs(a_each).max())


def test_two_materials_are_not_uniform():
    case = block_case(6, 6, extra={"bodies": [
        {"name": "a", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0], "size": [6, 6]}}},
        {"name": "b", "geometry": {"shape": {"kind": "rectangle", "origin": [6, 0], "size": [6, 6]}},
         "material": {"E": 2.0, "rho": 3.0}}]})
    assert Simulation(case).scene.stack.uniform == ()


def test_split_rows_in_3d_give_the_full_row_accelerations():
    from sphbench.catalogue import validate

    d = {"name": "cube3d", "dimension": 3,
         "bodies": [{"name": "a", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0, 0], "size": [5, 5, 4]}}}],
         "physics": {"viscosity": {"alpha": 1.0}, "xsph": {"eps": 0.5}, "artificial_stress": {"n": 4}},
         "time": {"steps": 1}, "output": {"frames": 1}}
    case = validate(d, "t")

    def accel(split):
        sim = Simulation(case)
        sc = sim.scene
        if not split:
            sc.stack = Stack(3, sc.stack.kernel, sc.stack.terms, split=False, uniform=sc.stack.uniform)
            sim.mod = sc.stack.module()
            sim.Q = np.zeros((sc.n, sc.stack.packed_columns()))
        st = sim.state
        r = np.random.default_rng(3)
        st.v[:] = 0.01 * r.normal(size=st.v.shape)
        st.x[:] += 0.05 * r.normal(size=st.x.shape)
        st.S[:] = 0.01 * r.normal(size=(sc.n, 3, 3))
        st.S[:] = 0.5 * (st.S + st.S.transpose(0, 2, 1))
        sim.rebuild()
        assert sim.advance(1, np.inf, np.zeros((1, len(sim.diag_cols))))[0] == 1
        return sc.stack.split, st.acc.copy()

    s1, a1 = accel(True)
    s0, a0 = accel(False)
    assert s1 and not s0 and np.abs(a0).max() > 0
    np.testing.assert_allclose(a1, a0, rtol=0, atol=1e-12 * np.abs(a0).max())
