"""SPH smoothing kernels, written as dimensionless shape functions.

Each kernel has a support radius of 2h (q = r/h < 2) and is split into

    W(r, h)      = norm(dim) / h**dim * f(q)
    dW/dr (r, h) = norm(dim) / h**(dim+1) * f'(q)

so the numba pair loops call the small shape functions ``*_f`` and ``*_df`` and
multiply by a factor computed once per run (:func:`kernel_factor`).

Cubic spline (Monaghan & Lattanzio 1985), docs/PHYSICS.md section 1:
    f(q) = 1 - 1.5 q^2 + 0.75 q^3   (0 <= q < 1)
         = 0.25 (2 - q)^3           (1 <= q < 2)
    norm = 2/3, 10/(7 pi), 1/pi     (1D, 2D, 3D)

Wendland C2 (Wendland 1995), written with the same support 2h:
    f(q) = (1 - q/2)^4 (2 q + 1)    (0 <= q < 2)
    norm = 3/4 (1D, Wendland C2 1D form differs; not offered), 7/(4 pi), 21/(16 pi)
"""
from __future__ import annotations

import math

from numba import njit

KERNELS = ("cubic_spline", "wendland_c2")


@njit(cache=True, inline="always")
def cubic_f(q):
    if q < 1.0:
        return 1.0 - 1.5 * q * q + 0.75 * q * q * q
    if q < 2.0:
        t = 2.0 - q
        return 0.25 * t * t * t
    return 0.0


@njit(cache=True, inline="always")
def cubic_df(q):
    if q < 1.0:
        return -3.0 * q + 2.25 * q * q
    if q < 2.0:
        t = 2.0 - q
        return -0.75 * t * t
    return 0.0


@njit(cache=True, inline="always")
def wendland_f(q):
    if q < 2.0:
        t = 1.0 - 0.5 * q
        t2 = t * t
        return t2 * t2 * (2.0 * q + 1.0)
    return 0.0


@njit(cache=True, inline="always")
def wendland_df(q):
    # d/dq [(1-q/2)^4 (2q+1)] = -2 (1-q/2)^3 (2q+1) + 2 (1-q/2)^4 = -5 q (1-q/2)^3
    if q < 2.0:
        t = 1.0 - 0.5 * q
        return -5.0 * q * t * t * t
    return 0.0


# Select forms of the same shape functions, for the generated pair loops. Both pieces
# are evaluated and one is picked (no branch), and beyond the support the value is 0
# through max(., 0), so the compiler can vectorise a loop over neighbours: a branch on
# q would keep it scalar and its mispredictions cost more than the extra arithmetic.
# Each piece is the formula above, so the values agree with cubic_f/cubic_df to
# round-off (tests/test_kernels.py).
@njit(cache=True, inline="always")
def cubic_f_sel(q):
    t = max(2.0 - q, 0.0)
    inner = 1.0 - 1.5 * q * q + 0.75 * q * q * q
    outer = 0.25 * t * t * t
    return inner if q < 1.0 else outer


@njit(cache=True, inline="always")
def cubic_df_sel(q):
    t = max(2.0 - q, 0.0)
    inner = -3.0 * q + 2.25 * q * q
    outer = -0.75 * t * t
    return inner if q < 1.0 else outer


@njit(cache=True, inline="always")
def wendland_f_sel(q):
    t = max(1.0 - 0.5 * q, 0.0)
    t2 = t * t
    return t2 * t2 * (2.0 * q + 1.0)


@njit(cache=True, inline="always")
def wendland_df_sel(q):
    t = max(1.0 - 0.5 * q, 0.0)
    return -5.0 * q * t * t * t


_NORM = {
    "cubic_spline": {1: 2.0 / 3.0, 2: 10.0 / (7.0 * math.pi), 3: 1.0 / math.pi},
    "wendland_c2": {2: 7.0 / (4.0 * math.pi), 3: 21.0 / (16.0 * math.pi)},
}

# names of the shape functions: plain Python and set-up use SHAPE_FUNCTIONS, the
# generated pair loops PAIR_SHAPE_FUNCTIONS (the select forms)
SHAPE_FUNCTIONS = {"cubic_spline": ("cubic_f", "cubic_df"), "wendland_c2": ("wendland_f", "wendland_df")}
PAIR_SHAPE_FUNCTIONS = {"cubic_spline": ("cubic_f_sel", "cubic_df_sel"),
                        "wendland_c2": ("wendland_f_sel", "wendland_df_sel")}


def kernel_factor(kind: str, dim: int, h: float) -> float:
    """norm(dim) / h**dim: W(r) = factor * f(r/h), dW/dr = factor / h * f'(r/h)."""
    try:
        return _NORM[kind][dim] / h**dim
    except KeyError:
        raise ValueError(f"kernel {kind!r} is not defined in {dim}D") from None


def w(kind: str, r: float, h: float, dim: int) -> float:
    """Kernel value W(r, h) (plain Python, for tests and set-up)."""
    f = cubic_f if kind == "cubic_spline" else wendland_f
    return kernel_factor(kind, dim, h) * f(r / h)


def dwdr(kind: str, r: float, h: float, dim: int) -> float:
    """Radial derivative dW/dr (plain Python, for tests and set-up)."""
    df = cubic_df if kind == "cubic_spline" else wendland_df
    return kernel_factor(kind, dim, h) / h * df(r / h)
