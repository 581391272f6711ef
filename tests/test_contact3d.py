"""3D contact (physics/contact.py, docs/CONTACT3D.md): surfaces and normals of a cube, a
sphere and a 2 x 2 column, the cube zone, head-on contact, sliding friction, body
arrays and their validation. Small scenes; a few hundred steps at most."""
import itertools
import math

import numpy as np
import pytest

from sphbench import geometry, neighbours
from sphbench.catalogue import SpecError, validate
from sphbench.integrate import Simulation
from sphbench.physics import contact as C
from sphbench.scene import build_scene

H = 1.5

pytestmark = pytest.mark.usefixtures("one_thread")


def _normals(p, body=None):
    n = len(p)
    body = np.zeros(n, np.int64) if body is None else body
    nb = int(body.max()) + 1
    s, i = neighbours.build(p, body, np.eye(nb, dtype=bool), 2 * H)
    flag = np.zeros(n, np.int64)
    own = np.zeros((n, 3))
    own0 = np.zeros((n, 6))
    ref = np.zeros(n, np.int64)
    nrm = np.zeros((n, 3, 3))
    nn = np.zeros(n, np.int64)
    C.surface_flags3(p, body, s, i, 4 * H * H, float(C.full_count(3, H)), flag)
    C.own_normals3(p, body, flag, s, i, H, own)
    C.corner_normals3(p, body, flag, s, i, H, 1.0, own, own0, ref, nrm, nn, np.ones(n, np.bool_))
    return flag, own, (own0, ref), nrm, nn


def _cube(n):
    g = np.arange(n) + 0.5
    return np.array(list(itertools.product(g, g, g)))


def _set(nrm, nn, k):
    """The normals of particle k as a set of rounded tuples."""
    return {tuple(np.round(v, 9) + 0.0) for v in nrm[k, :nn[k]]}


def test_full_count_and_thresholds():
    # 3D: lattice points with 0 < |k|^2 < 9 (92); a face particle counts 58 (63%:
    # surface), the layer under it 79 (86%: interior), an edge 36 (39%) and a corner
    # 22 (24%): both at or below 50%, several normals
    assert C.full_count(3, H) == 92
    f, *_ = _normals(_cube(8))
    F = f.reshape(8, 8, 8)
    assert (F[2:6, 2:6, 2:6] == 0).all()
    assert F[0, 3, 3] == 1 and F[3, 3, 7] == 1
    assert F[0, 0, 3] == 2 and F[0, 0, 0] == 2 and F[7, 7, 7] == 2


def test_cube_faces_edges_corners():
    p = _cube(8)
    f, own, own0, nrm, nn = _normals(p)
    k = {tuple(q): i for i, q in enumerate(p)}
    ex, ey, ez = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
    neg = lambda v: tuple(-c + 0.0 for c in v)  # noqa: E731
    # a face away from its edges: one exact normal
    assert _set(nrm, nn, k[(0.5, 3.5, 4.5)]) == {neg(ex)}
    assert _set(nrm, nn, k[(3.5, 4.5, 7.5)]) == {ez}
    # an edge: its two faces' normals, exact
    assert _set(nrm, nn, k[(0.5, 0.5, 3.5)]) == {neg(ex), neg(ey)}
    assert _set(nrm, nn, k[(7.5, 3.5, 7.5)]) == {ex, ez}
    # a corner: three
    assert _set(nrm, nn, k[(0.5, 0.5, 0.5)]) == {neg(ex), neg(ey), neg(ez)}
    assert _set(nrm, nn, k[(7.5, 7.5, 7.5)]) == {ex, ey, ez}
    # interior particles carry none
    assert nn[k[(3.5, 3.5, 3.5)]] == 0


def test_column_2x2_faces_and_top():
    # every particle of a 2 x 2 column is on two faces, the end ones on three
    p = np.array([(x, y, z) for z in np.arange(12) + 0.5 for y in (0.5, 1.5) for x in (0.5, 1.5)])
    f, own, own0, nrm, nn = _normals(p)
    assert (f == 2).all()
    for i, (x, y, z) in enumerate(p):
        want = {(-1.0 if x < 1 else 1.0, 0.0, 0.0), (0.0, -1.0 if y < 1 else 1.0, 0.0)}
        if z > 11:
            want.add((0.0, 0.0, 1.0))
        if z < 1:
            want.add((0.0, 0.0, -1.0))
        got = _set(nrm, nn, i)
        if 2.0 < z < 10.0 or z > 11 or z < 1:  # away from the rows next to the ends: exact
            assert got == want, (x, y, z, got)
        else:  # one row from an end: the same faces within 3 degrees
            assert len(got) == len(want)
            for g in got:
                assert max(np.dot(g, w) for w in want) > math.cos(math.radians(3.0))


def test_sphere_normals_against_radial():
    R = 8.0
    g = np.arange(-R - 1, R + 2)
    p = np.array(list(itertools.product(g, g, g)))
    p = p[(p ** 2).sum(1) <= R * R + 1e-9]
    f, own, own0, nrm, nn = _normals(p)
    surf = f > 0
    r = np.linalg.norm(p, axis=1)
    # the outer shell is surface, the centre is not
    assert surf[r > R - 0.5].all() and not surf[r < R - 3.0].any()
    # the outermost particles carry one normal within 15 degrees of the radial direction
    # (the lattice steps of a sphere R 8; measured: largest 13.6 deg, mean 7.5)
    out = (r > R - 0.9) & (nn > 0)
    assert out.sum() > 0.95 * (r > R - 0.9).sum()
    cosang = np.einsum("ij,ij->i", nrm[out, 0], p[out] / r[out, None])
    ang = np.degrees(np.arccos(np.clip(cosang, -1, 1)))
    assert ang.max() < 15.0 and ang.mean() < 8.0
    assert (nn[out] == 1).all()


def test_normals_turn_with_the_body():
    p = np.array([(x, y, z) for z in np.arange(8) + 0.5 for y in (0.5, 1.5) for x in (0.5, 1.5)])
    f, own, own0, nrm, nn = _normals(p)
    # rotate the column by 10 degrees about y: the own normals turn, and the picked
    # normals with them
    a = math.radians(10.0)
    Rm = np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])
    q = p @ Rm.T
    body = np.zeros(len(p), np.int64)
    s, i = neighbours.build(q, body, np.ones((1, 1), bool), 2 * H)
    own2 = np.zeros_like(own)
    C.own_normals3(q, body, f, s, i, H, own2)
    turned = nrm.copy()
    C.turn_normals3(q, f, own2, own0[0].copy(), own0[1], turned, nn)
    k = 4 * 4  # a particle in the middle of the column
    for v0, v1 in zip(nrm[k, :nn[k]], turned[k, :nn[k]]):
        np.testing.assert_allclose(v1, Rm @ v0, atol=1e-9)


def _pair(xb, normals, va=(0, 0, 0), vb=(0, 0, 0), mu=0.0, R=1.0, k=1.0, hat=1.0):
    x = np.array([[0.0, 0.0, 0.0], xb])
    v = np.array([va, vb], float)
    m = np.ones(2)
    nrm = np.zeros((2, 3, 3))
    for q, nv in enumerate(normals):
        nrm[0, q] = nv
    nn = np.array([len(normals), 0])
    par = np.zeros(C.NPAR)
    par[C.P_R], par[C.P_K], par[C.P_MU], par[C.P_STICK], par[C.P_HAT], par[C.P_DX] = R, k, mu, 0.5, hat, 1.0
    tan = np.zeros((2, 3, 6))
    C.tangent_frames3(nrm, nn, tan, np.zeros((2, 3)), R, 1.0)
    return x, v, m, nrm, tan, nn, par


@pytest.mark.parametrize("xb, fn", [
    ((0.0, 0.0, 0.6), 0.4),            # straight above, 0.4 inside R
    ((0.5, 0.0, 0.6), 0.4 * 0.5),      # half a spacing aside in x: hat 0.5
    ((0.5, 0.5, 0.6), 0.4 * 0.25),     # and in y: (1 - 0.5)(1 - 0.5)
    ((0.0, 0.0, 1.05), 0.0),           # beyond R_contact
    ((1.0, 0.0, 0.5), 0.0),            # one spacing aside: outside the cube
    ((0.0, 0.0, -0.2), 1.2),           # behind the surface, still in the zone
])
def test_cube_zone_hand_values(xb, fn):
    x, v, m, nrm, tan, nn, par = _pair(xb, [(0.0, 0.0, 1.0)])
    fx, fy, fz, f = C.zone_force3(0, 1, x, v, m, nrm, tan, nn, par, 0.1)
    assert f == pytest.approx(fn, abs=1e-12)
    assert (fx, fy, fz) == pytest.approx((0.0, 0.0, fn), abs=1e-12)


def test_edge_zone_is_the_intersection_and_acts_along_least_penetration():
    nx, nz = (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)
    # b is 0.3 outside the x face and 0.8 outside the z face: the z face (least
    # penetration) pushes, with R - 0.8 = 0.2, hat (1 - 0.3)(1 - 0) in z's tangents
    x, v, m, nrm, tan, nn, par = _pair((0.3, 0.0, 0.8), [nx, nz])
    fx, fy, fz, f = C.zone_force3(0, 1, x, v, m, nrm, tan, nn, par, 0.1)
    assert (fx, fy, fz) == pytest.approx((0.0, 0.0, 0.2 * 0.7), abs=1e-12)
    # a neighbour column's particle beside the x face (1.02 away) is outside
    x, v, m, nrm, tan, nn, par = _pair((1.02, 0.0, 0.0), [nx, (0.0, 1.0, 0.0)])
    assert C.zone_force3(0, 1, x, v, m, nrm, tan, nn, par, 0.1)[3] == 0.0


def test_friction_in_the_tangent_plane_and_cap():
    # b presses 0.5 into the z face's zone and slides along (3, 4, 0) / 5
    dt = 0.1
    x, v, m, nrm, tan, nn, par = _pair((0.0, 0.0, 0.5), [(0.0, 0.0, 1.0)], vb=(0.3, 0.4, 0.0), mu=0.2)
    fx, fy, fz, f = C.zone_force3(0, 1, x, v, m, nrm, tan, nn, par, dt)
    assert f == pytest.approx(0.5)
    assert fz == pytest.approx(0.5)
    # Coulomb: mu F_n = 0.1 against the slip (the cap 0.5 * 0.5 * 0.5 / 0.1 = 1.25 is above)
    assert (fx, fy) == pytest.approx((-0.1 * 0.6, -0.1 * 0.8), rel=1e-12)
    # slow slip: the cap (stick fraction 0.5 of m_ab |v_t| / dt) binds
    x, v, m, nrm, tan, nn, par = _pair((0.0, 0.0, 0.5), [(0.0, 0.0, 1.0)], vb=(0.003, 0.004, 0.0), mu=0.2)
    fx, fy, fz, f = C.zone_force3(0, 1, x, v, m, nrm, tan, nn, par, dt)
    cap = 0.5 * 0.5 * 0.005 / dt
    assert (fx, fy) == pytest.approx((-cap * 0.6, -cap * 0.8), rel=1e-12)


# ---------------------------------------------------------------- scenes
def _box(name, origin, size, velocity=None, motion="free"):
    b = {"name": name, "motion": motion, "geometry": {"shape": {"kind": "box", "origin": origin, "size": size}}}
    if velocity:
        b["velocity"] = velocity
    return b


def _case3(bodies, interactions=(), physics=None, steps=20, **kw):
    d = {"name": "t3", "dimension": 3, "bodies": bodies, "interactions": list(interactions),
         "physics": physics if physics is not None else {}, "time": {"steps": steps}, "output": {"frames": 2}}
    d.update(kw)
    return validate(d, "test")


@pytest.mark.slow
def test_head_on_blocks_conserve_momentum_and_rebound():
    v0 = 0.03
    case = _case3([_box("a", [0, 0, 0], [4, 4, 4], [v0, 0, 0]), _box("b", [5.2, 0, 0], [4, 4, 4], [-v0, 0, 0])],
                  [{"bodies": ["a", "b"], "mode": "contact", "R_contact": 1.0}],
                  physics={"viscosity": {"alpha": 1.0}}, steps=500, output={"frames": 5, "diagnostics_every": 1})
    res = Simulation(case).run(None)
    ds = res.dataset
    assert res.status == "complete"
    M = ds.mass.values.sum()
    # linear momentum: zero at the start, zero to round-off throughout
    for ax in "xyz":
        assert np.abs(ds[f"momentum_{ax}"].values).max() < 1e-12 * M * v0
    # the blocks met and rebounded: a moves back (-x) at the end
    v = ds.velocity.values[-1]
    a = ds.body.values == 0
    assert v[a, 0].mean() < -0.3 * v0
    assert v[~a, 0].mean() > 0.3 * v0


@pytest.mark.slow
@pytest.mark.parametrize("direction", [(1.0, 0.0), (0.0, 1.0), (0.8, 0.6)])
def test_block_sliding_on_a_plate_decelerates_at_mu_g(direction):
    """A 6 x 4 x 2 block sliding on a fixed plate under gravity, along a lattice axis or
    across it: the friction acts against the slip in the tangent plane, so the speed falls
    at mu g (measured 0.995 in each direction) and the block keeps its heading (measured:
    within 0.0015 degrees along an axis, 0.082 degrees at (0.8, 0.6))."""
    mu, g, v0 = 0.4, 0.001, 0.05
    case = _case3([_box("plate", [0, 0, 0], [30, 12, 2], motion="fixed"),
                   _box("block", [2, 2, 2], [6, 4, 2], [v0 * direction[0], v0 * direction[1], 0.0])],
                  [{"bodies": ["plate", "block"], "mode": "contact", "mu": mu}],
                  physics={"viscosity": {"alpha": 1.0}, "body_force": [0.0, 0.0, -g]}, steps=500,
                  output={"frames": 2, "diagnostics_every": 1})
    ds = Simulation(case).run(None).dataset
    M = ds.mass.values[ds.body.values == 1].sum()
    vx, vy = ds.momentum_x.values / M, ds.momentum_y.values / M
    speed = np.hypot(vx, vy)
    t = ds.time_of_step.values
    sel = (speed < 0.9 * v0) & (speed > 0.2 * v0)
    assert sel.sum() > 50
    slope = np.polyfit(t[sel], speed[sel], 1)[0]
    assert -slope / (mu * g) == pytest.approx(1.0, abs=0.02)
    heading = np.degrees(np.arctan2(vy[sel], vx[sel]) - math.atan2(direction[1], direction[0]))
    assert np.abs(heading).max() < 0.1


# ---------------------------------------------------------------- body arrays
def _columns(count=(3, 2, 1), gap=(0.05, 0.05, 0.0), **arr):
    return {"name": "columns", "geometry": {"shape": {"kind": "box", "origin": [0, 0, 0], "size": [2, 2, 6]}},
            "array": {"count": list(count), "gap": list(gap), **arr}}


def test_array_members_and_the_appendix_count():
    case = _case3([_columns(count=(15, 11, 1), gap=(0.02, 0.02, 0.0))])
    body = case.bodies[0]
    members = geometry.array_members(body, 1.0, 3)
    assert len(members) == 165
    assert members[1][0] == "columns[0,1,0]"
    # the Appendix's count: 15 x 11 columns of 2 x 2 x 80 particles
    tall = body.model_copy(update={"geometry": body.geometry.model_copy(update={
        "shape": body.geometry.shape.model_copy(update={"size": [2.0, 2.0, 80.0]})})})
    assert sum(len(p) for _, p in geometry.array_members(tall, 1.0, 3)) == 52800
    # neighbouring members' particles sit 1 + gap apart
    p0 = members[0][1]
    p1 = [p for nm, p in members if nm == "columns[1,0,0]"][0]
    assert p1[:, 0].min() - p0[:, 0].max() == pytest.approx(1.02)


def test_array_scene_masks():
    case = _case3([_columns(count=(2, 2, 1)), _box("indenter", [0, 0, 8], [4, 4, 2], motion="fixed")],
                  [{"bodies": ["columns", "indenter"], "mode": "contact"}])
    sc = build_scene(case)
    assert sc.body_names[:4] == ["columns[0,0,0]", "columns[0,1,0]", "columns[1,0,0]", "columns[1,1,0]"]
    assert sc.body.max() == 4 and set(sc.group.tolist()) == {0, 1}
    # no kernel interaction between members, nor with the indenter (contact)
    assert (sc.kernel_mask == np.eye(5, dtype=bool)).all()
    term = [t for t in sc.stack.terms if t.name == "contact"][0]
    mm = term.cmask
    assert mm[0, 1] and mm[0, 4] and not mm[0, 0]


@pytest.mark.parametrize("arr, field", [
    ({"count": [3, 2], "gap": [0.1, 0.1, 0.0]}, "bodies.columns.array.count"),
    ({"count": [3, 2, 1], "gap": [0.1, 0.1]}, "bodies.columns.array.gap"),
    ({"count": [3, 0, 1], "gap": [0.1, 0.1, 0.0]}, "count"),
    ({"count": [3, 2, 1], "gap": [0.1, -0.1, 0.0]}, "gap"),
    ({"count": [3, 2, 1], "gap": [0.1, 0.1, 0.0], "mode": "kernel"}, "mode"),
    ({"count": [3, 2, 1], "gap": [0.1, 0.1, 0.0], "pattern": "hex"}, "pattern"),
])
def test_malformed_array_is_refused_in_one_line(arr, field):
    b = _columns()
    b["array"] = arr
    with pytest.raises(SpecError) as e:
        _case3([b])
    msg = str(e.value)
    assert "\n" not in msg and field in msg and "array" in msg


def test_flags_keep_under_a_small_compression():
    # compressed by 1%, the lattice points on the support sphere (r = 3 dx) come inside
    # 2h: a face particle counts up to 75 of 92 (82%, above the 75% rule), and keeps
    # its flag by the hysteresis; computed afresh it would be interior
    p = _cube(8) * 0.99
    body = np.zeros(len(p), np.int64)
    s, i = neighbours.build(p, body, np.ones((1, 1), bool), 2 * H)
    k = {tuple(np.round(q / 0.99, 6)): n for n, q in enumerate(p)}
    face = k[(3.5, 4.5, 7.5)]
    fresh = np.zeros(len(p), np.int64)
    C.surface_flags3(p, body, s, i, 4 * H * H, float(C.full_count(3, H)), fresh)
    assert fresh[face] == 0
    kept, *_ = _normals(_cube(8))
    C.surface_flags3(p, body, s, i, 4 * H * H, float(C.full_count(3, H)), kept)
    assert kept[face] == 1 and kept[k[(0.5, 0.5, 3.5)]] == 2 and kept[k[(3.5, 3.5, 3.5)]] == 0


def test_flags_keep_a_face_pressed_past_the_count_keep():
    # pressed by 13% across its face (z), a face particle counts 79 of 92 (86%), past
    # SURFACE_KEEP, as many as the layer under a face at rest: it keeps its flag because
    # its normal sum still has an open side; the layer under it and the interior, never
    # flagged, stay interior (computed afresh, the face too would be interior)
    p0 = _cube(10)
    body = np.zeros(len(p0), np.int64)
    full = float(C.full_count(3, H))
    rest, *_ = _normals(p0)
    k = {tuple(q): n for n, q in enumerate(p0)}
    face, under, inner = k[(4.5, 4.5, 9.5)], k[(4.5, 4.5, 8.5)], k[(4.5, 4.5, 5.5)]
    assert (rest[face], rest[under], rest[inner]) == (1, 0, 0)
    p = p0 * np.array([1.0, 1.0, 0.87])
    s, i = neighbours.build(p, body, np.ones((1, 1), bool), 2 * H)
    assert np.diff(s)[face] > C.SURFACE_KEEP * full
    kept = rest.copy()
    C.surface_flags3(p, body, s, i, 4 * H * H, full, kept)
    assert (kept[face], kept[under], kept[inner]) == (1, 0, 0)
    assert kept[k[(4.5, 0.5, 9.5)]] == 2  # the edge: by its count, as before
    fresh = np.zeros(len(p), np.int64)
    C.surface_flags3(p, body, s, i, 4 * H * H, full, fresh)
    assert fresh[face] == 0


# ---------------------------------------------------------------- shell indenters
@pytest.mark.parametrize("centre, R", [([16.5, 16.5, 26.5], 10.0), ([0.3, 0.1, 0.2], 5.0), ([25.5, 30.5], 10.0)])
def test_shell_points_lie_on_the_surface_about_one_spacing_apart(centre, R):
    from types import SimpleNamespace

    from scipy.spatial import cKDTree

    c = np.asarray(centre)
    p = geometry.shell_points(SimpleNamespace(centre=centre, radius=R), 1.0, [0.5] * len(c))
    np.testing.assert_allclose(np.linalg.norm(p - c, axis=1), R, atol=1e-9)
    d, _ = cKDTree(p).query(p, k=2)
    # no point twice; every point has a neighbour within sqrt(2) spacings (a patch's
    # lattice projected on a slope of at most 45 degrees)
    assert d[:, 1].min() > 0.05 and d[:, 1].max() <= math.sqrt(2.0)
    # the surface is covered: no point of a fine sampling of it is further than 1.5
    # spacings from a point in 3D, 0.75 in 2D (inside a patch its cells are at most
    # sqrt(2) x sqrt(2) spacings; the largest holes are at the borders of the patches:
    # measured on 400,000 samples 1.26 / 1.23 / 1.35 for R 10 / 5 / 20, 0.66 in 2D)
    rng = np.random.default_rng(1)
    u = rng.normal(size=(20000, len(c)))
    q = c + R * u / np.linalg.norm(u, axis=1)[:, None]
    assert cKDTree(p).query(q)[0].max() < (1.5 if len(c) == 3 else 0.75)
    # the lower cap's points lie over the lattice points of the plane below (offset 0.5)
    low = p[p[:, -1] - c[-1] < -0.8 * R]
    np.testing.assert_allclose(np.mod(low[:, :-1] - 0.5, 1.0) * (np.mod(low[:, :-1] - 0.5, 1.0) < 0.5), 0.0,
                               atol=1e-9)


def test_shell_as_a_cut_out_is_refused_in_one_line():
    b = _box("block", [0, 0, 0], [4, 4, 4])
    b["geometry"]["subtract"] = [{"kind": "shell", "centre": [2, 2, 2], "radius": 1.0}]
    with pytest.raises(SpecError) as e:
        _case3([b])
    msg = str(e.value)
    assert "\n" not in msg and "subtract" in msg and "shell" in msg


def test_shell_on_a_face_carries_the_penalty_sum_of_its_points():
    # a shell cap R 5 held delta = 0.5 past first touch over the top face of a held block:
    # each point over the face sits over one face particle (w = 1, the face normal exact),
    # so the load is sum_i k (R_contact - gap_i) over the points, k = E dx = 1 (hand value:
    # 13 points, 3.6095)
    R, delta = 5.0, 0.5
    shell = {"name": "shell", "geometry": {
        "shape": {"kind": "shell", "centre": [4.5, 4.5, 3.5 - delta + R], "radius": R},
        "subtract": [{"kind": "box", "origin": [-10, -10, 6.0], "size": [30, 30, 20]}]}}
    case = _case3([_box("block", [0, 0, 0], [9, 9, 3]), shell],
                  [{"bodies": ["block", "shell"], "mode": "contact", "R_contact": 1.0, "stiffness": 1.0,
                    "zones": "first"}], steps=1,
                  conditions=[{"name": "shell", "body": "shell", "velocity": [0, 0, 0]},
                              {"name": "block", "body": "block", "velocity": [0, 0, 0]}],
                  output={"frames": 1, "diagnostics_every": 1})
    p = geometry.body_points(case.body("shell").geometry, 1.0, 3)
    pen = np.clip(1.0 - (p[:, 2] - 2.5), 0.0, None)
    assert (pen > 0).sum() == 13
    ds = Simulation(case).run(None).dataset
    assert ds.force_shell_z.values[-1] == pytest.approx(pen.sum(), rel=1e-12)
    assert abs(ds.force_shell_x.values[-1]) < 1e-12 and abs(ds.force_shell_y.values[-1]) < 1e-12


def test_pairs_evaluated_once_equal_both_rows_and_any_thread_count():
    """contact_forces3 evaluates each pair on its upper entry and hands the opposite to
    the other particle: the forces equal the sum over every pair of both particles'
    zones (zone_force3, evaluated here from Python), the total is zero to round-off and
    the result is the same bit for bit on one thread and on all."""
    import numba

    from sphbench import catalogue
    from tests.helpers import tbc_coarse

    sim = Simulation(catalogue.resolve("tbc", "appendix", tbc_coarse(0.3)))
    sim.rebuild()
    diag = np.zeros((60, len(sim.diag_cols)))
    sim.advance(60, np.inf, diag)  # the cap presses and the columns slide on each other
    sim.rebuild()
    st, sc = sim.state, sim.scene
    e = st.extra
    C.turn_normals3(st.x, e["c_flag"], e["c_own"], e["c_own0"], e["c_ref"], e["c_nrm"], e["c_nn"])
    par = e["c_par"]
    C.tangent_frames3(e["c_nrm"], e["c_nn"], e["c_tan"], e["c_box"], par[:, :, C.P_R].max(), par[:, :, C.P_DX].max())
    dt = 0.3
    res = []
    for threads in (1, numba.config.NUMBA_NUM_THREADS):
        numba.set_num_threads(threads)
        acc = np.zeros_like(st.x)
        C.contact_forces3(st.x, st.v, sc.m, dt, acc, e["c_grp"], e["c_nrm"], e["c_tan"], e["c_nn"], e["c_box"],
                          e["c_start"], e["c_mid"], e["c_mir"], e["c_index"], e["c_f"], e["c_par"])
        res.append(acc)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    np.testing.assert_array_equal(res[0], res[1])
    want = np.zeros_like(st.x)
    grp, par = e["c_grp"], e["c_par"]
    start, idx = e["c_start"], e["c_index"]
    for i in range(sc.n):
        for j in idx[start[i]:start[i + 1]]:
            if e["c_nn"][i] > 0 and par[grp[i], grp[j], C.P_ZONES] > 0:
                want[i] -= C.zone_force3(i, j, st.x, st.v, sc.m, e["c_nrm"], e["c_tan"], e["c_nn"],
                                         par[grp[i], grp[j]], dt)[:3]
            if e["c_nn"][j] > 0 and par[grp[j], grp[i], C.P_ZONES] > 0:
                want[i] += C.zone_force3(j, i, st.x, st.v, sc.m, e["c_nrm"], e["c_tan"], e["c_nn"],
                                         par[grp[j], grp[i]], dt)[:3]
    f = sc.m[:, None] * res[0]
    assert np.abs(f).sum() > 0.05 and (np.abs(f[sc.group == 0]) > 0).any()  # in contact, columns too
    np.testing.assert_allclose(f, want, rtol=0, atol=1e-13 * np.abs(want).max())
    assert np.abs(f.sum(0)).max() < 1e-14 * np.abs(f).sum()


def test_own_normals_of_pass_1_equal_the_contact_terms_loop():
    """In 3D with the updated form and the cubic spline, pass 1 forms the own normals (4.1)
    beside its sums (Contact.pass1_pair): on a pressed coarse array, after a step, they
    equal own_normals3's (its own loop over the rows) to round-off, with the same particles
    given a normal and the same given none. The total form keeps the term's own loop."""
    from sphbench import catalogue
    from tests.helpers import tbc_coarse

    sim = Simulation(catalogue.resolve("tbc", "appendix", tbc_coarse(0.3)))
    ct = next(t for t in sim.scene.stack.terms if isinstance(t, C.Contact))
    assert ct.own_in_pass1 and "cn_wt" in sim.scene.stack.source()
    sim.rebuild()
    diag = np.zeros((60, len(sim.diag_cols)))
    sim.advance(60, np.inf, diag)  # the cap presses and the columns slide on each other
    st, e = sim.state, sim.state.extra
    vals = sim.arguments(1, np.inf, None, dt=0.3)
    sim.mod.pass1(*sim.scene.stack.call_args("pass1", vals, e))  # on the pressed state
    fused = e["c_own"].copy()
    ns, ni = sim.nlist
    loop = np.zeros_like(fused)
    C.own_normals3(st.x, e["c_body"], e["c_flag"], ns, ni, sim.scene.h, loop)
    has = np.abs(loop).sum(1) > 0
    assert has.sum() > 100
    np.testing.assert_array_equal(np.abs(fused).sum(1) > 0, has)
    np.testing.assert_allclose(fused, loop, rtol=0, atol=1e-14)
    total = catalogue.resolve("tbc", "total_quadratic", tbc_coarse(0.3))
    assert not next(t for t in Simulation(total).scene.stack.terms if isinstance(t, C.Contact)).own_in_pass1


@pytest.mark.parametrize("dim,hod,warned", [(3, 1.5, False), (3, 2.0, True), (2, 1.7, False), (2, 2.0, True)])
def test_a_contact_with_a_support_wider_than_measured_is_warned_about(dim, hod, warned):
    """The surface rules were measured for h / dx up to 1.5 (3D) and 1.7 (2D): a wider
    support is one warning line naming kernel.h_over_dx; a case without contact is not."""
    from sphbench.catalogue import validate
    from sphbench.scene import support_warnings

    shape = ({"kind": "box", "origin": [0.0] * 3, "size": [4.0] * 3} if dim == 3
             else {"kind": "rectangle", "origin": [0.0] * 2, "size": [4.0] * 2})
    far = dict(shape, origin=[0.0] * (dim - 1) + [10.0])
    spec = {"name": "w", "dimension": dim, "spacing": 1.0, "kernel": {"kind": "cubic_spline", "h_over_dx": hod},
            "bodies": [{"name": "a", "geometry": {"shape": shape}}, {"name": "b", "geometry": {"shape": far}}],
            "interactions": [{"bodies": ["a", "b"], "mode": "contact", "R_contact": 1.0}],
            "time": {"steps": 1}}
    lines = support_warnings(validate(spec, "test"))
    assert (len(lines) == 1 and lines[0].startswith(f"kernel.h_over_dx: {hod:g} is above")) == warned
    assert warned or lines == []
    assert support_warnings(validate({**spec, "interactions": []}, "test")) == []
