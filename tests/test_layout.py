"""The package's shape (issue #12): no import circles between its modules, and no
function longer than the style's ~80 lines in the drop's modules."""

from __future__ import annotations

import ast
from pathlib import Path

import mjgear

PACKAGE = Path(mjgear.__file__).parent


def _imports(path: Path) -> set[str]:
    """mjgear modules that ``path`` imports anywhere (top level, TYPE_CHECKING or in a function)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("mjgear."):
            found.add(node.module.split(".")[1])
        elif isinstance(node, ast.ImportFrom) and node.module == "mjgear":
            found.update(alias.name for alias in node.names if (PACKAGE / f"{alias.name}.py").exists())
        elif isinstance(node, ast.Import):
            found.update(a.name.split(".")[1] for a in node.names if a.name.startswith("mjgear."))
    return found


def import_graph() -> dict[str, set[str]]:
    modules = {p.stem: p for p in PACKAGE.glob("*.py") if p.stem not in ("__init__", "__main__")}
    return {name: _imports(path) & set(modules) - {name} for name, path in modules.items()}


def test_no_import_circles():
    graph = import_graph()
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for child in sorted(graph[node]):
            if state.get(child) == 1:
                cycle = stack[stack.index(child):] + [child]
                raise AssertionError("import circle: " + " → ".join(cycle))
            if child not in state:
                visit(child)
        stack.pop()
        state[node] = 2

    for module in sorted(graph):
        if module not in state:
            visit(module)


def test_the_circle_check_finds_a_circle(tmp_path, monkeypatch):
    # the check itself: a two-module circle planted in a copy of the package is reported
    for name in ("a", "b"):
        (tmp_path / f"{name}.py").write_text(f"from mjgear.{'b' if name == 'a' else 'a'} import x\n")
    (tmp_path / "__init__.py").write_text("")
    monkeypatch.setattr(__import__(__name__), "PACKAGE", tmp_path)
    try:
        test_no_import_circles()
    except AssertionError as error:
        assert "a → b → a" in str(error)
    else:
        raise AssertionError("the planted circle a ↔ b was not found")


DROP_MODULES = ("controller", "cases", "history", "simulate", "unloading", "render", "modes", "errors", "friction", "library")
MAX_FUNCTION_LINES = 80


def test_drop_functions_are_short():
    long = []
    for name in DROP_MODULES:
        path = PACKAGE / f"{name}.py"
        if not path.exists():
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = node.end_lineno - node.lineno + 1
                if lines > MAX_FUNCTION_LINES:
                    long.append(f"{name}.{node.name}: {lines} lines")
    assert not long, long
