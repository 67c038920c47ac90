"""Guards on the code's shape, read from the source with :mod:`ast` (nothing is imported).

- No import cycle between the modules of app, synthesis, experiment and analysis, counting the
  imports inside functions (a function-local import hides a cycle from Python, not from here).
- Dependencies point one way (DESIGN.md): synthesis ← experiment ← app; analysis imports none
  of the three; synthesis draws nothing (no GL); product code never imports the tests.
- Modules of at most :data:`MAX_MODULE_LINES` lines and function bodies (after the docstring)
  of at most :data:`MAX_FUNCTION_LINES`; today's longer ones are listed below, each with its
  reason, and the lists may only shrink (an entry that no longer needs to be there fails too).
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("app", "synthesis", "experiment", "analysis")
MAX_MODULE_LINES = 450
MAX_FUNCTION_LINES = 60

FORBIDDEN: dict[str, tuple[str, ...]] = {
    "synthesis": ("app", "experiment", "tests", "conftest", "moderngl", "glfw", "imgui_bundle"),
    "experiment": ("app", "tests", "conftest"),
    "analysis": ("app", "synthesis", "experiment", "tests", "conftest"),
    "app": ("tests", "conftest"),
}
"""Top-level names each package must never import."""

LONG_MODULES: dict[str, str] = {}
"""Modules over :data:`MAX_MODULE_LINES` lines today, with why (remove an entry once it fits)."""

LONG_FUNCTIONS: dict[str, str] = {}
"""Functions (``path::qualified.name``) over :data:`MAX_FUNCTION_LINES` lines today, with why."""


@dataclass(frozen=True, slots=True)
class Import:
    """One import statement's target, where it is, and whether it runs."""

    module: str
    line: int
    typing_only: bool


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


@cache
def modules() -> dict[str, Path]:
    """Every module of the four packages, by dotted name."""
    found = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            found[_module_name(path)] = path
    return found


@cache
def _tree(path: Path) -> ast.Module:
    return ast.parse(path.read_text(encoding="utf-8"), filename=str(path))


def _typing_only_lines(tree: ast.Module) -> set[int]:
    """Lines inside ``if TYPE_CHECKING:`` blocks (their imports never run)."""
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for child in node.body:
                lines.update(range(child.lineno, (child.end_lineno or child.lineno) + 1))
    return lines


def _imports(name: str, path: Path) -> Iterator[Import]:
    """What the module ``name`` imports, anywhere in it (functions included)."""
    tree = _tree(path)
    typing_only = _typing_only_lines(tree)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield Import(alias.name, node.lineno, node.lineno in typing_only)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                origin = ".".join([*base, node.module] if node.module else base)
            else:
                origin = node.module or ""
            for alias in node.names:
                # ``from pkg import sub`` imports the module pkg.sub when there is one
                yield Import(f"{origin}.{alias.name}", node.lineno, node.lineno in typing_only)


def _resolve(target: str) -> str | None:
    """The project module an import target runs (the longest existing prefix), or None."""
    known = modules()
    parts = target.split(".")
    for end in range(len(parts), 0, -1):
        candidate = ".".join(parts[:end])
        if candidate in known:
            return candidate
    return None


@cache
def graph() -> dict[str, dict[str, int]]:
    """Module → {imported project module: line} for the imports that run."""
    edges: dict[str, dict[str, int]] = {}
    for name, path in modules().items():
        edges[name] = {}
        for found in _imports(name, path):
            target = _resolve(found.module)
            if target is not None and target != name and not found.typing_only:
                edges[name].setdefault(target, found.line)
    return edges


def _cycles(edges: dict[str, dict[str, int]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in edges[node]:
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(edges):
        if node not in index:
            visit(node)
    return found


def _is_package_init(name: str, target: str) -> bool:
    """``pkg/__init__.py`` re-exporting ``pkg.sub``, which imports from ``pkg``: not a cycle."""
    return target.startswith(f"{name}.") and modules()[name].name == "__init__.py"


def test_the_import_graph_is_read() -> None:
    edges = graph()
    assert len(edges) > 100
    assert "synthesis.model" in edges["synthesis.realize"]
    assert "experiment.design" in edges["app.demo.reactions"]  # a module-level import
    assert "app.demo.reactions" in edges["app.demo.headless"]  # one inside a function


def test_no_import_cycles() -> None:
    edges = {
        name: {t: line for t, line in targets.items() if not _is_package_init(name, t)}
        for name, targets in graph().items()
    }
    described = []
    for component in _cycles(edges):
        members = set(component)
        links = [
            f"{name} → {target} (line {line})"
            for name in component
            for target, line in edges[name].items()
            if target in members
        ]
        described.append("; ".join(links))
    assert not described, "import cycles:\n" + "\n".join(described)


@pytest.mark.parametrize("package", PACKAGES)
def test_layers_import_only_downward(package: str) -> None:
    upward = []
    for name, path in modules().items():
        if name.split(".")[0] != package:
            continue
        for found in _imports(name, path):
            top = found.module.split(".")[0]
            if top in FORBIDDEN[package]:
                upward.append(f"{path.relative_to(ROOT)}:{found.line} imports {found.module}")
    assert not upward, f"{package} must not import {FORBIDDEN[package]}:\n" + "\n".join(upward)


def _long_modules() -> dict[str, int]:
    lengths = {}
    for path in modules().values():
        count = len(path.read_text(encoding="utf-8").splitlines())
        if count > MAX_MODULE_LINES:
            lengths[str(path.relative_to(ROOT))] = count
    return lengths


def _long_functions() -> dict[str, int]:
    lengths = {}
    for path in modules().values():
        tree = _tree(path)
        for qualified, node in _functions(tree.body, ""):
            count = _body_lines(node)
            if count > MAX_FUNCTION_LINES:
                lengths[f"{path.relative_to(ROOT)}::{qualified}"] = count
    return lengths


def _body_lines(node: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """Lines of a function's body after its docstring (the signature and the docs are free)."""
    body = node.body
    if len(body) > 1 and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
        body = body[1:]
    return (node.end_lineno or node.lineno) - body[0].lineno + 1


def _functions(
    body: list[ast.stmt], prefix: str
) -> Iterator[tuple[str, ast.FunctionDef | ast.AsyncFunctionDef]]:
    for node in body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            yield f"{prefix}{node.name}", node
            yield from _functions(node.body, f"{prefix}{node.name}.")
        elif isinstance(node, ast.ClassDef):
            yield from _functions(node.body, f"{prefix}{node.name}.")


def test_modules_are_short() -> None:
    long = _long_modules()
    new = {path: n for path, n in long.items() if path not in LONG_MODULES}
    assert not new, f"modules over {MAX_MODULE_LINES} lines (split them): {new}"
    fixed = sorted(p for p in set(LONG_MODULES) - set(long) if (ROOT / p).is_file())
    assert not fixed, f"now short enough, remove from LONG_MODULES: {fixed}"


def test_functions_are_short() -> None:
    long = _long_functions()
    new = {name: n for name, n in long.items() if name not in LONG_FUNCTIONS}
    assert not new, f"functions over {MAX_FUNCTION_LINES} lines (split them): {new}"
    fixed = sorted(set(LONG_FUNCTIONS) - set(long))
    assert not fixed, f"now short enough, remove from LONG_FUNCTIONS: {fixed}"


def test_the_guards_can_fail(tmp_path: Path) -> None:
    """The readers see a function-local and a relative import, a cycle and a long function."""
    source = tmp_path / "__init__.py"
    source.write_text(
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n    from app import cli\n"
        "def long():\n    from app.desktop import launch\n    from .model import Track\n"
        + "    x = 1\n"
        * MAX_FUNCTION_LINES,
        encoding="utf-8",
    )
    found = {(i.module, i.typing_only) for i in _imports("synthesis", source)}
    assert found == {
        ("typing.TYPE_CHECKING", False),
        ("app.cli", True),
        ("app.desktop.launch", False),
        ("synthesis.model.Track", False),
    }
    assert _resolve("synthesis.model.Track") == "synthesis.model"
    assert _cycles({"a": {"b": 1}, "b": {"a": 2}, "c": {"a": 3}}) == [["a", "b"]]
    [(name, node)] = list(_functions(_tree(source).body, ""))
    assert name == "long"
    assert _body_lines(node) == MAX_FUNCTION_LINES + 2
