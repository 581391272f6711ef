"""Contact between bodies (issue 3): surfaces, normals, zones, penalty and friction
forces, independent bodies, sweeps. Small hand-built scenes; a few steps each."""
import math

import numpy as np
import pytest

from sphbench import neighbours
from sphbench.catalogue import SpecError, validate
from sphbench.integrate import Simulation
from sphbench.kernels import cubic_f
from sphbench.physics import contact as C
from sphbench.scene import build_scene

H = 1.5


pytestmark = pytest.mark.usefixtures("one_thread")


def _lattice_square(n):
    return _strip(n, n)


def _disc(R, closed=False):
    g = np.arange(-R - 2, R + 3, dtype=float)
    X, Y = np.meshgrid(g, g)
    p = np.stack([X.ravel(), Y.ravel()], 1)
    r2 = (p ** 2).sum(1)
    return p[(r2 <= R * R + 1e-9) if closed else (r2 < R * R - 1e-9)]


def _surface(p, exclude=False):
    body = np.zeros(len(p), np.int64)
    s, i = neighbours.build(p, body, np.ones((1, 1), bool), 2 * H + 0.3)
    flag = np.zeros(len(p), np.int64)
    C.surface_flags(p, body, s, i, 4 * H * H, float(C.full_count(2, H)), flag)
    own = np.zeros((len(p), 2))
    nrm = np.zeros((len(p), 2, 2))
    nn = np.zeros(len(p), np.int64)
    C.surface_normals(p, body, flag, s, i, H, exclude, own, nrm, nn)
    return flag, own, nrm, nn


def test_full_count():
    # lattice points with 0 < |k| < 3: the 5 x 5 block around the particle (24);
    # (3, 0) lies on the support edge where W = 0
    assert C.full_count(2, 1.5) == 24
    # 3D: the lattice points with 0 < |k|^2 < 9
    g = np.arange(-3, 4)
    K = np.array(np.meshgrid(g, g, g)).reshape(3, -1).T
    r2 = (K ** 2).sum(1)
    assert C.full_count(3, 1.5) == int(((r2 > 0) & (r2 < 9)).sum())


def test_square_flags_normals_and_corners():
    p = _lattice_square(10)
    flag, own, nrm, nn = _surface(p)
    F = flag.reshape(10, 10)
    # the outer ring is surface; each corner and its two edge neighbours count
    # 8 and 11 of 24 neighbours (<= 50%): corners; the diagonal particle inside a
    # corner counts 15 (62%): surface too (the 75% rule, as the thesis)
    assert (F[2:8, 2:8] == 0).all()
    assert set(F[0, 2:8]) == {1} and set(F[2:8, 0]) == {1}
    for (r, c) in [(0, 0), (0, 1), (1, 0), (9, 9), (0, 9), (9, 0)]:
        assert F[r, c] == 2
    assert F[1, 1] == 1
    exact = {"bottom": (0.0, -1.0), "top": (0.0, 1.0), "left": (-1.0, 0.0), "right": (1.0, 0.0)}
    for k in np.flatnonzero(flag == 1):
        x, y = p[k]
        if 1.0 < x < 9.0 and y < 1.0:
            side = "bottom"
        elif 1.0 < x < 9.0 and y > 9.0:
            side = "top"
        elif 1.0 < y < 9.0 and x < 1.0:
            side = "left"
        elif 1.0 < y < 9.0 and x > 9.0:
            side = "right"
        else:
            continue  # the inner corner diagonal
        assert nn[k] == 1
        np.testing.assert_allclose(nrm[k, 0], exact[side], atol=1e-12)
    # corners carry the two face normals, exactly
    for k in np.flatnonzero(flag == 2):
        x, y = p[k]
        want = {exact["left" if x < 5 else "right"], exact["bottom" if y < 5 else "top"]}
        assert nn[k] == 2
        got = {tuple(np.round(nrm[k, q], 12) + 0.0) for q in range(2)}
        assert got == want


def test_circle_normals_against_radial():
    p = _disc(12)  # the A.7 ball: 437 particles
    assert len(p) == 437
    errs = {}
    for excl in (False, True):
        flag, own, nrm, nn = _surface(p, excl)
        surf = np.flatnonzero(nn > 0)
        radial = p[surf] / np.linalg.norm(p[surf], axis=1)[:, None]
        ang = np.degrees(np.arccos(np.clip((own[surf] * radial).sum(1), -1, 1)))
        errs[excl] = (ang.mean(), ang.max())
        if not excl:
            # a lattice circle's steps turn by about 41 deg: they keep one normal
            assert (nn <= 1).all()
            # every particle on the outer rim is a surface particle
            rim = np.linalg.norm(p, axis=1) > 10.5
            assert (flag[rim] > 0).all()
    # measured on this jagged lattice circle (the exact normal is radial): mean
    # 6.7 deg, largest 11.9 deg with all same-body neighbours in the sum (4.1);
    # leaving the surface neighbours out (the thesis's variant) is worse
    assert errs[False][0] < 7.0 and errs[False][1] < 12.0
    assert errs[True][0] > errs[False][0] and errs[True][1] > errs[False][1]


def _pair_arrays(xa, na_list, xb, va=(0.0, 0.0), vb=(0.0, 0.0), mu=0.0, hat=1.0, k=1.0, R=1.0, stick=0.5, damp=0.0):
    x = np.array([xa, xb], float)
    v = np.array([va, vb], float)
    m = np.ones(2)
    nrm = np.zeros((2, 2, 2))
    nn = np.zeros(2, np.int64)
    for q, n in enumerate(na_list):
        nrm[0, q] = n
    nn[0] = len(na_list)
    par = np.zeros(C.NPAR)
    par[C.P_R], par[C.P_K], par[C.P_MU], par[C.P_STICK], par[C.P_HAT], par[C.P_DX], par[C.P_DAMP] = R, k, mu, stick, hat, 1.0, damp
    return x, v, m, nrm, nn, par


@pytest.mark.parametrize("xb, expect", [
    ((0.3, 0.5), 1.0 * (1.0 - 0.5) * (1 - 0.3)),   # in the zone: k (R - r.n) (1 - |r.t| / dx)
    ((0.0, 0.99), 1.0 * 0.01),                      # in, near the far edge
    ((0.0, 1.01), 0.0),                             # just outside along the normal
    ((1.01, 0.5), 0.0),                             # just outside along the tangent
    ((-0.99, 0.5), 1.0 * 0.5 * 0.01),               # in, at the tangential edge
    ((0.0, -0.5), 1.0 * 1.5),                       # behind the surface, within R: pushed out
    ((0.0, -1.2), 0.0),                             # behind the surface, beyond R: not in contact
])
def test_zone_detection_hand_placed(xb, expect):
    x, v, m, nrm, nn, par = _pair_arrays((0.0, 0.0), [(0.0, 1.0)], xb)
    fx, fy, fn = C.zone_force(0, 1, x, v, m, nrm, nn, par, 0.1)
    assert fn == pytest.approx(expect, abs=1e-15)
    assert fx == pytest.approx(0.0, abs=1e-15) and fy == pytest.approx(expect, abs=1e-15)


def test_zone_uniform_weight_and_rotated_zone():
    # uniform zone (the thesis's): no tangential weight
    x, v, m, nrm, nn, par = _pair_arrays((0.0, 0.0), [(0.0, 1.0)], (0.7, 0.4), hat=0.0)
    assert C.zone_force(0, 1, x, v, m, nrm, nn, par, 0.1)[2] == pytest.approx(0.6)
    # the zone turns with the normal: normal at 45 deg, b at r.n = 0.5, r.t = 0.8
    n = (math.sqrt(0.5), math.sqrt(0.5))
    t = (-n[1], n[0])
    xb = (0.5 * n[0] + 0.8 * t[0], 0.5 * n[1] + 0.8 * t[1])
    x, v, m, nrm, nn, par = _pair_arrays((0.0, 0.0), [n], xb)
    fx, fy, fn = C.zone_force(0, 1, x, v, m, nrm, nn, par, 0.1)
    assert fn == pytest.approx(0.5 * 0.2)
    assert (fx, fy) == pytest.approx((fn * n[0], fn * n[1]))
    # a point inside the turned zone but outside the axis-aligned one
    # r = 0.2 n + 0.9 t = (-0.49, 0.78): r.n = 0.2, r.t = 0.9 in the turned zone
    xb = (0.2 * n[0] + 0.9 * t[0], 0.2 * n[1] + 0.9 * t[1])
    assert abs(xb[1]) < 1.0 and abs(xb[0]) < 1.0  # (also inside the square: use another)
    xb = (0.9 * n[0] + 0.9 * t[0], 0.9 * n[1] + 0.9 * t[1])  # (0, 1.27): outside r.n < 1 upright
    x, v, m, nrm, nn, par = _pair_arrays((0.0, 0.0), [n], xb)
    assert C.zone_force(0, 1, x, v, m, nrm, nn, par, 0.1)[2] > 0.0
    x, v, m, nrm, nn, par = _pair_arrays((0.0, 0.0), [(0.0, 1.0)], xb)
    assert C.zone_force(0, 1, x, v, m, nrm, nn, par, 0.1)[2] == 0.0


def test_corner_two_normals_least_penetration():
    # a corner with normals -x and -y; b below the bottom face near the corner
    x, v, m, nrm, nn, par = _pair_arrays((0.0, 0.0), [(-1.0, 0.0), (0.0, -1.0)], (0.2, -0.9))
    fx, fy, fn = C.zone_force(0, 1, x, v, m, nrm, nn, par, 0.1)
    # along -y r.n = 0.9 (penetration 0.1), along -x r.n = -0.2 (1.2): the face
    # b is most outside of is the bottom one
    assert fn == pytest.approx(0.1 * (1 - 0.2))
    assert fx == pytest.approx(0.0, abs=1e-15) and fy == pytest.approx(-fn)
    # outside one of the two zones -> no contact at all
    x, v, m, nrm, nn, par = _pair_arrays((0.0, 0.0), [(-1.0, 0.0), (0.0, -1.0)], (1.1, -0.5))
    assert C.zone_force(0, 1, x, v, m, nrm, nn, par, 0.1)[2] == 0.0


def test_friction_direction_cap_and_damping():
    dt = 0.1
    # fast slip along +x: Coulomb, mu F_n against the slip
    x, v, m, nrm, nn, par = _pair_arrays((0.0, 0.0), [(0.0, 1.0)], (0.0, 0.5), vb=(1.0, 0.0), mu=0.4)
    fx, fy, fn = C.zone_force(0, 1, x, v, m, nrm, nn, par, dt)
    assert fn == pytest.approx(0.5)
    assert fx == pytest.approx(-0.4 * 0.5) and fy == pytest.approx(0.5)
    # slow slip: the friction removes stick_fraction of the slip per step at most:
    # cap = 0.5 * m_ab |v_t| / dt = 0.5 * 0.5 * 1e-3 / 0.1 = 2.5e-3 < mu F_n = 0.2
    x, v, m, nrm, nn, par = _pair_arrays((0.0, 0.0), [(0.0, 1.0)], (0.0, 0.5), vb=(-1e-3, 0.0), mu=0.4)
    fx, fy, fn = C.zone_force(0, 1, x, v, m, nrm, nn, par, dt)
    assert fx == pytest.approx(2.5e-3)
    # normal velocity is not slip; damping adds -2 zeta sqrt(k m_ab) v_n (approaching)
    x, v, m, nrm, nn, par = _pair_arrays((0.0, 0.0), [(0.0, 1.0)], (0.0, 0.5), vb=(0.0, -0.1), mu=0.4, damp=0.5)
    fx, fy, fn = C.zone_force(0, 1, x, v, m, nrm, nn, par, dt)
    assert fx == 0.0
    assert fn == pytest.approx(0.5 + 2 * 0.5 * math.sqrt(0.5) * 0.1)
    # separating fast: the dashpot would pull -> no force
    x, v, m, nrm, nn, par = _pair_arrays((0.0, 0.0), [(0.0, 1.0)], (0.0, 0.9), vb=(0.0, 1.0), damp=1.0)
    assert C.zone_force(0, 1, x, v, m, nrm, nn, par, dt) == (0.0, 0.0, 0.0)


# ---------------------------------------------------------------- scenes
def _two_body(extra_bodies, interactions, physics=None, steps=20, dt=None, **kw):
    d = {"name": "t", "bodies": extra_bodies, "interactions": interactions,
         "physics": physics if physics is not None else {}, "time": {"steps": steps, **({"dt": dt} if dt else {})},
         "output": {"frames": 2}}
    d.update(kw)
    return validate(d, "test")


def _disc_body(name, centre, R, velocity=None, closed=True):
    b = {"name": name, "geometry": {"lattice_offset": [0.0, 0.0],
                                    "shape": {"kind": "disc", "centre": centre, "radius": R, "closed": closed}}}
    if velocity:
        b["velocity"] = velocity
    return b


def _rect(name, origin, size, velocity=None, motion="free"):
    b = {"name": name, "motion": motion, "geometry": {"shape": {"kind": "rectangle", "origin": origin, "size": size}}}
    if velocity:
        b["velocity"] = velocity
    return b


def test_no_contact_code_without_contact_pairs():
    kernel = _two_body([_rect("a", [0, 0], [4, 4]), _rect("b", [6, 0], [4, 4])], [{"bodies": ["a", "b"], "mode": "none"}])
    sc = build_scene(kernel)
    assert all(t.name != "contact" for t in sc.stack.terms)
    assert "contact" not in sc.stack.source()
    with_contact = _two_body([_rect("a", [0, 0], [4, 4]), _rect("b", [6, 0], [4, 4])], [{"bodies": ["a", "b"], "mode": "contact"}])
    sc = build_scene(with_contact)
    assert [t.name for t in sc.stack.terms if t.name == "contact"] == ["contact"]
    assert "contact_step(" in sc.stack.source()


def test_contact_spec_validation():
    three = _two_body([_rect("a", [0, 0, 0], [4, 4, 4]), _rect("b", [6, 0, 0], [4, 4, 4])],
                      [{"bodies": ["a", "b"], "mode": "contact"}], dimension=3)  # 3D contact: tests/test_contact3d.py
    assert three.interactions[0].mode == "contact"
    with pytest.raises(SpecError, match="needs two different bodies"):
        _two_body([_rect("a", [0, 0], [4, 4])], [{"bodies": ["a", "a"], "mode": "contact"}])
    with pytest.raises(SpecError, match="stick_fraction: .*finite"):
        _two_body([_rect("a", [0, 0], [4, 4]), _rect("b", [6, 0], [4, 4])],
                  [{"bodies": ["a", "b"], "mode": "contact", "stick_fraction": math.inf}])
    with pytest.raises(SpecError, match="mu"):
        _two_body([_rect("a", [0, 0], [4, 4]), _rect("b", [6, 0], [4, 4])],
                  [{"bodies": ["a", "b"], "mode": "contact", "mu": -0.1}])


def _colliding_discs(mu, steps=60):
    # two free discs meeting off-centre (so the friction acts), one of them at rest
    return _two_body([_disc_body("a", [0.0, 0.0], 4.0, [0.05, 0.0]), _disc_body("b", [10.0, 3.0], 4.0)],
                     [{"bodies": ["a", "b"], "mode": "contact", "mu": mu}],
                     physics={"viscosity": {"alpha": 1.0}}, steps=steps)


def test_pair_forces_sum_to_zero_and_do_not_depend_on_threads():
    import numba

    case = _colliding_discs(0.5)
    sim = Simulation(case)
    sim.rebuild()
    st, sc = sim.state, sim.scene
    # move b into a's reach, with a sliding velocity
    b = sc.body == 1
    st.x[b, 0] -= 2.2
    st.x[b, 1] -= 1.0
    st.v[b] = [-0.03, 0.02]
    sim.rebuild()
    e = st.extra
    C.surface_normals(st.x, e["c_body"], e["c_flag"], sim.nlist[0], sim.nlist[1], sc.h, C.EXCLUDE_SURFACE,
                      e["c_own"], e["c_nrm"], e["c_nn"])
    res = []
    for threads in (1, numba.config.NUMBA_NUM_THREADS):
        numba.set_num_threads(threads)
        acc = np.zeros_like(st.x)
        C.contact_forces(st.x, st.v, sc.m, 0.2, acc, e["c_body"], e["c_flag"], e["c_nrm"], e["c_nn"],
                         e["c_start"], e["c_index"], e["c_par"])
        res.append(acc)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    f = sc.m[:, None] * res[0]
    assert np.abs(f).sum() > 0.1  # they are in contact
    # the pair forces are bit-for-bit opposite, so the sum is zero up to the
    # round-off of adding the per-particle totals
    assert np.abs(f.sum(0)).max() < 1e-15 * np.abs(f).sum()
    np.testing.assert_array_equal(res[0], res[1])
    # each body feels the opposite of the other
    np.testing.assert_allclose(f[b].sum(0), -f[~b].sum(0), rtol=1e-13)


def test_momentum_of_a_free_two_body_contact():
    res = Simulation(_colliding_discs(0.5, steps=400)).run(None)
    ds = res.dataset
    assert res.status == "complete"
    p0 = np.hypot(ds.momentum_x.values[0], ds.momentum_y.values[0])
    drift = np.hypot(ds.momentum_x.values - ds.momentum_x.values[0], ds.momentum_y.values - ds.momentum_y.values[0])
    # the discs did meet: b was set moving
    v = ds.velocity.values[-1]
    b = ds.body.values == 1
    assert np.linalg.norm(v[b].mean(0)) > 0.1 * 0.05
    assert drift.max() / p0 < 1e-10


def test_independent_bodies_do_not_interact():
    a = _disc_body("a", [0.0, 0.0], 3.0, [0.1, 0.0])
    b = _disc_body("b", [5.0, 0.5], 3.0, [-0.1, 0.0])
    both = _two_body([a, b], [{"bodies": ["a", "b"], "mode": "none"}], physics={"viscosity": {"alpha": 1.0}},
                     steps=300, dt=0.2)
    alone = _two_body([a], [], physics={"viscosity": {"alpha": 1.0}}, steps=300, dt=0.2)
    x2 = Simulation(both).run(None).dataset.position.values[-1]
    x1 = Simulation(alone).run(None).dataset.position.values[-1]
    na = len(x1)
    # the discs have passed through each other (they overlapped on the way)
    assert x2[:na, 0].mean() > x2[na:, 0].mean()
    # a moves exactly as it does alone (the neighbour order may differ: round-off)
    np.testing.assert_allclose(x2[:na], x1, rtol=0, atol=1e-12)


def test_frictionless_block_keeps_its_tangential_speed():
    case = _two_body([_rect("floor", [0.0, 0.0], [40.0, 3.0], motion="fixed"),
                      _rect("block", [3.0, 3.0], [10.0, 3.0], [0.05, 0.0])],
                     [{"bodies": ["floor", "block"], "mode": "contact", "mu": 0.0}],
                     physics={"viscosity": {"alpha": 1.0}, "body_force": [0.0, -0.001]}, steps=600)
    ds = Simulation(case).run(None).dataset
    M = ds.mass.values[ds.body.values == 1].sum()
    vx = ds.momentum_x.values / M
    N = -ds.force_floor_y.values
    # the block rests on the floor (the contact carries its weight on average)...
    assert N[300:].mean() == pytest.approx(M * 0.001, rel=0.05)
    # ... and slides on at its initial speed (no tangential force at mu = 0)
    assert np.abs(vx / 0.05 - 1.0).max() < 1e-4
    # with friction it slows down: mu g = 0.0004 over 200 time units
    case2 = _two_body([_rect("floor", [0.0, 0.0], [40.0, 3.0], motion="fixed"),
                       _rect("block", [3.0, 3.0], [10.0, 3.0], [0.05, 0.0])],
                      [{"bodies": ["floor", "block"], "mode": "contact", "mu": 0.4}],
                      physics={"viscosity": {"alpha": 1.0}, "body_force": [0.0, -0.001]}, steps=600)
    ds2 = Simulation(case2).run(None).dataset
    vx2 = ds2.momentum_x.values / M
    t2 = ds2.time_of_step.values
    sel = (vx2 < 0.9 * 0.05) & (vx2 > 0.1 * 0.05)
    slope = np.polyfit(t2[sel], vx2[sel], 1)[0]
    assert -slope / (0.4 * 0.001) == pytest.approx(1.0, abs=0.15)


# ---------------------------------------------------------------- sweeps
def test_sweep_expansion_and_validation(tmp_path, monkeypatch):
    from sphbench import sweep

    raw, pts = sweep.expand("friction")
    names = [p.name for p in pts]
    assert len(pts) == 16 and names[-2:] == ["kernel_only", "no_interaction"]
    mus = sorted({p.case.interactions[0].mu for p in pts if p.case.variant == "appendix"})
    assert mus == [0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2]
    assert {p.case.variant for p in pts} == {"appendix", "long_slide", "kernel_only", "no_interaction"}
    assert [p for p in pts if p.name == "kernel_only"][0].case.interactions[0].mode == "kernel"
    assert [p for p in pts if p.name == "no_interaction"][0].case.interactions[0].mode == "none"
    raw, pts = sweep.expand("sliding_block")
    assert [p.case.interactions[0].mu for p in pts[:5]] == [0.1, 0.2, 0.4, 0.6, 0.8]
    assert {p.name for p in pts[5:]} == {"pure_coulomb", "uniform_zone", "soft", "stiff", "stiff3", "tall_block", "both_zones"}
    # a bad point stops the whole sweep before anything runs, naming the point
    (tmp_path / "bad.toml").write_text('case = "sliding_block"\n[grid]\n"interactions.0.mu" = [0.2, -1.0]\n')
    monkeypatch.setattr(sweep, "SWEEPS", tmp_path)
    with pytest.raises(SpecError, match=r"point mu=-1.0: .*mu"):
        sweep.expand("bad")
    (tmp_path / "bad2.toml").write_text('case = "friction"\n[[points]]\nname = "x"\nvariant = "nope"\n')
    with pytest.raises(SpecError, match="point x: .*unknown variant 'nope'"):
        sweep.expand("bad2")


def test_zone_owners():
    # auto: a fixed body's zones only when the other body is free; both otherwise
    def owners(bodies, **it):
        case = _two_body(bodies, [{"bodies": ["a", "b"], "mode": "contact", **it}])
        cmask, par, reach = C.parameters(case)
        assert cmask[0, 1] and cmask[1, 0] and not cmask[0, 0]
        assert reach == pytest.approx(math.hypot(1.0, 1.0))
        return par[0, 1, C.P_ZONES], par[1, 0, C.P_ZONES]

    fixed_free = [_rect("a", [0, 0], [4, 4], motion="fixed"), _rect("b", [6, 0], [4, 4])]
    free_fixed = [_rect("a", [0, 0], [4, 4]), _rect("b", [6, 0], [4, 4], motion="fixed")]
    free_free = [_rect("a", [0, 0], [4, 4]), _rect("b", [6, 0], [4, 4])]
    assert owners(fixed_free) == (1.0, 0.0)
    assert owners(free_fixed) == (0.0, 1.0)
    assert owners(free_free) == (1.0, 1.0)
    assert owners(fixed_free, zones="both") == (1.0, 1.0)
    assert owners(free_free, zones="second") == (0.0, 1.0)


def _strip(w, n=12):
    """A lattice strip w particles across and n high (cell centres)."""
    X, Y = np.meshgrid(np.arange(w) + 0.5, np.arange(n) + 0.5)
    return np.stack([X.ravel(), Y.ravel()], 1)


@pytest.mark.parametrize("w", [2, 3, 4])
def test_normals_of_a_body_two_to_four_particles_across(w):
    """On a strip this thin the corners' neighbours are corners too, and the other side's
    face particles are within reach: the two normals turned furthest were the two sides,
    180 degrees apart (w 3 and 4: the top particles carried +x and -x, no +y), or one
    diagonal (w 2). Now each top and bottom corner carries its two faces' normals exactly,
    no particle two normals more than CORNER_MAX_ANGLE apart, and every top-row particle
    a normal within 6 degrees of +y (measured: 0 in the corners, 5.3 beside them)."""
    p = _strip(w)
    flag, own, nrm, nn = _surface(p)
    for (cx, cy), want in {(0.5, 0.5): {(-1.0, 0.0), (0.0, -1.0)}, (w - 0.5, 0.5): {(1.0, 0.0), (0.0, -1.0)},
                           (0.5, 11.5): {(-1.0, 0.0), (0.0, 1.0)}, (w - 0.5, 11.5): {(1.0, 0.0), (0.0, 1.0)}}.items():
        k = int(np.flatnonzero((p[:, 0] == cx) & (p[:, 1] == cy))[0])
        assert nn[k] == 2
        assert {tuple(np.round(nrm[k, q], 12) + 0.0) for q in range(2)} == want
    two = np.flatnonzero(nn == 2)
    assert (np.einsum("ij,ij->i", nrm[two, 0], nrm[two, 1]) > math.cos(C.CORNER_MAX_ANGLE)).all()
    top = np.flatnonzero(p[:, 1] == 11.5)
    up = np.array([nrm[k, :nn[k], 1].max() for k in top])
    assert (up > math.cos(math.radians(6.0))).all()


def test_strip_three_across_pressed_by_a_punch_stays_upright():
    """A strip 3 x 12 held at its two bottom rows, pressed by a flat punch over its whole
    top (the strip's zones, as A.15's columns carry theirs). With the side normals on its
    top particles (before) the punch's first touch pushed the top sideways with the full
    penalty and threw it over (measured under a punch 17 wide: its top 7 spacings to the side by
    t = 300). Now the load is
    along the punch's motion, and the strip's top row stays above its base, pressed alike on
    both sides (the corners 0.027 lower than the middle, measured)."""
    strip = {"name": "strip", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0], "size": [3, 12]}}}
    punch = {"name": "punch", "geometry": {"shape": {"kind": "rectangle", "origin": [-2, 13], "size": [7, 2]}}}
    case = _two_body([strip, punch], [{"bodies": ["strip", "punch"], "mode": "contact", "R_contact": 1.0,
                                       "stiffness": 1.0, "zones": "first"}],
                     physics={"viscosity": {"alpha": 1.0}, "xsph": {"eps": 0.5},
                              "artificial_stress": {"n": 6, "eps": 0.3, "pairs": "all"}},
                     conditions=[{"name": "push", "body": "punch", "velocity": [0.0, -0.005]},
                                 {"name": "base", "body": "strip", "velocity": [0.0, 0.0],
                                  "select": {"kind": "box", "lo": [-1e9, -1.0], "hi": [1e9, 2.0]}}],
                     time={"t_end": 400.0}, output={"frames": 4, "diagnostics_every": 5})
    res = Simulation(case).run(None)
    assert res.status == "complete"
    ds = res.dataset
    P, Px = ds.force_push_y.values, ds.force_push_x.values
    assert P[-1] > 0.1  # pressed by 0.92 at the end (the punch 2 down from 2 above)
    assert np.abs(Px).max() < 1e-9 * np.abs(P).max()  # the load is along the punch's motion
    x0, x = ds.position.values[0], ds.position.values[-1]
    s = ds.body.values == 0
    top = s & (x0[:, 1] == 11.5)
    assert np.abs(x[top, 0] - x0[top, 0]).max() < 0.2
    assert np.ptp(x[top, 1]) < 0.05
    xs, ys = x[top][np.argsort(x0[top, 0])].T
    assert abs(xs[0] + xs[2] - 3.0) < 1e-9 and abs(xs[1] - 1.5) < 1e-9 and abs(ys[0] - ys[2]) < 1e-9  # symmetric


def test_a_strip_one_particle_across_is_warned_that_it_carries_no_zones():
    """2D: a strip one particle wide in contact carries zones only at its ends (its normal sum
    cancels along it), which the build says in one line; a strip two wide, none; and a body
    whose zones no contact uses (the punch, zones = "first") is not warned about."""
    from sphbench.scene import build_scene, zoneless_warnings

    for w, expect in ((1.0, 1), (2.0, 0)):
        strip = {"name": "strip", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0], "size": [w, 12]}}}
        punch = {"name": "punch", "geometry": {"shape": {"kind": "rectangle", "origin": [-2, 13], "size": [1, 2]}}}
        case = _two_body([strip, punch], [{"bodies": ["strip", "punch"], "mode": "contact", "zones": "first"}])
        sc = build_scene(case)
        lines = zoneless_warnings(case, sc.x, sc.body, sc.group)
        assert len(lines) == expect and all(ln.startswith("bodies.strip: ") for ln in lines)
