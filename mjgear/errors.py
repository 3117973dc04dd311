"""Errors of the simulations."""

from __future__ import annotations


class SimulationError(RuntimeError):
    """A run that diverged or lost its accuracy; the message says when and what."""
