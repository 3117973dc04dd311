"""Errors of the simulations, and how MuJoCo says a run has diverged."""

from __future__ import annotations

import mujoco

DIVERGENCE_WARNINGS = ((mujoco.mjtWarning.mjWARN_BADQPOS, "positions"), (mujoco.mjtWarning.mjWARN_BADQVEL, "velocities"),
                       (mujoco.mjtWarning.mjWARN_BADQACC, "accelerations"))
"""MuJoCo's warnings of a diverged step (after which it resets the data), with what each is of."""


def mujoco_diverged(data: mujoco.MjData) -> str:
    """What MuJoCo found non-finite or huge in ``data`` so far ("positions", ...), or ""."""
    for warning, what in DIVERGENCE_WARNINGS:
        if data.warning[warning].number:
            return what
    return ""


class SimulationError(RuntimeError):
    """A run that diverged or lost its accuracy; the message says when and what."""


class NumericalInstabilityError(SimulationError):
    """A run that diverged numerically, not physically: MuJoCo reported unstable positions,
    velocities or accelerations (and reset its state), or the loop-closing welds pumped
    energy in. mjgear.simulate runs such a drop again at a smaller step."""


class WeldInstabilityError(NumericalInstabilityError):
    """The loop-closing welds pumped energy into a run (MuJoCo's soft welds between the
    lightest segments, at a time constant of two steps)."""
