"""The 3D principal frame of the artificial stress (art_stress.tensile_part3) against numpy's eigh."""
import numpy as np
import pytest

from sphbench.physics.art_stress import tensile_part3


def _reference(S, scale):
    ev, vec = np.linalg.eigh(S)
    ev = np.where(ev > 0.0, scale * ev, 0.0)
    return (vec * ev) @ vec.T


def _ours(S, scale):
    r = tensile_part3(S[0, 0], S[0, 1], S[0, 2], S[1, 1], S[1, 2], S[2, 2], scale)
    return np.array([[r[0], r[1], r[2]], [r[1], r[3], r[4]], [r[2], r[4], r[5]]])


def test_tensile_part_matches_eigh_to_round_off():
    rng = np.random.default_rng(7)
    worst = 0.0
    for k in range(3000):
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        ev = rng.normal(size=3)
        if k % 3 == 1:  # a double principal stress
            ev[1] = ev[0]
        if k % 3 == 2:  # nearly diagonal
            Q = np.eye(3) + 1e-9 * rng.normal(size=(3, 3))
            Q, _ = np.linalg.qr(Q)
        S = Q @ np.diag(ev) @ Q.T
        S = 0.5 * (S + S.T)
        worst = max(worst, np.abs(_ours(S, -0.3) - _reference(S, -0.3)).max() / np.abs(S).max())
    assert worst < 1e-14


def test_tensile_part_hand_values():
    # uniaxial tension 0.02 along (1, 1, 0)/sqrt 2, compression -0.01 along z: R = -eps 0.02 n n^T
    n = np.array([1.0, 1.0, 0.0]) / np.sqrt(2.0)
    S = 0.02 * np.outer(n, n) - 0.01 * np.outer([0, 0, 1.0], [0, 0, 1.0])
    np.testing.assert_allclose(_ours(S, -0.3), -0.3 * 0.02 * np.outer(n, n), atol=1e-16)
    # all compressive: zero; all tensile: scale times the stress itself
    assert np.all(_ours(-np.diag([1.0, 2.0, 3.0]), -0.3) == 0.0)
    T = np.array([[3.0, 0.5, 0.1], [0.5, 2.0, 0.2], [0.1, 0.2, 1.0]])
    np.testing.assert_allclose(_ours(T, -0.3), -0.3 * T, rtol=1e-15)
    assert np.all(_ours(np.zeros((3, 3)), -0.3) == 0.0)


@pytest.mark.parametrize("gap", [0.5, 0.1, 0.01, 1.5e-3, 1e-3, 1e-4, 1e-7])
def test_close_principal_stresses_either_side_of_the_hand_over(gap):
    """The closed form (gaps of at least art_stress.GAP_MIN of the spread) and the Jacobi
    rotations below it both match eigh to round-off: a middle principal stress close to
    either end, one or two of them tensile."""
    rng = np.random.default_rng(11)
    worst = 0.0
    for k in range(400):
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        lo, hi = -rng.uniform(0.1, 1.0), rng.uniform(0.1, 1.0)
        mid = lo + gap * (hi - lo) if k % 2 else hi - gap * (hi - lo)
        S = Q @ np.diag([lo, mid, hi]) @ Q.T
        S = 0.5 * (S + S.T)
        worst = max(worst, np.abs(_ours(S, -0.3) - _reference(S, -0.3)).max() / np.abs(S).max())
    assert worst < 1e-14


@pytest.mark.parametrize("size", [1e-300, 1e-200, 1e-110, 1e-40, 1e40, 1e150, 1e300])
def test_tiny_and_huge_stresses_scale_with_the_stress(size):
    """The tensile part is homogeneous: stresses of any magnitude, down to those of a wave's
    front arriving in a far column (1e-110, whose p^3 underflowed to 0 and gave NaN before),
    give size times the tensile part of the same stress at size 1, finite and to round-off."""
    rng = np.random.default_rng(5)
    for k in range(200):
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        S = Q @ np.diag([-rng.uniform(0.5, 2.0), rng.uniform(-1.0, 1.0), rng.uniform(0.5, 2.0)]) @ Q.T
        S = 0.5 * (S + S.T)
        r = _ours(size * S, -0.3)
        assert np.isfinite(r).all()
        np.testing.assert_allclose(r / size, _reference(S, -0.3), rtol=0, atol=1e-14 * np.abs(S).max())


def test_the_far_columns_stresses_of_a_tbc_cycle():
    """Stresses of particle 8333 at step 1206 of the A.15 cycle (generator revision 2.4 gave NaN)."""
    S = np.array([[4.4531720268558164e-110, -6.468373600144461e-112, 8.66877236583767e-111],
                  [-6.468373600144461e-112, 4.401458981526077e-110, -1.0149846119370095e-110],
                  [8.66877236583767e-111, -1.0149846119370095e-110, -8.854631008381892e-110]])
    np.testing.assert_allclose(_ours(S, -0.3), _reference(S, -0.3), rtol=0, atol=1e-14 * np.abs(S).max())


def test_scaling_leaves_the_in_range_values_to_the_bit():
    """The power-of-two scaling changes no bit where nothing under- or overflows: the closed
    form on 2^k s equals 2^k times the closed form on s exactly."""
    rng = np.random.default_rng(9)
    for k in range(300):
        S = rng.normal(size=(3, 3))
        S = 0.5 * (S + S.T)
        a = _ours(S, -0.3)
        for e in (-60, -7, 13):
            assert np.array_equal(_ours(np.ldexp(S, e), -0.3), np.ldexp(a, e))


@pytest.mark.parametrize("size", [1e-90, 1e-30, 1.0, 1e30, 1e90])
def test_the_unscaled_range_gives_the_bits_of_the_scaled_form(size):
    """Inside art_stress.UNSCALED_RANGE the closed form works on the stress as it is; moved
    out of the range by a power of two (2^±400), the same stress goes through the scaling:
    both give the same bits (with the scale moved the other way, the result is the same
    number)."""
    rng = np.random.default_rng(11)
    for k in range(300):
        S = size * rng.normal(size=(3, 3))
        S = 0.5 * (S + S.T)
        a = _ours(S, -0.3)
        for e in (400, -400):
            assert np.array_equal(_ours(np.ldexp(S, e), np.ldexp(-0.3, -e)), a)
