"""The package's shape (STYLE 1, 12, 15): no import cycles, CLI glue in cli.py, short functions.

The import graph is read with ``ast`` from every module of ``oceanboat`` and
``oceanboat.plugins`` (``plugins/``), function-level and ``TYPE_CHECKING``
imports included: a cycle hidden inside a function is still a cycle.
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: Longest function allowed [lines, its docstring included].
MAX_FUNCTION_LINES = 80
#: Functions allowed over the limit, (file, name) → lines: none since whitted.sample and
#: water_bsdf_dict were split (issue 15); an entry would fail the test if its function grew.
LONG_FUNCTIONS_ALLOWED: dict[tuple[str, str], int] = {}


def _modules() -> dict[str, Path]:
    modules = {}
    for path in sorted((ROOT / "oceanboat").rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        modules[name] = path
    for path in sorted((ROOT / "plugins").glob("*.py")):
        modules["oceanboat.plugins" + ("" if path.stem == "__init__" else f".{path.stem}")] = path
    return modules


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """The oceanboat modules that ``name`` imports anywhere in its file."""
    package = name if path.stem == "__init__" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            targets = [f"{module}.{alias.name}" if f"{module}.{alias.name}" in MODULES else module
                       for alias in node.names]
        else:
            continue
        found.update(t for t in targets if t in MODULES and t != name)
    return found


def import_graph() -> dict[str, set[str]]:
    return {name: _imports(name, path) for name, path in MODULES.items()}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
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
                found.append(sorted(component))

    for v in graph:
        if v not in index:
            visit(v)
    return found


@pytest.mark.parametrize("name", [m for m in MODULES if m != "oceanboat.__main__"])
def test_every_module_imports(mi, name):
    importlib.import_module(name)


def test_the_graph_sees_function_level_imports():
    graph = import_graph()
    assert "oceanboat.scene_boat" in graph["oceanboat.pose"]  # imported inside functions only
    assert "oceanboat.film" in graph["oceanboat.outputs"]


def test_no_import_cycles():
    assert _cycles(import_graph()) == []


def test_cycle_finder_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


#: Library modules that still hold CLI glue (to move to cli.py): none.
CLI_GLUE_ALLOWED: set[str] = set()


@pytest.mark.parametrize("path", [p for p in MODULES.values() if p.name != "cli.py"],
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_cli_glue_lives_in_cli(path):
    relative = str(path.relative_to(ROOT))
    if relative in CLI_GLUE_ALLOWED:
        pytest.skip("being written by another engineer")
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = [n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef)]
    assert not [n for n in names if n.endswith("_cli")], "CLI glue belongs in oceanboat/cli.py"
    assert "scene_factory" not in path.read_text(encoding="utf-8")
    for flag in ("--spp", "--ref-spp", "--workers"):
        strings = [n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)]
        assert not [s for s in strings if s == flag], f"{relative} names the command-line flag {flag}"


def _function_lengths():
    for path in MODULES.values():
        relative = str(path.relative_to(ROOT))
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                yield (relative, node.name), node.end_lineno - node.lineno + 1


def test_no_function_is_over_80_lines():
    too_long = {key: n for key, n in _function_lengths()
                if n > MAX_FUNCTION_LINES and n > LONG_FUNCTIONS_ALLOWED.get(key, 0)}
    assert too_long == {}


def test_the_allow_list_holds_only_long_functions():
    lengths = dict(_function_lengths())
    stale = [key for key in LONG_FUNCTIONS_ALLOWED if lengths.get(key, 0) <= MAX_FUNCTION_LINES]
    assert stale == [], "split: remove it from LONG_FUNCTIONS_ALLOWED"
