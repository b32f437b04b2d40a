"""The shape of the code base: the import rule, no import circles, sizes, self-contained docs.

These tests read the sources as text (``ast``); they import nothing of the toolkit.
"""

from __future__ import annotations

import ast
import os
import re
from collections.abc import Iterator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("geometry", "objectives", "planner", "localize", "studies")
#: What each package may import, besides itself (docs/model.md, "Architecture").
ALLOWED = {
    "geometry": set(),
    "objectives": {"geometry"},
    "planner": {"geometry", "objectives"},
    "localize": {"geometry"},
    "studies": {"geometry", "objectives", "planner", "localize"},
}
MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 80
#: A comment with this tag, on a ``def`` line or the line above it (or in a module's first
#: 30 lines), says why the function (module) stays one piece.
ONE_PIECE = "one piece:"


def _modules() -> dict[str, Path]:
    """Dotted module name -> file, for every module of the five packages."""
    out = {}
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            rel = path.relative_to(ROOT).with_suffix("")
            parts = list(rel.parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join(parts)] = path
    return out


MODULES = _modules()


def _is_package(name: str) -> bool:
    return MODULES[name].name == "__init__.py"


def _resolve(module: str, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    base = module.split(".")
    if not _is_package(module):
        base = base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _imports(module: str) -> Iterator[tuple[str, ast.stmt, bool]]:
    """(imported module, node, inside a function) for every import in ``module``.

    ``from pkg import name`` counts as importing ``pkg.name`` when that is a module."""
    tree = ast.parse(MODULES[module].read_text(encoding="utf-8"))
    functions: set[int] = set()
    for fn in ast.walk(tree):
        if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
            functions.update(id(n) for n in ast.walk(fn) if n is not fn)
    for node in ast.walk(tree):
        inner = id(node) in functions
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, node, inner
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(module, node)
            yield target, node, inner
            for alias in node.names:
                if f"{target}.{alias.name}" in MODULES:
                    yield f"{target}.{alias.name}", node, inner


def _graph() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {m: set() for m in MODULES}
    for module in MODULES:
        for target, _node, _inner in _imports(module):
            # the module itself, or the nearest enclosing package of the toolkit
            while target and target not in MODULES:
                target = target.rpartition(".")[0]
            if target and target != module:
                graph[module].add(target)
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_imports_point_one_way():
    bad = []
    for module in MODULES:
        pkg = module.split(".")[0]
        for target, node, _inner in _imports(module):
            top = target.split(".")[0]
            if top in PACKAGES and top != pkg and top not in ALLOWED[pkg]:
                bad.append(f"{module} (line {node.lineno}) imports {target}")
    assert not bad, "\n".join(bad)


def test_no_import_circle():
    cycles = _cycles(_graph())
    assert not cycles, "import circles: " + "; ".join(" <-> ".join(c) for c in cycles)


def test_cycle_finder_can_fail():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def test_function_level_imports_state_their_reason():
    bad = []
    for module, path in MODULES.items():
        lines = path.read_text(encoding="utf-8").splitlines()
        for _target, node, inner in _imports(module):
            text = lines[node.lineno - 1]
            if inner and "#" not in text:
                bad.append(f"{path.relative_to(ROOT)}:{node.lineno}: {text.strip()}")
    assert not bad, "function-level imports without a comment saying why:\n" + "\n".join(
        sorted(set(bad)))


def _tagged(lines: list[str], lineno: int) -> bool:
    """A ``one piece:`` comment on the def line, or in the comment block right above it
    (its decorators included)."""
    k = lineno - 1
    if ONE_PIECE in lines[k]:
        return True
    k -= 1
    while k >= 0 and lines[k].strip().startswith(("#", "@")):
        if ONE_PIECE in lines[k]:
            return True
        k -= 1
    return False


def _docstring_lines(node: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """Lines of the function's docstring: its Notes and Examples are not code."""
    first = node.body[0]
    if (isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant)
            and isinstance(first.value.value, str)):
        return first.end_lineno - first.lineno + 1
    return 0


def test_modules_and_functions_stay_small():
    """No module over MAX_MODULE_LINES, no function over MAX_FUNCTION_LINES of code (its
    docstring aside), unless a ``one piece:`` comment says why."""
    bad = []
    for _module, path in MODULES.items():
        text = path.read_text(encoding="utf-8")
        lines = text.splitlines()
        rel = path.relative_to(ROOT)
        if len(lines) > MAX_MODULE_LINES and not any(ONE_PIECE in s for s in lines[:30]):
            bad.append(f"{rel}: {len(lines)} lines")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1 - _docstring_lines(node)
                if length > MAX_FUNCTION_LINES and not _tagged(lines, node.lineno):
                    bad.append(f"{rel}:{node.lineno}: {node.name} is {length} lines")
    assert not bad, "\n".join(bad)


def _text_files() -> Iterator[Path]:
    skip = {".git", ".venv", ".venv-ci", "__pycache__", ".hypothesis", ".pytest_cache",
            "build", "dist"}
    for folder, dirs, files in os.walk(ROOT):
        # pruned in place, so virtual environments inside the clone are never walked
        dirs[:] = [d for d in dirs if d not in skip and not d.endswith(".egg-info")]
        for name in files:
            path = Path(folder) / name
            if path.suffix in {".py", ".md", ".toml", ".yaml", ".yml", ".txt", ""}:
                yield path


@pytest.mark.parametrize("pattern", [r"\.\./shared", r"\bDESIGN\.md\b", r"\bPROTOCOL\.md\b"])
def test_nothing_points_outside_the_repository(pattern):
    rx = re.compile(pattern)
    me = Path(__file__).resolve()
    bad = []
    for path in _text_files():
        if path.resolve() == me:
            continue
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        for k, line in enumerate(text.splitlines(), 1):
            if rx.search(line):
                bad.append(f"{path.relative_to(ROOT)}:{k}")
    assert not bad, f"{pattern} found in:\n" + "\n".join(bad)


def test_the_docs_the_code_cites_exist():
    for name in ("model.md", "contracts.md", "protocol.md", "outputs.md"):
        assert (ROOT / "docs" / name).is_file(), name
