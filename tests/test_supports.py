"""A standalone member on supports of its own (issue #15, in part): ``pushover(member,
supports=[Support(...)], drive_arc_length=...)`` against beam theory.

Elastic straight tubes (76.2 × 63.5 mm, 7075-T6, EI = 3.72e5 N·m², L = 1 m) at 5 cm
elements, where the lumped hinges are within 1 % of beam theory for every case here
(measured: simply supported +0.21 %, propped cantilever +0.19 %, fixed–fixed +0.90 %,
half beam +0.38 %; at 2.5 cm +0.06 %, +0.04 %, +0.22 %: the lumped model's O(l²) error).
Bars: 0.5 % on stiffnesses, as the issue asks of the half-beam comparison, 1 % for the
fixed–fixed beam (its O(l²) error at 5 cm); 1 % on moments, rotations and the spring (one
more quantity read off the same records).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mjgear import Support
from mjgear.gear.geometry import ModelSettings, TubeMember
from mjgear.structure.library import get_material
from mjgear.analyses.pushover import initial_stiffness, pushover

MATERIAL = get_material("Al7075-T6")
D, d, L = 0.0762, 0.0635, 1.0
EI = MATERIAL.youngs_modulus * math.pi * (D**4 - d**4) / 64.0  # [N·m²]
SETTINGS = ModelSettings(bend_flexibility=False, element_length=0.05)
BEAM = TubeMember.straight(L, D, d, MATERIAL)
HALF = TubeMember.straight(L / 2, D, d, MATERIAL)


def _elastic(member, stroke, supports, drive):
    """The loading branch only: an elastic member's unloading retraces it."""
    return pushover(member, stroke, friction=0.0, supports=supports, drive_arc_length=drive, plastic=False,
                    settings=SETTINGS, unload=False)


# ======================================================================= the Support object


def test_a_support_names_the_dofs_it_holds():
    assert Support(0.0).dofs == ("x", "z", "rot")  # clamped by default
    assert Support(0.2, fixed="rot x").fixed == "x rot"  # in DOFS order
    assert Support(0.2, fixed="z", stiffness=1e6).stiffness_of("z") == 1e6
    assert Support(0.2, fixed="x z", stiffness={"z": 5e5}).stiffness_of("x") is None  # rigid where not given
    with pytest.raises(ValueError, match=r"fixed must name the held dofs, space-separated, from x, z, rot \(each "
                                         r"once\); got 'y'"):
        Support(0.0, fixed="y")
    with pytest.raises(ValueError, match="got 'x x'"):
        Support(0.0, fixed="x x")
    with pytest.raises(ValueError, match=r"stiffness names 'rot', which the support does not hold"):
        Support(0.0, fixed="z", stiffness={"rot": 1.0})
    with pytest.raises(ValueError, match=r"stiffness_z must be in \(0, inf\) N/m; got -1"):
        Support(0.0, fixed="z", stiffness=-1.0)
    with pytest.raises(ValueError, match=r"arc_length must be in \[0, inf\) m; got -0.1"):
        Support(-0.1)


def test_supported_pushovers_refuse_what_cannot_be_built():
    with pytest.raises(ValueError, match="supports need drive_arc_length"):
        pushover(BEAM, 0.001, supports=[Support(0.0)])
    with pytest.raises(ValueError, match="drive_arc_length applies with supports only"):
        pushover(BEAM, 0.001, drive_arc_length=0.5)
    with pytest.raises(ValueError, match=r"holds z, which the drive moves"):
        pushover(BEAM, 0.001, supports=[Support(0.5, fixed="z")], drive_arc_length=0.5)
    with pytest.raises(ValueError, match="two supports at one arc length"):
        pushover(BEAM, 0.001, supports=[Support(0.2, "z"), Support(0.2, "x")], drive_arc_length=0.5)
    with pytest.raises(ValueError, match=r"support_arc_length must be in \[0, 1\] m; got 1.5"):
        pushover(BEAM, 0.001, supports=[Support(1.5)], drive_arc_length=0.5)


# ======================================================================= tangent stiffness


def test_initial_stiffness_is_the_tangent_at_zero_load():
    # a softening curve, with and without the loading's damping offset: the tangent k
    # exactly, where a secant through the origin over the first quarter of the load (the
    # estimate before) reads 4.8 % low on the curve without it
    displacement = np.linspace(0.0, 0.1, 400)
    k, c = 1.0e5, 4.0e5
    softening = k * displacement - c * displacement**2
    for force in (softening, 40.0 + softening):
        assert initial_stiffness(displacement, force) == pytest.approx(k, rel=1e-9)
    quarter = softening <= 0.25 * softening.max()
    secant = float(displacement[quarter] @ softening[quarter] / (displacement[quarter] @ displacement[quarter]))
    assert secant == pytest.approx(0.952 * k, rel=0.002)


# ======================================================================= beam theory


@pytest.mark.slow
def test_a_simply_supported_beam_matches_beam_theory():
    """Pinned at s = 0, the far end on frictionless ground, driven at mid-span:
    k = 48 EI/L³, M(s) = P s/2, end rotation θ = P L²/(16 EI)."""
    curve = _elastic(BEAM, 0.002, [Support(0.0, "x z")], 0.5)
    assert curve.initial_stiffness == pytest.approx(48.0 * EI / L**3, rel=0.005)
    last = int(np.flatnonzero(curve.loading)[-1])
    force, s = curve.force[last], curve.hinge_arc_length
    expected = np.where(s < L / 2, 0.5 * force * s, 0.5 * force * (L - s))
    np.testing.assert_allclose(np.abs(curve.moment[last]), expected, rtol=0.01)
    assert np.all(np.sign(curve.moment[last]) == np.sign(curve.moment[last][0]))  # one sense along the member
    assert abs(curve.end_rotation[last]) == pytest.approx(force * L**2 / (16.0 * EI), rel=0.01)
    assert np.abs(curve.horizontal_reaction).max() == 0.0  # frictionless ground
    assert abs(curve.drive_horizontal_displacement[last]) < 1e-6  # the mid-span does not move sideways


@pytest.mark.slow
def test_at_short_elements_a_welded_support_converges_to_beam_theory():
    """At 2.5 cm elements the simply supported beam is within 0.2 % of 48 EI/L³ (measured
    +0.06 %, the O(l²) lumping error a quarter of 5 cm's), at the default step: before issue
    #25's armature floor the support's connect to the light end segment read 6.8 % soft at the
    1e-4 s step at this speed, 0.005 m/s, and the step was cut for it (at 0.01 m/s it did not
    show: the error comes and goes with the loading's pace, so the test loads as slowly as a
    default pushover)."""
    settings = ModelSettings(bend_flexibility=False, element_length=0.025)
    curve = pushover(BEAM, 0.002, friction=0.0, supports=[Support(0.0, "x z")], drive_arc_length=0.5, plastic=False,
                     settings=settings, unload=False, speed=0.005)
    assert curve.initial_stiffness == pytest.approx(48.0 * EI / L**3, rel=0.002)


@pytest.mark.slow
def test_a_propped_cantilever_and_a_fixed_fixed_beam_match_beam_theory():
    """Central load: propped cantilever (clamped at s = 0, the far end on the ground)
    k = 768 EI/(7 L³); fixed at both ends k = 192 EI/L³.

    The fixed–fixed beam is held in x at both ends: between them the member has its own axial
    stiffness (the lumped chain alone is rigid along its axis and locked as it bent, a
    stiffening of 1.6 % at 0.5 mm here and 12 % at 2.5 cm elements). So its curve is straight:
    the secant at full stroke within 0.3 % of the tangent (measured 0.04 %). Its error against
    theory: +0.90 % at 5 cm and +0.22 % at 2.5 cm at the default steps; at 5 cm it also moves
    with the step, +0.33 % at 1e-4 s to +0.98 % at 2e-5 s. Hence its 1 % bar at 5 cm. The
    propped cantilever's is +0.19 %, bar 0.5 %."""
    propped = _elastic(BEAM, 0.001, [Support(0.0, "x z rot")], 0.5)
    assert propped.initial_stiffness == pytest.approx(768.0 * EI / (7.0 * L**3), rel=0.005)
    fixed = _elastic(BEAM, 0.0005, [Support(0.0, "x z rot"), Support(L, "x z rot")], 0.5)
    assert fixed.initial_stiffness == pytest.approx(192.0 * EI / L**3, rel=0.01)
    last = int(np.flatnonzero(fixed.loading)[-1])
    assert fixed.force[last] / fixed.displacement[last] == pytest.approx(fixed.initial_stiffness, rel=0.003)


@pytest.mark.slow
def test_a_symmetric_half_beam_with_a_symmetry_plane_matches_the_full_beam():
    """Half of the simply supported beam: a symmetry plane at its centre (x and rotation
    held, z driven), the far end on the ground. Its load is half the full beam's at every
    deflection: measured within 0.16 % along the loading; bar 0.5 %."""
    full = _elastic(BEAM, 0.002, [Support(0.0, "x z")], 0.5)
    half = _elastic(HALF, 0.002, [Support(0.0, "x rot")], 0.0)
    deflection = np.linspace(0.25, 0.9, 8) * 0.002
    f_full = np.interp(deflection, full.displacement[full.loading], full.force[full.loading])
    f_half = np.interp(deflection, half.displacement[half.loading], half.force[half.loading])
    np.testing.assert_allclose(2.0 * f_half, f_full, rtol=0.005)


@pytest.mark.slow
def test_an_elastic_support_acts_in_series_with_the_beam():
    """The pinned end on a vertical spring k_s = 12 EI/L³: the spring gives under half the
    load and lowers the mid-span by half that, so 1/k = L³/(48 EI) + 1/(4 k_s): 24 EI/L³."""
    spring = 12.0 * EI / L**3
    curve = _elastic(BEAM, 0.002, [Support(0.0, "x z", stiffness={"z": spring})], 0.5)
    assert curve.initial_stiffness == pytest.approx(24.0 * EI / L**3, rel=0.01)


@pytest.mark.slow
def test_stop_strain_ends_the_loading_at_that_strain():
    curve = pushover(BEAM, 0.05, friction=0.0, supports=[Support(0.0, "x z")], drive_arc_length=0.5,
                     settings=SETTINGS, stop_strain=0.01, unload=False)
    assert curve.max_strain[-1] >= 0.01 > curve.max_strain[-3]  # stopped at the first record past it
    assert curve.displacement[-1] < 0.05  # well before the stroke's end


# ======================================================================= the workaround it replaces


def _reference_half_axis():
    from mjgear.gear.axis import cross_member_axis
    from mjgear.gear.design import GearDesign

    d = GearDesign.reference()
    path, _ = cross_member_axis(prefix="fwd", center_half_length=d.fwd_center_half_length,
                                bend_radius=d.fwd_bend_radius, lower_bend_radius=d.fwd_lower_bend_radius,
                                tread=d.tread, height=d.height)
    return path


@pytest.mark.slow
def test_the_folded_zigzag_workaround_and_the_half_model_with_a_roller_agree():
    """The reference forward half member (centre to skid, 74.8 × 63.5 mm, elastic–plastic), its
    attachment at b = 0.4 m a roller (driven down, x and rotation free), its centre a symmetry
    plane. Before supports, the only way to model it was the old standalone pushover (start
    clamped and driven) with the centre span folded into a zigzag of vertical legs at the
    attachment: of the same length and section, the legs carry the same constant moment
    (the vertical load runs along them; frictionless ground: no horizontal one), so the
    attachment turns by M b / EI as on the real span. With 15 legs the two give the same
    curve within 0.5 % past the loading's start-up (measured 0.31 %, the folds' small sway
    shrinking as 1/legs) and the same initial stiffness (measured 0.20 %)."""
    path = _reference_half_axis()
    D, d, b, stroke, legs = 0.0748, 0.0635, 0.4, 0.25, 15
    settings = ModelSettings(bend_flexibility=False, element_length=0.08)
    member = TubeMember.from_points(path.points, D, d, MATERIAL, features=(b,) + tuple(path.corners))
    half = pushover(member, stroke, friction=0.0, supports=[Support(0.0, fixed="x rot")], drive_arc_length=b,
                    settings=settings, unload=False, speed=0.5)
    outer = path.points[path.arc_length >= b - 1e-12]
    attachment = [np.interp(b, path.arc_length, path.points[:, k]) for k in range(2)]
    if np.hypot(*(outer[0] - attachment)) > 1e-12:
        outer = np.vstack([attachment, outer])
    top = attachment[1] + b / legs
    zigzag = [[attachment[0], top if k % 2 == 0 else attachment[1]] for k in range(legs)]  # top, bottom, ...
    points = np.vstack([zigzag, outer])
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    folded = TubeMember.from_points(points, D, d, MATERIAL, features=tuple(s[1:legs + 1]))
    old = pushover(folded, stroke, friction=0.0, support="clamped", settings=settings, unload=False, speed=0.5)
    x = np.linspace(0.15, 0.98, 60) * stroke
    ratio = np.interp(x, old.displacement, old.force) / np.interp(x, half.displacement, half.force)
    assert np.abs(ratio - 1.0).max() < 0.005
    assert old.initial_stiffness == pytest.approx(half.initial_stiffness, rel=0.005)
    assert half.max_strain.max() > 2.0 * MATERIAL.yield_strain  # the comparison runs well into the plastic range


@pytest.mark.slow
def test_a_jointed_support_runs_at_short_elements_and_a_diverging_pushover_raises(monkeypatch):
    """The half member on a symmetry-plane support (its z joint welded to the member), driven
    at its attachment, at 5 cm elements: at the default step (with the armature floor; before
    it, a jointed support diverged at 1e-4 s below 6 cm elements) it runs and matches the run
    at 8 cm within 1 % (the O(l²)
    lumping; measured 0.1 %). Where MuJoCo reports a divergence it resets the state, and the
    pushover must say so rather than return the forces recorded after."""
    import mjgear.model.mjcf
    from mjgear.errors import SimulationError

    path = _reference_half_axis()
    member = TubeMember.from_points(path.points, 0.0748, 0.0635, MATERIAL, features=(0.4,) + tuple(path.corners))
    kwargs = dict(friction=0.0, supports=[Support(0.0, fixed="x rot")], drive_arc_length=0.4, unload=False,
                  plastic=False, speed=0.5)
    fine = pushover(member, 0.05, settings=ModelSettings(bend_flexibility=False, element_length=0.05), **kwargs)
    coarse = pushover(member, 0.05, settings=ModelSettings(bend_flexibility=False, element_length=0.08), **kwargs)
    assert fine.force.max() == pytest.approx(coarse.force.max(), rel=0.01)
    # MuJoCo reporting a divergence midway (it did without the step rule before issue #25's
    # armature floor, which now keeps even that run stable): the pushover raises instead of
    # returning the reset state's forces
    import mjgear.analyses.pushover

    monkeypatch.setattr(mjgear.analyses.pushover, "mujoco_diverged", lambda data: "QACC" if data.time > 0.01 else "")
    with pytest.raises(SimulationError, match="pushover diverged at t = .* MuJoCo reports non-finite or huge values"):
        pushover(member, 0.05, settings=ModelSettings(bend_flexibility=False, element_length=0.05), **kwargs)


def test_only_a_straight_span_along_x_between_two_x_supports_gets_the_axial_spring():
    """The rigid chain locks between two points held in x only where it runs straight along x;
    an arch between them bends its chord and is left as it is (a spring there read 11 % soft,
    a review's find)."""
    from mjgear.model.mjcf import _with_axial_compliance

    straight = _with_axial_compliance(BEAM, [Support(0.0, "x z rot"), Support(L, "x z rot")], np.array([1.0, 0.0, 0.0]))
    area = math.pi * (D**2 - d**2) / 4.0
    assert straight[0].stiffness is None
    assert straight[1].stiffness_of("x") == pytest.approx(MATERIAL.youngs_modulus * area / L, rel=1e-9)
    assert straight[1].stiffness_of("z") is None and straight[1].stiffness_of("rot") is None
    path = _reference_half_axis()
    arch = TubeMember.from_points(path.points, 0.0748, 0.0635, MATERIAL)
    supports = [Support(0.0, "x rot"), Support(0.8 * arch.length, "x z")]
    assert _with_axial_compliance(arch, supports, np.array([1.0, 0.0, 0.0])) == supports

