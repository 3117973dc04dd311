"""Errors of the simulations."""

from __future__ import annotations


class SimulationError(RuntimeError):
    """A run that diverged or lost its accuracy; the message says when and what."""


class NumericalInstabilityError(SimulationError):
    """A run that diverged numerically, not physically: MuJoCo reported unstable positions,
    velocities or accelerations (and reset its state), or the loop-closing welds pumped
    energy in. mjgear.simulate runs such a drop again at a smaller step."""


class WeldInstabilityError(NumericalInstabilityError):
    """The loop-closing welds pumped energy into a run (MuJoCo's soft welds between the
    lightest segments, at a time constant of two steps)."""
