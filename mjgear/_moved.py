"""The module paths of the flat package (before the subpackages), kept working for one
release: ``import mjgear.static`` gives :mod:`mjgear.analyses.pushover` (the same module
object) with a DeprecationWarning that names the new path."""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import warnings
from types import ModuleType

MOVED: dict[str, str] = {
    "materials": "structure.materials",
    "library": "structure.library",
    "section": "structure.section",
    "hinge": "structure.hinge",
    "plastic_zone": "structure.plastic_zone",
    "design": "gear.design",
    "deck": "gear.deck",
    "axis": "gear.axis",
    "supports": "gear.supports",
    "geometry": "gear.geometry",
    "edge_sections": "gear.edge_sections",
    "mjcf": "model.mjcf",
    "modes": "model.modes",
    "_kernels": "kernels.callback",
    "_loop": "kernels.loop",
    "_native": "kernels.native",
    "_jit": "kernels.cache",
    "cases": "simulation.cases",
    "landing": "simulation.drop",
    "simulate": "simulation.runner",
    "controller": "simulation.controller",
    "friction": "simulation.friction",
    "unloading": "simulation.unloading",
    "history": "simulation.history",
    "metrics": "simulation.metrics",
    "mesh_study": "simulation.convergence",
    "static": "analyses.pushover",
    "member_drop": "analyses.member_drop",
    "strain_reading": "analyses.strain_reading",
    "verification": "analyses.verification",
    "_elastica": "analyses.elastica",
    "problem": "optimize.problem",
    "evaluation": "optimize.evaluation",
    "archive": "optimize.archive",
    "surrogate": "optimize.surrogate",
    "trust_region": "optimize.trust_region",
    "certification": "certify.certification",
    "certification_mesh": "certify.mesh_check",
    "certification_report": "present.certification_report",
    "report": "present.report",
    "plots": "present.plots",
    "drawing": "present.drawing",
    "animation": "present.animation",
    "render": "present.render",
}
"""Old module name under ``mjgear`` → its new dotted path under ``mjgear``."""


def moved_module(old: str, stacklevel: int = 3) -> ModuleType:
    """The module that ``mjgear.<old>`` now is, with a DeprecationWarning."""
    new = MOVED[old]
    warnings.warn(f"mjgear.{old} moved to mjgear.{new}; the old path goes in the next release.",
                  DeprecationWarning, stacklevel=stacklevel)
    return importlib.import_module(f"mjgear.{new}")


class _Alias(importlib.abc.Loader):
    def __init__(self, old: str) -> None:
        self.old = old
        self.spec: importlib.machinery.ModuleSpec | None = None

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        module = moved_module(self.old, stacklevel=8)
        self.spec = module.__spec__  # the import system sets the alias's spec on it: put back below
        return module

    def exec_module(self, module: ModuleType) -> None:
        module.__spec__ = self.spec  # the new module is already executed; it keeps its own spec


class MovedModuleFinder(importlib.abc.MetaPathFinder):
    """Finds ``mjgear.<old>`` for the names of :data:`MOVED` (and nothing else)."""

    def find_spec(self, fullname: str, path=None, target=None) -> importlib.machinery.ModuleSpec | None:
        prefix, _, old = fullname.partition(".")
        if prefix != "mjgear" or old not in MOVED:
            return None
        return importlib.machinery.ModuleSpec(fullname, _Alias(old))


def install() -> None:
    if not any(isinstance(f, MovedModuleFinder) for f in sys.meta_path):
        sys.meta_path.append(MovedModuleFinder())
