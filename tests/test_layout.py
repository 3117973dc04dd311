"""The package's shape (issues #12, #26): every module on its floor, each floor importing only
its own and the floors below, no import circles, and no function longer than the style's ~80
lines in the drop's modules."""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

import mjgear

PACKAGE = Path(mjgear.__file__).parent

FLOORS: dict[str, tuple[str, ...]] = {
    # the top-level helpers every floor may use
    "": ("errors", "units", "io", "_validation", "_expressions", "_moved", "_registry"),
    "kernels": ("cache", "callback", "friction", "loop", "native"),
    "structure": ("materials", "library", "section", "plastic_zone", "hinge"),
    "gear": ("design", "deck", "axis", "supports", "geometry", "edge_sections"),
    "model": ("mjcf", "modes"),
    "simulation": ("cases", "drop", "runner", "controller", "friction", "unloading", "history", "metrics",
                   "convergence"),
    "analyses": ("pushover", "member_drop", "strain_reading", "verification", "elastica"),
    "optimize": ("methods", "problem", "archive", "evaluation", "surrogate", "trust_region", "run"),
    "certify": ("certification", "mesh_check"),
    "present": ("plots", "drawing", "render", "animation", "report", "certification_report"),
    "cli": ("cli", "__main__"),
}
"""Each floor's modules, floors in the order data flows through them (docs/design.md, *The
package*). A module imports from its own floor and the floors before it only; ``mjgear``'s
own ``__init__`` only re-exports."""
ORDER = list(FLOORS)


def _module_files(package: Path | None = None) -> dict[str, Path]:
    """Dotted module name (under mjgear) → file, for every module of the package but the
    package ``__init__`` files."""
    package = package or PACKAGE
    return {".".join(p.relative_to(package).with_suffix("").parts): p for p in package.rglob("*.py")
            if p.name != "__init__.py" and "__pycache__" not in p.parts}


def _floor(module: str) -> str:
    """The floor of a dotted module name under mjgear (``simulation.metrics`` → simulation)."""
    head = module.split(".")[0]
    if head in FLOORS and head not in ("", "cli"):
        return head
    return "cli" if head in FLOORS["cli"] else ""


def _imports(path: Path) -> set[str]:
    """mjgear modules (dotted, under mjgear) that ``path`` imports anywhere (top level,
    TYPE_CHECKING or in a function); ``from mjgear.x import y`` counts x.y where y is a module."""
    found = set()
    modules = set(_module_files()) | {f for f in FLOORS if f}
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("mjgear"):
            base = node.module[len("mjgear."):] if node.module != "mjgear" else ""
            for alias in node.names:
                sub = f"{base}.{alias.name}" if base else alias.name
                found.add(sub if sub in modules else base)
        elif isinstance(node, ast.Import):
            found.update(a.name[len("mjgear."):] for a in node.names if a.name.startswith("mjgear."))
    return {m for m in found if m}


def test_every_module_is_on_its_floor_and_every_listed_module_exists():
    listed = {(f"{floor}.{m}" if floor not in ("", "cli") else m) for floor, names in FLOORS.items() for m in names}
    present = set(_module_files())
    assert not present - listed, f"modules on no floor (add them to FLOORS and docs/design.md): {sorted(present - listed)}"
    assert not listed - present, f"listed modules that are missing: {sorted(listed - present)}"
    for floor in ORDER:
        if floor not in ("", "cli"):
            assert (PACKAGE / floor / "__init__.py").is_file(), floor


def test_each_floor_imports_only_its_own_and_the_floors_below():
    upward = []
    for name, path in _module_files().items():
        mine = ORDER.index(_floor(name))
        for imported in _imports(path):
            if ORDER.index(_floor(imported)) > mine:
                upward.append(f"{name} imports {imported}")
    for floor in ORDER:  # the floors' own __init__ files too
        init = PACKAGE / floor / "__init__.py"
        if floor and init.is_file():
            upward += [f"{floor}/__init__ imports {m}" for m in _imports(init)
                       if ORDER.index(_floor(m)) > ORDER.index(floor)]
    assert not upward, upward


def test_the_floor_check_finds_an_upward_import(tmp_path, monkeypatch):
    # the check itself: a structure module that imports the simulation is reported
    for folder in ("structure", "simulation"):
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "__init__.py").write_text("")
    (tmp_path / "structure" / "section.py").write_text("from mjgear.simulation.metrics import x\n")
    (tmp_path / "simulation" / "metrics.py").write_text("")
    monkeypatch.setattr(sys.modules[__name__], "PACKAGE", tmp_path)
    with pytest.raises(AssertionError, match="structure.section imports simulation.metrics"):
        test_each_floor_imports_only_its_own_and_the_floors_below()


def import_graph(package: Path | None = None) -> dict[str, set[str]]:
    files = _module_files(package or PACKAGE)
    return {name: _imports(path) & set(files) - {name} for name, path in files.items()}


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
    monkeypatch.setattr(sys.modules[__name__], "PACKAGE", tmp_path)
    with pytest.raises(AssertionError, match="a → b → a"):
        test_no_import_circles()


DROP_MODULES = ("simulation.controller", "simulation.cases", "simulation.history", "simulation.runner",
                "simulation.unloading", "present.render", "model.modes", "errors", "simulation.friction",
                "structure.library")
MAX_FUNCTION_LINES = 80


def test_drop_functions_are_short():
    long = []
    for name in DROP_MODULES:
        path = PACKAGE / (name.replace(".", "/") + ".py")
        assert path.exists(), name
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = node.end_lineno - node.lineno + 1
                if lines > MAX_FUNCTION_LINES:
                    long.append(f"{name}.{node.name}: {lines} lines")
    assert not long, long


def test_import_mjgear_sets_nothing_and_compiles_nothing():
    """``import mjgear`` has no side effects beyond imports: no environment variable set, no
    numba, no MuJoCo (the public names load on first use)."""
    import subprocess

    code = ("import os, sys; before = dict(os.environ); import mjgear; "
            "assert dict(os.environ) == before, 'environment changed'; "
            "assert 'numba' not in sys.modules and 'mujoco' not in sys.modules, 'heavy imports'; "
            "assert mjgear.GearDesign.__name__ == 'GearDesign'")
    env = {k: v for k, v in __import__("os").environ.items() if k != "MUJOCO_GL"}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr


def test_the_flat_packages_paths_still_work_with_a_warning():
    """The module paths before the floors (``mjgear.static``, ``mjgear.metrics``) give the same
    module as the new path, with a DeprecationWarning that names it (one release)."""
    import importlib

    from mjgear._moved import MOVED

    for old, new in MOVED.items():
        sys.modules.pop(f"mjgear.{old}", None)  # an earlier import's alias: import it afresh
        with pytest.warns(DeprecationWarning, match=f"mjgear.{new}"):
            module = importlib.import_module(f"mjgear.{old}")
        assert module is importlib.import_module(f"mjgear.{new}")
        assert module.__spec__.name == f"mjgear.{new}"  # the module keeps its own spec
    sys.modules.pop("mjgear.static", None)
    with pytest.warns(DeprecationWarning, match="mjgear.analyses.pushover"):
        from mjgear.static import pushover
    from mjgear.analyses.pushover import pushover as new_pushover

    assert pushover is new_pushover
