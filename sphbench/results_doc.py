"""docs/RESULTS.md from report JSON: snapshot the reports a template names, render the template.

The measured figures of the documentation live in ``reports/<name>.json`` (written by
``sphbench report``), which is not committed. ``sphbench docs`` copies the reports that
the template ``docs/RESULTS.md.in`` names into the committed snapshot ``docs/data/`` and
renders ``docs/RESULTS.md`` from the template and that snapshot alone, so every figure in
the rendered page is a figure of a committed JSON file, and a test can render it again and
compare byte for byte (``sphbench docs --check``).

A placeholder in the template is ``{{ [FUNC] NAME:PATH [FMT] [sep=SEP] }}``:

    NAME   a report, ``docs/data/NAME.json``
    PATH   keys from the top of that JSON, separated by dots; a key with dots, spaces or
           brackets goes in brackets, ``runs[kernel u=0.01c MA/MB=10/1]``; ``[3]``, ``[-1]``
           index a list; ``*`` (or ``[*]``) takes every entry of a dict or list, and
           ``[?key=value]`` the entries whose ``key`` prints as ``value`` (``key~number``:
           within 0.5% of it; conditions joined by ``&``): the value then becomes a list
    FUNC   ``min``, ``max``, ``range`` (``lo-hi``: one number when both ends format the
           same) over every number in the value (lists, and dicts' values), or ``len``
    FMT    a Python format spec applied to each number (``.3f``, ``.3g``, ``,``, ``.1%``);
           default ``g``
    SEP    joins a list's formatted entries (default ``", "``)

Tokens are split as a shell does (``shlex``), so a bracket key with spaces or ``sep``
with spaces goes in quotes: ``sep=" / "``. A null (a non-finite number in the report)
prints ``n/a``; booleans print ``yes`` / ``no``. A report with no snapshot, a path that
its JSON does not hold, a filter that selects nothing or a path that ends at a table
prints ``(not measured)`` and is listed, with the reason, by :func:`render`, so a page
rendered before every report exists is complete apart from those marks.
"""
from __future__ import annotations

import json
import re
import shlex
import shutil
from dataclasses import dataclass, field
from pathlib import Path

PLACEHOLDER = re.compile(r"\{\{(.*?)\}\}", re.S)
FUNCS = ("min", "max", "len", "range")
NOT_MEASURED = "(not measured)"


class TemplateError(ValueError):
    """A placeholder that cannot be read (bad syntax, unknown function, bad format)."""


@dataclass
class Rendered:
    text: str
    used: list = field(default_factory=list)      # report names the template reads
    missing: list = field(default_factory=list)   # "placeholder: why" for each unmeasured value


def docs_dir() -> Path:
    """The project's docs folder (beside the package in a source checkout), else ./docs."""
    here = Path(__file__).resolve().parents[1] / "docs"
    return here if (here / "RESULTS.md.in").exists() else Path("docs")


def _split_path(path: str, where: str) -> list:
    """'a.b[c d].e[0]' -> ['a', 'b', 'c d', 'e', 0]; '*' stays '*'."""
    keys, i, n = [], 0, len(path)
    while i < n:
        c = path[i]
        if c == ".":
            i += 1
            continue
        if c == "[":
            j = path.find("]", i)
            if j < 0:
                raise TemplateError(f"{where}: unclosed '[' in {path!r}")
            k = path[i + 1:j]
            keys.append(int(k) if re.fullmatch(r"-?\d+", k) else k)
            i = j + 1
            continue
        j = i
        while j < n and path[j] not in ".[":
            j += 1
        keys.append(path[i:j])
        i = j
    if not keys:
        raise TemplateError(f"{where}: empty path")
    return keys


class _Missing(Exception):
    pass


def _get(obj, keys, trail=""):
    """Follow keys into obj; '*' maps over every entry (a list comes back)."""
    if not keys:
        return obj
    k, rest = keys[0], keys[1:]
    if k == "*" or (isinstance(k, str) and k.startswith("?")):
        items = obj.values() if isinstance(obj, dict) else obj if isinstance(obj, list) else None
        if items is None:
            raise _Missing(f"{trail or 'top'} is not a dict or list")
        if k != "*":
            items = [v for v in items if _matches(v, k[1:])]
            if not items:
                raise _Missing(f"no entry of {trail or 'top'} matches [{k}]")
        return [_get(v, rest, f"{trail}[{k}]") for v in items]
    if isinstance(obj, dict):
        if str(k) not in obj:
            raise _Missing(f"no key {k!r} under {trail or 'top'}")
        return _get(obj[str(k)], rest, f"{trail}.{k}")
    if isinstance(obj, list) and isinstance(k, int):
        if not -len(obj) <= k < len(obj):
            raise _Missing(f"index {k} outside {trail} (length {len(obj)})")
        return _get(obj[k], rest, f"{trail}[{k}]")
    raise _Missing(f"{trail or 'top'} has no entry {k!r}")


def _matches(entry, conditions: str) -> bool:
    """``key=value`` (the entry's key prints as value) and ``key~number`` (within 0.5%),
    joined by ``&``."""
    if not isinstance(entry, dict):
        return False
    for cond in conditions.split("&"):
        m = re.fullmatch(r"([^=~]+)([=~])(.*)", cond)
        if m is None:
            raise _Missing(f"bad filter condition {cond!r}")
        key, op, want = m.groups()
        if key not in entry:
            return False
        v = entry[key]
        if op == "=":
            if _fmt(v, "", "") != want:
                return False
        else:
            if not isinstance(v, (int, float)) or isinstance(v, bool):
                return False
            w = float(want)
            if abs(v - w) > 0.005 * abs(w):
                return False
    return True


def _flat(v):
    if isinstance(v, list):
        return [x for e in v for x in _flat(e)]
    return [v]


def _fmt(v, spec: str, where: str) -> str:
    if v is None:
        return "n/a"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, float)):
        try:
            return format(v, spec or "g")
        except ValueError as e:
            raise TemplateError(f"{where}: format {spec!r}: {e}") from None
    return str(v)


def _numbers(vals):
    """Every number in a value, through lists and the values of dicts."""
    if isinstance(vals, dict):
        return [x for e in vals.values() for x in _numbers(e)]
    if isinstance(vals, list):
        return [x for e in vals for x in _numbers(e)]
    return [vals] if isinstance(vals, (int, float)) and not isinstance(vals, bool) else []


def placeholder_value(body: str, data: dict, where: str = "placeholder"):
    """(text, report name, missing reason or None) of one placeholder body."""
    try:
        toks = shlex.split(body)
    except ValueError as e:
        raise TemplateError(f"{where}: {e}") from None
    func = None
    if toks and toks[0] in FUNCS:
        func = toks.pop(0)
    if not toks or ":" not in toks[0]:
        raise TemplateError(f"{where}: expected NAME:PATH, got {body.strip()!r}")
    name, path = toks.pop(0).split(":", 1)
    spec, sep = "", ", "
    for t in toks:
        if t.startswith("sep="):
            sep = t[4:]
        elif not spec:
            spec = t
        else:
            raise TemplateError(f"{where}: unexpected {t!r}")
    keys = _split_path(path, where)
    if name not in data:
        return NOT_MEASURED, name, f"no report {name}.json"
    try:
        v = _get(data[name], keys)
    except _Missing as e:
        return NOT_MEASURED, name, f"{name}.json: {e}"
    if func is not None:
        nums = _numbers(v)
        if func == "len":
            return str(len(v) if isinstance(v, (list, dict)) else 1), name, None
        if not nums:
            return NOT_MEASURED, name, f"{name}.json: no numbers for {func}"
        if func == "min":
            v = min(nums)
        elif func == "max":
            v = max(nums)
        else:
            lo, hi = _fmt(min(nums), spec, where), _fmt(max(nums), spec, where)
            return (lo if lo == hi else f"{lo}-{hi}"), name, None
    if isinstance(v, list):
        return sep.join(_fmt(x, spec, where) for x in _flat(v)), name, None
    if isinstance(v, dict):
        return NOT_MEASURED, name, f"{name}.json: {path} is a table, not a value"
    return _fmt(v, spec, where), name, None


def referenced(template: str) -> list:
    """Report names the template's placeholders read, in order of first use."""
    out = []
    for m in PLACEHOLDER.finditer(template):
        toks = shlex.split(m.group(1))
        if toks and toks[0] in FUNCS:
            toks.pop(0)
        if toks and ":" in toks[0]:
            name = toks[0].split(":", 1)[0]
            if name not in out:
                out.append(name)
    return out


def load_snapshot(data_dir: Path, names) -> dict:
    data = {}
    for n in names:
        p = Path(data_dir) / f"{n}.json"
        if p.exists():
            data[n] = json.loads(p.read_text())
    return data


def render(template: str, data: dict, source: str = "template") -> Rendered:
    """Substitute every placeholder of the template from ``data`` (report name -> JSON)."""
    out = Rendered("")
    parts, last = [], 0
    for m in PLACEHOLDER.finditer(template):
        line = template.count("\n", 0, m.start()) + 1
        where = f"{source}:{line}"
        text, name, why = placeholder_value(m.group(1), data, where)
        if name not in out.used:
            out.used.append(name)
        if why:
            out.missing.append(f"{where}: {{{{{m.group(1).strip()}}}}}: {why}")
        parts += [template[last:m.start()], text]
        last = m.end()
    parts.append(template[last:])
    out.text = "".join(parts)
    return out


def snapshot(reports: Path, docs: Path) -> tuple[list, list]:
    """Copy reports/NAME.json into docs/data/ for each report the template names:
    (copied names, names with no report, whose earlier snapshot, if any, is kept)."""
    template = (docs / "RESULTS.md.in").read_text()
    data_dir = docs / "data"
    data_dir.mkdir(parents=True, exist_ok=True)
    copied, absent = [], []
    for n in referenced(template):
        src = Path(reports) / f"{n}.json"
        if src.exists():
            json.loads(src.read_text())  # refuse to snapshot a file that is not JSON
            tmp = data_dir / f".{n}.json.tmp"
            shutil.copyfile(src, tmp)
            tmp.replace(data_dir / f"{n}.json")
            copied.append(n)
        else:
            absent.append(n)
    return copied, absent


def build(docs: Path) -> Rendered:
    """Render docs/RESULTS.md.in from the snapshot in docs/data/."""
    template = (docs / "RESULTS.md.in").read_text()
    data = load_snapshot(docs / "data", referenced(template))
    return render(template, data, source="RESULTS.md.in")
