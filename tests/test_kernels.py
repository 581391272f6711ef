import math

import numpy as np
import pytest
from scipy.integrate import quad

from sphbench import kernels as k


@pytest.mark.parametrize("kind", k.KERNELS)
@pytest.mark.parametrize("dim", [2, 3])
def test_normalised(kind, dim):
    h = 1.5
    area = (lambda r: 2 * math.pi * r) if dim == 2 else (lambda r: 4 * math.pi * r * r)
    total = quad(lambda r: k.w(kind, r, h, dim) * area(r), 0, 2 * h, points=[h])[0]
    assert total == pytest.approx(1.0, abs=1e-10)


def test_cubic_values_by_hand():
    # 2D, h = 1, r = 0.5: f = 1 - 1.5*0.25 + 0.75*0.125 = 0.71875, norm 10/(7 pi)
    assert k.w("cubic_spline", 0.5, 1.0, 2) == pytest.approx(10 / (7 * math.pi) * 0.71875)
    # f' = -3 q + 2.25 q^2 = -1.5 + 0.5625 = -0.9375
    assert k.dwdr("cubic_spline", 0.5, 1.0, 2) == pytest.approx(10 / (7 * math.pi) * -0.9375)
    # outer branch, r = 1.5, h = 1: f = 0.25 * 0.5^3 = 0.03125, f' = -0.75 * 0.25 = -0.1875
    assert k.w("cubic_spline", 1.5, 1.0, 2) == pytest.approx(10 / (7 * math.pi) * 0.03125)
    assert k.dwdr("cubic_spline", 1.5, 1.0, 2) == pytest.approx(10 / (7 * math.pi) * -0.1875)
    # 3D, h = 2, r = 1 (q = 0.5): norm 1/(pi h^3) = 1/(8 pi); dW/dr has an extra 1/h
    assert k.w("cubic_spline", 1.0, 2.0, 3) == pytest.approx(0.71875 / (8 * math.pi))
    assert k.dwdr("cubic_spline", 1.0, 2.0, 3) == pytest.approx(-0.9375 / (16 * math.pi))
    assert k.w("cubic_spline", 2.0, 1.0, 2) == 0.0


def test_wendland_values_by_hand():
    # q = 1: (1 - 0.5)^4 (2 + 1) = 0.1875; derivative -5 q (1-q/2)^3 = -0.625
    assert k.w("wendland_c2", 1.0, 1.0, 2) == pytest.approx(7 / (4 * math.pi) * 0.1875)
    assert k.dwdr("wendland_c2", 1.0, 1.0, 2) == pytest.approx(7 / (4 * math.pi) * -0.625)


@pytest.mark.parametrize("kind", k.KERNELS)
def test_derivative_matches_finite_difference(kind):
    for r in np.linspace(0.05, 2.9, 40):
        if abs(r - 1.5) < 1e-3:
            continue
        e = 1e-6
        fd = (k.w(kind, r + e, 1.5, 2) - k.w(kind, r - e, 1.5, 2)) / (2 * e)
        assert k.dwdr(kind, r, 1.5, 2) == pytest.approx(fd, rel=1e-5, abs=1e-9)


@pytest.mark.parametrize("kind", k.KERNELS)
def test_pair_loop_select_forms_match_the_shape_functions(kind):
    """The branch-free forms the generated pair loops use give the same values, and 0
    beyond the support (q = 2 and past it, as in a Verlet skin)."""
    f, df = (getattr(k, n) for n in k.SHAPE_FUNCTIONS[kind])
    fs, dfs = (getattr(k, n) for n in k.PAIR_SHAPE_FUNCTIONS[kind])
    for q in np.concatenate([np.linspace(0.0, 2.6, 263), [1.0 - 1e-12, 1.0, 1.0 + 1e-12, 2.0]]):
        assert fs(q) == pytest.approx(f(q), abs=1e-15)
        assert dfs(q) == pytest.approx(df(q), abs=1e-15)
    for q in (2.0, 2.2, 3.0):
        assert fs(q) == 0.0 and dfs(q) == 0.0
