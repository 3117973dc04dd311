"""``mjgear.drop``: a landing of a gear design, answered with its metrics and histories."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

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
        return (f"DropResult({self.design.name!r}, {self.design.mass:g} kg, sink {self.case.sink_speed:g} m/s: "
                f"load factor {m.load_factor:.3f}, deflection {m.deflection_fwd:.4f} / {m.deflection_rear:.4f} m, "
                f"max strain {m.max_strain:.4g}, {landing})")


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
        δ_U of the gear from a static pushover [m], for the margin of safety.

    Raises
    ------
    SimulationError
        If the run diverges.
    """
    case = case or DropCase()
    gear = as_deck(design)  # the one gear description downstream (a design becomes its deck here)
    generated = gear_model(gear, scene="drop", settings=settings, friction=case.friction, timestep=case.timestep,
                           symmetric=case.half_model)
    history = run_drop(gear, case, generated)
    return DropResult(
        design=design,
        case=case,
        metrics=compute_metrics(history, failure_deflection=failure_deflection),
        history=history,
        xml=generated.xml,
    )


__all__ = ["DropCase", "DropHistory", "DropMetrics", "DropResult", "drop"]
