"""mjgear: design of helicopter skid landing gears with MuJoCo.

Design parameters → tube sections → moment–curvature curves (Cozzone and exact
fibre integration) → elastic–plastic hinge laws → MuJoCo drops → metrics →
surrogate-screened SQP optimization. SI units throughout.
"""

from __future__ import annotations

__version__ = "0.1.0"

from mjgear.materials import Material, get_material
from mjgear.section import MomentCurvature, TubeSection, moment_curvature
from mjgear.hinge import HingeLaw, HingeState
from mjgear.design import GearDesign
from mjgear.simulate import DropCase, DropHistory, SimulationError
from mjgear.metrics import DropMetrics
from mjgear.landing import DropResult, drop

__all__ = [
    "__version__",
    "Material",
    "get_material",
    "TubeSection",
    "MomentCurvature",
    "moment_curvature",
    "HingeLaw",
    "HingeState",
    "GearDesign",
    "DropCase",
    "DropHistory",
    "DropMetrics",
    "DropResult",
    "SimulationError",
    "drop",
]
