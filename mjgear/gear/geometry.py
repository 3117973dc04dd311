"""Tube members and their discretization into lumped segments and hinges.

A :class:`TubeMember` is a planar axis (straights and arcs, or any polyline),
an outer diameter along the arc length, an inner diameter, optional sleeves and
a material. The same builder makes the cross members, the skids and any
standalone member used in tests (a cantilever, an arch).

Discretization (physics-references.md, "Hinge-chain beams"): the member is cut
into N elements; each element's bending flexibility is lumped in a hinge at its
midpoint with stiffness EI/l from the section there, and rigid bodies span from
hinge to hinge (half elements at the ends). The tip deflection of a cantilever
then errs by −1/(4N²). Each body carries the mass and the rotational inertia of
its piece of hollow tube, computed here and given to MuJoCo explicitly.

This module is pure geometry and physics: no MuJoCo, no files.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from mjgear._validation import check_array, check_choice, check_integer, check_range
# re-exported for the flat package's old path mjgear.geometry (mjgear._moved), for one release
from mjgear.gear.axis import PlanarPath, cross_member_axis, planar_path  # noqa: F401
from mjgear.gear.deck import GearDeck, MemberDeck
from mjgear.gear.design import GearDesign
from mjgear.structure.materials import Material
from mjgear.structure.section import TubeSection, bend_flexibility_factor, gauss_legendre

FloatArray = npt.NDArray[np.float64]

DEFAULT_ELEMENT_LENGTH = 0.12
"""Target element length of cross members and standalone members [m]: 7 elements on a
0.8 m cantilever (elastic tip error −1/(4N²) = −0.5 %), ~11 on a gear's half member. The
cost of MuJoCo's Newton solver grows with the cube of the degrees of freedom."""
DEFAULT_SKID_ELEMENT_LENGTH = 0.80
"""Target element length of the skids [m]: they bend little and mostly elastically.
Measured on the reference drop against 0.40 m: load factor +0.2 %, deflections −0.3 %,
max strain −0.8 % (the max strain is in the cross members), 37 % less time."""

MIN_EDGE_GAP = 1.0e-3
"""Sleeve ends and features closer than this to a member end are not element edges [m]
(a vanishing sleeve must not leave a sliver element)."""
_BODY_QUADRATURE = 24  # samples per body for mass and inertia


@dataclass(frozen=True)
class ModelSettings:
    """How a design becomes a model (numerical choices, not design parameters).

    Parameters
    ----------
    element_length : float
        Target element length [m]; elements are shortened to fit between features.
    skid_element_length : float
        Target element length of the skid tubes [m].
    bend_flexibility : bool
        Apply the ASME B31.3 flexibility factor to the elastic stiffness of hinges in
        bends (docs/design.md §3); False gives plain beam theory.
    moment_curvature_method : {"fiber", "cozzone"}
        How hinge backbones are computed.
    n_curve_points : int
        Samples per moment–curvature curve.
    refine_factor : int
        The two elements on either side of a step change of section (sleeve ends) are
        this many times shorter; away from the step the sizes double back to
        ``element_length`` (:func:`graded_sizes`). The plastic hinge that forms where a
        sleeve ends needs it: without it the recovered peak strain of the reference drop
        moved by 3 % when the elements were halved.
    subdivision : int
        Every element of the layout is split into this many equal ones (cross members and
        skids): a refinement that nests the coarser mesh, as a mesh study needs
        (:func:`mjgear.convergence`); 1 is the layout itself.
    friction_model : {"bristle", "mujoco"}
        Ground friction: the control callback's elastic–plastic Coulomb law
        (:mod:`mjgear.simulation.friction`, smooth in the design), or MuJoCo's contact friction
        (elliptic cone with noslip in pushovers, the drop's cone otherwise).
    cone : {"pyramidal", "elliptic"} or None
        MuJoCo's friction cone of drop models (None: ``mjgear.model.mjcf.DROP_CONE``); it
        matters for MuJoCo's friction only, but sets the solver's problem either way.
    friction_point : {"contact", "axis"}
        Where the friction law's force acts: where the skid (or a rig's shoe) touches the
        ground, one tube radius below its axis (default: the moment it puts on the tube is
        the real one), or at the tube's axis, as simple beam models do.
    solver : {"auto", "Newton", "PGS"}
        MuJoCo's constraint solver of drop models: ``auto`` takes Newton up to
        ``mjgear.model.mjcf.NEWTON_MAX_DOFS`` degrees of freedom and PGS above (refined meshes;
        :func:`mjgear.model.mjcf.constraint_solver`). Pushover models always run Newton (PGS
        loses their elliptic-cone friction).
    plastic_zone : {"gradient", "midpoint"}
        How a hinge lumps its element's plastic rotation: Simpson's rule over the element's
        end and midpoint sections with the moment gradient (:mod:`mjgear.structure.plastic_zone`),
        or the midpoint section alone.
    """

    element_length: float = DEFAULT_ELEMENT_LENGTH
    skid_element_length: float = DEFAULT_SKID_ELEMENT_LENGTH
    bend_flexibility: bool = True
    moment_curvature_method: str = "fiber"
    n_curve_points: int = 401
    refine_factor: int = 4
    subdivision: int = 1
    friction_model: str = "bristle"
    cone: str | None = None
    friction_point: str = "contact"
    solver: str = "auto"
    plastic_zone: str = "gradient"

    def __post_init__(self) -> None:
        why = "each element is a body nested in the last; MuJoCo's XML reader takes about 500 levels"
        check_range(element_length=self.element_length, low=0.01, high=1.0, unit="m", why=why)
        check_range(skid_element_length=self.skid_element_length, low=0.01, high=2.0, unit="m", why=why)
        check_integer(n_curve_points=self.n_curve_points, low=11, high=20001)
        check_integer(refine_factor=self.refine_factor, low=1, high=8)
        check_integer(subdivision=self.subdivision, low=1, high=8)
        if self.element_length / self.subdivision < 0.01:
            raise ValueError(f"element_length / subdivision = {self.element_length:g} / {self.subdivision} m must be at "
                             f"least 0.01 m ({why}).")
        check_choice(("bristle", "mujoco"), friction_model=self.friction_model)
        if self.cone is not None:
            check_choice(("pyramidal", "elliptic"), cone=self.cone)
        check_choice(("contact", "axis"), friction_point=self.friction_point)
        check_choice(("auto", "Newton", "PGS"), solver=self.solver)
        check_choice(("gradient", "midpoint"), plastic_zone=self.plastic_zone)
        if self.moment_curvature_method not in ("fiber", "cozzone"):
            raise ValueError(
                f"moment_curvature_method must be one of 'fiber', 'cozzone'; got {self.moment_curvature_method!r}."
            )


# --------------------------------------------------------------------------- members
@dataclass(frozen=True, eq=False)
class TubeMember:
    """A tube along a planar axis.

    Attributes
    ----------
    name : str
        Used to name bodies and joints.
    points : ndarray, shape (n, 3)
        Axis polyline in the world frame [m].
    arc_length : ndarray, shape (n,)
        Arc length at each point [m], from 0.
    plane_normal : ndarray, shape (3,)
        Unit normal of the member plane: the axis of in-plane bending.
    diameter_arc_length, diameter_values : ndarray
        Knots of the piecewise-linear outer diameter D(s) [m].
    inner_diameter : float
        Inner diameter [m].
    material : Material
    sleeves : tuple of (s_start, s_end, thickness)
        Bonded reinforcing sleeves [m].
    bends : tuple of (s_start, s_end, radius)
        Bent portions with their axis radius [m] (for the flexibility factor).
    features : tuple of float
        Arc lengths where element edges must fall (section knots, sleeve ends,
        bend ends, attachment points) [m].
    """

    name: str
    points: FloatArray = field(repr=False)
    arc_length: FloatArray = field(repr=False)
    plane_normal: FloatArray = field(repr=False)
    diameter_arc_length: FloatArray = field(repr=False)
    diameter_values: FloatArray = field(repr=False)
    inner_diameter: float
    material: Material = field(repr=False)
    sleeves: tuple[tuple[float, float, float], ...] = ()
    bends: tuple[tuple[float, float, float], ...] = ()
    features: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        points = np.asarray(self.points, dtype=float)
        if points.ndim != 2 or points.shape[1] != 3 or points.shape[0] < 2:
            raise ValueError(f"points must have shape (n >= 2, 3); got {points.shape}.")
        if np.any(np.diff(self.arc_length) <= 0.0):
            raise ValueError("the member axis has repeated points (zero-length pieces).")
        smallest = float(np.min(self.diameter_values))
        check_range(inner_diameter=self.inner_diameter, low=0.0, high=smallest, high_inclusive=False, unit="m")

    # ------------------------------------------------------------------ constructors
    @classmethod
    def straight(
        cls,
        length: float,
        outer_diameter: float,
        inner_diameter: float,
        material: Material,
        *,
        name: str = "member",
        start: Sequence[float] = (0.0, 0.0, 0.0),
        direction: Sequence[float] = (1.0, 0.0, 0.0),
        plane_normal: Sequence[float] = (0.0, 1.0, 0.0),
    ) -> TubeMember:
        """A straight tube of constant section [m], by default along +x in the x–z plane."""
        length = check_range(length=length, low=0.0, low_inclusive=False, high=100.0, unit="m")
        check_range(outer_diameter=outer_diameter, low=0.0, low_inclusive=False, high=1.0, unit="m")
        d = _unit(direction, "direction")
        n = _unit(plane_normal, "plane_normal")
        if abs(float(d @ n)) > 1e-9:
            raise ValueError("plane_normal must be perpendicular to direction.")
        p0 = np.asarray(start, dtype=float)
        return cls(
            name=name,
            points=np.array([p0, p0 + length * d]),
            arc_length=np.array([0.0, length]),
            plane_normal=n,
            diameter_arc_length=np.array([0.0, length]),
            diameter_values=np.array([outer_diameter, outer_diameter], dtype=float),
            inner_diameter=float(inner_diameter),
            material=material,
        )

    @classmethod
    def from_points(
        cls,
        points: npt.ArrayLike,
        outer_diameters: float | npt.ArrayLike,
        inner_diameter: float,
        material: Material,
        *,
        name: str = "member",
        bends: Sequence[tuple[float, float, float]] = (),
        sleeves: Sequence[tuple[float, float, float]] = (),
        features: Sequence[float] = (),
    ) -> TubeMember:
        """A tube along any planar polyline.

        Parameters
        ----------
        points : array_like, shape (n, 2) or (n, 3)
            Axis points [m]. 2-D points (u, v) are placed in the x–z plane (x = u, z = v).
        outer_diameters : float or array_like, shape (n,)
            Outer diameter, constant or at each point (linear between) [m].
        inner_diameter : float
            Inner diameter [m].
        material : Material
        bends, sleeves : sequences of (s_start, s_end, radius or thickness)
            Optional bent portions (flexibility factor) and sleeves [m].
        """
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] not in (2, 3) or pts.shape[0] < 2:
            raise ValueError(f"points must have shape (n >= 2, 2 or 3); got {pts.shape}.")
        if pts.shape[1] == 2:
            pts = np.column_stack([pts[:, 0], np.zeros(len(pts)), pts[:, 1]])
        check_array(points=pts, low=-100.0, high=100.0, unit="m")
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
        normal = _plane_normal(pts)
        diameters = np.broadcast_to(np.asarray(outer_diameters, dtype=float), (len(pts),)).copy()
        check_array(outer_diameters=diameters, low=0.0, low_inclusive=False, high=1.0, unit="m")
        return cls(
            name=name,
            points=pts,
            arc_length=s,
            plane_normal=normal,
            diameter_arc_length=s,
            diameter_values=diameters,
            inner_diameter=float(inner_diameter),
            material=material,
            sleeves=tuple(sleeves),
            bends=tuple(bends),
            features=tuple(features),
        )

    # ------------------------------------------------------------------ queries
    @property
    def length(self) -> float:
        """Arc length of the axis [m]."""
        return float(self.arc_length[-1])

    @property
    def section_steps(self) -> list[float]:
        """Arc lengths of the steps of section (sleeve ends) inside the member [m], sorted;
        ends closer than MIN_EDGE_GAP to a member end are not steps."""
        length = self.length
        return sorted({float(e) for a, b, _ in self.sleeves for e in (a, b) if MIN_EDGE_GAP < e < length - MIN_EDGE_GAP})

    @property
    def inner_features(self) -> list[float]:
        """``features`` inside the member (farther than MIN_EDGE_GAP from its ends) [m]."""
        length = self.length
        return [float(x) for x in self.features if MIN_EDGE_GAP < x < length - MIN_EDGE_GAP]

    def point_at(self, s: npt.ArrayLike) -> FloatArray:
        """Axis points at arc lengths s [m], shape (..., 3)."""
        s = np.asarray(s, dtype=float)
        return np.stack([np.interp(s, self.arc_length, self.points[:, k]) for k in range(3)], axis=-1)

    def tangent_at(self, s: npt.ArrayLike) -> FloatArray:
        """Unit tangents at arc lengths s, shape (..., 3) (of the polyline piece there)."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        index = np.clip(np.searchsorted(self.arc_length, s, side="right") - 1, 0, len(self.arc_length) - 2)
        piece = self.points[index + 1] - self.points[index]
        return piece / np.linalg.norm(piece, axis=-1, keepdims=True)

    def outer_diameter_at(self, s: npt.ArrayLike) -> FloatArray:
        """Outer diameter of the tube itself (no sleeve) at s [m]."""
        return np.interp(s, self.diameter_arc_length, self.diameter_values)

    def sleeve_thickness_at(self, s: float) -> float:
        """Sleeve thickness at s [m] (0 outside sleeves)."""
        return float(sum(t for a, b, t in self.sleeves if a <= s <= b))

    def section_at(self, s: float) -> TubeSection:
        """The tube section at arc length s [m]."""
        return TubeSection(float(self.outer_diameter_at(s)), self.inner_diameter, self.sleeve_thickness_at(s))

    def bend_radius_at(self, s: float) -> float | None:
        """Axis radius of the bend that contains s [m], or None on a straight."""
        for a, b, radius in self.bends:
            if a <= s <= b:
                return radius
        return None


def _unit(vector: Sequence[float], name: str) -> FloatArray:
    v = np.asarray(vector, dtype=float)
    norm = float(np.linalg.norm(v))
    if v.shape != (3,) or not math.isfinite(norm) or norm == 0.0:
        raise ValueError(f"{name} must be a non-zero 3-vector; got {vector!r}.")
    return v / norm


def _plane_normal(points: FloatArray) -> FloatArray:
    """Unit normal of the plane of a polyline (y for a straight line in x–z)."""
    centred = points - points.mean(axis=0)
    _, singular, vt = np.linalg.svd(centred)
    if singular.size < 2 or singular[1] <= 1e-9 * max(singular[0], 1e-300):
        direction = centred[-1] - centred[0]
        direction /= np.linalg.norm(direction)
        guess = np.array([0.0, 1.0, 0.0]) if abs(direction[1]) < 0.9 else np.array([0.0, 0.0, 1.0])
        normal = guess - (guess @ direction) * direction
        return normal / np.linalg.norm(normal)
    if singular.size > 2 and singular[2] > 1e-6 * singular[0]:
        raise ValueError("points must lie in one plane.")
    normal = vt[2]
    # a deterministic orientation: the largest component positive
    return normal * math.copysign(1.0, normal[np.argmax(np.abs(normal))])


# --------------------------------------------------------------------------- discretization
@dataclass(frozen=True, eq=False)
class MemberDiscretization:
    """A member cut into N elements (N hinges) and N + 1 rigid bodies.

    Element k spans ``[element_edges[k], element_edges[k+1]]``; its hinge sits at
    its midpoint ``hinge_arc_length[k]``. Body j spans ``[cuts[j], cuts[j+1]]``
    with ``cuts = [0, hinge_arc_length..., L]``: hinge k joins bodies k and k+1.

    Attributes
    ----------
    member : TubeMember
    element_edges : ndarray, shape (N + 1,)
    hinge_arc_length, element_length : ndarray, shape (N,)
        [m]
    hinge_points, hinge_tangents : ndarray, shape (N, 3)
        Hinge positions [m] and unit axis tangents there.
    hinge_sections : tuple of TubeSection
    flexibility_factor : ndarray, shape (N,)
        k >= 1 (1 outside bends or when bend flexibility is off).
    cuts : ndarray, shape (N + 2,)
        Body boundaries [m].
    body_mass : ndarray, shape (N + 1,)
        [kg]
    body_com : ndarray, shape (N + 1, 3)
        Centre of mass [m].
    body_inertia : ndarray, shape (N + 1, 3, 3)
        Inertia tensor about the centre of mass, world axes [kg·m²].
    """

    member: TubeMember = field(repr=False)
    element_edges: FloatArray = field(repr=False)
    hinge_arc_length: FloatArray = field(repr=False)
    element_length: FloatArray = field(repr=False)
    hinge_points: FloatArray = field(repr=False)
    hinge_tangents: FloatArray = field(repr=False)
    hinge_sections: tuple[TubeSection, ...] = field(repr=False)
    flexibility_factor: FloatArray = field(repr=False)
    cuts: FloatArray = field(repr=False)
    body_mass: FloatArray = field(repr=False)
    body_com: FloatArray = field(repr=False)
    body_inertia: FloatArray = field(repr=False)

    @property
    def n_hinges(self) -> int:
        """Number of hinges N."""
        return int(self.hinge_arc_length.size)

    @property
    def n_bodies(self) -> int:
        """Number of bodies N + 1."""
        return int(self.body_mass.size)

    def edge_at(self, s: float) -> float:
        """The element edge that stands for the point s [m]: the nearest edge, within MIN_EDGE_GAP
        (hard edges closer than that were merged, :func:`element_edges`); s itself if none is."""
        k = int(np.argmin(np.abs(self.element_edges - s)))
        return float(self.element_edges[k]) if abs(float(self.element_edges[k]) - s) < MIN_EDGE_GAP else float(s)

    def body_index_at(self, s: float) -> int:
        """Index of the body that contains arc length s."""
        return int(np.clip(np.searchsorted(self.cuts, s, side="right") - 1, 0, self.n_bodies - 1))

    def bending_stiffness(self) -> FloatArray:
        """Elastic hinge stiffness EI/(k l) [N·m/rad], shape (N,)."""
        e = self.member.material.youngs_modulus
        return np.array([e * sec.second_moment for sec in self.hinge_sections]) / (self.flexibility_factor * self.element_length)

    def torsional_stiffness(self) -> FloatArray:
        """Elastic torsion stiffness GJ/l [N·m/rad], shape (N,)."""
        g = self.member.material.shear_modulus
        return np.array([g * sec.polar_moment for sec in self.hinge_sections]) / self.element_length


def element_edges(member: TubeMember, element_length: float, *, refine_factor: int = 2,
                  grade_features: bool = False, grade_start: bool = False) -> FloatArray:
    """Element boundaries along the member [m].

    Sleeve ends (steps of section) and the member's ``features`` (its point loads:
    attachments, damper points, saddles, supports) are always edges, and the elements next
    to them are ``refine_factor`` times shorter (:func:`graded_sizes`; next to features
    only with ``grade_features``, as on the gear's cross members; next to the member's
    start with ``grade_start``, where a member rig clamps it): the moment peaks there, and the
    plastic zone and the recovered edge strain (:func:`mjgear.simulation.metrics.edge_strains`) need
    short elements. Two hard edges closer than MIN_EDGE_GAP are one (no sliver element).
    Taper knots and bend ends are edges unless they fall within 0.4 element lengths of
    another edge: nothing is read from them that needs an edge (a hinge's flexibility
    factor is its element's average, and strains at knots and bend ends are recovered
    where they are), so dropping one changes the layout, not what it resolves.
    """
    length = member.length
    snap = 0.4 * element_length
    steps = member.section_steps
    features = member.inner_features
    graded = sorted(set(steps) | (set(features) if grade_features else set())
                    | ({0.0} if grade_start else set()))
    hard: list[float] = []
    for x in sorted(set(steps) | set(features)):
        if not hard or x - hard[-1] >= MIN_EDGE_GAP:
            hard.append(x)
        elif x in steps:  # a step of section and a load within the gap: the edge at the step (the load ≤ 1 mm off)
            hard[-1] = x
    soft = [float(x) for a, b, _ in member.bends for x in (a, b)]
    if member.diameter_arc_length.size <= 8:  # explicit taper knots; a per-point polyline diameter adds none
        soft += [float(x) for x in member.diameter_arc_length]
    marks = [0.0, length] + hard
    for x in sorted(soft):
        if 0.0 < x < length and min(abs(x - m) for m in marks) > snap:
            marks.append(x)
    marks = sorted(set(marks))
    edges = [0.0]
    for a, b in zip(marks[:-1], marks[1:]):
        at_a = any(abs(a - x) < MIN_EDGE_GAP for x in graded)
        at_b = any(abs(b - x) < MIN_EDGE_GAP for x in graded)
        sizes = graded_sizes(b - a, element_length, element_length / refine_factor, at_a, at_b)
        edges.extend((a + np.cumsum(sizes))[:-1].tolist() + [b])
    return np.array(edges)


def graded_sizes(length: float, element_length: float, smallest: float, at_start: bool, at_end: bool) -> list[float]:
    """Element sizes of a piece ``length`` long [m]: uniform, at most ``element_length``,
    except next to a step of section (``at_start`` / ``at_end``), where up to two elements
    of ``smallest`` come first and the sizes then at most double until they reach
    ``element_length`` (a piece too short to grade is uniform at ``smallest``).

    Only the elements next to the step need to be short (the plastic zone and the
    moment recovery of :func:`mjgear.simulation.metrics.edge_strains`); grading instead of
    refining the whole piece keeps the degrees of freedom, whose cube sets the cost of
    MuJoCo's solver, low.
    """
    if not (at_start or at_end) or smallest >= element_length:
        n = max(1, int(math.ceil(length / (smallest if (at_start or at_end) else element_length) - 1e-9)))
        return [length / n] * n
    ladder = [smallest, smallest]
    while 2.0 * ladder[-1] < element_length * (1.0 - 1e-9):
        ladder.append(2.0 * ladder[-1])
    start: list[float] = []
    end: list[float] = []
    remaining = length
    for size in ladder:
        for side, graded in ((start, at_start), (end, at_end)):
            if graded and remaining - size >= size * (1.0 - 1e-9):  # leave at least one element as long
                side.append(size)
                remaining -= size
    if (at_start and not start) or (at_end and not end):  # too short to grade: uniform at the smallest size
        n = max(1, int(math.ceil(length / smallest - 1e-9)))
        return [length / n] * n
    # the middle at most twice its graded neighbours, so that no size more than doubles
    cap = min([element_length] + [2.0 * side[-1] for side in (start, end) if side])
    n = max(1, int(math.ceil(remaining / cap - 1e-9)))
    return start + [remaining / n] * n + end[::-1]


def discretize(
    member: TubeMember, settings: ModelSettings | None = None, *, element_length: float | None = None,
    grade_features: bool = False, grade_start: bool = False,
) -> MemberDiscretization:
    """Cut a member into elements, hinges and bodies (see :class:`MemberDiscretization`).

    ``element_length`` [m] overrides ``settings.element_length`` (used for skids).
    ``grade_features``: short elements next to the member's point loads as next to sleeve
    ends (:func:`element_edges`; the gear's cross members; the member rigs of
    :mod:`mjgear.analyses.pushover` also next to their start, ``grade_start``).
    """
    settings = settings or ModelSettings()
    target = settings.element_length if element_length is None else element_length
    edges = element_edges(member, target, refine_factor=settings.refine_factor, grade_features=grade_features,
                          grade_start=grade_start)
    if settings.subdivision > 1:  # each element split in equal parts: the coarser mesh nested in this one
        parts = np.linspace(0.0, 1.0, settings.subdivision + 1)[:-1]
        edges = np.append((edges[:-1, None] + np.diff(edges)[:, None] * parts[None, :]).ravel(), edges[-1])
    hinge_s = 0.5 * (edges[:-1] + edges[1:])
    lengths = np.diff(edges)
    sections = tuple(member.section_at(s) for s in hinge_s)
    flex = np.ones(hinge_s.size)
    if settings.bend_flexibility:
        # the element's compliance k l/(EI) is ∫ k ds/(EI): k averaged over the element (1 on
        # straights), continuous as a bend end moves across it
        for k, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
            for start, end, radius in member.bends:
                overlap = min(b, end) - max(a, start)
                if overlap > 0.0:
                    flex[k] += overlap / (b - a) * (bend_flexibility_factor(sections[k], radius) - 1.0)
    cuts = np.concatenate([[0.0], hinge_s, [member.length]])
    mass, com, inertia = _body_mass_properties(member, cuts)
    tangents = _centred_tangents(member, hinge_s)
    return MemberDiscretization(
        member=member,
        element_edges=edges,
        hinge_arc_length=hinge_s,
        element_length=lengths,
        hinge_points=member.point_at(hinge_s),
        hinge_tangents=tangents,
        hinge_sections=sections,
        flexibility_factor=flex,
        cuts=cuts,
        body_mass=mass,
        body_com=com,
        body_inertia=inertia,
    )


def _centred_tangents(member: TubeMember, s: FloatArray) -> FloatArray:
    h = 1e-4 * max(member.length, 1e-3)
    lo = np.clip(s - h, 0.0, member.length)
    hi = np.clip(s + h, 0.0, member.length)
    t = member.point_at(hi) - member.point_at(lo)
    return t / np.linalg.norm(t, axis=1, keepdims=True)


def _body_mass_properties(member: TubeMember, cuts: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Mass [kg], centre of mass [m] and inertia about it [kg·m²] of the tube between cuts.

    Each body is integrated as short straight tube pieces (Gauss points along the
    axis): a piece of mass dm with outer/inner radii R, r has axial inertia
    dm (R² + r²)/2 and transverse dm (R² + r²)/4 about its centre; the parallel
    axis theorem moves the pieces to the body's centre of mass.
    """
    nodes, weights = gauss_legendre(_BODY_QUADRATURE)
    n_bodies = cuts.size - 1
    mass = np.empty(n_bodies)
    com = np.empty((n_bodies, 3))
    inertia = np.empty((n_bodies, 3, 3))
    rho = member.material.density
    eye = np.eye(3)
    for j in range(n_bodies):
        a, b = cuts[j], cuts[j + 1]
        s = 0.5 * (b - a) * (nodes + 1.0) + a
        ds = 0.5 * (b - a) * weights
        outer = member.outer_diameter_at(s) + 2.0 * np.array([member.sleeve_thickness_at(x) for x in s])
        r2 = 0.25 * (outer**2 + member.inner_diameter**2)
        area = 0.25 * np.pi * (outer**2 - member.inner_diameter**2)
        dm = rho * area * ds
        x = member.point_at(s)
        t = _centred_tangents(member, s)
        m = float(dm.sum())
        c = (dm[:, None] * x).sum(axis=0) / m
        d = x - c
        tt = t[:, :, None] * t[:, None, :]  # t tᵀ of every piece
        dd = d[:, :, None] * d[:, None, :]
        local = 0.5 * r2[:, None, None] * tt + 0.25 * r2[:, None, None] * (eye - tt)
        parallel = np.einsum("k,ij->kij", np.einsum("ki,ki->k", d, d), eye) - dd
        tensor = np.einsum("k,kij->ij", dm, local + parallel)
        # (the point-mass sum also integrates the length term m L²/12 of the body)
        mass[j], com[j], inertia[j] = m, c, tensor
    return mass, com, inertia


# --------------------------------------------------------------------------- the gear
@dataclass(frozen=True, eq=False)
class GearGeometry:
    """A design turned into members and points, in the world frame at touchdown.

    The skids rest on the ground (skid axes at z = skid radius); the cross-member
    attachment axis is at ``attachment_height`` = skid radius + height.

    Attributes
    ----------
    design : GearDesign or GearDeck
        What the geometry was built from (its fuselage, damper and damping values).
    members : dict of str -> TubeMember
        ``fwd_L``, ``fwd_R``, ``rear_L``, ``rear_R`` (half members, s = 0 at the
        centre plane y = 0, s = L at the skid) and ``skid_L``, ``skid_R``
        (s = 0 at the tail).
    leg_angle : dict of str -> float
        Leg splay of each member from vertical [rad].
    attachment_height : float
        z of the cross-member attachment axis [m].
    fwd_attachment_arc_length, damper_arc_length : float
        Arc length of the forward attachments and of the damper points on the half
        members [m].
    cg : ndarray, shape (3,)
        Centre of gravity [m].
    damper_top : dict of str -> ndarray
        Fuselage end of each damper [m] (``L``, ``R``).
    belly_points : ndarray, shape (4, 3)
        Fuselage reference points for the clearance [m].
    attachments : dict of str -> str
        How the fuselage holds each cross member (``fwd``, ``rear``):
        :data:`mjgear.gear.deck.ATTACHMENT_KINDS`.
    """

    design: GearDesign | GearDeck = field(repr=False)
    members: dict[str, TubeMember] = field(repr=False)
    leg_angle: dict[str, float]
    attachment_height: float
    fwd_attachment_arc_length: float
    damper_arc_length: float
    cg: FloatArray = field(repr=False)
    damper_top: dict[str, FloatArray] = field(repr=False)
    belly_points: FloatArray = field(repr=False)
    attachments: dict[str, str]

    def member_mass(self) -> float:
        """Mass of all tubes [kg] (the gear's structural mass)."""
        total = 0.0
        for member in self.members.values():
            s = np.linspace(0.0, member.length, 2001)
            outer = member.outer_diameter_at(s) + 2 * np.array([member.sleeve_thickness_at(x) for x in s])
            area = 0.25 * np.pi * (outer**2 - member.inner_diameter**2)
            total += member.material.density * float(np.trapezoid(area, s))
        return total


def leg_angle_of(pieces: Sequence[tuple[str, float, float]]) -> float:
    """Splay from vertical of the longest straight after the central one (the leg) [rad];
    0 for a member without one."""
    heading, best, angle = 0.0, 0.0, 0.0
    for k, (kind, a, b) in enumerate(pieces):
        if kind == "arc":
            heading += b
        elif k > 0 and a > best:
            best, angle = a, 0.5 * math.pi - abs(heading)
    return angle


def _member_point_loads(deck: GearDeck, spec: MemberDeck) -> tuple[float, ...]:
    """Arc lengths of a cross member's point loads [m]: the forward attachment, or the
    rear member's damper points (when the deck has dampers)."""
    features: tuple[float, ...] = ()
    if spec.role == "fwd":
        features += (spec.attachment_arc_length,)
    elif deck.has_dampers:
        features += (deck.damper_half_span,)
    return features


def _cross_member_halves(deck: GearDeck, spec: MemberDeck, skid_radius: float) -> dict[str, TubeMember]:
    """The ``L`` and ``R`` half members of one cross member in the world frame, the skid
    axes at z = ``skid_radius`` [m], the member plane inclined about y by its inclination."""
    prefix, inclination = spec.role, spec.inclination
    path = spec.path()
    knots_s = np.array(spec.diameter_arc_length)
    knots_d = np.array(spec.diameter_values)
    features = _member_point_loads(deck, spec)
    z_centre = skid_radius + spec.centre_height
    halves: dict[str, TubeMember] = {}
    for side, sign in (("L", 1.0), ("R", -1.0)):
        u, v = path.points[:, 0], path.points[:, 1]  # outboard, height above the skid axis
        below = spec.centre_height - v  # depth below the attachment axis
        points = np.column_stack([
            spec.x + below * math.sin(inclination),
            sign * u,
            z_centre - below * math.cos(inclination),
        ])
        normal = np.array([math.cos(inclination), 0.0, math.sin(inclination)])
        halves[f"{prefix}_{side}"] = TubeMember(
            name=f"{prefix}_{side}",
            points=points,
            arc_length=path.arc_length.copy(),
            plane_normal=normal,
            diameter_arc_length=knots_s,
            diameter_values=knots_d,
            inner_diameter=spec.inner_diameter,
            material=spec.material,
            sleeves=spec.sleeves,
            bends=path.bends,
            features=features,
        )
    return halves


def _skid_saddles(deck: GearDeck, members: dict[str, TubeMember], tail: float) -> list[float]:
    """Where the forward and rear members meet the skids, from the skid's ``tail`` [m along x];
    raises ValueError when a member lands off the skid."""
    saddles = []
    for prefix in ("fwd", "rear"):
        end = members[f"{prefix}_L"].points[-1]
        saddles.append(float(end[0]) - tail)
    for name, value in zip(("fwd_x", "rear_x"), saddles):
        if not 0.0 < value < deck.skid_length:
            raise ValueError(
                f"the {name.split('_')[0]} member meets the skid plane at x = {value + tail:.4g} m, off the skid "
                f"(skid_x ± skid_length/2 = [{tail:.4g}, {tail + deck.skid_length:.4g}] m): check {name}, "
                f"{name.split('_')[0]}_inclination, skid_x and skid_length."
            )
    return saddles


def _skids(deck: GearDeck, tread: float, tail: float, saddles: list[float],
           skid_radius: float) -> dict[str, TubeMember]:
    """The ``skid_L`` and ``skid_R`` members: along +x from ``tail`` [m] at y = ±``tread``/2 [m],
    axes at z = ``skid_radius`` [m], element edges at the ``saddles`` [m from the tail]."""
    skids: dict[str, TubeMember] = {}
    for side, sign in (("L", 1.0), ("R", -1.0)):
        start = np.array([tail, sign * 0.5 * tread, skid_radius])
        skid = TubeMember.straight(
            deck.skid_length,
            deck.skid_outer_diameter,
            deck.skid_inner_diameter,
            deck.skid_material_properties,
            name=f"skid_{side}",
            start=start,
            direction=(1.0, 0.0, 0.0),
            plane_normal=(0.0, 1.0, 0.0),
        )
        skids[f"skid_{side}"] = dataclasses.replace(skid, features=tuple(saddles))
    return skids


def _damper_tops(deck: GearDeck, members: dict[str, TubeMember]) -> dict[str, FloatArray]:
    """The fuselage end of each damper [m]: ``damper_length`` above its point on the rear
    member (empty without dampers)."""
    damper_top = {}
    if deck.has_dampers:
        for side in ("L", "R"):
            base = members[f"rear_{side}"].point_at(deck.damper_half_span)
            damper_top[side] = base + np.array([0.0, 0.0, deck.damper_length])
    return damper_top


def _belly_points(deck: GearDeck, attachment_height: float) -> FloatArray:
    """The four fuselage belly corners [m], ``belly_offset`` below the attachment axis
    at z = ``attachment_height`` [m]."""
    z_belly = attachment_height - deck.belly_offset
    return np.array([
        [deck.cg_x + dx, dy, z_belly]
        for dx in (deck.belly_half_length, -deck.belly_half_length)
        for dy in (deck.belly_half_width, -deck.belly_half_width)
    ])


def _check_axis_simple(member: TubeMember) -> None:
    """A half member's axis in its plane (outboard y, height z) must not cross itself nor the
    plane of symmetry (the other half): its tube would run through itself."""
    yz = member.points[:, 1:]
    if yz[:, 0].min() < -1e-9:
        raise ValueError(f"the {member.name} axis crosses the plane of symmetry (outboard {yz[:, 0].min() * 1e3:.1f} mm): "
                         "the two halves would run through each other.")
    a, d = yz[:-1], yz[1:] - yz[:-1]  # segments a + t d, t in [0, 1]
    cross = d[:, None, 0] * d[None, :, 1] - d[:, None, 1] * d[None, :, 0]
    w = a[None, :, :] - a[:, None, :]  # from segment i's start to segment j's
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[..., 0] * d[None, :, 1] - w[..., 1] * d[None, :, 0]) / cross
        u = (w[..., 0] * d[:, None, 1] - w[..., 1] * d[:, None, 0]) / cross
    hits = (np.abs(cross) >= 1e-15) & (t > 0.0) & (t < 1.0) & (u > 0.0) & (u < 1.0)
    hits &= np.triu(np.ones_like(hits), k=2).astype(bool)  # non-adjacent pairs, each once
    if hits.any():
        i, j = np.argwhere(hits)[0]
        where = a[i] + t[i, j] * d[i]
        raise ValueError(f"the {member.name} axis crosses itself at outboard {where[0] * 1e3:.1f} mm, height "
                         f"{where[1] * 1e3:.1f} mm: its tube would run through itself (the axis' points, bends "
                         "and lengths).")


def _check_members_apart(members: dict[str, TubeMember]) -> None:
    """The forward and the rear cross member (left halves) must stay a tube apart at every
    height, in the side view: (D_fwd + D_rear)/2 between their axes along x. Inclined legs
    that meet or cross are refused (their tubes would run through each other)."""
    fwd, rear = members["fwd_L"], members["rear_L"]
    z_low = max(fwd.points[:, 2].min(), rear.points[:, 2].min())
    z_high = min(fwd.points[:, 2].max(), rear.points[:, 2].max())
    if z_high <= z_low:
        return
    heights = np.linspace(z_low, z_high, 41)

    def x_at(member: TubeMember) -> FloatArray:
        order = np.argsort(member.points[:, 2], kind="stable")
        return np.interp(heights, member.points[order, 2], member.points[order, 0])

    gap = x_at(fwd) - x_at(rear)
    need = 0.5 * (float(np.max(fwd.diameter_values)) + float(np.max(rear.diameter_values)))
    k = int(np.argmin(gap))
    if gap[k] < need:
        raise ValueError(f"the forward and rear cross members come {gap[k] * 1e3:.0f} mm apart (axis to axis, along x) "
                         f"at {heights[k]:.3f} m above the ground, less than their tubes' half diameters "
                         f"({need * 1e3:.0f} mm): they would run through each other (fwd_x, rear_x, fwd_inclination, "
                         "rear_inclination).")


def gear_geometry(design: GearDesign | GearDeck) -> GearGeometry:
    """Members and reference points of a :class:`~mjgear.gear.deck.GearDeck` (the API's
    entries, ``mjgear.drop`` and the pushovers, pass the deck :func:`~mjgear.gear.deck.as_deck`
    makes of a parametric design; a :class:`~mjgear.gear.design.GearDesign` given here is
    converted the same way).

    Raises
    ------
    ValueError
        Geometry that cannot close (bends too large for tread and height), naming
        the parameters involved.
    """
    deck = design if isinstance(design, GearDeck) else GearDeck.from_design(design)
    skid_radius = 0.5 * deck.skid_outer_diameter
    z_att = skid_radius + deck.fwd.centre_height
    members: dict[str, TubeMember] = {}
    leg_angle: dict[str, float] = {}
    for spec in (deck.fwd, deck.rear):
        leg_angle[spec.role] = leg_angle_of(spec.pieces)
        members.update(_cross_member_halves(deck, spec, skid_radius))
    # skids: along +x at y = ±tread/2, from the tail; element edges at the saddles
    tail = deck.skid_x - 0.5 * deck.skid_length
    saddles = _skid_saddles(deck, members, tail)
    tread = 2.0 * float(members["fwd_L"].points[-1, 1])
    members.update(_skids(deck, tread, tail, saddles, skid_radius))
    for name in ("fwd_L", "rear_L"):
        _check_axis_simple(members[name])
    _check_members_apart(members)
    belly = _belly_points(deck, z_att)
    if belly[:, 2].min() <= 0.0:
        raise ValueError(f"belly_offset = {deck.belly_offset:.6g} m puts the fuselage's belly {-belly[0, 2]:.6g} m under "
                         f"the ground at touchdown (the attachments are {z_att:.6g} m up): belly_offset must be below "
                         f"{z_att:.6g} m.")
    return GearGeometry(
        design=design,
        members=members,
        leg_angle=leg_angle,
        attachment_height=z_att,
        fwd_attachment_arc_length=deck.fwd.attachment_arc_length,
        damper_arc_length=deck.damper_half_span,
        cg=np.array([deck.cg_x, 0.0, z_att + deck.cg_height]),
        damper_top=_damper_tops(deck, members),
        belly_points=belly,
        attachments={"fwd": deck.fwd.attachment, "rear": deck.rear.attachment},
    )


def validate_design(design: GearDesign) -> GearDesign:
    """Check that the geometry of ``design`` closes (raises ValueError naming the
    parameters, see :func:`gear_geometry`); returns ``design``."""
    gear_geometry(design)
    return design
