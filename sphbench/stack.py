"""Compose the enabled physics terms into one generated numba module.

Why generated source: numba's ``cache=True`` does not cover closures built at
run time, and a fixed set of hand-written combinations of terms grows as 2^k.
The stack writes the step for the exact set of terms a scene enables to a module
file named by the hash of its source (under the kernel cache folder), imports
it, and lets numba cache its machine code next to it, so the second start of
the same scene compiles nothing and a disabled term is simply absent from the
loops. Parameter values are passed at run time in ``prm``, so changing a value
(a friction coefficient, XSPH's eps) reuses the compiled code.

The insertion points, the build context handed to the terms and the names in scope
in the pair loops are declared in physics/base.py (``PAIR_SCOPE``). Pass 1 stores
gr = (dW/dr)/r and W's shape value fw per entry in pw[0, k] and pw[1, k] and pass 2
reuses them (positions do not change between the passes), so each pair's kernel is
evaluated once per step. A term's parameters P_<name> are bound to its own slots of prm.

How the pair loops are made fast, and what a term's pair code must keep:
    * no branch in a loop body. An entry beyond the support (the Verlet skin) gets
      gr = fw = 0 and so adds exactly nothing; a term writes a condition as a select
      (``a if c else b``) or min/max (viscosity: ``min(vr, 0.0)``), never as an
      ``if`` around statements. Then LLVM vectorises the neighbour loop (4 entries
      per instruction with AVX2, neighbour values fetched by gather instructions);
      a branch would keep it scalar and its mispredictions, in a real state, cost
      more than the extra arithmetic.
    * the pair loops are compiled with ``PAIR_FASTMATH``: reassociation, which a
      vectorised sum needs. The order of a particle's sum is fixed by the compiled
      code, not by the thread count, so results stay independent of the threads.
    * pass 2 reads every neighbour value from one packed row ``Q[j]`` (written at
      the end of the update), so a neighbour costs one or two cache lines.
Measured on the peer rings case (17,592 particles, 2 threads): pass 1 2.7 -> 1.9 ms,
pass 2 2.2 -> 1.9 ms, the stress update 0.45 -> 0.21 ms per step (benchmarks/README.md).
"""
from __future__ import annotations

import hashlib
import re
import importlib.util
import os
import sys
import textwrap
from pathlib import Path

from .kernels import PAIR_SHAPE_FUNCTIONS
from .physics.base import PAIR_POINTS, BuildContext, check_pair_snippet

# The results version: bumped whenever the generated scheme changes (a term's formula, a
# fixed bug); runs made by another version are not reused (runner.existing) and reports
# warn about them. 2: parameters bound per term (before, XSPH ran with artificial
# stress's eps when both were on).
GENERATOR_VERSION = "2"
# The code revision, stored with every run (``engine_revision``). A change that only
# reorders floating-point operations keeps GENERATOR_VERSION: a run of either revision
# is the same computation to round-off. 2.1: vectorised pair loops, packed neighbour
# rows, closed-form 2D principal stresses; a 3000-step plate_hole run agrees with
# revision 2.0 to 5e-10 of the largest velocity and 5e-11 of the largest stress.
# 2.2: pass 2 evaluates each pair once on split rows (neighbours.build_split), the block
# sums of the diagnostics are reassociated, the default skin is "auto" (other zero-weight
# list entries); a 3000-step plate_hole run agrees with revision 2.1 to 3e-10 of the
# largest velocity and 3e-11 of the largest stress.
# 2.3: 3D principal stresses of the artificial stress by Jacobi rotations
# (art_stress.tensile_part3) instead of numpy.linalg.eigh; 2D unchanged. A 300-step
# tbc run (rebuilds every 50 steps) agrees with revision 2.2 to 5e-11 of the largest
# velocity and 8e-12 of the largest stress.
# 2.4: 3D contact pairs evaluated once (split rows), branch-free own normals, the tensile
# part in 3D in closed form (Jacobi rotations only where principal stresses are within
# art_stress.GAP_MIN of their spread), and the automatic skin shrinks back when lists last
# long (integrate.AUTO_SKIN). 300 tbc steps from the peak-load frame of a cycle (skin held
# at 0.3, 28 rebuilds) agree with revision 2.3 to 1.1e-11 of the largest velocity and
# 9e-12 of the largest stress.
# 2.5: the 3D closed form works on the stress scaled by a power of two (its largest entry
# near 1): the same to the bit as 2.4 where 2.4's numbers stayed in range (20,000 random
# stresses; the stress update on a tbc state of step 1,000). Where p^3 was subnormal, in
# stresses below about 1e-103 (the numerical precursor of the wave in the far columns of
# the A.15 cycle), 2.4 was inexact, and NaN once p^3 was 0: the cycle ended at step 1,206.
# The precursor grows into the wave, so 2.4's error there grew with it: by step 1,000 the
# two differ by 3% of the largest velocity.
# 2.6: in 3D with the updated form and the cubic spline, pass 1 forms the contact term's
# own normals (4.1) beside its sums (Contact.pass1_pair) instead of a loop of their own
# (own_normals3): the same weights, summed in another order; and tensile_part3 skips the
# power-of-two scaling where it changes no bit (art_stress.UNSCALED_RANGE). 300 tbc steps
# from the peak-load frame of the cycle (skin held at 0.3, 30 rebuilds) agree with
# revision 2.5 to 1.7e-11 of the largest velocity and 3.1e-12 of the largest stress.
# 2.7: the automatic skin narrows back by the product of a list's life and its skin, not by
# the life alone (integrate.AUTO_SKIN): the same bounds at the start skin, so a run whose
# skin never grows is the same to the bit; one whose skin grew keeps a narrower skin, and its
# lists' order (cells of half the cutoff) differs from some rebuild on: round-off.
GENERATOR_REVISION = "2.7"


# The pair loops are compiled with these LLVM fast-math flags: reassociation lets the
# neighbour sums be vectorised (summed in a few partial sums, in an order fixed by the
# compiled code, so still the same for any thread count), contraction allows fused
# multiply-adds, arcp x / y as x * (1 / y), nsz ignores the sign of zero. Not nnan or
# ninf: a non-finite value must survive to the instability check.
from .fastmath import PAIR_FASTMATH, FastMathFlags  # noqa: E402,F401  (generated modules import both from here)

# the arrays whose neighbour values pass 2 may read (besides the terms' own arrays)
PASS2_ARRAYS = ("x", "v", "m", "rho", "cs", "sr2")

# The arguments of the generated functions, in order. Each tuple makes both the
# function's signature and its calls (in the generated ``advance``; from Python through
# Stack.call_args, with the values by name from integrate.Simulation.arguments); the
# terms' arrays follow.
PASS1_ARGS = ("x", "v", "m", "rho", "nstart", "nidx", "pw", "h", "wfac", "prm", "L", "drho", "xs")
UPDATE_ARGS = ("dt", "prm", "L", "drho", "rho", "rho0", "S", "K", "G", "P", "sig", "sr2", "x", "v", "m", "cs", "Q")
PASS2_ARGS = ("x", "v", "m", "rho", "cs", "sr2", "Q", "nstart", "nidx", "nmid", "nmir", "pw", "F", "h", "wfac",
              "prm", "acc")
INTEGRATE_ARGS = ("dt", "prm", "x", "v", "acc", "xs", "vmask", "vpres")
ADVANCE_ARGS = (
    # steps and time: how many steps at most, the time now, where to stop, a fixed dt
    # (0: from cfl), the kernel's h and factor, the speed limit, half the Verlet skin
    # (< 0: lists never rebuilt), the terms' parameters
    "nsteps", "t", "t_stop", "dt_fixed", "cfl", "h", "wfac", "vlimit", "half_skin", "prm",
    # the particles: state, material, prescribed velocities, condition of each particle
    "x", "v", "m", "rho", "rho0", "S", "K", "G", "cs", "P", "vmask", "vpres", "cond", "ncond",
    # the kernel list (Simulation.lists), its per-entry cache and split shares, the
    # positions at the last build
    "nstart", "nidx", "nmid", "nmir", "pw", "F", "xref",
    # work arrays, the per-step diagnostics rows, the largest acceleration so far
    "L", "drho", "xs", "sig", "sr2", "acc", "Q", "diag", "amax",
)
GENERATED_ARGS = {"pass1": PASS1_ARGS, "update": UPDATE_ARGS, "pass2": PASS2_ARGS, "integrate": INTEGRATE_ARGS,
                  "advance": ADVANCE_ARGS}


def _arglist(names, indent: int = 12) -> str:
    """``a, b, c`` wrapped to lines of at most about 110 characters (inside parentheses)."""
    lines, line = [], ""
    for name in names:
        piece = f"{name}, "
        if line and len(line) + len(piece) > 110 - indent:
            lines.append(line.rstrip())
            line = ""
        line += piece
    lines.append(line.rstrip(", "))
    return ("\n" + " " * indent).join(lines)


def _pack_neighbour_reads(body: str, names) -> tuple[str, list[str]]:
    """Replace each read ``name[j]`` / ``name[j, a]`` / ``name[j, a, b]`` of the given
    arrays in a pair-loop body by ``Q[j, c]``, one column per distinct read; returns the
    new body and the reads in column order."""
    pat = re.compile(r"\b(" + "|".join(map(re.escape, names)) + r")\[j((?:, \d+)*)\]")
    cols: list[str] = []

    def sub(mt):
        ref = mt.group(0)
        if ref not in cols:
            cols.append(ref)
        return f"Q[j, {cols.index(ref)}]"

    return pat.sub(sub, body), cols


def cache_root() -> Path:
    root = os.environ.get("SPHBENCH_CACHE")
    return Path(root) if root else Path.home() / ".cache" / "sphbench"


def _ind(code: str, n: int) -> str:
    code = textwrap.dedent(code).strip("\n")
    if not code:
        return ""
    pad = " " * (4 * n)
    return "\n".join(pad + line if line.strip() else line for line in code.splitlines()) + "\n"


def _scomp(d):
    """Structurally non-zero components of the 3x3 deviatoric stress."""
    if d == 2:
        return [(0, 0), (0, 1), (1, 1), (2, 2)]
    return [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]


class Stack:
    def __init__(self, dim: int, kernel: str, terms: list, split: bool | None = None,
                 uniform: tuple[str, ...] = ()):
        # per-particle arrays with one value for every particle (mass, sound speed of a
        # one-material lattice scene): the pair loops read it once, not per neighbour
        self.uniform = tuple(u for u in ("m", "cs") if u in uniform)
        self.terms = [t for t in terms if t is not None]
        self.params: list[str] = []
        for t in self.terms:
            for k in t.values:
                self.params.append(f"{t.name}.{k}")
        self.arrays: list[str] = []
        for t in self.terms:
            for a in t.arrays:
                if a not in self.arrays:
                    self.arrays.append(a)
        # sigma/rho^2 and the terms' additions to the pass-2 pair tensor are symmetric
        # unless a term says otherwise: then only t{a}{b} with a <= b is summed and the
        # rest mirrored (the same values, fewer loads)
        symmetric = all(t.keeps_sr2_symmetric for t in self.terms)
        # the total Lagrangian form (physics/total_lagrangian.py) changes the base loops
        total = any(t.total_lagrangian for t in self.terms)
        # pass 2 on split rows (neighbours.build_split): each pair evaluated once, on its
        # upper entry, and its share handed to j by pass2_reverse. It needs every pass-2
        # contribution to be m_j f_ij with f_ji = -f_ij, which the t{a}{b} g{b} form is
        # (t symmetric in i, j and g antisymmetric); the total form keeps its list of
        # t = 0 and its hourglass force adds to the acceleration directly, so it keeps
        # full rows. ``split=False`` forces full rows (tests compare the two).
        can_split = not total and all(t.pair_antisymmetric for t in self.terms)
        # what every term's snippets are written for (physics/base.py): decided here, once
        self.ctx = BuildContext(
            dim=dim, kernel=kernel, formulation="total" if total else "updated", symmetric_pair_tensor=symmetric,
            needs_w=any(t.needs_w for t in self.terms),
            split=can_split if split is None else (bool(split) and can_split))

    @property
    def dim(self) -> int:
        return self.ctx.dim

    @property
    def kernel(self) -> str:
        return self.ctx.kernel

    @property
    def total(self) -> bool:
        return self.ctx.total

    @property
    def symmetric(self) -> bool:
        return self.ctx.symmetric_pair_tensor

    @property
    def needs_w(self) -> bool:
        return self.ctx.needs_w

    @property
    def split(self) -> bool:
        return self.ctx.split

    @property
    def advance_args(self) -> tuple[str, ...]:
        """The generated advance's arguments, in order: ADVANCE_ARGS, then the terms' arrays."""
        return ADVANCE_ARGS + tuple(self.arrays)

    def call_args(self, fname: str, values: dict, extra: dict) -> list:
        """The arguments of the generated function ``fname`` (pass1, update, pass2,
        integrate, advance) in its order (GENERATED_ARGS), from ``values`` by name (a name
        none of them takes is an error) and the terms' arrays in ``extra``."""
        names = GENERATED_ARGS[fname]
        missing = [a for a in names if a not in values]
        unknown = [a for a in values if not any(a in args for args in GENERATED_ARGS.values())]
        if missing or unknown:
            raise ValueError(f"{fname} arguments: missing {missing}, unknown {unknown}")
        return [values[a] for a in names] + [extra[a] for a in self.arrays]

    # ------------------------------------------------------------ parameters
    def prm_values(self):
        import numpy as np

        out = []
        for t in self.terms:
            out.extend(float(v) for v in t.values.values())
        return np.array(out + [0.0], dtype=np.float64)  # never empty

    @staticmethod
    def _local(t, name: str) -> str:
        """The generated variable of a term's parameter: named by term and parameter,
        so two terms' parameters of one name (XSPH's and artificial stress's eps)
        never share a variable."""
        return f"P_{t.name}__{name}"

    def _prm_lines(self):
        lines = []
        k = 0
        for t in self.terms:
            for name in t.values:
                lines.append(f"{self._local(t, name)} = prm[{k}]")
                k += 1
        return "\n".join(lines)

    def _gather(self, point):
        """The terms' snippets for one insertion point, in term order, each under a
        comment naming the term (``sphbench show CASE --code`` shows them)."""
        out = []
        for t in self.terms:
            if point in PAIR_POINTS:  # straight-line code on the declared names, or a ValueError
                check_pair_snippet(t, point, self.ctx, self.arrays)
            code = textwrap.dedent(getattr(t, point)(self.ctx)).strip("\n")
            if not code:
                continue
            # a term writes its parameters as P_<name>; bind them to its own slots
            for name in sorted(t.values, key=len, reverse=True):
                code = re.sub(rf"\bP_{re.escape(name)}\b", self._local(t, name), code)
            out.append(f"# term {t.name}: {point}\n{code}")
        return "\n".join(out)

    # ------------------------------------------------------------ source
    def source(self) -> str:
        d = self.dim
        f, df = PAIR_SHAPE_FUNCTIONS[self.kernel]
        # each generated function's arguments, the same in its signature and its call
        args = {name: ", ".join(names + tuple(self.arrays)) for name, names in (
            ("pass1", PASS1_ARGS), ("update", UPDATE_ARGS), ("pass2", PASS2_ARGS), ("integrate", INTEGRATE_ARGS))}
        prm = self._prm_lines()
        rng = range(d)
        dvec = "\n".join(f"d{a} = xi{a} - x[j, {a}]" for a in rng)
        r2 = " + ".join(f"d{a} * d{a}" for a in rng)
        grad = "\n".join(f"g{a} = gr * d{a}" for a in rng)
        # q = r / h and (dW/dr) / r = wfac f'(q) / (h r), with 1/h and wfac/h taken once per call
        fw = f"fw = {f}(q) if inside else 0.0" if self.needs_w else ""
        pwfw = "pw1[k] = fw" if self.needs_w else ""
        xi = "\n".join(f"xi{a} = x[i, {a}]" for a in rng)
        vi = "\n".join(f"vi{a} = v[i, {a}]" for a in rng)

        # ---------- pass 1: velocity gradient, density rate (+ terms)
        if self.total:
            # total Lagrangian (physics/total_lagrangian.py): grad0 W and W0 were cached
            # once, per entry, by tl_reference; vol is the reference volume
            rows = 2 * d + 1  # grad0 W, W0, X_a - X_b
            kern = "\n".join(f"g{a} = pw{a}[k]" for a in rng) + (f"\nfw = pw{d}[k]" if self.needs_w else "")
            vol = "vol = Vtl[j]"
            dens = ""  # the density rate is -rho tr L, set by the term's pass1_store
        else:
            rows = 2
            kern = f"""# no branch in the loop body (it vectorises): an entry beyond the support
# (the Verlet skin) or at r = 0 gets gr = fw = 0, so it adds nothing
inside = (r2 < supp2) & (r2 > 0.0)
r = math.sqrt(r2)
q = r * inv_h
dfw = {df}(q)
{fw}
gr = wfac_h * dfw / r if inside else 0.0
pw0[k] = gr
{pwfw}
{grad}"""
            vol = "vol = m[j] / rho[j]"
            dens = f"dr -= m[j] * ({' + '.join(f'u{a} * g{a}' for a in rng)})"
        # the rows of the kernel cache as 1D arrays: stores to one 2D array at k and
        # n + k read to the compiler as a possible dependence and keep the loop scalar
        pw_rows = "\n".join(f"pw{r} = pw[{r}]" for r in range(rows))
        # the pair loops index with unsigned k and j: numba wraps a signed index
        # (a[-1] is the last element), and that select made every load in the loop
        # body a gather, the contiguous pw[k] and nidx[k] included. Unsigned, pw and
        # nidx are plain vector loads and the j rows need no wraparound: both pair
        # passes take 30% less time on the rings (benchmarks/peer_pysph.py --phases)
        p1 = f"""
@njit(parallel=True, cache=True, fastmath=PAIR_FASTMATH)
def pass1({args["pass1"]}):
    n = x.shape[0]
UNIFORM_PLACEHOLDER    supp2 = 4.0 * h * h
    inv_h = 1.0 / h
    wfac_h = wfac / h
{_ind(pw_rows, 1)}{_ind(prm, 1)}    for i in prange(n):
{_ind(xi, 2)}{_ind(vi, 2)}        rhoi = rho[i]
        dr = 0.0
{_ind(chr(10).join(f"L{a}{b} = 0.0" for a in rng for b in rng), 2)}{_ind(self._gather("pass1_init"), 2)}        for k in range(np.uint64(nstart[i]), np.uint64(nstart[i + 1])):
            j = np.uint64(nidx[k])
{_ind(dvec, 3)}            r2 = {r2}
{_ind(kern, 3)}{_ind(chr(10).join(f"u{a} = v[j, {a}] - vi{a}" for a in rng), 3)}{_ind(vol, 3)}{_ind(chr(10).join(f"L{a}{b} += vol * u{a} * g{b}" for a in rng for b in rng), 3)}{_ind(dens, 3)}{_ind(self._gather("pass1_pair"), 3)}{_ind(chr(10).join(f"L[i, {a}, {b}] = L{a}{b}" for a in rng for b in rng), 2)}        drho[i] = dr
{_ind(self._gather("pass1_store"), 2)}"""
        if self.total:
            p1 += self._tl_reference(f, df)

        # ---------- per-particle update: density, Jaumann/Hooke, EOS, sigma
        comps = _scomp(d)
        upd = []
        upd.append("rho[i] += dt * drho[i]")
        for a in range(3):
            for b in range(3):
                if a < d and b < d:
                    upd.append(f"e{a}{b} = 0.5 * (L[i, {a}, {b}] + L[i, {b}, {a}])")
                    upd.append(f"w{a}{b} = 0.5 * (L[i, {a}, {b}] - L[i, {b}, {a}])")
        upd.append("tr = " + " + ".join(f"e{a}{a}" for a in rng))
        nz = set(comps) | {(b, a) for a, b in comps}
        for a, b in comps:
            upd.append(f"o{a}{b} = S[i, {a}, {b}]")
        for a, b in comps:
            terms = [f"2.0 * Gi * (e{a}{b}" + (" - tr / 3.0)" if a == b else ")") if (a < d and b < d) else ("-2.0 * Gi * tr / 3.0" if a == b else "0.0")]
            for k in range(3):
                # S^ik Omega^jk + Omega^ik S^kj
                if (a, k) in nz and b < d and k < d and b != k:
                    terms.append(f"o{min(a, k)}{max(a, k)} * w{b}{k}")
                if a < d and k < d and a != k and (k, b) in nz:
                    terms.append(f"w{a}{k} * o{min(k, b)}{max(k, b)}")
            upd.append(f"n{a}{b} = o{a}{b} + dt * (" + " + ".join(terms) + ")")
        upd.append("GS_PLACEHOLDER")
        for a, b in comps:
            upd.append(f"S[i, {a}, {b}] = n{a}{b}")
            if a != b:
                upd.append(f"S[i, {b}, {a}] = n{a}{b}")
        upd.append("p = K[i] * (rho[i] / rho0[i] - 1.0)")
        upd.append("P[i] = p")
        upd.append("irho2 = 1.0 / (rho[i] * rho[i])")
        for a in rng:
            for b in rng:
                if a <= b:
                    upd.append(f"s{a}{b} = n{a}{b}" + (" - p" if a == b else ""))
        if d == 3:
            pass
        for a in rng:
            for b in rng:
                lo, hi = min(a, b), max(a, b)
                upd.append(f"sig[i, {a}, {b}] = s{lo}{hi}")
                upd.append(f"sr2[i, {a}, {b}] = s{lo}{hi} * irho2")
        code = "\n".join(upd).replace("GS_PLACEHOLDER", self._gather("update"))
        up = f"""
@njit(parallel=True, cache=True)
def update({args["update"]}):
    n = rho.shape[0]
{_ind(prm, 1)}    for i in prange(n):
        Gi = G[i]
{_ind(code, 2)}{_ind(self._gather("update_sigma"), 2)}PACK_PLACEHOLDER
"""

        # ---------- pass 2: acceleration
        if self.symmetric:
            tens = "\n".join(f"t{a}{b} = sr2i{a}{b} + sr2[j, {a}, {b}]" for a in rng for b in rng if a <= b)
            mirror = "\n".join(f"t{a}{b} = t{b}{a}" for a in rng for b in rng if b < a)
        else:
            tens = "\n".join(f"t{a}{b} = sr2i{a}{b} + sr2[j, {a}, {b}]" for a in rng for b in rng)
            mirror = ""
        if self.total:
            grad2 = "\n".join(f"g{a} = pw{a}[k]" for a in rng)
            fw2 = f"fw = pw{d}[k]" if self.needs_w else ""
        else:
            grad2 = "gr = pw0[k]\n" + grad
            fw2 = "fw = pw1[k]" if self.needs_w else ""
        body2 = "\n".join(part for part in (
            dvec, f"r2 = {r2}", fw2, grad2, tens,
            self._gather("pass2_pair"), mirror, "mj = m[j]",
            "\n".join(f"f{a} = " + " + ".join(f"t{a}{b} * g{b}" for b in rng) for a in rng),
            "\n".join(f"a{a} += mj * f{a}" for a in rng),
            # split rows: j's share, -m_i f_ij, is summed by pass2_reverse
            "\n".join(f"F{a}[k] = mi * f{a}" for a in rng) if self.split else "",
        ) if part)
        # every value of neighbour j that pass 2 reads comes from one packed row Q[j]
        # (written by the update, where these values are at hand), so a neighbour costs
        # one or two cache lines instead of one per array
        body2 = self._uniform_reads(body2)  # before packing: a uniform value needs no column
        body2, self.packed = _pack_neighbour_reads(body2, PASS2_ARRAYS + tuple(self.arrays))
        F_rows = "\n".join(f"F{a} = F[{a}]" for a in rng) if self.split else ""
        # split rows are [lower | upper] (neighbours.build_split): pass 2 runs the upper part
        row_begin = "nmid[i]" if self.split else "nstart[i]"
        row_end = "nstart[i + 1]"
        pack = "\n".join(f"Q[i, {c}] = {ref.replace('[j', '[i')}" for c, ref in enumerate(self.packed))
        p2 = f"""
@njit(parallel=True, cache=True, fastmath=PAIR_FASTMATH)
def pass2({args["pass2"]}):
    n = x.shape[0]
UNIFORM_PLACEHOLDER{_ind(pw_rows, 1)}{_ind(F_rows, 1)}{_ind(prm, 1)}    for i in prange(n):
{_ind(xi, 2)}{_ind(vi, 2)}        rhoi = rho[i]
        csi = cs[i]
        mi = m[i]
{_ind(chr(10).join(f"sr2i{a}{b} = sr2[i, {a}, {b}]" for a in rng for b in rng), 2)}{_ind(chr(10).join(f"a{a} = 0.0" for a in rng), 2)}{_ind(self._gather("pass2_init"), 2)}        # no branch in the loop body: a skin entry has gr = fw = 0 and adds nothing
        for k in range(np.uint64({row_begin}), np.uint64({row_end})):
            j = np.uint64(nidx[k])
{_ind(body2, 3)}{_ind(chr(10).join(f"acc[i, {a}] = a{a}" for a in rng), 2)}{_ind(self._gather("pass2_store"), 2)}"""
        if self.split:
            p2 += f"""

@njit(parallel=True, cache=True, fastmath=PAIR_FASTMATH)
def pass2_reverse(nstart, nmid, nmir, F, acc):
    # the lower entries of row j: its pairs evaluated on the upper part of the other row
    n = acc.shape[0]
{_ind(F_rows, 1)}    for j in prange(n):
{_ind(chr(10).join(f"b{a} = 0.0" for a in rng), 2)}        for q in range(np.uint64(nstart[j]), np.uint64(nmid[j])):
            k = np.uint64(nmir[q])
{_ind(chr(10).join(f"b{a} += F{a}[k]" for a in rng), 3)}{_ind(chr(10).join(f"acc[j, {a}] -= b{a}" for a in rng), 2)}"""
        up = up.replace("PACK_PLACEHOLDER", _ind(pack, 2).rstrip("\n"))

        # ---------- integration: kick, constraints, drift
        integ = f"""
@njit(parallel=True, cache=True)
def integrate({args["integrate"]}):
    n = x.shape[0]
{_ind(prm, 1)}    for i in prange(n):
{_ind(chr(10).join(f"ax{a} = acc[i, {a}]" for a in rng), 2)}{_ind(self._gather("accel"), 2)}{_ind(chr(10).join(f'''if vmask[i, {a}]:
    v[i, {a}] = vpres[i, {a}]
    x[i, {a}] += dt * vpres[i, {a}]
else:
    vn = v[i, {a}] + dt * ax{a}
    v[i, {a}] = vn
    x[i, {a}] += dt * (vn + xs[i, {a}])''' for a in rng), 2)}"""

        step_calls = self._gather("step")
        adv = f"""
@njit(cache=True)
def advance({_arglist(self.advance_args)}):
    n = x.shape[0]
    d = x.shape[1]
    done = 0
    status = 0
    ncols = 2 + d + (1 if d == 2 else 3) + 4 + ncond * d
    part = np.zeros((nblocks(n), ncols))
    red = np.zeros(ncols)
    cv = 2 + d + (1 if d == 2 else 3)
    reduce_state(x, v, m, rho, S, K, G, P, acc, cs, xref, cond, ncond, part, red)
    for s in range(nsteps):
        if t >= t_stop:
            break
        if half_skin >= 0.0 and math.sqrt(red[cv + 3]) > half_skin:
            status = 1
            break
        if dt_fixed > 0.0:
            dt = dt_fixed
        else:
            dt = cfl * h / red[cv + 2]
            if amax > 0.0:
                dt = min(dt, 0.25 * math.sqrt(h / amax))
        if t + dt > t_stop:
            dt = t_stop - t
        pass1({args["pass1"]})
        update({args["update"]})
        pass2({args["pass2"]})
{"        pass2_reverse(nstart, nmid, nmir, F, acc)" + chr(10) if self.split else ""}{_ind(step_calls, 2)}        integrate({args["integrate"]})
        t += dt
        # diagnostics: block reduction, deterministic for any thread count
        reduce_state(x, v, m, rho, S, K, G, P, acc, cs, xref, cond, ncond, part, red)
        amax = math.sqrt(red[cv + 1])
        vmax = math.sqrt(red[cv])
        diag[s, 0] = t
        diag[s, 1] = dt
        diag[s, 2] = red[0]
        diag[s, 3] = red[1]
        for c in range(2, cv):
            diag[s, 2 + c] = red[c]
        diag[s, NBASE - 1] = vmax
        for c in range(ncond * d):
            diag[s, NBASE + c] = red[cv + 4 + c]
        done += 1
        if not (vmax < vlimit) or not math.isfinite(red[1]):
            status = 2
            break
    return done, t, status, amax
"""
        nbase = 4 + d + (1 if d == 2 else 3) + 1
        head = f'''"""Generated by sphbench.stack (generator {GENERATOR_VERSION}): dim={d}, kernel={self.kernel},
terms={[t.name for t in self.terms]}. Do not edit: regenerated from the term set."""
import math
import numpy as np
from numba import njit, prange
from sphbench.kernels import {f}, {df}
from sphbench.diagnostics import nblocks, reduce_state
from sphbench.stack import FastMathFlags
{chr(10).join(t.imports for t in self.terms if t.imports)}
NBASE = {nbase}
PAIR_FASTMATH = FastMathFlags({PAIR_FASTMATH!r})
PACKED = {self.packed!r}
PARAMS = {self.params!r}
ARRAYS = {self.arrays!r}
'''
        return head + self._uniform_defs(self._uniform_reads(p1)) + up + self._uniform_defs(p2) + integ + adv

    def _uniform_reads(self, code: str) -> str:
        """Each pair function reads a uniform array's value once (``U_m = m[0]``) instead
        of ``m[j]`` per neighbour: a gather less per entry (pass 2 reads 13 values per
        neighbour otherwise)."""
        for name in self.uniform:
            code = re.sub(rf"\b{name}\[j\]", f"U_{name}", code)
        return code

    def _uniform_defs(self, code: str) -> str:
        """The function's ``U_<name> = <name>[0]`` lines, for the uniform values it reads."""
        defs = "".join(f"    U_{u} = {u}[0]\n" for u in self.uniform if f"U_{u}" in code)
        return code.replace("UNIFORM_PLACEHOLDER", defs)

    def _tl_reference(self, f, df) -> str:
        """The total Lagrangian form's set-up, run once on the reference positions X:
        grad0 W per list entry into pw[0:d], W0's shape value into pw[d], X_a - X_b into
        pw[d+1:2d+1], and
        B = M^-1 per particle (M = sum_b V0_b (X_b - X_a) (x) grad0 W_ab; I if singular)."""
        from .physics.total_lagrangian import _inverse

        d = self.dim
        rng = range(d)
        inv = _inverse("M", "I", d)
        return f"""
@njit(parallel=True, cache=True)
def tl_reference(X, nstart, nidx, h, wfac, Vtl, pw, Btl):
    n = X.shape[0]
    supp2 = 4.0 * h * h
    inv_h = 1.0 / h
    wfac_h = wfac / h
    for i in prange(n):
{_ind(chr(10).join(f"M{a}{b} = 0.0" for a in rng for b in rng), 2)}        for k in range(np.uint64(nstart[i]), np.uint64(nstart[i + 1])):
            j = np.uint64(nidx[k])
{_ind(chr(10).join(f"d{a} = X[i, {a}] - X[j, {a}]" for a in rng), 3)}            r2 = {" + ".join(f"d{a} * d{a}" for a in rng)}
            inside = (r2 < supp2) & (r2 > 0.0)
            r = math.sqrt(r2)
            q = r * inv_h
            gr = wfac_h * {df}(q) / r if inside else 0.0
{_ind(chr(10).join(f"pw[{a}, k] = gr * d{a}" for a in rng), 3)}            pw[{d}, k] = {f}(q) if inside else 0.0
{_ind(chr(10).join(f"pw[{d + 1 + a}, k] = d{a}" for a in rng), 3)}{_ind(chr(10).join(f"M{a}{b} -= Vtl[j] * d{a} * gr * d{b}" for a in rng for b in rng), 3)}{_ind(chr(10).join(inv), 2)}{_ind(chr(10).join(f"Btl[i, {a}, {b}] = I{a}{b}" for a in rng for b in rng), 2)}"""

    def packed_columns(self) -> int:
        """Columns of the packed neighbour array Q that the step needs."""
        if not hasattr(self, "packed"):
            self.source()
        return max(len(self.packed), 1)

    def module(self):
        """Write the source to the cache (once) and import it. A cached source that is
        not the generated text, or a numba cache file of it that cannot be read, is
        rebuilt with a warning (:func:`repair_cache`)."""
        src = self.source()
        key = hashlib.sha256(src.encode()).hexdigest()[:16]
        folder = cache_root() / "kernels"
        folder.mkdir(parents=True, exist_ok=True)
        name = f"sphbench_step_{key}"
        path = folder / f"{name}.py"
        if name in sys.modules:
            return sys.modules[name]
        repair_cache(path, src)
        spec = importlib.util.spec_from_file_location(name, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
        return mod


def repair_cache(path: Path, src: str) -> None:
    """Make the cached generated module ``path`` hold ``src`` and drop any numba cache
    file of it, or of the package's own compiled functions (checked once per process),
    that cannot be read: garbage there would otherwise raise SyntaxError or
    UnpicklingError at every start. Each repair prints one warning line."""
    try:
        current = path.read_text()
    except FileNotFoundError:
        current = None
    except (OSError, UnicodeDecodeError):  # unreadable: garbage
        current = ""
    if current != src:
        if current is not None:
            print(f"warning: cached kernel {path} does not hold its generated source: written again",
                  file=sys.stderr)
        for f in path.parent.glob(f"__pycache__/{path.stem}.*"):
            f.unlink(missing_ok=True)
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(src)
        os.replace(tmp, path)
    _drop_unreadable(path.parent / "__pycache__", f"{path.stem}.")
    from .store import clean_stale

    clean_stale(path.parent)  # sources half written by killed processes
    global _PACKAGE_CACHE_CHECKED
    if not _PACKAGE_CACHE_CHECKED:
        _PACKAGE_CACHE_CHECKED = True
        import numba

        pkg = Path(__file__).parent
        for folder in {pkg / "__pycache__", pkg / "physics" / "__pycache__"}:
            _drop_unreadable(folder, "")
        if numba.config.CACHE_DIR:
            for folder in Path(numba.config.CACHE_DIR).rglob("__pycache__"):
                _drop_unreadable(folder, "")


_PACKAGE_CACHE_CHECKED = False


def _drop_unreadable(folder: Path, prefix: str) -> None:
    """Remove the numba cache files (index ``.nbi`` and data ``.nbc``) under ``folder``
    whose names start with ``prefix`` and that numba could not read: an index that does
    not unpickle, or a data file that is not a whole pickle stream (checked opcode by
    opcode, nothing built). A function's index goes with its data, so numba compiles it
    again and writes both anew."""
    import pickle
    import pickletools

    if not folder.is_dir():
        return
    for index in folder.glob(f"{prefix}*.nbi"):
        stem = index.name[: -len(".nbi")]
        bad = None
        try:
            with open(index, "rb") as f:
                pickle.load(f)  # numba's version tag
                _, overloads = pickle.loads(f.read())
            for data in overloads.values():
                p = folder / data
                if p.exists():
                    for _ in pickletools.genops(p.read_bytes()):
                        pass
        except Exception as e:  # noqa: BLE001 - whatever numba would trip on
            bad = e
        if bad is not None:
            print(f"warning: numba cache of {stem} cannot be read ({type(bad).__name__}): removed, compiled again",
                  file=sys.stderr)
            index.unlink(missing_ok=True)
            for f in folder.glob(f"{stem}.*.nbc"):
                f.unlink(missing_ok=True)


def diag_columns(dim: int, cond_names: list[str]) -> list[str]:
    ax = "xyz"[:dim]
    cols = ["time", "dt", "kinetic_energy", "strain_energy"]
    cols += [f"momentum_{a}" for a in ax]
    cols += ["angular_momentum_z"] if dim == 2 else [f"angular_momentum_{a}" for a in "xyz"]
    cols += ["max_speed"]
    for c in cond_names:
        cols += [f"force_{c}_{a}" for a in ax]
    return cols
