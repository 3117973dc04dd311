"""SI constants and the conversions used at the edges (CLI, plots, reports).

Everything inside mjgear is SI (m, kg, s, N, Pa, rad). Only the CLI and plots
convert, with the helpers below, so that no module invents its own factor.
"""

from __future__ import annotations

STANDARD_GRAVITY = 9.80665
"""Standard acceleration of gravity [m/s²] (CGPM 1901)."""

MM_PER_M = 1.0e3
KN_PER_N = 1.0e-3
MPA_PER_PA = 1.0e-6
MICROSTRAIN_PER_STRAIN = 1.0e6
KNM_PER_NM = 1.0e-3
INCH = 0.0254
"""One inch [m]."""


def to_mm(length: float) -> float:
    """Length [m] -> [mm]."""
    return length * MM_PER_M


def to_kn(force: float) -> float:
    """Force [N] -> [kN]."""
    return force * KN_PER_N


def to_mpa(stress: float) -> float:
    """Stress [Pa] -> [MPa]."""
    return stress * MPA_PER_PA


def to_microstrain(strain: float) -> float:
    """Strain [-] -> [µε]."""
    return strain * MICROSTRAIN_PER_STRAIN


def to_g(acceleration: float) -> float:
    """Acceleration [m/s²] -> multiples of standard gravity [g]."""
    return acceleration / STANDARD_GRAVITY
