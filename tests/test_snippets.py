"""The terms' snippet contract (physics/base.py): every pair snippet of every term, in 2D
and 3D, is straight-line code on the declared names; the generated pair loops have no
branch; the generated functions' signatures and calls come from the stack's tuples."""
from __future__ import annotations

import ast
import dataclasses

import pytest
from typer.testing import CliRunner

from sphbench.catalogue import case_paths, load_all, resolve
from sphbench.cli import app
from sphbench.physics.base import PAIR_POINTS, BuildContext, Term, check_pair_snippet, pair_scope
from sphbench.scene import TERM_FACTORIES, build_scene
from sphbench.spec import Physics
from sphbench.stack import ADVANCE_ARGS, PASS1_ARGS, PASS2_ARGS, Stack
from tests.helpers import block_case


def _catalogue_cases():
    """Every catalogue variant, and the total form with its quadratic fit where no
    variant uses that yet."""
    out = [c for p in case_paths().values() for c in load_all(str(p))]
    if "quadratic" in Physics.model_fields and not any(c.physics.quadratic for c in out):
        out.append(resolve("plate_hole", "total", {"physics": {"quadratic": {"stabilisation": 1.0}}}))
    return out


def _term_sets():
    """One list of terms per distinct term set of the catalogue (the factories' order)."""
    seen, sets = set(), []
    for c in _catalogue_cases():
        terms = [t for t in (f(c) for f in TERM_FACTORIES) if t is not None]
        key = tuple(t.name for t in terms)
        if key not in seen:
            seen.add(key)
            sets.append((c, terms))
    return sets


TERM_SETS = _term_sets()


@pytest.mark.parametrize("d", [2, 3])
def test_every_pair_snippet_keeps_the_contract(d):
    """Each term's pass1_pair / pass2_pair, in the build context of each catalogue term set
    made for d = 2 and 3, parses, has no branch or loop and reads only declared names."""
    checked = set()
    for case, terms in TERM_SETS:
        stack = Stack(d, case.kernel.kind, terms)
        for t in stack.terms:
            for point in PAIR_POINTS:
                check_pair_snippet(t, point, stack.ctx, stack.arrays)
                if getattr(t, point)(stack.ctx).strip():
                    checked.add((t.name, point))
    # the snippets that exist are checked (not an empty loop): viscosity, XSPH, artificial
    # stress, the gradient correction and the total form all have pair code
    assert {("viscosity", "pass2_pair"), ("xsph", "pass1_pair"), ("artificial_stress", "pass2_pair"),
            ("gradient_correction", "pass1_pair"), ("total_lagrangian", "pass1_pair")} <= checked


def test_every_term_factory_is_covered():
    """Every factory of scene.TERM_FACTORIES makes a term in some catalogue case, so the
    contract test above sees every term's snippets."""
    made = {f for c in _catalogue_cases() for f in TERM_FACTORIES if f(c) is not None}
    missing = [f"{f.__module__}.{f.__name__}" for f in TERM_FACTORIES if f not in made]
    assert not missing, f"no catalogue case enables {missing}"


def _inner_loops(src: str, fname: str):
    fn = next(n for n in ast.parse(src).body if isinstance(n, ast.FunctionDef) and n.name == fname)
    return [n for n in ast.walk(fn) if isinstance(n, ast.For) and getattr(n.target, "id", "") == "k"]


@pytest.mark.parametrize("d", [2, 3])
def test_generated_pair_loops_have_no_branch(d):
    """The neighbour loops of pass 1 and pass 2 as generated (the stack's code and every
    term's together) are straight-line: only assignments."""
    for case, terms in TERM_SETS:
        src = Stack(d, case.kernel.kind, terms).source()
        for fname in ("pass1", "pass2"):
            loops = _inner_loops(src, fname)
            assert len(loops) == 1, (case.name, fname)
            bad = [type(s).__name__ for s in loops[0].body if not isinstance(s, (ast.Assign, ast.AugAssign))]
            assert not bad, (case.name, case.variant, fname, bad)


class _Pair(Term):
    """A test term whose pass2_pair is given source."""

    code = ""

    def pass2_pair(self, ctx):
        return self.code


def _bad(code: str, **kw) -> _Pair:
    t = _Pair("probe", **kw)
    t.code = code
    return t


CTX = BuildContext(dim=2)


def test_contract_accepts_selects_and_own_temporaries():
    t = _bad("pv = vi0 - v[j, 0]\npw_ = min(pv, 0.0) if r2 > 0.0 else 0.0\nt00 += P_k * pw_ * fw", values={"k": 1.0},
             needs_w=True)
    check_pair_snippet(t, "pass2_pair", CTX, ())


@pytest.mark.parametrize("code, msg", [
    ("if r2 > 0.0:\n    t00 += 1.0", "branch"),
    ("for q in range(2):\n    t00 += 1.0", "branch"),
    ("while r2 > 1.0:\n    r2 = 0.5", "branch"),
    ("t00 += sum(q for q in (d0, d1))", "comprehension"),
    ("t00 += foo * d0", "'foo'"),
    ("t00 += fw", "'fw'"),  # fw without needs_w
    ("t10 += d0", "'t10'"),  # only a <= b in a symmetric pair tensor
    ("g0 = 2.0 * g0", "'g0'"),  # the stack's gradient is read-only
    ("R[i, 0, 0] = d0", "array"),
    ("t00 += inv_h", "'inv_h'"),  # a pass-1 name, not set in pass 2
    ("q2 += d0", "'q2'"),  # a sum nobody started
])
def test_contract_refuses(code, msg):
    with pytest.raises(ValueError, match=msg) as e:
        check_pair_snippet(_bad(code), "pass2_pair", CTX, ("R",))
    assert "term 'probe', pass2_pair" in str(e.value) and "\n" not in str(e.value)


def test_scope_follows_the_context():
    upd, _ = pair_scope("pass1_pair", BuildContext(dim=3), needs_w=True)
    tot, _ = pair_scope("pass1_pair", BuildContext(dim=3, formulation="total"), needs_w=True)
    assert {"r", "q", "gr", "g2", "d2", "fw", "u2", "vol"} <= upd and "pw6" not in upd
    assert {"g2", "pw6", "fw"} <= tot and not {"r", "q", "gr"} & tot
    read, write = pair_scope("pass2_pair", BuildContext(dim=2, symmetric_pair_tensor=False), needs_w=False)
    assert {"t10", "a1"} <= write and "fw" not in read and "u0" not in read


def test_the_stack_refuses_a_term_that_breaks_the_contract():
    case = block_case(4, 4)
    with pytest.raises(ValueError, match=r"term 'probe', pass2_pair .*'foo'"):
        build_scene(case, extra_terms=[_bad("t00 += foo")]).stack.source()


def test_build_context_is_frozen_and_terms_are_not_changed():
    sc = build_scene(block_case(4, 4, physics={"artificial_stress": {"eps": 0.3, "n": 4, "pairs": "all"}}))
    before = [dataclasses.asdict(t) for t in sc.stack.terms]
    sc.stack.source()
    assert [dataclasses.asdict(t) for t in sc.stack.terms] == before
    with pytest.raises(dataclasses.FrozenInstanceError):
        sc.stack.ctx.dim = 3


def test_signatures_and_calls_come_from_the_tuples():
    sc = build_scene(block_case(4, 4, physics={"artificial_stress": {"eps": 0.3, "n": 4, "pairs": "all"}}))
    st = sc.stack
    tree = ast.parse(st.source())
    fns = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert tuple(a.arg for a in fns["advance"].args.args) == st.advance_args == ADVANCE_ARGS + tuple(st.arrays)
    calls = {n.func.id: tuple(a.id for a in n.args) for n in ast.walk(fns["advance"])
             if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id in fns}
    for name, names in (("pass1", PASS1_ARGS), ("pass2", PASS2_ARGS)):
        assert tuple(a.arg for a in fns[name].args.args) == names + tuple(st.arrays) == calls[name]
    for name in ("update", "integrate"):
        assert tuple(a.arg for a in fns[name].args.args) == calls[name]
    with pytest.raises(ValueError, match=r"advance arguments: missing \['amax'\]"):
        st.call_args("advance", {a: 0 for a in ADVANCE_ARGS if a != "amax"}, {})
    with pytest.raises(ValueError, match=r"unknown \['velocity'\]"):
        st.call_args("pass1", {**{a: 0 for a in PASS1_ARGS}, "velocity": 0}, {})
    assert st.call_args("pass1", {a: a for a in PASS1_ARGS}, {"R": "R"}) == list(PASS1_ARGS) + ["R"]


def test_show_code_marks_each_terms_block():
    r = CliRunner().invoke(app, ["show", "penalty_bounce", "--variant", "penalty", "--code"])
    assert r.exit_code == 0, r.output
    src = r.output.split("\n", 1)[1]
    ast.parse(src)  # the printed text is the module
    for mark in ("# term viscosity: pass2_pair", "# term xsph: pass1_pair", "# term artificial_stress: update_sigma",
                 "# term contact: step"):
        assert mark in src
    assert "def advance(" in src
