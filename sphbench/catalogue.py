"""Find, load, override and validate case specs; expand variants and sweeps.

A case file is TOML. A ``[variants.NAME]`` table holds overrides applied on top of
the base case; ``sphbench run CASE`` runs every variant (or the base case when
there are none). Overrides are nested tables or dotted keys:

* tables merge key by key, scalars and arrays replace;
* a list of named tables (``bodies``) is addressed by name:
  ``bodies.ball.velocity = [0.1, 0]``;
* other lists are addressed by index: ``interactions.0.mu = 0.4``;
* ``false`` in place of a table switches that term off: ``physics.xsph = false``.
"""
from __future__ import annotations

import copy
import hashlib
import json
import math
import os
import tomllib
from pathlib import Path

from pydantic import ValidationError

from .spec import Case

ROOT = Path(__file__).resolve().parent.parent
ENV_CATALOGUE = "SPHBENCH_CATALOGUE"


def builtin_catalogue() -> Path:
    """The catalogue that ships with sphbench: the package data ``sphbench._catalogue``
    (the top-level ``catalogue/`` folder of the source tree, mapped into the package by
    pyproject.toml, in editable and non-editable installs alike), or, from a checkout
    whose install predates that mapping, the source tree's ``catalogue/``."""
    import importlib.util

    try:
        spec = importlib.util.find_spec("sphbench._catalogue")
    except ImportError:
        spec = None
    for loc in (spec.submodule_search_locations or []) if spec is not None else []:
        if any(Path(loc).glob("*.toml")):
            return Path(loc).resolve()
    return ROOT / "catalogue"


CATALOGUE = builtin_catalogue()


def user_catalogues() -> list[Path]:
    """Folders of the user's own cases, searched before the built-in catalogue: those of
    ``$SPHBENCH_CATALOGUE`` (separated by ``os.pathsep``; ``sphbench --catalogue DIR``
    sets it). Each holds ``*.toml`` cases and optionally ``sweeps/*.toml``."""
    return [Path(d).expanduser().resolve() for d in os.environ.get(ENV_CATALOGUE, "").split(os.pathsep) if d]


def check_user_catalogues() -> None:
    """SpecError naming ``$SPHBENCH_CATALOGUE`` when one of its folders does not exist."""
    for d in user_catalogues():
        if not d.is_dir():
            raise SpecError(f"{ENV_CATALOGUE}: {d} is not a folder")


class SpecError(ValueError):
    """A bad case spec; str() is one line per problem, each naming the field."""


def case_paths() -> dict[str, Path]:
    """Case files by name: the user catalogues' (first wins), then the built-in ones."""
    out = {p.stem: p for p in CATALOGUE.glob("*.toml")}
    for d in reversed(user_catalogues()):
        out.update({p.stem: p for p in d.glob("*.toml")})
    return dict(sorted(out.items()))


def find_case(name_or_path: str) -> Path:
    p = Path(name_or_path)
    if p.suffix == ".toml" or p.parent != Path("."):  # a path, not a catalogue name
        if p.is_dir():
            raise SpecError(f"{name_or_path}: is a folder, not a case file")
        if p.exists():
            return p
        raise SpecError(f"{name_or_path}: no such file")
    paths = case_paths()
    if name_or_path in paths:
        return paths[name_or_path]
    raise SpecError(f"case: unknown case {name_or_path!r} (known: {', '.join(paths) or 'none'})")


def read_toml(path: Path) -> dict:
    try:
        with open(path, "rb") as f:
            data = f.read()
    except IsADirectoryError:
        raise SpecError(f"{path}: is a folder, not a case file") from None
    except OSError as e:
        raise SpecError(f"{path}: cannot read: {e.strerror or e}") from None
    return parse_toml(data, str(path))


def parse_toml(data: bytes, source: str) -> dict:
    """TOML bytes -> dict; a file that is not UTF-8 text or not TOML is a SpecError naming it."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise SpecError(f"{source}: not a UTF-8 text file (byte 0x{data[e.start]:02x} at offset {e.start}); "
                        f"a case file is UTF-8 TOML") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"{source}: TOML syntax error: {_one_line(str(e))}") from None
    except RecursionError:
        raise SpecError(f"{source}: TOML syntax error: nested too deeply") from None


def _one_line(text: str) -> str:
    return " ".join(str(text).split("\n")).replace("\r", " ")


def merge(base, over, where=""):
    """Deep-merge ``over`` into a copy of ``base`` (rules in the module doc)."""
    out = copy.deepcopy(base)
    for k, v in over.items():
        here = f"{where}{k}"
        cur = out.get(k) if isinstance(out, dict) else None
        if v is False and (isinstance(cur, dict) or cur is None):
            out[k] = None  # a term switched off (None, not absent: absent means the default)
        elif isinstance(v, dict) and isinstance(cur, dict):
            out[k] = merge(cur, v, here + ".")
        elif isinstance(v, dict) and isinstance(cur, list) and all(k2.isascii() and k2.isdigit() for k2 in v):
            lst = list(cur)
            for k2, sub in v.items():
                i = int(k2)
                if i >= len(lst):
                    raise SpecError(f"{here}.{k2}: index out of range (have {len(lst)})")
                lst[i] = merge(lst[i], sub, f"{here}.{k2}.") if isinstance(sub, dict) and isinstance(lst[i], dict) else sub
            out[k] = lst
        elif isinstance(v, dict) and isinstance(cur, list) and all(isinstance(e, dict) and isinstance(e.get("name"), str)
                                                                    for e in cur):
            items = {e["name"]: i for i, e in enumerate(cur)}
            lst = list(cur)
            for nm, sub in v.items():
                if nm not in items:
                    raise SpecError(f"{here}.{nm}: no entry named {nm!r} (have: {', '.join(items)})")
                if not isinstance(sub, dict):
                    raise SpecError(f"{here}.{nm}: expected a table of keys to override, not {sub!r}")
                lst[items[nm]] = merge(lst[items[nm]], sub, f"{here}.{nm}.")
            out[k] = lst
        else:
            out[k] = copy.deepcopy(v)
    return out


def parse_set(items: list[str]) -> dict:
    """``["a.b=1", "c=[1,2]"]`` -> nested dict; values are TOML literals (bare
    words are taken as strings)."""
    out: dict = {}
    for item in items or []:
        if "=" not in item:
            raise SpecError(f"--set {item!r}: expected key=value")
        key, raw = item.split("=", 1)
        key = key.strip()
        parts = [p.strip() for p in key.split(".")]
        if not all(parts):
            raise SpecError(f"--set {key!r}: every part of a dotted key must be non-empty")
        try:
            val = tomllib.loads(f"v = {raw.strip()}")["v"]
        except (tomllib.TOMLDecodeError, RecursionError):
            val = raw.strip()
        node = out
        for k, p in enumerate(parts[:-1]):
            node = node.setdefault(p, {})
            if not isinstance(node, dict):
                raise SpecError(f"--set {key}: {'.'.join(parts[:k + 1])} is already set to a value")
        if isinstance(node.get(parts[-1]), dict):
            raise SpecError(f"--set {key}: its keys are already set one by one")
        node[parts[-1]] = val
    return out


def format_validation(err: ValidationError, source: str, data: dict) -> str:
    """One line per field: ``source: dotted.field: message``; list entries with a name
    are shown by name, the branch names of tagged unions are left out, and the errors
    of one field (one per branch of a union) share its line."""
    by_field: dict[str, list[str]] = {}
    for e in err.errors():
        loc = []
        node = data
        tagged = None
        parts = e["loc"]
        for i, part in enumerate(parts):
            last = i == len(parts) - 1
            if isinstance(part, int):
                if isinstance(node, list) and 0 <= part < len(node):
                    item = node[part]
                    # show bodies by name rather than index where we can
                    name = item.get("name") if isinstance(item, dict) else None
                    loc.append(_shown(name) if isinstance(name, str) and name.strip() else str(part))
                    node = item
                else:
                    loc.append(str(part))
                    node = None
            elif part.endswith("]") and not (isinstance(node, dict) and part in node):
                continue  # a union branch (list[...], literal[...], function-after[...])
            elif (isinstance(node, dict) and node is not tagged and part in _TAGS
                  and part == node.get("kind", "velocity" if parts[0] == "conditions" and i == 2 else None)):
                # the branch of a tagged union: the entry's kind (a condition's defaults to velocity),
                # once per entry; a field of the same name after it (a force condition's `force`) is kept
                tagged = node
                continue
            elif node is not None and not isinstance(node, (dict, list)):
                continue  # a scalar's union branch (float, literal)
            else:
                loc.append(_shown(str(part)))
                node = node.get(part) if isinstance(node, dict) else None
        msg = e["msg"].removeprefix("Value error, ")
        if e["type"] == "extra_forbidden":
            msg = "unknown key"
        by_field.setdefault(".".join(loc), [])
        if msg not in by_field[".".join(loc)]:
            by_field[".".join(loc)].append(msg)
    lines = []
    for field, msgs in by_field.items():
        msg = _one_line(" or ".join(msgs))
        lines.append(f"{source}: {field}: {msg}" if field else f"{source}: {msg}")
    return "\n".join(lines)


def _shown(key: str) -> str:
    """A key as part of a dotted field name: quoted when empty or when it holds a dot,
    a colon, a space or a control character."""
    plain = key and not any(c in key for c in ".: \"'") and key.isprintable()
    return key if plain else json.dumps(key)


# the tags of the spec's tagged unions (spec.Shape, spec.Condition, spec.Damage): they
# appear in a validation error's location between a list entry and its field
_TAGS = ("rectangle", "disc", "ring", "polygon", "profile", "box", "sphere", "shell", "velocity", "force", "clamp",
         "linear_softening", "grady_kipp")


def validate(data: dict, source: str, stored: bool = False) -> Case:
    """``stored``: the spec of a stored run (a run.nc's, a run folder's spec.toml), read
    with the defaults it was run with (spec.ArtificialStress: no ``pairs`` is Gray's form)."""
    if not isinstance(data, dict):
        raise SpecError(f"{source}: a case is a table of keys, not {type(data).__name__}")
    dim = data.get("dimension", 2)
    context = {"dimension": dim} if dim in (2, 3) and not isinstance(dim, bool) else {}
    if stored:
        context["stored"] = True
    context = context or None
    try:
        return Case.model_validate(data, context=context)
    except ValidationError as e:
        raise SpecError(format_validation(e, source, data)) from None


def variants_of(raw: dict) -> list[str | None]:
    v = raw.get("variants") or {}
    return list(v) if isinstance(v, dict) and v else [None]


def resolve(name_or_path: str, variant: str | None = None, overrides: dict | None = None) -> Case:
    """Load a case, apply a variant and overrides, validate."""
    path = find_case(name_or_path)
    raw = read_toml(path)
    return resolve_raw(raw, source_name(path, name_or_path), variant, overrides, stored=is_stored_spec(path))


def is_stored_spec(path: Path) -> bool:
    """A run folder's spec.toml (a run.nc beside it): read as a stored spec (validate)."""
    path = Path(path)
    return path.name == "spec.toml" and any((path.parent / n).is_file() for n in ("run.nc", "run.rerun.nc"))


def source_name(path: Path, given: str) -> str:
    """How errors name a case file: a catalogue case by its file name, another file as given."""
    return path.name if path.resolve().parent in (CATALOGUE, *user_catalogues()) else str(given)


def resolve_raw(raw: dict, source: str, variant: str | None = None, overrides: dict | None = None,
                stored: bool = False) -> Case:
    raw = dict(raw)
    variants = raw.pop("variants", {}) or {}
    if not isinstance(variants, dict):
        raise SpecError(f"{source}: variants: a table of [variants.NAME] tables, not {type(variants).__name__}")
    if variant is not None:
        if variant not in variants:
            raise SpecError(f"{source}: variant: unknown variant {variant!r} (have: {', '.join(variants) or 'none'})")
        if not isinstance(variants[variant], dict):
            raise SpecError(f"{source}: variants.{variant}: a table of overrides, not {type(variants[variant]).__name__}")
        try:
            raw = merge(raw, variants[variant], "")
        except SpecError as e:
            raise SpecError(f"{source}: variants.{variant}.{e}") from None
        raw["variant"] = variant
    if overrides:
        try:
            raw = merge(raw, overrides, "")
        except SpecError as e:
            raise SpecError(f"{source}: --set {e}") from None
    return validate(raw, source, stored)


def load_all(name_or_path: str, variant: str | None = None, overrides: dict | None = None) -> list[Case]:
    """Every variant of a case (or the one named), each validated."""
    path = find_case(name_or_path)
    raw = read_toml(path)
    names = [variant] if variant else variants_of(raw)
    stored = is_stored_spec(path)
    return [resolve_raw(raw, source_name(path, name_or_path), v, overrides, stored) for v in names]


def spec_dict(case: Case) -> dict:
    return case.model_dump(mode="json", exclude_none=True)


# Interaction fields read only when mode = "contact" (spec.Interaction)
CONTACT_ONLY = ("R_contact", "stiffness", "mu", "stick_fraction", "zone_weight", "damping", "zones")


def spec_hash(case: Case) -> str:
    """Hash of everything that can change a run: the resolved spec, without the
    contact parameters of interactions that are not contacts (they are never read,
    so a changed default of one does not make a kernel-bonded case new)."""
    d = spec_dict(case)
    d.pop("expect", None)  # the outcome a case demonstrates does not change its run
    for it in d.get("interactions", []):
        if it.get("mode") != "contact":
            for k in CONTACT_ONLY:
                it.pop(k, None)
    text = json.dumps(d, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


# ---------------------------------------------------------------- TOML writer
def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        if math.isnan(v):
            return "nan"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        if any(isinstance(e, dict) for e in v):
            raise TypeError("inline arrays of tables are written as [[tables]]")
        return "[" + ", ".join(_toml_value(e) for e in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_toml_value(e)}" for k, e in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else json.dumps(k)


def to_toml(d: dict, prefix: str = "") -> str:
    """Write a nested dict as TOML (tables, arrays of tables, inline values)."""
    scalars, tables, arrays = [], [], []
    for k, v in d.items():
        if isinstance(v, dict):
            tables.append((k, v))
        elif isinstance(v, list) and v and all(isinstance(e, dict) for e in v):
            arrays.append((k, v))
        else:
            scalars.append(f"{_key(k)} = {_toml_value(v)}")
    out = "\n".join(scalars) + ("\n" if scalars else "")
    for k, v in tables:
        name = f"{prefix}{_key(k)}"
        inner = to_toml(v, name + ".")
        out += f"\n[{name}]\n{inner}"
    for k, v in arrays:
        name = f"{prefix}{_key(k)}"
        for e in v:
            out += f"\n[[{name}]]\n{to_toml(e, name + '.')}"
    return out


def explicit_dict(case: Case) -> dict:
    """spec_dict with Gray's artificial stress written out (``pairs = "all"``): a spec one
    writes reads a missing ``pairs`` as "relative" (spec.ArtificialStress), so a dict that is
    read again as a written spec must say it."""
    d = spec_dict(case)
    a = case.physics.artificial_stress
    if a is not None and a.pairs is None:
        d["physics"]["artificial_stress"]["pairs"] = "all"
    return d


def spec_toml(case: Case) -> str:
    d = explicit_dict(case)
    if case.physics.viscosity is None:  # on by default: write the switch-off out
        d.setdefault("physics", {})["viscosity"] = False
    return to_toml(d)
