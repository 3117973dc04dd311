"""How converged a drop's figures are: the same drop on three meshes, and each metric's
estimated discretization error (a grid convergence index).

:func:`convergence` runs the drop at the model's element lengths (the coarse mesh, the one
the user runs) and at 1/r and 1/r² of them (all element lengths together: cross members and
skids), and one more run on the coarse mesh at half the time step. For each metric it reports
the three values, the observed order of convergence and the Richardson extrapolation, and the
grid convergence index of the coarse mesh (Roache, *Verification and Validation in
Computational Science and Engineering*, 1998; the procedure of Celik et al., "Procedure for
estimation and reporting of uncertainty due to discretization in CFD applications", J. Fluids
Eng. 130, 078001, 2008, adopted by ASME V&V 20-2009):

* with φ₁ (finest), φ₂, φ₃ (coarse) and a constant ratio r, ε₃₂ = φ₃ − φ₂, ε₂₁ = φ₂ − φ₁;
  the observed order is p = ln|ε₃₂/ε₂₁| / ln r;
* monotone convergence (ε₃₂/ε₂₁ > 0) with p in [P_MIN, P_MAX]: φ_ext = φ₁ − ε₂₁/(r^p − 1),
  the coarse mesh's estimated error φ₃ − φ_ext, and its GCI = F_s |φ₃ − φ_ext| with the safety
  factor F_s = 1.25 of a three-grid study;
* otherwise (oscillating, or an order outside that range, or differences at round-off): no
  extrapolation; φ_ext is the finest value and the GCI is F_s = 3 times the largest distance of
  a mesh's value from it (Roache's factor for studies without a reliable order).

The GCI is absolute (in the metric's unit, SI) and also given relative to |φ_ext|.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from mjgear._validation import check_range

CONVERGENCE_METRICS: tuple[str, ...] = (
    "load_factor", "deflection_fwd", "deflection_rear", "delta_deflection", "clearance", "max_strain",
    "strain_variation", "residual_deflection_fwd", "residual_deflection_rear",
)
"""The metrics a mesh study reports (the figures a design is judged by), and every registered
one after them (:func:`mjgear.simulation.metrics.register_metric`)."""

SAFETY_FACTOR_THREE_GRIDS = 1.25
"""Roache's F_s for a three-grid study with an observed order (Celik et al. 2008)."""
SAFETY_FACTOR_NO_ORDER = 3.0
"""Roache's F_s where no reliable order is observed."""
P_MIN, P_MAX = 0.5, 6.0
"""Observed orders trusted for extrapolation (outside: no extrapolation)."""
ROUND_OFF = 1.0e-9
"""Relative differences below this are round-off: the metric does not depend on the mesh."""


@dataclass(frozen=True)
class MetricConvergence:
    """One metric on three meshes, coarse to fine.

    Attributes
    ----------
    name : str
    values : tuple of float
        The metric on each mesh, coarse (the model's own) to fine [SI unit of the metric].
    half_step_value : float
        On the coarse mesh at half the time step.
    observed_order : float
        p (nan where there is none: oscillating or round-off).
    extrapolated : float
        φ_ext: Richardson's extrapolation, or the finest value without an order.
    coarse_error : float
        The coarse mesh's estimated discretization error φ₃ − φ_ext [unit of the metric].
    gci : float
        Grid convergence index of the coarse mesh, absolute [unit of the metric].
    step_error : float
        The coarse mesh at half the step minus at the full step [unit of the metric].
    behaviour : str
        "monotone", "oscillating", "converged" (round-off) or "unordered" (p outside
        [P_MIN, P_MAX]).
    """

    name: str
    values: tuple[float, float, float]
    half_step_value: float
    observed_order: float
    extrapolated: float
    coarse_error: float
    gci: float
    step_error: float
    behaviour: str

    @property
    def relative_gci(self) -> float:
        """GCI / |φ_ext| [-] (nan where φ_ext is 0 or not finite)."""
        scale = abs(self.extrapolated)
        return self.gci / scale if scale > 0 and math.isfinite(scale) else math.nan

    @property
    def relative_coarse_error(self) -> float:
        """(φ₃ − φ_ext)/|φ_ext| [-]."""
        scale = abs(self.extrapolated)
        return self.coarse_error / scale if scale > 0 and math.isfinite(scale) else math.nan

    def to_dict(self) -> dict[str, Any]:
        out = dataclasses.asdict(self)
        out["values"] = list(self.values)
        out["relative_gci"] = self.relative_gci
        out["relative_coarse_error"] = self.relative_coarse_error
        return out


def grid_convergence(name: str, values: Sequence[float], refinement_ratio: float, *,
                     half_step_value: float = math.nan) -> MetricConvergence:
    """:class:`MetricConvergence` of three values, coarse to fine, on meshes refined by a
    constant ``refinement_ratio`` r > 1 (the module's procedure)."""
    r = check_range(refinement_ratio=refinement_ratio, low=1.0, low_inclusive=False, high=16.0)
    if len(values) != 3:
        raise ValueError(f"values must be three, coarse to fine; got {len(values)}.")
    coarse, medium, fine = (float(v) for v in values)
    step_error = half_step_value - coarse if math.isfinite(half_step_value) else math.nan
    if not all(map(math.isfinite, (coarse, medium, fine))):
        return MetricConvergence(name, (coarse, medium, fine), half_step_value, math.nan, math.nan, math.nan,
                                 math.nan, step_error, "unordered")
    e32, e21 = coarse - medium, medium - fine
    scale = max(abs(coarse), abs(medium), abs(fine), 1e-300)
    if abs(e32) <= ROUND_OFF * scale and abs(e21) <= ROUND_OFF * scale:
        return MetricConvergence(name, (coarse, medium, fine), half_step_value, math.nan, fine, coarse - fine,
                                 SAFETY_FACTOR_NO_ORDER * abs(coarse - fine), step_error, "converged")
    order = math.nan
    if e21 != 0.0 and e32 / e21 > 0.0:
        order = math.log(abs(e32 / e21)) / math.log(r)
        if P_MIN <= order <= P_MAX:
            extrapolated = fine - e21 / (r**order - 1.0)
            error = coarse - extrapolated
            return MetricConvergence(name, (coarse, medium, fine), half_step_value, order, extrapolated, error,
                                     SAFETY_FACTOR_THREE_GRIDS * abs(error), step_error, "monotone")
        behaviour = "unordered"
    else:
        behaviour = "oscillating"
    spread = max(abs(coarse - fine), abs(medium - fine))
    return MetricConvergence(name, (coarse, medium, fine), half_step_value, order, fine, coarse - fine,
                             SAFETY_FACTOR_NO_ORDER * spread, step_error, behaviour)


@dataclass(frozen=True, eq=False)
class ConvergenceResult:
    """A drop on three meshes and the discretization error of each metric.

    Attributes
    ----------
    element_lengths : tuple of float
        The cross members' target element length of each mesh, coarse to fine [m] (the
        layout's, divided by the subdivision).
    refinement_ratio : float
    metrics : dict of str -> MetricConvergence
        CONVERGENCE_METRICS.
    drops : tuple of DropResult
        The three drops, coarse to fine, then the coarse mesh at half the step.
    wall_times : tuple of float
        Each drop's wall time [s].
    """

    element_lengths: tuple[float, ...]
    refinement_ratio: float
    metrics: dict[str, MetricConvergence] = field(repr=False)
    drops: tuple = field(repr=False)
    wall_times: tuple[float, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return {
            "method": "grid convergence index (Roache 1998; Celik et al. 2008; ASME V&V 20-2009)",
            "element_lengths": list(self.element_lengths),
            "refinement_ratio": self.refinement_ratio,
            "wall_times": list(self.wall_times),
            "metrics": {name: m.to_dict() for name, m in self.metrics.items()},
        }


def convergence(design, case=None, *, settings=None, refinement_ratio: float = 2.0, coarse=None,
                progress: Callable[[int, int, str], None] | None = None, failure_deflection: float = math.nan):
    """Drop ``design`` on the model's mesh and two refinements (every element split in r and
    r² equal parts, cross members and skids together: ``ModelSettings.subdivision``, so that
    each mesh nests the coarser one), and once more on the model's mesh at half the time
    step; return the :class:`ConvergenceResult` of CONVERGENCE_METRICS. The ratio r is 2.

    ``coarse``, a drop of the same design, case and settings already run, saves its
    run. ``failure_deflection`` (δ_U [m]) is handed to every drop, for its margin of safety. ``progress(done, total, what)`` is told before each drop. Raises what
    :func:`mjgear.drop` raises (a refined run that diverges or loses its energy balance is
    an error, not a value).
    """
    from mjgear.simulation.cases import DropCase
    from mjgear.gear.geometry import ModelSettings
    from mjgear.simulation.drop import drop

    r = int(check_range(refinement_ratio=refinement_ratio, low=2, high=2))
    case = case or DropCase()
    base = settings or ModelSettings()
    if base.subdivision != 1:
        raise ValueError(f"settings.subdivision must be 1 for a mesh study (it sets the refinements); "
                         f"got {base.subdivision}.")
    meshes = [dataclasses.replace(base, subdivision=r**k) for k in range(3)]
    drops = []
    total = 4
    for k, mesh in enumerate(meshes):
        if progress is not None:
            progress(k, total, f"element length {1e3 * base.element_length / mesh.subdivision:.1f} mm")
        drops.append(coarse if k == 0 and coarse is not None
                     else drop(design, case, settings=mesh, failure_deflection=failure_deflection))
    coarse = drops[0]
    if progress is not None:
        progress(3, total, f"element length {1e3 * base.element_length:.1f} mm at half the step")
    drops.append(drop(design, dataclasses.replace(case, timestep=0.5 * coarse.history.timestep), settings=base,
                      failure_deflection=failure_deflection))
    if progress is not None:
        progress(total, total, "done")
    metrics = {}
    for name in CONVERGENCE_METRICS + tuple(drops[0].metrics.derived):
        values = [d.metrics.value(name) for d in drops[:3]]
        metrics[name] = grid_convergence(name, values, r, half_step_value=drops[3].metrics.value(name))
    return ConvergenceResult(
        element_lengths=tuple(base.element_length / m.subdivision for m in meshes),
        refinement_ratio=r,
        metrics=metrics,
        drops=tuple(drops),
        wall_times=tuple(float(d.history.wall_time) for d in drops),
    )


__all__ = ["CONVERGENCE_METRICS", "ConvergenceResult", "MetricConvergence", "convergence", "grid_convergence"]
