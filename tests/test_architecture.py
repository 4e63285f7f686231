"""The house rules, checked on the source: one-way layers, no import cycle, small modules.

Every ``import`` and ``from ... import`` in ``aris_ctl`` counts, including the ones inside
functions (a lazy import is still a dependency). Layers, lowest first::

    core < config < models < design < synthesis < analysis < digital < simulation
         < batch < report < app (and the package root) < testing

A module may import its own layer and lower ones; an arrow to a higher layer or a cycle fails.
``python tests/test_architecture.py`` prints every violation.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "aris_ctl"
LAYERS = ("core", "config", "models", "design", "synthesis", "analysis", "digital",
          "simulation", "batch", "report", "app", "testing")
MAX_MODULE_LINES = 500
MAX_FUNCTION_LINES = 60


def module_name(path: Path) -> str:
    parts = path.with_suffix("").relative_to(PACKAGE.parent).parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _imported(node, package: str) -> list[str]:
    if isinstance(node, ast.Import):
        return [alias.name for alias in node.names]
    if not isinstance(node, ast.ImportFrom):
        return []
    if node.level:
        base = package.split(".")[: len(package.split(".")) - node.level + 1]
        target = ".".join(base + ([node.module] if node.module else []))
    else:
        target = node.module or ""
    return [target] + [f"{target}.{alias.name}" for alias in node.names]


def import_graph() -> dict[str, set[str]]:
    """Module -> the ``aris_ctl`` modules it imports (``from pkg import mod`` counts as mod)."""
    mods = modules()
    graph = {}
    for name, path in mods.items():
        package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        targets = set()
        for node in ast.walk(ast.parse(path.read_text())):
            targets.update(t for t in _imported(node, package) if t in mods and t != name)
        # importing a package's submodule runs the package: not a dependency of its own
        graph[name] = {t for t in targets if not name.startswith(t + ".")}
    return graph


def layer_of(name: str) -> int:
    parts = name.split(".")
    top = parts[1] if len(parts) > 1 else "app"     # the package root is the front door
    return LAYERS.index(top if top in LAYERS else "app")


def upward_imports(graph) -> list[str]:
    return [f"{a} ({LAYERS[layer_of(a)]}) -> {b} ({LAYERS[layer_of(b)]})"
            for a in sorted(graph) for b in sorted(graph[a]) if layer_of(b) > layer_of(a)]


def cycles(graph) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on_stack, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    sys.setrecursionlimit(10_000)
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def _has_size_reason(path: Path) -> bool:
    doc = ast.get_docstring(ast.parse(path.read_text())) or ""
    return "Size:" in doc


def _code_lines(func, lines: list[str]) -> int:
    body = func.body
    if (isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
            and isinstance(body[0].value.value, str)):
        body = body[1:]
    if not body:
        return 0
    return sum(1 for line in lines[body[0].lineno - 1:func.end_lineno]
               if line.strip() and not line.strip().startswith("#"))


def oversized() -> list[str]:
    """Modules over 500 lines and functions over 60 lines of code, unless the module's
    docstring gives a one-line reason starting ``Size:``."""
    out = []
    for name, path in modules().items():
        text = path.read_text()
        if _has_size_reason(path):
            continue
        lines = text.splitlines()
        if len(lines) > MAX_MODULE_LINES:
            out.append(f"{name}: {len(lines)} lines")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = _code_lines(node, lines)
                if n > MAX_FUNCTION_LINES:
                    out.append(f"{name}.{node.name}: {n} lines of code")
    return out


def test_the_checker_sees_a_cycle_and_an_upward_arrow():
    graph = {"aris_ctl.core.a": {"aris_ctl.config.b"}, "aris_ctl.config.b": {"aris_ctl.core.a"}}
    assert cycles(graph) == [["aris_ctl.config.b", "aris_ctl.core.a"]]
    assert upward_imports(graph) == ["aris_ctl.core.a (core) -> aris_ctl.config.b (config)"]


def test_the_checker_reads_relative_and_lazy_imports():
    graph = import_graph()
    assert "aris_ctl.core.errors" in graph["aris_ctl.core.io"]            # from .errors import
    assert "aris_ctl.app.pipeline" in graph["aris_ctl.app.cli"]           # lazy, in a function


def test_no_import_cycle():
    assert cycles(import_graph()) == []


def test_no_import_from_a_higher_layer():
    assert upward_imports(import_graph()) == []


def test_modules_and_functions_are_small_or_say_why():
    assert oversized() == []


if __name__ == "__main__":
    g = import_graph()
    print("\n".join(["cycles:", *map(" <-> ".join, cycles(g)), "upward:", *upward_imports(g),
                     "oversized:", *oversized()]))
