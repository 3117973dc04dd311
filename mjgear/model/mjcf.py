"""MJCF generation: geometry → a plain MuJoCo model from the templates in ``templates/``.

Each tube is a chain of small rigid bodies (their hollow-tube mass and inertia
given explicitly) joined, at every hinge, by three hinge joints: in-plane bending
(about the member-plane normal), out-of-plane bending and torsion. The joints
carry the *elastic* hinge stiffness and stiffness-proportional damping natively,
so the generated file is an elastic gear in MuJoCo's own viewer; the plastic
part is added at run time by the control callback of :mod:`mjgear.simulation.controller`.

Loops (the forward member's two fuselage attachments, the rear saddles on the
skids) are closed by nearly hard weld equality constraints. Every body, joint and site is
named so results can be read by name: ``{member}_b{j}`` bodies,
``{member}_j{k}_in|out|tw`` joints, ``{member}_h{k}`` hinge sites.
"""

from __future__ import annotations

import dataclasses
import math
import string
import xml.sax.saxutils
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from mjgear._validation import check_range
from mjgear.gear.design import GearDesign
from mjgear.gear.edge_sections import EdgeBackbones, edge_backbones
from mjgear.gear.geometry import GearGeometry, MemberDiscretization, ModelSettings, TubeMember, discretize, gear_geometry
from mjgear.structure.section import MomentCurvature, moment_curvature
from mjgear.units import STANDARD_GRAVITY

FloatArray = npt.NDArray[np.float64]

SCENES: dict[str, str] = {
    "drop": "ground, fuselage as a free rigid body at the CG, the gear, rear dampers (tendons with motors)",
    "pushover": "quasi-static pushover: a driver body slides the support(s) down, leg ends or skids on the ground",
}
MAX_TIMESTEP = 1.0e-4
"""Upper bound of the default time step of pushovers and standalone members [s]; their step
is β, half the 2β stability limit of stiffness-proportional damping (physics-references.md)."""
DROP_STEP_FACTOR = 1.0
"""A drop's default step is this many β (the stability limit is 2β; β = 74 µs on the
reference gear). The drop is smooth (touchdown half a step above the ground, the
callback's friction), so the step barely sets its accuracy: against β/2, β moves the load
factor, deflections and max strain by ≤ 0.03 %, ≤ 0.08 %, ≤ 0.09 %, and 1.5β by ≤ 0.12 %,
≤ 0.23 %, ≤ 0.17 % (the reference drop and roll 5°). 1.5β is not the default: with elements
half as long, the welds between the lightest segments (the forward centre's carrier, at a
weld time constant of two steps) pump energy in and the drop fails; four steps cure it at
1.5β but move the reference drop's deflections by 0.6 % and its residual by 0.47 mm."""
DROP_MAX_TIMESTEP = 1.0e-4
"""Upper bound of a drop's default step [s]."""
CONTACT_SOLREF = (0.004, 1.0)
"""Ground contact time constant [s] and damping ratio."""
CONTACT_SOLIMP = (0.99, 0.999, 0.001, 0.5, 2.0)
"""Ground contact impedance. MuJoCo's static penetration grows like (1 − d)/d · τ² / m_eff;
with an elliptic cone and light skid segments the usual (0.9, 0.95) let a leg end sink
by centimetres. This pair keeps it at the millimetre level."""
ARMATURE_FACTOR = 10.0
"""Joint armature as a multiple of the segment's own rotational inertia about the hinge.

Light tube segments make the loop-closing welds (and the zero-stiffness attachment
pins) poorly conditioned: without armature a weld between two segments drifts by
mm under load. Armature adds rotor-like inertia to the hinge degrees of freedom
only; it changes no static result and, at 10×, shifts only the higher modes by a
few % (physics-references.md) while raising the stable step."""
ARMATURE_FLOOR_LENGTH = 0.12
"""Selective mass scaling (as explicit FE codes scale the mass of their smallest elements):
the hinges of elements shorter than this [m] get the armature (bending and torsion) of one
this long. It is a length, not a fraction of the mesh's, so that refining the mesh does not
shrink the step the model needs. The hinge stiffness EI/l grows as the elements shorten, and
without the floor the loop-closing welds (the forward centre's carrier, the rear saddles)
pump energy in at the default step on refined meshes: without it the prototype's drop at
0.03 m elements diverges at β and at β/2 and runs at β/4 in 45 s; with it, it runs at β in
4.4 s (energy error 0.058 %), its load factor within 0.05 % and its max strain within 0.04 %
of that β/4 run. The armature adds rotational inertia to the hinge dofs only (no static
result changes, and with armature already ARMATURE_FACTOR × the segments' own, only the
highest modes move); the default mesh's drop moves by ≤ 0.01 % against a floor at half this
length. A sleeve ending 18–44 mm from
a leg end leaves a light last segment between its stiff hinge and the rear saddle's weld: the
floor is what lets it run too."""
WELD_SOLIMP = (0.9999, 0.9999, 0.001, 0.5, 2.0)
"""Impedance of loop-closing welds: nearly hard (see _weld)."""
NOSLIP_ITERATIONS = 10
IMPRATIO = 10.0
"""Friction: MuJoCo's friction is a soft velocity constraint that creeps at a rate
∝ force/effective mass; under a slow pushover a light leg end slid through it with
half the Coulomb force. An elliptic cone with frictional impedance IMPRATIO times the
normal one, plus NOSLIP_ITERATIONS of the noslip post-processing, give Coulomb
sliding: an arch pushed with friction 0.35 matches the linear frame solution with
sliding friction to 2 % (mjgear.analyses.verification)."""
DROP_CONE = "pyramidal"
"""Friction cone of the drop scene (25 % cheaper per step than elliptic;
its effect on the reference drop is measured in README.md, Performance)."""
WELD_TIMECONST_STEPS = 2.0
"""Weld solref time constant in time steps (MuJoCo's safe minimum)."""
NEWTON_MAX_DOFS = 150
"""Models with more degrees of freedom than this run MuJoCo's PGS solver, the rest Newton.

The loop-closing welds couple every dof of the loop (fuselage, members, skid), so the
Newton Hessian M + JᵀDJ is dense and its factorization grows as nv³: on the reference
drop's half model the constraint phase takes 0.11 ms a step at 122 dofs and 2.5 ms at
464 (a quarter element). PGS works on the dual, whose size is the number of constraint
rows (20–50 here); its cost is the projection J M⁻¹ Jᵀ on the tree's sparse factor.
Measured a step (docs/mesh-convergence.md, *Cost of refinement*): equal at 122 dofs,
PGS 15 % faster at 239 (the full model), 1.5× at 464. At PGS_ITERATIONS the two agree to
the printed digits of every metric (tests/test_convergence.py)."""
PGS_ITERATIONS = 200
"""Iteration cap of the PGS solver (it stops at the tolerance, 1e-10, after 60–130 here;
at 50 the quarter-element drop's load factor was 0.3 % low)."""
NEWTON_ITERATIONS = 50
DRIVER_MASS = 20.0  # pushover driver body [kg]
DRIVER_STIFFNESS = 2.0e7  # pushover position servo [N/m]
ANCHOR_DISTANCE = 50.0  # dead-load tendon anchor distance [m]
TENDON_SERVO_BETA = 2.0e-4  # tendon servo damping over stiffness [s]


def _v(vector: Sequence[float]) -> str:
    return " ".join(f"{float(x):.9g}" for x in vector)


@dataclass(frozen=True, eq=False)
class HingeTable:
    """Every plastic hinge of a model, in the order the controller uses.

    Attributes
    ----------
    joint_names : list of (str, str, str)
        In-plane bending, out-of-plane bending and torsion joint of each hinge.
    member : list of str
        Member each hinge belongs to.
    arc_length, element_length : ndarray, shape (n_hinges,)
        Position along the member and lumped length l [m].
    curves : list of MomentCurvature
        Backbone of each hinge (bend flexibility included).
    torsional_rigidity : ndarray
        GJ [N·m²].
    plastic_zone : {"gradient", "midpoint"}
        How each hinge lumps its element's plastic rotation (``ModelSettings.plastic_zone``).
    """

    joint_names: list[tuple[str, str, str]] = field(repr=False)
    member: list[str] = field(repr=False)
    arc_length: FloatArray = field(repr=False)
    element_length: FloatArray = field(repr=False)
    curves: list[MomentCurvature] = field(repr=False)
    torsional_rigidity: FloatArray = field(repr=False)
    plastic_zone: str = "gradient"

    @property
    def n_hinges(self) -> int:
        return len(self.joint_names)


@dataclass(frozen=True, eq=False)
class PushoverDrive:
    """How a pushover scene is driven and measured.

    Attributes
    ----------
    actuator : str
        Position servo; its target is the deflection (``joint``) or the tendon
        length (``tendon``).
    kind : {"joint", "tendon"}
        A slide joint along the load, or a long tendon pulling the load point.
    rest_length : float
        Tendon length at zero deflection [m] (tendon drive).
    ground_sites : tuple of str
        Sites on the ground whose sinkage into the (soft) contact is subtracted
        from the drive travel.
    lateral_site : str
        Site whose travel along ``lateral_direction`` is reported.
    lateral_direction : ndarray, shape (3,)
    drive_site : str
        The driven point's site, whose horizontal travel along ``lateral_direction`` is
        reported (supported members; '' otherwise).
    plane_normal : ndarray, shape (3,)
        The member plane's normal, the axis of the end rotation reported (supported members).
    moment_sign : ndarray, shape (n_hinges,)
        ±1 per hinge: a chain rooted inside the member has its inward hinges' joints the
        other way round; this turns their moments to the outward ones' sense (supported
        members).
    """

    actuator: str
    kind: str
    rest_length: float = 0.0
    ground_sites: tuple[str, ...] = ()
    lateral_site: str = ""
    lateral_direction: FloatArray = field(default_factory=lambda: np.zeros(3), repr=False)
    drive_site: str = ""
    plane_normal: FloatArray = field(default_factory=lambda: np.zeros(3), repr=False)
    moment_sign: FloatArray = field(default_factory=lambda: np.zeros(0), repr=False)


@dataclass(frozen=True, eq=False)
class GeneratedModel:
    """A generated MJCF with what the simulation needs to know about it.

    Attributes
    ----------
    xml : str
        The MJCF text.
    scene : str
        Template used.
    hinges : HingeTable
    timestep : float
        Default time step [s].
    damping_coefficient : float
        β of the stiffness-proportional structural damping (joint damping = β k) [s].
    discretizations : dict of str -> MemberDiscretization
    geometry : GearGeometry or None
    drive : PushoverDrive or None
    symmetric : bool
        A half model by symmetry (left half, half the mass; ``gear_model(symmetric=True)``).
    ground_friction : float
        Ground friction coefficient μ [-].
    friction_model : {"bristle", "mujoco"}
        Who applies it: the control callback's bristle law (:mod:`mjgear.simulation.friction`; the
        MuJoCo contacts are then frictionless) or MuJoCo's contacts.
    friction_point : {"contact", "axis"}
        Where the bristle law applies its force: where the tube touches, or at its axis.
    edge_backbones : EdgeBackbones
        The sections at the cross members' element edges and their backbones (for edge
        strains read on the edge's own section, :mod:`mjgear.gear.edge_sections`).
    """

    xml: str = field(repr=False)
    scene: str
    hinges: HingeTable = field(repr=False)
    timestep: float
    damping_coefficient: float
    discretizations: dict[str, MemberDiscretization] = field(repr=False)
    geometry: GearGeometry | None = field(default=None, repr=False)
    drive: PushoverDrive | None = field(default=None, repr=False)
    symmetric: bool = False
    ground_friction: float = 0.0
    friction_model: str = "mujoco"
    friction_point: str = "contact"
    edge_backbones: EdgeBackbones = field(default_factory=EdgeBackbones.empty, repr=False)

    def compile(self):
        """``mujoco.MjModel`` of this MJCF."""
        import mujoco

        return mujoco.MjModel.from_xml_string(self.xml)


def xml_attribute(text: str) -> str:
    """``text`` escaped for an XML attribute value in double quotes."""
    return xml.sax.saxutils.escape(str(text), {'"': "&quot;", "\n": "&#10;", "\r": "&#13;", "\t": "&#9;"})


def template_text(scene: str) -> str:
    """Raw text of ``templates/{scene}.xml``."""
    from mjgear.io import resource_path

    if scene not in SCENES:
        raise ValueError(f"scene must be one of {', '.join(repr(s) for s in SCENES)}; got {scene!r}.")
    return resource_path("templates", f"{scene}.xml").read_text(encoding="utf-8")


def constraint_solver(n_dofs: int, choice: str = "auto", scene: str = "drop",
                      elliptic_friction: bool = False) -> tuple[str, int]:
    """(MuJoCo solver, iteration cap) for a model of ``n_dofs`` degrees of freedom:
    ``choice`` (``ModelSettings.solver``), where ``auto`` takes Newton up to
    NEWTON_MAX_DOFS and PGS above. A pushover scene, and any model whose friction is
    MuJoCo's on an elliptic cone (``elliptic_friction``), runs Newton whatever the choice:
    PGS does not hold that friction (the arched member on μ = 0.35 ground at 0.02 m elements
    pushed 22 % low)."""
    if (scene == "pushover" or elliptic_friction or choice == "Newton"
            or (choice == "auto" and n_dofs <= NEWTON_MAX_DOFS)):
        return "Newton", NEWTON_ITERATIONS
    return "PGS", PGS_ITERATIONS


def _count_dofs(worldbody: str) -> int:
    """Degrees of freedom of the generated bodies: each ``<joint>`` of ours has one
    (hinge or slide), a ``<freejoint>`` six."""
    return worldbody.count("<joint ") + 6 * worldbody.count("<freejoint")


def _fill(scene: str, fields: dict[str, str], solver_choice: str = "auto") -> str:
    """The template of ``scene`` with ``fields``, and the constraint solver chosen for
    the model's size (:func:`constraint_solver`)."""
    text = string.Template(template_text(scene)).substitute(fields, solver="${solver}", iterations="${iterations}")
    elliptic = fields.get("cone") == "elliptic" and fields.get("condim", "1") != "1"  # MuJoCo's friction, elliptic
    solver, iterations = constraint_solver(_count_dofs(text[text.index("<worldbody>"):]), solver_choice, scene, elliptic)
    return text.replace("${solver}", solver).replace("${iterations}", str(iterations))


# --------------------------------------------------------------------------- damping, step
def first_mode_frequency(disc: MemberDiscretization) -> float:
    """First bending frequency of the member as a clamped cantilever [rad/s]:
    3.516 √(EI/(m L⁴)) with the average EI and mass per length of its hinges."""
    e = disc.member.material.youngs_modulus
    ei = float(np.mean([e * s.second_moment for s in disc.hinge_sections]))
    mass_per_length = float(disc.body_mass.sum() / disc.member.length)
    return 3.516 * math.sqrt(ei / (mass_per_length * disc.member.length**4))


def damping_coefficient(damping_ratio: float, omega: float) -> float:
    """β = 2ζ/ω: stiffness-proportional damping with ratio ζ at ω [s]."""
    return 2.0 * damping_ratio / omega


def default_timestep(beta: float, max_timestep: float = MAX_TIMESTEP, factor: float = 1.0) -> float:
    """Time step from the model [s]: ``factor`` β, against the ≈2β stability limit of
    stiffness-proportional damping under implicitfast (physics-references.md), at most
    ``max_timestep``."""
    if beta <= 0.0:
        return 1.0e-5
    return min(max_timestep, factor * beta)


# --------------------------------------------------------------------------- chains
@dataclass
class _Emitter:
    """Collects hinge rows while member chains are written."""

    beta: float
    settings: ModelSettings
    curve_cache: dict = field(default_factory=dict)
    joint_names: list = field(default_factory=list)
    member: list = field(default_factory=list)
    arc_length: list = field(default_factory=list)
    element_length: list = field(default_factory=list)
    curves: list = field(default_factory=list)
    torsion: list = field(default_factory=list)

    def curve(self, disc: MemberDiscretization, k: int) -> MomentCurvature:
        section = disc.hinge_sections[k]
        key = (section, disc.member.material, float(disc.flexibility_factor[k]))
        if key not in self.curve_cache:
            base = moment_curvature(
                section, disc.member.material, self.settings.moment_curvature_method, n_points=self.settings.n_curve_points
            )
            self.curve_cache[key] = base.with_flexibility(key[2])
        return self.curve_cache[key]

    def hinge_joints(self, disc: MemberDiscretization, prefix: str, k: int, indent: str) -> str:
        n = disc.member.plane_normal
        t = disc.hinge_tangents[k]
        b = np.cross(t, n)
        b /= np.linalg.norm(b)
        k_bend = float(disc.bending_stiffness()[k])
        k_twist = float(disc.torsional_stiffness()[k])
        names = (f"{prefix}_j{k:02d}_in", f"{prefix}_j{k:02d}_out", f"{prefix}_j{k:02d}_tw")
        self.joint_names.append(names)
        self.member.append(prefix)
        self.arc_length.append(float(disc.hinge_arc_length[k]))
        self.element_length.append(float(disc.element_length[k]))
        self.curves.append(self.curve(disc, k))
        section = disc.hinge_sections[k]
        self.torsion.append(disc.member.material.shear_modulus * section.polar_moment)
        # segment inertia about the hinge: bending m l²/3, torsion m (R² + r²)/2 (the
        # element's own mass and length)
        mass = float(disc.member.material.density * section.area * disc.element_length[k])
        bend_inertia = mass * float(disc.element_length[k]) ** 2 / 3.0
        twist_inertia = mass * 0.25 * (section.effective_outer_diameter**2 + section.inner_diameter**2) / 2.0
        # selective mass scaling of short elements: their hinges' armature (bending and
        # torsion) is at least that of an element ARMATURE_FLOOR_LENGTH long
        floor = ARMATURE_FLOOR_LENGTH
        if disc.element_length[k] < floor:
            bend_inertia = float(disc.member.material.density * section.area) * floor**3 / 3.0
            twist_inertia *= floor / float(disc.element_length[k])
        lines = []
        for name, axis, stiffness, inertia in zip(
            names, (n, b, t), (k_bend, k_bend, k_twist), (bend_inertia, bend_inertia, twist_inertia)
        ):
            lines.append(
                f'{indent}<joint name="{name}" axis="{_v(axis)}" stiffness="{stiffness:.9g}" '
                f'damping="{self.beta * stiffness:.9g}" armature="{ARMATURE_FACTOR * inertia:.6g}"/>'
            )
        lines.append(f'{indent}<site name="{prefix}_h{k:02d}" size="0.006"/>')
        return "\n".join(lines)


def _body_block(disc: MemberDiscretization, j: int, origin: FloatArray, indent: str, *, rgba: str, contact: str) -> str:
    """Inertial, capsule and (on request) contact of body j, in a frame at ``origin``."""
    member = disc.member
    mass = float(disc.body_mass[j])
    com = disc.body_com[j] - origin
    inertia = disc.body_inertia[j]
    full = (inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2])
    a = member.point_at(disc.cuts[j]) - origin
    b = member.point_at(disc.cuts[j + 1]) - origin
    radius = 0.5 * float(member.outer_diameter_at(0.5 * (disc.cuts[j] + disc.cuts[j + 1])))
    lines = [f'{indent}<inertial pos="{_v(com)}" mass="{mass:.9g}" fullinertia="{_v(full)}"/>']
    if np.linalg.norm(b - a) > 1e-9:
        lines.append(
            f'{indent}<geom name="{member.name}_g{j:02d}" type="capsule" fromto="{_v(a)} {_v(b)}" '
            f'size="{radius:.6g}" mass="0" rgba="{rgba}"{contact}/>'
        )
    return "\n".join(lines)


def _chain_xml(
    emitter: _Emitter,
    disc: MemberDiscretization,
    prefix: str,
    bodies: list[int],
    parent_origin: FloatArray,
    indent: str,
    *,
    outward: bool,
    rgba: str,
    contact: str,
    extra: dict[int, str] | None = None,
) -> str:
    """Nested bodies ``bodies`` (each the child of the previous), starting under a parent
    whose frame origin is ``parent_origin``; ``outward`` says whether s grows along them."""
    if not bodies:
        return ""
    j = bodies[0]
    k = j - 1 if outward else j  # hinge joining body j to its parent
    origin = disc.hinge_points[k]
    inner = indent + "  "
    parts = [f'{indent}<body name="{prefix}_b{j:02d}" pos="{_v(origin - parent_origin)}">']
    parts.append(emitter.hinge_joints(disc, prefix, k, inner))
    parts.append(_body_block(disc, j, origin, inner, rgba=rgba, contact=contact))
    if extra and j in extra:
        parts.append(extra[j].replace("{origin}", _v(origin)).format(indent=inner, origin=origin))
    child = _chain_xml(emitter, disc, prefix, bodies[1:], origin, inner, outward=outward, rgba=rgba, contact=contact, extra=extra)
    if child:
        parts.append(child)
    parts.append(f"{indent}</body>")
    return "\n".join(parts)


def _root_xml(
    emitter: _Emitter,
    disc: MemberDiscretization,
    prefix: str,
    root: int,
    root_origin: FloatArray,
    parent_origin: FloatArray,
    indent: str,
    *,
    root_joint: str = "",
    rgba: str = "0.75 0.75 0.8 1",
    contact: str = "",
    extra: dict[int, str] | None = None,
    inward: bool = True,
    outward: bool = True,
    name: str | None = None,
    merge_mirror: MemberDiscretization | None = None,
) -> str:
    """A member's root body (containing arc length of ``root``) with its inward and outward chains."""
    inner = indent + "  "
    body_name = name or f"{prefix}_b{root:02d}"
    parts = [f'{indent}<body name="{body_name}" pos="{_v(root_origin - parent_origin)}">']
    if root_joint:
        parts.append("\n".join(line.format(indent=inner) for line in root_joint.split("\n")))
    if merge_mirror is None:
        parts.append(_body_block(disc, root, root_origin, inner, rgba=rgba, contact=contact))
    else:  # the rear centre body: body 0 of both halves as one rigid body
        parts.append(_merged_block(disc, merge_mirror, root_origin, inner, rgba=rgba))
    if extra and root in extra:
        parts.append(extra[root].format(indent=inner))
    if inward and root > 0:
        parts.append(_chain_xml(emitter, disc, prefix, list(range(root - 1, -1, -1)), root_origin, inner,
                                outward=False, rgba=rgba, contact=contact, extra=extra))
    if outward and root < disc.n_bodies - 1:
        parts.append(_chain_xml(emitter, disc, prefix, list(range(root + 1, disc.n_bodies)), root_origin, inner,
                                outward=True, rgba=rgba, contact=contact, extra=extra))
    parts.append(f"{indent}</body>")
    return "\n".join(p for p in parts if p)


def _merged_block(a: MemberDiscretization, b: MemberDiscretization | None, origin: FloatArray, indent: str, *,
                  rgba: str) -> str:
    """Body 0 of both halves ``a`` and ``b`` as one rigid body (``b`` None: of ``a`` alone,
    the half model's centre body)."""
    halves = (a,) if b is None else (a, b)
    m = float(sum(d.body_mass[0] for d in halves))
    com = sum(d.body_mass[0] * d.body_com[0] for d in halves) / m
    tensor = np.zeros((3, 3))
    for disc in halves:
        d = disc.body_com[0] - com
        tensor += disc.body_inertia[0] + disc.body_mass[0] * (d @ d * np.eye(3) - np.outer(d, d))
    full = (tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 1], tensor[0, 2], tensor[1, 2])
    pa = a.member.point_at(a.cuts[1]) - origin
    pb = (b.member.point_at(b.cuts[1]) if b is not None else a.member.points[0]) - origin
    radius = 0.5 * float(a.member.outer_diameter_at(0.0)) + a.member.sleeve_thickness_at(0.0)
    return (
        f'{indent}<inertial pos="{_v(com - origin)}" mass="{m:.9g}" fullinertia="{_v(full)}"/>\n'
        f'{indent}<geom name="{a.member.name.split("_")[0]}_center_g" type="capsule" fromto="{_v(pa)} {_v(pb)}" '
        f'size="{radius:.6g}" mass="0" rgba="{rgba}"/>'
    )


def _hinge_table(emitter: _Emitter, plastic_zone: str) -> HingeTable:
    """The hinges member by member (in order of appearance), each in arc-length order
    (the chains are written inward first, so the emitter's order is not)."""
    first = {m: i for i, m in reversed(list(enumerate(emitter.member)))}
    order = sorted(range(len(emitter.member)), key=lambda i: (first[emitter.member[i]], emitter.arc_length[i]))
    return HingeTable(
        joint_names=[emitter.joint_names[i] for i in order],
        member=[emitter.member[i] for i in order],
        arc_length=np.array(emitter.arc_length)[order],
        element_length=np.array(emitter.element_length)[order],
        curves=[emitter.curves[i] for i in order],
        torsional_rigidity=np.array(emitter.torsion)[order],
        plastic_zone=plastic_zone,
    )


def _pinned_joint(name: str, axis: FloatArray, armature: float = 0.01) -> str:
    return '{indent}' + f'<joint name="{name}" axis="{_v(axis)}" stiffness="0" damping="0" armature="{armature:.6g}"/>'


def _condim(friction: float, friction_model: str = "bristle") -> int:
    """Contact dimensionality: 1 (normal only) where MuJoCo's contacts carry no friction
    (none, or the callback's bristle law of :mod:`mjgear.simulation.friction`), 3 (normal and sliding
    friction) for MuJoCo's own friction (with friction 0 a pyramidal cone would degenerate:
    its edges n ± μ t coincide)."""
    return 3 if friction > 0.0 and friction_model == "mujoco" else 1


def _solref(timeconst: float, ratio: float = 1.0) -> str:
    return f"{timeconst:.6g} {ratio:.6g}"


# --------------------------------------------------------------------------- loop closure
@dataclass(frozen=True)
class _Connection:
    """Two bodies held together rigidly at ``point`` (a weld equality)."""

    name: str
    body_a: str
    body_b: str
    origin_b: FloatArray
    point: FloatArray


def _weld(connection: _Connection) -> str:
    """A weld equality at the reference pose (no relpose: MuJoCo uses qpos0).

    MuJoCo's constraints are soft: the static compliance of a constraint row is
    about (1 − d)/d · τ² / m_eff, with d the solimp impedance, τ the solref time
    constant and m_eff the effective mass of the row. Between light tube segments
    (m_eff of rotations ~1e-3 kg·m²) the usual d = 0.9–0.99 gives a joint softer than
    the tube; WELD_SOLIMP's d = 0.9999 makes it ~1000× stiffer than the adjacent
    hinges (tested: the member's elastic stiffness against a frame solution).
    """
    anchor = connection.point - connection.origin_b
    return (
        f'    <weld name="{connection.name}" body1="{connection.body_a}" body2="{connection.body_b}" '
        f'anchor="{_v(anchor)}"/>'
    )


def _body_origin(disc: MemberDiscretization, j: int, root: int, root_origin: FloatArray) -> FloatArray:
    """Frame origin of body j of a chain rooted at body ``root`` (see _chain_xml)."""
    if j == root:
        return root_origin
    return disc.hinge_points[j - 1] if j > root else disc.hinge_points[j]


# --------------------------------------------------------------------------- the gear
def gear_model(
    design: GearDesign,
    *,
    scene: str = "drop",
    settings: ModelSettings | None = None,
    friction: float = 0.35,
    members: Sequence[str] = ("fwd", "rear"),
    skids: bool = True,
    dampers: bool = True,
    timestep: float | None = None,
    max_timestep: float | None = None,
    damping_ratio: float | None = None,
    symmetric: bool = False,
    cone: str | None = None,
) -> GeneratedModel:
    """The MJCF of a gear design for a scene.

    Parameters
    ----------
    design : GearDesign
    scene : {"drop", "pushover"}
        ``drop``: the fuselage is a free rigid body (drop mass, inertia) at the CG,
        skids just touching the ground. ``pushover``: the fuselage is replaced by a
        driver body sliding vertically under a position servo (no gravity).
    settings : ModelSettings
    friction : float
        Skid–ground (or leg-end–ground) friction coefficient [-].
    members : subset of ("fwd", "rear")
        Cross members to include (pushover of one member).
    skids : bool
        Include the skids; without them each leg end carries a short contact shoe.
    dampers : bool
        Include the rear dampers (drop scene).
    timestep : float, optional
        Override the time step chosen from the model [s].
    max_timestep : float, optional
        Upper bound of the chosen time step [s] (default DROP_MAX_TIMESTEP for drops,
        MAX_TIMESTEP otherwise).
    damping_ratio : float, optional
        Override the design's structural damping ratio [-] (pushovers use more: it
        does not change a quasi-static curve and lets the step grow).
    symmetric : bool
        The half model of a drop that is symmetric about the fuselage's x–z plane (no
        roll, no yaw, no side speed): the left half of the gear (its ``_L`` members and
        damper), half the drop mass and inertia, the fuselage on three planar joints
        (``fuselage_x``, ``fuselage_z`` along x and z, ``fuselage_pitch`` about y). The
        cross members meet the plane of symmetry as they must: the rear centre body
        rides on the fuselage without its pin (its rotation about x is antisymmetric),
        and the forward member's centre is welded to ``fwd_sym``, a light carrier
        body free to move in the plane only (:data:`SYMMETRY_CARRIER_MASS_FRACTION`).
    cone : {"pyramidal", "elliptic"}, optional
        MuJoCo's friction cone; default :data:`DROP_CONE` for drops, elliptic for
        pushovers (whose Coulomb sliding was verified with it).
    """
    _check_gear_arguments(scene, members, skids, symmetric)
    sides = ("L",) if symmetric else ("L", "R")
    settings = settings or ModelSettings()
    geometry = gear_geometry(design)
    discs = _discretize_gear(geometry, settings, members, skids=skids, symmetric=symmetric)
    zeta = design.structural_damping_ratio if damping_ratio is None else damping_ratio
    beta = damping_coefficient(zeta, first_mode_frequency(discs[f"{members[0]}_L"]))
    dt = _gear_timestep(beta, scene, timestep, max_timestep)
    emitter = _Emitter(beta=beta, settings=settings)
    condim = _condim(friction, settings.friction_model)
    if scene == "drop":
        frame_origin = geometry.cg
    else:
        frame_origin = np.array([geometry.cg[0], 0.0, geometry.attachment_height])
    indent = "      "
    gear_parts: list[str] = []
    connections: list[_Connection] = []
    world_bodies: list[str] = []
    for prefix in members:
        extras = {side: _leg_extras(discs[f"{prefix}_{side}"], prefix, side, geometry, skids=skids, friction=friction,
                                    condim=condim) for side in sides}
        if prefix == "fwd":
            gear_parts.extend(_forward_chain(emitter, discs[f"fwd_{side}"], side, extras[side], geometry, frame_origin,
                                             indent, symmetric=symmetric) for side in sides)
            carrier, centre_weld = _forward_centre(discs, symmetric)
            world_bodies.extend(carrier)
            connections.append(centre_weld)
        else:
            gear_parts.append(_rear_chains(emitter, discs, extras, geometry, frame_origin, indent, symmetric=symmetric))
    if skids:
        gear_parts, saddles = _hang_skids(emitter, discs, sides, gear_parts, friction=friction, condim=condim)
        connections.extend(saddles)
    gear_xml = "\n".join(gear_parts)
    fields = _gear_fields(design, scene, dt, friction, settings, cone, connections)
    if scene == "drop":
        fields.update(_drop_fields(design, geometry, members, sides, gear_xml, world_bodies, dampers=dampers,
                                   symmetric=symmetric))
    else:
        fields.update(_gear_pushover_fields(frame_origin, gear_xml))
    return GeneratedModel(
        xml=_fill(scene, fields, settings.solver),
        scene=scene,
        hinges=_hinge_table(emitter, settings.plastic_zone),
        timestep=dt,
        damping_coefficient=beta,
        discretizations=discs,
        geometry=geometry,
        drive=_gear_pushover_drive(members) if scene == "pushover" else None,
        symmetric=symmetric,
        ground_friction=float(friction),
        friction_model=settings.friction_model,
        friction_point=settings.friction_point,
        edge_backbones=edge_backbones(discs, method=settings.moment_curvature_method,
                                      n_points=settings.n_curve_points),
    )


def _check_gear_arguments(scene: str, members: Sequence[str], skids: bool, symmetric: bool) -> None:
    """Raise ValueError for an unknown scene, members that are not a non-empty subset of
    ("fwd", "rear"), skids without both members, or a half model of a pushover."""
    if scene not in SCENES:
        raise ValueError(f"scene must be one of {', '.join(repr(s) for s in SCENES)}; got {scene!r}.")
    unknown = sorted(set(members) - {"fwd", "rear"})
    if unknown or not members:
        raise ValueError(f"members must be a non-empty subset of ('fwd', 'rear'); got {tuple(members)!r}.")
    if skids and set(members) != {"fwd", "rear"}:
        raise ValueError("skids need both cross members; pass skids=False for a single-member model.")
    if symmetric and scene != "drop":
        raise ValueError(f"symmetric: the half model is a drop model; got scene {scene!r}.")


def _discretize_gear(geometry: GearGeometry, settings: ModelSettings, members: Sequence[str], *, skids: bool,
                     symmetric: bool) -> dict[str, MemberDiscretization]:
    """The discretizations of the gear's modelled members, in the geometry's order: the
    cross members in ``members`` (elements graded at their features), the skids at
    ``settings.skid_element_length`` [m] if ``skids``, the left half only if ``symmetric``."""
    discs: dict[str, MemberDiscretization] = {}
    for name, member in geometry.members.items():
        if name.endswith("_R") and symmetric:
            continue
        if name.startswith("skid"):
            if skids:
                discs[name] = discretize(member, settings, element_length=settings.skid_element_length)
        elif name.split("_")[0] in members:
            discs[name] = discretize(member, settings, grade_features=True)
    return discs


def _gear_timestep(beta: float, scene: str, timestep: float | None, max_timestep: float | None) -> float:
    """The gear model's step [s]: ``timestep`` if given, else DROP_STEP_FACTOR β for a drop
    (at most DROP_MAX_TIMESTEP) or β for a pushover (at most MAX_TIMESTEP); ``max_timestep``
    [s] overrides either bound."""
    if timestep is not None:
        return timestep
    if scene == "drop":
        return default_timestep(beta, DROP_MAX_TIMESTEP if max_timestep is None else max_timestep, DROP_STEP_FACTOR)
    return default_timestep(beta, MAX_TIMESTEP if max_timestep is None else max_timestep)


def _leg_extras(disc: MemberDiscretization, prefix: str, side: str, geometry: GearGeometry, *, skids: bool,
                friction: float, condim: int) -> dict[int, str]:
    """Extra elements of a cross member's bodies, by body index: the leg end's site (and,
    without skids, its contact shoe) and, on a rear member with dampers, the damper's site."""
    last = disc.n_bodies - 1
    end_point = disc.member.points[-1]
    end_origin = disc.hinge_points[last - 1]
    extra_end = f'{{indent}}<site name="{prefix}_{side}_end" pos="{_v(end_point - end_origin)}" size="0.01"/>'
    if not skids:
        extra_end += "\n" + _end_shoe(f"{prefix}_{side}_shoe", disc.member, disc.member.plane_normal, end_origin,
                                      friction=friction, condim=condim, rgba="0.2 0.2 0.2 1")
    extras = {last: extra_end}
    if prefix == "rear" and geometry.damper_top:
        damper_point = disc.member.point_at(geometry.damper_arc_length)
        j_damp = disc.body_index_at(geometry.damper_arc_length)
        damp_origin = disc.hinge_points[j_damp - 1] if j_damp > 0 else disc.member.points[0]
        site = f'{{indent}}<site name="rear_{side}_damper" pos="{_v(damper_point - damp_origin)}" size="0.012"/>'
        extras[j_damp] = extras[j_damp] + "\n" + site if j_damp in extras else site
    return extras


def _forward_chain(emitter: _Emitter, disc: MemberDiscretization, side: str, extra: dict[int, str],
                   geometry: GearGeometry, frame_origin: FloatArray, indent: str, *, symmetric: bool) -> str:
    """One forward half member, rooted at its fuselage attachment: its axial slide along the
    centre span, its pin (a pinned attachment), the attachment's site and both chains."""
    s_root = geometry.fwd_attachment_arc_length
    root = disc.body_index_at(s_root)
    root_origin = disc.member.point_at(s_root)
    attachment = geometry.attachments["fwd"]
    pinned = attachment in ("pinned", "pinned_axially_free")
    pin = _pinned_joint(f"fwd_{side}_attach", disc.member.plane_normal) if pinned else ""
    axial = _forward_axial_joint(disc, side, s_root, attachment, emitter.beta)
    root_joints = axial + ("\n" + pin if pin else "")
    site = f'{{indent}}<site name="fwd_{side}_attach" pos="0 0 0" size="0.012"/>'
    extra = {**extra, root: site + ("\n" + extra[root] if root in extra else "")}
    # half model: the centre segment's mass is shared with the carrier welded to it
    chain = _share_first_body(disc, 1.0 - SYMMETRY_CARRIER_MASS_FRACTION) if symmetric else disc
    return _root_xml(emitter, chain, f"fwd_{side}", root, root_origin, frame_origin, indent, root_joint=root_joints,
                     extra=extra)


def _forward_axial_joint(disc: MemberDiscretization, side: str, s_root: float, attachment: str, beta: float) -> str:
    """The forward half member's axial slide at its attachment (arc length ``s_root`` [m]).

    The central span between the two attachments is a chain of rigid segments: alone it
    could not bend without stretching (its chord shortens), so the welded span would lock
    and carry spurious axial forces. The tube's axial compliance over the half span b is
    lumped here: a slide along the span with stiffness 1 / ∫₀ᵇ ds / (E A(s)) [N/m] (E A / b
    for a uniform span; the two halves in series give half that), the sleeves and tapers in
    A(s), damping β k with β [s], and the half span's mass [kg] as armature. An axially free
    attachment (``pinned_axially_free``) lets the span slide: no axial stiffness. The slide
    runs along the span's chord (the centre straight's direction even where a bend starts at
    the attachment: the tangent there jumps to the arc's first chord).
    """
    areas, ds = _span_areas(disc.member, s_root)
    compliance = float(np.sum(ds / areas)) / disc.member.material.youngs_modulus
    k_axial = 0.0 if attachment == "pinned_axially_free" else 1.0 / compliance
    mass_half_span = disc.member.material.density * float(np.sum(areas * ds))
    span_axis = disc.member.point_at(s_root) - disc.member.points[0]
    span_axis = span_axis / np.linalg.norm(span_axis)
    return '{indent}' + (
        f'<joint name="fwd_{side}_axial" type="slide" axis="{_v(span_axis)}" '
        f'stiffness="{k_axial:.6g}" damping="{beta * k_axial:.6g}" armature="{mass_half_span:.6g}"/>'
    )


def _forward_centre(discs: dict[str, MemberDiscretization], symmetric: bool) -> tuple[list[str], _Connection]:
    """What closes the forward member at its centre: the weld of the two halves' centre
    bodies or, in the half model, the plane-of-symmetry carrier ``fwd_sym`` (a world body)
    and the weld of the left half's centre body to it."""
    left = discs["fwd_L"]
    centre = left.member.points[0]
    if symmetric:
        return [_symmetry_carrier("fwd_sym", left, centre)], _Connection("fwd_center", "fwd_L_b00", "fwd_sym", centre,
                                                                         centre)
    right = discs["fwd_R"]
    return [], _Connection("fwd_center", "fwd_L_b00", "fwd_R_b00", right.hinge_points[0], centre)


def _rear_chains(emitter: _Emitter, discs: dict[str, MemberDiscretization], extras: dict[str, dict[int, str]],
                 geometry: GearGeometry, frame_origin: FloatArray, indent: str, *, symmetric: bool) -> str:
    """The rear member: the centre body ``rear_center`` (body 0 of both halves merged, or of
    the left half alone in the half model) with its pin and site, and the halves' chains
    hanging from it."""
    left_disc = discs["rear_L"]
    mirror = None if symmetric else discs["rear_R"]
    centre = left_disc.member.points[0]
    # the pin's rotation (about the member-plane normal, x) is antisymmetric
    pinned = geometry.attachments["rear"] == "pinned" and not symmetric
    pin = _pinned_joint("rear_attach", left_disc.member.plane_normal) if pinned else ""
    site = '{indent}<site name="rear_attach" pos="0 0 0" size="0.012"/>'
    left = _chain_xml(emitter, left_disc, "rear_L", list(range(1, left_disc.n_bodies)), centre, indent + "    ",
                      outward=True, rgba="0.75 0.75 0.8 1", contact="", extra=extras["L"])
    rear_open = (
        f'{indent}<body name="rear_center" pos="{_v(centre - frame_origin)}">\n'
        + (pin.format(indent=indent + "  ") + "\n" if pin else "")
        + site.format(indent=indent + "  ") + "\n"
        + _merged_block(left_disc, mirror, centre, indent + "  ", rgba="0.6 0.6 0.7 1") + "\n"
        + left
    )
    if symmetric:
        return rear_open + f"\n{indent}</body>"
    right_disc = discs["rear_R"]
    right = _chain_xml(emitter, right_disc, "rear_R", list(range(1, right_disc.n_bodies)), right_disc.member.points[0],
                       indent + "  ", outward=True, rgba="0.75 0.75 0.8 1", contact="", extra=extras["R"])
    return rear_open + "\n" + right + f"\n{indent}</body>"


def _hang_skids(emitter: _Emitter, discs: dict[str, MemberDiscretization], sides: Sequence[str],
                gear_parts: list[str], *, friction: float, condim: int) -> tuple[list[str], list[_Connection]]:
    """``gear_parts`` with each skid hung under its forward leg's last body (a rigid saddle),
    its segments in contact with the ground at ``friction`` [-], and the welds of the rear
    saddles (each rear leg's last body to the skid body under it)."""
    parts = list(gear_parts)
    saddles = []
    for side in sides:
        disc = discs[f"skid_{side}"]
        fwd, rear = discs[f"fwd_{side}"], discs[f"rear_{side}"]
        fwd_end = fwd.member.points[-1]
        rear_end = rear.member.points[-1]
        s_fwd = float(fwd_end[0] - disc.member.points[0][0])
        s_rear = float(rear_end[0] - disc.member.points[0][0])
        root = disc.body_index_at(s_fwd)
        j_rear = disc.body_index_at(s_rear)
        contact = f' contype="1" conaffinity="0" condim="{condim}" friction="{friction} 0.005 0.0001"'
        skid_xml = _root_xml(emitter, disc, f"skid_{side}", root, fwd_end, fwd.hinge_points[-1], "",
                             rgba="0.3 0.3 0.32 1", contact=contact)
        fwd_last = f'<body name="fwd_{side}_b{fwd.n_bodies - 1:02d}"'
        for i, part in enumerate(parts):
            if fwd_last in part:
                parts[i] = _insert_child(part, fwd_last, skid_xml)
                break
        saddles.append(_Connection(
            f"rear_saddle_{side}", f"rear_{side}_b{rear.n_bodies - 1:02d}",
            f"skid_{side}_b{j_rear:02d}", _body_origin(disc, j_rear, root, fwd_end), rear_end,
        ))
    return parts, saddles


def _gear_fields(design: GearDesign, scene: str, dt: float, friction: float, settings: ModelSettings,
                 cone: str | None, connections: Sequence[_Connection]) -> dict[str, str]:
    """The template fields that the gear's drop and pushover scenes share: step ``dt`` [s],
    gravity [m/s²], ground contact, the loop-closing welds, friction solver and cone."""
    return {
        "model_name": xml_attribute(f"{design.name}-{scene}"),
        "timestep": f"{dt:.6g}",
        "gravity": f"{STANDARD_GRAVITY}",
        "friction": f"{friction}",
        "condim": str(_condim(friction, settings.friction_model)),
        "contact_solref": _solref(*CONTACT_SOLREF),
        "contact_solimp": _v(CONTACT_SOLIMP),
        "weld_solref": _solref(WELD_TIMECONST_STEPS * dt),
        "weld_solimp": _v(WELD_SOLIMP),
        "equality": "\n".join(_weld(c) for c in connections),
        # the drop's sliding is fast: the creep that noslip removes is negligible there
        # (load factor within 0.02 % with and without, 30 % cheaper)
        "noslip_iterations": str(NOSLIP_ITERATIONS if scene == "pushover" else 0),
        "impratio": f"{IMPRATIO:g}",
        "cone": cone or settings.cone or (DROP_CONE if scene == "drop" else "elliptic"),
    }


def _drop_fields(design: GearDesign, geometry: GearGeometry, members: Sequence[str], sides: Sequence[str],
                 gear_xml: str, world_bodies: Sequence[str], *, dampers: bool, symmetric: bool) -> dict[str, str]:
    """The drop scene's own fields: the fuselage (mass [kg], inertia [kg·m²], joints, box,
    belly sites), the world bodies, the gear under it and the rear dampers (tendons driven
    by motors), half of the mass and inertia in the half model."""
    fuselage_sites = [f'      <site name="belly_{i}" pos="{_v(p - geometry.cg)}" size="0.02"/>'
                      for i, p in enumerate(geometry.belly_points)]
    tendon, actuator = [], []
    if dampers and "rear" in members and geometry.damper_top:
        for side in sides:
            top = geometry.damper_top[side]
            fuselage_sites.append(f'      <site name="damper_top_{side}" pos="{_v(top - geometry.cg)}" size="0.012"/>')
            tendon.append(
                f'    <spatial name="damper_{side}" width="0.012" rgba="0.8 0.5 0.1 1">\n'
                f'      <site site="damper_top_{side}"/>\n      <site site="rear_{side}_damper"/>\n    </spatial>'
            )
            actuator.append(f'    <motor name="damper_{side}" tendon="damper_{side}" gear="1"/>')
    half = np.array([design.belly_half_length, design.belly_half_width, 0.25])
    belly_z = geometry.belly_points[0, 2] - geometry.cg[2]
    share = 0.5 if symmetric else 1.0
    return dict(
        mass=f"{share * design.mass:.9g}",
        inertia=_v((share * design.inertia_xx, share * design.inertia_yy, share * design.inertia_zz)),
        fuselage_joint=_fuselage_joints(symmetric),
        world_bodies="\n".join(world_bodies),
        cg=_v(geometry.cg),
        fuselage_half_size=_v(half),
        fuselage_box_pos=_v((0.0, 0.0, belly_z + half[2])),
        fuselage_sites="\n".join(fuselage_sites),
        gear=gear_xml,
        tendon="\n".join(tendon),
        actuator="\n".join(actuator),
    )


def _gear_pushover_fields(frame_origin: FloatArray, gear_xml: str) -> dict[str, str]:
    """The gear pushover scene's own fields: the gear hung from the driver body at
    ``frame_origin`` [m] under its position servo, the ground at z = 0."""
    return dict(
        ground_height="0",
        worldbody=_driver_body(frame_origin, gear_xml, mass=f"{DRIVER_MASS}", site_size=0.02),
        tendon="",
        actuator=_driver_servo(),
    )


def _gear_pushover_drive(members: Sequence[str]) -> PushoverDrive:
    """The gear pushover's drive: the driver's slide joint, every leg end a ground site, the
    first member's left end's travel along y reported."""
    ends = tuple(f"{p}_{side}_end" for p in members for side in ("L", "R"))
    return PushoverDrive(
        actuator="drive", kind="joint", ground_sites=ends, lateral_site=f"{members[0]}_L_end",
        lateral_direction=np.array([0.0, 1.0, 0.0]),
    )


def _driver_body(pos: FloatArray, children: str, *, mass: str, site_size: float) -> str:
    """The pushover driver: a world body at ``pos`` [m] on the vertical slide ``drive``
    (positive down), with a lumped inertial of ``mass`` (the attribute's text [kg]), the
    site ``driver`` of radius ``site_size`` [m], and ``children`` (its bodies, indented)."""
    return "\n".join([
        f'    <body name="driver" pos="{_v(pos)}">',
        '      <joint name="drive" type="slide" axis="0 0 -1" stiffness="0" damping="0"/>',
        f'      <inertial pos="0 0 0" mass="{mass}" diaginertia="1 1 1"/>',
        f'      <site name="driver" pos="0 0 0" size="{site_size:g}"/>',
        children,
        "    </body>",
    ])


def _driver_servo() -> str:
    """The position servo ``drive`` on the driver's slide: stiffness DRIVER_STIFFNESS [N/m],
    damping [N·s/m] at 0.7 of critical for DRIVER_MASS."""
    kv = 2.0 * 0.7 * math.sqrt(DRIVER_STIFFNESS * DRIVER_MASS)
    return f'    <position name="drive" joint="drive" kp="{DRIVER_STIFFNESS:.6g}" kv="{kv:.6g}"/>'


def _shoe_radius(member: TubeMember) -> float:
    """Radius of the contact shoe at the member's end: the tube's outer radius there [m]."""
    return 0.5 * float(member.outer_diameter_at(member.length))


def _end_shoe(name: str, member: TubeMember, normal: FloatArray, end_origin: FloatArray, *, friction: float,
              condim: int, rgba: str = "") -> str:
    """A short contact capsule across the member's end (along ``normal``, at least 0.12 m
    long), its radius :func:`_shoe_radius`, in the frame of the end's body at ``end_origin``
    [m], with ground ``friction`` [-]."""
    radius = _shoe_radius(member)
    axis = normal * max(0.06, 2 * radius)
    centre = member.points[-1] - end_origin
    colour = f' rgba="{rgba}"' if rgba else ""
    return (
        f'{{indent}}<geom name="{name}" type="capsule" fromto="{_v(centre - axis)} {_v(centre + axis)}" '
        f'size="{radius:.6g}" mass="0" friction="{friction} 0.005 0.0001"{colour} '
        f'contype="1" conaffinity="0" condim="{condim}"/>'
    )

SYMMETRY_CARRIER_MASS_FRACTION = 0.5
"""Share of the forward member's centre segment (body 0) that the half model's plane-of-
symmetry carrier ``fwd_sym`` takes over: the carrier is welded to the segment, so the two
move as one rigid body, and splitting the segment's mass and inertia (same centre of mass)
leaves that body exact. A carrier of its own light mass (0.1 of the segment) let the weld
open by 1.7e-4 rad, five times the full model's centre weld, and moved the deflections by
0.6 %."""


def _with_axial_compliance(member: TubeMember, supports: Sequence, horizontal: FloatArray) -> list:
    """``supports`` with the member's own axial stiffness between two that hold x rigidly.

    The lumped chain is rigid along its axis: on a straight span along x between two points
    held in x it cannot lengthen, so it would lock as it bends and carry spurious membrane
    tension (a fixed–fixed beam of 2.5 cm elements read 12 % stiff at 0.5 mm). The later
    support of each such pair holds x through the tube between them, 1 / ∫ ds / (E A(s)), as
    the gear's forward span does. A curved or inclined span between them does not lock (its
    bending changes the chord) and is left as it is. With three or more such supports in
    line, each later spring runs to the world, not to the support before it: the middle
    spans' membrane forces are then approximate.
    """
    from mjgear.gear.supports import Support

    rigid_x = sorted((s for s in supports if "x" in s.dofs and s.stiffness_of("x") is None), key=lambda s: s.arc_length)
    replaced = {}
    for previous, support in zip(rigid_x, rigid_x[1:]):
        tangents = member.tangent_at(np.linspace(previous.arc_length, support.arc_length, 64))
        if np.any(np.abs(tangents @ horizontal) < 1.0 - 1e-9):
            continue  # not a straight span along x: it does not lock
        areas, ds = _span_areas(member, support.arc_length, previous.arc_length)
        k_axial = member.material.youngs_modulus / float(np.sum(ds / areas))
        stiffness = {d: support.stiffness_of(d) for d in support.dofs if support.stiffness_of(d) is not None}
        stiffness["x"] = k_axial
        replaced[id(support)] = Support(support.arc_length, fixed=support.fixed, stiffness=stiffness)
    return [replaced.get(id(s), s) for s in supports]


SPAN_QUADRATURE = 200
"""Midpoint samples of the centre span for its axial stiffness and mass."""


def _span_areas(member: TubeMember, length: float, start: float = 0.0) -> tuple[FloatArray, FloatArray]:
    """Cross-section areas (tube and sleeves) at the midpoints of SPAN_QUADRATURE equal
    pieces of [``start``, ``length``] along ``member`` [m²], and the pieces' lengths [m]."""
    edges = np.linspace(start, length, SPAN_QUADRATURE + 1)
    middles = 0.5 * (edges[1:] + edges[:-1])
    return np.array([member.section_at(float(s)).area for s in middles]), np.diff(edges)


def _share_first_body(disc: MemberDiscretization, share: float) -> MemberDiscretization:
    """``disc`` with its body 0's mass and inertia scaled by ``share`` (centre of mass kept)."""
    mass, inertia = disc.body_mass.copy(), disc.body_inertia.copy()
    mass[0] *= share
    inertia[0] = inertia[0] * share
    return dataclasses.replace(disc, body_mass=mass, body_inertia=inertia)


def _fuselage_joints(symmetric: bool) -> str:
    """The fuselage's joints: free, or the half model's three planar joints."""
    if not symmetric:
        return '      <freejoint name="fuselage"/>'
    return "\n".join(
        f'      <joint name="fuselage_{name}" type="{kind}" axis="{axis}" stiffness="0" damping="0"/>'
        for name, kind, axis in (("x", "slide", "1 0 0"), ("z", "slide", "0 0 1"), ("pitch", "hinge", "0 1 0"))
    )


def _symmetry_carrier(name: str, disc: MemberDiscretization, centre: FloatArray) -> str:
    """A body at ``centre`` free in the x–z plane (slides along x and z, hinge about y):
    welded to a member's centre segment it imposes the plane-of-symmetry conditions (no
    displacement along y, no rotation about x or z). It carries
    SYMMETRY_CARRIER_MASS_FRACTION of that segment's mass and inertia, at the segment's
    centre of mass (frames are world-aligned at the reference pose)."""
    mass = SYMMETRY_CARRIER_MASS_FRACTION * float(disc.body_mass[0])
    tensor = SYMMETRY_CARRIER_MASS_FRACTION * disc.body_inertia[0]
    full = (tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 1], tensor[0, 2], tensor[1, 2])
    joints = "\n".join(
        f'      <joint name="{name}_{label}" type="{kind}" axis="{axis}" stiffness="0" damping="0"/>'
        for label, kind, axis in (("x", "slide", "1 0 0"), ("z", "slide", "0 0 1"), ("pitch", "hinge", "0 1 0"))
    )
    return (
        f'    <body name="{name}" pos="{_v(centre)}">\n{joints}\n'
        f'      <inertial pos="{_v(disc.body_com[0] - centre)}" mass="{mass:.9g}" fullinertia="{_v(full)}"/>\n'
        f'      <site name="{name}" pos="0 0 0" size="0.01"/>\n    </body>'
    )


def _insert_child(xml: str, opening: str, child: str) -> str:
    """Insert ``child`` (re-indented) just before the closing tag of the body that opens with ``opening``."""
    start = xml.index(opening)
    depth = 0
    position = start
    while True:
        next_open = xml.find("<body ", position + 1)
        next_close = xml.find("</body>", position + 1)
        if next_open != -1 and next_open < next_close:
            depth += 1
            position = next_open
        else:
            if depth == 0:
                line_start = xml.rfind("\n", 0, next_close) + 1
                indent = xml[line_start:next_close]
                block = "\n".join(indent + "  " + line for line in child.splitlines())
                return xml[:line_start] + block + "\n" + xml[line_start:]
            depth -= 1
            position = next_close


# --------------------------------------------------------------------------- standalone members
def member_pushover_model(
    member: TubeMember,
    *,
    settings: ModelSettings | None = None,
    support: str = "clamped",
    load: str = "dead",
    direction: Sequence[float] | None = None,
    friction: float = 0.35,
    damping_ratio: float = 0.01,
    timestep: float | None = None,
    max_timestep: float = MAX_TIMESTEP,
    load_arc_length: float | None = None,
) -> GeneratedModel:
    """MJCF of one standalone member for a pushover.

    Parameters
    ----------
    member : TubeMember
    support : {"clamped", "pinned"}
        The start (s = 0); "pinned" turns freely about the member-plane normal.
    load : {"dead", "ground"}
        ``dead``: the end is driven along ``direction`` (default: in the member
        plane, perpendicular to the axis at the end) and is free to move across it
        in the plane and to rotate. ``ground``: the end rests on the ground through
        a short contact shoe with ``friction`` and the *start* is driven down.
    load_arc_length : float, optional
        Dead load applied at this arc length [m] instead of the end.
    """
    _check_member_pushover_arguments(member, support, load, load_arc_length)
    settings = settings or ModelSettings()
    if load_arc_length is not None and 0.0 < float(load_arc_length) < member.length:  # the load on an edge
        member = dataclasses.replace(member, features=tuple(sorted(set(member.features) | {float(load_arc_length)})))
    disc = discretize(member, settings, grade_features=True, grade_start=True)
    beta = damping_coefficient(damping_ratio, first_mode_frequency(disc))
    dt = timestep if timestep is not None else default_timestep(beta, max_timestep)
    emitter = _Emitter(beta=beta, settings=settings)
    s_load = member.length if load_arc_length is None else float(load_arc_length)
    load_tangent = member.tangent_at(min(s_load, member.length - 1e-9))[0]
    load_direction = _load_direction(member.plane_normal, load_tangent, direction, load)
    extra = _load_sites(member, disc, s_load)
    pin = _pinned_joint("support", member.plane_normal) if support == "pinned" else ""
    if load == "dead":
        loading = _dead_loading(emitter, member, disc, extra, pin, s_load, load_tangent, load_direction)
    else:
        loading = _ground_loading(emitter, member, disc, extra, pin, friction=friction,
                                  condim=_condim(friction, settings.friction_model))
    fields = _standalone_pushover_fields(
        f"{member.name}-pushover", dt=dt, friction=friction, friction_model=settings.friction_model,
        contact_solref=_solref(*CONTACT_SOLREF), ground_height=loading.ground_height, worldbody=loading.world,
        tendon=loading.tendon, actuator=loading.actuator,
    )
    return GeneratedModel(
        xml=_fill("pushover", fields),
        scene="pushover",
        hinges=_hinge_table(emitter, settings.plastic_zone),
        timestep=dt,
        damping_coefficient=beta,
        discretizations={member.name: disc},
        drive=loading.drive,
        ground_friction=float(friction) if load == "ground" else 0.0,
        friction_model=settings.friction_model,
        friction_point=settings.friction_point,
        edge_backbones=edge_backbones({member.name: disc}, method=settings.moment_curvature_method,
                                      n_points=settings.n_curve_points),
    )


def _check_member_pushover_arguments(member: TubeMember, support: str, load: str,
                                     load_arc_length: float | None) -> None:
    """Raise ValueError for an unknown support or load, or a ``load_arc_length`` [m] with a
    ground load or outside (0, length]."""
    if support not in ("clamped", "pinned"):
        raise ValueError(f"support must be one of 'clamped', 'pinned'; got {support!r}.")
    if load not in ("dead", "ground"):
        raise ValueError(f"load must be one of 'dead', 'ground'; got {load!r}.")
    if load_arc_length is not None:
        if load != "dead":
            raise ValueError(f"load_arc_length applies to load='dead' only; got load={load!r}.")
        check_range(load_arc_length=load_arc_length, low=0.0, low_inclusive=False, high=member.length, unit="m")


def _load_direction(normal: FloatArray, load_tangent: FloatArray, direction: Sequence[float] | None,
                    load: str) -> FloatArray:
    """Unit direction of a dead load: ``direction`` normalized, or by default in the member
    plane, perpendicular to the axis at the load point, pointing down."""
    if direction is None:
        load_direction = np.cross(normal, load_tangent)
        if load == "dead" and load_direction[2] > 0:  # push down by default
            load_direction = -load_direction
        return load_direction
    load_direction = np.asarray(direction, dtype=float)
    return load_direction / np.linalg.norm(load_direction)


def _load_sites(member: TubeMember, disc: MemberDiscretization, s_load: float) -> dict[int, str]:
    """The sites ``end`` (the member's end) and ``load`` (arc length ``s_load`` [m]) by body
    index, in their bodies' frames of a chain rooted at the start."""
    start, end = member.points[0], member.points[-1]
    last = disc.n_bodies - 1
    end_origin = disc.hinge_points[last - 1]
    extra = {last: f'{{indent}}<site name="end" pos="{_v(end - end_origin)}" size="0.01"/>'}
    j_load = disc.body_index_at(s_load)
    load_origin = start if j_load == 0 else disc.hinge_points[j_load - 1]
    load_site = f'{{indent}}<site name="load" pos="{_v(member.point_at(s_load) - load_origin)}" size="0.01"/>'
    extra[j_load] = load_site + ("\n" + extra[j_load] if j_load in extra else "")
    return extra


@dataclass(frozen=True, eq=False)
class _PushoverLoading:
    """How a standalone member is held and loaded: its world bodies, tendon, actuator, the
    ground's height [m] and the drive."""

    world: str
    tendon: str
    actuator: str
    ground_height: float
    drive: PushoverDrive


def _dead_loading(emitter: _Emitter, member: TubeMember, disc: MemberDiscretization, extra: dict[int, str],
                  pin: str, s_load: float, load_tangent: FloatArray, load_direction: FloatArray) -> _PushoverLoading:
    """The dead load: the start held by the world body ``support`` (``pin`` its joint), the
    load point pulled along ``load_direction`` by a tendon under a position servo, the
    ground a metre below the member."""
    # A tendon to an anchor ANCHOR_DISTANCE ahead along the load pulls the end: the
    # load keeps its direction to within (end travel)/ANCHOR_DISTANCE.
    start, end = member.points[0], member.points[-1]
    chain = _root_xml(emitter, disc, member.name, 0, start, start, "      ", root_joint=pin, extra=extra,
                      name=f"{member.name}_b00")
    anchor = member.point_at(s_load) + ANCHOR_DISTANCE * load_direction
    world = (
        f'    <site name="anchor" pos="{_v(anchor)}" size="0.02"/>\n'
        f'    <body name="support" pos="{_v(start)}">\n{chain}\n    </body>'
    )
    servo = DRIVER_STIFFNESS / 2.0
    return _PushoverLoading(
        world=world,
        tendon='    <spatial name="load" width="0.004"><site site="load"/><site site="anchor"/></spatial>',
        actuator=f'    <position name="drive" tendon="load" kp="{servo:.6g}" kv="{TENDON_SERVO_BETA * servo:.6g}"/>',
        ground_height=float(min(member.points[:, 2].min(), end[2]) - 1.0),
        drive=PushoverDrive(actuator="drive", kind="tendon", rest_length=ANCHOR_DISTANCE,
                            lateral_site="load", lateral_direction=load_tangent),
    )


def _ground_loading(emitter: _Emitter, member: TubeMember, disc: MemberDiscretization, extra: dict[int, str],
                    pin: str, *, friction: float, condim: int) -> _PushoverLoading:
    """The ground load: the end on the ground through a contact shoe with ``friction`` [-],
    the start hung from the driver body (``pin`` its joint) and driven down by its servo."""
    start, end = member.points[0], member.points[-1]
    last = disc.n_bodies - 1
    shoe = _end_shoe("shoe", member, member.plane_normal, disc.hinge_points[last - 1], friction=friction, condim=condim)
    extra = {**extra, last: extra[last] + "\n" + shoe}
    chain = _root_xml(emitter, disc, member.name, 0, start, start, "      ", root_joint=pin, extra=extra,
                      name=f"{member.name}_b00")
    world = _driver_body(start, "\n".join("  " + line for line in chain.splitlines()), mass=f"{DRIVER_MASS}",
                         site_size=0.015)
    horizontal = end - start
    horizontal[2] = 0.0
    norm = float(np.linalg.norm(horizontal))
    return _PushoverLoading(
        world=world,
        tendon="",
        actuator=_driver_servo(),
        ground_height=float(end[2] - _shoe_radius(member)),
        drive=PushoverDrive(actuator="drive", kind="joint", ground_sites=("end",), lateral_site="end",
                            lateral_direction=horizontal / norm if norm > 0 else np.array([1.0, 0.0, 0.0])),
    )


def _standalone_pushover_fields(model_name: str, *, dt: float, friction: float, friction_model: str,
                                contact_solref: str, ground_height: float, worldbody: str, equality: str = "",
                                tendon: str = "", actuator: str = "") -> dict[str, str]:
    """The pushover template's fields for a standalone member: step ``dt`` [s], ground
    contact (``friction`` [-], ``contact_solref``, the ground at ``ground_height`` [m]),
    the world bodies, equalities, tendon and actuator, Coulomb friction on an elliptic cone."""
    return {
        "model_name": xml_attribute(model_name),
        "timestep": f"{dt:.6g}",
        "friction": f"{friction}",
        "condim": str(_condim(friction, friction_model)),
        "contact_solref": contact_solref,
        "contact_solimp": _v(CONTACT_SOLIMP),
        "ground_height": f"{ground_height:.9g}",
        "worldbody": worldbody,
        "weld_solref": _solref(WELD_TIMECONST_STEPS * dt),
        "weld_solimp": _v(WELD_SOLIMP),
        "equality": equality,
        "noslip_iterations": str(NOSLIP_ITERATIONS),
        "impratio": f"{IMPRATIO:g}",
        "cone": "elliptic",
        "tendon": tendon,
        "actuator": actuator,
    }

SHOE_TIMECONST_STEPS = 2.0
"""The ground contact's time constant in steps, on a member on supports (both the ground's
and the shoe's: MuJoCo averages the two geoms' solref). The drop's (CONTACT_SOLREF) let the
light end segment sink into the ground by a quarter of a millimetre under 1.5 kN, a
support about as stiff as the beam, and more the lighter the segments; at two steps (the
least MuJoCo keeps stable) it sinks 10⁴ times less, and the ground is a rigid support."""
SUPPORT_MASS = 0.2
"""Mass of a support's body [kg]: the joints of its free or elastic dofs need one (the
pushover is quasi-static; it adds to the member point's inertia only)."""


def member_support_model(
    member: TubeMember,
    supports: Sequence,
    drive_arc_length: float,
    *,
    settings: ModelSettings | None = None,
    friction: float = 0.35,
    damping_ratio: float = 0.01,
    timestep: float | None = None,
    max_timestep: float = MAX_TIMESTEP,
    driver_mass: float = DRIVER_MASS,
    servo: bool = True,
) -> GeneratedModel:
    """MJCF of one standalone member on supports of its own, driven down at one point, its far
    end on the ground (:func:`mjgear.analyses.pushover.pushover` with ``supports``).

    ``driver_mass`` [kg] and ``servo`` = False make the driver a free-falling lumped mass
    on its vertical slide (:func:`mjgear.analyses.member_drop.member_drop`).

    The member's root body is free; each :class:`mjgear.gear.supports.Support` is a body at its
    point, welded to the member there, with a slide or hinge joint for each in-plane dof it
    leaves free (``x`` along the member plane's horizontal axis, ``z``, ``rot`` about the
    plane's normal) or holds elastically (the joint's stiffness): the out-of-plane dofs are
    held. The drive point is a driver body welded to the member, on a vertical slide under a
    stiff position servo, free in ``x`` and ``rot`` unless a support at the same point holds
    them. The far end stands on the ground through a short shoe with ``friction``. Support and
    drive points become element edges (sharing one with a sleeve end within MIN_EDGE_GAP).

    Raises
    ------
    ValueError
        A support or the drive point outside the member, two supports at one point, or a
        support holding ``z`` at the drive point (its z is driven).
    """
    settings = settings or ModelSettings()
    supports = _checked_supports(member, supports, drive_arc_length)
    positions = {s.arc_length for s in supports}
    member = dataclasses.replace(member, features=tuple(sorted(set(member.features) | positions
                                                               | {float(drive_arc_length)})))
    normal, horizontal = _in_plane_axes(member)
    supports = _with_axial_compliance(member, supports, horizontal)
    at_drive = [s for s in supports if abs(s.arc_length - drive_arc_length) < 1e-12]
    disc = discretize(member, settings, grade_features=True, grade_start=True)
    beta = damping_coefficient(damping_ratio, first_mode_frequency(disc))
    # short elements do not shorten the step: with the armature floor (ARMATURE_FLOOR_LENGTH)
    # a support's weld to a light segment is stable and accurate at the default step
    dt = timestep if timestep is not None else default_timestep(beta, max_timestep)
    emitter = _Emitter(beta=beta, settings=settings)
    root = disc.body_index_at(drive_arc_length)
    driven = _DrivenMember(member=member, disc=disc, root=root,
                           root_origin=member.points[0] if root == 0 else disc.hinge_points[root - 1],
                           normal=normal, horizontal=horizontal)
    chain = _driven_chain(emitter, driven, drive_arc_length, at_drive[0] if at_drive else None, friction=friction,
                          condim=_condim(friction, settings.friction_model))
    world = [_driver_body(member.point_at(drive_arc_length), chain, mass=f"{driver_mass:.9g}", site_size=0.015)]
    welds = []
    for i, support in enumerate(s for s in supports if s not in at_drive):
        body, weld = _support_body(driven, i, support)
        world.append(body)
        welds.append(weld)
    fields = _standalone_pushover_fields(
        f"{member.name}-supported-pushover", dt=dt, friction=friction, friction_model=settings.friction_model,
        contact_solref=_solref(SHOE_TIMECONST_STEPS * dt),  # the ground and the shoe (MuJoCo mixes the two)
        ground_height=float(member.points[-1][2] - _shoe_radius(member)), worldbody="\n".join(world),
        equality="\n".join(welds), actuator=_driver_servo() if servo else "",
    )
    return GeneratedModel(
        xml=_fill("pushover", fields),
        scene="pushover",
        hinges=_hinge_table(emitter, settings.plastic_zone),
        timestep=dt,
        damping_coefficient=beta,
        discretizations={member.name: disc},
        drive=PushoverDrive(actuator="drive", kind="joint", lateral_site="end",
                            lateral_direction=horizontal, drive_site="driver", plane_normal=normal,
                            moment_sign=np.where(np.arange(disc.n_hinges) < root, -1.0, 1.0)),
        ground_friction=float(friction),
        friction_model=settings.friction_model,
        friction_point=settings.friction_point,
        edge_backbones=edge_backbones({member.name: disc}, method=settings.moment_curvature_method,
                                      n_points=settings.n_curve_points),
    )


def _checked_supports(member: TubeMember, supports: Sequence, drive_arc_length: float) -> list:
    """``supports`` as a list, checked against the member and the drive point (arc lengths [m]).

    Raises TypeError for an item that is not a :class:`mjgear.gear.supports.Support`, and
    ValueError for a support or the drive point outside the member, two supports at one
    point, or a support holding ``z`` at the drive point.
    """
    from mjgear.gear.supports import Support

    length = member.length
    check_range(drive_arc_length=drive_arc_length, low=0.0, high=length, unit="m")
    supports = list(supports)
    for support in supports:
        if not isinstance(support, Support):
            raise TypeError(f"supports must be Support objects; got {type(support).__name__}.")
        check_range(support_arc_length=support.arc_length, low=0.0, high=length, unit="m")
    positions = [s.arc_length for s in supports]
    if len(set(positions)) != len(positions):
        raise ValueError(f"two supports at one arc length: {sorted(positions)} m; give one Support per point.")
    at_drive = [s for s in supports if abs(s.arc_length - drive_arc_length) < 1e-12]
    if at_drive and "z" in at_drive[0].dofs:
        raise ValueError(f"the support at the drive point (arc length {drive_arc_length:g} m) holds z, which the "
                         "drive moves: hold x or rot there, or drive another point.")
    return supports


def _in_plane_axes(member: TubeMember) -> tuple[FloatArray, FloatArray]:
    """The member plane's unit normal and its horizontal in-plane axis ``x``, pointing from
    the start towards the end; ValueError for a horizontal plane."""
    normal = member.plane_normal / np.linalg.norm(member.plane_normal)
    start, end = member.points[0], member.points[-1]
    horizontal = np.cross(normal, np.array([0.0, 0.0, 1.0]))
    if np.linalg.norm(horizontal) < 1e-9:
        raise ValueError("the member's plane is horizontal: its in-plane dofs have no vertical.")
    horizontal /= np.linalg.norm(horizontal)
    if float((end - start) @ horizontal) < 0.0:
        horizontal = -horizontal  # x points from the start towards the end
    return normal, horizontal


@dataclass(frozen=True, eq=False)
class _DrivenMember:
    """A standalone member whose chain is rooted at the drive point's body ``root`` (frame
    origin ``root_origin`` [m]), with its plane's unit ``normal`` and in-plane ``horizontal``."""

    member: TubeMember
    disc: MemberDiscretization
    root: int
    root_origin: FloatArray
    normal: FloatArray
    horizontal: FloatArray

    def body_at(self, s: float) -> tuple[str, FloatArray]:
        """Name and frame origin [m] of the body containing arc length ``s`` [m]."""
        j = self.disc.body_index_at(s)
        return f"{self.member.name}_b{j:02d}", _body_origin(self.disc, j, self.root, self.root_origin)


def _dof_joints(driven: _DrivenMember, prefix: str, free: Sequence[str], springs: dict[str, float],
                pos: FloatArray | None = None) -> list[str]:
    """Joints ``{prefix}_{dof}`` for the in-plane dofs left free or elastic (stiffness
    ``springs`` [N/m or N·m/rad]), about the point ``pos`` [m] of their body."""
    pos = np.zeros(3) if pos is None else pos
    out = []
    for dof in ("x", "z", "rot"):
        if dof in free or dof in springs:
            kind, axis = ("slide", driven.horizontal) if dof == "x" else ("slide", np.array([0.0, 0.0, 1.0])) \
                if dof == "z" else ("hinge", driven.normal)
            out.append(f'        <joint name="{prefix}_{dof}" type="{kind}" pos="{_v(pos)}" axis="{_v(axis)}" '
                       f'stiffness="{springs.get(dof, 0.0):.9g}" damping="0" armature="0.01"/>')
    return out


def _driven_chain(emitter: _Emitter, driven: _DrivenMember, drive_arc_length: float, held, *, friction: float,
                  condim: int) -> str:
    """The member hung from the driver: its body at the drive point is the root of its chain,
    on the driver's vertical slide, with joints for the dofs left free there (x, rot) or held
    elastically by the support ``held`` there (None: none); its end's site and contact shoe."""
    member, disc, root, root_origin = driven.member, driven.disc, driven.root, driven.root_origin
    last = disc.n_bodies - 1
    end_origin = _body_origin(disc, last, root, root_origin)
    extra = {last: (f'{{indent}}<site name="end" pos="{_v(member.points[-1] - end_origin)}" size="0.01"/>\n'
                    + _end_shoe("shoe", member, driven.normal, end_origin, friction=friction, condim=condim))}
    drive_point = member.point_at(drive_arc_length)
    free = [d for d in ("x", "rot") if held is None or d not in held.dofs]
    springs = {} if held is None else {d: held.stiffness_of(d) for d in held.dofs if held.stiffness_of(d) is not None}
    # the root's joints turn about the drive point, not about the body's origin (a hinge
    # there would move the load half an element towards it)
    root_joints = "\n".join("{indent}" + line.strip()
                            for line in _dof_joints(driven, "driver", free, springs, pos=drive_point - root_origin))
    return _root_xml(emitter, disc, member.name, root, root_origin, drive_point, "      ", root_joint=root_joints,
                     extra=extra, name=f"{member.name}_b{root:02d}")


def _support_body(driven: _DrivenMember, i: int, support) -> tuple[str, str]:
    """Support ``i``: a world body ``support_{i}`` at its point [m] (mass SUPPORT_MASS [kg])
    with joints for the x and z it leaves free or holds elastically, and its equality to the
    member: a weld if it holds the rotation, else a connect (rotations free)."""
    point = driven.member.point_at(support.arc_length)
    free_here = [d for d in ("x", "z") if d not in support.dofs]  # a free rot is the connect's
    springs_here = {d: support.stiffness_of(d) for d in support.dofs if support.stiffness_of(d) is not None}
    body = "\n".join([f'    <body name="support_{i}" pos="{_v(point)}">',
                      f'      <inertial pos="0 0 0" mass="{SUPPORT_MASS}" diaginertia="1e-4 1e-4 1e-4"/>',
                      *[line[2:] for line in _dof_joints(driven, f"support_{i}", free_here, springs_here)],
                      f'      <site name="support_{i}" pos="0 0 0" size="0.012"/>', "    </body>"])
    name, origin = driven.body_at(support.arc_length)
    # rot free: a connect (a ball joint: the translations held, the rotations free; the
    # out-of-plane ones are held by the rest of the member); rot held: a weld. A hinge
    # on the support body welded to a light segment went unstable at elements of 5 cm.
    # (MuJoCo takes a weld's anchor in body2's frame, a connect's in body1's)
    if "rot" in support.dofs:
        return body, f'    <weld name="support_{i}" body1="support_{i}" body2="{name}" anchor="{_v(point - origin)}"/>'
    return body, f'    <connect name="support_{i}" body1="support_{i}" body2="{name}" anchor="0 0 0"/>'
