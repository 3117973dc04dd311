"""Materials: their σ–ε laws, the Ramberg–Osgood law and tabulated test curves built in.

The Ramberg–Osgood law (MIL-HDBK-5H eq. 9.3.2.4(b), docs/design.md §3)::

    ε = σ/E + 0.002 (σ/Fty)^n

is odd in σ (tension and compression alike) and is capped at the ultimate
stress Ftu: σ(ε) = min(σ_RO(ε), Ftu), or continued past it when asked
(``stress_beyond_ultimate = "continue"``). The failure strain ε_f ends every
moment–curvature curve (outer fibre at ε_f; the moment is held beyond it). Given
with Ftu alone it fixes n (the law reaches Ftu at ε_f); given with n it may lie
past the strain at Ftu, where the capped law is flat; n alone puts it at that
strain, and a MaterialCurveWarning says that the curve ends there.

A law is one entry of the laws' table (:class:`MaterialLaw`, :func:`register_material_law`):
its monotonic curve both ways (ε(σ) and σ(ε) for magnitudes; a material's curve is odd), its
checks, and how it reads its own parameters from a deck's or the library's table of a material
(:class:`MaterialEntry`). :meth:`Material.strain` and :meth:`Material.stress` dispatch through
the table by ``Material.law``; the deck reader and the library read any registered law by its
name (``law = "<name>"``; without it, "tabulated" where a table is given, else "ramberg_osgood",
as they always have). The two built-in laws are entered the same way, at the end of this
module; a law of one's own is one :func:`register_material_law` call
(tests/test_extension_points.py adds a bilinear one).

This module is pure physics: no file I/O. :func:`mjgear.structure.library.get_material` reads
the library in ``data/materials.toml``.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from mjgear._registry import Registry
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


STIFFNESS_WHY = ("No tube material is softer than 100 MPa (aluminium 71 GPa, steel 205 GPa): a value in MPa read "
                 "as Pa? (a deck's stress_unit)")
"""Why a Young's modulus below 1e8 Pa is refused."""
STRENGTH_WHY = "A yield stress below 0.1 MPa: a value in MPa read as Pa? (a deck's stress_unit)"
"""Why a yield stress below 1e5 Pa is refused."""

BUILTIN_LAWS: tuple[str, ...] = ("ramberg_osgood", "tabulated")
"""The material laws mjgear ships, entered in the laws' table at the end of this module."""


@dataclass(frozen=True)
class MaterialLaw:
    """One σ–ε law of the laws' table (:func:`register_material_law`).

    Attributes
    ----------
    name : str
        Its name: ``Material.law``, and ``law = "<name>"`` in a deck's or the library's table
        of a material.
    strain : callable (Material, |σ| [Pa] array) -> |ε| [-] array
        The monotonic curve ε(σ) for stress magnitudes; :meth:`Material.strain` makes it odd.
    stress : callable (Material, |ε| [-] array) -> |σ| [Pa] array
        Its inverse σ(ε) for strain magnitudes, to the failure strain and beyond (the
        moment–curvature curve ends at the failure strain); :meth:`Material.stress` makes it odd.
    read : callable (MaterialEntry) -> Material
        Builds the material from its table in a deck or the library: every number through
        ``entry.value`` ([-], kg/m³) or ``entry.stress`` (to Pa), so units and expressions are the
        reader's business.
    keys : tuple of str
        The keys its table may hold (besides ``law``); the readers refuse others.
    parameters : tuple of str
        The names of its own parameters, beyond the fields of :class:`Material`, which a material
        of the law holds in ``law_parameters`` [SI]; every one must be given.
    check : callable (Material) -> None, optional
        Its checks of a material (its parameters, a table): raises ValueError naming the
        problem. The common fields (E, ν, ρ, Fty, Ftu ≥ Fty, n, ε_f) are checked for every law.
    allows_plateau : bool
        Whether Ftu may equal Fty (a perfectly plastic curve); else Ftu > Fty.
    description : str
        What it is, in a line.
    """

    name: str
    strain: Callable[[Material, FloatArray], FloatArray]
    stress: Callable[[Material, FloatArray], FloatArray]
    read: Callable[[MaterialEntry], Material]
    keys: tuple[str, ...]
    parameters: tuple[str, ...] = ()
    check: Callable[[Material], None] | None = None
    allows_plateau: bool = False
    description: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name or not all(c.isalnum() or c in "-_" for c in self.name):
            raise ValueError(f"a material law's name is letters, digits, '-' and '_'; got {self.name!r}.")
        for what in ("strain", "stress", "read"):
            if not callable(getattr(self, what)):
                raise ValueError(f"{what} of material law {self.name!r} must be callable.")
        if self.check is not None and not callable(self.check):
            raise ValueError(f"check of material law {self.name!r} must be callable or None.")
        for what in ("keys", "parameters"):
            names = getattr(self, what)
            if isinstance(names, str) or not all(isinstance(k, str) for k in names):
                raise ValueError(f"{what} of material law {self.name!r} must be a sequence of names; got {names!r}.")
            object.__setattr__(self, what, tuple(names))
        if "law" in self.keys:
            raise ValueError(f"keys of material law {self.name!r}: 'law' names the law; leave it out.")


_LAWS: Registry[MaterialLaw] = Registry("material law", MaterialLaw, builtin=BUILTIN_LAWS)


def register_material_law(law: MaterialLaw) -> MaterialLaw:
    """Enter ``law`` in the laws' table (the same entry twice is a no-op; another under a
    taken name is an error)."""
    return _LAWS.register(law)


def unregister_material_law(name: str) -> None:
    """Remove a law of one's own from the table (the built-in ones stay)."""
    _LAWS.unregister(name)


def law_names() -> tuple[str, ...]:
    """Every law a material may name: the built-in ones, then the registered ones."""
    return _LAWS.names()


def material_law(name: str) -> MaterialLaw:
    """The table's entry for the law ``name``; an unknown name is an error naming the known ones."""
    law = _LAWS.get(name)
    if law is None:
        raise ValueError(f"unknown material law {name!r}; known laws: {', '.join(law_names())}.")
    return law


def material_keys() -> tuple[str, ...]:
    """Every key a material's table may hold under some registered law, and ``law``."""
    keys = dict.fromkeys(k for law in _LAWS.entries() for k in law.keys)
    return tuple(keys) + ("law",)


def _as_written(value: Any, where: str) -> Any:
    return value


@dataclass(frozen=True)
class MaterialEntry:
    """One material's table as a file gives it (a deck's ``[materials.name]``, a library entry),
    with how its reader turns values into numbers: what a law's ``read`` sees.

    Attributes
    ----------
    name : str
        The material's name.
    data : Mapping
        The table, as written.
    where : str
        Where it is, for messages (``"materials.coupon"``).
    default_source : str
        The material's ``source`` where the table gives none.
    stress_factor : float
        Pa per stress unit as written (a deck's ``stress_unit``; 1 for the library, in Pa).
    number : callable (value, where) -> float
        A value as written to a number (a deck evaluates expressions of its parameters; the
        library takes it as it is).
    require : callable (key) -> value, optional
        ``data[key]``, or the reader's error that it is missing (default: a ValueError).
    """

    name: str
    data: Mapping[str, Any]
    where: str
    default_source: str = ""
    stress_factor: float = 1.0
    number: Callable[[Any, str], Any] = _as_written
    require: Callable[[str], Any] | None = None

    @property
    def law(self) -> str:
        """The law it names (``law = "<name>"``); without one, "tabulated" where it gives a
        table, else "ramberg_osgood"."""
        if "law" in self.data:
            return self.data["law"]
        return "tabulated" if "table_strain" in self.data or "table_stress" in self.data else "ramberg_osgood"

    def has(self, key: str) -> bool:
        """Whether the table gives ``key``."""
        return key in self.data

    def raw(self, key: str) -> Any:
        """``key`` as written; it must be given."""
        if self.require is not None:
            return self.require(key)
        if key not in self.data:
            raise ValueError(f"{self.where}: missing {key}.")
        return self.data[key]

    def value(self, key: str) -> float:
        """The number ``key`` as written ([-], kg/m³, ...: no unit conversion); it must be given."""
        return self.number(self.raw(key), f"{self.where}.{key}")

    def stress(self, key: str) -> float:
        """The stress (or modulus) ``key`` [Pa]: as written times :attr:`stress_factor`."""
        return self.value(key) * self.stress_factor

    def values(self, key: str) -> list[float]:
        """The list of numbers ``key`` as written; it must be given."""
        return [self.number(v, f"{self.where}.{key}[{k}]") for k, v in enumerate(self.raw(key))]

    def stresses(self, key: str) -> list[float]:
        """The list of stresses ``key`` [Pa]."""
        return [v * self.stress_factor for v in self.values(key)]

    def text(self, key: str, default: str) -> str:
        """The text ``key``, or ``default`` where it is not given."""
        return str(self.data.get(key, default))


def read_material(entry: MaterialEntry) -> Material:
    """The material of ``entry`` by its law (:attr:`MaterialEntry.law`): the law's own reader,
    then no key outside the law's."""
    law = material_law(entry.law)
    material = law.read(entry)
    foreign = sorted(set(entry.data) - set(law.keys) - {"law"})
    if foreign:
        raise ValueError(f"{entry.where}: the {law.name!r} law takes no {', '.join(foreign)}; "
                         f"its keys are {', '.join(law.keys)}.")
    return material


@dataclass(frozen=True)
class Material:
    """An isotropic metal for tube bending, by one law of the laws' table (:class:`MaterialLaw`).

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
    law : str
        The name of its σ–ε law in the laws' table (:func:`law_names`). Left empty it is
        "tabulated" where a table is given, else "ramberg_osgood"; the material holds the name.
    law_parameters : mapping of str to float (or tuple of float)
        The law's own parameters [SI] beyond the fields above (:attr:`MaterialLaw.parameters`;
        none for the built-in laws), held as sorted (name, value) pairs; see
        :meth:`law_parameter`.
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
    law: str = field(default="", repr=False)
    law_parameters: tuple[tuple[str, Any], ...] = field(default=(), repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.law, str):
            raise TypeError(f"law must be the name of a material law; got {self.law!r}.")
        object.__setattr__(self, "law", self.law or self._default_law())
        law = material_law(self.law)
        object.__setattr__(self, "law_parameters", _law_parameters(self.law, self.law_parameters))
        if self.stress_beyond_ultimate not in BEYOND_ULTIMATE:
            raise ValueError(f"stress_beyond_ultimate must be one of {', '.join(repr(b) for b in BEYOND_ULTIMATE)}; "
                             f"got {self.stress_beyond_ultimate!r}.")
        check_range(youngs_modulus=self.youngs_modulus, low=1e8, high=1e13, unit="Pa", why=STIFFNESS_WHY)
        check_range(poisson_ratio=self.poisson_ratio, low=0.0, high=0.5, high_inclusive=False)
        check_range(density=self.density, low=0.0, low_inclusive=False, high=1e5, unit="kg/m³")
        check_range(yield_stress=self.yield_stress, low=1e5, high=1e11, unit="Pa", why=STRENGTH_WHY)
        # A Ramberg–Osgood law needs hardening (Ftu > Fty); a tabulated curve may be
        # perfectly plastic (Ftu = Fty).
        check_range(
            ultimate_stress=self.ultimate_stress,
            low=self.yield_stress,
            low_inclusive=law.allows_plateau,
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
        names = tuple(k for k, _ in self.law_parameters)
        if set(names) != set(law.parameters):
            raise ValueError(f"material law {self.law!r} takes the parameters ({', '.join(law.parameters)}); "
                             f"got ({', '.join(names)}).")
        if law.check is not None:
            law.check(self)

    def _default_law(self) -> str:
        """The law of a material that names none: "tabulated" with a table, else "ramberg_osgood"."""
        return "tabulated" if self.table_strain is not None else "ramberg_osgood"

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
        check_range(youngs_modulus=youngs_modulus, low=1e8, high=1e13, unit="Pa", why=STIFFNESS_WHY)
        check_range(yield_stress=yield_stress, low=1e5, high=1e11, unit="Pa", why=STRENGTH_WHY)
        check_range(ultimate_stress=ultimate_stress, low=yield_stress, low_inclusive=False, high=1e11, unit="Pa")
        if failure_strain is not None:
            check_range(failure_strain=failure_strain, low=0.0, low_inclusive=False, high=1.0)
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
    def law_parameter(self, name: str) -> Any:
        """The law's own parameter ``name`` [SI] (:attr:`MaterialLaw.parameters`)."""
        for key, value in self.law_parameters:
            if key == name:
                return value
        raise KeyError(f"material {self.name!r} (law {self.law!r}) has no parameter {name!r}; "
                       f"it has {', '.join(k for k, _ in self.law_parameters) or 'none'}.")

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
        """Total strain at Fty [-] by the law: Fty/E + 0.002 for Ramberg–Osgood (or from the table)."""
        return float(self.strain(self.yield_stress))

    # ------------------------------------------------------------------ laws
    def strain(self, stress: npt.ArrayLike) -> FloatArray:
        """Total strain ε(σ) [-] of the monotonic curve, odd in σ [Pa]: the law's ε(|σ|)."""
        sigma = np.asarray(stress, dtype=float)
        magnitude = np.abs(sigma)
        eps = material_law(self.law or self._default_law()).strain(self, magnitude)
        return np.copysign(eps, sigma)

    def stress(self, strain: npt.ArrayLike) -> FloatArray:
        """Stress σ(ε) [Pa] for total strain ε [-], odd in ε: the law's σ(|ε|).

        A Ramberg–Osgood law is capped at Ftu (unless continued) and inverted by
        vectorized Newton iteration from an upper bound (the law is convex and
        increasing in σ, so the iterates decrease monotonically onto the root):
        relative accuracy ~1e-14. A table is interpolated linearly.
        """
        eps = np.asarray(strain, dtype=float)
        magnitude = np.abs(eps)
        sigma = material_law(self.law or self._default_law()).stress(self, magnitude)
        return np.copysign(sigma, eps)

    # the built-in laws' curves, for magnitudes (entered in the table at the end of the module)
    def _ramberg_osgood_strain(self, stress_magnitude: FloatArray) -> FloatArray:
        ratio = stress_magnitude / self.yield_stress
        return stress_magnitude / self.youngs_modulus + OFFSET_STRAIN * ratio**self.ramberg_osgood_n

    def _ramberg_osgood_stress(self, strain_magnitude: FloatArray) -> FloatArray:
        sigma = self._ramberg_osgood_inverse(strain_magnitude)
        if self.stress_beyond_ultimate == "cap":
            np.minimum(sigma, self.ultimate_stress, out=sigma)
        return sigma

    def _tabulated_strain(self, stress_magnitude: FloatArray) -> FloatArray:
        assert self.table_strain is not None and self.table_stress is not None
        return np.interp(stress_magnitude, self.table_stress, self.table_strain)

    def _tabulated_stress(self, strain_magnitude: FloatArray) -> FloatArray:
        assert self.table_strain is not None and self.table_stress is not None
        return np.interp(strain_magnitude, self.table_strain, self.table_stress)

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
        if self.law != self._default_law():  # the built-in laws' dicts are as they always were
            data["law"] = self.law
        if self.law_parameters:
            data["law_parameters"] = {k: list(v) if isinstance(v, tuple) else v for k, v in self.law_parameters}
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Material:
        """Inverse of :meth:`to_dict`; unknown keys are an error (and so is a law not in the table)."""
        known = {f for f in cls.__dataclass_fields__} | {"schema_version"}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown material keys {unknown}; valid keys are {sorted(known)}.")
        values = {k: v for k, v in data.items() if k != "schema_version"}
        for key in ("table_strain", "table_stress"):
            if values.get(key) is not None:
                values[key] = tuple(float(x) for x in values[key])
        return cls(**values)

    def __reduce_ex__(self, protocol: Any) -> Any:
        # A material of a registered law pickles with the law's entry (its functions by
        # reference), which the unpickling process enters in its table; the built-in ones as ever.
        if self.law in BUILTIN_LAWS or not self.law:
            return super().__reduce_ex__(protocol)
        return _material_of_law, (material_law(self.law), self.to_dict())


def _material_of_law(law: MaterialLaw, data: dict[str, Any]) -> Material:
    """Unpickles a material of a registered law: the law entered first (a no-op where it is)."""
    register_material_law(law)
    return Material.from_dict(data)


def _law_parameters(law: str, parameters: Any) -> tuple[tuple[str, Any], ...]:
    """A law's parameters as sorted (name, value) pairs: floats, or tuples of floats."""
    items = parameters.items() if isinstance(parameters, Mapping) else parameters
    pairs = []
    for item in items:
        if not (isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], str)):
            raise TypeError(f"law_parameters of law {law!r} must map names to numbers; got {parameters!r}.")
        key, value = item
        try:
            number = tuple(float(v) for v in value) if isinstance(value, (list, tuple)) else float(value)
        except (TypeError, ValueError):
            raise TypeError(f"law_parameters[{key!r}] of law {law!r} must be a number or a list of numbers; "
                            f"got {value!r}.") from None
        pairs.append((key, number))
    return tuple(sorted(pairs))


def material_table(material: Material) -> dict[str, Any]:
    """The table a deck or the library gives ``material``, in SI (stresses in Pa): its law's
    keys in their order, from :meth:`Material.to_dict` and the law's parameters, and ``law``
    where it is not the default. The law's ``read`` reads it back to the same material (to the
    last bit for the built-in laws: the keys a deck written from code has always had)."""
    data = material.to_dict()
    data.update((k, list(v) if isinstance(v, tuple) else v) for k, v in material.law_parameters)
    table = {k: data[k] for k in material_law(material.law).keys if k in data}
    if "law" in data:
        table["law"] = data["law"]
    return table


# ------------------------------------------------------------------ the built-in laws
_RAMBERG_OSGOOD_KEYS = ("youngs_modulus", "poisson_ratio", "density", "yield_stress", "ultimate_stress",
                        "ramberg_osgood_n", "failure_strain", "stress_beyond_ultimate", "basis", "source")
_TABULATED_KEYS = ("table_strain", "table_stress", "poisson_ratio", "density", "basis", "source")


def _check_ramberg_osgood(material: Material) -> None:
    if material.table_strain is not None:
        raise ValueError("a Ramberg–Osgood material has no table_strain and table_stress: a table is "
                         "the 'tabulated' law.")


def _check_tabulated(material: Material) -> None:
    if material.table_strain is None or material.table_stress is None:
        raise ValueError("the 'tabulated' law needs table_strain and table_stress.")
    strain = check_array(table_strain=material.table_strain, low=0.0, high=1.0, ndim=1, min_size=3)
    stress = check_array(table_stress=material.table_stress, low=0.0, high=1e11, unit="Pa", ndim=1, min_size=3)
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


def _read_ramberg_osgood(entry: MaterialEntry) -> Material:
    """A Ramberg–Osgood material by its properties: E, Fty, Ftu (to Pa), ν [-], density
    [kg/m³], and n or the failure strain [-] where given (:meth:`Material.ramberg_osgood`)."""
    optional = {k: entry.value(k) for k in ("ramberg_osgood_n", "failure_strain") if entry.has(k)}
    return Material.ramberg_osgood(
        entry.name,
        youngs_modulus=entry.stress("youngs_modulus"),
        poisson_ratio=entry.value("poisson_ratio"),
        density=entry.value("density"),
        yield_stress=entry.stress("yield_stress"),
        ultimate_stress=entry.stress("ultimate_stress"),
        basis=entry.text("basis", ""), source=entry.text("source", entry.default_source),
        stress_beyond_ultimate=entry.text("stress_beyond_ultimate", "cap"),
        **optional,
    )


def _read_tabulated(entry: MaterialEntry) -> Material:
    """A material by its tabulated σ–ε curve (strain [-], stress to Pa), which defines E, Fty,
    Ftu and the failure strain itself (:meth:`Material.from_table`)."""
    strain = entry.values("table_strain")
    stress = entry.stresses("table_stress")
    clash = sorted(set(entry.data) & {"youngs_modulus", "yield_stress", "ultimate_stress", "ramberg_osgood_n",
                                      "failure_strain"})
    clash += ["stress_beyond_ultimate"] if entry.has("stress_beyond_ultimate") else []
    if clash:
        raise ValueError(f"{entry.where}: a tabulated curve defines {', '.join(clash)} itself; remove them.")
    return Material.from_table(
        entry.name, strain, stress, poisson_ratio=entry.value("poisson_ratio"), density=entry.value("density"),
        basis=entry.text("basis", "test data"), source=entry.text("source", entry.default_source))


register_material_law(MaterialLaw(
    "ramberg_osgood", Material._ramberg_osgood_strain, Material._ramberg_osgood_stress, _read_ramberg_osgood,
    keys=_RAMBERG_OSGOOD_KEYS, check=_check_ramberg_osgood,
    description="ε = σ/E + 0.002 (σ/Fty)^n, capped at Ftu or continued (MIL-HDBK-5H eq. 9.3.2.4(b))"))
register_material_law(MaterialLaw(
    "tabulated", Material._tabulated_strain, Material._tabulated_stress, _read_tabulated,
    keys=_TABULATED_KEYS, check=_check_tabulated, allows_plateau=True,
    description="a σ–ε test curve, linear between its points and held at its last stress beyond them"))
