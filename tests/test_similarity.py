"""Similarity: a case with every length scaled by L (spacing, shapes, lattice offsets, R_contact,
selections, body force 1 / L, time L; E, rho, speeds and the dimensionless settings as they are)
is the same computation: positions L x at times L t, the same velocities and stresses, condition
forces L^(d-1) F. Nothing in the engine may hold a length of its own (an absolute tolerance, a
threshold in length units), or a case in SI units at a spacing of 1e-6 m would differ from the
same case at spacing 1.

With L a power of two every operation is exact, so the runs agree to the bit; with L = 0.3, to
round-off. The 3D case has contact between columns of a body array and under a sphere, with
edges and corners (several normals each) and friction: its lattice neighbours at exactly 2h
(h = 1.5 dx, 3 spacings) are where the counts of surface flags and face supports must not depend
on the round-off of the spacing."""
import numpy as np
import pytest

from sphbench.catalogue import validate
from sphbench.runner import run_case

pytestmark = pytest.mark.usefixtures("one_thread")


def _ball_on_block(L: float) -> dict:
    return {
        "name": "similar2", "dimension": 2, "spacing": 1.0 * L,
        "kernel": {"kind": "cubic_spline", "h_over_dx": 1.5},
        "bodies": [
            {"name": "base", "geometry": {"shape": {"kind": "rectangle", "origin": [0.0, 0.0],
                                                    "size": [12.0 * L, 4.0 * L]}}},
            {"name": "ball", "velocity": [0.004, -0.01],
             "geometry": {"shape": {"kind": "disc", "centre": [6.0 * L, 9.3 * L], "radius": 3.6 * L}}},
        ],
        "interactions": [{"bodies": ["base", "ball"], "mode": "contact", "R_contact": 1.0 * L,
                          "stiffness": 1.0, "mu": 0.3}],
        "conditions": [{"name": "hold", "body": "base",
                        "select": {"kind": "box", "lo": [-1e3 * L, -1e3 * L], "hi": [1e3 * L, 1.0 * L]},
                        "velocity": [0.0, 0.0]}],
        "physics": {"viscosity": {"alpha": 1.0, "beta": 1.0}, "xsph": {"eps": 0.5},
                    "artificial_stress": {"n": 4, "eps": 0.3}, "body_force": [0.0, -1e-5 / L]},
        "time": {"steps": 700, "cfl": 0.3},
        "output": {"frames": 2},
    }


def _columns_under_a_sphere(L: float) -> dict:
    return {
        "name": "similar3", "dimension": 3, "spacing": 1.0 * L,
        "kernel": {"kind": "cubic_spline", "h_over_dx": 1.5},
        "bodies": [
            {"name": "cols", "geometry": {"shape": {"kind": "box", "origin": [0.0, 0.0, 0.0],
                                                    "size": [2.0 * L, 2.0 * L, 8.0 * L]}},
             "array": {"count": [2, 2, 1], "gap": [0.1 * L, 0.1 * L, 0.0], "mode": "contact",
                       "R_contact": 1.0 * L, "stiffness": 1.0, "mu": 0.2}},
            {"name": "ind", "geometry": {
                "lattice_offset": [0.55 * L, 0.55 * L, 0.5 * L],
                "shape": {"kind": "sphere", "centre": [2.05 * L, 2.05 * L, 12.5 * L], "radius": 4.0 * L},
                "subtract": [{"kind": "box", "origin": [-10.0 * L, -10.0 * L, 11.0 * L],
                              "size": [30.0 * L, 30.0 * L, 10.0 * L]}]}},
        ],
        "interactions": [{"bodies": ["cols", "ind"], "mode": "contact", "R_contact": 1.0 * L,
                          "stiffness": 1.0, "zones": "first"}],
        "conditions": [{"name": "ind", "body": "ind", "velocity": [0.0, 0.0, -0.02]},
                       {"name": "base", "body": "cols",
                        "select": {"kind": "box", "lo": [-1e3 * L, -1e3 * L, -1.0 * L], "hi": [1e3 * L, 1e3 * L, 2.0 * L]},
                        "velocity": [0.0, 0.0, 0.0]}],
        "physics": {"viscosity": {"alpha": 1.0, "beta": 0.0}, "xsph": {"eps": 0.5},
                    "artificial_stress": {"n": 6, "eps": 0.3, "pairs": "all"}},
        "time": {"steps": 260, "cfl": 0.3},
        "output": {"frames": 2},
    }


def _run(spec):
    return run_case(validate(spec, "test"), force=True, save=False).dataset


def _compare(a, b, L):
    """Largest differences of b (scaled by L) from a: positions in spacings, velocities and
    stresses relative to their largest, the conditions' forces relative to theirs."""
    d = a.position.shape[-1]
    assert a.position.shape == b.position.shape
    out = {"x": float(np.abs(b.position.values[-1] / L - a.position.values[-1]).max()),
           "v": float(np.abs(b.velocity.values[-1] - a.velocity.values[-1]).max() / np.abs(a.velocity.values[-1]).max()),
           "sig": float(np.abs(b.stress.values[-1] - a.stress.values[-1]).max() / np.abs(a.stress.values[-1]).max()),
           "t": abs(float(b.time.values[-1]) / L - float(a.time.values[-1]))}
    for c in a.attrs["condition_names"]:
        cols = [f"force_{c}_{ax}" for ax in a.axis.values]
        fa = np.stack([a[k].values for k in cols])
        fb = np.stack([b[k].values for k in cols]) / L ** (d - 1)
        out[f"force_{c}"] = float(np.abs(fb - fa).max() / max(np.abs(fa).max(), 1e-300))
    return out


def test_a_2d_contact_scaled_in_length_is_the_same_computation():
    ref = _run(_ball_on_block(1.0))
    assert ref.attrs["status"] == "complete"
    assert np.abs(ref["force_hold_y"].values).max() > 1e-2  # the ball has landed
    assert np.abs(ref["force_hold_x"].values).max() > 1e-3  # with friction
    exact = _compare(ref, _run(_ball_on_block(0.5)), 0.5)
    assert max(exact.values()) == 0.0, exact
    near = _compare(ref, _run(_ball_on_block(0.3)), 0.3)  # round-off of the spacing 0.3, over 700 steps
    assert max(near.values()) < 1e-9, near


def test_3d_columns_scaled_in_length_are_the_same_computation():
    ref = _run(_columns_under_a_sphere(1.0))
    assert ref.attrs["status"] == "complete"
    assert np.abs(ref["force_ind_z"].values).max() > 1e-2
    exact = _compare(ref, _run(_columns_under_a_sphere(0.5)), 0.5)
    assert max(exact.values()) == 0.0, exact
    # at spacing 0.3, to round-off while no contact changes its normal: an edge's or
    # corner's zone pushes along the normal of least penetration and ends where the
    # particle leaves any of its normals' cubes, so a particle at such a switch meets it a
    # step apart in two round-offs (here at step 202: a jump of 1.7e-7 in a position, after
    # which the columns' rattling carries it on)
    short = {"time": {"steps": 150, "cfl": 0.3}}
    ref150 = _run({**_columns_under_a_sphere(1.0), **short})
    near = _compare(ref150, _run({**_columns_under_a_sphere(0.3), **short}), 0.3)
    assert max(near.values()) < 1e-9, near


@pytest.mark.parametrize("L", [0.3, 1e-6])
def test_3d_normals_do_not_depend_on_the_spacing(L):
    """The surface flags and the normals of edges and corners (2 x 2 columns, every particle
    on an edge, a sphere's cap) at t = 0 at spacing L are those at spacing 1; before
    COUNT_TOL the bottom corners at spacing 0.3 had two normals instead of three."""
    from sphbench.integrate import Simulation

    sims = []
    for s in (1.0, L):
        sim = Simulation(validate(_columns_under_a_sphere(s), "test"))
        sim.rebuild()
        sims.append(sim.state.extra)
    a, b = sims
    assert np.array_equal(a["c_flag"], b["c_flag"])
    assert np.array_equal(a["c_nn"], b["c_nn"])
    assert np.abs(a["c_nrm"] - b["c_nrm"]).max() < 1e-12
    assert (a["c_nn"] == 3).sum() >= 16  # the columns' corners carry three normals


_SHAPES = {  # (dimension, geometry of lengths scaled by L)
    "disc": (2, lambda L: {"shape": {"kind": "disc", "centre": [0.0, 0.0], "radius": 10 * L}}),
    "ring": (2, lambda L: {"shape": {"kind": "ring", "centre": [0.0, 0.0], "outer": 10 * L, "inner": 6 * L}}),
    "plate_hole": (2, lambda L: {"shape": {"kind": "rectangle", "origin": [0.0, 0.0], "size": [20 * L, 12 * L]},
                                 "subtract": [{"kind": "disc", "centre": [10 * L, 6 * L], "radius": 3 * L}]}),
    "polygon": (2, lambda L: {"shape": {"kind": "polygon", "vertices": [[0.0, 0.0], [10 * L, 0.0], [5 * L, 8 * L]]}}),
    "circle_shell": (2, lambda L: {"shape": {"kind": "shell", "centre": [0.0, 0.0], "radius": 10 * L}}),
    "sphere_cap": (3, lambda L: {"lattice_offset": [0.64 * L, 0.6 * L, 0.5 * L],
                                 "shape": {"kind": "sphere", "centre": [0.0, 0.0, 0.0], "radius": 6 * L},
                                 "subtract": [{"kind": "box", "origin": [-9 * L, -9 * L, -3 * L], "size": [18 * L, 18 * L, 12 * L]}]}),
    "sphere_shell": (3, lambda L: {"shape": {"kind": "shell", "centre": [0.0, 0.0, 0.0], "radius": 6 * L}}),
    "box": (3, lambda L: {"shape": {"kind": "box", "origin": [0.0, 0.0, 0.0], "size": [2 * L, 2 * L, 8 * L]}}),
}


@pytest.mark.parametrize("L", [1e-6, 0.3, 1e4])
@pytest.mark.parametrize("name", list(_SHAPES))
def test_a_shape_scaled_with_its_spacing_has_the_same_particles(name, L):
    """Membership to within a fraction of the spacing, not an absolute length: at spacing 1e-6
    an absolute 1e-9 put the whole bounding box of a disc of 10 spacings' radius inside (400
    particles for 316)."""
    from sphbench import geometry
    from sphbench.spec import Geometry

    dim, g = _SHAPES[name]
    a = geometry.body_points(Geometry.model_validate(g(1.0), context={"dimension": dim}), 1.0, dim)
    b = geometry.body_points(Geometry.model_validate(g(L), context={"dimension": dim}), L, dim)
    assert len(a) == len(b) > 0
    assert np.abs(b / L - a).max() < 1e-12


def test_the_size_estimate_and_selections_do_not_depend_on_the_spacing():
    from sphbench import geometry, sizes

    for L in (1e-6, 1e4):
        ref, case = (validate(_ball_on_block(s), "test") for s in (1.0, L))
        assert sizes.estimate(case).particles == pytest.approx(sizes.estimate(ref).particles, rel=1e-12)
        pts = geometry.body_points(case.bodies[0].geometry, L, 2)
        assert geometry.select(L, case.conditions[0].select, pts).sum() == 12  # the row below 1 spacing
