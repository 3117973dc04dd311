"""The parametric skid gear: every design parameter, its unit, default and range, once.

``PARAMETERS`` is the single table that drives validation of :class:`GearDesign`,
the optimizer's bounds and surrogate sampling (``DESIGN_BOUNDS``). Defaults are
the reference prototype (``data/designs/prototype-2700kg.toml``).

Frame (docs/design.md §1): x forward, y left, z up, ground z = 0. Each cross member
lies in a vertical plane x = const and is symmetric about y = 0. Its half axis,
from the centre (s = 0) to the skid, is: a central straight of half-length
``*_center_half_length`` at the attachment height, an upper bend of radius
``*_bend_radius``, a straight leg splayed outward, and a lower bend of radius
``*_lower_bend_radius`` that ends vertical on the skid axis at y = ±tread/2.
The leg splay angle is not a parameter: it closes the geometry with tread and
height (:func:`mjgear.gear.axis.cross_member_axis`).

Tapering (the paper's chemical milling): the outer diameter of each member is
piecewise linear in the arc length, with 4 values at s/S = 0, 1/3, 2/3, 1 of
the half member (centre to skid). The inner diameter is shared by both members.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from mjgear._validation import check_choice, check_range
from mjgear.units import to_si

SCHEMA_VERSION = 1
ATTACHMENTS: tuple[str, ...] = ("pinned", "clamped")
MIN_WALL_THICKNESS = 0.0015
"""Manufacturing minimum wall thickness of a chemically milled tube [m]."""


class Parameter(NamedTuple):
    """One row of the parameter table."""

    name: str
    unit: str
    default: float
    low: float
    high: float
    description: str


# The reference prototype: a gear for a 2700 kg helicopter in Al 7075-T6. The paper gives
# no dimensions; these are an engineer's choice for that class (tread × height = 0.99 m²,
# 75–77 mm cross tubes milled to 70–72 mm at the skids, like light-helicopter gears), tuned
# with the drop simulation so that it behaves as the paper's prototype (see the TOML file).
PARAMETERS: tuple[Parameter, ...] = (
    Parameter("tread", "m", 2.20, 1.60, 3.00, "skid-to-skid distance (skid axes)"),
    Parameter("height", "m", 0.45, 0.25, 0.70, "skid axis to cross-member attachment axis"),
    # axis shape, forward member
    Parameter("fwd_center_half_length", "m", 0.45, 0.15, 0.80, "half-length of the central straight, forward member"),
    Parameter("fwd_bend_radius", "m", 0.15, 0.08, 0.40, "upper bend radius (axis), forward member"),
    Parameter("fwd_lower_bend_radius", "m", 0.10, 0.05, 0.30, "lower bend radius into the skid, forward member"),
    # axis shape, rear member
    Parameter("rear_center_half_length", "m", 0.45, 0.15, 0.80, "half-length of the central straight, rear member"),
    Parameter("rear_bend_radius", "m", 0.15, 0.08, 0.40, "upper bend radius (axis), rear member"),
    Parameter("rear_lower_bend_radius", "m", 0.10, 0.05, 0.30, "lower bend radius into the skid, rear member"),
    # member position and orientation
    Parameter("fwd_x", "m", 0.75, 0.20, 2.00, "x of the forward member plane (CG at x = cg_x)"),
    Parameter("rear_x", "m", -0.75, -2.00, -0.20, "x of the rear member plane"),
    Parameter("fwd_inclination", "rad", 0.0, -0.35, 0.35, "forward member plane rotation about y from vertical (+: legs forward)"),
    Parameter("rear_inclination", "rad", 0.0, -0.35, 0.35, "rear member plane rotation about y from vertical"),
    # tapering: outer diameters at s/S = 0, 1/3, 2/3, 1
    Parameter("fwd_diameter_1", "m", 0.0748, 0.050, 0.120, "forward member outer diameter at the centre"),
    Parameter("fwd_diameter_2", "m", 0.0748, 0.050, 0.120, "forward member outer diameter at s/S = 1/3"),
    Parameter("fwd_diameter_3", "m", 0.0728, 0.050, 0.120, "forward member outer diameter at s/S = 2/3"),
    Parameter("fwd_diameter_4", "m", 0.0698, 0.050, 0.120, "forward member outer diameter at the skid"),
    Parameter("rear_diameter_1", "m", 0.0768, 0.050, 0.120, "rear member outer diameter at the centre"),
    Parameter("rear_diameter_2", "m", 0.0768, 0.050, 0.120, "rear member outer diameter at s/S = 1/3"),
    Parameter("rear_diameter_3", "m", 0.0748, 0.050, 0.120, "rear member outer diameter at s/S = 2/3"),
    Parameter("rear_diameter_4", "m", 0.0718, 0.050, 0.120, "rear member outer diameter at the skid"),
    Parameter("inner_diameter", "m", 0.0635, 0.030, 0.110, "inner diameter shared by both cross members"),
    # rear reinforcement sleeve, centred on the rear member
    Parameter("rear_sleeve_length", "m", 0.60, 0.0, 1.20, "total length of the riveted sleeve on the rear centre"),
    Parameter("rear_sleeve_thickness", "m", 0.002, 0.0, 0.015, "wall thickness of the rear sleeve"),
    # skids
    Parameter("skid_outer_diameter", "m", 0.076, 0.040, 0.120, "skid tube outer diameter"),
    Parameter("skid_inner_diameter", "m", 0.068, 0.020, 0.110, "skid tube inner diameter"),
    Parameter("skid_length", "m", 2.80, 1.50, 4.50, "skid tube length"),
    Parameter("skid_x", "m", 0.0, -1.0, 1.0, "x of the skid centre"),
    # fuselage constraints
    Parameter("fwd_attachment_half_span", "m", 0.40, 0.05, 0.80, "forward member attachments at y = ±this"),
    Parameter("damper_half_span", "m", 0.40, 0.05, 0.80, "rear dampers act on the rear member at y = ±this"),
    Parameter("damper_length", "m", 0.30, 0.10, 0.80, "damper length (fuselage point straight above its member point)"),
    Parameter("damper_rate", "N·s/m", 12000.0, 0.0, 1.0e6, "damper viscous rate c"),
    Parameter("damper_cutoff_force", "N", 6000.0, 0.0, 1.0e5, "damper cut-off force"),
    Parameter("belly_offset", "m", -0.05, -0.5, 1.0, "lowest belly point below the attachment plane"),
    Parameter("belly_half_length", "m", 1.20, 0.2, 4.0, "belly reference points at x = cg_x ± this"),
    Parameter("belly_half_width", "m", 0.50, 0.1, 1.5, "belly reference points at y = ± this"),
    # drop mass
    Parameter("mass", "kg", 2700.0, 100.0, 20000.0, "drop mass (helicopter design weight / g)"),
    Parameter("cg_x", "m", 0.0, -1.0, 1.0, "x of the centre of gravity"),
    Parameter("cg_height", "m", 0.90, 0.0, 3.0, "CG height above the attachment plane"),
    Parameter("inertia_xx", "kg·m²", 1800.0, 1.0, 1.0e6, "roll inertia about the CG"),
    Parameter("inertia_yy", "kg·m²", 8000.0, 1.0, 1.0e6, "pitch inertia about the CG"),
    Parameter("inertia_zz", "kg·m²", 7000.0, 1.0, 1.0e6, "yaw inertia about the CG"),
    # structure
    Parameter("structural_damping_ratio", "-", 0.01, 0.0, 0.2, "stiffness-proportional damping ratio on the first member mode"),
)

PARAMETER_TABLE: dict[str, Parameter] = {p.name: p for p in PARAMETERS}
DESIGN_BOUNDS: dict[str, tuple[float, float]] = {p.name: (p.low, p.high) for p in PARAMETERS}

def _numeric_fields() -> list[str]:
    return [p.name for p in PARAMETERS]


@dataclass(frozen=True)
class GearDesign:
    """A skid landing gear: all of docs/design.md §2 (SI units, see ``PARAMETERS``).

    Create the prototype with :meth:`reference`, change with
    :func:`dataclasses.replace`, read and write with :meth:`from_toml` /
    :meth:`to_toml`. Every numeric field is checked against its range; geometry
    that cannot close is rejected by :func:`mjgear.gear.geometry.gear_geometry` with
    the parameters involved, and :func:`mjgear.gear.geometry.validate_design` runs that
    check eagerly.
    """

    tread: float = PARAMETER_TABLE["tread"].default
    height: float = PARAMETER_TABLE["height"].default
    fwd_center_half_length: float = PARAMETER_TABLE["fwd_center_half_length"].default
    fwd_bend_radius: float = PARAMETER_TABLE["fwd_bend_radius"].default
    fwd_lower_bend_radius: float = PARAMETER_TABLE["fwd_lower_bend_radius"].default
    rear_center_half_length: float = PARAMETER_TABLE["rear_center_half_length"].default
    rear_bend_radius: float = PARAMETER_TABLE["rear_bend_radius"].default
    rear_lower_bend_radius: float = PARAMETER_TABLE["rear_lower_bend_radius"].default
    fwd_x: float = PARAMETER_TABLE["fwd_x"].default
    rear_x: float = PARAMETER_TABLE["rear_x"].default
    fwd_inclination: float = PARAMETER_TABLE["fwd_inclination"].default
    rear_inclination: float = PARAMETER_TABLE["rear_inclination"].default
    fwd_diameter_1: float = PARAMETER_TABLE["fwd_diameter_1"].default
    fwd_diameter_2: float = PARAMETER_TABLE["fwd_diameter_2"].default
    fwd_diameter_3: float = PARAMETER_TABLE["fwd_diameter_3"].default
    fwd_diameter_4: float = PARAMETER_TABLE["fwd_diameter_4"].default
    rear_diameter_1: float = PARAMETER_TABLE["rear_diameter_1"].default
    rear_diameter_2: float = PARAMETER_TABLE["rear_diameter_2"].default
    rear_diameter_3: float = PARAMETER_TABLE["rear_diameter_3"].default
    rear_diameter_4: float = PARAMETER_TABLE["rear_diameter_4"].default
    inner_diameter: float = PARAMETER_TABLE["inner_diameter"].default
    rear_sleeve_length: float = PARAMETER_TABLE["rear_sleeve_length"].default
    rear_sleeve_thickness: float = PARAMETER_TABLE["rear_sleeve_thickness"].default
    skid_outer_diameter: float = PARAMETER_TABLE["skid_outer_diameter"].default
    skid_inner_diameter: float = PARAMETER_TABLE["skid_inner_diameter"].default
    skid_length: float = PARAMETER_TABLE["skid_length"].default
    skid_x: float = PARAMETER_TABLE["skid_x"].default
    fwd_attachment_half_span: float = PARAMETER_TABLE["fwd_attachment_half_span"].default
    damper_half_span: float = PARAMETER_TABLE["damper_half_span"].default
    damper_length: float = PARAMETER_TABLE["damper_length"].default
    damper_rate: float = PARAMETER_TABLE["damper_rate"].default
    damper_cutoff_force: float = PARAMETER_TABLE["damper_cutoff_force"].default
    belly_offset: float = PARAMETER_TABLE["belly_offset"].default
    belly_half_length: float = PARAMETER_TABLE["belly_half_length"].default
    belly_half_width: float = PARAMETER_TABLE["belly_half_width"].default
    mass: float = PARAMETER_TABLE["mass"].default
    cg_x: float = PARAMETER_TABLE["cg_x"].default
    cg_height: float = PARAMETER_TABLE["cg_height"].default
    inertia_xx: float = PARAMETER_TABLE["inertia_xx"].default
    inertia_yy: float = PARAMETER_TABLE["inertia_yy"].default
    inertia_zz: float = PARAMETER_TABLE["inertia_zz"].default
    structural_damping_ratio: float = PARAMETER_TABLE["structural_damping_ratio"].default
    material: str = "Al7075-T6"
    skid_material: str = "Al7075-T6"
    attachment: str = "pinned"
    name: str = "prototype-2700kg"

    def __post_init__(self) -> None:
        for parameter in PARAMETERS:
            value = check_range(
                low=parameter.low, high=parameter.high, unit=parameter.unit.replace("-", ""), **{parameter.name: getattr(self, parameter.name)}
            )
            object.__setattr__(self, parameter.name, value)
        check_choice(ATTACHMENTS, attachment=self.attachment)
        check_design_name(self.name)
        _check_materials(material=self.material, skid_material=self.skid_material)
        self._check_inertia()
        self._check_sections()

    def _check_inertia(self) -> None:
        """The fuselage's principal inertias must be a rigid body's: each at most the sum of
        the other two (MuJoCo refuses the model otherwise)."""
        inertia = {"inertia_xx": self.inertia_xx, "inertia_yy": self.inertia_yy, "inertia_zz": self.inertia_zz}
        for name, value in inertia.items():
            others = sum(v for k, v in inertia.items() if k != name)
            if value > others:
                raise ValueError(f"{name} = {value:.6g} kg·m² must be at most the sum of the other two principal "
                                 f"inertias ({others:.6g} kg·m²): no rigid body has it (inertia_xx, inertia_yy, "
                                 f"inertia_zz = {self.inertia_xx:g}, {self.inertia_yy:g}, {self.inertia_zz:g}).")

    def _check_sections(self) -> None:
        inner = self.inner_diameter
        for member in ("fwd", "rear"):
            for k in range(1, 5):
                name = f"{member}_diameter_{k}"
                outer = getattr(self, name)
                wall = 0.5 * (outer - inner)
                if wall < MIN_WALL_THICKNESS:
                    raise ValueError(
                        f"{name} = {outer:.6g} m and inner_diameter = {inner:.6g} m leave a wall of "
                        f"{wall * 1e3:.3g} mm, below the manufacturing minimum {MIN_WALL_THICKNESS * 1e3:.3g} mm: "
                        f"{name} must be ≥ {inner + 2 * MIN_WALL_THICKNESS:.6g} m."
                    )
        skid_wall = 0.5 * (self.skid_outer_diameter - self.skid_inner_diameter)
        if skid_wall < MIN_WALL_THICKNESS:
            raise ValueError(
                f"skid_outer_diameter = {self.skid_outer_diameter:.6g} m and skid_inner_diameter = "
                f"{self.skid_inner_diameter:.6g} m leave a wall of {skid_wall * 1e3:.3g} mm, below the "
                f"manufacturing minimum {MIN_WALL_THICKNESS * 1e3:.3g} mm."
            )
        for member, span in (("fwd", self.fwd_attachment_half_span), ("rear", self.damper_half_span)):
            half = getattr(self, f"{member}_center_half_length")
            span_name = "fwd_attachment_half_span" if member == "fwd" else "damper_half_span"
            if span > half:
                raise ValueError(
                    f"{span_name} = {span:.6g} m must lie on the central straight: ≤ "
                    f"{member}_center_half_length = {half:.6g} m."
                )
        if self.fwd_x <= self.rear_x:
            raise ValueError(f"fwd_x = {self.fwd_x:.6g} m must be ahead of rear_x = {self.rear_x:.6g} m.")
        skid_front = self.skid_x + 0.5 * self.skid_length
        skid_back = self.skid_x - 0.5 * self.skid_length
        for name in ("fwd_x", "rear_x"):
            x = getattr(self, name)
            if not skid_back < x < skid_front:
                raise ValueError(
                    f"{name} = {x:.6g} m must lie on the skid, between skid_x ∓ skid_length/2 = "
                    f"[{skid_back:.6g}, {skid_front:.6g}] m."
                )

    # ------------------------------------------------------------------ construction
    @classmethod
    def reference(cls) -> GearDesign:
        """The reference prototype (2700 kg), read from ``data/designs/prototype-2700kg.toml``."""
        from mjgear.io import resource_path

        return cls.from_toml(resource_path("data", "designs", "prototype-2700kg.toml"))

    # ------------------------------------------------------------------ vectors
    def to_vector(self, names: list[str] | tuple[str, ...]) -> npt.NDArray[np.float64]:
        """Values of the named parameters [SI], in the given order."""
        _check_names(names)
        return np.array([getattr(self, n) for n in names], dtype=float)

    def from_vector(self, names: list[str] | tuple[str, ...], x: npt.ArrayLike) -> GearDesign:
        """A copy with the named parameters set from ``x`` (validated)."""
        _check_names(names)
        values = np.asarray(x, dtype=float).ravel()
        if values.size != len(names):
            raise ValueError(f"x must have {len(names)} values (one per name); got {values.size}.")
        return dataclasses.replace(self, **{n: float(v) for n, v in zip(names, values)})

    @staticmethod
    def bounds(names: list[str] | tuple[str, ...]) -> list[tuple[float, float]]:
        """(low, high) of the named parameters, from the table."""
        _check_names(names)
        return [DESIGN_BOUNDS[n] for n in names]

    # ------------------------------------------------------------------ dict / TOML
    def to_dict(self) -> dict[str, Any]:
        """Plain data: ``{"schema_version", "name", "material", ..., "parameters": {name: {value, unit}}}``."""
        return {
            "schema_version": SCHEMA_VERSION,
            "name": self.name,
            "material": self.material,
            "skid_material": self.skid_material,
            "attachment": self.attachment,
            "parameters": {p.name: {"value": getattr(self, p.name), "unit": p.unit} for p in PARAMETERS},
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any], *, source: str = "design") -> GearDesign:
        """Inverse of :meth:`to_dict`. Unknown keys, unknown parameters and unknown units
        are errors; a value in another unit of the same kind (mm for m, kN for N, deg for
        rad: :data:`mjgear.units.INPUT_UNITS`) is converted to SI.

        Every parameter and the materials and attachment must be given, unless the file
        says ``base = "reference"``: then what it does not give is the reference
        prototype's (a missing line must not pass unnoticed as the prototype's value).
        """
        if not isinstance(data, dict):
            raise TypeError(f"{source}: a design is a table (dict) of schema_version, name, ..., [parameters]; got "
                            f"{type(data).__name__} {data!r:.60}.")
        allowed = {"schema_version", "name", "material", "skid_material", "attachment", "parameters", "notes", "base"}
        unknown = sorted(set(data) - allowed)
        if unknown:
            raise ValueError(f"{source}: unknown keys {unknown}; valid keys are {sorted(allowed)}.")
        version = data.get("schema_version", SCHEMA_VERSION)
        if version != SCHEMA_VERSION or isinstance(version, bool):
            raise ValueError(f"{source}: schema_version must be {SCHEMA_VERSION}; got {version!r}.")
        base = data.get("base")
        if base not in (None, "reference"):
            raise ValueError(f'{source}: base must be "reference" (the prototype fills what the file leaves out); '
                             f"got {base!r}.")
        parameters = data.get("parameters", {})
        if not isinstance(parameters, dict):
            raise ValueError(f"{source}: [parameters] must be a table of name = {{ value = ..., unit = ... }}.")
        if base is None:
            missing = [k for k in ("material", "skid_material", "attachment") if k not in data]
            missing += [p.name for p in PARAMETERS if p.name not in parameters]
            if missing:
                raise ValueError(f"{source}: missing {', '.join(missing)}; give them, or base = \"reference\" to take "
                                 "the reference prototype's values for what the file leaves out.")
        values: dict[str, Any] = {k: data[k] for k in ("name", "material", "skid_material", "attachment") if k in data}
        for name, entry in parameters.items():
            if name not in PARAMETER_TABLE:
                raise ValueError(
                    f"{source}: unknown parameter {name!r}; valid parameters are {', '.join(_numeric_fields())}."
                )
            unit = PARAMETER_TABLE[name].unit
            if isinstance(entry, (int, float)) and not isinstance(entry, bool):
                entry = {"value": entry, "unit": unit}  # a plain number is in SI, as in decks
            if not isinstance(entry, dict) or "unit" not in entry or "value" not in entry:
                raise ValueError(f"{source}: parameter {name!r} must be a number in SI ({unit}) or "
                                 f"{{ value = ..., unit = \"{unit}\" }}; got {entry!r}.")
            if not isinstance(entry["unit"], str):
                raise TypeError(f"{source}: parameter {name!r}: unit must be a string such as \"{unit}\"; "
                                f"got {entry['unit']!r}.")
            extra = sorted(set(entry) - {"value", "unit", "note"})
            if extra:
                raise ValueError(f"{source}: parameter {name!r} has unknown keys {extra}; valid: value, unit, note.")
            value = entry["value"]
            if entry["unit"] != unit:
                if isinstance(value, (str, bool)) or not isinstance(value, (int, float)):
                    raise TypeError(f"{source}: parameter {name!r} must be a number; got {value!r}.")
                try:
                    value = to_si(float(value), entry["unit"], unit)
                except ValueError as error:
                    raise ValueError(f"{source}: parameter {name!r}: {error}") from error
            values[name] = value
        if base == "reference":
            return dataclasses.replace(cls.reference(), **values)
        return cls(**values)

    def to_toml(self, path: str | Path | None = None, *, notes: str = "") -> str:
        """TOML text of this design (one ``name = { value = ..., unit = "..." }`` per parameter);
        also written atomically to ``path`` when given."""
        lines = []
        if notes:
            lines += [f"# {_comment_text(line)}".rstrip() for line in notes.splitlines()]
        lines += [
            f"schema_version = {SCHEMA_VERSION}",
            f"name = {_toml_string(self.name)}",
            f"material = {_toml_string(self.material)}",
            f"skid_material = {_toml_string(self.skid_material)}",
            f"attachment = {_toml_string(self.attachment)}",
            "",
            "[parameters]",
        ]
        for p in PARAMETERS:
            lines.append(f'{p.name} = {{ value = {_toml_float(getattr(self, p.name))}, unit = "{p.unit}" }}  # {p.description}')
        text = "\n".join(lines) + "\n"
        if path is not None:
            from mjgear.io import atomic_open

            with atomic_open(path, "w", encoding="utf-8") as handle:
                handle.write(text)
        return text

    @classmethod
    def from_toml(cls, path: str | Path) -> GearDesign:
        """Read a design TOML file (see :meth:`to_toml`)."""
        from mjgear.io import read_toml

        return cls.from_dict(read_toml(path), source=str(path))


def _toml_string(text: str) -> str:
    """``text`` as a TOML basic string: JSON's escapes (quote, backslash, control
    characters as \\uXXXX) are all TOML escapes too."""
    return json.dumps(str(text), ensure_ascii=False)


def _comment_text(text: str) -> str:
    """``text`` fit for a TOML comment (no control characters but tab)."""
    return "".join(c if c == "\t" or (ord(c) >= 0x20 and ord(c) != 0x7F) else " " for c in text)


def _toml_float(value: float) -> str:
    text = repr(float(value))
    return text if ("." in text or "e" in text or "inf" in text or "nan" in text) else text + ".0"


DESIGN_NAME_LENGTH = 100
"""Longest design name [characters]."""


def check_design_name(name: object) -> str:
    """A design's name: a string of 1 to DESIGN_NAME_LENGTH characters that is one file name
    (reports go to ``out/<command>/<name>``): no path separator, not "." or "..", no control
    characters."""
    if not isinstance(name, str):
        raise TypeError(f"name must be a string; got {name!r} ({type(name).__name__}).")
    if not 1 <= len(name) <= DESIGN_NAME_LENGTH or name.strip() in ("", ".", "..") or \
            any(c in name for c in "/\\") or any(ord(c) < 32 for c in name):
        raise ValueError(f"name must be 1 to {DESIGN_NAME_LENGTH} characters usable as a file name (no '/', '\\', "
                         f"'.', '..' or control characters: reports are written to a folder of that name); got "
                         f"{name!r}.")
    return name


def _check_materials(**names: object) -> None:
    """Each ``key=name`` a material of the library (one look at it for all)."""
    from mjgear.structure.library import material_names

    known = material_names()
    for key, name in names.items():
        if not isinstance(name, str):
            raise TypeError(f"{key} must be a material's name (a string); got {name!r}.")
        if name not in known:
            raise ValueError(f"{key}: unknown material {name!r}; known materials: {', '.join(known)}.")


def _check_names(names: list[str] | tuple[str, ...]) -> None:
    if isinstance(names, str) or not all(isinstance(n, str) for n in names):
        raise TypeError(f"names must be a list of parameter names; got {names!r} (for one parameter: [{names!r}]).")
    unknown = [n for n in names if n not in PARAMETER_TABLE]
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown}; valid parameters are {', '.join(_numeric_fields())}.")


PAPER_VARIABLE_BOUNDS: dict[str, tuple[float, float]] = {
    "tread": (1.90, 2.60),
    "height": (0.35, 0.55),
    "fwd_center_half_length": (0.40, 0.65),
    "fwd_bend_radius": (0.10, 0.30),
    "fwd_lower_bend_radius": (0.06, 0.20),
    "rear_center_half_length": (0.40, 0.65),
    "rear_bend_radius": (0.10, 0.30),
    "rear_lower_bend_radius": (0.06, 0.20),
    **{f"{m}_diameter_{k}": (0.0665, high) for m in ("fwd", "rear") for k, high in zip(range(1, 5), (0.090, 0.090, 0.085, 0.080))},
    "rear_sleeve_length": (0.0, 0.80),
    "rear_sleeve_thickness": (0.0, 0.006),
}
"""Default optimization bounds of the paper's 18 variables: an engineering study around the
prototype (the parameter table's ranges are validity limits, most of whose combinations are
not gears of this class). Diameters from the 1.5 mm minimum wall on the 63.5 mm bore to
90 mm at the centre, tapering bounds of 85 and 80 mm towards the skid (cross tubes thicker
than the 76 mm skid at the saddle are not built, and such drops were found to go unstable
at the saddle welds); central straights at least the 0.40 m attachment and damper half
spans. Narrow, tall gears (tread < 1.9 m with height > 0.45 m: nearly vertical legs that
carry the landing axially through rigid segments) were found to go unstable at touchdown,
so the tread starts at 1.9 m; the height ends at 0.55 m (tread × height ≤ 1 m² leaves at
most 0.526 m)."""


def paper_design_variables() -> list[str]:
    """The paper's 18 design variables: tread, height, 6 axis shape, 8 tapering, 2 reinforcement."""
    names = ["tread", "height"]
    for member in ("fwd", "rear"):
        names += [f"{member}_center_half_length", f"{member}_bend_radius", f"{member}_lower_bend_radius"]
    for member in ("fwd", "rear"):
        names += [f"{member}_diameter_{k}" for k in range(1, 5)]
    names += ["rear_sleeve_length", "rear_sleeve_thickness"]
    return names

