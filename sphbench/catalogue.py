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
import tomllib
from pathlib import Path

from pydantic import ValidationError

from .spec import Case

ROOT = Path(__file__).resolve().parent.parent
CATALOGUE = ROOT / "catalogue"


class SpecError(ValueError):
    """A bad case spec; str() is one line per problem, each naming the field."""


def case_paths() -> dict[str, Path]:
    return {p.stem: p for p in sorted(CATALOGUE.glob("*.toml"))}


def find_case(name_or_path: str) -> Path:
    p = Path(name_or_path)
    if p.suffix == ".toml" and p.exists():
        return p
    paths = case_paths()
    if name_or_path in paths:
        return paths[name_or_path]
    raise SpecError(f"case: unknown case {name_or_path!r} (known: {', '.join(paths) or 'none'})")


def read_toml(path: Path) -> dict:
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"{path}: TOML syntax error: {e}") from None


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
        elif isinstance(v, dict) and isinstance(cur, list) and all(k2.isdigit() for k2 in v):
            lst = list(cur)
            for k2, sub in v.items():
                i = int(k2)
                if i >= len(lst):
                    raise SpecError(f"{here}.{k2}: index out of range (have {len(lst)})")
                lst[i] = merge(lst[i], sub, f"{here}.{k2}.") if isinstance(sub, dict) and isinstance(lst[i], dict) else sub
            out[k] = lst
        elif isinstance(v, dict) and isinstance(cur, list) and all(isinstance(e, dict) and "name" in e for e in cur):
            items = {e["name"]: i for i, e in enumerate(cur)}
            lst = list(cur)
            for nm, sub in v.items():
                if nm not in items:
                    raise SpecError(f"{here}.{nm}: no entry named {nm!r} (have: {', '.join(items)})")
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
        try:
            val = tomllib.loads(f"v = {raw.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            val = raw.strip()
        node = out
        parts = key.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = val
    return out


def format_validation(err: ValidationError, source: str, data: dict) -> str:
    lines = []
    for e in err.errors():
        loc = []
        node = data
        for part in e["loc"]:
            # show bodies by name rather than index where we can
            if isinstance(part, int) and isinstance(node, list) and part < len(node):
                item = node[part]
                loc.append(item["name"] if isinstance(item, dict) and "name" in item else str(part))
                node = item
            elif isinstance(part, str) and part.endswith("]"):
                continue  # tagged-union branch names
            else:
                loc.append(str(part))
                node = node.get(part) if isinstance(node, dict) else None
        loc = [p for p in loc if p not in ("rectangle", "disc", "ring", "polygon", "profile", "velocity") or p == loc[-1]]
        msg = e["msg"].removeprefix("Value error, ")
        if e["type"] == "extra_forbidden":
            msg = "unknown key"
        field = ".".join(loc)
        lines.append(f"{source}: {field}: {msg}" if field else f"{source}: {msg}")
    return "\n".join(lines)


def validate(data: dict, source: str) -> Case:
    try:
        return Case.model_validate(data)
    except ValidationError as e:
        raise SpecError(format_validation(e, source, data)) from None


def variants_of(raw: dict) -> list[str | None]:
    v = raw.get("variants") or {}
    return list(v) if v else [None]


def resolve(name_or_path: str, variant: str | None = None, overrides: dict | None = None) -> Case:
    """Load a case, apply a variant and overrides, validate."""
    path = find_case(name_or_path)
    raw = read_toml(path)
    return resolve_raw(raw, str(path.name), variant, overrides)


def resolve_raw(raw: dict, source: str, variant: str | None = None, overrides: dict | None = None) -> Case:
    raw = dict(raw)
    variants = raw.pop("variants", {}) or {}
    if variant is not None:
        if variant not in variants:
            raise SpecError(f"{source}: variant: unknown variant {variant!r} (have: {', '.join(variants) or 'none'})")
        raw = merge(raw, variants[variant], "")
        raw["variant"] = variant
    if overrides:
        raw = merge(raw, overrides, "")
    return validate(raw, source)


def load_all(name_or_path: str, variant: str | None = None, overrides: dict | None = None) -> list[Case]:
    """Every variant of a case (or the one named), each validated."""
    path = find_case(name_or_path)
    raw = read_toml(path)
    names = [variant] if variant else variants_of(raw)
    return [resolve_raw(raw, path.name, v, overrides) for v in names]


def spec_dict(case: Case) -> dict:
    return case.model_dump(mode="json", exclude_none=True)


# Interaction fields read only when mode = "contact" (spec.Interaction)
CONTACT_ONLY = ("R_contact", "stiffness", "mu", "stick_fraction", "zone_weight", "damping", "zones")


def spec_hash(case: Case) -> str:
    """Hash of everything that can change a run: the resolved spec, without the
    contact parameters of interactions that are not contacts (they are never read,
    so a changed default of one does not make a kernel-bonded case new)."""
    d = spec_dict(case)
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


def spec_toml(case: Case) -> str:
    d = spec_dict(case)
    if case.physics.viscosity is None:  # on by default: write the switch-off out
        d.setdefault("physics", {})["viscosity"] = False
    return to_toml(d)
