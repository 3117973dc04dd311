"""Elastic–plastic hinge law: backbone, unloading, reverse yield, 2D isotropy, energy, kernel."""

from __future__ import annotations

import numpy as np
import pytest

from mjgear.hinge import HingeLaw, HingeState
from mjgear.section import TubeSection, moment_curvature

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


def test_energy_split_during_monotonic_loading(law, curve):
    # Work done = elastic + plastic at every point (∫ B dθ on the table is exact with
    # the trapezoid rule at the table nodes).
    n = law.n_points
    theta = curve.curvature[: n // 3] * SEGMENT
    state = law.initial_state()
    moments = []
    for t in theta:
        moments.append(float(law.update(np.array([[t], [0.0]]), state)[0, 0]))
    energy = law.energy(state, np.array([[theta[-1]], [0.0]]))
    work = np.trapezoid(moments, theta)
    assert energy.elastic + energy.plastic == pytest.approx(work, rel=1e-10)
    assert energy.elastic == pytest.approx(moments[-1] ** 2 / (2 * law.bending_stiffness[0]), rel=1e-12)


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
    copy = state.copy()
    state.reset()
    assert copy.plastic_rotation[0, 1] == 0.1 and state.plastic_rotation[0, 1] == 0.0


def test_bad_hinge_input(curve, al7075):
    with pytest.raises(ValueError, match=r"lengths\[1\] must be in \(0, 100\] m; got 0\."):
        HingeLaw.from_curves([curve, curve], [0.05, 0.0])
    with pytest.raises(ValueError, match="lengths must have one entry per curve"):
        HingeLaw.from_curves([curve, curve], [0.05])
    other = moment_curvature(TubeSection(0.07, 0.06), al7075, n_points=101)
    with pytest.raises(ValueError, match=r"curves\[1\] has 101 samples"):
        HingeLaw.from_curves([curve, other], [0.05, 0.05])
    with pytest.raises(ValueError, match="at least one"):
        HingeLaw.from_curves([], [])
