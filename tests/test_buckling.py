"""Buckling struts (issue 6): Euler loads and periods, mode shapes and the shaped
imperfection, the critical-load rule on synthetic curves, the force condition and
damping on a few particles, and the catalogue/sweep files. Hand arithmetic in the
comments."""
import math
import tomllib

import numpy as np
import pytest

from sphbench import geometry
from sphbench.catalogue import CATALOGUE, resolve, resolve_raw, spec_toml, validate
from sphbench.integrate import Simulation
from sphbench import authoring as A
from sphbench.report import buckling_analysis as B
from sphbench.spec import Bow, ForceCondition, VelocityCondition
from sphbench.sweep import expand


# ---------------------------------------------------------------- Euler loads and periods
def test_euler_load_hand():
    # L = 80, t = 4, E = 1, nu = 0.3: E' = 1/0.91 = 1.0989011, I = 64/12 = 5.3333333
    # fixed-free: pi^2/4 * 1.0989011 * 5.3333333 / 6400 = 2.4674011 * 5.8608059 / 6400 = 0.0022595248
    assert A.euler_load(80, 4, 1.0, 0.3, "fixed-free") == pytest.approx(0.0022595248, rel=1e-7)
    # fixed-fixed is 16 times that: 0.036152397
    assert A.euler_load(80, 4, 1.0, 0.3, "fixed-fixed") == pytest.approx(0.036152397, rel=1e-7)
    # L = 42 fixed-free: 14.460959 / (4 * 1764) ... = 2.4674011 * 5.8608059 / 1764 = 0.0081978225
    assert A.euler_load(42, 4, 1.0, 0.3, "fixed_free") == pytest.approx(0.0081978225, rel=1e-7)


def test_lateral_period_hand():
    # omega = (1.8751041)^2 sqrt(E' I / (rho A L^4)) = 3.5160153 * sqrt(5.8608059 / 4) / 6400
    #       = 3.5160153 * 1.2104551 / 6400 = 6.649960e-4  ->  T1 = 2 pi / omega = 9448.45
    assert A.lateral_period(80, 4, 1.0, 0.3, 1.0, "fixed-free") == pytest.approx(9448.45, rel=1e-5)
    # clamped-clamped, beta L = 4.7300407: (4.7300407 / 1.8751041)^2 = 6.3631 times faster
    ratio = A.lateral_period(80, 4, 1.0, 0.3, 1.0, "fixed-free") / A.lateral_period(80, 4, 1.0, 0.3, 1.0, "fixed-fixed")
    assert ratio == pytest.approx((4.7300407 / 1.8751041) ** 2, rel=1e-6)
    # T1 scales with L^2
    assert A.lateral_period(40, 4, 1, 0.3, 1, "fixed-free") == pytest.approx(9448.45 / 4, rel=1e-5)


def test_loading_ramp():
    ld = A.loading(80, "fixed-free", periods=20)
    # the force reaches P_E after 20 periods and the run ends there: 20 * 9448.45 = 188969
    assert ld["force"] == pytest.approx(0.0022595248, rel=1e-7)
    assert ld["ramp_time"] == pytest.approx(188969.0, rel=1e-5)
    assert ld["t_end"] == ld["ramp_time"]
    half = A.loading(80, "fixed-free", periods=20, stop=0.5)
    assert half["force"] == pytest.approx(0.5 * ld["force"]) and half["t_end"] == pytest.approx(0.5 * ld["t_end"])


# ---------------------------------------------------------------- shapes
def test_bow_displacement_hand():
    pts = np.array([[0.5, 1.0], [0.5, 3.0], [0.5, 3.0 + 80 * 2 / 3], [0.5, 83.0], [0.5, 23.0]])
    cf = Bow(shape="clamped_free", amplitude=0.004, start=3.0, length=80.0)
    u = geometry.bow_displacement(cf, pts)
    # below the clamp face 0; at the face 0; xi = 2/3: 1 - cos(pi/3) = 0.5; xi = 1: 1
    np.testing.assert_allclose(u[:4, 0], [0.0, 0.0, 0.002, 0.004], atol=1e-15)
    assert np.all(u[:, 1] == 0.0)
    cc = Bow(shape="clamped_clamped", amplitude=0.004, start=3.0, length=80.0)
    u = geometry.bow_displacement(cc, pts)
    # xi = 20/80 = 1/4: (1 - cos(pi/2))/2 = 0.5; ends 0; xi = 1: 0
    np.testing.assert_allclose(u[[0, 1, 3, 4], 0], [0.0, 0.0, 0.0, 0.002], atol=1e-15)


def test_bow_in_the_case():
    case = resolve("buckling")
    x = geometry.body_points(case.body("strut").geometry.model_copy(update={"jitter": 0.0}), 1.0, 2)
    ref = geometry.body_points(case.body("strut").geometry.model_copy(update={"jitter": 0.0, "bow": None}), 1.0, 2)
    top = ref[:, 1] > 82.9
    # the top rows sit beyond xi = 1 (s = 80.5 ... 82.5): bowed by about 0.004 * (1 - cos(pi s / 160))
    s = ref[top, 1] - 3.0
    np.testing.assert_allclose(x[top, 0] - ref[top, 0], 0.004 * (1 - np.cos(np.pi * s / 160)), atol=1e-15)


def _fake_strut(end, L=40.0, t=4.0, frames=(0.0, 0.02, 0.05), extra=None):
    """Centre-line positions of a strut whose rows follow amplitude * phi(s) (+ extra(s))."""
    st = {"t": t, "L": L, "c": 3.0, "spacing": 1.0, "end": end, "origin": [0.0, 0.0]}
    s = np.arange(-2.5, L + 3.0, 1.0)
    phi = np.where(s > 0, B.an.mode_shape(np.clip(s, 0, L if end == "fixed-fixed" else 2 * L), L, end), 0.0)
    if end == "fixed-fixed":
        phi = np.where(s < L, phi, 0.0)
    pos0 = np.stack([np.full_like(s, 2.0), s + 3.0], 1)
    pos = np.repeat(pos0[None], len(frames), 0)
    for k, a in enumerate(frames):
        pos[k, :, 0] += a * t * phi + (extra(s) * a if extra else 0.0)
    return st, s, pos, pos0


@pytest.mark.parametrize("end", ["fixed-free", "fixed-fixed"])
def test_modal_amplitude_and_mode_shape(end):
    st, s, pos, pos0 = _fake_strut(end, frames=(0.0, 0.02, 0.06))
    a = B.modal_amplitude(st, s, pos, pos0)
    np.testing.assert_allclose(a, [0.0, 0.08, 0.24], rtol=1e-12, atol=1e-15)
    ms = B.mode_shape_at(st, s, pos, pos0, 0.05)
    # the Euler mode itself: amplitude 5% of t = 0.2 (read between the rows at the tip /
    # mid-span), reached about 3/4 of the way from the frame at 2% to the one at 6%;
    # the shape error is zero
    assert ms["amplitude"] == pytest.approx(0.2, rel=1e-12) and ms["rms_error"] < 1e-12
    assert ms["frame"] == pytest.approx(1.75, rel=2e-3)
    # 1% of t = 0.04 falls half way between the frames at 0 and 2% of t
    ms = B.mode_shape_at(st, s, pos, pos0, 0.01)
    assert ms["amplitude"] == pytest.approx(0.04, rel=1e-12) and ms["frame"] == pytest.approx(0.5, rel=2e-3)


def test_modal_amplitude_ignores_antisymmetric_part():
    # fixed-fixed rows are symmetric about L/2: sin(2 pi s / L) has no component on phi
    L = 40.0
    st, s, pos, pos0 = _fake_strut("fixed-fixed", L=L, frames=(0.0, 0.02, 0.06),
                                   extra=lambda s: np.where((s > 0) & (s < L), np.sin(2 * np.pi * s / L), 0))
    np.testing.assert_allclose(B.modal_amplitude(st, s, pos, pos0), [0.0, 0.08, 0.24], atol=1e-12)
    # ... while the mode-shape error sees it: frame k is a_k (t phi + sin), so the fitted
    # amplitude is a t and the error RMS(sin) / t over the rows, whatever the frame
    ms = B.mode_shape_at(st, s, pos, pos0, 0.05)
    free = (s > 0) & (s < L)
    expect = np.sqrt(np.mean(np.sin(2 * np.pi * s[free] / L) ** 2)) / 4.0
    assert ms["rms_error"] == pytest.approx(expect, rel=1e-9)


# ---------------------------------------------------------------- the critical-load rule
def _curve(Pcr=2.0, d0=0.004, lag_from=None, n=400):
    P = np.linspace(0.0, 1.3 * Pcr, n)
    p = P / Pcr
    pe = p.copy()
    if lag_from is not None:  # the strut lags its static path beyond lag_from * P_cr
        pe = np.where(p > lag_from, p - 0.15 * (p - lag_from), p)
    d = np.where(pe < 0.999, d0 * pe / np.maximum(1 - pe, 1e-9), 0.0)
    # past the static curve: a steep growth that a real strut shows (never fitted)
    d = np.where(pe >= 0.999, d0 * 999 * np.exp(30 * (pe - 0.999)), d)
    return P, d


def test_rule_exact_southwell_curve():
    P, d = _curve()
    r = B.critical_load(P, d, t=4.0)
    assert r["P_cr"] == pytest.approx(2.0, rel=1e-9)
    assert r["delta0"] == pytest.approx(0.004, rel=1e-7)
    # the fit used only loads between 0.2 and 0.7 P_cr
    assert P[r["selected"]].min() >= 0.4 - 1e-12 and P[r["selected"]].max() <= 1.4 + 1e-12


def test_rule_is_not_fooled_by_a_lagging_curve():
    # the curve follows its static path up to 0.75 P_cr, then lags (as a strut loaded at
    # a finite rate does near P_cr): a Southwell fit on 2%-50% t lateral sees the lag and
    # reads P_cr too high; the load-window rule keeps to the static part
    P, d = _curve(lag_from=0.75)
    r = B.critical_load(P, d, t=4.0)
    assert r["P_cr_seed"] > 1.02 * 2.0
    assert r["P_cr"] == pytest.approx(2.0, rel=1e-6)
    assert r["iterations"] >= 2


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_rule_with_noise(seed):
    P, d = _curve()
    rng = np.random.default_rng(seed)
    d = d * (1 + 0.01 * rng.standard_normal(d.shape))
    assert B.critical_load(P, d, t=4.0)["P_cr"] == pytest.approx(2.0, rel=0.03)


def test_rule_without_buckling_is_nan():
    P = np.linspace(0, 1.0, 100)
    r = B.critical_load(P, 1e-6 * P, t=4.0)  # never reaches 2% of t: no seed, no P_cr
    assert math.isnan(r["P_cr"]) and r["n_fit"] == 0


# ---------------------------------------------------------------- force condition and damping
def _block(conditions, physics=None, n=3, steps=20, dt=0.05, **kw):
    return validate({
        "name": "blk", "bodies": [{"name": "b", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0], "size": [n, n]}},
                                   **kw}],
        "conditions": conditions, "physics": physics if physics is not None else {"viscosity": None},
        "time": {"steps": steps, "dt": dt}, "output": {"frames": 1}}, "test")


def test_force_condition_momentum_hand():
    # F(t) = [0, -2] min(t / 0.5, 1) on the whole 3 x 3 block; internal forces cancel in
    # the momentum sum, so after n steps of dt (force taken at each step's start time
    # t_k = k dt): p_y = -2 sum_k min(k dt / 0.5, 1) dt
    #   n = 20, dt = 0.05: k = 0..9 ramp (sum k = 45 -> 45 * 0.1 = 4.5), k = 10..19 full (10)
    #   p_y = -2 * 0.05 * (4.5 + 10) = -1.45
    c = _block([{"kind": "force", "name": "load", "body": "b", "force": [0.0, -2.0], "ramp_time": 0.5}])
    res = Simulation(c).run(None)
    ds = res.dataset
    assert ds["momentum_y"].values[-1] == pytest.approx(-1.45, rel=1e-12)
    assert abs(ds["momentum_x"].values[-1]) < 1e-15
    # the recorded force is the internal one on the loaded particles: here the whole
    # body, so it sums to zero
    assert np.max(np.abs(ds["force_load_y"].values)) < 1e-12
    # every particle carries an equal share: 2/9 each, accelerations 2/9 / m (m = 1)
    np.testing.assert_allclose(res.dataset.velocity.values[-1][:, 1], -1.45 / 9, rtol=1e-9)


def test_force_condition_respects_prescribed_components():
    c = _block([{"name": "hold", "body": "b", "velocity": [0.0, "free"]},
                {"kind": "force", "name": "load", "body": "b", "force": [1.0, -1.0]}])
    v = Simulation(c).run(None).dataset.velocity.values[-1]
    assert np.all(v[:, 0] == 0.0)  # x held: the force's x part does nothing
    # y free: constant force -1 over 9 particles for 20 steps of 0.05 -> v = -1/9
    np.testing.assert_allclose(v[:, 1], -1.0 / 9.0, rtol=1e-9)


def test_force_condition_overlap_must_share_ramp():
    c = _block([{"kind": "force", "body": "b", "force": [0.0, 1.0], "ramp_time": 1.0},
                {"kind": "force", "body": "b", "force": [0.0, 1.0], "ramp_time": 2.0}])
    with pytest.raises(ValueError, match="ramp_time"):
        Simulation(c)


def test_damping_hand():
    # uniform translation: no strain, no stress, so only the damping acts:
    # v_n = v_0 (1 - c dt)^n = 0.1 * (1 - 0.02 * 0.05)^20 = 0.1 * 0.999^20 = 0.0980189
    c = _block([], physics={"viscosity": None, "damping": {"rate": 0.02}}, velocity=[0.1, 0.0])
    v = Simulation(c).run(None).dataset.velocity.values[-1]
    np.testing.assert_allclose(v[:, 0], 0.1 * 0.999**20, rtol=1e-12)
    assert 0.1 * 0.999**20 == pytest.approx(0.0980189, rel=1e-6)


def test_free_component_round_trips_through_toml():
    vc = VelocityCondition(body="b", velocity=[0.0, "free"])
    assert vc.velocity == [0.0, None]
    case = resolve("buckling")
    assert case.conditions[1].velocity == [None, None]
    again = resolve_raw(tomllib.loads(spec_toml(case)), "round-trip")
    assert again == case
    assert isinstance(again.conditions[2], ForceCondition)


def test_force_condition_spec_errors():
    with pytest.raises(Exception, match="force"):
        _block([{"kind": "force", "body": "b", "force": [0.0, 1.0, 2.0]}])
    with pytest.raises(Exception, match="ramp_time"):
        _block([{"kind": "force", "body": "b", "force": [0.0, 1.0], "ramp_time": -1.0}])


# ---------------------------------------------------------------- catalogue and sweeps
def test_catalogue_case_matches_the_sweep_point():
    # the base case is the L = 80 fixed-free point of the sweep: one spec, one run
    raw, pts = expand("slenderness")
    assert pts[0].name == "ff_L80" and pts[0].case == resolve("buckling")
    ld = A.loading(80, "fixed-free")
    f = resolve("buckling").conditions[2]
    assert f.force[1] == pytest.approx(-ld["force"], rel=1e-5) and f.ramp_time == pytest.approx(ld["ramp_time"], rel=1e-5)


@pytest.mark.parametrize("name", sorted(A.SWEEPS))
def test_sweep_files_match_their_generator(name):
    path = CATALOGUE / "sweeps" / f"{name}.toml"
    raw = tomllib.loads(path.read_text())
    assert raw["points"] == tomllib.loads(A.sweep_toml(name, "", A.SWEEPS[name]()))["points"]
    raw, pts = expand(name)  # every point validates and builds
    assert len(pts) == len(A.SWEEPS[name]())


def test_sweep_geometry():
    raw, pts = expand("slenderness")
    assert [p.case.body("strut").geometry.shape.size[1] for p in pts[:6]] == [86, 78, 70, 62, 56, 48]
    from sphbench.scene import build_scene

    # Appendix particle counts: 344 ... 192
    assert build_scene(pts[0].case).n == 344 and build_scene(pts[5].case).n == 192
    raw, p8 = expand("slenderness_t8")
    sc = build_scene(p8[0].case)  # t = 8: 8 particles across, 6 clamp rows
    assert sc.n == 8 * 96 and np.sum(sc.cond == 0) == 48


def test_rule_fails_openly_on_a_non_southwell_curve():
    # lateral ~ P^2 at small loads (a start-up transient) then a steep rise: the load-window
    # iteration has no fixed point and walks down to too few samples -> nan, not a number
    P = np.linspace(0.0, 1.0, 200)
    d = 0.04 * (P / 0.3) ** 2 * np.exp(8 * P)
    r = B.critical_load(P, d, t=4.0)
    assert np.isfinite(r["P_cr_seed"])
    assert math.isnan(r["P_cr"]) and not r["converged"]


def test_rule_rejects_a_scattered_fit():
    # a Southwell curve buried in 40% noise: the iteration may settle, but the line does
    # not fit (R^2 < 0.95) and the rule says so
    P, d = _curve()
    d = d * (1 + 0.4 * np.random.default_rng(3).standard_normal(d.shape))
    r = B.critical_load(P, d, t=4.0)
    assert math.isnan(r["P_cr"]) and not r["converged"]
