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


def test_the_graph_sees_function_level_imports(tmp_path):
    path = tmp_path / "lazy.py"
    path.write_text("def f():\n    from oceanboat.scene import errors\n    from .sea import wake\n")
    assert _imports("oceanboat.lazy", path) == {"oceanboat.scene.errors", "oceanboat.sea.wake"}
    assert "oceanboat.jobs.export" in import_graph()["oceanboat.cli"]  # cli.py imports it inside a function only
    assert "oceanboat.rendering.film" in import_graph()["oceanboat.rendering.outputs"]


def test_no_import_cycles():
    assert _cycles(import_graph()) == []


def test_cycle_finder_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


#: Files whose oceanboat imports may all sit inside functions, with the reason (measured).
LAZY_FILES: dict[str, str] = {
    "oceanboat/cli.py": "a command's modules load when it runs: `oceanboat --help` imports cli.py and "
                        "i18n only (0.05 s CPU); with every module a command imports, 1.0 s",
}
#: Other function-level imports of oceanboat modules allowed, (file, module) → reason. Any other
#: fails test_no_function_level_imports; an entry whose import went to the top fails as stale.
#: None left outside cli.py (issue 15).
FUNCTION_LEVEL_IMPORTS_ALLOWED: dict[tuple[str, str], str] = {}


def _function_level_imports() -> set[tuple[str, str]]:
    """(file, module) of every import of an oceanboat module inside a function (relative ones too)."""
    found = set()
    for path in MODULES.values():
        relative = str(path.relative_to(ROOT))
        for function in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(function, ast.FunctionDef | ast.AsyncFunctionDef):
                continue
            for node in ast.walk(function):
                if isinstance(node, ast.Import):
                    names = [alias.name for alias in node.names]
                elif isinstance(node, ast.ImportFrom):
                    names = ["." * node.level + (node.module or "")]
                else:
                    continue
                found.update((relative, name) for name in names
                             if name.startswith((".", "oceanboat", "plugins")))
    return found


def test_no_function_level_imports():
    """Module-level imports, except where laziness is measured to matter (STYLE 15, issue 15).

    Third-party imports (mitsuba, drjit, PIL, dask) are not counted: they are lazy where they
    cost time or need the LLVM set up first (:func:`oceanboat.rendering.runtime.load_mitsuba`).
    """
    found = {(f, m) for f, m in _function_level_imports() if f not in LAZY_FILES}
    assert found - set(FUNCTION_LEVEL_IMPORTS_ALLOWED) == set(), "import it at the top of the module"


def test_the_function_level_allow_list_is_not_stale():
    stale = set(FUNCTION_LEVEL_IMPORTS_ALLOWED) - _function_level_imports()
    assert stale == set(), "hoisted: remove it from FUNCTION_LEVEL_IMPORTS_ALLOWED"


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


# --- The layout (SPEC §21): subpackages by concept, the old flat paths kept by one alias table ---

#: What the top of ``oceanboat/`` may hold besides its subpackages.
TOP_LEVEL_FILES = {"__init__.py", "__main__.py", "_version.py", "_aliases.py", "cli.py"}
#: The subpackages (and the package data) at the top of ``oceanboat/``.
TOP_LEVEL_FOLDERS = {"scene", "sky", "sea", "boat", "rendering", "jobs", "data"}


def test_the_top_level_holds_only_the_entry_points_and_the_subpackages():
    # oceanboat.plugins and oceanboat.scenes are plugins/ and scenes/ (pyproject's package-dir);
    # a checkout may link them in: links are not the package's own files.
    entries = [p for p in (ROOT / "oceanboat").iterdir() if not p.is_symlink() and p.name != "__pycache__"]
    assert {p.name for p in entries if p.is_file()} == TOP_LEVEL_FILES
    folders = {p.name for p in entries if p.is_dir()}
    assert folders == TOP_LEVEL_FOLDERS
    for name in folders - {"data"}:
        assert (ROOT / "oceanboat" / name / "__init__.py").is_file(), name


def test_pyproject_ships_every_subpackage():
    import tomllib

    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]
    packages = set(config["packages"])
    on_disk = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "oceanboat").rglob("__init__.py")}
    assert on_disk <= packages
    assert {"oceanboat.plugins", "oceanboat.scenes"} <= packages


def _aliases():
    from oceanboat._aliases import ALIASES

    return ALIASES


@pytest.mark.parametrize("old", sorted(_aliases()))
def test_an_old_module_path_is_the_new_module(mi, old):
    new = importlib.import_module(_aliases()[old])
    assert importlib.import_module(old) is new
    parent, _, leaf = old.rpartition(".")
    assert getattr(importlib.import_module(parent), leaf) is new
    assert new.__name__ == _aliases()[old]  # pickles name the new path


def test_the_alias_table_names_no_file():
    for old, new in _aliases().items():
        assert not (ROOT / Path(*old.split("."))).with_suffix(".py").exists(), f"{old} is both a file and an alias"
        assert new in MODULES, f"{old} → {new}: no such module"


def test_from_an_old_path_imports_the_same_objects():
    from oceanboat.noise import hash_noise
    from oceanboat.sea.noise import hash_noise as new_hash_noise

    assert hash_noise is new_hash_noise
    from oceanboat.rendering import Renderer, render  # noqa: F401 (were oceanboat.rendering's)
    from oceanboat.scene import Scene, apply_overrides, default_scene  # noqa: F401 (were oceanboat.scene's)
    from oceanboat.scene.model import Scene as ModelScene

    assert Scene is ModelScene
    assert importlib.import_module("oceanboat.scene").errors is importlib.import_module("oceanboat.scene.errors")


def test_no_module_imports_an_old_path():
    old = {name for name in _aliases()}
    used = {name: sorted(targets & old) for name, targets in _old_imports().items() if targets & old}
    assert used == {}


def _old_imports() -> dict[str, set[str]]:
    """Every module's imports, old names counted as modules (which the graph would drop)."""
    found = {}
    for name, path in MODULES.items():
        targets = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                targets.update(alias.name for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
                targets.add(node.module)
                targets.update(f"{node.module}.{alias.name}" for alias in node.names)
        found[name] = targets
    return found


#: Dotted names in the docs that are no module path: a file name, SPEC §15's placeholder.
NOT_MODULE_PATHS = {"oceanboat.png", "oceanboat.waves"}


def _documented_paths() -> list[str]:
    import re

    texts = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), ROOT.parent / "shared" / "SPEC.md"]
    found = {m for p in texts if p.exists() for m in re.findall(r"\boceanboat(?:\.[A-Za-z_]\w*)+", p.read_text())}
    return sorted(found - NOT_MODULE_PATHS)


@pytest.mark.parametrize("dotted", _documented_paths())
def test_every_documented_path_resolves(mi, dotted):
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for attr in parts[i:]:
            obj = getattr(obj, attr)
        return
    pytest.fail(f"{dotted} does not import")
