"""The package's exceptions and warnings, and how MuJoCo says a run has diverged.

Every error mjgear raises on purpose is one of these, or a ValueError that names the input,
its value and the allowed range (:mod:`mjgear._validation` words most of them)."""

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
    energy in. mjgear.simulation.runner runs such a drop again at a smaller step."""


class WeldInstabilityError(NumericalInstabilityError):
    """The loop-closing welds pumped energy into a run (MuJoCo's soft welds between the
    lightest segments, at a time constant of two steps)."""


class MaterialCurveWarning(UserWarning):
    """A material whose moment–curvature curve ends where the user may not expect."""


class UnloadingError(SimulationError):
    """The static solve of the unloaded gear did not converge."""


class UnloadingFailedWarning(RuntimeWarning):
    """A drop's unloading (for the residual deflections) failed; its impact was kept."""


class TruncatedImpactWarning(UserWarning):
    """A drop whose impact phase ended (a ``duration`` too short) before the gear's largest
    compression: its load factor, deflections and strains under-read the landing."""


class BudgetWarning(UserWarning):
    """An optimization budget too small for its method to start (its start design and what
    it samples before its first step): the message says what the run does instead."""


class BudgetExhausted(RuntimeError):
    """The run's budget of new evaluations is spent."""


class StopRequested(RuntimeError):
    """The user's callback asked to stop."""


class ArchiveError(ValueError):
    """An archive that cannot be read: corrupt, truncated or not an archive at all."""
