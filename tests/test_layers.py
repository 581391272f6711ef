"""Dependencies point one way: engine below drivers below reports below the front ends, with no import circle.

Two checks: each module imported alone in a fresh interpreter loads no module of a
higher layer (``sys.modules``), and every import statement in the package, at the top
of a file or inside a function, points to the same or a lower layer; the graph of
those imports between modules has no circle."""
import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "sphbench"

# every module not named here is part of the engine (spec, catalogue, scene, physics,
# stack, integrate, store, measures, reference, ...)
DRIVERS = {"sphbench.runs", "sphbench.runner", "sphbench.sweep", "sphbench.stability", "sphbench.bench",
           "sphbench.authoring"}
FRONTS = {"sphbench.cli", "sphbench.api", "sphbench.export", "sphbench.animate", "sphbench.results_doc",
          "sphbench.__main__"}
RANK = {"engine": 0, "driver": 1, "report": 2, "front": 3}


def layer(mod: str) -> str:
    if mod in FRONTS:
        return "front"
    if mod == "sphbench.report" or mod.startswith("sphbench.report."):
        return "report"
    if mod in DRIVERS or any(mod.startswith(d + ".") for d in DRIVERS):
        return "driver"
    return "engine"


def modules() -> dict[str, Path]:
    out = {}
    for p in sorted(PKG.rglob("*.py")):
        rel = p.relative_to(PKG.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = p
    return out


def imports_of(mod: str, path: Path, known) -> set[str]:
    """The package's modules that a file imports anywhere (top level or in a function)."""
    pkg = mod if path.name == "__init__.py" else mod.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            # `from . import x` names a module x or a name defined in the package
            names = [f"{target}.{a.name}" if f"{target}.{a.name}" in known else target for a in node.names]
        else:
            continue
        for n in names:
            while n and n not in known:
                n = n.rpartition(".")[0]
            if n and n != mod:
                out.add(n)
    return out


def test_every_module_is_in_a_layer_and_imports_point_down():
    known = modules()
    wrong = []
    for mod, path in known.items():
        for dep in imports_of(mod, path, known):
            if dep == "sphbench":
                continue  # the package itself: the version and lazy names only
            if RANK[layer(dep)] > RANK[layer(mod)]:
                wrong.append(f"{mod} ({layer(mod)}) imports {dep} ({layer(dep)})")
    assert not wrong, "\n".join(wrong)


def test_no_import_circle():
    known = modules()
    graph = {m: imports_of(m, p, known) - {"sphbench"} for m, p in known.items()}
    # a package's __init__ and its own modules may import each other (re-exports)
    for m in graph:
        graph[m] = {d for d in graph[m] if not (d.startswith(m + ".") or m.startswith(d + "."))}
    state, stack, cycles = {}, [], []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for d in sorted(graph[m]):
            if state.get(d) == 1:
                cycles.append(" -> ".join(stack[stack.index(d):] + [d]))
            elif d not in state:
                visit(d)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)
    assert not cycles, "\n".join(cycles)


PROBE = """
import importlib, json, sys
importlib.import_module(sys.argv[1])
print(json.dumps(sorted(m for m in sys.modules if m == "sphbench" or m.startswith("sphbench."))))
"""


@pytest.mark.parametrize("mod", ["sphbench.scene", "sphbench.integrate", "sphbench.stack", "sphbench.store",
                                 "sphbench.catalogue", "sphbench.measures", "sphbench.runs", "sphbench.runner",
                                 "sphbench.sweep", "sphbench.stability", "sphbench.bench", "sphbench.report"])
def test_a_layer_loads_nothing_above_it(mod):
    out = subprocess.run([sys.executable, "-c", PROBE, mod], capture_output=True, text=True, check=True,
                         cwd=PKG.parent)
    loaded = json.loads(out.stdout)
    above = [m for m in loaded if m != "sphbench" and RANK[layer(m)] > RANK[layer(mod)]]
    assert mod in loaded and not above, above
