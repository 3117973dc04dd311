"""Tube sections and moment–curvature curves against closed forms and brute-force integration."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from conftest import elastic_perfectly_plastic
from mjgear.structure.library import get_material
from mjgear.structure.materials import Material
from mjgear.structure.section import TubeSection, bend_flexibility_factor, cozzone_moment, cozzone_stress, fiber_moment, moment_curvature


def exactly(message: str) -> str:
    """A pattern for pytest.raises(match=...) that matches the whole message, not a part."""
    return f"^{re.escape(message)}$"


def brute_force_moment(section: TubeSection, material: Material, curvature: float, n: int = 400) -> float:
    """∫ σ(κ y) y dA by plain Gauss–Legendre in (ρ, φ) with the exact σ(ε) — no tables."""
    x, w = np.polynomial.legendre.leggauss(n)
    r, big_r = section.inner_radius, section.outer_radius
    rho = 0.5 * (big_r - r) * (x + 1) + r
    w_rho = 0.5 * (big_r - r) * w
    phi = math.pi * (x + 1)  # full circle, no symmetry assumed
    w_phi = math.pi * w
    y = rho[:, None] * np.sin(phi)[None, :]
    integrand = material.stress(curvature * y) * y * rho[:, None]
    return float(w_rho @ integrand @ w_phi)


def test_section_properties_closed_forms(reference_tube):
    D, d = 0.0762, 0.0762 - 2 * 0.00635
    assert reference_tube.area == pytest.approx(math.pi / 4 * (D**2 - d**2), rel=1e-15)
    assert reference_tube.second_moment == pytest.approx(math.pi / 64 * (D**4 - d**4), rel=1e-15)
    assert reference_tube.polar_moment == pytest.approx(math.pi / 32 * (D**4 - d**4), rel=1e-15)
    # Q of a half annulus = 2/3 (R³ − r³); shape factor 1.381 from physics-references.md.
    assert reference_tube.first_moment_half == pytest.approx(2 / 3 * ((D / 2) ** 3 - (d / 2) ** 3), rel=1e-15)
    assert reference_tube.shape_factor == pytest.approx(1.381, abs=5e-4)
    assert reference_tube.mass_per_length(2810.0) == pytest.approx(2810.0 * reference_tube.area, rel=1e-15)
    assert reference_tube.wall_thickness == pytest.approx(0.00635, rel=1e-12)


def test_first_moment_by_numerical_integration(reference_tube):
    # Q = ∫_{y>0} y dA over the annulus, independently by quadrature in (ρ, φ).
    x, w = np.polynomial.legendre.leggauss(60)
    r, big_r = reference_tube.inner_radius, reference_tube.outer_radius
    rho = 0.5 * (big_r - r) * (x + 1) + r
    phi = 0.5 * math.pi * (x + 1)
    q = (0.5 * (big_r - r) * w * rho**2) @ np.ones(60) * ((0.5 * math.pi * w) @ np.sin(phi))
    assert reference_tube.first_moment_half == pytest.approx(q, rel=1e-12)


def test_shape_factor_limits():
    # Solid bar 16/(3π); thin tube → 4/π (Cozzone, Bruhn C3).
    assert TubeSection(0.05, 0.0).shape_factor == pytest.approx(16 / (3 * math.pi), rel=1e-14)
    assert TubeSection(0.1, 0.0999).shape_factor == pytest.approx(4 / math.pi, rel=2e-3)


def test_sleeve_acts_as_a_thicker_tube(al7075):
    sleeved = TubeSection(0.07, 0.06, sleeve_thickness=0.003)
    plain = TubeSection(0.076, 0.06)
    assert sleeved.second_moment == pytest.approx(plain.second_moment, rel=1e-15)
    assert sleeved.area == pytest.approx(plain.area, rel=1e-14)
    assert sleeved.mass_per_length(2810.0) == pytest.approx(2810.0 * math.pi / 4 * (0.076**2 - 0.06**2), rel=1e-14)
    assert sleeved.outer_radius == pytest.approx(0.038, rel=1e-15)
    a = moment_curvature(sleeved, al7075)
    b = moment_curvature(plain, al7075)
    np.testing.assert_allclose(a.moment, b.moment, rtol=1e-14)
    assert TubeSection(0.07, 0.06).with_sleeve(0.003) == sleeved


@pytest.mark.parametrize("method", ["fiber", "cozzone"])
def test_elastic_limit_is_EI_kappa(method, reference_tube, al7075):
    # At 1 % of the yield strain the Ramberg–Osgood plastic strain is 0.002·(0.0071)^30.6 ≈ 0:
    # M = E I κ to 1e-6 relative (the bar).
    kappa = 0.01 * al7075.yield_strain / reference_tube.outer_radius
    curve = moment_curvature(reference_tube, al7075, method)
    expected = al7075.youngs_modulus * reference_tube.second_moment * kappa
    assert float(curve.moment_at(kappa)) == pytest.approx(expected, rel=1e-6)
    direct = fiber_moment(reference_tube, al7075, kappa) if method == "fiber" else cozzone_moment(
        al7075, kappa * reference_tube.outer_radius, second_moment=reference_tube.second_moment,
        outer_radius=reference_tube.outer_radius, shape_factor=reference_tube.shape_factor)
    assert float(direct) == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize("method", ["fiber", "cozzone"])
def test_perfectly_plastic_limit_is_Z_sigma_y(method, reference_tube):
    # Elastic–perfectly-plastic material at 40× the yield strain: the elastic core holds
    # < 0.1 % of the moment, so M → Z σ_y within the 0.5 %.
    epp = elastic_perfectly_plastic()
    kappa = 40 * epp.yield_strain / reference_tube.outer_radius
    curve = moment_curvature(reference_tube, epp, method)
    assert float(curve.moment_at(kappa)) == pytest.approx(reference_tube.plastic_section_modulus * epp.yield_stress, rel=5e-3)


@pytest.mark.parametrize("outer_strain", [0.003, 0.0075, 0.009, 0.012, 0.02, 0.05, 0.1])
def test_fiber_integration_against_converged_brute_force(outer_strain, reference_tube, al7075):
    # Issue bar: < 1e-4 relative against a finely converged integration (400 × 400 Gauss points).
    kappa = outer_strain / reference_tube.outer_radius
    expected = brute_force_moment(reference_tube, al7075, kappa)
    assert float(fiber_moment(reference_tube, al7075, kappa)) == pytest.approx(expected, rel=1e-4)


def test_brute_force_reference_is_converged(reference_tube, al7075):
    kappa = 0.0095 / reference_tube.outer_radius
    coarse = brute_force_moment(reference_tube, al7075, kappa, n=200)
    fine = brute_force_moment(reference_tube, al7075, kappa, n=400)
    assert coarse == pytest.approx(fine, rel=1e-7)


def test_cozzone_is_exact_for_the_rectangle_it_is_calibrated_on(al7075):
    # Eq. (1) calibrates σ0 so that a rectangle (k = 1.5) is exact: compare with direct
    # integration of σ(κ y) y b dy over a b × h rectangle.
    b, h = 0.02, 0.05
    c = h / 2
    inertia = b * h**3 / 12
    x, w = np.polynomial.legendre.leggauss(400)
    y = c * (x + 1) / 2  # half height, doubled by symmetry
    for outer_strain in (0.005, 0.009, 0.02, 0.08):
        kappa = outer_strain / c
        exact = 2 * b * float((al7075.stress(kappa * y) * y) @ (w * c / 2))
        cozzone = float(cozzone_moment(al7075, outer_strain, second_moment=inertia, outer_radius=c, shape_factor=1.5))
        # Both sides are quadratures of one integral (64 vs 400 Gauss points); the knee of
        # n = 30.6 limits the 64-point rule to ~2e-8. A wrong σ0 would be off by percents.
        assert cozzone == pytest.approx(exact, rel=1e-6)


@pytest.mark.parametrize(
    ("outer_diameter", "wall"),
    [(0.0762, 0.00635), (0.0762, 0.003), (0.06, 0.008), (0.09, 0.005)],
)
@pytest.mark.parametrize("material_name", ["Al7075-T6", "Al2024-T3", "Steel4130"])
def test_cozzone_below_fiber_by_0_to_3_percent(outer_diameter, wall, material_name):
    # Issue bar: Cozzone below fibre by 0–3 % between 0.8 % and 3 % outer strain,
    # equal in the elastic range (1e-6 at half the proportional-limit strain).
    material = get_material(material_name)
    section = TubeSection.from_wall(outer_diameter, wall)
    fiber = moment_curvature(section, material, "fiber")
    cozzone = moment_curvature(section, material, "cozzone")
    strain = np.linspace(0.008, 0.03, 45)
    kappa = strain / section.outer_radius
    shortfall = 1 - cozzone.moment_at(kappa) / fiber.moment_at(kappa)
    assert shortfall.min() >= 0.0
    assert shortfall.max() <= 0.03
    elastic = 0.5 * 0.6 * material.yield_stress / material.youngs_modulus / section.outer_radius
    assert float(cozzone.moment_at(elastic)) == pytest.approx(float(fiber.moment_at(elastic)), rel=1e-6)


def test_curve_fields(reference_tube, al7075):
    curve = moment_curvature(reference_tube, al7075, n_points=101)
    assert curve.curvature.shape == curve.moment.shape == (101,)
    assert curve.curvature[0] == 0.0 and curve.moment[0] == 0.0
    assert curve.failure_curvature == pytest.approx(0.11 / 0.0381, rel=1e-14)
    assert curve.curvature[-1] == curve.failure_curvature
    assert curve.ultimate_moment == pytest.approx(curve.moment[-1], rel=1e-12)
    assert curve.yield_curvature == pytest.approx(al7075.yield_strain / 0.0381, rel=1e-14)
    assert curve.bending_stiffness == pytest.approx(al7075.youngs_modulus * reference_tube.second_moment, rel=1e-15)
    # Beyond failure the curve is flat; the interpolation is odd.
    assert float(curve.moment_at(2 * curve.failure_curvature)) == curve.ultimate_moment
    assert float(curve.moment_at(-1.0)) == -float(curve.moment_at(1.0))


tubes = st.tuples(st.floats(0.02, 0.15), st.floats(0.02, 0.45)).map(
    lambda t: TubeSection.from_wall(t[0], t[0] * t[1])
)
materials = st.sampled_from(["Al7075-T6", "Al2024-T3", "Steel4130"]).map(get_material)


@given(section=tubes, material=materials, method=st.sampled_from(["fiber", "cozzone"]))
def test_moment_curvature_properties(section, material, method):
    curve = moment_curvature(section, material, method, n_points=201)
    # Monotonic (non-decreasing), odd, bounded by Z·Ftu, initial slope EI.
    assert np.all(np.diff(curve.moment) >= -1e-9 * curve.ultimate_moment)
    kappa = np.linspace(-curve.failure_curvature, curve.failure_curvature, 41)
    np.testing.assert_array_equal(curve.moment_at(-kappa), -curve.moment_at(kappa))
    assert curve.moment.max() <= section.plastic_section_modulus * material.ultimate_stress * (1 + 1e-12)
    assert curve.yield_moment < curve.ultimate_moment


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"outer_diameter": -0.01, "inner_diameter": 0.0}, r"outer_diameter must be in \(0, 1\] m; got -0\.01\."),
        ({"outer_diameter": 0.0, "inner_diameter": 0.0}, r"outer_diameter must be in \(0, 1\] m; got 0\."),
        ({"outer_diameter": 0.05, "inner_diameter": 0.05}, r"inner_diameter must be in \[0, 0\.05\) m; got 0\.05\."),
        ({"outer_diameter": 0.05, "inner_diameter": 0.06}, r"inner_diameter must be in \[0, 0\.05\) m; got 0\.06\."),
        ({"outer_diameter": float("nan"), "inner_diameter": 0.01}, r"outer_diameter must be in \(0, 1\] m; got nan\."),
        ({"outer_diameter": 0.05, "inner_diameter": 0.04, "sleeve_thickness": -1e-3}, r"sleeve_thickness must be in \[0, 0\.1\] m; got -0\.001\."),
    ],
)
def test_bad_section_input(kwargs, message):
    with pytest.raises(ValueError, match=message):
        TubeSection(**kwargs)


def test_bad_wall_and_method(al7075, reference_tube):
    with pytest.raises(ValueError, match=r"wall_thickness must be in \(0, 0\.025\] m; got 0\.03\."):
        TubeSection.from_wall(0.05, 0.03)
    with pytest.raises(ValueError, match=r"method must be one of 'fiber', 'cozzone'; got 'exact'"):
        moment_curvature(reference_tube, al7075, "exact")
    with pytest.raises(ValueError, match=r"n_points must be in \[3, 100000\]; got 2\."):
        moment_curvature(reference_tube, al7075, n_points=2)


def test_bend_flexibility_factor_is_asme_b31_3(reference_tube):
    # k = 1.65/h, h = t R_b / r_m² (ASME B31.3 Appendix D): 76.2 × 6.35 mm, R_b = 150 mm,
    # t = 6.35 mm, r_m = 34.925 mm gives h = 0.7809, k = 2.113. Closed form: round-off only.
    t, r_m = 0.00635, 0.0381 - 0.5 * 0.00635
    assert bend_flexibility_factor(reference_tube, 0.15) == pytest.approx(1.65 * r_m**2 / (t * 0.15), rel=1e-12)
    assert bend_flexibility_factor(reference_tube, 0.15) == pytest.approx(2.113, abs=5e-4)
    # a gentle bend (h > 1.65) is no more flexible than a straight tube
    assert bend_flexibility_factor(reference_tube, 1.0) == 1.0
    with pytest.raises(ValueError, match=exactly("bend_radius must be in (0, 1000] m; got 0.")):
        bend_flexibility_factor(reference_tube, 0.0)


def test_a_bend_curve_is_k_times_more_flexible_elastically(reference_tube, al7075):
    # κ_eff = κ + (k − 1) M/EI: the elastic slope is EI/k, the moments (yield, ultimate) are
    # the straight tube's, and at any moment the material strain is the straight tube's.
    # Linear interpolation on matching segments: round-off only (1e-9, 1e-12); the elastic
    # checks at 1 % of yield carry the Ramberg–Osgood plastic strain, ~0 (1e-6 as above).
    k = 2.0
    straight = moment_curvature(reference_tube, al7075)
    bend = straight.with_flexibility(k)
    ei = straight.bending_stiffness
    assert bend.flexibility_factor == k
    assert bend.bending_stiffness == pytest.approx(ei / k, rel=1e-15)
    assert bend.curvature.size == straight.curvature.size
    np.testing.assert_allclose(np.diff(bend.curvature), bend.curvature[1], rtol=1e-9)
    assert bend.curvature[0] == 0.0
    assert bend.failure_curvature == pytest.approx(straight.failure_curvature + (k - 1) * straight.ultimate_moment / ei, rel=1e-12)
    assert bend.curvature[-1] == bend.failure_curvature
    assert bend.ultimate_moment == pytest.approx(straight.ultimate_moment, rel=1e-12)
    assert bend.yield_moment == straight.yield_moment
    assert bend.yield_curvature == pytest.approx(straight.yield_curvature + (k - 1) * straight.yield_moment / ei, rel=1e-12)
    assert bend.outer_radius == straight.outer_radius and bend.method == straight.method
    # elastic: M = (EI/k) κ_eff and the material strain is κ_eff d / k
    small = 0.01 * straight.yield_curvature
    assert float(bend.moment_at(small)) == pytest.approx(ei / k * small, rel=1e-6)
    assert float(bend.outer_strain(small)) == pytest.approx(small * straight.outer_radius / k, rel=1e-6)
    # plastic: the same moment at the material curvature κ_eff − (k − 1) M/EI, at the
    # bend's samples (between them two interpolations of the curve differ by ~1e-5)
    kappa_eff = bend.curvature[::20]
    material = bend.outer_strain(kappa_eff) / straight.outer_radius
    np.testing.assert_allclose(straight.moment_at(material), bend.moment_at(kappa_eff), rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(straight.outer_strain(kappa_eff), kappa_eff * straight.outer_radius, rtol=1e-15)


def test_with_flexibility_errors_and_identity(reference_tube, al7075):
    straight = moment_curvature(reference_tube, al7075, n_points=101)
    assert straight.with_flexibility(1.0) is straight
    with pytest.raises(ValueError, match=exactly("flexibility_factor must be in [1, 100]; got 0.5.")):
        straight.with_flexibility(0.5)
    with pytest.raises(ValueError, match=exactly(
            "with_flexibility() applies to a straight-tube curve (flexibility_factor = 1).")):
        straight.with_flexibility(2.0).with_flexibility(1.5)


@pytest.mark.parametrize("method", ["fiber", "cozzone"])
def test_the_curve_is_the_chosen_method_on_its_grid(method, reference_tube, al7075):
    # each sample of the curve is the method's own moment at that curvature (same code
    # path, round-off only: 1e-14)
    curve = moment_curvature(reference_tube, al7075, method, n_points=101)
    assert curve.method == method
    d = reference_tube.outer_radius
    if method == "fiber":
        expected = fiber_moment(reference_tube, al7075, curve.curvature)
    else:
        expected = cozzone_moment(al7075, curve.curvature * d, second_moment=reference_tube.second_moment,
                                  outer_radius=d, shape_factor=reference_tube.shape_factor)
    np.testing.assert_allclose(curve.moment, expected, rtol=1e-14, atol=0.0)
    # and the two methods differ in the plastic range (Cozzone below fibre, see above)
    other = moment_curvature(reference_tube, al7075, "cozzone" if method == "fiber" else "fiber", n_points=101)
    assert abs(other.ultimate_moment / curve.ultimate_moment - 1.0) > 1e-3


def test_cozzone_stress_of_integer_strains(al7075):
    # array_like input: integers are strains like any other (0 and 1, the latter beyond
    # failure where σ = Ftu); σ0 = 0 in the elastic range
    np.testing.assert_array_equal(cozzone_stress(al7075, [0, 1]), cozzone_stress(al7075, [0.0, 1.0]))
    assert float(cozzone_stress(al7075, 1)) > 0.0
    # at half the elastic yield strain the Ramberg–Osgood plastic strain is ~1e-12: σ0 ≈ 0.2 Pa
    elastic = 0.5 * al7075.yield_stress / al7075.youngs_modulus
    assert float(cozzone_stress(al7075, elastic)) == pytest.approx(0.0, abs=1e-6 * al7075.yield_stress)


def test_from_wall_checks_the_diameter_first_and_keeps_the_sleeve():
    # the diameter is named even where it would also make the wall bound meaningless
    for diameter, wall, text in ((-0.05, 0.003, "-0.05"), (0.0, 0.003, "0"), (1.5, 0.8, "1.5")):
        with pytest.raises(ValueError, match=exactly(f"outer_diameter must be in (0, 1] m; got {text}.")):
            TubeSection.from_wall(diameter, wall)
    sleeved = TubeSection.from_wall(0.07, 0.005, sleeve_thickness=0.003)
    assert sleeved == TubeSection(0.07, 0.07 - 2 * 0.005, 0.003)
    assert sleeved.outer_radius == pytest.approx(0.038, rel=1e-15)
