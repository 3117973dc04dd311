"""mjgear: design of helicopter skid landing gears with MuJoCo.

Design parameters → tube sections → moment–curvature curves (Cozzone and exact
fibre integration) → elastic–plastic hinge laws → MuJoCo drops → metrics →
optimization on GP surrogates (trust region). SI units throughout.

The package's floors, in the order data flows through them (docs/design.md, *The
package*): :mod:`mjgear.structure`, :mod:`mjgear.gear`, :mod:`mjgear.model`,
:mod:`mjgear.kernels`, :mod:`mjgear.simulation`, :mod:`mjgear.analyses`,
:mod:`mjgear.optimize`, :mod:`mjgear.certify`, :mod:`mjgear.present`, and the command line
(:mod:`mjgear.cli`). This module only re-exports the public API, each name imported on first
use: ``import mjgear`` sets nothing and compiles nothing.
"""

from __future__ import annotations

import importlib as _importlib
from typing import TYPE_CHECKING, Any

from mjgear import _moved

__version__ = "0.1.0"

_EXPORTS = {
    "Material": "structure.materials",
    "get_material": "structure.library",
    "TubeSection": "structure.section",
    "MomentCurvature": "structure.section",
    "moment_curvature": "structure.section",
    "HingeLaw": "structure.hinge",
    "HingeState": "structure.hinge",
    "GearDesign": "gear.design",
    "Support": "gear.supports",
    "DropCase": "simulation.cases",
    "DropHistory": "simulation.history",
    "DropMetrics": "simulation.metrics",
    "DropResult": "simulation.drop",
    "drop": "simulation.drop",
    "convergence": "simulation.convergence",
    "ConvergenceResult": "simulation.convergence",
    "SimulationError": "errors",
}
"""Public name → the module under ``mjgear`` that defines it."""

__all__ = [
    "__version__", "Material", "get_material", "TubeSection", "MomentCurvature", "moment_curvature", "HingeLaw",
    "HingeState", "GearDesign", "Support", "DropCase", "DropHistory", "DropMetrics", "DropResult", "drop",
    "convergence", "ConvergenceResult", "SimulationError",
]

_moved.install()  # the flat package's module paths (mjgear.static, ...) keep working for a release

if TYPE_CHECKING:
    from mjgear.errors import SimulationError
    from mjgear.gear.design import GearDesign
    from mjgear.gear.supports import Support
    from mjgear.simulation.cases import DropCase
    from mjgear.simulation.convergence import ConvergenceResult, convergence
    from mjgear.simulation.drop import DropResult, drop
    from mjgear.simulation.history import DropHistory
    from mjgear.simulation.metrics import DropMetrics
    from mjgear.structure.hinge import HingeLaw, HingeState
    from mjgear.structure.library import get_material
    from mjgear.structure.materials import Material
    from mjgear.structure.section import MomentCurvature, TubeSection, moment_curvature


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        value = getattr(_importlib.import_module(f"mjgear.{_EXPORTS[name]}"), name)
        globals()[name] = value
        return value
    if name in _moved.MOVED:
        return _moved.moved_module(name)
    raise AttributeError(f"module 'mjgear' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(__all__) | {"__version__"} | {n for n in globals() if n.startswith("__")})


del annotations  # the __future__ feature, not an export
