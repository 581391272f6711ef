"""Artificial stress against the tensile instability (Monaghan 2000, Gray et al.
2001; thesis 3.6-3.7). In the principal frame of sigma_a,
    R'_a = -eps sigma'_a / rho_a^2 for tensile principal stresses, else 0,
rotated back; the momentum pair term gains f_ab^n (R_a + R_b) with
f_ab = W(r_ab) / W(dx). With ``pairs = "relative"`` the factor is f_ab^n - f0_ab^n, f0 of the
pair's initial distance (X0), so a pair at its initial distance feels nothing; with
``"closer"`` max(f_ab^n - 1, 0) (docs/PHYSICS.md 2.6 derives why f^n on every pair makes
energy)."""
import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

from numba import njit

from .base import Term

# the source hash in the generated import line renames the generated module when this
# file changes (numba's cache of the generated step does not see the functions it calls)
_SOURCE_HASH = hashlib.sha256(Path(__file__).read_bytes()).hexdigest()[:12]
JACOBI_SWEEPS = 30  # a 3 x 3 symmetric matrix is diagonal to round-off after 4 or 5
# tensile_part3's closed form divides by gaps between principal stresses: below this
# fraction of their spread it hands over to Jacobi rotations. Measured against eigh
# (tests/test_art_stress3.py): with gaps of 0.001 to 0.1 of the spread the closed form is
# within 1e-15 of the largest stress, as with wide gaps
GAP_MIN = 1e-3
# the largest stress entry's range in which tensile_part3 works on the stress unscaled
UNSCALED_RANGE = (1e-100, 1e100)


@njit(cache=True, inline="always")
def _jrot(app, aqq, apq, arp, arq):
    """One Jacobi rotation zeroing a_pq of a symmetric 3 x 3 matrix (r the third
    index): the new a_pp, a_qq, a_rp, a_rq and the rotation's s and tau = s / (1 + c)."""
    theta = (aqq - app) / (2.0 * apq)
    t = 1.0 / (abs(theta) + math.sqrt(theta * theta + 1.0))
    if theta < 0.0:
        t = -t
    c = 1.0 / math.sqrt(t * t + 1.0)
    s = t * c
    tau = s / (1.0 + c)
    return (app - t * apq, aqq + t * apq, arp - s * (arq + tau * arp), arq + s * (arp - tau * arq), s, tau)


@njit(cache=True, inline="always")
def _vrot(vp, vq, s, tau):
    """The same rotation on a row of the eigenvector matrix: its entries in columns p and q."""
    return vp - s * (vq + tau * vp), vq + s * (vp - tau * vq)


@njit(cache=True, inline="always")
def _tensile_jacobi3(s00, s01, s02, s11, s12, s22, scale):
    """tensile_part3 by cyclic Jacobi rotations (eigenvalues to round-off, without the
    allocations and the library call of numpy.linalg.eigh in a particle loop): where
    two principal stresses are close."""
    d0, d1, d2 = s00, s11, s22
    o01, o02, o12 = s01, s02, s12
    v00, v01, v02 = 1.0, 0.0, 0.0
    v10, v11, v12 = 0.0, 1.0, 0.0
    v20, v21, v22 = 0.0, 0.0, 1.0
    for _ in range(JACOBI_SWEEPS):
        big = abs(d0) + abs(d1) + abs(d2)
        tiny = 1e-18 * big
        if abs(o01) <= tiny and abs(o02) <= tiny and abs(o12) <= tiny:
            break
        if abs(o01) > tiny:  # p 0, q 1, r 2
            d0, d1, o02, o12, s, tau = _jrot(d0, d1, o01, o02, o12)
            o01 = 0.0
            v00, v01 = _vrot(v00, v01, s, tau)
            v10, v11 = _vrot(v10, v11, s, tau)
            v20, v21 = _vrot(v20, v21, s, tau)
        if abs(o02) > tiny:  # p 0, q 2, r 1
            d0, d2, o01, o12, s, tau = _jrot(d0, d2, o02, o01, o12)
            o02 = 0.0
            v00, v02 = _vrot(v00, v02, s, tau)
            v10, v12 = _vrot(v10, v12, s, tau)
            v20, v22 = _vrot(v20, v22, s, tau)
        if abs(o12) > tiny:  # p 1, q 2, r 0
            d1, d2, o01, o02, s, tau = _jrot(d1, d2, o12, o01, o02)
            o12 = 0.0
            v01, v02 = _vrot(v01, v02, s, tau)
            v11, v12 = _vrot(v11, v12, s, tau)
            v21, v22 = _vrot(v21, v22, s, tau)
    e0 = scale * d0 if d0 > 0.0 else 0.0  # column k of v is the direction of d_k
    e1 = scale * d1 if d1 > 0.0 else 0.0
    e2 = scale * d2 if d2 > 0.0 else 0.0
    return (e0 * v00 * v00 + e1 * v01 * v01 + e2 * v02 * v02,
            e0 * v00 * v10 + e1 * v01 * v11 + e2 * v02 * v12,
            e0 * v00 * v20 + e1 * v01 * v21 + e2 * v02 * v22,
            e0 * v10 * v10 + e1 * v11 * v11 + e2 * v12 * v12,
            e0 * v10 * v20 + e1 * v11 * v21 + e2 * v12 * v22,
            e0 * v20 * v20 + e1 * v21 * v21 + e2 * v22 * v22)


@njit(cache=True, inline="always")
def tensile_part3(s00, s01, s02, s11, s12, s22, scale):
    """scale times the tensile part of the symmetric stress s (its positive principal
    stresses on their directions, the rest 0), as (r00, r01, r02, r11, r12, r22).

    When Gershgorin's discs lie on one side of 0 nothing is solved: all principal
    stresses <= 0 give 0, all >= 0 give scale s. Otherwise the principal stresses
    l1 >= l2 >= l3 come in closed form (the trigonometric solution of the cubic) and
    the tensile part without eigenvectors, from the projectors
    P_k = prod_{j != k} (s - l_j I) / (l_k - l_j): one tensile, l1 P1; two, s - l3 P3.
    Both are accurate to round-off while the principal stresses they divide by are
    apart by at least GAP_MIN of their spread; closer ones go to Jacobi rotations
    (_tensile_jacobi3), which need no gap."""
    a0 = abs(s01)
    a1 = abs(s02)
    a2 = abs(s12)
    if s00 + a0 + a1 <= 0.0 and s11 + a0 + a2 <= 0.0 and s22 + a1 + a2 <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    if s00 - a0 - a1 >= 0.0 and s11 - a0 - a2 >= 0.0 and s22 - a1 - a2 >= 0.0:
        return scale * s00, scale * s01, scale * s02, scale * s11, scale * s12, scale * s22
    # Outside UNSCALED_RANGE, the closed form on s scaled by a power of two near 1 / its
    # largest entry (and the scale by its inverse): every operation below is then the same
    # to the bit as on s itself, but p^3 and the squares cannot underflow (stresses of
    # 1e-110, a wave's front arriving in a far column, gave p^3 = 0 and NaN) or overflow.
    # Inside it the cubes of the largest entry stay within 1e-300 .. 1e300, so scaling
    # would change no bit (only a product of entries below 1e-154 could underflow here,
    # and it adds nothing beside the largest's): it is skipped, which saves 10% of the 3D
    # stress update (tests/test_art_stress3.py compares the bits of both ways).
    big = max(max(abs(s00), abs(s11)), max(abs(s22), max(a0, max(a1, a2))))
    if big < 1e-290:  # subnormal territory: rotations, which take ratios only
        return _tensile_jacobi3(s00, s01, s02, s11, s12, s22, scale)
    if big > UNSCALED_RANGE[0] and big < UNSCALED_RANGE[1]:
        c2 = 1.0
        sc = scale
    else:
        e = math.frexp(big)[1]
        c2 = math.ldexp(1.0, -e)
        sc = scale * math.ldexp(1.0, e)
    # new names, not the arguments reassigned: numba inlines this function (inline="always")
    u00 = s00 * c2
    u01 = s01 * c2
    u02 = s02 * c2
    u11 = s11 * c2
    u12 = s12 * c2
    u22 = s22 * c2
    q = (u00 + u11 + u22) / 3.0
    b00 = u00 - q
    b11 = u11 - q
    b22 = u22 - q
    off = u01 * u01 + u02 * u02 + u12 * u12
    p = math.sqrt((b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * off) / 6.0)
    det = b00 * (b11 * b22 - u12 * u12) - u01 * (u01 * b22 - u12 * u02) + u02 * (u01 * u12 - b11 * u02)
    r = 0.5 * det / (p * p * p)
    r = min(max(r, -1.0), 1.0)
    phi = math.acos(r) / 3.0
    l1 = q + 2.0 * p * math.cos(phi)
    l3 = q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    l2 = 3.0 * q - l1 - l3
    if l1 <= 0.0:  # what Gershgorin's discs could not tell
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    if l3 >= 0.0:
        return sc * u00, sc * u01, sc * u02, sc * u11, sc * u12, sc * u22
    spread = l1 - l3
    if min(l1 - l2, l2 - l3) < GAP_MIN * spread:
        return _tensile_jacobi3(u00, u01, u02, u11, u12, u22, sc)
    # s^2, then M = (s - a I)(s - b I) = s^2 - (a + b) s + a b I for the two others
    q00 = u00 * u00 + off - u12 * u12
    q11 = u11 * u11 + off - u02 * u02
    q22 = u22 * u22 + off - u01 * u01
    q01 = u00 * u01 + u01 * u11 + u02 * u12
    q02 = u00 * u02 + u01 * u12 + u02 * u22
    q12 = u01 * u02 + u11 * u12 + u12 * u22
    if l2 <= 0.0:  # one tensile: l1 P1
        a, b, f = l2, l3, sc * l1 / ((l1 - l2) * (l1 - l3))
        c = 0.0
    else:  # two: s - l3 P3
        a, b, f = l1, l2, -sc * l3 / ((l3 - l1) * (l3 - l2))
        c = sc
    ab = a + b
    pr = a * b
    return (c * u00 + f * (q00 - ab * u00 + pr), c * u01 + f * (q01 - ab * u01), c * u02 + f * (q02 - ab * u02),
            c * u11 + f * (q11 - ab * u11 + pr), c * u12 + f * (q12 - ab * u12), c * u22 + f * (q22 - ab * u22 + pr))


@dataclass
class ArtificialStress(Term):
    # a whole-number exponent n (4 and 6 in the literature), written into the code as
    # multiplications; 0: n is a run-time parameter P_n
    integer_n: int = 0
    # True: only pairs closer than the spacing, with max(f^n - 1, 0) (pairs = "closer")
    closer: bool = False
    # the kernel's shape function as a select expression of q0 (pairs = "relative"):
    # f^n - f0^n, f0 = W(r0) / W(dx) of the pair's initial distance r0
    shape0: str = ""

    def scene_arrays(self, scene):
        return {"X0": scene.x.copy()} if self.shape0 else {}

    def update_sigma(self, ctx):
        d = ctx.dim
        if d == 2:
            # principal stresses and directions in closed form: p = mean +- rad, and
            # cos 2th = (s00 - s11) / (2 rad), sin 2th = s01 / rad (th = 0 when rad = 0,
            # as atan2(0, 0) gives), so no atan2 / cos / sin per particle
            return """hd = 0.5 * (s00 - s11)
rad = math.sqrt(hd * hd + s01 * s01)
mean = 0.5 * (s00 + s11)
p1 = mean + rad
p2 = mean - rad
if rad > 0.0:
    c2 = hd / rad
    s2 = s01 / rad
else:
    c2 = 1.0
    s2 = 0.0
cc = 0.5 * (1.0 + c2)
ss = 0.5 * (1.0 - c2)
cs_ = 0.5 * s2
r1 = -P_eps * p1 * irho2 if p1 > 0.0 else 0.0
r2_ = -P_eps * p2 * irho2 if p2 > 0.0 else 0.0
R[i, 0, 0] = cc * r1 + ss * r2_
R[i, 1, 1] = ss * r1 + cc * r2_
R[i, 0, 1] = cs_ * (r1 - r2_)
R[i, 1, 0] = R[i, 0, 1]"""
        # the tensile part in closed form, Jacobi rotations where principal stresses are close (tensile_part3)
        return """r00, r01, r02, r11, r12, r22 = tensile_part3(s00, s01, s02, s11, s12, s22, -P_eps * irho2)
R[i, 0, 0] = r00
R[i, 0, 1] = r01
R[i, 0, 2] = r02
R[i, 1, 0] = r01
R[i, 1, 1] = r11
R[i, 1, 2] = r12
R[i, 2, 0] = r02
R[i, 2, 1] = r12
R[i, 2, 2] = r22"""

    def pass2_pair(self, ctx):
        d = ctx.dim
        if self.integer_n:
            # a whole-number exponent (4 and 6 in the literature) is written into the
            # code as a chain of multiplications (by squaring), not a call of pow()
            lines = ["fq = fw * P_inv_wdx"] + _power_lines("fq", self.integer_n, "fn")
        else:
            lines = ["fn = (fw * P_inv_wdx) ** P_n"]
        if self.closer:
            # f > 1 only for a pair closer than the spacing; at the spacing the term and
            # its response to the pair's strain vanish (docs/PHYSICS.md 2.6)
            lines.append("fn = max(fn - 1.0, 0.0)")
        if self.shape0:
            # minus the same factor at the pair's initial distance: zero, with its
            # response to the stress, for a pair at its initial distance (docs/PHYSICS.md 2.6)
            r0 = " + ".join(f"(X0[j, {a}] - X0[i, {a}]) * (X0[j, {a}] - X0[i, {a}])" for a in range(d))
            lines.append(f"q0 = math.sqrt({r0}) / h")
            lines.append(f"f0 = ({self.shape0}) * P_inv_wdx")
            if self.integer_n:
                lines += _power_lines("f0", self.integer_n, "f0n")
            else:
                lines.append("f0n = f0 ** P_n")
            lines.append("fn = fn - f0n")
        for a in range(d):
            for b in range(d):
                if ctx.symmetric_pair_tensor and b < a:
                    continue  # R is symmetric: the stack mirrors t{a}{b}
                lines.append(f"t{a}{b} += fn * (R[i, {a}, {b}] + R[j, {a}, {b}])")
        return "\n".join(lines)


# each kernel's shape function f(q0) as one select expression (kernels.PAIR_SHAPE_FUNCTIONS)
SHAPE0 = {"cubic_spline": "(1.0 - 1.5 * q0 * q0 + 0.75 * q0 * q0 * q0) if q0 < 1.0 "
                          "else 0.25 * max(2.0 - q0, 0.0) ** 3",
          "wendland_c2": "max(1.0 - 0.5 * q0, 0.0) ** 4 * (2.0 * q0 + 1.0)"}


def _power_lines(x: str, n: int, out: str) -> list[str]:
    """Source computing out = x**n (n >= 1) by repeated squaring."""
    lines, base, acc, k = [], x, None, n
    step = 0
    while k:
        if k & 1:
            if acc is None:
                lines.append(f"{out} = {base}")
                acc = out
            else:
                lines.append(f"{out} = {out} * {base}")
        k >>= 1
        if k:
            nxt = f"{x}_p{step}"
            lines.append(f"{nxt} = {base} * {base}")
            base = nxt
            step += 1
    return lines


def build(case):
    s = case.physics.artificial_stress
    if s is None or s.eps == 0:
        return None
    from ..kernels import PAIR_SHAPE_FUNCTIONS
    from .. import kernels

    f = getattr(kernels, PAIR_SHAPE_FUNCTIONS[case.kernel.kind][0])  # the pair loops' form
    fw_dx = f(case.spacing / case.h)  # shape function at one spacing
    integer_n = int(s.n) if float(s.n).is_integer() else 0
    values = {} if integer_n else {"n": s.n}
    values.update({"eps": s.eps, "inv_wdx": 1.0 / fw_dx})
    imports = (f"from sphbench.physics.art_stress import tensile_part3  # art_stress.py {_SOURCE_HASH}"
               if case.dimension == 3 else "")
    arrays = ("R", "X0") if s.pairs == "relative" else ("R",)
    return ArtificialStress("artificial_stress", values, arrays=arrays, needs_w=True, integer_n=integer_n,
                            imports=imports, closer=s.pairs == "closer",
                            shape0=SHAPE0[case.kernel.kind] if s.pairs == "relative" else "")
