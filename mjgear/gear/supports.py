"""Supports of a standalone member in a pushover (:func:`mjgear.analyses.pushover.pushover`).

A :class:`Support` holds a point of the member, at an arc length, in some of its in-plane
degrees of freedom: ``x`` (along the member plane's horizontal axis), ``z`` (vertical) and
``rot`` (the in-plane rotation, about the plane's normal). The out-of-plane ones are held.
A ``stiffness`` makes the held ones elastic. Examples::

    Support(arc_length=0.0, fixed="x z rot")        # clamped
    Support(arc_length=0.0, fixed="x z")            # pinned
    Support(arc_length=0.0, fixed="x rot")          # a symmetry plane: z free
    Support(arc_length=0.4, fixed="z")              # a roller
    Support(arc_length=0.4, fixed="z", stiffness=2e6)   # a spring of 2e6 N/m under it
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from mjgear._validation import check_range

DOFS = ("x", "z", "rot")
"""The in-plane degrees of freedom a support can hold."""
UNITS = {"x": "N/m", "z": "N/m", "rot": "N·m/rad"}


@dataclass(frozen=True)
class Support:
    """A support of a member point.

    Parameters
    ----------
    arc_length : float
        Where along the member [m].
    fixed : str
        The in-plane dofs held, space-separated, from ``x``, ``z``, ``rot``.
    stiffness : float, mapping or None
        None: held rigidly. A number: every held dof is a spring of that stiffness
        (N/m for ``x`` and ``z``, N·m/rad for ``rot``). A mapping gives each dof its own
        (a dof left out of it is rigid).
    """

    arc_length: float
    fixed: str = "x z rot"
    stiffness: float | Mapping[str, float] | None = None

    def __post_init__(self) -> None:
        check_range(arc_length=self.arc_length, low=0.0, unit="m")
        tokens = self.fixed.split() if isinstance(self.fixed, str) else None
        if not tokens or any(t not in DOFS for t in tokens) or len(set(tokens)) != len(tokens):
            raise ValueError(f"fixed must name the held dofs, space-separated, from {', '.join(DOFS)} (each once); "
                             f"got {self.fixed!r}.")
        object.__setattr__(self, "fixed", " ".join(d for d in DOFS if d in tokens))
        if self.stiffness is not None:
            values = self.stiffness if isinstance(self.stiffness, Mapping) else {d: self.stiffness for d in tokens}
            for dof, value in values.items():
                if dof not in tokens:
                    raise ValueError(f"stiffness names {dof!r}, which the support does not hold (fixed={self.fixed!r}).")
                check_range(**{f"stiffness_{dof}": value}, low=0.0, low_inclusive=False, high=math.inf,
                            unit=UNITS[dof])

    @property
    def dofs(self) -> tuple[str, ...]:
        """The held dofs, in DOFS order."""
        return tuple(self.fixed.split())

    def stiffness_of(self, dof: str) -> float | None:
        """The spring stiffness of a held dof, None where it is rigid (or not held)."""
        if dof not in self.dofs or self.stiffness is None:
            return None
        if isinstance(self.stiffness, Mapping):
            value = self.stiffness.get(dof)
            return None if value is None else float(value)
        return float(self.stiffness)
