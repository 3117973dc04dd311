"""Landing cases: how the gear meets the ground (sink and forward speed, attitude, lift,
friction) and the numerics chosen for the run."""

from __future__ import annotations

import math
from dataclasses import dataclass

from mjgear._validation import check_choice, check_range
from mjgear.units import INCH, STANDARD_GRAVITY

LIMIT_DROP_HEIGHTS = (8.0 * INCH, 13.0 * INCH)
"""FAR 27.725 limit drop height range [m] (8–13 in)."""

ATTITUDE_LIMIT = 0.5
"""Largest pitch or roll at touchdown [rad] (28.6°)."""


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
        rotations (:mod:`mjgear.unloading`); ``dynamic`` runs on until the rebound has
        passed, then ramps the lift to W and lets the gear settle (the slower path it
        is verified against).
    symmetry : {"auto", "half", "full"}
        ``half`` runs the half model by symmetry (left half, half the mass;
        :func:`mjgear.mjcf.gear_model`), which needs a case symmetric about the x–z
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
    duration: float | None = None
    timestep: float | None = None
    unload: bool = True
    plastic: bool = True
    unloading: str = "static"
    symmetry: str = "auto"

    def __post_init__(self) -> None:
        check_range(sink_speed=self.sink_speed, low=0.0, low_inclusive=False, high=15.0, unit="m/s")
        check_range(lift_ratio=self.lift_ratio, low=0.0, high=1.5)
        check_range(friction=self.friction, low=0.0, high=2.0)
        check_range(pitch=self.pitch, low=-ATTITUDE_LIMIT, high=ATTITUDE_LIMIT, unit="rad")
        check_range(roll=self.roll, low=-ATTITUDE_LIMIT, high=ATTITUDE_LIMIT, unit="rad")
        check_range(forward_speed=self.forward_speed, low=0.0, high=40.0, unit="m/s")
        if self.duration is not None:
            check_range(duration=self.duration, low=0.0, low_inclusive=False, high=10.0, unit="s")
        if self.timestep is not None:
            check_range(timestep=self.timestep, low=1e-7, high=1e-3, unit="s")
        check_choice(("static", "dynamic"), unloading=self.unloading)
        check_choice(("auto", "half", "full"), symmetry=self.symmetry)
        if self.symmetry == "half" and self.roll != 0.0:
            raise ValueError(f"symmetry='half' needs a case symmetric about the x-z plane; got roll = {self.roll:.6g} rad "
                             "(use symmetry='full' or 'auto').")

    @property
    def half_model(self) -> bool:
        """Whether this case runs on the half model (see ``symmetry``)."""
        return self.symmetry == "half" or (self.symmetry == "auto" and self.roll == 0.0)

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
