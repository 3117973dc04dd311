"""Drop metrics with known answers: the CFC 60 filter against SAE J211's design, and
:func:`mjgear.simulation.metrics.compute_metrics` on synthetic histories whose metrics follow by hand.

The histories are built by :func:`synthetic_history` on the recording grid of
:mod:`mjgear.simulation.runner` (``RECORD_INTERVAL``): an impact phase of 0.1 s and an unloading
phase to 0.22 s. Profiles are piecewise linear between knots that lie on samples, so a max
or min over the samples is the value at a knot, known exactly; such metrics are checked
to round-off (atol 1e-12 m on values of order 0.1 m, a few ulps times the number of
operations).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from mjgear.simulation.metrics import GROUND_LOAD_CFC, cfc_filter, compute_metrics
from mjgear.simulation.history import DropHistory, ENERGY_TERMS, RESIDUAL_WINDOW, unloading_window_mean
from histories import (
    ATTACHMENT_HEIGHT, BELLY_HEIGHT, CG_HEIGHT, CORNER_HEIGHT, DT, LIFT_RATIO, MASS,
    N_IMPACT, N_SAMPLES, T_IMPACT_END, WEIGHT, _knots, _time, synthetic_history,
)

# CFC 60 design (SAE J211-1 Appendix C): 2-pole Butterworth corner at 2.0775 · CFC, run
# forward and backward, so |H(f)| = 1/(1 + (f/f_d)^4): −3 dB (1/√2) at 100 Hz
DESIGN_CORNER = 2.0775 * GROUND_LOAD_CFC  # [Hz]


def _steady_amplitude(frequency: float) -> tuple[float, float]:
    """Amplitude and phase [rad] of a unit sine after ``cfc_filter`` at 5 kHz, by least
    squares on a·sin + b·cos over the middle half of a 1 s record (the filter's transients,
    decaying as exp(−ζ ω_d t) with ζ ω_d ≈ 550 s⁻¹, are gone there)."""
    t = np.arange(5001) * DT
    filtered = cfc_filter(np.sin(2.0 * math.pi * frequency * t), DT)
    middle = (t >= 0.25) & (t <= 0.75)
    basis = np.column_stack([np.sin(2.0 * math.pi * frequency * t[middle]), np.cos(2.0 * math.pi * frequency * t[middle])])
    (a, b), *_ = np.linalg.lstsq(basis, filtered[middle], rcond=None)
    return math.hypot(a, b), math.atan2(b, a)


# ====================================================================== CFC 60 filter


def test_cfc60_magnitude_has_the_sae_j211_design_values():
    # J211's CFC 60: −3 dB at 100 Hz; tolerance ±0.005, i.e. the corner to ±0.6 %
    # (d|H|/d ln f_d = 0.83 there: a 5 % error of the constant 2.0775 moves |H(100 Hz)| by
    # ±0.04). The bilinear transform's warping at 5 kHz adds only 7e-4 to the analog 0.7071.
    np.testing.assert_allclose(_steady_amplitude(100.0)[0], 1.0 / math.sqrt(2.0), rtol=0.0, atol=0.005)
    # flat at low frequency: 1 − (10/124.65)^4 = 1 − 4.1e-5 by design
    np.testing.assert_allclose(_steady_amplitude(10.0)[0], 1.0, rtol=0.0, atol=1e-3)
    # strongly attenuated a decade up: (124.65/1000)^4 = 2.4e-4 by design (−72 dB)
    assert _steady_amplitude(1000.0)[0] < 1e-3


@pytest.mark.parametrize("frequency", [1.0, 10.0, 50.0, 100.0, 200.0, 1000.0])
def test_cfc60_magnitude_is_the_prewarped_butterworth(frequency):
    # the digital filter: the bilinear transform maps f to tan(π f T), and J211 prewarps
    # the corner the same way, so forward + backward gives exactly
    # |H| = 1/(1 + (tan(π f T)/tan(π f_d T))^4). The least-squares amplitude is exact
    # to about 1e-12 (round-off of 2500 samples); 1e-9 relative leaves room.
    expected = 1.0 / (1.0 + (math.tan(math.pi * frequency * DT) / math.tan(math.pi * DESIGN_CORNER * DT)) ** 4)
    amplitude, phase = _steady_amplitude(frequency)
    np.testing.assert_allclose(amplitude, expected, rtol=1e-9, atol=0.0)
    # zero phase: forward and backward passes cancel (a causal 2-pole lags by up to π)
    np.testing.assert_allclose(phase, 0.0, rtol=0.0, atol=1e-9)


def test_cfc60_keeps_a_symmetric_pulse_in_place():
    # a 5 ms Gaussian load pulse at t = 0.1 s: zero lag leaves its filtered peak on the
    # same sample and the filtered pulse symmetric about it. A causal filter applied
    # twice delays it by twice the group delay √2/ω_d ≈ 1.8 ms, i.e. 18 samples.
    t = np.arange(1001) * DT
    centre = 500
    pulse = np.exp(-0.5 * ((t - t[centre]) / 5e-3) ** 2)
    filtered = cfc_filter(pulse, DT)
    assert int(np.argmax(filtered)) == centre
    # the filter does act on it (its spectrum reaches ~30 Hz): the peak drops 1.1 %
    assert 0.95 < filtered[centre] < 0.999
    # symmetric to round-off (measured 3e-15; 1e-12): the record's ends, where the padding
    # breaks the symmetry, are 60 ms (30 decay times) beyond the samples compared
    k = np.arange(1, 200)
    np.testing.assert_allclose(filtered[centre + k], filtered[centre - k], rtol=0.0, atol=1e-12)


# ======================================================================== efficiency


def test_rectangular_force_stroke_has_unit_efficiency():
    # constant force F0 during the compression: constant deceleration a from v0 = 2 m/s,
    # bottom at 0.05 s (stroke 0.05 m, samples unevenly spaced in stroke); the skids leave at
    # 0.1 s. η = F0 · S / (F0 · S) = 1: trapezoid rule exact for a constant integrand, the
    # filter leaves a constant unchanged (odd padding) and its ringing at the 0.1 s step has
    # decayed by exp(−27) at the bottom, 50 ms earlier; 1e-9 covers round-off.
    t = _time()
    v0, t_bottom = 2.0, 0.05
    a = v0 / t_bottom
    stroke = np.where(t <= T_IMPACT_END, v0 * t - 0.5 * a * t**2, 0.0)
    force0 = MASS * a + (1.0 - LIFT_RATIO) * WEIGHT
    force = np.where(t <= T_IMPACT_END, force0, 0.0)
    metrics = compute_metrics(synthetic_history(ground_force=force, cg_height=CG_HEIGHT - stroke))
    np.testing.assert_allclose(metrics.efficiency, 1.0, rtol=0.0, atol=1e-9)


def test_linear_spring_has_efficiency_one_half():
    # F = k · stroke with the CG on a 5 Hz sine (bottom at 0.05 s): ∫ k s ds / (k S · S) = ½.
    # The trapezoid rule is exact for an integrand linear in the stroke, however uneven
    # the steps. The filter scales a 5 Hz sine by 1 − 2.6e-6 (|H| of the design), which
    # cancels in the ratio, and its response to the kink at lift-off (0.1 s) has decayed by
    # exp(−27) at the bottom; what is left is its start-up transient (60 samples of odd
    # padding, initial state set for a constant): up to 1e-5 of the peak force over the
    # first 10 ms, measured 3.5e-7 in η. Tolerance 5e-6.
    t = _time()
    stroke = 0.08 * np.sin(2.0 * math.pi * 5.0 * t)
    force = 3.0e5 * np.maximum(stroke, 0.0)  # k = 300 kN/m; no pull after lift-off
    # while unloading (from 0.16 s, 60 ms after the impact) the CG is put lower than at
    # the bottom: the compression stroke is the impact's
    stroke = np.where(t >= 0.16, 0.1, stroke)
    metrics = compute_metrics(synthetic_history(ground_force=force, cg_height=CG_HEIGHT - stroke))
    np.testing.assert_allclose(metrics.efficiency, 0.5, rtol=0.0, atol=5e-6)


# ============================================================================ strains

# peak strain of each hinge (same order as HINGES) [-]; the skids' are the largest
PEAK_STRAIN = np.array([0.010, 0.002, 0.008, 0.004, 0.004, 0.006, 0.005, 0.003, 0.02, 0.02, 0.02, 0.02])


def _strain_history() -> np.ndarray:
    """Each hinge's strain: a triangle (±20 ms) peaking at PEAK_STRAIN on its own sample
    between 0.01 and 0.09 s; while unloading 1.5 times as much, which the metrics of the
    impact must not see."""
    sample = np.arange(N_SAMPLES)[:, None]
    peak_sample = np.linspace(50, 450, PEAK_STRAIN.size).round()[None, :]
    shape = np.clip(1.0 - np.abs(sample - peak_sample) / 100.0, 0.0, None)
    return PEAK_STRAIN * np.where(sample < N_IMPACT, shape, 1.5)


def test_strain_average_and_variation_are_length_weighted():
    metrics = compute_metrics(synthetic_history(strain=_strain_history()))
    # by hand over fwd_L, fwd_R, rear_L, rear_R (skids left out), lengths sum to 1.6 m:
    # ∫ε dl = (0.001 + 0.0006) + (0.0008 + 0.0012) + (0.001 + 0.0009) + (0.00125 + 0.00045)
    #       = 0.0072 m → ε_AVE = 0.0045
    # (the unweighted mean is 0.00525; the left halves alone give 0.004375; with the skids 0.0131)
    # ∫(ε − ε_AVE)² dl = 4.9e-6 + 1.3e-6 + 4e-7 + 4e-7 = 7.0e-6 m → f_Δε = √(7.0e-6 / 1.6)
    # exact arithmetic on a dozen numbers: round-off, 1e-12 relative
    np.testing.assert_allclose(metrics.strain_average, 0.0045, rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(metrics.strain_variation, math.sqrt(4.375e-6), rtol=1e-12, atol=0.0)


# ================================================================= deflections etc.

# knots of the impact: 0.02 s steps, the last at the end of the impact (0.1 s)
IMPACT_KNOTS = (0.0, 0.02, 0.04, 0.06, 0.08, 0.10)
# the compression of each corner (CORNERS: fwd-left, fwd-right, rear-left, rear-right) [m]
DEFLECTION_FWD_L = (0.0, 0.080, 0.060, 0.030, 0.010, 0.010)
DEFLECTION_FWD_R = (0.0, 0.080, 0.080, 0.010, 0.010, 0.010)
DEFLECTION_REAR_L = (0.0, 0.030, 0.090, 0.120, 0.015, 0.010)
DEFLECTION_REAR_R = (0.0, 0.030, 0.070, 0.130, 0.015, 0.010)
RESIDUAL = np.array([0.004, 0.002, 0.006, 0.007])  # per corner [m]


def _deflection_history() -> DropHistory:
    """Corners that compress as the knots say during the impact, while the fuselage also
    sinks bodily by 0.1 m (in ``attachment_height`` only: the compression is the corner
    heights' loss, which rigid motion leaves alone, so a metric that read the height lost
    would be 0.1 m high). While unloading, larger values that only a metric reading the
    unloading would see."""
    t_unload = T_IMPACT_END + DT
    t_end = (N_SAMPLES - 1) * DT
    t_window = t_end - RESIDUAL_WINDOW
    knots = zip(DEFLECTION_FWD_L, DEFLECTION_FWD_R, DEFLECTION_REAR_L, DEFLECTION_REAR_R)
    drop = {t: values for t, values in zip(IMPACT_KNOTS, knots)}
    # unloading: forward 0.15 m throughout, rear 0 → 0.3 m (|δ_fwd − δ_rear| ≤ 0.15 m)
    drop.update({t_unload: (0.15, 0.15, 0.0, 0.0), t_end: (0.15, 0.15, 0.3, 0.3)})
    drop = _knots(drop)
    corner = CORNER_HEIGHT - drop
    # residuals: a transient (20–30 mm) up to the window, then RESIDUAL ± 1 mm, linear
    # across the window (mean RESIDUAL)
    unloading = _time() > T_IMPACT_END
    window = _time() >= t_window
    corner[unloading & ~window] = CORNER_HEIGHT - np.array([0.02, 0.02, 0.03, 0.03])
    spread = np.linspace(-1.0, 1.0, int(window.sum()))[:, None] * np.full(4, 1e-3)
    corner[window] = CORNER_HEIGHT - RESIDUAL + spread
    sinking = _knots({0.0: 0.0, 0.1: 0.1, t_end: 0.1})[:, None]
    attachment = ATTACHMENT_HEIGHT - drop[:, [0, 1, 2]] - sinking
    belly = _knots({0.0: BELLY_HEIGHT, 0.04: BELLY_HEIGHT - (0.0, 0.15, 0.0, 0.05), 0.06: BELLY_HEIGHT - (0.0, 0.10, 0.25, 0.05),
                    0.1: BELLY_HEIGHT - 0.01, t_end: BELLY_HEIGHT + 0.05})
    return synthetic_history(attachment_height=attachment, corner_height=corner, belly_height=belly)


def test_deflections_are_each_corners_largest_compression_over_the_impact():
    metrics = compute_metrics(_deflection_history(), failure_deflection=0.3)
    # knots on samples, values exact to round-off (atol 1e-12 m)
    for name, knots in (("fwd_left", DEFLECTION_FWD_L), ("fwd_right", DEFLECTION_FWD_R),
                        ("rear_left", DEFLECTION_REAR_L), ("rear_right", DEFLECTION_REAR_R)):
        np.testing.assert_allclose(getattr(metrics, f"deflection_{name}"), max(knots), rtol=0.0, atol=1e-12)
    # each member: its larger corner (forward 80 mm on both sides, rear 130 mm on the right)
    np.testing.assert_allclose(metrics.deflection_fwd, 0.080, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(metrics.deflection_rear, 0.130, rtol=0.0, atol=1e-12)
    # δ_fwd − δ_rear per side at the knots: left 0, +50, −30, −90, −5, 0 mm; right 0, +50,
    # +10, −120, −5, 0 mm → 120 mm (right, 0.06 s). The mean of the sides would give 105 mm,
    # the left alone 90 mm, the mean of the forward corners against the right rear 110 mm.
    np.testing.assert_allclose(metrics.delta_deflection, 0.120, rtol=0.0, atol=1e-12)
    # MS = δ_U/δ0 − 1 with δ0 the largest corner's compression, 0.13 m
    np.testing.assert_allclose(metrics.margin_of_safety, 0.3 / 0.13 - 1.0, rtol=1e-12, atol=0.0)


def test_a_level_drops_corners_reduce_to_the_papers_two_deflections():
    # both sides equal: δ_fwd, δ_rear and Δδ are the paper's two-curve values
    history = _deflection_history()
    level = history.corner_height.copy()
    level[:, 1], level[:, 3] = level[:, 0], level[:, 2]
    metrics = compute_metrics(dataclasses.replace(history, corner_height=level))
    np.testing.assert_allclose(metrics.deflection_fwd, max(DEFLECTION_FWD_L), rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(metrics.deflection_rear, max(DEFLECTION_REAR_L), rtol=0.0, atol=1e-12)
    paper = max(abs(f - r) for f, r in zip(DEFLECTION_FWD_L, DEFLECTION_REAR_L))  # 90 mm
    np.testing.assert_allclose(metrics.delta_deflection, paper, rtol=0.0, atol=1e-12)


def test_clearance_is_the_lowest_belly_point():
    # belly point 2 comes down 0.25 m at 0.06 s: 0.45 − 0.25 = 0.20 m (point 1's lowest,
    # at 0.04 s, is 0.23 m; the first sample's lowest 0.38 m)
    metrics = compute_metrics(_deflection_history())
    np.testing.assert_allclose(metrics.clearance, 0.20, rtol=0.0, atol=1e-12)


def test_dynamic_unloading_settles_to_the_mean_over_the_last_window():
    history = _deflection_history()
    # the window [t_end − RESIDUAL_WINDOW, t_end] starts on a sample, so that an off-by-one
    # at its edge shows (1 mm / 150 samples = 6.7 µm)
    assert (history.time == history.time[-1] - RESIDUAL_WINDOW).sum() == 1
    settled = unloading_window_mean(history.time, history.phase, history.corner_height)
    metrics = compute_metrics(dataclasses.replace(history, settled_corner_height=settled))
    # the window's mean is RESIDUAL (the ±1 mm spread is antisymmetric); each member takes
    # its larger corner: forward 4 mm (left), rear 7 mm (right). Round-off of a 151-sample
    # mean: atol 1e-12 m.
    for name, value in zip(("fwd_left", "fwd_right", "rear_left", "rear_right"), RESIDUAL):
        np.testing.assert_allclose(getattr(metrics, f"residual_deflection_{name}"), value, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(metrics.residual_deflection_fwd, 0.004, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(metrics.residual_deflection_rear, 0.007, rtol=0.0, atol=1e-12)


def test_residual_deflection_is_the_settled_shape_against_touchdown():
    # residual = corner height at touchdown − settled (static solve or window mean)
    settled = CORNER_HEIGHT - np.array([0.004, 0.002, 0.007, 0.005])
    metrics = compute_metrics(synthetic_history(settled_corner_height=settled))
    np.testing.assert_allclose(metrics.residual_deflection_fwd, 0.004, rtol=0.0, atol=1e-15)
    np.testing.assert_allclose(metrics.residual_deflection_rear, 0.007, rtol=0.0, atol=1e-15)
    np.testing.assert_allclose(metrics.residual_deflection_rear_right, 0.005, rtol=0.0, atol=1e-15)


def test_residual_deflection_is_nan_without_unloading():
    history = synthetic_history(phase=np.zeros(N_SAMPLES, dtype=np.int8), settled_corner_height=np.full(4, np.nan))
    metrics = compute_metrics(history)
    assert math.isnan(metrics.residual_deflection_fwd) and math.isnan(metrics.residual_deflection_rear)
    assert np.isnan(unloading_window_mean(history.time, history.phase, history.corner_height)).all()


# ======================================================== loads, peaks and energy


def _sin2(t: np.ndarray, start: float, duration: float) -> np.ndarray:
    """sin² pulse of unit height on [start, start + duration]."""
    inside = (t >= start) & (t <= start + duration)
    return np.where(inside, np.sin(math.pi * (t - start) / duration) ** 2, 0.0)


def test_load_factor_peak_time_and_damper_force():
    t = _time()
    force0 = 3.0 * WEIGHT
    # an 80 ms sin² pulse peaking at 0.04 s with a 1 kHz ripple of 10 % (contact chatter,
    # which the raw peak would include), and while unloading a larger pulse (0.16–0.20 s,
    # 60 ms from the impact's end) that the impact's metrics must not see
    pulse = _sin2(t, 0.0, 0.08)
    force = force0 * pulse * (1.0 + 0.1 * np.sin(2.0 * math.pi * 1000.0 * t)) + 2.0 * force0 * _sin2(t, 0.16, 0.04)
    # damper 0: −4 kN compressing, +4.5 kN extending, −9 kN while unloading; damper 1: −5 kN
    damper = np.column_stack([
        -4.0e3 * _sin2(t, 0.0, 0.04) + 4.5e3 * _sin2(t, 0.05, 0.04) - 9.0e3 * _sin2(t, 0.15, 0.04),
        -5.0e3 * _sin2(t, 0.02, 0.04),
    ])
    metrics = compute_metrics(synthetic_history(ground_force=force, damper_force=damper))
    # the filter lowers the peak by the cosine's attenuation at 12.5 Hz, ½ (12.5/124.65)^4
    # = 5e-5 relative (the zero-phase filter does not move it), and leaves 1.4e-4 of the
    # ripple, 1.4e-5 relative: 2e-4 relative (the raw peak is 9 % higher)
    np.testing.assert_allclose(metrics.peak_ground_force, force0, rtol=2e-4, atol=0.0)
    np.testing.assert_allclose(metrics.ground_load_factor, 3.0, rtol=2e-4, atol=0.0)
    # n_LG = F/W + L
    np.testing.assert_allclose(metrics.load_factor, 3.0 + LIFT_RATIO, rtol=2e-4, atol=0.0)
    # the peak stays on the centre sample (zero lag): half a sample
    np.testing.assert_allclose(metrics.time_of_peak, 0.04, rtol=0.0, atol=0.5 * DT)
    # largest magnitude over both dampers during the impact (the sin² peaks fall on samples)
    np.testing.assert_allclose(metrics.max_damper_force, 5.0e3, rtol=1e-12, atol=0.0)


def test_attitude_and_penetration_peaks():
    t = _time()
    roll = 0.03 * _sin2(t, 0.0, 0.04) - 0.05 * _sin2(t, 0.12, 0.04)  # largest magnitude while unloading
    pitch = -0.02 * _sin2(t, 0.02, 0.04) + 0.01 * _sin2(t, 0.06, 0.02)
    penetration = 1.5e-3 * _sin2(t, 0.0, 0.08) + 3.0e-3 * _sin2(t, 0.15, 0.04)  # the unloading's is not the impact's
    metrics = compute_metrics(synthetic_history(roll=roll, pitch=pitch, penetration=penetration))
    # sin² peaks on samples: exact to round-off
    np.testing.assert_allclose(metrics.max_roll, 0.05, rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(metrics.max_pitch, 0.02, rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(metrics.peak_penetration, 1.5e-3, rtol=1e-12, atol=0.0)


def test_energy_error_is_the_largest_imbalance_over_the_largest_input():
    t = _time()
    e_input = 1000.0 + 1000.0 * t / t[-1]  # 1 → 2 kJ [J]
    i_over, i_under = 200, 1000  # t = 0.04 s (input 1181.8 J), 0.2 s (1909.1 J)
    # out exceeds the input by 3 % at 0.04 s (35.5 J) and falls short by 2.5 % at 0.2 s
    # (47.7 J): the largest relative imbalance is not the largest absolute one, which
    # counts, over the largest input (2 kJ)
    relative = np.zeros_like(t)
    relative[i_over], relative[i_under] = -0.03, 0.025
    terms = {name: e_input / len(ENERGY_TERMS) for name in ENERGY_TERMS}
    terms["contact"] = terms["contact"] - relative * e_input
    metrics = compute_metrics(synthetic_history(energy={"input": e_input, **terms}))
    # a sum of seven terms of order 200 J: round-off, 1e-12 relative
    np.testing.assert_allclose(metrics.energy_error, 0.025 * e_input[i_under] / 2000.0, rtol=1e-12, atol=0.0)
    # balanced, the error is round-off only: every term is counted (one left out: 1/7)
    balanced = {name: e_input / len(ENERGY_TERMS) for name in ENERGY_TERMS}
    assert compute_metrics(synthetic_history(energy={"input": e_input, **balanced})).energy_error < 1e-14


def test_energy_error_of_a_slow_touchdown_is_not_its_first_millijoules():
    """An elastic touchdown at 1 mm/s brings in 8 mJ in its first 0.4 ms, while the soft
    welds settle by 1 mJ; the drop then takes in 254 J and never loses more than 0.16 J
    (measured). Relative to the input at each instant that read 15 %; relative to the
    largest input it is the 0.06 % it is."""
    t = _time()
    e_input = 254.0 * np.minimum(1.0, (t / 0.2) ** 2)  # 0 → 254 J [J]
    imbalance = np.where(t < 1e-3, 1.2e-3, 0.16 * np.sin(np.pi * t / t[-1]))  # [J]
    terms = {name: e_input / len(ENERGY_TERMS) for name in ENERGY_TERMS}
    terms["constraint"] = terms["constraint"] - imbalance
    metrics = compute_metrics(synthetic_history(energy={"input": e_input, **terms}))
    np.testing.assert_allclose(metrics.energy_error, np.abs(imbalance).max() / 254.0, rtol=1e-9)
    assert metrics.energy_error < 1e-3


def test_a_landing_fails_where_and_when_the_fuselage_reaches_the_ground_or_a_tube_breaks():
    """The synthetic backbone ends at 2 % strain (its failure strain). Strains below it
    and a belly above the ground are a landing that holds; the first of a belly point at
    the ground or a hinge at or past 2 % (the table's end: a failure, never a reading) is the
    failure, named with the member, place and time."""
    base = synthetic_history()
    n, n_hinges = base.strain.shape
    strain = np.zeros((n, n_hinges))
    strain[100:, 3] = 0.0199  # below the failure strain: still whole
    held = compute_metrics(synthetic_history(strain=strain))
    assert held.failure == "" and not held.failed and math.isnan(held.failure_time)
    broken = strain.copy()
    broken[300:, 5] = 0.0201  # past it from sample 300
    belly = np.tile(BELLY_HEIGHT, (n, 1))
    belly[400:, 2] = -0.001  # a belly point below the ground from sample 400
    m = compute_metrics(synthetic_history(strain=broken, belly_height=belly))
    member = str(base.hinge_member[5])
    assert m.failed and m.failure_time == pytest.approx(base.time[300], rel=1e-12)
    assert f"passes its failure strain 0.02 at arc length {base.hinge_arc_length[5]:.3f} m" in m.failure
    assert member.split("_")[0] in ("fwd", "rear", "skid")
    # the fuselage first: it fails the landing before the tube does
    belly[200:, 2] = 0.0
    m = compute_metrics(synthetic_history(strain=broken, belly_height=belly))
    assert m.failure.startswith("the fuselage reaches the ground (belly point 2)")
    assert m.failure_time == pytest.approx(base.time[200], rel=1e-12)
    # the failure survives the round trip through plain data (archives, metrics.json)
    again = type(m).from_dict(m.to_dict())
    assert again.failure == m.failure and again.failure_time == m.failure_time


def test_the_spread_within_an_element_is_that_of_the_quadratic_through_its_edges_with_its_mean():
    """element_strain_variance against the variance of the quadratic computed here by 2001-point
    quadrature: ends 2 and 6 (x = ∓1), mean 2 → ε(x) = 1 + 2x + 3x² (variance 2.1333…); a linear
    field (mean at the middle, 0.004 → 0.010) has (Δε)²/12; an element with one end not recovered
    (a free end) is uniform. Tolerance 1e-8: the trapezoid rule's error on 200,001 points (1e-10)."""
    from mjgear.simulation.metrics import EdgeStrains, element_strain_variance

    x = np.linspace(-1.0, 1.0, 200_001)

    def variance(f):
        return np.trapezoid((f - np.trapezoid(f, x) / 2.0) ** 2, x) / 2.0

    # one member of three elements (hinges 0, 1, 2) and a fourth hinge on a free-ended skid
    edges = EdgeStrains(member=np.array(["m"] * 4), arc_length=np.arange(4.0),
                        hinges=np.array([[-1, 0], [0, 1], [1, 2], [2, -1]]), peak_moment=np.zeros(4),
                        side_strain=np.array([[np.nan, 2.0], [6.0, 0.004], [0.010, 0.3], [0.3, np.nan]]),
                        strain=np.zeros(4))
    result = element_strain_variance(np.array([2.0, 0.007, 0.3, 0.5]), edges)
    assert result[0] == pytest.approx(variance(1.0 + 2.0 * x + 3.0 * x**2), rel=1e-8)
    assert result[1] == pytest.approx(0.006**2 / 12.0, rel=1e-12)
    assert result[1] == pytest.approx(variance(0.007 + 0.003 * x), rel=1e-8)
    assert result[2] == 0.0 and result[3] == 0.0  # uniform; and a hinge without edges


def test_the_strain_variation_adds_each_elements_own_spread():
    """compute_metrics' f_Δε is the spread between the elements plus the spread within each
    (strain_statistics with the edge strains); ε_AVE is the elements' means alone. A
    one-member history in the elastic range with a linear moment: within each element the
    strain is linear, so f_Δε² − (midpoint rule)² is the length-weighted (Δε)²/12 of its elements."""
    from histories import STEP, one_member_history
    from mjgear.structure.library import get_material
    from mjgear.simulation.metrics import edge_strains, strain_statistics

    history, _, s = one_member_history(get_material("Al7075-T6"), lambda x: 1500.0 - 1000.0 * x,
                                       amplitudes=(0.5, 1.0), steps=(STEP,))
    peak = history.strain[history.phase == 0].max(axis=0)
    edges = edge_strains(history)
    average, spread = strain_statistics(history, peak, edges)
    plain_average, plain = strain_statistics(history, peak)
    assert average == plain_average
    ends = np.array([[edges.side_strain[k + 1, 0] - edges.side_strain[k, 1]] for k in range(s.size)]).ravel()
    expected = plain**2 + float((ends**2 / 12.0) @ history.hinge_length) / float(history.hinge_length.sum())
    assert spread**2 == pytest.approx(expected, rel=1e-9)
    assert spread > plain
