"""Gear decks: a skid gear described by its members (docs/decks.md).

A :class:`GearDesign` is one parametric topology with 42 parameters. A deck describes
any gear of the same kind (a forward and a rear cross member, each symmetric about the
fuselage's x–z plane, on two straight skids) by what an engineer draws:

- each cross member's half axis, from the centre to the skid, as points with bend radii
  or as straights and arcs, in its plane at ``x`` (inclined about y by ``inclination``);
- its sections along the arc length: the outer diameter at knots (tapers), the inner
  diameter, bonded sleeves;
- its material, from the library or by its properties (E, Fty, Ftu, and n, the failure
  strain, or a tabulated σ–ε curve);
- its attachment: clamped, pinned, or pinned and axially free;
- the skids the members end on, the dampers, the fuselage (mass, CG, inertia, belly).

Lengths are in the deck's ``unit`` ("mm", "m" or "in"), angles in its ``angle_unit``,
stresses in its ``stress_unit``; they are converted to SI here, at the edge. Masses are
in kg, inertias in kg·m², damper rates in N·s/m, forces in N. Any number may be an
expression (``"S / 3"``, ``"height - 50"``) of the deck's named ``[parameters]`` (in the
deck's units) and, for positions along a member, of ``S``, that half member's length.
The named parameters are what an optimization varies (:meth:`GearDeck.from_vector`).

Every required value must be given: a missing one is an error naming the member and the
key, never a silent default. :meth:`GearDeck.from_design` makes the deck of a
:class:`GearDesign`; :func:`mjgear.gear.geometry.gear_geometry` builds both through it.

This module is pure: :meth:`GearDeck.from_toml` and :meth:`GearDeck.to_toml` are the only
file I/O, at its edge.
"""

from __future__ import annotations

import copy

import dataclasses
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from mjgear._expressions import evaluate
from mjgear._validation import check_choice, check_range
from mjgear.gear.design import MIN_WALL_THICKNESS, PARAMETER_TABLE, GearDesign
from mjgear.structure.materials import Material, MaterialEntry, material_keys, material_table, read_material
from mjgear.units import INCH

FloatArray = npt.NDArray[np.float64]

DECK_KIND = "gear-deck"
SCHEMA_VERSION = 1
LENGTH_UNITS: dict[str, float] = {"m": 1.0, "mm": 1.0e-3, "in": INCH}
"""A deck's length units, with the factor to metres."""
ANGLE_UNITS: dict[str, float] = {"deg": math.pi / 180.0, "rad": 1.0}
STRESS_UNITS: dict[str, float] = {"Pa": 1.0, "MPa": 1.0e6, "ksi": 6.894757293168361e6}
ATTACHMENT_KINDS: tuple[str, ...] = ("clamped", "pinned", "pinned_axially_free")
"""How a cross member is held by the fuselage: clamped (no rotation), pinned (free to rotate
about the member plane's normal; the forward member also slides along its span against the
tube's own axial stiffness over the half span b, 1 / ∫₀ᵇ ds / (E A)), or pinned and axially free (the
forward member slides along its span freely: its centre span can shorten without membrane
tension)."""
END_TOLERANCE = 0.5e-3
"""How far a member may end from the skid axis, and the two members from the same tread [m]."""
_ROLES = ("fwd", "rear")
_TOP_KEYS = ("kind", "schema_version", "name", "notes", "unit", "angle_unit", "stress_unit", "parameters",
             "materials", "fwd", "rear", "skids", "dampers", "fuselage", "structure")
_MEMBER_KEYS = ("x", "inclination", "axis", "outer_diameter", "inner_diameter", "sleeves", "material", "attachment")
_MATERIAL_KEYS = ("youngs_modulus", "poisson_ratio", "density", "yield_stress", "ultimate_stress", "ramberg_osgood_n",
                  "failure_strain", "table_strain", "table_stress", "stress_beyond_ultimate", "basis", "source")
"""The built-in laws' keys of a [materials.name] table, in the order messages list them (then
``law`` and the keys of the registered laws: :func:`mjgear.structure.materials.material_keys`)."""


# --------------------------------------------------------------------------- the deck
@dataclass(frozen=True, eq=False)
class MemberDeck:
    """One cross member of a deck, SI. Its half axis runs from the centre (s = 0, on the
    fuselage's x–z plane) to the skid; the other half is its mirror image.

    Attributes
    ----------
    role : {"fwd", "rear"}
    x : float
        x of the member plane where it meets the attachment axis [m].
    inclination : float
        Rotation of the member plane about y from vertical, + legs forward [rad].
    pieces : tuple of (kind, a, b)
        The half axis as :func:`mjgear.gear.axis.planar_path` pieces: ``("straight",
        length, 0)`` and ``("arc", radius, turn)`` [m, rad], from the centre, horizontal.
    centre_height : float
        Height of the centre above the skid axis [m].
    diameter_arc_length, diameter_values : tuple of float
        Knots of the outer diameter D(s), linear between [m].
    inner_diameter : float
        [m].
    sleeves : tuple of (s_start, s_end, thickness)
        Bonded sleeves [m].
    material : Material
    attachment : str
        One of :data:`ATTACHMENT_KINDS`.
    attachment_arc_length : float
        Where the fuselage holds the member [m]: the forward member at s = ± this (> 0),
        the rear member at its centre (0).
    """

    role: str
    x: float
    inclination: float
    pieces: tuple[tuple[str, float, float], ...]
    centre_height: float
    diameter_arc_length: tuple[float, ...]
    diameter_values: tuple[float, ...]
    inner_diameter: float
    sleeves: tuple[tuple[float, float, float], ...]
    material: Material = field(repr=False)
    attachment: str
    attachment_arc_length: float

    def path(self) -> Any:
        """The half axis as a :class:`mjgear.gear.geometry.PlanarPath` in (outboard, height above the skid axis) [m]."""
        from mjgear.gear.axis import planar_path

        return planar_path((0.0, self.centre_height), 0.0, self.pieces)


@dataclass(frozen=True, eq=False)
class GearDeck:
    """A skid gear described by its members (module docstring), SI.

    The fuselage, skid and damper attributes carry the names of :class:`GearDesign`'s
    parameters, so that drops, pushovers and certification read either the same way.
    ``parameters`` are the deck's named values, in the deck's units; ``source`` is the
    deck as read (its units and expressions), which :meth:`from_vector` re-reads with new
    parameter values and :meth:`to_toml` writes back.
    """

    name: str
    fwd: MemberDeck
    rear: MemberDeck
    skid_outer_diameter: float
    skid_inner_diameter: float
    skid_length: float
    skid_x: float
    skid_material_properties: Material = field(repr=False)
    has_dampers: bool
    damper_half_span: float
    damper_length: float
    damper_rate: float
    damper_cutoff_force: float
    mass: float
    cg_x: float
    cg_height: float
    inertia_xx: float
    inertia_yy: float
    inertia_zz: float
    belly_offset: float
    belly_half_length: float
    belly_half_width: float
    structural_damping_ratio: float
    parameters: Mapping[str, float] = field(default_factory=dict)
    parameter_bounds: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    source: Mapping[str, Any] | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        # the values that dataclasses.replace changes (a certification's weights and CG)
        for name in ("mass", "inertia_xx", "inertia_yy", "inertia_zz", "cg_x", "cg_height"):
            p = PARAMETER_TABLE[name]
            low, high = (-10.0, 10.0) if name == "cg_x" else (p.low, p.high)
            check_range(low=low, high=high, unit=p.unit, **{name: getattr(self, name)})

    # ------------------------------------------------------------------ views shared with GearDesign
    @property
    def height(self) -> float:
        """Skid axis to the forward member's attachment axis [m]."""
        return self.fwd.centre_height

    @property
    def tread(self) -> float:
        """Skid-to-skid distance (skid axes) [m]: where the members end."""
        return 2.0 * float(self.fwd.path().points[-1, 0])

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_design(cls, design: GearDesign) -> GearDeck:
        """The deck of a parametric design (the same members to the last bit)."""
        from mjgear.gear.axis import cross_member_axis
        from mjgear.structure.library import get_material

        material = get_material(design.material)
        members = {}
        for role in _ROLES:
            path, phi = cross_member_axis(
                prefix=role,
                center_half_length=getattr(design, f"{role}_center_half_length"),
                bend_radius=getattr(design, f"{role}_bend_radius"),
                lower_bend_radius=getattr(design, f"{role}_lower_bend_radius"),
                tread=design.tread,
                height=design.height,
            )
            a, r1, r2 = (getattr(design, f"{role}_{k}") for k in ("center_half_length", "bend_radius", "lower_bend_radius"))
            leg = float(path.arc_length[-1]) - a - r1 * (0.5 * math.pi - phi) - r2 * phi
            pieces = (("straight", a, 0.0), ("arc", r1, -(0.5 * math.pi - phi)), ("straight", leg, 0.0), ("arc", r2, -phi))
            half = float(path.arc_length[-1])
            sleeves: tuple[tuple[float, float, float], ...] = ()
            if role == "rear" and design.rear_sleeve_length > 0.0 and design.rear_sleeve_thickness > 0.0:
                sleeves = ((0.0, min(0.5 * design.rear_sleeve_length, half), design.rear_sleeve_thickness),)
            members[role] = MemberDeck(
                role=role,
                x=getattr(design, f"{role}_x"),
                inclination=getattr(design, f"{role}_inclination"),
                pieces=pieces,
                centre_height=design.height,
                diameter_arc_length=tuple(half * np.array([0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0])),
                diameter_values=tuple(getattr(design, f"{role}_diameter_{k}") for k in range(1, 5)),
                inner_diameter=design.inner_diameter,
                sleeves=sleeves,
                material=material,
                attachment=design.attachment,
                attachment_arc_length=design.fwd_attachment_half_span if role == "fwd" else 0.0,
            )
        deck = cls(
            name=design.name, fwd=members["fwd"], rear=members["rear"],
            skid_outer_diameter=design.skid_outer_diameter, skid_inner_diameter=design.skid_inner_diameter,
            skid_length=design.skid_length, skid_x=design.skid_x,
            skid_material_properties=get_material(design.skid_material),
            has_dampers=True, damper_half_span=design.damper_half_span, damper_length=design.damper_length,
            damper_rate=design.damper_rate, damper_cutoff_force=design.damper_cutoff_force,
            mass=design.mass, cg_x=design.cg_x, cg_height=design.cg_height,
            inertia_xx=design.inertia_xx, inertia_yy=design.inertia_yy, inertia_zz=design.inertia_zz,
            belly_offset=design.belly_offset, belly_half_length=design.belly_half_length,
            belly_half_width=design.belly_half_width, structural_damping_ratio=design.structural_damping_ratio,
            source=None,
        )
        return dataclasses.replace(deck, source=_deck_data(deck))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, source: str = "deck",
                  parameters: Mapping[str, float] | None = None) -> GearDeck:
        """A deck from parsed TOML (module docstring; docs/decks.md). ``parameters``
        override the deck's named values (in its units)."""
        return _read_deck(data, source, parameters)

    @classmethod
    def from_toml(cls, path: str | Path) -> GearDeck:
        """Read a deck TOML file; errors name the file, the member and the key."""
        from mjgear.io import read_toml

        return cls.from_dict(read_toml(path), source=str(path))

    # ------------------------------------------------------------------ optimization over named values
    def to_vector(self, names: Sequence[str]) -> FloatArray:
        """The named parameters' values [deck units]."""
        self._check_parameter_names(names)
        return np.array([float(self.parameters[n]) for n in names])

    def from_vector(self, names: Sequence[str], x: npt.ArrayLike) -> GearDeck:
        """This deck with named parameters set to ``x`` [deck units], re-read and re-validated."""
        self._check_parameter_names(names)
        data = self.to_dict()
        if self.parameters and "parameters" not in data:
            raise ValueError(f"deck {self.name!r} was changed in code (a member, the skids or the dampers): its named "
                             "parameters no longer describe it. Write it (to_toml) and give it parameters again.")
        values = dict(self.parameters)
        values.update({n: float(v) for n, v in zip(names, np.asarray(x, dtype=float))})
        return GearDeck.from_dict(data, source=f"deck {self.name!r}", parameters=values)

    def replace_parameters(self, **values: float) -> GearDeck:
        """This deck with some named parameters changed [deck units]."""
        return self.from_vector(list(values), list(values.values()))

    def _check_parameter_names(self, names: Sequence[str]) -> None:
        unknown = [n for n in names if n not in self.parameters]
        if unknown:
            raise ValueError(f"deck {self.name!r}: unknown parameter {unknown[0]!r}; its named parameters are "
                             f"{', '.join(self.parameters) or '(none: add a [parameters] table)'}.")

    # ------------------------------------------------------------------ dict / TOML
    def to_dict(self) -> dict[str, Any]:
        """Plain data: the deck as read (or, for one made in code, in SI), with the current
        parameter values (JSON-able)."""
        if self.source is None:
            return _deck_data(self)
        data = json.loads(json.dumps(self.source))
        data["name"] = self.name
        # the fuselage as it is now (a certification replaces the mass, CG and inertias)
        factor = LENGTH_UNITS[data["unit"]]
        fuselage = data["fuselage"]
        # (a value the source gives, as a number or an expression, is kept where it still holds)
        def changed(written: Any, value: float, scale: float = 1.0) -> bool:
            return not math.isclose(value, _value_in_deck_units(written, self.parameters) * scale,
                                    rel_tol=1e-12, abs_tol=1e-12)

        if changed(fuselage["mass"], self.mass):
            fuselage["mass"] = self.mass
        inertia = [self.inertia_xx, self.inertia_yy, self.inertia_zz]
        fuselage["inertia"] = [value if changed(written, value) else written
                               for written, value in zip(fuselage["inertia"], inertia)]
        for key in ("cg_x", "cg_height"):
            if changed(fuselage[key], getattr(self, key), factor):
                fuselage[key] = getattr(self, key) / factor
        parameters = data.get("parameters", {})
        for name, value in self.parameters.items():
            entry = parameters.get(name)
            if isinstance(entry, dict):
                entry["value"] = value
            else:
                parameters[name] = value
        if parameters:
            data["parameters"] = parameters
        # a deck changed in code (dataclasses.replace of a member, the skids, the dampers) is
        # no longer what its source says: then its plain data in SI, without the expressions
        if not _same_deck(GearDeck.from_dict(data, source=f"deck {self.name!r}"), self):
            return _deck_data(self)
        return data

    def to_toml(self, path: str | Path | None = None, *, notes: str = "") -> str:
        """TOML text of this deck (as read, current parameter values); also written
        atomically to ``path`` when given."""
        text = dict_to_toml(self.to_dict(), notes=notes)
        if path is not None:
            from mjgear.io import atomic_open

            with atomic_open(path, "w", encoding="utf-8") as handle:
                handle.write(text)
        return text


def _deck_data(deck: GearDeck) -> dict[str, Any]:
    """The plain data (SI: m, rad, Pa) of a deck made in code, which :meth:`GearDeck.from_dict`
    reads back to the same members (within rounding of the last bit)."""
    materials: dict[str, Any] = {}
    from mjgear.structure.library import get_material, material_names

    def material(m: Material) -> str:
        if m.name in material_names() and get_material(m.name) == m:
            return m.name
        materials[m.name] = material_table(m)  # the law's own keys (mjgear.structure.materials)
        return m.name

    def member(m: MemberDeck) -> dict[str, Any]:
        pieces = [{"straight": a} if kind == "straight" else {"arc": a, "turn": b} for kind, a, b in m.pieces]
        half = float(m.path().arc_length[-1])
        knots = [[s if 0.0 < s < half else ("S" if s > 0.0 else 0.0), d]
                 for s, d in zip(m.diameter_arc_length, m.diameter_values)]
        data: dict[str, Any] = {
            "x": m.x, "inclination": m.inclination, "material": material(m.material),
            "inner_diameter": m.inner_diameter, "outer_diameter": knots,
        }
        if m.sleeves:
            data["sleeves"] = [{"start": a, "end": b, "thickness": t} for a, b, t in m.sleeves]
        data["attachment"] = {"kind": m.attachment, "at": m.attachment_arc_length}
        data["axis"] = {"centre_height": m.centre_height, "pieces": pieces}
        return data

    data: dict[str, Any] = {
        "kind": DECK_KIND, "schema_version": SCHEMA_VERSION, "name": deck.name,
        "unit": "m", "angle_unit": "rad", "stress_unit": "Pa",
    }
    body = {
        "fwd": member(deck.fwd), "rear": member(deck.rear),
        "skids": {"outer_diameter": deck.skid_outer_diameter, "inner_diameter": deck.skid_inner_diameter,
                  "length": deck.skid_length, "x": deck.skid_x, "material": material(deck.skid_material_properties)},
    }
    if deck.has_dampers:
        body["dampers"] = {"at": deck.damper_half_span, "length": deck.damper_length, "rate": deck.damper_rate,
                           "cutoff_force": deck.damper_cutoff_force}
    body["fuselage"] = {
        "mass": deck.mass, "cg_x": deck.cg_x, "cg_height": deck.cg_height,
        "inertia": [deck.inertia_xx, deck.inertia_yy, deck.inertia_zz],
        "belly": {"offset": deck.belly_offset, "half_length": deck.belly_half_length,
                  "half_width": deck.belly_half_width},
    }
    body["structure"] = {"damping_ratio": deck.structural_damping_ratio}
    if materials:
        data["materials"] = materials
    data.update(body)
    return data


WRITTEN_DIGITS = 12
"""Significant digits of the numbers :func:`deck_in_units` writes (a length to 1e-12 of itself)."""

_MEMBER_LENGTHS = ("x", "inner_diameter")
_SKID_LENGTHS = ("outer_diameter", "inner_diameter", "length", "x")


def deck_in_units(data: Mapping[str, Any], *, unit: str = "mm", angle_unit: str = "deg") -> dict[str, Any]:
    """A deck's plain data in SI (:func:`_deck_data`, a deck made in code) with its lengths in
    ``unit`` and its angles in ``angle_unit``, each number to WRITTEN_DIGITS significant digits:
    what ``mjgear deck`` writes for people to read (the SI data's 16-digit metres and radians
    are the same gear to 1e-12)."""
    length, angle = 1.0 / LENGTH_UNITS[unit], 1.0 / ANGLE_UNITS[angle_unit]

    def rounded(value: Any, factor: float) -> Any:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return value  # "S", an expression, a name
        return float(f"{value * factor:.{WRITTEN_DIGITS}g}")

    out = copy.deepcopy(dict(data))
    out["unit"], out["angle_unit"] = unit, angle_unit
    for role in ("fwd", "rear"):
        member = out.get(role)
        if not isinstance(member, dict):
            continue
        for key in _MEMBER_LENGTHS:
            member[key] = rounded(member.get(key), length)
        member["inclination"] = rounded(member.get("inclination"), angle)
        half = sum(p.get("straight", 0.0) + p.get("arc", 0.0) * abs(p.get("turn", 0.0)) for p in member["axis"]["pieces"])
        member["outer_diameter"] = [[_fraction_of_s(s, half) or rounded(s, length), rounded(d, length)]
                                    for s, d in member["outer_diameter"]]
        for sleeve in member.get("sleeves", []):
            for key in ("start", "end", "thickness"):
                sleeve[key] = rounded(sleeve[key], length)
        member["attachment"]["at"] = rounded(member["attachment"]["at"], length)
        axis = member["axis"]
        axis["centre_height"] = rounded(axis["centre_height"], length)
        for piece in axis["pieces"]:
            for key in ("straight", "arc"):
                if key in piece:
                    piece[key] = rounded(piece[key], length)
            if "turn" in piece:
                piece["turn"] = rounded(piece["turn"], angle)
    for key in _SKID_LENGTHS:
        out["skids"][key] = rounded(out["skids"][key], length)
    if "dampers" in out:
        for key in ("at", "length"):
            out["dampers"][key] = rounded(out["dampers"][key], length)
    fuselage = out["fuselage"]
    for key in ("cg_x", "cg_height"):
        fuselage[key] = rounded(fuselage[key], length)
    for key in ("offset", "half_length", "half_width"):
        fuselage["belly"][key] = rounded(fuselage["belly"][key], length)
    return out


def _fraction_of_s(s: Any, half: float) -> str | None:
    """A knot's arc length [m] as an expression of the half member's length S ("S/3",
    "2*S/3", "S") where it is a fraction with a denominator up to 6 (to 1e-12), else None."""
    if isinstance(s, bool) or not isinstance(s, (int, float)) or not half > 0.0 or not s > 0.0:
        return None
    if math.isclose(s, half, rel_tol=1e-12):
        return "S"
    for denominator in range(2, 7):
        numerator = round(s / half * denominator)
        if 0 < numerator < denominator and math.isclose(s, numerator * half / denominator, rel_tol=1e-12):
            return f"S/{denominator}" if numerator == 1 else f"{numerator}*S/{denominator}"
    return None


def _same_deck(a: GearDeck, b: GearDeck) -> bool:
    """Whether two decks describe the same gear (every field but the source), to rounding."""
    def same(x: Any, y: Any) -> bool:
        if isinstance(x, MemberDeck) and isinstance(y, MemberDeck):
            return all(same(getattr(x, f.name), getattr(y, f.name)) for f in dataclasses.fields(MemberDeck))
        if isinstance(x, float) and isinstance(y, float):
            return math.isclose(x, y, rel_tol=1e-12, abs_tol=1e-12)
        if isinstance(x, (tuple, list)) and isinstance(y, (tuple, list)):
            return len(x) == len(y) and all(same(p, q) for p, q in zip(x, y))
        return x == y

    return all(same(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(GearDeck)
               if f.name not in ("source", "parameters", "parameter_bounds"))


def is_deck_data(data: Mapping[str, Any]) -> bool:
    """Whether parsed TOML is a gear deck (``kind = "gear-deck"``) rather than a design file."""
    return data.get("kind") == DECK_KIND


def gear_from_dict(data: Mapping[str, Any], *, source: str = "gear") -> GearDesign | GearDeck:
    """A :class:`GearDesign` or a :class:`GearDeck` from plain data (its ``kind`` decides)."""
    if is_deck_data(data):
        return GearDeck.from_dict(data, source=source)
    return GearDesign.from_dict(dict(data), source=source)


def as_deck(gear: GearDesign | GearDeck) -> GearDeck:
    """The one gear description everything downstream of the API sees: a deck as it is, a
    parametric design as its deck (:meth:`GearDeck.from_design`, the same members to the last
    bit). ``mjgear.drop`` and the pushovers call it on the way in."""
    if not isinstance(gear, (GearDeck, GearDesign)):
        raise TypeError(f"the gear must be a GearDesign or a GearDeck (mjgear.GearDesign.from_toml(path), "
                        f"mjgear.gear.deck.load_gear(path)); got {type(gear).__name__} {gear!r:.60}.")
    return gear if isinstance(gear, GearDeck) else GearDeck.from_design(gear)


def load_gear(path: str | Path) -> GearDesign | GearDeck:
    """Read a design file or a gear deck (``kind = "gear-deck"``)."""
    from mjgear.io import read_toml

    return gear_from_dict(read_toml(path), source=str(path))


# --------------------------------------------------------------------------- reading: shared helpers
def _value_in_deck_units(value: Any, parameters: Mapping[str, float]) -> float:
    """A deck value, a number or an expression of ``parameters``, in the deck's units (no checks)."""
    return float(value) if not isinstance(value, str) else evaluate(value, parameters, where="deck")


class _DeckContext:
    """One deck being read: its top-level data, its units and its named parameters, and the
    typed readers that every section uses.

    Every message starts with the deck's ``source`` and names where the value is. Lengths
    are converted from the deck's ``unit`` to m, angles from its ``angle_unit`` to rad, and
    stresses from its ``stress_unit`` to Pa; ranges are checked in SI.

    Attributes
    ----------
    data : Mapping
        The deck as parsed.
    source : str
        What the messages name the deck by (its file).
    length_factor, angle_factor : float
        Metres per deck length unit; radians per deck angle unit.
    stress_factor : float or None
        Pascals per deck stress unit; None where the deck gives no ``stress_unit``.
    parameters, bounds : dict
        The named values and the ranges of those that give one [deck units].
    """

    def __init__(self, data: Mapping[str, Any], source: str, overrides: Mapping[str, float] | None) -> None:
        """Check the deck's header (kind, schema version, units) and read its [parameters],
        with ``overrides`` [deck units] replacing the values the deck gives."""
        self.data = data
        self.source = source
        if not isinstance(data, Mapping):
            raise ValueError(f"{source}: a deck must be a TOML table.")
        unknown = sorted(set(data) - set(_TOP_KEYS))
        if unknown:
            raise ValueError(f"{source}: unknown keys {unknown}; a deck's keys are {', '.join(_TOP_KEYS)}.")
        if data.get("kind") != DECK_KIND:
            raise ValueError(f'{source}: kind must be "{DECK_KIND}"; got {data.get("kind")!r}.')
        version = data.get("schema_version")
        if version != SCHEMA_VERSION or isinstance(version, bool):
            raise ValueError(f"{source}: schema_version must be {SCHEMA_VERSION}; got {version!r}.")
        self.length_factor = LENGTH_UNITS[self.choice("unit", LENGTH_UNITS, data)]
        self.angle_factor = ANGLE_UNITS[self.choice("angle_unit", ANGLE_UNITS, data)]
        self.stress_factor = STRESS_UNITS[self.choice("stress_unit", STRESS_UNITS, data)] \
            if "stress_unit" in data else None
        self.parameters, self.bounds = _read_parameters(self, overrides)

    def choice(self, key: str, choices: Mapping[str, Any] | Sequence[str], table: Mapping[str, Any],
               where: str = "") -> str:
        """The string ``table[key]``, one of ``choices``; a missing key lists them."""
        label = f"{where}.{key}" if where else key
        if key not in table:
            raise ValueError(f"{self.source}: missing {label}; give one of {', '.join(repr(c) for c in choices)}.")
        try:
            return check_choice(tuple(choices), **{label: table[key]})
        except ValueError as error:
            raise ValueError(f"{self.source}: {error}") from error

    def number(self, value: Any, where: str, names: Mapping[str, float]) -> float:
        """A finite number, or an expression of ``names``, as written (no unit conversion)."""
        if isinstance(value, str):
            known = ", ".join(names) or "(none: add a [parameters] table)"
            return evaluate(value, names, where=f"{self.source}: {where}", known=known)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise TypeError(f"{self.source}: {where} must be a number or an expression; got {value!r}.")
        if not math.isfinite(float(value)):
            raise ValueError(f"{self.source}: {where} must be finite; got {value!r}.")
        return float(value)

    def required(self, table: Mapping[str, Any], key: str, where: str) -> Any:
        """``table[key]``, which the deck must give; ``table`` must be a table."""
        if not isinstance(table, Mapping):
            raise ValueError(f"{self.source}: {where} must be a table; got {table!r}.")
        if key not in table:
            raise ValueError(f"{self.source}: missing {where}.{key} (every value of a deck must be given).")
        return table[key]

    def table(self, key: str, where: str = "", table: Mapping[str, Any] | None = None,
              allowed: Sequence[str] | None = None) -> Mapping[str, Any]:
        """The sub-table ``key`` of ``table`` at ``where`` (of the deck's top level when
        ``where`` is empty), with only the ``allowed`` keys where they are given."""
        table = self.data if table is None else table
        value = self.required(table, key, where or "deck") if where else table.get(key)
        label = f"{where}.{key}" if where else key
        if value is None:
            raise ValueError(f"{self.source}: missing [{label}] (every part of a deck must be given).")
        if not isinstance(value, Mapping):
            raise ValueError(f"{self.source}: {label} must be a table; got {value!r}.")
        if allowed is not None:
            unknown = sorted(set(value) - set(allowed))
            if unknown:
                raise ValueError(f"{self.source}: {label} has unknown keys {unknown}; valid keys are {', '.join(allowed)}.")
        return value

    def list_value(self, table: Mapping[str, Any], key: str, where: str, *, required: bool = True) -> list[Any]:
        """The list ``table[key]``; an empty list where it is not ``required`` and not given."""
        if key not in table and not required:
            return []
        value = self.required(table, key, where)
        if not isinstance(value, list):
            raise ValueError(f"{self.source}: {where}.{key} must be a list; got {value!r}.")
        return value

    def length(self, table: Mapping[str, Any], key: str, where: str, *, low: float = -math.inf, high: float = math.inf,
               low_inclusive: bool = True, extra: Mapping[str, float] | None = None) -> float:
        """A length [deck units] → m, checked against [low, high] m; ``extra`` names (such as
        ``S``, in deck units) join the parameters."""
        names = {**self.parameters, **(extra or {})}
        value = self.number(self.required(table, key, where), f"{where}.{key}", names) * self.length_factor
        return self.check(value, f"{where}.{key}", low, high, "m", low_inclusive)

    def angle(self, value: Any, where: str, *, low: float = -math.pi, high: float = math.pi) -> float:
        """An angle [deck angle units] → rad, checked against [low, high] rad."""
        return self.check(self.number(value, where, self.parameters) * self.angle_factor, where, low, high, "rad")

    def si_number(self, table: Mapping[str, Any], key: str, where: str, *, low: float, high: float, unit: str,
                  low_inclusive: bool = True) -> float:
        """A number in SI (kg, N, N·s/m, kg·m², -), not converted, checked against [low, high] ``unit``."""
        value = self.number(self.required(table, key, where), f"{where}.{key}", self.parameters)
        return self.check(value, f"{where}.{key}", low, high, unit, low_inclusive)

    def check(self, value: float, where: str, low: float, high: float, unit: str, low_inclusive: bool = True) -> float:
        """``value`` [SI ``unit``] checked against [low, high]; the message says it is in SI."""
        try:
            return check_range(low=low, high=high, unit=unit, low_inclusive=low_inclusive, **{where: value})
        except ValueError as error:
            raise ValueError(f"{self.source}: {error} (in SI; the deck's values are converted from its units)") from error

    def check_wall(self, where: str, outer: float, inner: float) -> None:
        """A tube's outer and inner diameters [m] leave at least the manufacturing minimum wall."""
        wall = 0.5 * (outer - inner)
        if wall < MIN_WALL_THICKNESS:
            raise ValueError(f"{self.source}: {where}: outer diameter {outer * 1e3:.4g} mm and inner diameter "
                             f"{inner * 1e3:.4g} mm leave a wall of {wall * 1e3:.3g} mm, below the manufacturing minimum "
                             f"{MIN_WALL_THICKNESS * 1e3:.3g} mm.")


# --------------------------------------------------------------------------- reading: [parameters]
def _read_parameters(deck: _DeckContext, overrides: Mapping[str, float] | None
                     ) -> tuple[dict[str, float], dict[str, tuple[float, float]]]:
    """The deck's named values and the ranges of those that give one [deck units];
    ``overrides`` replace the values the deck gives, and every value must lie in its range."""
    raw = deck.data.get("parameters", {})
    if not isinstance(raw, Mapping):
        raise ValueError(f"{deck.source}: [parameters] must be a table of name = value or name = "
                         "{ value = ..., low = ..., high = ... }.")
    values: dict[str, float] = {}
    bounds: dict[str, tuple[float, float]] = {}
    for name, entry in raw.items():
        values[name], bound = _read_parameter(deck, name, entry)
        if bound is not None:
            bounds[name] = bound
    for name, value in (overrides or {}).items():
        if name not in values:
            raise ValueError(f"{deck.source}: unknown parameter {name!r}; the deck's parameters are "
                             f"{', '.join(values) or '(none)'}.")
        values[name] = check_range(**{f"parameters.{name}": value})
    for name, (low, high) in bounds.items():  # the file's values and the overrides alike
        if not low <= values[name] <= high:
            raise ValueError(f"{deck.source}: parameters.{name} = {values[name]:g} lies outside its own range "
                             f"[{low:g}, {high:g}].")
    return values, bounds


def _read_parameter(deck: _DeckContext, name: str, entry: Any) -> tuple[float, tuple[float, float] | None]:
    """One named parameter: ``name = value`` or ``name = { value, low, high, note }``; its
    value and its (low, high) range, or None [deck units]."""
    if not name.isidentifier() or name == "S":
        raise ValueError(f"{deck.source}: parameters.{name}: a parameter name must be an identifier other than S "
                         "(S is a half member's length).")
    if not isinstance(entry, Mapping):
        return deck.number(entry, f"parameters.{name}", {}), None
    extra = sorted(set(entry) - {"value", "low", "high", "note"})
    if extra or "value" not in entry:
        raise ValueError(f"{deck.source}: parameters.{name} must be a number or {{ value = ..., low = ..., "
                         f"high = ... }}; got keys {sorted(entry)}.")
    value = deck.number(entry["value"], f"parameters.{name}.value", {})
    if ("low" in entry) != ("high" in entry):
        raise ValueError(f"{deck.source}: parameters.{name}: give low and high together.")
    if "low" not in entry:
        return value, None
    low = deck.number(entry["low"], f"parameters.{name}.low", {})
    high = deck.number(entry["high"], f"parameters.{name}.high", {})
    if not low < high:
        raise ValueError(f"{deck.source}: parameters.{name}: low = {low:g} must be below high = {high:g}.")
    return value, (low, high)


# --------------------------------------------------------------------------- reading: [materials]
def _read_materials(deck: _DeckContext) -> dict[str, Material]:
    """The deck's own materials by name, given by their properties in the deck's ``stress_unit``."""
    raw = deck.data.get("materials", {})
    if not isinstance(raw, Mapping):
        raise ValueError(f"{deck.source}: [materials] must be a table of named materials.")
    return {name: _read_material(deck, name, entry) for name, entry in raw.items()}


def _read_material(deck: _DeckContext, name: str, entry: Any) -> Material:
    """One ``[materials.name]`` by its law (``law = "<name>"``, any registered one; by default a
    tabulated σ–ε curve where a table is given, else Ramberg–Osgood properties): numbers as
    written or expressions of the deck's parameters, stresses in its ``stress_unit`` → Pa; every
    message of the material's own checks names it."""
    where = f"materials.{name}"
    if not isinstance(entry, Mapping):
        raise ValueError(f"{deck.source}: {where} must be a table of properties.")
    keys = _MATERIAL_KEYS + tuple(k for k in material_keys() if k not in _MATERIAL_KEYS)
    unknown = sorted(set(entry) - set(keys))
    if unknown:
        raise ValueError(f"{deck.source}: {where} has unknown keys {unknown}; valid keys are "
                         f"{', '.join(keys)}.")
    if deck.stress_factor is None:
        raise ValueError(f"{deck.source}: {where} gives stresses: say their unit with stress_unit = "
                         f"{' | '.join(repr(u) for u in STRESS_UNITS)} at the top of the deck.")
    try:
        return read_material(MaterialEntry(
            name, entry, where, default_source=deck.source, stress_factor=deck.stress_factor,
            number=lambda value, at: deck.number(value, at, deck.parameters),
            require=lambda key: deck.required(entry, key, where)))
    except (TypeError, ValueError) as error:
        text = str(error)
        raise type(error)(f"{deck.source}: {text if text.startswith(where) else f'{where}: {text}'}") from error


def _material_named(deck: _DeckContext, name: Any, where: str, materials: Mapping[str, Material]) -> Material:
    """The material ``name`` from the deck's [materials], else from the library."""
    from mjgear.structure.library import get_material, material_names

    if not isinstance(name, str):
        raise ValueError(f"{deck.source}: {where} must name a material; got {name!r}.")
    if name in materials:
        return materials[name]
    try:
        return get_material(name)
    except ValueError:
        raise ValueError(f"{deck.source}: {where} = {name!r} is neither in the deck's [materials] "
                         f"({', '.join(materials) or 'none'}) nor in the library ({', '.join(material_names())}).") from None


# --------------------------------------------------------------------------- reading: a member's axis
_Pieces = tuple[tuple[str, float, float], ...]
"""A half axis as :func:`mjgear.gear.axis.planar_path` pieces: (kind, length or radius [m], turn [rad])."""


def _read_axis(deck: _DeckContext, role: str, axis: Mapping[str, Any]) -> tuple[float, _Pieces]:
    """A member's half axis, by points and bend radii or by its centre height and pieces:
    the centre's height above the skid axis [m] and the pieces."""
    where = f"{role}.axis"
    if "points" in axis:
        unknown = sorted(set(axis) - {"points", "bend_radii"})
        if unknown:
            raise ValueError(f"{deck.source}: {where} has unknown keys {unknown}; with points give bend_radii.")
        points, radii = _read_axis_points(deck, where, axis)
        return float(points[0, 1]), _pieces_through_points(deck, where, points, radii)
    unknown = sorted(set(axis) - {"centre_height", "pieces"})
    if unknown:
        raise ValueError(f"{deck.source}: {where} has unknown keys {unknown}; give points (and bend_radii), or "
                         "centre_height and pieces.")
    return _axis_from_pieces(deck, where, axis)


def _axis_from_pieces(deck: _DeckContext, where: str, axis: Mapping[str, Any]) -> tuple[float, _Pieces]:
    """An axis given as ``centre_height`` and ``pieces`` (``{ straight = L }``, ``{ straight =
    "to_skid" }`` last, ``{ arc = R, turn = θ }``): the centre height [m] and the pieces [m, rad]."""
    height = deck.length(axis, "centre_height", where, low=0.0, high=5.0, low_inclusive=False)
    pieces: list[tuple[str, float, float]] = []
    z, heading = height, 0.0
    raw = deck.list_value(axis, "pieces", where)
    if not raw:
        raise ValueError(f"{deck.source}: {where}.pieces is empty.")
    for k, entry in enumerate(raw):
        label = f"{where}.pieces[{k}]"
        if not isinstance(entry, Mapping) or set(entry) not in ({"straight"}, {"arc", "turn"}):
            raise ValueError(f"{deck.source}: {label} must be {{ straight = L }} or {{ arc = R, turn = θ }}; "
                             f"got {entry!r}.")
        if "straight" in entry:
            if entry["straight"] == "to_skid":
                if k != len(raw) - 1 or math.sin(heading) >= -1e-9:
                    raise ValueError(f"{deck.source}: {label}: 'to_skid' must be the last piece and head down.")
                length = -z / math.sin(heading)
            else:
                length = deck.length(entry, "straight", label, low=0.0, high=10.0, low_inclusive=False)
            pieces.append(("straight", length, 0.0))
            z += length * math.sin(heading)
        else:
            radius = deck.length(entry, "arc", label, low=0.0, high=10.0, low_inclusive=False)
            turn = deck.angle(entry["turn"], f"{label}.turn", low=-math.pi, high=math.pi)
            if turn == 0.0:
                raise ValueError(f"{deck.source}: {label}.turn must not be 0 (use a straight).")
            pieces.append(("arc", radius, turn))
            sign = math.copysign(1.0, turn)
            z += sign * radius * (math.cos(heading) - math.cos(heading + turn))
            heading += turn
    return height, tuple(pieces)


def _read_axis_points(deck: _DeckContext, where: str, axis: Mapping[str, Any]) -> tuple[FloatArray, list[float]]:
    """An axis's ``points`` [[outboard, height], ...] → m, and its ``bend_radii`` → m, one per
    inner point; the centre point at outboard 0 and a positive height."""
    raw = deck.list_value(axis, "points", where)
    if len(raw) < 2:
        raise ValueError(f"{deck.source}: {where}.points needs at least two points [[0, h], ..., [tread/2, 0]].")
    points = []
    for k, p in enumerate(raw):
        if not isinstance(p, list) or len(p) != 2:
            raise ValueError(f"{deck.source}: {where}.points[{k}] must be [outboard, height]; got {p!r}.")
        points.append([deck.number(v, f"{where}.points[{k}][{j}]", deck.parameters) * deck.length_factor
                       for j, v in enumerate(p)])
    pts = np.array(points)
    radii_raw = deck.list_value(axis, "bend_radii", where, required=len(pts) > 2)
    if len(radii_raw) != len(pts) - 2:
        raise ValueError(f"{deck.source}: {where}.bend_radii needs one radius per inner point ({len(pts) - 2}); "
                         f"got {len(radii_raw)}.")
    radii = [deck.check(deck.number(r, f"{where}.bend_radii[{k}]", deck.parameters) * deck.length_factor,
                        f"{where}.bend_radii[{k}]", 0.0, 10.0, "m", low_inclusive=False)
             for k, r in enumerate(radii_raw)]
    if abs(pts[0, 0]) > 1e-9:
        raise ValueError(f"{deck.source}: {where}.points[0] must be the member's centre, at outboard 0; got "
                         f"{pts[0, 0] / deck.length_factor:.6g}.")
    deck.check(float(pts[0, 1]), f"{where}.points[0][1]", 0.0, 5.0, "m", low_inclusive=False)
    return pts, radii


def _pieces_through_points(deck: _DeckContext, where: str, pts: FloatArray, radii: Sequence[float]) -> _Pieces:
    """The pieces of the polyline through ``pts`` [m] with its corners rounded by ``radii`` [m]:
    straights between arcs tangent to the segments."""
    segments = np.diff(pts, axis=0)
    lengths = np.linalg.norm(segments, axis=1)
    if np.any(lengths <= 0.0):
        raise ValueError(f"{deck.source}: {where}.points has repeated points.")
    if abs(segments[0, 1]) > 1e-9 * lengths[0] or segments[0, 0] <= 0.0:
        raise ValueError(f"{deck.source}: {where}: the first segment must run outboard and level (the two halves "
                         "meet smoothly at the centre); points[1] must have the height of points[0].")
    headings = np.arctan2(segments[:, 1], segments[:, 0])
    turns = [float((b - a + math.pi) % (2 * math.pi) - math.pi) for a, b in zip(headings, headings[1:])]
    tangents = [r * math.tan(0.5 * abs(t)) for r, t in zip(radii, turns)]
    pieces: list[tuple[str, float, float]] = []
    for k, length in enumerate(lengths):
        before = tangents[k - 1] if k > 0 else 0.0
        after = tangents[k] if k < len(tangents) else 0.0
        straight = float(length) - before - after
        if straight < -1e-9:
            raise ValueError(
                f"{deck.source}: {where}: the bends at points[{k}] and points[{k + 1}] do not fit on the "
                f"{length / deck.length_factor:.6g} long segment between them (they need "
                f"{(before + after) / deck.length_factor:.6g}); reduce bend_radii."
            )
        pieces.append(("straight", max(straight, 0.0), 0.0))
        if k < len(turns) and turns[k] != 0.0:
            pieces.append(("arc", radii[k], turns[k]))
    return tuple(pieces)


def _check_axis_path(deck: _DeckContext, role: str, path: Any) -> None:
    """A half axis (a :class:`mjgear.gear.geometry.PlanarPath` [m]) stays above its skid, on
    its side of the plane of symmetry, and ends on the skid axis."""
    end_height = float(path.points[-1, 1])
    low_point = int(np.argmin(path.points[:, 1]))
    if path.points[low_point, 1] < -END_TOLERANCE:
        raise ValueError(f"{deck.source}: {role}.axis dips {-path.points[low_point, 1] * 1e3:.1f} mm below the skid "
                         f"axis at s = {path.arc_length[low_point] * 1e3:.0f} mm: a member must stay above its skid.")
    if path.points[:, 0].min() < -1e-9:
        raise ValueError(f"{deck.source}: {role}.axis crosses the plane of symmetry (outboard < 0): the half member "
                         "runs from the centre outboard to its skid.")
    if abs(end_height) > END_TOLERANCE:
        raise ValueError(
            f"{deck.source}: {role}.axis ends {end_height * 1e3:+.2f} mm from the skid axis (z = 0); a member must end "
            f"on its skid (within {END_TOLERANCE * 1e3:g} mm)."
        )


# --------------------------------------------------------------------------- reading: a member's sections
def _read_outer_diameters(deck: _DeckContext, role: str, table: Mapping[str, Any], half: float,
                          along: Mapping[str, float]) -> tuple[list[float], list[float]]:
    """A member's outer diameter: one number, or knots [[s, D], ...] from s = 0 to ``"S"``;
    the knots' arc lengths and diameters [m] over the half member of length ``half`` [m].
    ``along`` holds ``S`` [deck units]."""
    raw = deck.required(table, "outer_diameter", role)
    where = f"{role}.outer_diameter"
    names = {**deck.parameters, **along}
    if not isinstance(raw, list):
        d = deck.number(raw, where, names) * deck.length_factor
        deck.check(d, where, 0.0, 1.0, "m", low_inclusive=False)
        return [0.0, half], [d, d]
    knots_s, knots_d = [], []
    for k, pair in enumerate(raw):
        if not isinstance(pair, list) or len(pair) != 2:
            raise ValueError(f"{deck.source}: {where}[{k}] must be [arc length, diameter]; got {pair!r}.")
        knots_s.append(deck.number(pair[0], f"{where}[{k}][0]", names) * deck.length_factor)
        d = deck.number(pair[1], f"{where}[{k}][1]", names) * deck.length_factor
        knots_d.append(deck.check(d, f"{where}[{k}][1]", 0.0, 1.0, "m", low_inclusive=False))
    if len(knots_s) < 2:
        raise ValueError(f"{deck.source}: {where} needs at least two knots [[0, D0], ..., [\"S\", Dn]].")
    if any(b <= a for a, b in zip(knots_s, knots_s[1:])):
        raise ValueError(f"{deck.source}: {where}: the knots' arc lengths must increase; got "
                         f"{[round(s / deck.length_factor, 6) for s in knots_s]}.")
    if abs(knots_s[0]) > 1e-9 or abs(knots_s[-1] - half) > 1e-6 * half:
        raise ValueError(f"{deck.source}: {where} must span the half member, from s = 0 to s = S = "
                         f"{half / deck.length_factor:.6g} (its knots run from {knots_s[0] / deck.length_factor:.6g} "
                         f"to {knots_s[-1] / deck.length_factor:.6g}); write the last one as \"S\".")
    knots_s[0], knots_s[-1] = 0.0, half
    return knots_s, knots_d


def _read_sleeves(deck: _DeckContext, role: str, table: Mapping[str, Any], half: float,
                  along: Mapping[str, float]) -> tuple[tuple[float, float, float], ...]:
    """A member's bonded sleeves ``[{ start, end, thickness }, ...]`` along s: (start, end,
    thickness) [m], within the half member of length ``half`` [m]. ``along`` holds ``S`` [deck units]."""
    sleeves = []
    for k, entry in enumerate(deck.list_value(table, "sleeves", role, required=False)):
        where = f"{role}.sleeves[{k}]"
        if not isinstance(entry, Mapping) or sorted(entry) != ["end", "start", "thickness"]:
            raise ValueError(f"{deck.source}: {where} must be {{ start = ..., end = ..., thickness = ... }}; "
                             f"got {entry!r}.")
        start = deck.length(entry, "start", where, low=0.0, high=half, extra=along)
        end = deck.length(entry, "end", where, low=start, high=half * (1 + 1e-12), low_inclusive=False, extra=along)
        thickness = deck.length(entry, "thickness", where, low=0.0, high=0.05, low_inclusive=False)
        sleeves.append((start, min(end, half), thickness))
    return tuple(sleeves)


# --------------------------------------------------------------------------- reading: a member's attachment
def _read_attachment(deck: _DeckContext, role: str, table: Mapping[str, Any], pieces: _Pieces,
                     along: Mapping[str, float]) -> tuple[str, float]:
    """A member's attachment ``{ kind, at }``: its kind (:data:`ATTACHMENT_KINDS`) and where
    the fuselage holds it [m]: the forward member at s = ± at on its straight centre span,
    the rear member at its centre (at = 0). ``along`` holds ``S`` [deck units]."""
    attachment = deck.table("attachment", role, table, allowed=("kind", "at"))
    kind = deck.choice("kind", ATTACHMENT_KINDS, attachment, f"{role}.attachment")
    if role == "fwd":
        # on the centre span, before the first bend: the attachment slides along the span
        first = pieces[0]
        span = first[1] if first[0] == "straight" else 0.0
        if span <= 0.0:
            raise ValueError(f"{deck.source}: fwd.axis starts with a bend: the forward attachments need a straight "
                             "centre span to slide along.")
        at = deck.length(attachment, "at", "fwd.attachment", low=0.0, high=span, low_inclusive=False, extra=along)
    else:
        at = deck.length(attachment, "at", "rear.attachment", low=0.0, high=0.0)
        if kind == "pinned_axially_free":
            raise ValueError(f"{deck.source}: rear.attachment.kind = 'pinned_axially_free': the rear member hangs "
                             "from one pin at its centre, which has no span to slide along; use 'pinned' or 'clamped'.")
    return kind, at


# --------------------------------------------------------------------------- reading: [fwd] and [rear]
def _read_member(deck: _DeckContext, role: str, materials: Mapping[str, Material]) -> MemberDeck:
    """The member ``[fwd]`` or ``[rear]``, SI: its plane, axis, sections, material and attachment."""
    from mjgear.gear.axis import planar_path

    table = deck.table(role, allowed=_MEMBER_KEYS)
    x = deck.length(table, "x", role, low=-10.0, high=10.0)
    inclination = deck.angle(deck.required(table, "inclination", role), f"{role}.inclination",
                             low=PARAMETER_TABLE["fwd_inclination"].low, high=PARAMETER_TABLE["fwd_inclination"].high)
    centre_height, pieces = _read_axis(deck, role, deck.table("axis", role, table))
    material = _material_named(deck, deck.required(table, "material", role), f"{role}.material", materials)
    path = planar_path((0.0, centre_height), 0.0, pieces)
    _check_axis_path(deck, role, path)
    half = float(path.arc_length[-1])
    along = {"S": half / deck.length_factor}
    knots_s, knots_d = _read_outer_diameters(deck, role, table, half, along)
    inner = deck.length(table, "inner_diameter", role, low=0.0, high=min(knots_d), low_inclusive=False)
    for s, d in zip(knots_s, knots_d):
        deck.check_wall(f"{role}.outer_diameter at s = {s * 1e3:.1f} mm", d, inner)
    sleeves = _read_sleeves(deck, role, table, half, along)
    kind, at = _read_attachment(deck, role, table, pieces, along)
    return MemberDeck(role=role, x=x, inclination=inclination, pieces=pieces, centre_height=centre_height,
                      diameter_arc_length=tuple(knots_s), diameter_values=tuple(knots_d), inner_diameter=inner,
                      sleeves=sleeves, material=material, attachment=kind, attachment_arc_length=at)


def _check_same_tread(deck: _DeckContext, fwd_path: Any, rear_path: Any) -> None:
    """The two half axes [m] end at the same outboard distance: straight skids."""
    fwd_end, rear_end = float(fwd_path.points[-1, 0]), float(rear_path.points[-1, 0])
    if abs(fwd_end - rear_end) > END_TOLERANCE:
        raise ValueError(
            f"{deck.source}: the members end on skids at different treads: fwd at y = ±{fwd_end * 1e3:.2f} mm, rear "
            f"at y = ±{rear_end * 1e3:.2f} mm; straight skids need the same tread (within {END_TOLERANCE * 1e3:g} mm)."
        )


def _check_members_on_skids(deck: _DeckContext, members: Mapping[str, MemberDeck], skid_x: float,
                            skid_length: float) -> None:
    """Each member meets the skids between their ends [m], and the forward member is ahead of the rear."""
    for role in _ROLES:
        end_x = members[role].x + (members[role].centre_height) * math.sin(members[role].inclination)
        back, front = skid_x - 0.5 * skid_length, skid_x + 0.5 * skid_length
        if not back < end_x < front:
            raise ValueError(
                f"{deck.source}: {role} meets the skids at x = {end_x:.4g} m, off them (skids.x ± skids.length/2 = "
                f"[{back:.4g}, {front:.4g}] m): check {role}.x, {role}.inclination, skids.x and skids.length."
            )
    if members["fwd"].x <= members["rear"].x:
        raise ValueError(f"{deck.source}: fwd.x = {members['fwd'].x:.6g} m must be ahead of rear.x = "
                         f"{members['rear'].x:.6g} m.")


# ------------------------------------------------------------- reading: skids, dampers, fuselage, structure
def _read_skids(deck: _DeckContext, materials: Mapping[str, Material]) -> dict[str, Any]:
    """``[skids]``: the :class:`GearDeck` fields of the skid tubes (diameters, length, x [m]; material)."""
    skids = deck.table("skids", allowed=("outer_diameter", "inner_diameter", "length", "x", "material"))
    outer = deck.length(skids, "outer_diameter", "skids", low=0.0, high=1.0, low_inclusive=False)
    inner = deck.length(skids, "inner_diameter", "skids", low=0.0, high=outer, low_inclusive=False)
    deck.check_wall("skids", outer, inner)
    return {
        "skid_outer_diameter": outer,
        "skid_inner_diameter": inner,
        "skid_length": deck.length(skids, "length", "skids", low=0.0, high=20.0, low_inclusive=False),
        "skid_x": deck.length(skids, "x", "skids", low=-10.0, high=10.0),
        "skid_material_properties": _material_named(deck, deck.required(skids, "material", "skids"),
                                                    "skids.material", materials),
    }


def _read_dampers(deck: _DeckContext, rear_half: float) -> dict[str, Any]:
    """``[dampers]``, optional: the :class:`GearDeck` damper fields (``at`` along the rear
    member of half length ``rear_half`` and length [m], rate [N·s/m], cutoff force [N]);
    all 0 without dampers."""
    if deck.data.get("dampers") is None:
        return {"has_dampers": False, "damper_half_span": 0.0, "damper_length": 0.0, "damper_rate": 0.0,
                "damper_cutoff_force": 0.0}
    damper = deck.table("dampers", allowed=("at", "length", "rate", "cutoff_force"))
    return {
        "has_dampers": True,
        "damper_half_span": deck.length(damper, "at", "dampers", low=0.0, high=rear_half, low_inclusive=False,
                                        extra={"S": rear_half / deck.length_factor}),
        "damper_length": deck.length(damper, "length", "dampers", low=0.0, high=5.0, low_inclusive=False),
        "damper_rate": deck.si_number(damper, "rate", "dampers", low=0.0, high=PARAMETER_TABLE["damper_rate"].high,
                                      unit="N·s/m"),
        "damper_cutoff_force": deck.si_number(damper, "cutoff_force", "dampers", low=0.0,
                                              high=PARAMETER_TABLE["damper_cutoff_force"].high, unit="N"),
    }


def _read_fuselage(deck: _DeckContext) -> tuple[dict[str, Any], Mapping[str, Any]]:
    """``[fuselage]``: the :class:`GearDeck` fields of its mass [kg], CG [m] and inertias about
    the CG [kg·m²], and its ``belly`` table (read by :func:`_read_belly`)."""
    fuselage = deck.table("fuselage", allowed=("mass", "cg_x", "cg_height", "inertia", "belly"))
    mass = deck.si_number(fuselage, "mass", "fuselage", low=PARAMETER_TABLE["mass"].low,
                          high=PARAMETER_TABLE["mass"].high, unit="kg")
    cg_x = deck.length(fuselage, "cg_x", "fuselage", low=-10.0, high=10.0)
    cg_height = deck.length(fuselage, "cg_height", "fuselage", low=0.0, high=PARAMETER_TABLE["cg_height"].high)
    inertia = deck.required(fuselage, "inertia", "fuselage")
    if not isinstance(inertia, list) or len(inertia) != 3:
        raise ValueError(f"{deck.source}: fuselage.inertia must be [I_xx, I_yy, I_zz] about the CG in kg·m²; "
                         f"got {inertia!r}.")
    inertias = [deck.check(deck.number(v, f"fuselage.inertia[{k}]", deck.parameters), f"fuselage.inertia[{k}]",
                           PARAMETER_TABLE["inertia_xx"].low, PARAMETER_TABLE["inertia_xx"].high, "kg·m²")
                for k, v in enumerate(inertia)]
    belly = deck.table("belly", "fuselage", fuselage, allowed=("offset", "half_length", "half_width"))
    fields = {"mass": mass, "cg_x": cg_x, "cg_height": cg_height,
              "inertia_xx": inertias[0], "inertia_yy": inertias[1], "inertia_zz": inertias[2]}
    return fields, belly


def _read_belly(deck: _DeckContext, belly: Mapping[str, Any]) -> dict[str, float]:
    """``fuselage.belly``: the :class:`GearDeck` belly fields (offset, half length, half width [m])."""
    return {
        "belly_offset": deck.length(belly, "offset", "fuselage.belly", low=-5.0, high=5.0),
        "belly_half_length": deck.length(belly, "half_length", "fuselage.belly", low=0.0, high=10.0,
                                         low_inclusive=False),
        "belly_half_width": deck.length(belly, "half_width", "fuselage.belly", low=0.0, high=5.0,
                                        low_inclusive=False),
    }


def _read_structure(deck: _DeckContext) -> float:
    """``[structure]``: the structural damping ratio [-]."""
    structure = deck.table("structure", allowed=("damping_ratio",))
    return deck.si_number(structure, "damping_ratio", "structure", low=0.0,
                          high=PARAMETER_TABLE["structural_damping_ratio"].high, unit="")


# --------------------------------------------------------------------------- reading: the whole deck
def _read_deck(data: Mapping[str, Any], source: str, overrides: Mapping[str, float] | None) -> GearDeck:
    """A :class:`GearDeck` from parsed TOML, its sections read in turn and then checked
    together; ``overrides`` replace named parameters [deck units]."""
    deck = _DeckContext(data, source, overrides)
    materials = _read_materials(deck)
    members = {role: _read_member(deck, role, materials) for role in _ROLES}
    fwd_path, rear_path = members["fwd"].path(), members["rear"].path()
    _check_same_tread(deck, fwd_path, rear_path)
    skids = _read_skids(deck, materials)
    dampers = _read_dampers(deck, float(rear_path.arc_length[-1]))
    fuselage, belly = _read_fuselage(deck)
    damping_ratio = _read_structure(deck)
    _check_members_on_skids(deck, members, skids["skid_x"], skids["skid_length"])
    name = str(deck.required(data, "name", "deck"))
    belly_fields = _read_belly(deck, belly)
    return GearDeck(
        name=name, fwd=members["fwd"], rear=members["rear"], **skids, **dampers, **fuselage, **belly_fields,
        structural_damping_ratio=damping_ratio,
        parameters=dict(deck.parameters), parameter_bounds=dict(deck.bounds),
        source=json.loads(json.dumps(data)),
    )


# --------------------------------------------------------------------------- writing
def dict_to_toml(data: Mapping[str, Any], *, notes: str = "") -> str:
    """TOML text of a deck's plain data (scalars, lists, inline tables in lists; tables)."""
    lines = [f"# {line}".rstrip() for line in notes.splitlines()] if notes else []

    def value(v: Any) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(float(v)) if isinstance(v, float) else str(v)
        if isinstance(v, str):
            return json.dumps(v, ensure_ascii=False)
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, Mapping):
            return "{ " + ", ".join(f"{key(k)} = {value(x)}" for k, x in v.items()) + " }"
        raise TypeError(f"cannot write {v!r} to TOML.")

    def key(k: str) -> str:
        bare = k and all(c.isalnum() and c.isascii() or c in "_-" for c in k)
        return k if bare else json.dumps(k, ensure_ascii=False)

    def table(prefix: str, body: Mapping[str, Any]) -> None:
        scalars = {k: v for k, v in body.items() if not isinstance(v, Mapping) or prefix == "parameters"}
        tables = {k: v for k, v in body.items() if k not in scalars}
        if prefix and (scalars or not tables):  # a table of tables needs no header of its own
            lines.extend(["", f"[{prefix}]"])
        lines.extend(f"{key(k)} = {value(v)}" for k, v in scalars.items())
        for k, v in tables.items():
            table(f"{prefix}.{key(k)}" if prefix else key(k), v)

    table("", data)
    return "\n".join(lines).lstrip("\n") + "\n"




__all__ = ["ATTACHMENT_KINDS", "DECK_KIND", "GearDeck", "MemberDeck", "gear_from_dict", "is_deck_data", "load_gear"]

