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
from mjgear.structure.materials import Material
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
        The half axis as :func:`mjgear.gear.geometry.planar_path` pieces: ``("straight",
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
        return _DeckReader(data, source, parameters).deck()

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
            return not math.isclose(value, _DeckReader.length_of(written, self.parameters) * scale,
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
        if m.is_tabulated:  # the table defines E, Fty, Ftu and the failure strain itself
            keys = ("table_strain", "table_stress", "poisson_ratio", "density", "basis", "source")
        else:
            keys = ("youngs_modulus", "poisson_ratio", "density", "yield_stress", "ultimate_stress",
                    "ramberg_osgood_n", "failure_strain", "stress_beyond_ultimate", "basis", "source")
        data = m.to_dict()
        materials[m.name] = {k: data[k] for k in keys if k in data}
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


def load_gear(path: str | Path) -> GearDesign | GearDeck:
    """Read a design file or a gear deck (``kind = "gear-deck"``)."""
    from mjgear.io import read_toml

    return gear_from_dict(read_toml(path), source=str(path))


# --------------------------------------------------------------------------- reading
class _DeckReader:
    """Reads and validates one deck; every message names where the value is."""

    def __init__(self, data: Mapping[str, Any], source: str, parameters: Mapping[str, float] | None) -> None:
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
        if version != SCHEMA_VERSION:
            raise ValueError(f"{source}: schema_version must be {SCHEMA_VERSION}; got {version!r}.")
        self.length_factor = LENGTH_UNITS[self._choice("unit", LENGTH_UNITS, data)]
        self.angle_factor = ANGLE_UNITS[self._choice("angle_unit", ANGLE_UNITS, data)]
        self.stress_factor = STRESS_UNITS[self._choice("stress_unit", STRESS_UNITS, data)] \
            if "stress_unit" in data else None
        self.parameters, self.bounds = self._parameters(parameters)

    @staticmethod
    def length_of(value: Any, parameters: Mapping[str, float]) -> float:
        """A deck value, a number or an expression of ``parameters``, in the deck's units (no checks)."""
        return float(value) if not isinstance(value, str) else evaluate(value, parameters, where="deck")

    # ------------------------------------------------------------ primitives
    def _choice(self, key: str, choices: Mapping[str, Any] | Sequence[str], table: Mapping[str, Any], where: str = "") -> str:
        label = f"{where}.{key}" if where else key
        if key not in table:
            raise ValueError(f"{self.source}: missing {label}; give one of {', '.join(repr(c) for c in choices)}.")
        try:
            return check_choice(tuple(choices), **{label: table[key]})
        except ValueError as error:
            raise ValueError(f"{self.source}: {error}") from error

    def _parameters(self, override: Mapping[str, float] | None) -> tuple[dict[str, float], dict[str, tuple[float, float]]]:
        raw = self.data.get("parameters", {})
        if not isinstance(raw, Mapping):
            raise ValueError(f"{self.source}: [parameters] must be a table of name = value or name = "
                             "{ value = ..., low = ..., high = ... }.")
        values: dict[str, float] = {}
        bounds: dict[str, tuple[float, float]] = {}
        for name, entry in raw.items():
            if not name.isidentifier() or name == "S":
                raise ValueError(f"{self.source}: parameters.{name}: a parameter name must be an identifier other than S "
                                 "(S is a half member's length).")
            if isinstance(entry, Mapping):
                extra = sorted(set(entry) - {"value", "low", "high", "note"})
                if extra or "value" not in entry:
                    raise ValueError(f"{self.source}: parameters.{name} must be a number or {{ value = ..., low = ..., "
                                     f"high = ... }}; got keys {sorted(entry)}.")
                value = self._number(entry["value"], f"parameters.{name}.value", {})
                if ("low" in entry) != ("high" in entry):
                    raise ValueError(f"{self.source}: parameters.{name}: give low and high together.")
                if "low" in entry:
                    low = self._number(entry["low"], f"parameters.{name}.low", {})
                    high = self._number(entry["high"], f"parameters.{name}.high", {})
                    if not low < high:
                        raise ValueError(f"{self.source}: parameters.{name}: low = {low:g} must be below high = {high:g}.")
                    bounds[name] = (low, high)
            else:
                value = self._number(entry, f"parameters.{name}", {})
            values[name] = value
        for name, value in (override or {}).items():
            if name not in values:
                raise ValueError(f"{self.source}: unknown parameter {name!r}; the deck's parameters are "
                                 f"{', '.join(values) or '(none)'}.")
            values[name] = check_range(**{f"parameters.{name}": value})
        for name, (low, high) in bounds.items():  # the file's values and the overrides alike
            if not low <= values[name] <= high:
                raise ValueError(f"{self.source}: parameters.{name} = {values[name]:g} lies outside its own range "
                                 f"[{low:g}, {high:g}].")
        return values, bounds

    def _number(self, value: Any, where: str, names: Mapping[str, float]) -> float:
        if isinstance(value, str):
            known = ", ".join(names) or "(none: add a [parameters] table)"
            return evaluate(value, names, where=f"{self.source}: {where}", known=known)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise TypeError(f"{self.source}: {where} must be a number or an expression; got {value!r}.")
        if not math.isfinite(float(value)):
            raise ValueError(f"{self.source}: {where} must be finite; got {value!r}.")
        return float(value)

    def _required(self, table: Mapping[str, Any], key: str, where: str) -> Any:
        if not isinstance(table, Mapping):
            raise ValueError(f"{self.source}: {where} must be a table; got {table!r}.")
        if key not in table:
            raise ValueError(f"{self.source}: missing {where}.{key} (every value of a deck must be given).")
        return table[key]

    def _table(self, key: str, where: str = "", table: Mapping[str, Any] | None = None,
               allowed: Sequence[str] | None = None) -> Mapping[str, Any]:
        table = self.data if table is None else table
        value = self._required(table, key, where or "deck") if where else table.get(key)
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

    def length(self, table: Mapping[str, Any], key: str, where: str, *, low: float = -math.inf, high: float = math.inf,
               low_inclusive: bool = True, extra: Mapping[str, float] | None = None) -> float:
        """A length [deck units] → m, checked against [low, high] m."""
        names = {**self.parameters, **(extra or {})}
        value = self._number(self._required(table, key, where), f"{where}.{key}", names) * self.length_factor
        return self._check(value, f"{where}.{key}", low, high, "m", low_inclusive)

    def angle(self, value: Any, where: str, *, low: float = -math.pi, high: float = math.pi) -> float:
        return self._check(self._number(value, where, self.parameters) * self.angle_factor, where, low, high, "rad")

    def plain(self, table: Mapping[str, Any], key: str, where: str, *, low: float, high: float, unit: str,
              low_inclusive: bool = True) -> float:
        """A number in SI (kg, N, N·s/m, kg·m², -), not converted."""
        value = self._number(self._required(table, key, where), f"{where}.{key}", self.parameters)
        return self._check(value, f"{where}.{key}", low, high, unit, low_inclusive)

    def _check(self, value: float, where: str, low: float, high: float, unit: str, low_inclusive: bool = True) -> float:
        try:
            return check_range(low=low, high=high, unit=unit, low_inclusive=low_inclusive, **{where: value})
        except ValueError as error:
            raise ValueError(f"{self.source}: {error} (in SI; the deck's values are converted from its units)") from error

    # ------------------------------------------------------------ parts
    def deck(self) -> GearDeck:
        materials = self._materials()
        members = {role: self._member(role, materials) for role in _ROLES}
        fwd_path, rear_path = members["fwd"].path(), members["rear"].path()
        fwd_end, rear_end = float(fwd_path.points[-1, 0]), float(rear_path.points[-1, 0])
        if abs(fwd_end - rear_end) > END_TOLERANCE:
            raise ValueError(
                f"{self.source}: the members end on skids at different treads: fwd at y = ±{fwd_end * 1e3:.2f} mm, rear "
                f"at y = ±{rear_end * 1e3:.2f} mm; straight skids need the same tread (within {END_TOLERANCE * 1e3:g} mm)."
            )
        skids = self._table("skids", allowed=("outer_diameter", "inner_diameter", "length", "x", "material"))
        skid_outer = self.length(skids, "outer_diameter", "skids", low=0.0, high=1.0, low_inclusive=False)
        skid_inner = self.length(skids, "inner_diameter", "skids", low=0.0, high=skid_outer, low_inclusive=False)
        self._wall("skids", skid_outer, skid_inner)
        skid_length = self.length(skids, "length", "skids", low=0.0, high=20.0, low_inclusive=False)
        skid_x = self.length(skids, "x", "skids", low=-10.0, high=10.0)
        skid_material = self._material_named(self._required(skids, "material", "skids"), "skids.material", materials)
        damper = self.data.get("dampers")
        has_dampers = damper is not None
        if has_dampers:
            damper = self._table("dampers", allowed=("at", "length", "rate", "cutoff_force"))
            half = float(rear_path.arc_length[-1])
            damper_at = self.length(damper, "at", "dampers", low=0.0, high=half, low_inclusive=False,
                                    extra={"S": half / self.length_factor})
            damper_length = self.length(damper, "length", "dampers", low=0.0, high=5.0, low_inclusive=False)
            rate = self.plain(damper, "rate", "dampers", low=0.0, high=PARAMETER_TABLE["damper_rate"].high, unit="N·s/m")
            cutoff = self.plain(damper, "cutoff_force", "dampers", low=0.0,
                                high=PARAMETER_TABLE["damper_cutoff_force"].high, unit="N")
        else:
            damper_at, damper_length, rate, cutoff = 0.0, 0.0, 0.0, 0.0
        fuselage = self._table("fuselage", allowed=("mass", "cg_x", "cg_height", "inertia", "belly"))
        mass = self.plain(fuselage, "mass", "fuselage", low=PARAMETER_TABLE["mass"].low,
                          high=PARAMETER_TABLE["mass"].high, unit="kg")
        cg_x = self.length(fuselage, "cg_x", "fuselage", low=-10.0, high=10.0)
        cg_height = self.length(fuselage, "cg_height", "fuselage", low=0.0, high=PARAMETER_TABLE["cg_height"].high)
        inertia = self._required(fuselage, "inertia", "fuselage")
        if not isinstance(inertia, list) or len(inertia) != 3:
            raise ValueError(f"{self.source}: fuselage.inertia must be [I_xx, I_yy, I_zz] about the CG in kg·m²; "
                             f"got {inertia!r}.")
        inertias = [self._check(self._number(v, f"fuselage.inertia[{k}]", self.parameters), f"fuselage.inertia[{k}]",
                                PARAMETER_TABLE["inertia_xx"].low, PARAMETER_TABLE["inertia_xx"].high, "kg·m²")
                    for k, v in enumerate(inertia)]
        belly = self._table("belly", "fuselage", fuselage, allowed=("offset", "half_length", "half_width"))
        structure = self._table("structure", allowed=("damping_ratio",))
        zeta = self.plain(structure, "damping_ratio", "structure", low=0.0,
                          high=PARAMETER_TABLE["structural_damping_ratio"].high, unit="")
        for role in _ROLES:
            end_x = members[role].x + (members[role].centre_height) * math.sin(members[role].inclination)
            back, front = skid_x - 0.5 * skid_length, skid_x + 0.5 * skid_length
            if not back < end_x < front:
                raise ValueError(
                    f"{self.source}: {role} meets the skids at x = {end_x:.4g} m, off them (skids.x ± skids.length/2 = "
                    f"[{back:.4g}, {front:.4g}] m): check {role}.x, {role}.inclination, skids.x and skids.length."
                )
        if members["fwd"].x <= members["rear"].x:
            raise ValueError(f"{self.source}: fwd.x = {members['fwd'].x:.6g} m must be ahead of rear.x = "
                             f"{members['rear'].x:.6g} m.")
        return GearDeck(
            name=str(self._required(self.data, "name", "deck")),
            fwd=members["fwd"], rear=members["rear"],
            skid_outer_diameter=skid_outer, skid_inner_diameter=skid_inner, skid_length=skid_length, skid_x=skid_x,
            skid_material_properties=skid_material,
            has_dampers=has_dampers, damper_half_span=damper_at, damper_length=damper_length,
            damper_rate=rate, damper_cutoff_force=cutoff,
            mass=mass, cg_x=cg_x, cg_height=cg_height,
            inertia_xx=inertias[0], inertia_yy=inertias[1], inertia_zz=inertias[2],
            belly_offset=self.length(belly, "offset", "fuselage.belly", low=-5.0, high=5.0),
            belly_half_length=self.length(belly, "half_length", "fuselage.belly", low=0.0, high=10.0, low_inclusive=False),
            belly_half_width=self.length(belly, "half_width", "fuselage.belly", low=0.0, high=5.0, low_inclusive=False),
            structural_damping_ratio=zeta,
            parameters=dict(self.parameters), parameter_bounds=dict(self.bounds),
            source=json.loads(json.dumps(self.data)),
        )

    def _wall(self, where: str, outer: float, inner: float) -> None:
        wall = 0.5 * (outer - inner)
        if wall < MIN_WALL_THICKNESS:
            raise ValueError(f"{self.source}: {where}: outer diameter {outer * 1e3:.4g} mm and inner diameter "
                             f"{inner * 1e3:.4g} mm leave a wall of {wall * 1e3:.3g} mm, below the manufacturing minimum "
                             f"{MIN_WALL_THICKNESS * 1e3:.3g} mm.")

    def _materials(self) -> dict[str, Material]:
        raw = self.data.get("materials", {})
        if not isinstance(raw, Mapping):
            raise ValueError(f"{self.source}: [materials] must be a table of named materials.")
        out = {}
        for name, entry in raw.items():
            where = f"materials.{name}"
            if not isinstance(entry, Mapping):
                raise ValueError(f"{self.source}: {where} must be a table of properties.")
            unknown = sorted(set(entry) - set(_MATERIAL_KEYS))
            if unknown:
                raise ValueError(f"{self.source}: {where} has unknown keys {unknown}; valid keys are "
                                 f"{', '.join(_MATERIAL_KEYS)}.")
            if self.stress_factor is None:
                raise ValueError(f"{self.source}: {where} gives stresses: say their unit with stress_unit = "
                                 f"{' | '.join(repr(u) for u in STRESS_UNITS)} at the top of the deck.")
            number = lambda key: self._number(self._required(entry, key, where), f"{where}.{key}", self.parameters)  # noqa: E731
            try:
                if "table_strain" in entry or "table_stress" in entry:
                    strain = [self._number(v, f"{where}.table_strain[{k}]", self.parameters)
                              for k, v in enumerate(self._required(entry, "table_strain", where))]
                    stress = [self._number(v, f"{where}.table_stress[{k}]", self.parameters) * self.stress_factor
                              for k, v in enumerate(self._required(entry, "table_stress", where))]
                    clash = sorted(set(entry) & {"youngs_modulus", "yield_stress", "ultimate_stress", "ramberg_osgood_n",
                                                 "failure_strain"})
                    clash += ["stress_beyond_ultimate"] if "stress_beyond_ultimate" in entry else []
                    if clash:
                        raise ValueError(f"{where}: a tabulated curve defines {', '.join(clash)} itself; remove them.")
                    material = Material.from_table(
                        name, strain, stress, poisson_ratio=number("poisson_ratio"), density=number("density"),
                        basis=str(entry.get("basis", "test data")), source=str(entry.get("source", self.source)))
                else:
                    optional = {k: number(k) for k in ("ramberg_osgood_n", "failure_strain") if k in entry}
                    material = Material.ramberg_osgood(
                        name,
                        youngs_modulus=number("youngs_modulus") * self.stress_factor,
                        poisson_ratio=number("poisson_ratio"),
                        density=number("density"),
                        yield_stress=number("yield_stress") * self.stress_factor,
                        ultimate_stress=number("ultimate_stress") * self.stress_factor,
                        basis=str(entry.get("basis", "")), source=str(entry.get("source", self.source)),
                        stress_beyond_ultimate=str(entry.get("stress_beyond_ultimate", "cap")),
                        **optional,
                    )
            except (TypeError, ValueError) as error:
                text = str(error)
                raise type(error)(f"{self.source}: {text if text.startswith(where) else f'{where}: {text}'}") from error
            out[name] = material
        return out

    def _material_named(self, name: Any, where: str, materials: Mapping[str, Material]) -> Material:
        from mjgear.structure.library import get_material, material_names

        if not isinstance(name, str):
            raise ValueError(f"{self.source}: {where} must name a material; got {name!r}.")
        if name in materials:
            return materials[name]
        try:
            return get_material(name)
        except ValueError:
            raise ValueError(f"{self.source}: {where} = {name!r} is neither in the deck's [materials] "
                             f"({', '.join(materials) or 'none'}) nor in the library ({', '.join(material_names())}).") from None

    def _member(self, role: str, materials: Mapping[str, Material]) -> MemberDeck:
        table = self._table(role, allowed=_MEMBER_KEYS)
        x = self.length(table, "x", role, low=-10.0, high=10.0)
        inclination = self.angle(self._required(table, "inclination", role), f"{role}.inclination",
                                 low=PARAMETER_TABLE["fwd_inclination"].low, high=PARAMETER_TABLE["fwd_inclination"].high)
        centre_height, pieces = self._axis(role, self._table("axis", role, table))
        member = MemberDeck(role=role, x=x, inclination=inclination, pieces=pieces, centre_height=centre_height,
                            diameter_arc_length=(0.0, 1.0), diameter_values=(1.0, 1.0), inner_diameter=0.0, sleeves=(),
                            material=self._material_named(self._required(table, "material", role), f"{role}.material",
                                                          materials),
                            attachment="pinned", attachment_arc_length=0.0)
        path = member.path()
        half = float(path.arc_length[-1])
        end_height = float(path.points[-1, 1])
        low_point = int(np.argmin(path.points[:, 1]))
        if path.points[low_point, 1] < -END_TOLERANCE:
            raise ValueError(f"{self.source}: {role}.axis dips {-path.points[low_point, 1] * 1e3:.1f} mm below the skid "
                             f"axis at s = {path.arc_length[low_point] * 1e3:.0f} mm: a member must stay above its skid.")
        if path.points[:, 0].min() < -1e-9:
            raise ValueError(f"{self.source}: {role}.axis crosses the plane of symmetry (outboard < 0): the half member "
                             "runs from the centre outboard to its skid.")
        if abs(end_height) > END_TOLERANCE:
            raise ValueError(
                f"{self.source}: {role}.axis ends {end_height * 1e3:+.2f} mm from the skid axis (z = 0); a member must end "
                f"on its skid (within {END_TOLERANCE * 1e3:g} mm)."
            )
        along = {"S": half / self.length_factor}
        knots_s, knots_d = self._diameters(role, table, half, along)
        inner = self.length(table, "inner_diameter", role, low=0.0, high=min(knots_d), low_inclusive=False)
        for s, d in zip(knots_s, knots_d):
            self._wall(f"{role}.outer_diameter at s = {s * 1e3:.1f} mm", d, inner)
        sleeves = []
        for k, entry in enumerate(self._list(table, "sleeves", role, required=False)):
            where = f"{role}.sleeves[{k}]"
            if not isinstance(entry, Mapping) or sorted(entry) != ["end", "start", "thickness"]:
                raise ValueError(f"{self.source}: {where} must be {{ start = ..., end = ..., thickness = ... }}; "
                                 f"got {entry!r}.")
            start = self.length(entry, "start", where, low=0.0, high=half, extra=along)
            end = self.length(entry, "end", where, low=start, high=half * (1 + 1e-12), low_inclusive=False, extra=along)
            thickness = self.length(entry, "thickness", where, low=0.0, high=0.05, low_inclusive=False)
            sleeves.append((start, min(end, half), thickness))
        attachment = self._table("attachment", role, table, allowed=("kind", "at"))
        kind = self._choice("kind", ATTACHMENT_KINDS, attachment, f"{role}.attachment")
        if role == "fwd":
            # on the centre span, before the first bend: the attachment slides along the span
            first = member.pieces[0]
            span = first[1] if first[0] == "straight" else 0.0
            if span <= 0.0:
                raise ValueError(f"{self.source}: fwd.axis starts with a bend: the forward attachments need a straight "
                                 "centre span to slide along.")
            at = self.length(attachment, "at", "fwd.attachment", low=0.0, high=span, low_inclusive=False, extra=along)
        else:
            at = self.length(attachment, "at", "rear.attachment", low=0.0, high=0.0)
            if kind == "pinned_axially_free":
                raise ValueError(f"{self.source}: rear.attachment.kind = 'pinned_axially_free': the rear member hangs "
                                 "from one pin at its centre, which has no span to slide along; use 'pinned' or 'clamped'.")
        return dataclasses.replace(member, diameter_arc_length=tuple(knots_s), diameter_values=tuple(knots_d),
                                   inner_diameter=inner, sleeves=tuple(sleeves), attachment=kind,
                                   attachment_arc_length=at)

    def _list(self, table: Mapping[str, Any], key: str, where: str, *, required: bool = True) -> list[Any]:
        if key not in table and not required:
            return []
        value = self._required(table, key, where)
        if not isinstance(value, list):
            raise ValueError(f"{self.source}: {where}.{key} must be a list; got {value!r}.")
        return value

    def _diameters(self, role: str, table: Mapping[str, Any], half: float,
                   along: Mapping[str, float]) -> tuple[list[float], list[float]]:
        raw = self._required(table, "outer_diameter", role)
        where = f"{role}.outer_diameter"
        names = {**self.parameters, **along}
        if not isinstance(raw, list):
            d = self._number(raw, where, names) * self.length_factor
            self._check(d, where, 0.0, 1.0, "m", low_inclusive=False)
            return [0.0, half], [d, d]
        knots_s, knots_d = [], []
        for k, pair in enumerate(raw):
            if not isinstance(pair, list) or len(pair) != 2:
                raise ValueError(f"{self.source}: {where}[{k}] must be [arc length, diameter]; got {pair!r}.")
            knots_s.append(self._number(pair[0], f"{where}[{k}][0]", names) * self.length_factor)
            d = self._number(pair[1], f"{where}[{k}][1]", names) * self.length_factor
            knots_d.append(self._check(d, f"{where}[{k}][1]", 0.0, 1.0, "m", low_inclusive=False))
        if len(knots_s) < 2:
            raise ValueError(f"{self.source}: {where} needs at least two knots [[0, D0], ..., [\"S\", Dn]].")
        if any(b <= a for a, b in zip(knots_s, knots_s[1:])):
            raise ValueError(f"{self.source}: {where}: the knots' arc lengths must increase; got "
                             f"{[round(s / self.length_factor, 6) for s in knots_s]}.")
        if abs(knots_s[0]) > 1e-9 or abs(knots_s[-1] - half) > 1e-6 * half:
            raise ValueError(f"{self.source}: {where} must span the half member, from s = 0 to s = S = "
                             f"{half / self.length_factor:.6g} (its knots run from {knots_s[0] / self.length_factor:.6g} "
                             f"to {knots_s[-1] / self.length_factor:.6g}); write the last one as \"S\".")
        knots_s[0], knots_s[-1] = 0.0, half
        return knots_s, knots_d

    def _axis(self, role: str, axis: Mapping[str, Any]) -> tuple[float, tuple[tuple[str, float, float], ...]]:
        where = f"{role}.axis"
        if "points" in axis:
            unknown = sorted(set(axis) - {"points", "bend_radii"})
            if unknown:
                raise ValueError(f"{self.source}: {where} has unknown keys {unknown}; with points give bend_radii.")
            return self._axis_from_points(where, axis)
        unknown = sorted(set(axis) - {"centre_height", "pieces"})
        if unknown:
            raise ValueError(f"{self.source}: {where} has unknown keys {unknown}; give points (and bend_radii), or "
                             "centre_height and pieces.")
        height = self.length(axis, "centre_height", where, low=0.0, high=5.0, low_inclusive=False)
        pieces: list[tuple[str, float, float]] = []
        z, heading = height, 0.0
        raw = self._list(axis, "pieces", where)
        if not raw:
            raise ValueError(f"{self.source}: {where}.pieces is empty.")
        for k, entry in enumerate(raw):
            label = f"{where}.pieces[{k}]"
            if not isinstance(entry, Mapping) or set(entry) not in ({"straight"}, {"arc", "turn"}):
                raise ValueError(f"{self.source}: {label} must be {{ straight = L }} or {{ arc = R, turn = θ }}; "
                                 f"got {entry!r}.")
            if "straight" in entry:
                if entry["straight"] == "to_skid":
                    if k != len(raw) - 1 or math.sin(heading) >= -1e-9:
                        raise ValueError(f"{self.source}: {label}: 'to_skid' must be the last piece and head down.")
                    length = -z / math.sin(heading)
                else:
                    length = self.length(entry, "straight", label, low=0.0, high=10.0, low_inclusive=False)
                pieces.append(("straight", length, 0.0))
                z += length * math.sin(heading)
            else:
                radius = self.length(entry, "arc", label, low=0.0, high=10.0, low_inclusive=False)
                turn = self.angle(entry["turn"], f"{label}.turn", low=-math.pi, high=math.pi)
                if turn == 0.0:
                    raise ValueError(f"{self.source}: {label}.turn must not be 0 (use a straight).")
                pieces.append(("arc", radius, turn))
                sign = math.copysign(1.0, turn)
                z += sign * radius * (math.cos(heading) - math.cos(heading + turn))
                heading += turn
        return height, tuple(pieces)

    def _axis_from_points(self, where: str, axis: Mapping[str, Any]) -> tuple[float, tuple[tuple[str, float, float], ...]]:
        raw = self._list(axis, "points", where)
        if len(raw) < 2:
            raise ValueError(f"{self.source}: {where}.points needs at least two points [[0, h], ..., [tread/2, 0]].")
        points = []
        for k, p in enumerate(raw):
            if not isinstance(p, list) or len(p) != 2:
                raise ValueError(f"{self.source}: {where}.points[{k}] must be [outboard, height]; got {p!r}.")
            points.append([self._number(v, f"{where}.points[{k}][{j}]", self.parameters) * self.length_factor
                           for j, v in enumerate(p)])
        pts = np.array(points)
        radii_raw = self._list(axis, "bend_radii", where, required=len(pts) > 2)
        if len(radii_raw) != len(pts) - 2:
            raise ValueError(f"{self.source}: {where}.bend_radii needs one radius per inner point ({len(pts) - 2}); "
                             f"got {len(radii_raw)}.")
        radii = [self._check(self._number(r, f"{where}.bend_radii[{k}]", self.parameters) * self.length_factor,
                             f"{where}.bend_radii[{k}]", 0.0, 10.0, "m", low_inclusive=False)
                 for k, r in enumerate(radii_raw)]
        if abs(pts[0, 0]) > 1e-9:
            raise ValueError(f"{self.source}: {where}.points[0] must be the member's centre, at outboard 0; got "
                             f"{pts[0, 0] / self.length_factor:.6g}.")
        self._check(float(pts[0, 1]), f"{where}.points[0][1]", 0.0, 5.0, "m", low_inclusive=False)
        segments = np.diff(pts, axis=0)
        lengths = np.linalg.norm(segments, axis=1)
        if np.any(lengths <= 0.0):
            raise ValueError(f"{self.source}: {where}.points has repeated points.")
        if abs(segments[0, 1]) > 1e-9 * lengths[0] or segments[0, 0] <= 0.0:
            raise ValueError(f"{self.source}: {where}: the first segment must run outboard and level (the two halves "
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
                    f"{self.source}: {where}: the bends at points[{k}] and points[{k + 1}] do not fit on the "
                    f"{length / self.length_factor:.6g} long segment between them (they need "
                    f"{(before + after) / self.length_factor:.6g}); reduce bend_radii."
                )
            pieces.append(("straight", max(straight, 0.0), 0.0))
            if k < len(turns) and turns[k] != 0.0:
                pieces.append(("arc", radii[k], turns[k]))
        return float(pts[0, 1]), tuple(pieces)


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

