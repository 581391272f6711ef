"""The A.15 cases (catalogue/tbc.toml, tbc_block.toml, hertz_sphere.toml): the
Appendix's particle count, and a coarse few-column indentation that loads and unloads."""
import numpy as np
import pytest

from sphbench import catalogue, geometry
from sphbench.integrate import Simulation
from sphbench.report.tbc import analyse, columns_pressed
from tests.helpers import tbc_coarse

pytestmark = pytest.mark.usefixtures("one_thread")


def test_tbc_counts_match_the_appendix():
    case = catalogue.resolve("tbc", "appendix")
    cols = geometry.array_members(case.body("columns"), case.spacing, 3)
    assert len(cols) == 165
    assert sum(len(p) for _, p in cols) == 52800
    # the block baseline has the same particle count and height
    block = catalogue.resolve("tbc_block")
    assert len(geometry.body_points(block.body("block").geometry, 1.0, 3)) == 52800
    # the indenter's lowest layer (a lattice disc of radius 6.2: the sphere's flat
    # bottom facet) sits R_contact above the columns' top row, centred over the central
    # column (7, 5) and on its lattice
    ind = geometry.body_points(case.body("indenter").geometry, 1.0, 3)
    low = ind[ind[:, 2] == ind[:, 2].min()]
    centre = [p for nm, p in cols if nm == "columns[7,5,0]"][0]
    top = centre[centre[:, 2] == centre[:, 2].max()]
    assert low[:, 2].min() - top[:, 2].max() == pytest.approx(1.0)
    np.testing.assert_allclose(low[:, :2].mean(0), top[:, :2].mean(0), atol=1e-9)
    assert np.isin(np.round(top[:, 0], 9), np.round(low[:, 0], 9)).all()


def _coarse(mu=0.0):
    """3 x 3 columns of 2 x 2 x 10 under a sphere cap R 5 over the middle column, 10x
    faster than the Appendix (0.01c), down 1.5 and back (helpers.tbc_coarse)."""
    return catalogue.resolve("tbc", "appendix", tbc_coarse(mu))


@pytest.mark.slow
def test_coarse_columns_load_and_unload():
    res = Simulation(_coarse()).run(None)
    assert res.status == "complete"
    ds = res.dataset
    t = ds.time_of_step.values
    P = ds.force_indenter_z.values  # the columns push the indenter up
    peak = P[np.abs(t - 129.3) < 10].mean()
    assert peak > 0.0
    # the load grows with depth while loading ...
    early = P[(t > 40) & (t < 60)].mean()
    assert 0.0 <= early < peak
    # ... and has all but gone once the indenter is back where it started: below 10%
    # of the peak (measured 5%; what is left is the columns' vibration, set off by an
    # indenter started at 10 times the Appendix's speed: the first contact is an impact
    # of impedance rho c v per particle, 0.39 of the load at t = 2)
    assert abs(P[t > 250].mean()) < 0.10 * peak
    # the columns buckled (a depth of 1.5 is 15% of their length; their tops were moved
    # sideways by up to 3.5 and still swing by about 1 at the end) but held together and
    # to their base: the base rows did not move, and every particle's nearest particle
    # of its own column is within 1.5 spacings
    # the report's measures of the same run: the displacement integrated from the
    # schedule reaches the depth and comes back, the residual ratio is the load above
    r = analyse(ds)
    assert r["depth_reached"] == pytest.approx(1.5, abs=0.01)
    assert abs(r["_d"][-1]) < 0.01
    assert r["residual_load_ratio"] == pytest.approx(P[t >= t[-1] - 0.02 * t[-1]].mean() / P[: r["_k"] + 1].max())
    assert np.isfinite(r["loop_area"])
    # the columns pressed down at peak load: each column's highest particle more than 0.1
    # lower than at t = 0 in the frame nearest the peak, counted by hand
    pressed, ncols = columns_pressed(ds, r)
    f = int(np.argmin(np.abs(ds.time.values - r["_t"][int(np.argmax(P[: r["_k"] + 1]))])))
    z0, zf = ds.position.values[0, :, 2], ds.position.values[f, :, 2]
    drops = [z0[ds.body.values == k].max() - zf[ds.body.values == k][np.argmax(z0[ds.body.values == k])]
             for k in range(9)]
    assert ncols == 9 and pressed == sum(d > 0.1 for d in drops) and pressed >= 1
    x0, x = ds.position.values[0], ds.position.values[-1]
    body = ds.body.values
    base = (body < 9) & (x0[:, 2] < 3.0)
    np.testing.assert_array_equal(x[base], x0[base])
    for k in range(9):
        p = x[body == k]
        d = np.linalg.norm(p[:, None] - p[None], axis=2) + 1e9 * np.eye(len(p))
        assert d.min(1).max() < 1.5


def test_trend_change_is_the_largest_relative_change_from_the_smallest_x():
    from sphbench.report.tbc import _change

    pts = [(0.2, {"load_at_one_width": 0.5}), (0.0, {"load_at_one_width": 1.0}),
           (0.1, {"load_at_one_width": 1.2}), (0.6, {"load_at_one_width": 2.0})]
    assert _change(pts, None) == 1.0  # 2.0 / 1.0 - 1, the point at 0.6
    assert _change(pts, 0.4) == -0.5  # within mu <= 0.4: -50% outweighs +20%
    assert _change(pts[:1], None) is None


def test_load_difference_bins_loading_and_unloading_apart():
    from sphbench.report.tbc import binned_load, load_difference

    # travel 0 -> 0.4 -> 0, four bins of 0.1 on each branch
    d = np.array([0.05, 0.15, 0.25, 0.35, 0.4, 0.35, 0.25, 0.15, 0.05])
    P = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 3.0, 2.0, 1.0, 0.0])
    ref = {"_d": d, "_P": P, "_k": 4, "depth_reached": 0.4}
    b = binned_load(ref)
    # bins [a, a + 0.1): the peak sample at 0.4 lies on the last edge, in no bin; loading 1, 2, 3, 4,
    # unloading 0 in [0, 0.1), 1, 2, 3 in [0.3, 0.4)
    assert b.tolist() == [1.0, 2.0, 3.0, 4.0, 0.0, 1.0, 2.0, 3.0]
    # the same curve sampled at other points of the same bins: no difference
    assert load_difference(ref, ref) == 0.0
    # a load 10% higher everywhere differs by 10%
    hi = dict(ref, _P=1.1 * P)
    assert abs(load_difference(hi, ref) - 0.1) < 1e-12


def test_contact_that_starts_inside_the_zones_is_warned():
    """R_contact is a length: the coarse array at spacing 0.5 with A.15's R_contact 1.0 starts
    with neighbouring columns 0.52 apart and the indenter 0.41 from the columns' tops, inside
    their zones (that run went unstable at step 81, measured). Each contact gets one warning
    line naming it and the largest R_contact that starts just touching; the Appendix's
    spacing (columns 1.02 apart, the indenter exactly R_contact above) gets none."""
    from sphbench.scene import build_scene, contact_warnings

    for spacing, expect in ((1.0, 0), (0.5, 2)):
        case = catalogue.resolve("tbc", "appendix", {**tbc_coarse(), "spacing": spacing})
        sc = build_scene(case)
        lines = contact_warnings(case, sc.x, sc.body, sc.group)
        assert len(lines) == expect
    assert lines[0].startswith("contact 'columns'-'indenter': ") and "at most 0.4102" in lines[0]
    assert lines[1].startswith("bodies.columns.array: ") and "the closest 0.52 apart" in lines[1]
    assert "2 spacings of 0.5" in lines[1]


def test_a_body_one_particle_across_is_warned_that_it_carries_no_zones():
    """Columns of 1 x 1 particles: the normal sum (4.1) of every particle but the ends cancels,
    so no particle of their sides carries a zone and neighbouring columns would pass through
    each other: one warning line (54 of the coarse 3 x 3 array's 90 particles: 6 of each
    column's 10). The 2 x 2 columns of A.15 get none."""
    from sphbench.scene import build_scene, zoneless_warnings

    for size, expect in (([2.0, 2.0, 10.0], []), ([1.0, 1.0, 10.0], ["bodies.columns: 54 of its surface"])):
        over = tbc_coarse()
        over["bodies"]["columns"]["geometry"]["shape"]["size"] = size
        case = catalogue.resolve("tbc", "appendix", over)
        sc = build_scene(case)
        lines = zoneless_warnings(case, sc.x, sc.body, sc.group)
        assert [ln[:len(e)] for ln, e in zip(lines, expect)] == expect and len(lines) == len(expect)
