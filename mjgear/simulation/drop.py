"""``mjgear.drop``: a landing of a gear design, answered with its metrics and histories."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from mjgear.gear.deck import as_deck
from mjgear.gear.design import GearDesign
from mjgear.gear.geometry import ModelSettings
from mjgear.simulation.metrics import DropMetrics, compute_metrics
from mjgear.model.mjcf import gear_model
from mjgear.simulation.cases import DropCase
from mjgear.simulation.history import DropHistory
from mjgear.simulation.runner import run_drop


@dataclass(frozen=True, eq=False)
class DropResult:
    """A simulated drop.

    Attributes
    ----------
    design : GearDesign
    case : DropCase
    metrics : DropMetrics
    history : DropHistory
    xml : str
        The MJCF that was run.
    """

    design: GearDesign
    case: DropCase
    metrics: DropMetrics
    history: DropHistory = field(repr=False)
    xml: str = field(repr=False)

    def __repr__(self) -> str:
        m = self.metrics
        landing = f"landing FAILED at t = {m.failure_time:.4f} s" if m.failed else "landing held"
        margin = f"margin of safety {m.margin_of_safety:.3f}" if math.isfinite(m.margin_of_safety) else \
            "no margin of safety (drop(..., failure_deflection=gear_failure_deflection(design)) gives it)"
        return (f"DropResult({self.design.name!r}, {self.design.mass:g} kg, sink {self.case.sink_speed:g} m/s: "
                f"load factor {m.load_factor:.3f}, deflection {m.deflection_fwd:.4f} / {m.deflection_rear:.4f} m, "
                f"max strain {m.max_strain:.4g}, {margin}, {landing})")


TRUNCATION_SPEED_FRACTION = 0.05
"""An impact phase that ends with the fuselage still sinking faster than this fraction of the
sink speed (and more than 0.01 m/s) has not reached the largest compression [-]."""


def drop(
    design: GearDesign,
    case: DropCase | None = None,
    *,
    settings: ModelSettings | None = None,
    failure_deflection: float = math.nan,
) -> DropResult:
    """Drop ``design`` as ``case`` says (default: 2 m/s, L = 2/3, friction 0.35, level).

    Parameters
    ----------
    design : GearDesign
    case : DropCase, optional
    settings : ModelSettings, optional
        Discretization and section-law choices.
    failure_deflection : float
        δ_U of the gear from a static pushover [m], for the margin of safety δ_U/δ − 1:
        :func:`mjgear.analyses.pushover.gear_failure_deflection` (about 4 s, at the case's
        friction, as ``mjgear drop`` does). Without it the margin of safety is NaN.

    Warns
    -----
    TruncatedImpactWarning
        A ``duration`` that ended the impact with the fuselage still sinking.

    Raises
    ------
    SimulationError
        If the run diverges.
    """
    case = case or DropCase()
    if not isinstance(case, DropCase):
        raise TypeError(f"case must be a DropCase; got {type(case).__name__} ({case!r:.60}).")
    if settings is not None and not isinstance(settings, ModelSettings):
        raise TypeError(f"settings must be a ModelSettings; got {type(settings).__name__} ({settings!r:.60}).")
    if isinstance(failure_deflection, bool) or not isinstance(failure_deflection, (int, float)) or \
            not (math.isnan(failure_deflection) or failure_deflection > 0.0):
        raise ValueError(f"failure_deflection must be a positive δ_U [m] (or nan: no margin of safety); got "
                         f"{failure_deflection!r}.")
    gear = as_deck(design)  # the one gear description downstream (a design becomes its deck here)
    generated = gear_model(gear, scene="drop", settings=settings, friction=case.friction, timestep=case.timestep,
                           symmetric=case.half_model)
    history = run_drop(gear, case, generated)
    _warn_if_truncated(history, case)
    return DropResult(
        design=design,
        case=case,
        metrics=compute_metrics(history, failure_deflection=failure_deflection),
        history=history,
        xml=generated.xml,
    )


def impact_truncated(history: DropHistory, sink_speed: float) -> float:
    """The fuselage's sink speed at the end of the impact phase [m/s] if it is still sinking
    there (TRUNCATION_SPEED_FRACTION of ``sink_speed`` [m/s], at least 0.01 m/s), else 0."""
    impact = np.flatnonzero(history.phase == 0)
    if impact.size == 0:
        return 0.0
    sinking = -float(history.cg_velocity[impact[-1]])
    return sinking if sinking > max(TRUNCATION_SPEED_FRACTION * sink_speed, 0.01) else 0.0


def _warn_if_truncated(history: DropHistory, case: DropCase) -> None:
    from mjgear.errors import TruncatedImpactWarning

    sinking = impact_truncated(history, case.sink_speed)
    if sinking:
        warnings.warn(f"the impact phase ended at t = {history.time[history.phase == 0][-1]:.4f} s (duration = "
                      f"{case.duration} s) with the fuselage still sinking at {sinking:.3f} m/s: the largest "
                      "compression was not reached, so the load factor, deflections and strains under-read the "
                      "landing. Leave duration at None (until the rebound) or lengthen it.",
                      TruncatedImpactWarning, stacklevel=3)


__all__ = ["DropCase", "DropHistory", "DropMetrics", "DropResult", "drop"]
