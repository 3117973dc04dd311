"""mjgear: design of helicopter skid landing gears with MuJoCo.

Design parameters → tube sections → moment–curvature curves (Cozzone and exact
fibre integration) → elastic–plastic hinge laws → MuJoCo drops → metrics →
optimization on GP surrogates (trust region). SI units throughout.
"""

from __future__ import annotations

import os as _os
import sys as _sys

__version__ = "0.1.0"

# Off-screen rendering (animations) needs an OpenGL backend chosen before mujoco is
# imported: without a display, default to EGL (MUJOCO_GL set by the user wins).
if not (_os.environ.get("DISPLAY") or _os.environ.get("WAYLAND_DISPLAY") or _sys.platform == "darwin"):
    _os.environ.setdefault("MUJOCO_GL", "egl")

from mjgear import _jit

with _jit.kernel_cache():  # the compiled kernels' cache, addressed by their sources' content
    from mjgear import _kernels, _loop, _native, friction  # noqa: F401

from mjgear.library import get_material
from mjgear.materials import Material
from mjgear.section import MomentCurvature, TubeSection, moment_curvature
from mjgear.hinge import HingeLaw, HingeState
from mjgear.design import GearDesign
from mjgear.cases import DropCase
from mjgear.errors import SimulationError
from mjgear.history import DropHistory
from mjgear.metrics import DropMetrics
from mjgear.landing import DropResult, drop
from mjgear.mesh_study import ConvergenceResult, convergence
from mjgear.supports import Support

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
    "Support",
    "drop",
    "convergence",
    "ConvergenceResult",
]
