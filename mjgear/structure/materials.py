"""Materials: the Ramberg–Osgood stress–strain law and tabulated test curves.

The law (MIL-HDBK-5H eq. 9.3.2.4(b), docs/design.md §3)::

    ε = σ/E + 0.002 (σ/Fty)^n

is odd in σ (tension and compression alike) and is capped at the ultimate
stress Ftu: σ(ε) = min(σ_RO(ε), Ftu), or continued past it when asked
(``stress_beyond_ultimate = "continue"``). The failure strain ε_f ends every
moment–curvature curve (outer fibre at ε_f; the moment is held beyond it). Given
with Ftu alone it fixes n (the law reaches Ftu at ε_f); given with n it may lie
past the strain at Ftu, where the capped law is flat; n alone puts it at that
strain, and a MaterialCurveWarning says that the curve ends there.

This module is pure physics: no file I/O. :func:`mjgear.structure.library.get_material` reads
the library in ``data/materials.toml``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from mjgear._validation import check_array, check_range
from mjgear.errors import MaterialCurveWarning

FloatArray = npt.NDArray[np.float64]

BEYOND_ULTIMATE = ("cap", "continue")
"""What a Ramberg–Osgood law does past Ftu, up to the failure strain: held at Ftu ("cap",
the default) or continued along the law ("continue")."""


OFFSET_STRAIN = 0.002
"""Plastic strain that defines the yield stress Fty (0.2 % offset) [-]."""

_NEWTON_MAX_ITERATIONS = 100
_NEWTON_RELATIVE_TOLERANCE = 1e-14


def ramberg_osgood_exponent(
    *, youngs_modulus: float, yield_stress: float, ultimate_stress: float, ultimate_strain: float
) -> float:
    """Ramberg–Osgood exponent n through the ultimate point (Ftu, ε_u) [-].

    n = ln(ε_pu / 0.002) / ln(Ftu / Fty), ε_pu = ε_u − Ftu/E the plastic strain at
    Ftu (the usual one-point estimate, physics-references.md "Materials").
    """
    plastic_ultimate_strain = ultimate_strain - ultimate_stress / youngs_modulus
    if plastic_ultimate_strain <= OFFSET_STRAIN:
        raise ValueError(
            "failure_strain must exceed ultimate_stress/youngs_modulus + 0.002 to define a "
            f"Ramberg–Osgood exponent; got {ultimate_strain:.6g}."
        )
    return math.log(plastic_ultimate_strain / OFFSET_STRAIN) / math.log(ultimate_stress / yield_stress)


@dataclass(frozen=True)
class Material:
    """An isotropic metal for tube bending.

    Parameters
    ----------
    name : str
        Library name, e.g. ``"Al7075-T6"``.
    youngs_modulus : float
        Young's modulus E [Pa].
    poisson_ratio : float
        Poisson's ratio ν [-].
    density : float
        Mass density ρ [kg/m³].
    yield_stress : float
        Tensile yield stress Fty at 0.2 % offset [Pa].
    ultimate_stress : float
        Ultimate tensile stress Ftu [Pa].
    ramberg_osgood_n : float
        Ramberg–Osgood exponent n [-].
    failure_strain : float
        Strain at which the material is taken to fail [-]; the stress is held at
        Ftu beyond it. Must lie beyond the yield strain.
    basis : str
        What the values are ("typical", "A-basis", "test data", ...).
    source : str
        Where the values come from.
    table_strain, table_stress : tuple of float, optional
        A tabulated σ–ε curve (test data) starting at (0, 0), strictly
        increasing strain [-] and non-decreasing stress [Pa]. When given it
        replaces the Ramberg–Osgood law; build it with :meth:`from_table`.
    stress_beyond_ultimate : {"cap", "continue"}
        A Ramberg–Osgood law past Ftu: held at Ftu (default) or continued along the law.
        Either way the moment–curvature curve runs to the failure strain and is flat
        beyond it.
    """

    name: str
    youngs_modulus: float
    poisson_ratio: float
    density: float
    yield_stress: float
    ultimate_stress: float
    ramberg_osgood_n: float
    failure_strain: float
    basis: str = ""
    source: str = ""
    table_strain: tuple[float, ...] | None = field(default=None, repr=False)
    table_stress: tuple[float, ...] | None = field(default=None, repr=False)
    stress_beyond_ultimate: str = "cap"

    def __post_init__(self) -> None:
        if self.stress_beyond_ultimate not in BEYOND_ULTIMATE:
            raise ValueError(f"stress_beyond_ultimate must be one of {', '.join(repr(b) for b in BEYOND_ULTIMATE)}; "
                             f"got {self.stress_beyond_ultimate!r}.")
        check_range(youngs_modulus=self.youngs_modulus, low=0.0, low_inclusive=False, high=1e13, unit="Pa")
        check_range(poisson_ratio=self.poisson_ratio, low=0.0, high=0.5, high_inclusive=False)
        check_range(density=self.density, low=0.0, low_inclusive=False, high=1e5, unit="kg/m³")
        check_range(yield_stress=self.yield_stress, low=0.0, low_inclusive=False, high=1e11, unit="Pa")
        tabulated = self.table_strain is not None
        # A Ramberg–Osgood law needs hardening (Ftu > Fty); a tabulated curve may be
        # perfectly plastic (Ftu = Fty).
        check_range(
            ultimate_stress=self.ultimate_stress,
            low=self.yield_stress,
            low_inclusive=tabulated,
            high=1e11,
            unit="Pa",
        )
        check_range(ramberg_osgood_n=self.ramberg_osgood_n, low=1.0, low_inclusive=False, high=1000.0)
        check_range(
            failure_strain=self.failure_strain,
            low=self.yield_stress / self.youngs_modulus,
            low_inclusive=False,
            high=1.0,
        )
        if (self.table_strain is None) != (self.table_stress is None):
            raise ValueError("table_strain and table_stress must be given together.")
        if tabulated:
            strain = check_array(table_strain=self.table_strain, low=0.0, high=1.0, ndim=1, min_size=3)
            stress = check_array(table_stress=self.table_stress, low=0.0, high=1e11, unit="Pa", ndim=1, min_size=3)
            if strain.shape != stress.shape:
                raise ValueError(
                    f"table_strain and table_stress must have the same length; got {strain.size} and {stress.size}."
                )
            if strain[0] != 0.0 or stress[0] != 0.0:
                raise ValueError("the tabulated curve must start at (0, 0).")
            if np.any(np.diff(strain) <= 0.0):
                raise ValueError("table_strain must be strictly increasing.")
            if np.any(np.diff(stress) < 0.0):
                raise ValueError("table_stress must be non-decreasing.")

    # ------------------------------------------------------------------ constructors
    @classmethod
    def ramberg_osgood(
        cls,
        name: str,
        *,
        youngs_modulus: float,
        poisson_ratio: float,
        density: float,
        yield_stress: float,
        ultimate_stress: float,
        ramberg_osgood_n: float | None = None,
        failure_strain: float | None = None,
        basis: str = "",
        source: str = "",
        stress_beyond_ultimate: str = "cap",
    ) -> Material:
        """A Ramberg–Osgood material; give n, the failure strain, or both.

        With only the failure strain, n passes the law through (ε_f, Ftu)
        (:func:`ramberg_osgood_exponent`). With only n, the failure strain is
        where the law reaches Ftu, ε_u: the moment–curvature curve ends there and
        the hinge moment is held beyond it (about 2.5 % below the moment of a curve
        continued to 3 % strain for 7075-T6), which a :class:`MaterialCurveWarning`
        says. Give the failure strain (the elongation) as well to continue the curve
        past ε_u, held at Ftu or along the law (``stress_beyond_ultimate``).
        """
        if ramberg_osgood_n is None and failure_strain is None:
            raise ValueError(f"material {name!r}: give ramberg_osgood_n, failure_strain or both.")
        check_range(youngs_modulus=youngs_modulus, low=0.0, low_inclusive=False, high=1e13, unit="Pa")
        check_range(yield_stress=yield_stress, low=0.0, low_inclusive=False, high=1e11, unit="Pa")
        check_range(ultimate_stress=ultimate_stress, low=yield_stress, low_inclusive=False, high=1e11, unit="Pa")
        if ramberg_osgood_n is None:
            assert failure_strain is not None
            ramberg_osgood_n = ramberg_osgood_exponent(
                youngs_modulus=youngs_modulus,
                yield_stress=yield_stress,
                ultimate_stress=ultimate_stress,
                ultimate_strain=failure_strain,
            )
        if failure_strain is None:
            check_range(ramberg_osgood_n=ramberg_osgood_n, low=1.0, low_inclusive=False, high=1000.0)
            failure_strain = ultimate_stress / youngs_modulus + OFFSET_STRAIN * (
                ultimate_stress / yield_stress
            ) ** ramberg_osgood_n
            warnings.warn(
                f"material {name!r} is given by ramberg_osgood_n alone: its moment–curvature curve ends at "
                f"ε_u = {failure_strain:.4g}, where the law reaches Ftu, and the hinge moment is held beyond it. "
                "Give failure_strain (the elongation) to continue the curve, held at Ftu (stress_beyond_ultimate = "
                "'cap') or along the law ('continue').",
                MaterialCurveWarning,
                stacklevel=2,
            )
        return cls(
            name=name,
            youngs_modulus=youngs_modulus,
            poisson_ratio=poisson_ratio,
            density=density,
            yield_stress=yield_stress,
            ultimate_stress=ultimate_stress,
            ramberg_osgood_n=ramberg_osgood_n,
            failure_strain=failure_strain,
            basis=basis,
            source=source,
            stress_beyond_ultimate=stress_beyond_ultimate,
        )

    @classmethod
    def from_table(
        cls,
        name: str,
        strain: npt.ArrayLike,
        stress: npt.ArrayLike,
        *,
        poisson_ratio: float,
        density: float,
        basis: str = "test data",
        source: str = "",
    ) -> Material:
        """A material defined by a tabulated σ–ε curve (e.g. a coupon test).

        The curve is linear between points and held at its last stress beyond its
        last strain (the failure strain). E is the slope of the first segment,
        Fty the 0.2 %-offset intersection, Ftu the largest stress, and n the
        one-point Ramberg–Osgood estimate (reported, not used for stresses).
        """
        strain_array = check_array(strain=strain, low=0.0, high=1.0, ndim=1, min_size=3)
        stress_array = check_array(stress=stress, low=0.0, high=1e11, unit="Pa", ndim=1, min_size=3)
        if strain_array.shape != stress_array.shape or strain_array[0] != 0.0 or stress_array[0] != 0.0:
            raise ValueError("strain and stress must be equally long and start at (0, 0).")
        if np.any(np.diff(strain_array) <= 0.0):
            raise ValueError("strain must be strictly increasing.")
        youngs_modulus = stress_array[1] / strain_array[1]
        # Curve minus the 0.2 % offset line: positive at the start, negative past yield.
        offset_line = stress_array - youngs_modulus * (strain_array - OFFSET_STRAIN)
        crossing = np.flatnonzero(offset_line <= 0.0)
        if crossing.size == 0:
            raise ValueError("the tabulated curve never reaches the 0.2 % offset line: extend it.")
        j = int(crossing[0])
        # Linear intersection of the segment (j-1, j) with the offset line.
        w = -offset_line[j - 1] / (offset_line[j] - offset_line[j - 1])
        yield_stress = float(stress_array[j - 1] + w * (stress_array[j] - stress_array[j - 1]))
        ultimate_stress = float(stress_array.max())
        failure_strain = float(strain_array[-1])
        plastic = failure_strain - ultimate_stress / youngs_modulus
        if ultimate_stress > yield_stress and plastic > OFFSET_STRAIN:
            n = math.log(plastic / OFFSET_STRAIN) / math.log(ultimate_stress / yield_stress)
        else:
            n = 1000.0  # perfectly plastic plateau: the exponent is unbounded
        return cls(
            name=name,
            youngs_modulus=float(youngs_modulus),
            poisson_ratio=poisson_ratio,
            density=density,
            yield_stress=yield_stress,
            ultimate_stress=ultimate_stress,
            ramberg_osgood_n=float(min(n, 1000.0)),
            failure_strain=failure_strain,
            basis=basis,
            source=source,
            table_strain=tuple(float(x) for x in strain_array),
            table_stress=tuple(float(x) for x in stress_array),
        )

    # ------------------------------------------------------------------ properties
    @property
    def is_tabulated(self) -> bool:
        """True when the stresses come from a tabulated curve."""
        return self.table_strain is not None

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + ν)) [Pa]."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def yield_strain(self) -> float:
        """Total strain at Fty [-]: Fty/E + 0.002 (or from the table)."""
        return float(self.strain(self.yield_stress))

    # ------------------------------------------------------------------ laws
    def strain(self, stress: npt.ArrayLike) -> FloatArray:
        """Total strain ε(σ) [-] of the monotonic curve, odd in σ [Pa]."""
        sigma = np.asarray(stress, dtype=float)
        magnitude = np.abs(sigma)
        if self.is_tabulated:
            assert self.table_strain is not None and self.table_stress is not None
            eps = np.interp(magnitude, self.table_stress, self.table_strain)
        else:
            ratio = magnitude / self.yield_stress
            eps = magnitude / self.youngs_modulus + OFFSET_STRAIN * ratio**self.ramberg_osgood_n
        return np.copysign(eps, sigma)

    def stress(self, strain: npt.ArrayLike) -> FloatArray:
        """Stress σ(ε) [Pa] for total strain ε [-]; odd, capped at Ftu.

        The Ramberg–Osgood law is inverted by vectorized Newton iteration from an
        upper bound (the law is convex and increasing in σ, so the iterates
        decrease monotonically onto the root): relative accuracy ~1e-14.
        """
        eps = np.asarray(strain, dtype=float)
        magnitude = np.abs(eps)
        if self.is_tabulated:
            assert self.table_strain is not None and self.table_stress is not None
            sigma = np.interp(magnitude, self.table_strain, self.table_stress)
            return np.copysign(sigma, eps)
        sigma = self._ramberg_osgood_inverse(magnitude)
        if self.stress_beyond_ultimate == "cap":
            np.minimum(sigma, self.ultimate_stress, out=sigma)
        return np.copysign(sigma, eps)

    def _ramberg_osgood_inverse(self, strain_magnitude: FloatArray) -> FloatArray:
        # Solve a s + 0.002 s^n = x for s = σ/Fty, with a = Fty/E.
        a = self.yield_stress / self.youngs_modulus
        n = self.ramberg_osgood_n
        x = np.array(strain_magnitude, dtype=float).ravel()
        # Both terms are positive, so each alone bounds s from above.
        s = np.minimum(x / a, (x / OFFSET_STRAIN) ** (1.0 / n))
        active = np.ones(s.shape, dtype=bool)
        for _ in range(_NEWTON_MAX_ITERATIONS):
            sa = s[active]
            xa = x[active]
            power = OFFSET_STRAIN * sa ** (n - 1.0)
            residual = a * sa + power * sa - xa
            step = residual / (a + n * power)
            s[active] = sa - step
            converged = np.abs(step) <= _NEWTON_RELATIVE_TOLERANCE * np.maximum(sa, 1e-300)
            idx = np.flatnonzero(active)
            active[idx[converged]] = False
            if not active.any():
                break
        return (s * self.yield_stress).reshape(np.shape(strain_magnitude))

    # ------------------------------------------------------------------ dict I/O
    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (SI) with a schema version."""
        data: dict[str, Any] = {
            "schema_version": 1,
            "name": self.name,
            "youngs_modulus": self.youngs_modulus,
            "poisson_ratio": self.poisson_ratio,
            "density": self.density,
            "yield_stress": self.yield_stress,
            "ultimate_stress": self.ultimate_stress,
            "ramberg_osgood_n": self.ramberg_osgood_n,
            "failure_strain": self.failure_strain,
            "basis": self.basis,
            "source": self.source,
        }
        if self.stress_beyond_ultimate != "cap":
            data["stress_beyond_ultimate"] = self.stress_beyond_ultimate
        if self.is_tabulated:
            data["table_strain"] = list(self.table_strain or ())
            data["table_stress"] = list(self.table_stress or ())
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Material:
        """Inverse of :meth:`to_dict`; unknown keys are an error."""
        known = {f for f in cls.__dataclass_fields__} | {"schema_version"}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown material keys {unknown}; valid keys are {sorted(known)}.")
        values = {k: v for k, v in data.items() if k != "schema_version"}
        for key in ("table_strain", "table_stress"):
            if values.get(key) is not None:
                values[key] = tuple(float(x) for x in values[key])
        return cls(**values)
