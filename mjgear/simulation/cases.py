"""Landing cases: how the gear meets the ground (sink and forward speed, attitude, lift,
friction) and the numerics chosen for the run."""

from __future__ import annotations

import numpy as np

import math
from dataclasses import dataclass

from mjgear._validation import check_choice, check_range
from mjgear.units import INCH, STANDARD_GRAVITY

LIMIT_DROP_HEIGHTS = (8.0 * INCH, 13.0 * INCH)
"""FAR 27.725 limit drop height range [m] (8–13 in)."""

MAX_LIFT_RATIO = 1.0
"""Largest rotor lift over the weight [-]: at L = W the gear absorbs only the kinetic energy
(FAR 27.727's reserve-energy drop, 1.5 × the limit drop's 2/3); above it the rotor would lift
the helicopter off."""
LIFT_RATIO_WHY = ("A rotor lift above the weight lifts the helicopter off instead of landing it: the ground "
                  "would see no landing load. FAR 27.727 caps the reserve-energy drop's lift at 1.0 W.")
MAX_SINK_SPEED = 15.0
"""Largest sink speed at contact [m/s] (a drop from 11.5 m: a crash, not a landing)."""

MAX_DROP_HEIGHT = MAX_SINK_SPEED**2 / (2.0 * STANDARD_GRAVITY)
"""The drop height of MAX_SINK_SPEED [m] (11.47 m)."""

ATTITUDE_LIMIT = 0.5
"""Largest pitch or roll at touchdown [rad] (28.6°)."""


MIN_DURATION = 1e-3
"""Shortest impact phase a DropCase may ask for [s] (5 recorded samples)."""


@dataclass(frozen=True)
class DropCase:
    """A landing: how the gear meets the ground.

    Parameters
    ----------
    sink_speed : float
        Vertical speed at contact [m/s] (2 m/s ≈ the 8 in FAR 27.725 drop).
    lift_ratio : float
        Rotor lift L as a fraction of the weight W, applied at the CG [-]
        (FAR 27.473: at most 2/3 for a limit drop).
    friction : float
        Skid–ground friction coefficient [-].
    pitch, roll : float
        Attitude at contact [rad] (pitch nose-up positive, roll left-wing-down positive).
    forward_speed : float
        Horizontal speed along x at contact [m/s].
    side_speed : float
        Horizontal speed along y at contact [m/s] (+: to the left, a drift; the skids
        slide sideways and friction loads them across: FAR 27.501(d)'s side loads).
    ground_under : {"both", "left", "right"}
        Which skids find ground: ``left`` (or ``right``) lands the gear on that skid only,
        the other side's skid and legs passing through the ground (FAR 27.501(e)'s one-skid
        landing; the unbalanced moment is resisted by the fuselage's roll inertia).
    duration : float or None
        Impact phase length [s]; None: until the rebound has passed or the gear has
        settled (at most MAX_IMPACT_DURATION).
    timestep : float or None
        Integration step [s]; None: chosen from the model.
    unload : bool
        After the impact, find the residual deflections of the unloaded gear.
    unloading : {"static", "dynamic"}
        How: ``static`` ends the run once the plastic state has stopped changing and
        the gear is unloading, and solves the unloaded structure with its permanent
        rotations (:mod:`mjgear.simulation.unloading`); ``dynamic`` runs on until the rebound has
        passed, then ramps the lift to W and lets the gear settle (the slower path it
        is verified against).
    symmetry : {"auto", "half", "full"}
        ``half`` runs the half model by symmetry (left half, half the mass;
        :func:`mjgear.model.mjcf.gear_model`), which needs a case symmetric about the x–z
        plane (no roll); ``auto`` takes it whenever the case is.
    plastic : bool
        False keeps the hinges elastic (for checks).
    """

    sink_speed: float = 2.0
    lift_ratio: float = 2.0 / 3.0
    friction: float = 0.35
    pitch: float = 0.0
    roll: float = 0.0
    forward_speed: float = 0.0
    side_speed: float = 0.0
    ground_under: str = "both"
    duration: float | None = None
    timestep: float | None = None
    unload: bool = True
    plastic: bool = True
    unloading: str = "static"
    symmetry: str = "auto"

    def __post_init__(self) -> None:
        check_range(sink_speed=self.sink_speed, low=0.0, low_inclusive=False, high=MAX_SINK_SPEED, unit="m/s")
        check_range(lift_ratio=self.lift_ratio, low=0.0, high=MAX_LIFT_RATIO, why=LIFT_RATIO_WHY)
        check_range(friction=self.friction, low=0.0, high=2.0)
        check_range(pitch=self.pitch, low=-ATTITUDE_LIMIT, high=ATTITUDE_LIMIT, unit="rad")
        check_range(roll=self.roll, low=-ATTITUDE_LIMIT, high=ATTITUDE_LIMIT, unit="rad")
        check_range(forward_speed=self.forward_speed, low=0.0, high=40.0, unit="m/s")
        check_range(side_speed=self.side_speed, low=-40.0, high=40.0, unit="m/s")
        if self.duration is not None:
            check_range(duration=self.duration, low=MIN_DURATION, high=10.0, unit="s",
                        why="the record needs a few samples (one each 0.2 ms)")
        if self.timestep is not None:
            check_range(timestep=self.timestep, low=1e-5, high=1e-3, unit="s",
                        why="the default step is about 7e-5 s; below 1e-5 s a drop takes an hour")
        for flag in ("unload", "plastic"):
            if not isinstance(getattr(self, flag), (bool, np.bool_)):
                raise TypeError(f"{flag} must be true or false; got {getattr(self, flag)!r}.")
        check_choice(("static", "dynamic"), unloading=self.unloading)
        check_choice(("auto", "half", "full"), symmetry=self.symmetry)
        check_choice(("both", "left", "right"), ground_under=self.ground_under)
        if self.symmetry == "half" and not self.symmetric:
            raise ValueError(f"symmetry='half' needs a case symmetric about the x-z plane; got roll = {self.roll:.6g} rad, "
                             f"side_speed = {self.side_speed:.6g} m/s, ground_under = {self.ground_under!r} (use symmetry='full' or 'auto').")

    @property
    def symmetric(self) -> bool:
        """Whether the case is symmetric about the x–z plane (no roll, no side speed, both skids on the ground)."""
        return self.roll == 0.0 and self.side_speed == 0.0 and self.ground_under == "both"

    @property
    def paper_limits_apply(self) -> bool:
        """Whether the paper's design limits (clearance, Δδ, strain) apply to this case: its
        level, symmetric drop without forward speed (elsewhere they are shown for reference)."""
        return self.pitch == 0.0 and self.roll == 0.0 and self.forward_speed == 0.0 and self.symmetric

    @property
    def half_model(self) -> bool:
        """Whether this case runs on the half model (see ``symmetry``)."""
        return self.symmetry == "half" or (self.symmetry == "auto" and self.symmetric)

    @classmethod
    def from_drop_height(cls, drop_height: float, **kwargs) -> DropCase:
        """A free drop from ``drop_height`` [m]: v = √(2 g h), whatever rule it serves
        (FAR 27.725 limit drops are 8–13 in, :meth:`limit_drop`; FAR 27.727 reserve-energy
        drops 1.5 × that, :meth:`reserve_energy`)."""
        check_range(drop_height=drop_height, low=0.0, low_inclusive=False, high=MAX_DROP_HEIGHT, unit="m")
        return cls(sink_speed=math.sqrt(2.0 * STANDARD_GRAVITY * drop_height), **kwargs)

    @classmethod
    def limit_drop(cls, drop_height: float = 8.0 * INCH, *, lift_ratio: float = 2.0 / 3.0, **kwargs) -> DropCase:
        """FAR 27.725 limit drop from ``drop_height`` (8–13 in) [m]: v = √(2 g h)."""
        low, high = LIMIT_DROP_HEIGHTS
        check_range(drop_height=drop_height, low=low, high=high, unit="m")
        check_range(lift_ratio=lift_ratio, low=0.0, high=2.0 / 3.0)
        return cls(sink_speed=math.sqrt(2.0 * STANDARD_GRAVITY * drop_height), lift_ratio=lift_ratio, **kwargs)

    @classmethod
    def reserve_energy(
        cls, limit_drop_height: float = 8.0 * INCH, *, limit_lift_ratio: float = 2.0 / 3.0, **kwargs
    ) -> DropCase:
        """FAR 27.727 reserve-energy drop: 1.5 × the limit drop height, lift 1.5 × the
        limit-drop lift but at most W (the gear must not collapse)."""
        low, high = LIMIT_DROP_HEIGHTS
        check_range(limit_drop_height=limit_drop_height, low=low, high=high, unit="m")
        check_range(limit_lift_ratio=limit_lift_ratio, low=0.0, high=2.0 / 3.0)
        height = 1.5 * limit_drop_height
        return cls(
            sink_speed=math.sqrt(2.0 * STANDARD_GRAVITY * height),
            lift_ratio=min(1.5 * limit_lift_ratio, 1.0),
            **kwargs,
        )

    def to_dict(self) -> dict:
        """Plain data (SI)."""
        return {"schema_version": 2, **{k: getattr(self, k) for k in self.__dataclass_fields__}}

    @classmethod
    def from_dict(cls, data: dict) -> DropCase:
        """Inverse of :meth:`to_dict`; unknown keys are an error."""
        known = set(cls.__dataclass_fields__) | {"schema_version"}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown drop-case keys {unknown}; valid keys are {sorted(known)}.")
        return cls(**{k: v for k, v in data.items() if k != "schema_version"})
