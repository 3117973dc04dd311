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


POUND = 0.45359237
"""One pound (avoirdupois) [kg]."""
POUND_FORCE = POUND * STANDARD_GRAVITY
"""One pound-force [N]."""

INPUT_UNITS: dict[str, dict[str, float]] = {
    "m": {"m": 1.0, "mm": 1.0e-3, "cm": 1.0e-2, "in": INCH},
    "kg": {"kg": 1.0, "g": 1.0e-3, "lb": POUND},
    "N": {"N": 1.0, "kN": 1.0e3, "lbf": POUND_FORCE},
    "N·s/m": {"N·s/m": 1.0, "kN·s/m": 1.0e3, "lbf·s/in": POUND_FORCE / INCH},
    "kg·m²": {"kg·m²": 1.0},
    "rad": {"rad": 1.0, "deg": 3.141592653589793 / 180.0},
    "-": {"-": 1.0},
}
"""Units a design file may give each SI unit in, with the factor to SI (the file's value
× factor = SI value); converted on reading, written back in SI."""


def to_si(value: float, unit: str, si_unit: str) -> float:
    """``value`` in ``unit`` converted to ``si_unit``.

    Raises
    ------
    ValueError
        ``unit`` is not one of INPUT_UNITS[si_unit].
    """
    factors = INPUT_UNITS[si_unit]
    if unit not in factors:
        raise ValueError(f"unit {unit!r} is not a unit of {si_unit!r}; give one of {', '.join(factors)}.")
    return value * factors[unit]


STRAIN_METRICS = ("max_strain", "strain_variation", "strain_average")
LOAD_FACTOR_METRICS = ("load_factor", "ground_load_factor")


def display_unit(name: str, si_unit: str = "") -> tuple[float, str]:
    """The factor from SI and the unit a metric or parameter is shown in at the edge:
    strains in µε, load factors in g, lengths in mm, angles in degrees, others in SI.
    ``si_unit`` is the quantity's SI unit where the name does not tell it (a design
    parameter's, from its table)."""
    if name in STRAIN_METRICS:
        return MICROSTRAIN_PER_STRAIN, "µε"
    if name in LOAD_FACTOR_METRICS:
        return 1.0, "g"
    if si_unit == "m" or (not si_unit and ("deflection" in name or name == "clearance")):
        return MM_PER_M, "mm"
    if si_unit == "rad":
        return 180.0 / 3.141592653589793, "°"
    return 1.0, si_unit
