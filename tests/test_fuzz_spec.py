"""Property-based fuzzing of the spec loader and of --set: mutated specs (wrong types,
missing sections, unknown keys, huge, negative, NaN and infinite numbers, empty strings,
invalid TOML, binary bytes) either load as a valid case or fail with a SpecError whose
every line names the file and a field; anything else (a traceback) fails the test.
In-process and without building scenes, so thousands of examples take seconds."""
import math
import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from sphbench.catalogue import SpecError, parse_set, parse_toml, read_toml, resolve_raw, to_toml, case_paths
from sphbench.cli import app

SOURCE = "fuzz.toml"
BASES = {name: read_toml(path) for name, path in case_paths().items()
         if name in ("plate_hole", "penalty_bounce", "indentation", "rubber_rings", "sliding_block")}
NAMES = sorted(BASES)
# 2,500 mutated tables, 1,500 corrupted files, 1,500 sets of --set and 300 through the
# command line: 5,800 mutated specs in all

# a line of a refusal: the file and a field (``fuzz.toml: bodies.plate.material.E: ...``), the
# file and its own problem (not TOML, not UTF-8), or the --set item and its problem
LINE = re.compile(r"^(fuzz\.toml: (TOML syntax error: |not a UTF-8 text file|a case is a table|\S[^\n]*?: \S)"
                  r"|--set \S[^\n]*?: \S)")

numbers = st.one_of(
    st.integers(min_value=-10, max_value=10), st.integers(), st.integers(min_value=2**63 - 2, max_value=2**80),
    st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([0.0, -0.0, -1.0, 1e-300, 1e300, 1e-4,
                                                                     math.inf, -math.inf, math.nan]))
scalars = st.one_of(numbers, st.booleans(), st.text(max_size=12), st.just(""), st.sampled_from(
    ["auto", "free", "kernel", "contact", "none", "rectangle", "disc", "polygon", "velocity", "force",
     "unstable", "../x", "a/b", "2.0", "true", "inf"]))
values = st.one_of(scalars, st.lists(scalars, max_size=4), st.lists(st.lists(numbers, max_size=4), max_size=4),
                   st.dictionaries(st.text(max_size=6), scalars, max_size=3))
keys = st.one_of(st.sampled_from(["E", "nu", "rho", "name", "kind", "size", "origin", "centre", "radius",
                                  "velocity", "spin", "t_end", "dt", "steps", "cfl", "frames", "mode", "bodies",
                                  "time", "physics", "kernel", "spacing", "dimension", "mu", "select", "side",
                                  "count", "lo", "hi", "vertices", "lattice_offset", "variants", "expect"]),
                 st.text(max_size=8))


def paths(d, prefix=()):
    """Every path into a nested dict/list (for picking the place to mutate)."""
    out = [prefix]
    if isinstance(d, dict):
        for k, v in d.items():
            out += paths(v, prefix + (k,))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            out += paths(v, prefix + (i,))
    return out


def at(d, path):
    for p in path:
        if not isinstance(d, (dict, list)):
            raise TypeError("not a table or list")
        d = d[p]
    return d


def clone(x):
    """A copy of a TOML tree (dicts, lists, scalars): much faster than copy.deepcopy."""
    if isinstance(x, dict):
        return {k: clone(v) for k, v in x.items()}
    if isinstance(x, list):
        return [clone(v) for v in x]
    return x


PATHS = {name: paths(BASES[name]) for name in NAMES}


@st.composite
def mutated(draw):
    """A catalogue spec with one to four mutations: a value replaced, a key deleted, an
    unknown key added, a table replaced by a scalar."""
    # the places come from a seeded random (chosen by hypothesis): strategies made per
    # example (sampled_from over this spec's paths) would cost more than the loading
    rnd = draw(st.randoms(use_true_random=False))
    name = rnd.choice(NAMES)
    spec = clone(BASES[name])
    for _ in range(rnd.randint(1, 4)):
        path = rnd.choice(PATHS[name])  # a path of the base; skipped where a mutation removed it
        action = rnd.choice(["replace", "replace", "delete", "add"])
        if not path:
            action = "add"
        try:
            parent = at(spec, path[:-1]) if path else spec
            node = at(spec, path)
        except (KeyError, IndexError, TypeError):
            continue
        if not isinstance(parent, (dict, list)):  # an earlier mutation put a scalar there
            continue
        if action == "replace":
            parent[path[-1]] = draw(values)
        elif action == "delete":
            del parent[path[-1]]
        elif isinstance(node, dict):
            node[draw(keys)] = draw(values)
        elif isinstance(node, list):
            node.append(draw(values))
    return spec


def check_outcome(fn):
    """fn() returns a Case, or raises SpecError with lines that each name the source and a field."""
    try:
        fn()
    except SpecError as e:
        lines = str(e).split("\n")
        assert lines and all(LINE.match(line) for line in lines), str(e)
        return "refused"
    return "valid"


def load(raw: dict, pick: int = 0):
    """Resolve one variant of a raw spec (the pick-th, cyclically), as load_all does each."""
    names = list(raw["variants"]) if isinstance(raw.get("variants"), dict) and raw["variants"] else [None]
    resolve_raw(raw, SOURCE, names[pick % len(names)])


def load_text(text: bytes, pick: int = 0):
    load(parse_toml(text, SOURCE), pick)


def toml_bytes(spec) -> bytes | None:
    try:
        return to_toml(spec).encode()
    except (TypeError, ValueError):  # a shape TOML cannot write (an array of tables mixed with values)
        return None


def fuzz(n):
    return settings(max_examples=n, deadline=None, suppress_health_check=list(HealthCheck), database=None)


@fuzz(2500)
@given(mutated(), st.integers(0, 20))
def test_mutated_specs_load_or_name_the_field(spec, pick):
    check_outcome(lambda: load(spec, pick))


TEXTS = {name: to_toml(BASES[name]).encode() for name in NAMES}
chunks = st.binary(min_size=1, max_size=6) | st.sampled_from(
    [b"=", b"[", b"]", b"\"", b"\n", b"inf", b"nan", b"\xff", b"\xe9", b"\x00", b"[[bodies]]\n"])


@fuzz(1500)
@given(st.randoms(use_true_random=False), st.lists(chunks, min_size=1, max_size=6))
def test_corrupted_bytes_load_or_name_the_file(rnd, edits):
    """Invalid TOML and binary bytes: random byte edits of a catalogue file."""
    text = bytearray(TEXTS[rnd.choice(NAMES)])
    for chunk in edits:
        pos = rnd.randint(0, len(text))
        what = rnd.choice(["insert", "delete", "replace"])
        if what == "insert":
            text[pos:pos] = chunk
        elif what == "delete":
            del text[pos:pos + len(chunk)]
        else:
            text[pos:pos + len(chunk)] = chunk
    check_outcome(lambda: load_text(bytes(text), rnd.randint(0, 20)))


# the dotted keys of each base (list entries by index, as --set addresses them)
REAL = {name: [".".join(str(p) for p in path) for path in paths({k: v for k, v in BASES[name].items()
                                                                  if k != "variants"}) if path] for name in NAMES}
raw_values = st.sampled_from(["inf", "-inf", "nan", "1e400", "0", "-1", "true", '"2.0"', "[1, 2, 3]", "[nan, 0]",
                              "{a = 1}", "", "[", "x y", "1e-4", "2**70", "[[1]]"]) | st.text(max_size=10)


@fuzz(1500)
@given(st.randoms(use_true_random=False), st.lists(st.tuples(keys, raw_values), min_size=1, max_size=3))
def test_set_overrides_load_or_name_the_field(rnd, drawn):
    """--set with real and made-up dotted keys and TOML (or bare-word) values."""
    name = rnd.choice(NAMES)
    base = BASES[name]
    items = []
    for made_up, raw in drawn:
        real = rnd.choice(REAL[name])
        key = rnd.choice([real, real, f"{real}.{made_up}", made_up])
        items.append(f"{key}={raw}" if rnd.random() < 0.9 else raw)
    variants = list(base.get("variants") or {}) or [None]
    variant = rnd.choice(variants)

    def go():
        overrides = parse_set(items)
        resolve_raw(base, SOURCE, variant, overrides)

    check_outcome(go)


@fuzz(300)
@given(mutated())
def test_the_cli_gives_one_line_per_problem_and_a_non_zero_exit(tmp_path_factory, spec):
    """Through `sphbench show FILE` (typer's CliRunner, in-process): exit 0 and a spec, or
    exit 2 with every stderr line an error naming the file; never a traceback."""
    text = toml_bytes(spec)
    if text is None:
        return
    path = tmp_path_factory.mktemp("fuzz") / SOURCE
    path.write_bytes(text)
    r = CliRunner().invoke(app, ["show", str(path)])
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    if r.exit_code == 0:
        assert r.stdout.startswith("# variant: ")
    else:
        assert r.exit_code == 2
        err = r.stderr.strip().split("\n")
        assert err and all(line.startswith(f"error: {path}: ") for line in err), r.stderr


def test_the_fuzzed_loader_refuses_and_accepts():
    """The outcomes above are not all one kind: the base specs load, and a known bad value
    is refused (guards against a check that passes everything or nothing)."""
    for name in NAMES:
        for pick in range(len(BASES[name].get("variants") or [None])):
            assert check_outcome(lambda: load_text(to_toml(BASES[name]).encode(), pick)) == "valid"
    bad = clone(BASES["plate_hole"])
    bad["spacing"] = math.nan
    assert check_outcome(lambda: load_text(to_toml(bad).encode())) == "refused"
    assert check_outcome(lambda: resolve_raw(BASES["plate_hole"], SOURCE, None, parse_set(["spacing=[1"]))) \
        == "refused"


def test_a_control_character_in_a_key_stays_on_its_error_line(tmp_path):
    # found by the fuzz test above: a variant named "\x1e" (a record separator, which
    # str.splitlines treats as a line break) split its one error over two lines
    spec = read_toml(case_paths()["penalty_bounce"])
    spec["variants"]["\x1e"] = 0
    path = tmp_path / SOURCE
    path.write_text(to_toml(spec))
    r = CliRunner().invoke(app, ["show", str(path)])
    assert r.exit_code == 2
    err = r.stderr.strip().split("\n")
    assert len(err) == 1 and err[0].startswith(f"error: {path}: variants.\\x1e: "), r.stderr


@pytest.mark.parametrize("speed", ["1.3407807929942597e+154", "1.7e308"])
def test_a_speed_whose_square_overflows_is_an_estimate_not_a_traceback(tmp_path, speed):
    # found by the fuzz test above (a variant's velocity 1.34e154): its square overflowed,
    # the estimate's dt was 0 and `sphbench show` died of a ZeroDivisionError
    path = tmp_path / SOURCE
    path.write_text(to_toml({"name": "fast", "dimension": 2, "spacing": 1.0, "time": {"t_end": 10.0},
                             "bodies": [{"name": "b", "velocity": [float(speed), float(speed)],
                                         "geometry": {"shape": {"kind": "rectangle", "origin": [0.0, 0.0],
                                                                "size": [4.0, 4.0]}}}]}))
    r = CliRunner().invoke(app, ["show", str(path)])
    assert r.exit_code == 0, r.output
    assert r.stdout.splitlines()[1].startswith("# estimate: about 16 particles, ")
    r = CliRunner().invoke(app, ["run", "--spec", str(path)])
    assert r.exit_code == 2 and "time.t_end: about " in r.stderr and "steps, above the limit" in r.stderr
