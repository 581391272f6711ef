"""The record a physics term hands to the stack, the build context the stack hands back,
and the contract of the pair snippets (the names they may use, no branches).

A term contributes code snippets to fixed insertion points of the generated
step plus the scalar parameters and per-particle arrays it reads. Every snippet
method takes the :class:`BuildContext` of the step being generated (dimension,
formulation, symmetry of the pair tensor), so one term serves 2D and 3D and both
formulations; a term is made once by its ``build(case)`` factory and never
changed afterwards.

Insertion points, in step order:
    pass1_init / pass1_pair / pass1_store    velocity gradient + density pass
    update                                   per particle, after the Jaumann/Hooke
                                             update of S and before sigma is formed
    update_sigma                             per particle, after sigma (and sr2) are set
    pass2_init / pass2_pair / pass2_store    acceleration pass; pass2_pair may add to
                                             the pair tensor t{a}{b} or to acc a{a}
                                             (with ctx.symmetric_pair_tensor, only
                                             to t{a}{b} with a <= b)
    step                                     inside the time loop, after pass2, before
                                             integration (e.g. contact forces)
    accel                                    per particle acceleration additions in the
                                             integration loop (``ax{a}``)

The pair snippets (pass1_pair, pass2_pair) run inside the vectorised neighbour loops;
:data:`PAIR_SCOPE` declares the names they may use and :func:`check_pair_snippet`, which
the stack applies to every pair snippet it emits, holds them to it.
"""
from __future__ import annotations

import ast
import textwrap
from dataclasses import dataclass, field
from typing import ClassVar


@dataclass(frozen=True)
class BuildContext:
    """What the generated step is built for. The stack decides it from the scene's
    terms (a term's declarations below) and passes it to every snippet method."""

    dim: int  # 2 or 3
    kernel: str = "cubic_spline"
    # "updated", or "total" when a term sets ``total_lagrangian`` (physics/total_lagrangian.py):
    # the pair loops read the reference kernel from the list's cache
    formulation: str = "updated"
    # every term keeps sr2 symmetric: pass2_pair adds only to t{a}{b} with a <= b and
    # the stack mirrors the rest
    symmetric_pair_tensor: bool = True
    # some term needs the kernel value: fw is computed in the pair loops
    needs_w: bool = False
    # pass 2 runs on split rows, each pair once (neighbours.build_split)
    split: bool = False

    @property
    def total(self) -> bool:
        return self.formulation == "total"


@dataclass
class Term:
    name: str
    values: dict[str, float] = field(default_factory=dict)  # scalar params -> P_<name>
    arrays: tuple[str, ...] = ()  # extra per-particle arrays passed through the step
    needs_w: bool = False  # the pair loops need the kernel value fw (W = wfac * fw)
    imports: str = ""
    stored: tuple[str, ...] = ()  # (n,) arrays of ``arrays`` written to every frame as (time, particle) variables
    # False when the term makes sr2 (hence the pass-2 pair tensor) non-symmetric
    keeps_sr2_symmetric: bool = True
    # True for the term that switches the base loops to the total Lagrangian form
    total_lagrangian: ClassVar[bool] = False
    # every pass-2 contribution of the term goes through the pair tensor t{a}{b}
    # (symmetric in i, j): then the pair's force on j is minus that on i, and the stack
    # may evaluate each pair once (split rows). False for a term that adds to a{a}.
    pair_antisymmetric = True  # a class attribute (not a field): a subclass may make it a property
    # True for a term that reads the kernel rows of rigidly held members (scene.rigid_members)
    # in its step or rebuild; while none does, the kernel list leaves their inner pairs out
    reads_rigid_rows = False

    def pass1_init(self, ctx: BuildContext) -> str:
        return ""

    def pass1_pair(self, ctx: BuildContext) -> str:
        return ""

    def pass1_store(self, ctx: BuildContext) -> str:
        return ""

    def update(self, ctx: BuildContext) -> str:
        return ""

    def update_sigma(self, ctx: BuildContext) -> str:
        return ""

    def pass2_init(self, ctx: BuildContext) -> str:
        return ""

    def pass2_pair(self, ctx: BuildContext) -> str:
        return ""

    def pass2_store(self, ctx: BuildContext) -> str:
        return ""

    def step(self, ctx: BuildContext) -> str:
        return ""

    def accel(self, ctx: BuildContext) -> str:
        return ""

    def scene_arrays(self, scene) -> dict:
        """Initial values of this term's ``arrays`` that are not (n, d, d) zeros
        (any shape and dtype); called once by scene.build_scene."""
        return {}

    def rebuild(self, sim) -> None:
        """Called by Simulation.rebuild after the kernel neighbour list is rebuilt
        (``sim.nlist``): a term may rebuild lists of its own here and store them in
        ``sim.state.extra`` under names in its ``arrays`` (same dtype and rank each
        time, so the compiled step is reused)."""
        return None


# ---------------------------------------------------------------- the pair snippets' contract
# The pair snippets (pass1_pair, pass2_pair) are pasted into the neighbour loops, which
# LLVM vectorises only while they are straight-line code: no ``if``, loop or other block
# statement (a condition is a select, ``a if c else b``, or min/max), and no store to an
# array (a snippet sums into scalars; pass{1,2}_store writes them). Besides the names in
# the table below, a snippet may read its own temporaries once assigned, the names its
# term's pass{1,2}_init assigned (its sums), its parameters P_<name>, the per-particle
# arrays of the stack's terms (``name[i, ...]``, ``name[j, ...]``) and PAIR_BUILTINS.
# It may assign only its own names and the stack's names marked writable.
#
# name, passes it is set in, formulation ("" both), writable, meaning; {a}, {b} run over
# the components 0 .. d-1, {r} over the rows of the list's cache
PAIR_SCOPE = (
    ("i", "12", "", False, "the particle whose sums are formed (gather form: only row i is written)"),
    ("j", "12", "", False, "the neighbour (unsigned: index arithmetic only with unsigned values)"),
    ("k", "12", "", False, "the list entry (unsigned)"),
    ("h", "12", "", False, "the smoothing length"),
    ("wfac", "12", "", False, "the kernel's factor: W = wfac * fw"),
    ("xi{a}", "12", "", False, "x_i"),
    ("vi{a}", "12", "", False, "v_i"),
    ("rhoi", "12", "", False, "rho_i"),
    ("d{a}", "12", "", False, "x_i - x_j, current positions"),
    ("r2", "12", "", False, "|d|^2"),
    ("g{a}", "12", "", False, "grad_i W_ij (the reference gradient grad0 W_ij in the total form)"),
    ("fw", "12", "", False, "the kernel's shape value (W = wfac * fw; W0 in the total form): for a term with needs_w"),
    ("x", "12", "", False, "array: positions"),
    ("v", "12", "", False, "array: velocities"),
    ("m", "12", "", False, "array: masses"),
    ("rho", "12", "", False, "array: densities"),
    ("inside", "1", "updated", False, "the entry lies inside the support 2h, at r > 0"),
    ("r", "1", "updated", False, "|d|"),
    ("q", "1", "updated", False, "r / h"),
    ("dfw", "1", "updated", False, "the shape function's derivative at q"),
    ("gr", "12", "updated", False, "(dW/dr) / r, 0 beyond the support (a skin entry adds nothing)"),
    ("pw{r}", "12", "total", False, "the reference list's cache per entry: rows 0..d-1 grad0 W, d W0's shape "
     "value, d+1+a the component a of X_i - X_j"),
    ("inv_h", "1", "", False, "1 / h"),
    ("u{a}", "1", "", False, "v_j - v_i"),
    ("vol", "1", "", False, "m_j / rho_j (V0_j in the total form)"),
    ("csi", "2", "", False, "c_i, the sound speed of i"),
    ("mi", "2", "", False, "m_i"),
    ("sr2i{a}{b}", "2", "", False, "sigma_i / rho_i^2, the pass-2 stress of i"),
    ("cs", "2", "", False, "array: sound speeds"),
    ("sr2", "2", "", False, "array: sigma / rho^2 (the pass-2 stress)"),
    ("t{a}{b}", "2", "", True, "the pair tensor sr2_i + sr2_j: a term adds to it (only a <= b when "
     "ctx.symmetric_pair_tensor; the stack mirrors the rest); the pair's force is m_j t g"),
    ("a{a}", "2", "", True, "i's acceleration sum: a term that adds to it sets pair_antisymmetric = False"),
)
PAIR_BUILTINS = frozenset({"math", "min", "max", "abs"})
PAIR_POINTS = {"pass1_pair": ("1", "pass1_init"), "pass2_pair": ("2", "pass2_init")}


def pair_scope(point: str, ctx: BuildContext, needs_w: bool) -> tuple[frozenset[str], frozenset[str]]:
    """The stack's names a term's ``point`` snippet may read, and those it may assign
    (PAIR_SCOPE expanded for the context; ``fw`` only for a term with ``needs_w``)."""
    npass = PAIR_POINTS[point][0]
    d = ctx.dim
    read, write = set(), set()
    for name, passes, form, writable, _ in PAIR_SCOPE:
        if npass not in passes or (form and form != ctx.formulation) or (name == "fw" and not needs_w):
            continue
        if "{r}" in name:
            names = [name.replace("{r}", str(r)) for r in range(2 * d + 1)]
        elif "{b}" in name:
            names = [name.format(a=a, b=b) for a in range(d) for b in range(d)
                     if not (name.startswith("t") and ctx.symmetric_pair_tensor and b < a)]
        elif "{a}" in name:
            names = [name.format(a=a) for a in range(d)]
        else:
            names = [name]
        read.update(names)
        if writable:
            write.update(names)
    return frozenset(read), frozenset(write)


def _assigned(code: str) -> set[str]:
    """The plain names a snippet assigns anywhere."""
    return {n.id for n in ast.walk(ast.parse(code)) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}


def check_pair_snippet(term: Term, point: str, ctx: BuildContext, arrays) -> None:
    """Raise ValueError (naming the term) unless the term's ``point`` snippet keeps the
    contract above: straight-line code, reading only names in its scope, assigning only
    its own names and the stack's writable ones, storing to no array. ``arrays``: the
    per-particle arrays of the stack's terms."""
    code = textwrap.dedent(getattr(term, point)(ctx)).strip("\n")
    if not code:
        return
    where = f"term {term.name!r}, {point} (d = {ctx.dim}, {ctx.formulation} form)"

    def fail(msg: str, node=None):
        line = f" at line {node.lineno}" if node is not None and hasattr(node, "lineno") else ""
        raise ValueError(f"{where}: {msg}{line} (the pair snippet contract: physics/base.py PAIR_SCOPE)")

    try:
        tree = ast.parse(code)
        own = _assigned(textwrap.dedent(getattr(term, PAIR_POINTS[point][1])(ctx)))
    except SyntaxError as e:
        raise ValueError(f"{where}: not valid Python: {e}") from None
    read, write = pair_scope(point, ctx, term.needs_w)
    readable = read | own | {f"P_{p}" for p in term.values} | set(arrays) | PAIR_BUILTINS
    local: set[str] = set()

    def loads(node):
        for n in ast.walk(node):
            if isinstance(n, (ast.comprehension, ast.Lambda, ast.NamedExpr)):
                fail(f"a {type(n).__name__} (a loop or a function) in a pair loop", n)
        for n in ast.walk(node):
            if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load) and n.id not in readable | local:
                fail(f"reads {n.id!r}, which is not in its scope", n)

    for stmt in tree.body:
        if isinstance(stmt, ast.Expr):
            loads(stmt.value)
            continue
        if not isinstance(stmt, (ast.Assign, ast.AugAssign)):
            fail(f"a branch or block statement ({type(stmt).__name__}); write a condition as a select "
                 "(a if c else b) or with min / max", stmt)
        loads(stmt.value)
        targets = stmt.targets if isinstance(stmt, ast.Assign) else [stmt.target]
        for tgt in targets:
            for n in ast.walk(tgt):
                if isinstance(n, (ast.Subscript, ast.Attribute, ast.Starred)):
                    fail("stores to an array (a pair snippet sums into scalars; pass*_store writes them)", stmt)
                if not isinstance(n, ast.Name):
                    if not isinstance(n, (ast.Tuple, ast.List, ast.Store)):
                        fail(f"an unexpected assignment target ({type(n).__name__})", stmt)
                    continue
                if isinstance(stmt, ast.AugAssign) and n.id not in readable | local:
                    fail(f"adds to {n.id!r}, which is not assigned before", stmt)
                if n.id in read and n.id not in write:
                    fail(f"assigns {n.id!r}, a name of the stack's that a term only reads", stmt)
                if n.id in PAIR_BUILTINS or n.id in arrays:
                    fail(f"assigns {n.id!r}, which is not its own", stmt)
                local.add(n.id)
