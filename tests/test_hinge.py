"""Elastic–plastic hinge law: backbone, unloading, reverse yield, 2D isotropy, energy, kernel."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

from mjgear.structure.hinge import HingeLaw, HingeState, material_rotation
from mjgear.structure.plastic_zone import gradient_coordinate
from mjgear.structure.section import MomentCurvature, TubeSection, moment_curvature


def exactly(message: str) -> str:
    """A pattern for pytest.raises(match=...) that matches the whole message, not a part."""
    return f"^{re.escape(message)}$"


SEGMENT = 0.05  # segment length l [m]


@pytest.fixture(scope="module")
def curve(reference_tube, al7075):
    return moment_curvature(reference_tube, al7075)


@pytest.fixture()
def law(curve):
    return HingeLaw.from_curves([curve], [SEGMENT], torsional_rigidity=[2.0e4])


def drive(law: HingeLaw, path: np.ndarray, *, update=None) -> np.ndarray:
    """Apply a rotation path of shape (n_steps, 2, n_hinges); return the moments."""
    state = law.initial_state()
    step = update or law.update
    moments = np.empty_like(path)
    for k, theta in enumerate(path):
        moments[k] = step(np.ascontiguousarray(theta), state)
    return moments


def along(direction_deg: float, magnitude: np.ndarray) -> np.ndarray:
    angle = np.radians(direction_deg)
    return np.stack([magnitude * np.cos(angle), magnitude * np.sin(angle)], axis=1)[:, :, None]


def test_monotonic_loading_follows_the_backbone(law, curve):
    # Issue bar 0.1 %; the return mapping reads the table itself, so it is exact to round-off.
    theta = np.linspace(0.0, 0.9 * curve.failure_curvature * SEGMENT, 400)
    moment = drive(law, along(0.0, theta))[:, 0, 0]
    expected = curve.moment_at(theta / SEGMENT)
    np.testing.assert_allclose(moment, expected, rtol=1e-3, atol=1e-9)
    np.testing.assert_allclose(moment, expected, rtol=1e-12, atol=1e-9)


def test_large_steps_still_land_on_the_backbone(law, curve):
    # Radial return is exact for proportional loading at any step size.
    theta = np.array([0.0, 0.004, 0.02, 0.05])
    moment = drive(law, along(0.0, theta))[:, 0, 0]
    np.testing.assert_allclose(moment, curve.moment_at(theta / SEGMENT), rtol=1e-12)


def test_unloading_is_elastic_and_the_permanent_rotation_stays(law, curve):
    k_e = curve.bending_stiffness / SEGMENT
    peak = 0.02
    state = law.initial_state()
    for theta in np.linspace(0.0, peak, 200):
        law.update(np.array([[theta], [0.0]]), state)
    m_peak = float(law.update(np.array([[peak], [0.0]]), state)[0, 0])
    plastic_at_peak = peak - m_peak / k_e
    assert state.plastic_rotation[0, 0] == pytest.approx(plastic_at_peak, rel=1e-12)
    # Unload by 0.005 rad: slope k_e = EI/l exactly.
    m_unloaded = float(law.update(np.array([[peak - 0.005], [0.0]]), state)[0, 0])
    assert (m_peak - m_unloaded) / 0.005 == pytest.approx(k_e, rel=1e-12)
    # At zero moment the rotation left is the permanent one: θ − M/(EI/l).
    m_zero = float(law.update(np.array([[plastic_at_peak], [0.0]]), state)[0, 0])
    assert m_zero == pytest.approx(0.0, abs=1e-9 * m_peak)
    # Reloading is elastic up to the previous peak, then the backbone resumes.
    m_reload = float(law.update(np.array([[peak], [0.0]]), state)[0, 0])
    assert m_reload == pytest.approx(m_peak, rel=1e-12)
    m_beyond = float(law.update(np.array([[1.2 * peak], [0.0]]), state)[0, 0])
    assert m_beyond == pytest.approx(float(curve.moment_at(1.2 * peak / SEGMENT)), rel=1e-12)


def test_reverse_loading_yields_at_minus_the_previous_peak(law, curve):
    # Rule: isotropic hardening on the accumulated plastic rotation. After +M_max the
    # elastic range is [−M_max, +M_max]; reverse flow starts at −M_max.
    k_e = curve.bending_stiffness / SEGMENT
    state = law.initial_state()
    peak = 0.02
    for theta in np.linspace(0.0, peak, 100):
        m_peak = float(law.update(np.array([[theta], [0.0]]), state)[0, 0])
    theta_p = float(state.plastic_rotation[0, 0])
    elastic_limit = theta_p - m_peak / k_e  # rotation at which M = −M_max
    m = float(law.update(np.array([[elastic_limit + 1e-6], [0.0]]), state)[0, 0])
    assert m == pytest.approx(-m_peak + k_e * 1e-6, rel=1e-9)
    assert state.plastic_rotation[0, 0] == theta_p  # still elastic
    m2 = float(law.update(np.array([[elastic_limit - 0.01], [0.0]]), state)[0, 0])
    assert m2 < -m_peak  # yielding again, hardening beyond the previous peak magnitude
    assert state.plastic_rotation[0, 0] < theta_p
    # The hardening variable: α = plastic travel in both directions.
    travel = theta_p + (theta_p - float(state.plastic_rotation[0, 0]))
    assert state.accumulated_plastic_rotation[0] == pytest.approx(travel, rel=1e-12)
    # and the reversed moment sits on the backbone at θ* = |θ − θp| + α.
    assert -m2 == pytest.approx(float(law.backbone_moment(state.equivalent_rotation)[0]), rel=1e-12)


@pytest.mark.parametrize("direction", [0.0, 30.0, 90.0, 137.0, 225.0, 300.0])
def test_isotropy_same_magnitude_in_any_direction(law, direction):
    theta = np.concatenate([np.linspace(0, 0.025, 120), np.linspace(0.025, 0.005, 40), np.linspace(0.005, 0.03, 60)])
    reference = np.linalg.norm(drive(law, along(0.0, theta))[:, :, 0], axis=1)
    rotated = drive(law, along(direction, theta))[:, :, 0]
    np.testing.assert_allclose(np.linalg.norm(rotated, axis=1), reference, rtol=1e-12, atol=1e-9)
    # and the moment points along the rotation
    angle = np.degrees(np.arctan2(rotated[-1, 1], rotated[-1, 0])) % 360
    assert angle == pytest.approx(direction % 360, abs=1e-9)


def test_non_proportional_path_stays_on_or_inside_the_yield_surface(law):
    # A circular path after yielding: |M| may never exceed the backbone at θ*.
    state = law.initial_state()
    for theta in np.linspace(0, 0.02, 100):
        law.update(np.array([[theta], [0.0]]), state)
    for angle in np.linspace(0, 2 * np.pi, 400):
        moment = law.update(np.array([[0.02 * np.cos(angle)], [0.02 * np.sin(angle)]]), state)
        yield_moment = float(law.backbone_moment(state.equivalent_rotation)[0])
        assert np.hypot(*moment[:, 0]) <= yield_moment * (1 + 1e-12)


def test_plastic_dissipation_equals_the_hysteresis_loop_area(law):
    # Two full cycles ±0.02 rad ending at zero moment: ∮ M dθ = dissipated work, and the
    # stored energy is back to 0. 6000 steps: trapezoidal ∮ M dθ error ~(Δθ)² at the kinks.
    k_e = law.bending_stiffness[0]
    up = np.linspace(0, 0.02, 1000)
    cycle = np.concatenate([up, up[::-1][1:] * 1, -up[1:], -up[::-1][1:], up[1:], up[::-1][1:], -up[1:]])
    state = law.initial_state()
    moments = np.empty(cycle.size)
    dissipation = np.empty(cycle.size)
    for k, theta in enumerate(cycle):
        moments[k] = law.update(np.array([[theta], [0.0]]), state)[0, 0]
        dissipation[k] = law.energy(state, np.array([[theta], [0.0]])).plastic
    # unload elastically to zero moment
    theta_end = cycle[-1] - moments[-1] / k_e
    m_end = float(law.update(np.array([[theta_end], [0.0]]), state)[0, 0])
    cycle = np.append(cycle, theta_end)
    moments = np.append(moments, m_end)
    energy = law.energy(state, np.array([[theta_end], [0.0]]))
    loop_area = np.trapezoid(moments, cycle)
    assert energy.elastic == pytest.approx(0.0, abs=1e-9)
    assert energy.plastic == pytest.approx(loop_area, rel=1e-3)
    assert np.all(np.diff(dissipation) >= 0.0)  # never negative, never decreasing


def monotonic_work(curve: MomentCurvature, length: float, rotation: float) -> float:
    """∫_0^θ B dθ of the section's own curve B(θ) = M(θ/l), linear between its samples and
    flat beyond failure: the trapezoid rule on the samples plus θ is exact [J]."""
    nodes = curve.curvature * length
    theta = np.sort(np.append(nodes[nodes < rotation], rotation))
    return float(np.trapezoid(curve.moment_at(theta / length), theta))


@pytest.mark.parametrize("fraction", [0.004, 0.0137, 0.3333, 0.9871, 1.0, 1.37])
def test_energy_split_matches_the_integral_of_the_section_curve(law, curve, fraction):
    # Monotonic loading to θ (between table samples, at failure, beyond it): the work done,
    # integrated from the MomentCurvature curve and not from the law's tables, splits into
    # stored B²/(2 k_e) and dissipated energy. Both sides are exact for a piecewise-linear
    # backbone; 1e-9 covers round-off and the law's clipping of α ≈ ±1e-16 rad at the origin.
    theta = fraction * curve.failure_curvature * SEGMENT
    k_e = curve.bending_stiffness / SEGMENT
    state = law.initial_state()
    moment = float(law.update(np.array([[theta], [0.0]]), state)[0, 0])
    energy = law.energy(state, np.array([[theta], [0.0]]))
    backbone = float(curve.moment_at(theta / SEGMENT))
    assert energy.elastic == pytest.approx(backbone**2 / (2.0 * k_e), rel=1e-12)
    assert energy.plastic == pytest.approx(monotonic_work(curve, SEGMENT, theta) - backbone**2 / (2.0 * k_e), rel=1e-9, abs=1e-9)
    assert moment == pytest.approx(backbone, rel=1e-12)


# A bilinear backbone on a coarse table: EI = 1e5 N·m², yield at κ_y = 0.2 1/m (a table
# sample), hardening EI_h = 0.1 EI up to failure at κ_f = 1 1/m, 11 samples.
BILINEAR_EI, BILINEAR_KAPPA_Y, BILINEAR_HARDENING, BILINEAR_KAPPA_F = 1.0e5, 0.2, 0.1, 1.0


def bilinear_curve() -> MomentCurvature:
    kappa = np.linspace(0.0, BILINEAR_KAPPA_F, 11)
    m_y = BILINEAR_EI * BILINEAR_KAPPA_Y
    moment = np.where(kappa <= BILINEAR_KAPPA_Y, BILINEAR_EI * kappa,
                      m_y + BILINEAR_HARDENING * BILINEAR_EI * (kappa - BILINEAR_KAPPA_Y))
    return MomentCurvature(method="fiber", curvature=kappa, moment=moment, bending_stiffness=BILINEAR_EI,
                           yield_moment=m_y, yield_curvature=BILINEAR_KAPPA_Y, ultimate_moment=float(moment[-1]),
                           failure_curvature=BILINEAR_KAPPA_F, outer_radius=0.0381)


def bilinear_plastic_work(theta: float) -> float:
    """Closed form of W_p = ∫ B dα for monotonic loading of the bilinear hinge [J].

    In rotation, B = k_e θ up to θ_y, then M_y + k_h (θ − θ_y), and α = θ − B/k_e =
    (1 − k_h/k_e)(θ − θ_y), so W_p = (1 − k_h/k_e) [M_y (θ − θ_y) + k_h (θ − θ_y)²/2]
    up to θ_f; beyond failure M stays at M_u and α grows one for one: + M_u (θ − θ_f).
    """
    k_e, ratio = BILINEAR_EI / SEGMENT, BILINEAR_HARDENING
    theta_y, theta_f = BILINEAR_KAPPA_Y * SEGMENT, BILINEAR_KAPPA_F * SEGMENT
    m_y, k_h = k_e * theta_y, ratio * k_e
    t = min(max(theta, theta_y), theta_f) - theta_y
    work = (1.0 - ratio) * (m_y * t + 0.5 * k_h * t**2)
    return work + (m_y + k_h * (theta_f - theta_y)) * max(theta - theta_f, 0.0)


@pytest.mark.parametrize("theta", [0.0073, 0.0137, 0.0311, 0.0488, 0.05, 0.0612])
def test_plastic_work_of_a_bilinear_backbone_is_the_closed_form(theta):
    # Rotations inside table segments (5 mrad each), at failure (0.05 rad) and beyond.
    # A rectangle instead of the trapezoid inside a segment is off by 1.8 % at 0.0137 rad.
    # Closed form and table are both exact for a bilinear backbone: round-off only (1e-12).
    law = HingeLaw.from_curves([bilinear_curve()], [SEGMENT])
    k_e, k_h = BILINEAR_EI / SEGMENT, BILINEAR_HARDENING * BILINEAR_EI / SEGMENT
    theta_y, theta_f = BILINEAR_KAPPA_Y * SEGMENT, BILINEAR_KAPPA_F * SEGMENT
    backbone = k_e * theta if theta <= theta_y else k_e * theta_y + k_h * (min(theta, theta_f) - theta_y)
    state = law.initial_state()
    moment = float(law.update(np.array([[theta], [0.0]]), state)[0, 0])
    energy = law.energy(state, np.array([[theta], [0.0]]))
    assert moment == pytest.approx(backbone, rel=1e-12)
    assert energy.elastic == pytest.approx(backbone**2 / (2.0 * k_e), rel=1e-12)
    assert energy.plastic == pytest.approx(bilinear_plastic_work(theta), rel=1e-12, abs=1e-12)
    np.testing.assert_allclose(energy.plastic_per_hinge, [bilinear_plastic_work(theta)], rtol=1e-12, atol=1e-12)
    # the numpy reference too; on this table θ_f/Δθ is exactly 10.0, the last node itself
    reference = law.initial_state()
    assert float(law.update_numpy(np.array([[theta], [0.0]]), reference)[0, 0]) == pytest.approx(backbone, rel=1e-12)
    np.testing.assert_allclose(reference.plastic_rotation, state.plastic_rotation, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("direction", [0.0, 30.0])
def test_reverse_loading_energy_of_a_bilinear_backbone(direction):
    # Load to θ1 = 0.03 rad, then reverse to θ2 = −0.004 rad in one step. Work done, by
    # hand: 0 → θ1 is k_e θ_y²/2 + M_y (θ1 − θ_y) + k_h (θ1 − θ_y)²/2 (540 J); the elastic
    # unloading from +B1 to −B1 does none; reverse hardening over S = θ_r − θ2 beyond the
    # reverse-yield rotation θ_r = θ_p − B1/k_e does B1 S + k_h S²/2 (250 J). At the end
    # M2 = −(B1 + k_h S), stored M2²/(2 k_e), the rest dissipated. Exact: round-off (1e-12).
    law = HingeLaw.from_curves([bilinear_curve()], [SEGMENT])
    k_e, k_h = BILINEAR_EI / SEGMENT, BILINEAR_HARDENING * BILINEAR_EI / SEGMENT
    theta_y, m_y = BILINEAR_KAPPA_Y * SEGMENT, BILINEAR_EI * BILINEAR_KAPPA_Y
    theta1, theta2 = 0.03, -0.004
    b1 = m_y + k_h * (theta1 - theta_y)
    theta_r = (theta1 - b1 / k_e) - b1 / k_e
    s = theta_r - theta2
    work = 0.5 * k_e * theta_y**2 + m_y * (theta1 - theta_y) + 0.5 * k_h * (theta1 - theta_y) ** 2 + b1 * s + 0.5 * k_h * s**2
    m2 = -(b1 + k_h * s)
    unit = np.array([[np.cos(np.radians(direction))], [np.sin(np.radians(direction))]])
    state = law.initial_state()
    law.update(theta1 * unit, state)
    moment = law.update(theta2 * unit, state).copy()
    energy = law.energy(state, theta2 * unit)
    np.testing.assert_allclose(moment, m2 * unit, rtol=1e-12, atol=1e-12 * b1)
    assert energy.elastic == pytest.approx(m2**2 / (2.0 * k_e), rel=1e-12)
    assert energy.plastic == pytest.approx(work - m2**2 / (2.0 * k_e), rel=1e-12)


def test_energy_of_several_hinges_sums_bending_and_torsion(al7075):
    # Three sections, lengths and torsional rigidities: stored energy
    # Σ k_e,i |θ_i − θ_p,i|²/2 + Σ GJ_i/l_i φ_i²/2 and each hinge's own dissipation
    # (work − stored, integrated from its section curve). Tolerances as in
    # test_energy_split_matches_the_integral_of_the_section_curve.
    curves = [moment_curvature(TubeSection(d, 0.0635), al7075) for d in (0.068, 0.0762, 0.085)]
    lengths = np.array([0.03, 0.05, 0.08])
    gj = np.array([1.0e4, 2.0e4, 4.0e4])
    law = HingeLaw.from_curves(curves, lengths, torsional_rigidity=gj)
    k_e = np.array([c.bending_stiffness for c in curves]) / lengths
    # elastic, yielded and far along the curve: κ = 0.02, 0.4, 1.3 1/m about 0°, 90°, 45°
    kappa = np.array([0.02, 0.4, 1.3])
    angle = np.radians([0.0, 90.0, 45.0])
    theta = kappa * lengths
    rotation = np.ascontiguousarray(np.vstack([theta * np.cos(angle), theta * np.sin(angle)]))
    twist = np.array([0.002, -0.001, 0.003])
    state = law.initial_state()
    law.update(rotation, state)
    energy = law.energy(state, rotation, twist)
    backbone = np.array([float(c.moment_at(k)) for c, k in zip(curves, kappa)])
    stored = backbone**2 / (2.0 * k_e)
    assert energy.elastic == pytest.approx(stored.sum() + 0.5 * float(np.sum(gj / lengths * twist**2)), rel=1e-12)
    dissipated = np.array([monotonic_work(c, l, t) for c, l, t in zip(curves, lengths, theta)]) - stored
    np.testing.assert_allclose(energy.plastic_per_hinge, dissipated, rtol=1e-9, atol=1e-9)
    assert energy.plastic == pytest.approx(dissipated.sum(), rel=1e-9)
    assert 0.0 < energy.plastic_per_hinge[1] < energy.plastic_per_hinge[2]
    assert energy.plastic_per_hinge[0] == pytest.approx(0.0, abs=1e-9)  # κ = 0.02 1/m is elastic


def test_torsion_is_elastic(law):
    np.testing.assert_allclose(law.torsion_moment(np.array([0.01])), [2.0e4 / SEGMENT * 0.01], rtol=1e-15)
    state = law.initial_state()
    energy = law.energy(state, np.zeros((2, 1)), np.array([0.01]))
    assert energy.elastic == pytest.approx(0.5 * 2.0e4 / SEGMENT * 0.01**2, rel=1e-15)


def test_beyond_failure_the_moment_stays_at_ultimate(law, curve):
    theta_f = curve.failure_curvature * SEGMENT
    moment = drive(law, along(0.0, np.array([0.5 * theta_f, theta_f, 1.5 * theta_f])))[:, 0, 0]
    assert moment[1] == pytest.approx(curve.ultimate_moment, rel=1e-9)
    assert moment[2] == pytest.approx(curve.ultimate_moment, rel=1e-9)


def test_each_hinge_follows_its_own_section(al7075):
    curves = [moment_curvature(TubeSection(d, 0.0635), al7075) for d in (0.068, 0.0762, 0.085)]
    lengths = np.array([0.03, 0.05, 0.08])
    law = HingeLaw.from_curves(curves, lengths)
    state = law.initial_state()
    kappa = 0.6
    moment = law.update(np.vstack([kappa * lengths, np.zeros(3)]), state)
    expected = [float(c.moment_at(kappa)) for c in curves]
    np.testing.assert_allclose(moment[0], expected, rtol=1e-12)


def test_compiled_kernel_matches_the_numpy_reference(al7075):
    # Random non-proportional paths through yield and reversal, 12 hinges of different
    # sections: the two implementations of one algorithm agree to round-off.
    rng = np.random.default_rng(0)
    curves = [moment_curvature(TubeSection(d, 0.06), al7075) for d in np.linspace(0.066, 0.09, 12)]
    law = HingeLaw.from_curves(curves, np.linspace(0.02, 0.09, 12))
    path = np.cumsum(rng.normal(scale=2e-3, size=(600, 2, 12)), axis=0)
    fast = drive(law, path)
    reference = drive(law, path, update=law.update_numpy)
    np.testing.assert_allclose(fast, reference, rtol=1e-10, atol=1e-8)


def test_state_helpers():
    state = HingeState.zeros(3)
    state.plastic_rotation[0, 1] = 0.1
    state.accumulated_plastic_rotation[2] = 0.2
    state.equivalent_rotation[0] = 0.3
    copy = state.copy()
    state.reset()
    # the copy keeps every field, independently of the original; reset zeroes every field
    assert copy.plastic_rotation[0, 1] == 0.1
    assert copy.accumulated_plastic_rotation[2] == 0.2
    assert copy.equivalent_rotation[0] == 0.3
    for field in (state.plastic_rotation, state.accumulated_plastic_rotation, state.equivalent_rotation):
        np.testing.assert_array_equal(field, 0.0)


def test_backbone_moment_is_the_section_curve(law, curve):
    # B(θ) = M(|θ|/l) of the section curve: linear between samples (the last segment
    # included), flat at M_u beyond failure. Same table, so round-off only (1e-12).
    theta_f = curve.failure_curvature * SEGMENT
    step = theta_f / (curve.curvature.size - 1)
    rng = np.random.default_rng(0)
    rotations = np.concatenate([rng.uniform(-1.6 * theta_f, 1.6 * theta_f, 40),
                                [0.0, theta_f - 0.5 * step, theta_f - 0.1 * step, theta_f, -theta_f, 3.0 * theta_f]])
    for theta in rotations:
        expected = float(curve.moment_at(abs(theta) / SEGMENT))
        assert float(law.backbone_moment(theta)[0]) == pytest.approx(expected, rel=1e-12, abs=1e-9)
    assert float(law.backbone_moment(3.0 * theta_f)[0]) == pytest.approx(curve.ultimate_moment, rel=1e-12)


def test_numpy_reference_alone_follows_the_backbone(law, curve):
    # The reference update on a fresh law (its own buffers), from exactly zero rotation
    # (no plastic direction defined) to 1.5 θ_f: M = B(θ), flat at M_u beyond failure,
    # and the plastic rotation θ − M/k_e. Exact table reads: round-off only (1e-12).
    theta_f = curve.failure_curvature * SEGMENT
    theta = np.concatenate([[0.0, 0.0], np.linspace(0.0, 1.5 * theta_f, 301)])
    moment = drive(law, along(0.0, theta), update=law.update_numpy)[:, 0, 0]
    np.testing.assert_allclose(moment, curve.moment_at(theta / SEGMENT), rtol=1e-12, atol=1e-9)
    assert moment[-1] == pytest.approx(curve.ultimate_moment, rel=1e-12)
    state = law.initial_state()
    law.update_numpy(np.array([[1.5 * theta_f], [0.0]]), state)
    k_e = curve.bending_stiffness / SEGMENT
    assert state.plastic_rotation[0, 0] == pytest.approx(1.5 * theta_f - curve.ultimate_moment / k_e, rel=1e-12)
    assert state.plastic_rotation[1, 0] == 0.0


def test_material_rotation_of_a_bend():
    # θ = θ_p + k (θ_m − θ_p): with k = 2, θ = 0.03 and θ_p = 0.01 rad the material's
    # elastic rotation is half the hinge's 0.02, θ_m = 0.02 rad; k = 1 is a straight tube.
    np.testing.assert_allclose(material_rotation(np.array([0.03]), np.array([0.01]), 2.0), [0.02], rtol=1e-15)
    np.testing.assert_allclose(material_rotation(np.array([0.03]), np.array([0.01]), [1]), [0.03], rtol=1e-15)
    # per hinge: k = 4 without plastic rotation, k = 3 with θ = −0.004, θ_p = 0.005 rad
    np.testing.assert_allclose(material_rotation(np.array([0.03, -0.004]), np.array([0.0, 0.005]), [4.0, 3.0]),
                               [0.0075, 0.005 - 0.009 / 3.0], rtol=1e-14)


def test_bend_strain_is_the_straight_tube_strain_at_the_same_moment(curve):
    # A bend with flexibility k = 2.1 (ASME B31.3 for this tube at R_b = 150 mm) has k times
    # the elastic rotation but the same material: at every backbone moment the outer-fibre
    # strain is the straight tube's at that moment. Both curves are linear between samples
    # on matching segments: round-off only (1e-9).
    bend = curve.with_flexibility(2.1)
    law = HingeLaw.from_curves([bend, curve], [SEGMENT, SEGMENT])
    strain = law.backbone_outer_strain([2.1, 1.0])
    straight = np.interp(bend.moment, curve.moment, curve.curvature) * curve.outer_radius
    np.testing.assert_allclose(strain[0], straight, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(strain[1], curve.curvature * curve.outer_radius, rtol=1e-9, atol=1e-15)
    # ignoring the flexibility would read the bend's effective curvature: 2.1x the elastic strain
    assert law.backbone_outer_strain()[0, 1] == pytest.approx(2.1 * strain[0, 1], rel=1e-6)


def test_bad_hinge_input(curve, al7075):
    # error text: the parameter, its range with brackets and unit, the value (_validation)
    with pytest.raises(ValueError, match=r"lengths\[1\] must be in \(0, 100\] m; got 0\."):
        HingeLaw.from_curves([curve, curve], [0.05, 0.0])
    with pytest.raises(ValueError, match=exactly("lengths must have one entry per curve (2); got 1.")):
        HingeLaw.from_curves([curve, curve], [0.05])
    with pytest.raises(ValueError, match=exactly("lengths must be an array with 1 dimension(s); got shape (1, 1).")):
        HingeLaw.from_curves([curve], [[0.05]])
    other = moment_curvature(TubeSection(0.07, 0.06), al7075, n_points=101)
    with pytest.raises(ValueError, match=exactly(
            "curves[1] has 101 samples; all curves must have 801 (build them with the same n_points).")):
        HingeLaw.from_curves([curve, other], [0.05, 0.05])
    with pytest.raises(ValueError, match=exactly("curves must hold at least one MomentCurvature; got none.")):
        HingeLaw.from_curves([], [])


def test_bad_torsional_rigidity(curve):
    with pytest.raises(ValueError, match=exactly("torsional_rigidity[0] must be in [0, 1e+12] N·m²; got -1.")):
        HingeLaw.from_curves([curve], [0.05], torsional_rigidity=[-1.0])
    # the upper bound is inclusive: 1e12 N·m² passes, the next float does not
    HingeLaw.from_curves([curve], [0.05], torsional_rigidity=[1e12])
    with pytest.raises(ValueError, match=exactly("torsional_rigidity[0] must be in [0, 1e+12] N·m²; got 1e+12.")):
        HingeLaw.from_curves([curve], [0.05], torsional_rigidity=[np.nextafter(1e12, np.inf)])
    with pytest.raises(ValueError, match=exactly("torsional_rigidity must have 1 entries; got 2.")):
        HingeLaw.from_curves([curve], [0.05], torsional_rigidity=[2.0e4, 2.0e4])
    with pytest.raises(ValueError, match=exactly("torsional_rigidity must be an array with 1 dimension(s); got shape (1, 1).")):
        HingeLaw.from_curves([curve], [0.05], torsional_rigidity=[[2.0e4]])


@pytest.mark.parametrize(("drift", "uniform"), [((0.0, 0.6e-9, 0.0), True), ((0.0, 0.6e-9, 1.2e-9), False),
                                                ((0.0, 0.0, 1e-6), False)])
def test_the_curvature_grid_must_be_uniform_to_1e_9(curve, drift, uniform):
    # The law reads its tables by index (θ_j = j Δθ), so the grid must be uniform; the
    # check allows 1e-9 relative between any step and the first (far above the 1e-13 of
    # np.linspace's round-off). Relative changes of the first three steps:
    step = curve.curvature[1]
    steps = np.full(curve.curvature.size - 1, step)
    steps[:3] *= 1.0 + np.array(drift)
    grid = np.concatenate([[0.0], np.cumsum(steps)])
    skewed = dataclasses.replace(curve, curvature=grid)
    if uniform:
        assert HingeLaw.from_curves([skewed], [SEGMENT]).n_points == curve.curvature.size
    else:
        with pytest.raises(ValueError, match=exactly(
                "curves[0] is not on a uniform curvature grid from 0 (use moment_curvature()).")):
            HingeLaw.from_curves([skewed], [SEGMENT])


def test_the_curvature_grid_must_start_at_zero(curve):
    # a uniform grid shifted by one step would be read one sample off (θ_j = j Δθ)
    shifted = dataclasses.replace(curve, curvature=curve.curvature + curve.curvature[1])
    with pytest.raises(ValueError, match=exactly(
            "curves[1] is not on a uniform curvature grid from 0 (use moment_curvature()).")):
        HingeLaw.from_curves([curve, shifted], [SEGMENT, SEGMENT])


def test_kernel_tables_are_the_laws_own(law):
    # what the compiled update reads (mjgear.kernels.callback): 1/Δθ per hinge, the failure rotation,
    # the plastic table α(θ, r), C-contiguous (the kernel indexes it row by row), and the
    # gradient stencil; a law built from curves alone has one r (the midpoint section's table)
    inverse_step, failure, table, pairs, scale, mapping = law.kernel_tables()
    np.testing.assert_allclose(inverse_step * law.rotation_step, 1.0, rtol=1e-15)
    np.testing.assert_array_equal(failure, law.failure_rotation)
    assert table.shape == (law.n_hinges, 1, law.n_points)
    np.testing.assert_array_equal(table[:, 0], law.plastic_table)
    np.testing.assert_array_equal(pairs, -1)
    assert table.flags.c_contiguous and inverse_step.shape == failure.shape == scale.shape == (law.n_hinges,)
    np.testing.assert_allclose(np.arcsinh(0.5 * mapping[0]) * mapping[1], gradient_coordinate(0.5))


def test_the_moment_gradient_is_each_elements_relative_slope_clipped_and_zero_without_a_stencil():
    """r = scale (|M_b| − |M_a|)/|M_i| from the hinges' moment vectors (two components), in
    [−1, 1]; 0 without a pair (−1), at a hinge that carries no moment, and for a neighbour
    that is not a number."""
    from mjgear.structure.hinge import _SMALL_MOMENT, moment_gradient

    moment = np.array([[3.0, 0.0, 4.0, 100.0, 5.0, 0.0],
                       [4.0, 2.0, 3.0, 0.0, 0.0, 0.0]])  # |M| = 5, 2, 5, 100, 5, 0
    pairs = np.array([[1, 2], [0, 2], [1, 3], [-1, -1], [0, 1], [0, 2]])
    scale = np.array([0.5, 0.1, 0.5, 1.0, 2.0, 1.0])
    r = moment_gradient(moment, pairs, scale)
    expected = [0.5 * (5 - 2) / 5, 0.1 * (5 - 5) / 2, 1.0, 0.0, -1.0, 0.0]  # clipped: 0.5·98/5, 2·(2−5)/5
    np.testing.assert_allclose(r, expected, rtol=1e-12, atol=0.0)
    tiny = moment.copy()
    tiny[:, 0] = [0.6 * _SMALL_MOMENT, 0.8 * _SMALL_MOMENT]  # |M| = _SMALL_MOMENT exactly: no moment
    assert moment_gradient(tiny, pairs, scale)[0] == 0.0
    broken = moment.copy()
    broken[0, 2] = np.nan
    assert moment_gradient(broken, pairs, scale)[0] == 0.0  # a neighbour that is not a number: no gradient


def test_a_hinge_states_copy_is_independent_and_reset_clears_every_field():
    from mjgear.structure.hinge import HingeState

    state = HingeState(*(np.arange(1.0, 7.0).reshape(2, 3) * (k + 1) for k in range(3)), np.array([0.3, -0.2, 0.1]),
                       np.array([1.5, 2.5, 3.5]))
    twin = state.copy()
    for name in ("plastic_rotation", "accumulated_plastic_rotation", "equivalent_rotation", "moment_gradient",
                 "plastic_work"):
        np.testing.assert_array_equal(getattr(twin, name), getattr(state, name))
        assert getattr(twin, name) is not getattr(state, name)
    state.reset()
    for name in ("plastic_rotation", "accumulated_plastic_rotation", "equivalent_rotation", "moment_gradient",
                 "plastic_work"):
        assert not getattr(state, name).any(), name
        assert getattr(twin, name).any(), name  # the copy kept its values
