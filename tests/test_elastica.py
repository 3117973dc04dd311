"""Reference elastica of an elastic–plastic cantilever under a tip dead load.

Checked against the linear beam formula, the elliptic-integral closed form of the
elastic elastica, an independent arc-length integration (``solve_ivp``) and
physical bounds for the suite's 7075-T6 reference case.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from scipy.special import ellipe, ellipeinc, ellipk, ellipkinc

from mjgear.analyses.elastica import ElasticaSolution, cantilever_load_deflection, cantilever_tip_load
from mjgear.structure.section import MomentCurvature, moment_curvature

LENGTH = 0.8  # suite reference cantilever length L [m]
DEFLECTION = 0.08  # suite reference tip deflection [m]


@pytest.fixture(scope="module")
def curve(reference_tube, al7075) -> MomentCurvature:
    return moment_curvature(reference_tube, al7075)


@pytest.fixture(scope="module")
def reference(curve) -> ElasticaSolution:
    return cantilever_tip_load(curve, LENGTH, DEFLECTION)


def linear_curve(bending_stiffness: float, max_curvature: float) -> MomentCurvature:
    """A purely linear elastic backbone M = EI κ up to ``max_curvature`` [1/m]."""
    kappa = np.linspace(0.0, max_curvature, 801)
    ultimate = bending_stiffness * max_curvature
    return MomentCurvature(
        method="fiber",
        curvature=kappa,
        moment=bending_stiffness * kappa,
        bending_stiffness=bending_stiffness,
        yield_moment=ultimate,
        yield_curvature=max_curvature,
        ultimate_moment=ultimate,
        failure_curvature=max_curvature,
        outer_radius=0.0381,
    )


def elliptic_elastica(alpha: float) -> tuple[float, float]:
    """(y_tip/L, (L − x_tip)/L) of the elastic elastica under a perpendicular tip dead load.

    With α = P L²/EI: √α = K(k) − F(φ1, k), sin φ1 = 1/(k√2); then
    y_tip/L = 1 − 2 [E(k) − E(φ1, k)]/√α and x_tip/L = 2 k cos φ1/√α
    (Timoshenko & Gere §7.2 notation; derived from 1 + sin ψ = 2k² sin² φ).
    """

    def length_mismatch(k: float) -> float:
        return ellipk(k * k) - ellipkinc(math.asin(1.0 / (k * math.sqrt(2.0))), k * k) - math.sqrt(alpha)

    k = brentq(length_mismatch, (1.0 + 1e-15) / math.sqrt(2.0), 1.0 - 1e-15, xtol=1e-15)
    phi1 = math.asin(1.0 / (k * math.sqrt(2.0)))
    y_tip = 1.0 - 2.0 * (ellipe(k * k) - ellipeinc(phi1, k * k)) / math.sqrt(alpha)
    x_tip = 2.0 * k * math.cos(phi1) / math.sqrt(alpha)
    return y_tip, 1.0 - x_tip


# --------------------------------------------------------------------------- 1. linear limit
def test_small_deflection_is_the_linear_cantilever(curve):
    deflection = 1e-4 * LENGTH
    solution = cantilever_tip_load(curve, LENGTH, deflection)
    linear = 3.0 * curve.bending_stiffness * deflection / LENGTH**3
    # Brief bar 1e-4; measured 7e-8 (trapezoid error O(n⁻²) at 2001 nodes; the
    # geometric nonlinearity is O((δ/L)²) = 1e-8).
    assert solution.load == pytest.approx(linear, rel=1e-4)
    # Brief bar 1e-9 m: M_root = 23 N·m is far inside the elastic range, so κ − M/EI is
    # round-off only (measured ~1e-20 m).
    assert abs(solution.residual_tip_deflection) < 1e-9
    assert solution.tip_deflection == deflection
    assert solution.arc_length[0] == 0.0 and solution.arc_length[-1] == pytest.approx(LENGTH, rel=1e-15)
    # Root moment P x_tip and M = EI κ at the clamp (elastic): both to the 1e-4 brief bar.
    assert solution.root_moment == pytest.approx(solution.load * LENGTH, rel=1e-4)
    assert solution.curvature_max[0] * curve.bending_stiffness == pytest.approx(solution.root_moment, rel=1e-4)


# --------------------------------------------------------------------------- 2. elastic elastica
def test_closed_form_reproduces_bisshopp_drucker_table():
    # Bisshopp & Drucker (1945) tabulate δ/L to 4 decimals: 0.3017 at α = 1, 0.4934 at α = 2
    # (closed form 0.30172 and 0.49346); abs 1e-4 is the table's last digit.
    assert elliptic_elastica(1.0)[0] == pytest.approx(0.3017, abs=1e-4)
    assert elliptic_elastica(2.0)[0] == pytest.approx(0.4934, abs=1e-4)
    # Shortening from the same closed form (an independent shooting with solve_ivp gives
    # 0.160642 at α = 2); abs 1e-5 covers the 5th-decimal rounding of these values.
    assert elliptic_elastica(1.0)[1] == pytest.approx(0.05643, abs=1e-5)
    assert elliptic_elastica(2.0)[1] == pytest.approx(0.16064, abs=1e-5)


@pytest.mark.parametrize("alpha", [0.25, 1.0, 2.0, 5.0])
def test_elastic_elastica_matches_elliptic_closed_form(alpha):
    bending_stiffness, length = 1.0e4, 1.0
    curve = linear_curve(bending_stiffness, max_curvature=20.0)
    y_ref, shortening_ref = elliptic_elastica(alpha)
    solution = cantilever_tip_load(curve, length, y_ref * length)
    # Brief bar 1e-4 relative; measured ≤ 1.3e-7 (trapezoid O(n⁻²) at 2001 nodes).
    assert solution.load * length**2 / bending_stiffness == pytest.approx(alpha, rel=1e-4)
    assert -solution.tip_axial_displacement / length == pytest.approx(shortening_ref, rel=1e-4)
    # Linear material: κ_res = κ − M/EI is round-off (measured < 1e-15 1/m), no permanent set.
    assert np.max(np.abs(solution.residual_curvature)) < 1e-12
    assert abs(solution.residual_tip_deflection) < 1e-12


# --------------------------------------------------------------------------- 3. suite reference case
def test_reference_case_is_physically_sensible(curve, reference, record_property):
    strain = reference.curvature_max[0] * curve.outer_radius
    record_property("load_N", reference.load)
    record_property("residual_tip_deflection_m", reference.residual_tip_deflection)
    record_property("root_outer_strain", strain)
    print(
        f"\n7075-T6 76.2x6.35 mm, L = {LENGTH} m, δ = {DEFLECTION} m: P = {reference.load:.6g} N, "
        f"residual = {reference.residual_tip_deflection:.6g} m, root strain = {strain:.4%}, "
        f"M_root = {reference.root_moment:.6g} N·m, x_tip − L = {reference.tip_axial_displacement:.6g} m"
    )
    # Brief: root outer strain 2–4 % (measured 3.62 %).
    assert 0.02 < strain < 0.04
    # Below the linear elastic prediction (plasticity softens; measured 0.73 of it).
    assert reference.load < 3.0 * curve.bending_stiffness * DEFLECTION / LENGTH**3
    # Brief bounds: 0.9 M_p/L < P < 1.15 M_ult/L, M_p = Z Fty, Z = (D³ − d³)/6 (measured 1.07 M_p/L).
    outer, inner = 0.0762, 0.0762 - 2 * 0.00635
    plastic_moment = (outer**3 - inner**3) / 6.0 * 503e6
    assert 0.9 * plastic_moment / LENGTH < reference.load < 1.15 * curve.ultimate_moment / LENGTH
    assert reference.root_moment < curve.ultimate_moment
    # Permanent set: positive and smaller than the peak deflection (measured 0.022 m).
    assert 0.0 < reference.residual_tip_deflection < DEFLECTION
    # The tip shortens along the axis.
    assert reference.tip_axial_displacement < 0.0
    # Monotonic: curvature falls from the clamp to zero at the tip (M = 0 there).
    assert np.all(np.diff(reference.curvature_max) <= 0.0) and reference.curvature_max[-1] == 0.0
    # κ_res >= 0 (the chords of the convex κ(M) lie above it); -1e-12 allows round-off.
    assert np.all(reference.residual_curvature >= -1e-12)


def test_reference_case_converges(curve, reference):
    fine = cantilever_tip_load(curve, LENGTH, DEFLECTION, n_nodes=8001)
    # Brief bars: 1e-4 on the load, 1e-3 on the residual (measured 3e-8 and 8e-6).
    assert reference.load == pytest.approx(fine.load, rel=1e-4)
    assert reference.residual_tip_deflection == pytest.approx(fine.residual_tip_deflection, rel=1e-3)
    assert fine.arc_length.shape == fine.curvature_max.shape == fine.residual_curvature.shape == (8001,)


def test_reference_case_satisfies_arc_length_kinematics(curve, reference):
    """Integrate ψ' = κ(P (x_tip − x)), x' = cos ψ, y' = sin ψ along s with DOP853 from the
    solution's P and x_tip: the tip must land at (x_tip, δ) — an independent check of the
    first-integral quadrature."""
    load = reference.load
    x_tip = LENGTH + reference.tip_axial_displacement

    def rhs(_s: float, state: np.ndarray) -> list[float]:
        kappa = np.interp(load * (x_tip - state[1]), curve.moment, curve.curvature)
        return [kappa, math.cos(state[0]), math.sin(state[0])]

    sol = solve_ivp(rhs, (0.0, LENGTH), [0.0, 0.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)
    # Measured 1e-7 relative in y and 1e-10 in x: the quadrature's O(n⁻²) error at 2001
    # nodes; 1e-6 leaves a margin of 10.
    assert sol.y[2, -1] == pytest.approx(DEFLECTION, rel=1e-6)
    assert sol.y[1, -1] == pytest.approx(x_tip, rel=1e-6)
    # Curvature at the nodes: measured 3e-9 1/m against κ_max(0) = 0.95 1/m.
    x_nodes = sol.sol(reference.arc_length)[1]
    kappa = np.interp(load * (x_tip - x_nodes), curve.moment, curve.curvature)
    np.testing.assert_allclose(reference.curvature_max, kappa, rtol=0, atol=1e-6 * reference.curvature_max[0])


def elastic_alpha(deflection_ratio: float) -> float:
    """α = P L²/EI of the elastic elastica with tip deflection δ/L (inverts the closed form)."""
    return brentq(lambda alpha: elliptic_elastica(alpha)[0] - deflection_ratio, 1e-6, 10.0, xtol=1e-14)


def test_load_deflection_curve_is_the_elastic_elastica_below_yield(curve, reference_tube, al7075):
    """The 7075-T6 tube's load–deflection curve against the closed forms of an elastic beam
    while the outer fibre stays below 0.51 Fty: there the Ramberg–Osgood plastic strain
    0.002 (σ/Fty)^30.6 is below 2e-12, 5e-10 of the elastic strain, far under the
    quadrature error."""
    deflections = np.array([0.0008, 0.002, 0.005, 0.01, 0.02])  # δ/L = 0.001 … 0.025
    loads = cantilever_load_deflection(curve, LENGTH, deflections)
    ei = curve.bending_stiffness
    root_stress = loads[-1] * LENGTH * curve.outer_radius / reference_tube.second_moment
    assert root_stress < 0.51 * al7075.yield_stress  # still elastic
    # the elliptic-integral elastica with the tube's EI: measured 6e-8 (trapezoid O(n⁻²))
    exact = np.array([elastic_alpha(d / LENGTH) for d in deflections]) * ei / LENGTH**2
    np.testing.assert_allclose(loads, exact, rtol=1e-6)
    # small deflections: P = 3EIδ/L³, stiffened by the geometric nonlinearity O((δ/L)²)
    # (measured +1.03 (δ/L)²) plus the quadrature's 6e-8
    linear = 3.0 * ei * deflections / LENGTH**3
    ratio = deflections / LENGTH
    assert np.all(np.abs(loads / linear - 1.0) <= 1.5 * ratio**2 + 1e-7)
    assert loads[0] == pytest.approx(linear[0], rel=2e-6)


def test_load_deflection_curve_of_a_linear_backbone_is_the_large_deflection_elastica():
    # large deflections (δ/L up to 0.7) on a purely linear backbone: the elliptic closed form
    bending_stiffness, length = 1.0e4, 1.0
    alphas = np.array([0.25, 1.0, 2.0, 5.0])
    deflections = [elliptic_elastica(alpha)[0] * length for alpha in alphas]
    loads = cantilever_load_deflection(linear_curve(bending_stiffness, 20.0), length, deflections)
    # Brief bar 1e-4 relative; measured ≤ 1.3e-7 (trapezoid O(n⁻²) at 2001 nodes).
    np.testing.assert_allclose(loads * length**2 / bending_stiffness, alphas, rtol=1e-4)


def test_plasticity_softens_the_load_deflection_curve(curve):
    # past yield the tube carries less than the elastic elastica with its EI, and the
    # secant stiffness P/δ falls as the plastic zone grows
    deflections = np.array([0.04, 0.06, DEFLECTION, 0.1])
    loads = cantilever_load_deflection(curve, LENGTH, deflections)
    elastic = np.array([elastic_alpha(d / LENGTH) for d in deflections]) * curve.bending_stiffness / LENGTH**2
    assert np.all(np.diff(loads) > 0.0)
    assert np.all(loads < elastic)
    assert np.all(np.diff(loads / deflections) < 0.0)


# --------------------------------------------------------------------------- 4. bad input
@pytest.mark.parametrize("deflection", [0.0, -0.01, LENGTH, 2.0, math.nan])
def test_out_of_range_tip_deflection_is_rejected(curve, deflection):
    with pytest.raises(ValueError, match="tip_deflection must be in"):
        cantilever_tip_load(curve, LENGTH, deflection)


def test_deflection_beyond_ultimate_moment_is_rejected(curve):
    # The 7075-T6 tube reaches the ultimate moment at a tip deflection of ~0.124 m.
    with pytest.raises(ValueError, match="ultimate"):
        cantilever_tip_load(curve, LENGTH, 0.2)
    with pytest.raises(ValueError, match="ultimate"):
        cantilever_load_deflection(curve, LENGTH, [0.05, 0.2])
    # A linear backbone that ends at κ L = 0.5: α ≈ 0.5 only, δ/L ≈ 0.16.
    with pytest.raises(ValueError, match="ultimate"):
        cantilever_tip_load(linear_curve(1.0e4, 0.5), 1.0, 0.3)


def test_other_bad_input(curve):
    with pytest.raises(ValueError, match="length must be in"):
        cantilever_tip_load(curve, 0.0, 0.01)
    with pytest.raises(ValueError, match=r"tip_deflections\[1\] must be in"):
        cantilever_load_deflection(curve, LENGTH, [0.01, -0.02])
    with pytest.raises(ValueError, match="n_nodes must be in"):
        cantilever_tip_load(curve, LENGTH, 0.01, n_nodes=2)
