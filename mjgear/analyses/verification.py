"""Verification suite: canonical problems with independent answers (``mjgear verify``).

Like the verification manuals of finite-element codes, every case runs through
the same code paths as a design study (geometry → MJCF → MuJoCo with the plastic
hinge callback) and is compared with an answer computed another way:

1. Elastic cantilever tube: tip stiffness vs 3EI/L³, first frequency vs
   3.516 √(EI/(m L⁴)) (Euler–Bernoulli).
2. Elastic–plastic cantilever (76.2 × 6.35 mm, L = 0.8 m, Al 7075-T6) pushed to
   0.08 m tip deflection and back, vs the large-deflection elastica with the exact
   fibre M(κ) and elastic unloading (:mod:`mjgear.analyses.elastica`, a scipy solve).
3. An arched member (the prototype's forward half axis, clamped at the top)
   standing on the ground, pushed down: elastic stiffness frictionless and with
   friction 0.35 (sliding) vs a linear curved-frame solution by the unit-load
   method, with and without the bend flexibility factor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from mjgear.analyses import elastica as _elastica
from mjgear.gear.axis import cross_member_axis
from mjgear.gear.geometry import ModelSettings, TubeMember
from mjgear.structure.library import get_material
from mjgear.structure.materials import Material
from mjgear.model.mjcf import member_pushover_model
from mjgear.structure.section import TubeSection, bend_flexibility_factor, moment_curvature
from mjgear.model.modes import hinge_frequencies
from mjgear.analyses.pushover import pushover

FloatArray = npt.NDArray[np.float64]

REFERENCE_TUBE = (0.0762, 0.0635)  # outer, inner diameter [m]
CANTILEVER_LENGTH = 0.8  # [m]
VERIFICATION_ELEMENT_LENGTH = 0.04  # 20 elements on the cantilever [m]
PLASTIC_TIP_DEFLECTION = 0.08  # [m]
ARCH_PUSH = 0.004  # elastic push of the arch [m]
ARCH_FRICTION = 0.35

TOLERANCES: dict[tuple[str, str], float] = {
    # Euler–Bernoulli closed forms; the hinge chain's discretization error is −1/(4N²)
    # (−0.06 % at N = 20) on the stiffness
    ("1 elastic cantilever", "tip stiffness"): 0.01,
    ("1 elastic cantilever", "first frequency"): 0.01,
    # the elastica with the fibre M(κ): the plastic zone is resolved by 20 hinges
    ("2 plastic cantilever", "load at 0.08 m"): 0.02,
    ("2 plastic cantilever", "permanent tip deflection"): 0.05,
    # the linear curved frame: friction, contact compliance and discretization
    ("3 arch on ground", "stiffness μ = 0, k = B31.3"): 0.02,
    ("3 arch on ground", "stiffness μ = 0.35, k = B31.3"): 0.02,
    ("3 arch on ground", "stiffness μ = 0, k = 1"): 0.02,
    ("3 arch on ground", "stiffness μ = 0.35, k = 1"): 0.02,
    ("3 arch on ground", "friction / frictionless stiffness"): 0.02,
    ("3 arch on ground", "stiffness ratio k = B31.3 / k = 1"): 0.02,
}
"""Relative tolerance of every compared quantity, by (case, quantity)."""


@dataclass(frozen=True)
class VerificationRow:
    """One compared quantity."""

    case: str
    quantity: str
    value: float
    reference: float
    tolerance: float  # relative
    unit: str = ""

    @classmethod
    def compared(cls, case: str, quantity: str, value: float, reference: float, unit: str = "") -> VerificationRow:
        """A row with its tolerance from :data:`TOLERANCES`."""
        return cls(case, quantity, float(value), float(reference), TOLERANCES[(case, quantity)], unit)

    @property
    def error(self) -> float:
        """Relative error (value − reference)/|reference| [-]."""
        return (self.value - self.reference) / abs(self.reference)

    @property
    def passed(self) -> bool:
        return bool(abs(self.error) <= self.tolerance)


def _material() -> Material:
    return get_material("Al7075-T6")


def _cantilever(material: Material) -> TubeMember:
    outer, inner = REFERENCE_TUBE
    return TubeMember.straight(CANTILEVER_LENGTH, outer, inner, material, name="cantilever")


def elastic_cantilever(material: Material | None = None) -> list[VerificationRow]:
    """Case 1: elastic tip stiffness and first bending frequency of a cantilever tube."""
    material = material or _material()
    member = _cantilever(material)
    settings = ModelSettings(element_length=VERIFICATION_ELEMENT_LENGTH)
    section = TubeSection(*REFERENCE_TUBE)
    ei = material.youngs_modulus * section.second_moment
    length = CANTILEVER_LENGTH
    curve = pushover(member, 0.002, settings=settings, plastic=False, unload=False)
    stiffness = curve.force[curve.loading][-1] / curve.displacement[curve.loading][-1]
    # first frequency of the generated MuJoCo model: K φ = ω² M φ on its hinge dofs,
    # M from MuJoCo's own mass matrix (segment masses, inertias and armature)
    omega = float(hinge_frequencies(member_pushover_model(member, settings=settings))[0])
    mass_per_length = section.mass_per_length(material.density)
    return [
        VerificationRow.compared("1 elastic cantilever", "tip stiffness", stiffness, 3 * ei / length**3, "N/m"),
        VerificationRow.compared(
            "1 elastic cantilever", "first frequency", omega / (2 * math.pi),
            3.516 * math.sqrt(ei / (mass_per_length * length**4)) / (2 * math.pi), "Hz",
        ),
    ]


def plastic_cantilever(material: Material | None = None) -> list[VerificationRow]:
    """Case 2: elastic–plastic cantilever to 0.08 m and back vs the elastica."""
    material = material or _material()
    member = _cantilever(material)
    settings = ModelSettings(element_length=VERIFICATION_ELEMENT_LENGTH)
    curve = pushover(member, PLASTIC_TIP_DEFLECTION, settings=settings)
    backbone = moment_curvature(TubeSection(*REFERENCE_TUBE), material, "fiber")
    reference = _elastica.cantilever_tip_load(backbone, CANTILEVER_LENGTH, PLASTIC_TIP_DEFLECTION)
    d = curve.displacement[curve.loading]
    f = curve.force[curve.loading]
    load = float(np.interp(PLASTIC_TIP_DEFLECTION, d, f))
    return [
        VerificationRow.compared("2 plastic cantilever", "load at 0.08 m", load, reference.load, "N"),
        VerificationRow.compared(
            "2 plastic cantilever", "permanent tip deflection", curve.residual_deflection,
            reference.residual_tip_deflection, "m",
        ),
    ]


def reference_arch(material: Material | None = None) -> TubeMember:
    """The prototype's forward half axis as a standalone 76.2 × 6.35 mm tube, top at s = 0."""
    material = material or _material()
    path, _ = cross_member_axis(
        prefix="fwd", center_half_length=0.45, bend_radius=0.15, lower_bend_radius=0.10, tread=2.2, height=0.45
    )
    return TubeMember.from_points(
        path.points, REFERENCE_TUBE[0], REFERENCE_TUBE[1], material, name="arch", bends=path.bends, features=path.corners
    )


def frame_end_flexibility(
    member: TubeMember, *, bend_flexibility: bool = True, contact_offset: float = 0.0, n: int = 20001,
    drive_arc_length: float | None = None,
) -> FloatArray:
    """Linear flexibility of a planar curved member clamped at s = 0, at its end [m/N].

    With ``drive_arc_length`` s_d [m]: the member on a symmetry-plane support at s = 0 (x and
    rotation held, z free) driven down at s_d (z held there), as ``pushover(member,
    supports=[Support(0, fixed="x rot")], drive_arc_length=s_d)`` runs it; the vertical entry is
    then of the end's displacement relative to the drive point (the pushover's deflection). The
    drive's reaction takes the end's vertical force, so between s = 0 and s_d the unit vertical
    end force's moment is u(L) − u(s_d), constant (no shear there).

    Unit-load method on bending (axial and shear strains neglected, slender tube):
    f_ij = ∫ m_i m_j / (EI/k) ds, with m_i the moment of a unit end force along
    the in-plane horizontal (i = 0) or vertical (i = 1) direction, and k the bend
    flexibility factor inside bends. The horizontal (friction) force acts
    ``contact_offset`` [m] below the axis, at the bottom of the end shoe.
    """
    s = np.linspace(0.0, member.length, n)
    points = member.point_at(s)
    horizontal = points[-1] - points[0]
    horizontal[2] = 0.0
    horizontal /= np.linalg.norm(horizontal)
    u = (points - points[0]) @ horizontal
    v = points[:, 2]
    e = member.material.youngs_modulus
    ei = np.array([e * member.section_at(x).second_moment for x in s[:: max(1, n // 2000)]])
    ei = np.interp(s, s[:: max(1, n // 2000)], ei)
    k = np.ones_like(s)
    if bend_flexibility:
        for a, b, radius in member.bends:
            inside = (s >= a) & (s <= b)
            k[inside] = bend_flexibility_factor(member.section_at(0.5 * (a + b)), radius)
    m_u = -(v[-1] - contact_offset - v)  # unit horizontal force at the contact point
    m_v = u[-1] - u  # unit vertical force at the end
    if drive_arc_length is not None:  # ... reacted at the drive point, not at s = 0
        u_drive = float(np.interp(drive_arc_length, s, u))
        m_v = np.where(s < drive_arc_length, u[-1] - u_drive, m_v)
    w = k / ei
    f = np.array([[np.trapezoid(m_u * m_u * w, s), np.trapezoid(m_u * m_v * w, s)],
                  [np.trapezoid(m_v * m_u * w, s), np.trapezoid(m_v * m_v * w, s)]])
    return f


def frame_ground_stiffness(flexibility: FloatArray, friction: float) -> float:
    """Vertical stiffness of the member end on the ground [N/m], with Coulomb friction.

    The end slides (H = ∓ μ V against the sliding it would do) if the stick force ratio
    |f_uv/f_uu| exceeds μ, otherwise it sticks (H = −f_uv/f_uu V).
    """
    f_uu, f_uv, f_vv = flexibility[0, 0], flexibility[0, 1], flexibility[1, 1]
    if abs(f_uv / f_uu) <= friction:
        return 1.0 / (f_vv - f_uv**2 / f_uu)
    return 1.0 / (f_vv - friction * abs(f_uv))


def frame_ground_unloading(flexibility: FloatArray, friction: float) -> tuple[float, float, float]:
    """Unloading of the member end on the ground after sliding outward under load (linear
    frame, Coulomb friction): (stick stiffness [N/m], slide-back stiffness [N/m], the load
    fraction V/V0 where the end starts sliding back [-]).

    On loading the end slid (|f_uv/f_uu| = |r| > μ) with H = ∓μV. Unloading from V0, the
    end first sticks: u = f_uu H + f_uv V stays fixed, so dH = −r dV, and the vertical
    stiffness is 1/(f_vv − f_uv²/f_uu). H/V then swings from −μ sign r towards +μ sign r,
    which it reaches at V/V0 = (|r| − μ)/(|r| + μ); below that the end slides back inward
    with H = ±μV and stiffness 1/(f_vv + μ|f_uv|). Elastic throughout, the path returns to
    the origin (no residual), the loop's area is the friction's work.

    Raises
    ------
    ValueError
        If the end would stick on loading (|r| ≤ μ): nothing slides, nothing to unload.
    """
    f_uu, f_uv, f_vv = flexibility[0, 0], flexibility[0, 1], flexibility[1, 1]
    r = abs(f_uv / f_uu)
    if r <= friction:
        raise ValueError(f"the end sticks on loading (|f_uv/f_uu| = {r:.4g} ≤ μ = {friction:.4g}).")
    return 1.0 / (f_vv - f_uv**2 / f_uu), 1.0 / (f_vv + friction * abs(f_uv)), (r - friction) / (r + friction)


def arch_on_ground(material: Material | None = None) -> list[VerificationRow]:
    """Case 3: elastic stiffness of the arch on the ground, frictionless and with friction."""
    material = material or _material()
    arch = reference_arch(material)
    shoe = 0.5 * REFERENCE_TUBE[0]  # the end shoe's radius: friction acts at its bottom
    rows = []
    measured = {}
    frames = {flexible: frame_end_flexibility(arch, bend_flexibility=flexible, contact_offset=shoe) for flexible in (True, False)}
    for flexible in (True, False):
        settings = ModelSettings(element_length=VERIFICATION_ELEMENT_LENGTH, bend_flexibility=flexible)
        flexibility = frames[flexible]
        label = "k = B31.3" if flexible else "k = 1"
        for friction in (0.0, ARCH_FRICTION):
            curve = pushover(arch, ARCH_PUSH, friction=friction, settings=settings, plastic=False, unload=False)
            d = curve.displacement[curve.loading]
            f = curve.force[curve.loading]
            stiffness = float(f[-1] / d[-1])
            measured[(flexible, friction)] = stiffness
            rows.append(VerificationRow.compared(
                "3 arch on ground", f"stiffness μ = {friction:g}, {label}", stiffness,
                frame_ground_stiffness(flexibility, friction), "N/m",
            ))
    # the friction case is stiffer; bend flexibility softens the arch (both as in the frame solution)
    rows.append(VerificationRow.compared(
        "3 arch on ground", "friction / frictionless stiffness", measured[(True, ARCH_FRICTION)] / measured[(True, 0.0)],
        frame_ground_stiffness(frames[True], ARCH_FRICTION) / frame_ground_stiffness(frames[True], 0.0),
    ))
    rows.append(VerificationRow.compared(
        "3 arch on ground", "stiffness ratio k = B31.3 / k = 1", measured[(True, 0.0)] / measured[(False, 0.0)],
        frame_ground_stiffness(frames[True], 0.0) / frame_ground_stiffness(frames[False], 0.0),
    ))
    return rows


CASES = {"1": elastic_cantilever, "2": plastic_cantilever, "3": arch_on_ground}


def run_verification(cases: tuple[str, ...] = ("1", "2", "3")) -> list[VerificationRow]:
    """Run the chosen cases; returns all rows."""
    unknown = sorted(set(cases) - set(CASES))
    if unknown:
        raise ValueError(f"unknown verification case(s) {unknown}; valid cases are {sorted(CASES)}.")
    rows: list[VerificationRow] = []
    for case in cases:
        rows.extend(CASES[case]())
    return rows

