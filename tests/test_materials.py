"""Materials: the Ramberg–Osgood law, its inverse, the library, tabulated curves, errors."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mjgear.structure.library import get_material, material_names
from mjgear.structure.materials import STIFFNESS_WHY, STRENGTH_WHY, Material


def exactly(message: str) -> str:
    """A pattern for pytest.raises(match=...) that matches the whole message, not a part."""
    return f"^{re.escape(message)}$"


def test_library_has_the_required_materials_with_provenance():
    names = material_names()
    for required in ("Al7075-T6", "Al2024-T3", "Steel4130"):
        assert required in names
        material = get_material(required)
        assert material.source and material.basis


def test_reference_values_of_7075(al7075):
    # physics-references.md, "Materials": typical 7075-T6 values.
    assert al7075.youngs_modulus == 71.0e9
    assert al7075.yield_stress == 503e6
    assert al7075.ultimate_stress == 572e6
    assert al7075.density == 2810.0


def test_unknown_material_lists_the_known_ones():
    with pytest.raises(ValueError, match=r"unknown material 'Al6061'.*Al2024-T3.*Al7075-T6.*Steel4130"):
        get_material("Al6061")


@pytest.mark.parametrize("name", ["Al7075-T6", "Al2024-T3", "Steel4130"])
def test_inverse_law_is_accurate_to_1e_9(name):
    material = get_material(name)
    # Strains from 1e-7 to the failure strain, both signs: the 1e-9 relative bar.
    magnitude = np.geomspace(1e-7, material.failure_strain, 20001)
    strain = np.concatenate([-magnitude[::-1], [0.0], magnitude])
    stress = material.stress(strain)
    np.testing.assert_allclose(material.strain(stress), strain, rtol=1e-9, atol=0.0)
    assert stress[strain.size // 2] == 0.0


def test_inverse_law_keeps_the_input_shape(al7075):
    strain = np.linspace(-0.02, 0.02, 12).reshape(3, 4)
    assert al7075.stress(strain).shape == (3, 4)
    assert np.ndim(al7075.stress(0.01)) == 0


def test_the_law_passes_through_yield_and_ultimate(al7075):
    # 0.2 % offset definition of Fty, and n chosen through (failure strain, Ftu).
    assert al7075.strain(al7075.yield_stress) == pytest.approx(al7075.yield_stress / al7075.youngs_modulus + 0.002, rel=1e-15)
    assert al7075.yield_strain == pytest.approx(503e6 / 71e9 + 0.002, rel=1e-15)
    assert al7075.strain(al7075.ultimate_stress) == pytest.approx(al7075.failure_strain, rel=1e-12)
    n_expected = math.log((0.11 - 572e6 / 71e9) / 0.002) / math.log(572 / 503)
    assert al7075.ramberg_osgood_n == pytest.approx(n_expected, rel=1e-12)


def test_stress_is_capped_at_ultimate_beyond_failure(al7075):
    strain = np.array([al7075.failure_strain, 0.15, 0.5, -0.3])
    np.testing.assert_allclose(al7075.stress(strain), [572e6, 572e6, 572e6, -572e6], rtol=1e-12)


@pytest.mark.filterwarnings("ignore::mjgear.structure.materials.MaterialCurveWarning")  # n alone, on purpose
def test_given_exponent_sets_the_failure_strain():
    m = Material.ramberg_osgood(
        "x", youngs_modulus=70e9, poisson_ratio=0.3, density=2800, yield_stress=400e6, ultimate_stress=480e6, ramberg_osgood_n=15.0
    )
    assert m.failure_strain == pytest.approx(480e6 / 70e9 + 0.002 * 1.2**15, rel=1e-14)


def test_shear_modulus(al7075):
    assert al7075.shear_modulus == pytest.approx(71.0e9 / 2.66, rel=1e-15)


def test_tabulated_material_recovers_its_parameters():
    # A table sampled from 7075-T6's own law: E, Fty and Ftu must come back.
    ref = get_material("Al7075-T6")
    stress = np.concatenate([[0.0], np.linspace(300e6, 572e6, 400)])
    strain = ref.strain(stress)
    table = Material.from_table("coupon", strain, stress, poisson_ratio=0.33, density=2810.0)
    assert table.is_tabulated
    # First segment ends at 300 MPa where the plastic strain is 0.002·(300/503)^30.6 ≈ 2e-10.
    assert table.youngs_modulus == pytest.approx(ref.youngs_modulus, rel=1e-6)
    # Linear interpolation between table points 0.7 MPa apart: Fty within 0.1 %.
    assert table.yield_stress == pytest.approx(ref.yield_stress, rel=1e-3)
    assert table.ultimate_stress == pytest.approx(572e6, rel=1e-12)
    assert table.failure_strain == pytest.approx(ref.failure_strain, rel=1e-12)
    probe = np.array([0.003, 0.008, 0.02, 0.05])
    # Piecewise-linear interpolation of a smooth curve sampled every 0.7 MPa: < 0.1 %.
    np.testing.assert_allclose(table.stress(probe), ref.stress(probe), rtol=1e-3)
    np.testing.assert_allclose(table.stress(-probe), -table.stress(probe), rtol=0, atol=0)


def test_round_trip_through_dict(al7075):
    assert Material.from_dict(al7075.to_dict()) == al7075
    with pytest.raises(ValueError, match="unknown material keys"):
        Material.from_dict({**al7075.to_dict(), "colour": "grey"})


BASE = dict(name="m", youngs_modulus=70e9, poisson_ratio=0.3, density=2800.0, yield_stress=400e6,
            ultimate_stress=480e6, ramberg_osgood_n=15.0, failure_strain=0.1)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"youngs_modulus": -1.0}, r"youngs_modulus must be in \[1e\+08, 1e\+13\] Pa; got -1\."),
        ({"yield_stress": float("nan")}, r"yield_stress must be in \[100000, 1e\+11\] Pa; got nan\."),
        ({"ultimate_stress": 400e6}, r"ultimate_stress must be in \(4e\+08, 1e\+11\] Pa; got 4e\+08\."),
        ({"ultimate_stress": 300e6}, r"ultimate_stress must be in \(4e\+08, 1e\+11\] Pa; got 3e\+08\."),
        ({"poisson_ratio": 0.5}, r"poisson_ratio must be in \[0, 0\.5\); got 0\.5\."),
        ({"density": 0.0}, r"density must be in \(0, 100000\] kg/m³; got 0\."),
        ({"ramberg_osgood_n": 1.0}, r"ramberg_osgood_n must be in \(1, 1000\]; got 1\."),
        ({"failure_strain": 0.001}, r"failure_strain must be in \(0\.00571429, 1\]; got 0\.001\."),
    ],
)
def test_bad_material_input_names_the_parameter(change, message):
    with pytest.raises(ValueError, match=message):
        Material(**{**BASE, **change})


def test_non_numeric_input_is_a_type_error():
    with pytest.raises(TypeError, match="youngs_modulus must be a number"):
        Material(**{**BASE, "youngs_modulus": "stiff"})


@given(
    failure_strain=st.floats(min_value=0.03, max_value=0.3),
    ratio=st.floats(min_value=1.02, max_value=1.8),
    strain=st.floats(min_value=-0.2, max_value=0.2),
)
def test_inverse_property_any_ramberg_osgood_material(failure_strain, ratio, strain):
    m = Material.ramberg_osgood("p", youngs_modulus=70e9, poisson_ratio=0.3, density=2800.0,
                                yield_stress=400e6, ultimate_stress=400e6 * ratio, failure_strain=failure_strain)
    sigma = float(m.stress(strain))
    assert abs(sigma) <= m.ultimate_stress
    assert float(m.stress(-strain)) == -sigma  # odd
    if abs(strain) < m.failure_strain:
        assert float(m.strain(sigma)) == pytest.approx(strain, rel=1e-9, abs=1e-300)


# --------------------------------------------------------------------------- Ramberg–Osgood construction
RO = dict(youngs_modulus=70e9, poisson_ratio=0.3, density=2800.0, yield_stress=400e6, ultimate_stress=480e6)


@pytest.mark.filterwarnings("ignore::mjgear.structure.materials.MaterialCurveWarning")  # n alone, on purpose
def test_exponent_through_the_failure_point():
    # n = ln(ε_pu/0.002)/ln(Ftu/Fty), ε_pu = ε_f − Ftu/E (MIL-HDBK-5H one-point estimate);
    # the law then passes through (ε_f, Ftu). Closed form and Newton inverse: 1e-12.
    m = Material.ramberg_osgood("x", **RO, failure_strain=0.08, basis="typical", source="test")
    expected = math.log((0.08 - 480e6 / 70e9) / 0.002) / math.log(480 / 400)
    assert m.ramberg_osgood_n == pytest.approx(expected, rel=1e-12)
    assert float(m.strain(480e6)) == pytest.approx(0.08, rel=1e-12)
    assert (m.name, m.basis, m.source, m.failure_strain) == ("x", "typical", "test", 0.08)
    default = Material.ramberg_osgood("y", **RO, ramberg_osgood_n=15.0)
    assert (default.name, default.basis, default.source) == ("y", "", "")


@pytest.mark.filterwarnings("ignore::mjgear.structure.materials.MaterialCurveWarning")  # n alone, on purpose
def test_a_low_exponent_sets_the_failure_strain():
    # n = 1.5 (inside the law's (1, 1000]): ε_f = Ftu/E + 0.002 (Ftu/Fty)^n, closed form.
    m = Material.ramberg_osgood("x", **RO, ramberg_osgood_n=1.5)
    assert m.failure_strain == pytest.approx(480e6 / 70e9 + 0.002 * 1.2**1.5, rel=1e-14)


@pytest.mark.parametrize("n", [1.05, 1.5, 1000.0])
def test_inverse_law_is_accurate_over_the_whole_exponent_range(n):
    # The docstring's ~1e-14 relative accuracy for any n in (1, 1000] and any strain, down
    # to 1e-30: Newton's stopping test must be relative to σ/Fty, however small. 1e-12.
    m = Material.ramberg_osgood("x", **RO, ramberg_osgood_n=n, failure_strain=0.5)
    at_ultimate = float(m.strain(m.ultimate_stress))  # beyond it the stress is capped at Ftu
    strain = np.concatenate([np.geomspace(1e-30, 1e-6, 25), np.geomspace(1e-6, at_ultimate, 2001)])
    np.testing.assert_allclose(m.strain(m.stress(strain)), strain, rtol=1e-12, atol=0.0)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        # each out-of-range input is named before n or ε_f is derived from it (a zero
        # would divide by zero, a stress beyond its bound would be blamed on ε_f)
        ({"youngs_modulus": 0.0}, r"youngs_modulus must be in [1e+08, 1e+13] Pa; got 0. " + STIFFNESS_WHY),
        ({"youngs_modulus": float(np.nextafter(1e13, np.inf)), "failure_strain": 0.002},
         r"youngs_modulus must be in [1e+08, 1e+13] Pa; got 1e+13. " + STIFFNESS_WHY),
        ({"yield_stress": 0.0}, r"yield_stress must be in [100000, 1e+11] Pa; got 0. " + STRENGTH_WHY),
        ({"yield_stress": float(np.nextafter(1e11, np.inf))}, r"yield_stress must be in [100000, 1e+11] Pa; got 1e+11. " + STRENGTH_WHY),
        ({"ultimate_stress": 400e6}, r"ultimate_stress must be in (4e+08, 1e+11] Pa; got 4e+08."),
        ({"ultimate_stress": float(np.nextafter(1e11, np.inf))},
         r"ultimate_stress must be in (4e+08, 1e+11] Pa; got 1e+11."),
        ({"failure_strain": None, "ramberg_osgood_n": 1e6}, r"ramberg_osgood_n must be in (1, 1000]; got 1e+06."),
        ({"failure_strain": None, "ramberg_osgood_n": 1000.5, "ultimate_stress": 840e6},
         r"ramberg_osgood_n must be in (1, 1000]; got 1000.5."),
        ({"failure_strain": None}, r"material 'x': give ramberg_osgood_n, failure_strain or both."),
        # Ftu/E = 0.008: ε_f = 0.01 leaves exactly the 0.2 % offset, no exponent
        ({"ultimate_stress": 560e6, "failure_strain": 0.01},
         r"failure_strain must exceed ultimate_stress/youngs_modulus + 0.002 to define a Ramberg–Osgood exponent; got 0.01."),
    ],
)
def test_bad_ramberg_osgood_input_names_the_parameter(change, message):
    arguments = {**RO, "failure_strain": 0.08, **change}
    with pytest.raises(ValueError, match=exactly(message)):
        Material.ramberg_osgood("x", **arguments)


# --------------------------------------------------------------------------- tabulated curves
COUPON = dict(poisson_ratio=0.3, density=2800.0)


def test_table_yield_is_the_first_crossing_of_the_offset_line():
    # E = 280 MPa / 0.004 = 70 GPa. The curve comes within 0.5 Pa of the 0.2 % offset line
    # at 0.006 without crossing it and crosses on the next segment: Fty is that segment's
    # intersection with σ = E (ε − 0.002), by hand. Exact arithmetic: 1e-15.
    strain, stress = [0.0, 0.004, 0.006, 0.01], [0.0, 280e6, 280e6 + 0.5, 300e6]
    m = Material.from_table("c", strain, stress, **COUPON)
    e = 70e9
    gap = [s - e * (x - 0.002) for x, s in zip(strain, stress)]  # 1.4e8, 0.5, −2.6e8 Pa
    t = gap[2] / (gap[2] - gap[3])
    assert m.yield_stress == pytest.approx(stress[2] + t * (stress[3] - stress[2]), rel=1e-15)
    assert m.youngs_modulus == pytest.approx(e, rel=1e-15)
    assert (m.ultimate_stress, m.failure_strain) == (300e6, 0.01)
    assert (m.name, m.basis, m.source) == ("c", "test data", "")
    named = Material.from_table("d", strain, stress, **COUPON, basis="A-basis", source="lab")
    assert (named.basis, named.source) == ("A-basis", "lab")


def test_a_table_ending_on_the_offset_line_yields_there():
    # σ = 560 MPa at ε = 0.01 is exactly on E (ε − 0.002) (70 GPa · 0.008): Fty = Ftu, a
    # perfectly plastic end; n is unbounded and reported as the cap 1000.
    m = Material.from_table("c", [0.0, 0.004, 0.01], [0.0, 280e6, 560e6], **COUPON)
    assert m.yield_stress == 560e6 and m.ramberg_osgood_n == 1000.0


def test_table_exponent_estimate_and_its_cap():
    # The one-point estimate from a table sampled from 7075-T6's own law recovers its n:
    # Fty comes within 5e-6 (measured), so n within 5e-6/ln(572/503) = 4e-5; bar 1e-4.
    ref = get_material("Al7075-T6")
    stress = np.concatenate([[0.0], np.linspace(300e6, 572e6, 400)])
    table = Material.from_table("coupon", ref.strain(stress), stress, **COUPON)
    assert table.ramberg_osgood_n == pytest.approx(ref.ramberg_osgood_n, rel=1e-4)
    # Ftu 0.28 % above Fty: the estimate (1091) is beyond the law's range, capped at 1000
    nearly_flat = Material.from_table("c", [0.0, 0.004, 0.01, 0.05], [0.0, 280e6, 281e6, 281.1405e6], **COUPON)
    assert nearly_flat.ramberg_osgood_n == 1000.0
    # the last point has exactly 0.2 % plastic strain (0.01 − 560 MPa/70 GPa): no estimate
    stiff_end = Material.from_table("c", [0.0, 0.004, 0.008, 0.01], [0.0, 280e6, 300e6, 560e6], **COUPON)
    assert stiff_end.ramberg_osgood_n == 1000.0 and stiff_end.yield_stress < 300e6


def test_tabulated_material_round_trip_through_plain_data():
    m = Material.from_table("c", [0.0, 0.004, 0.006, 0.01], [0.0, 280e6, 290e6, 300e6], **COUPON)
    data = m.to_dict()
    assert data["schema_version"] == 1
    assert data["table_strain"] == [0.0, 0.004, 0.006, 0.01]
    assert data["table_stress"] == [0.0, 280e6, 290e6, 300e6]
    back = Material.from_dict(data)  # lists from JSON become the tuples the dataclass holds
    assert back == m and isinstance(back.table_strain, tuple) and isinstance(back.table_stress, tuple)
    assert Material.from_dict(get_material("Al7075-T6").to_dict()).table_strain is None


@pytest.mark.parametrize(
    ("strain", "stress", "message"),
    [
        ([0.0, -0.001, 0.01], [0.0, 1e8, 2e8], "strain[1] must be in [0, 1]; got -0.001."),
        ([0.0, 0.004, 1.5], [0.0, 1e8, 2e8], "strain[2] must be in [0, 1]; got 1.5."),
        ([[0.0, 0.004, 0.01]], [0.0, 1e8, 2e8], "strain must be an array with 1 dimension(s); got shape (1, 3)."),
        ([0.0, 0.004], [0.0, 1e8, 2e8], "strain must have at least 3 element(s); got 2."),
        ([0.0, 0.004, 0.01], [0.0, -1.0, 2e8], "stress[1] must be in [0, 1e+11] Pa; got -1."),
        ([0.0, 0.004, 0.01], [0.0, 1e8, float(np.nextafter(1e11, np.inf))], "stress[2] must be in [0, 1e+11] Pa; got 1e+11."),
        ([0.0, 0.004, 0.01], [[0.0, 1e8, 2e8]], "stress must be an array with 1 dimension(s); got shape (1, 3)."),
        ([0.0, 0.004, 0.01], [0.0, 1e8], "stress must have at least 3 element(s); got 2."),
        ([0.0, 0.004, 0.01, 0.02], [0.0, 1e8, 2e8], "strain and stress must be equally long and start at (0, 0)."),
        ([0.0, 0.004, 0.01], [1.0, 1e8, 2e8], "strain and stress must be equally long and start at (0, 0)."),
        ([0.001, 0.004, 0.01], [0.0, 1e8, 2e8], "strain and stress must be equally long and start at (0, 0)."),
        ([0.0, 0.004, 0.004, 0.01], [0.0, 1e8, 2e8, 3e8], "strain must be strictly increasing."),
        ([0.0, 0.001, 0.002], [0.0, 7e7, 1.4e8], "the tabulated curve never reaches the 0.2 % offset line: extend it."),
    ],
)
def test_bad_table_names_the_problem(strain, stress, message):
    with pytest.raises(ValueError, match=exactly(message)):
        Material.from_table("c", strain, stress, **COUPON)


TABLE = dict(BASE, name="t", ultimate_stress=400e6, failure_strain=0.01)


@pytest.mark.parametrize(
    ("strain", "stress", "message"),
    [
        ((0.0, 0.004, 0.01), None, "table_strain and table_stress must be given together."),
        ((0.0, -0.001, 0.01), (0.0, 1e8, 2e8), "table_strain[1] must be in [0, 1]; got -0.001."),
        ((0.0, 0.004, 1.5), (0.0, 1e8, 2e8), "table_strain[2] must be in [0, 1]; got 1.5."),
        (((0.0, 0.004, 0.01),), (0.0, 1e8, 2e8), "table_strain must be an array with 1 dimension(s); got shape (1, 3)."),
        ((0.0, 0.004), (0.0, 1e8), "table_strain must have at least 3 element(s); got 2."),
        ((0.0, 0.004, 0.01), (0.0, -1.0, 2e8), "table_stress[1] must be in [0, 1e+11] Pa; got -1."),
        ((0.0, 0.004, 0.01), (0.0, 1e8, float(np.nextafter(1e11, np.inf))), "table_stress[2] must be in [0, 1e+11] Pa; got 1e+11."),
        ((0.0, 0.004, 0.01), ((0.0, 1e8, 2e8),), "table_stress must be an array with 1 dimension(s); got shape (1, 3)."),
        ((0.0, 0.004, 0.01), (0.0, 1e8), "table_stress must have at least 3 element(s); got 2."),
        ((0.0, 0.004, 0.01, 0.02), (0.0, 1e8, 2e8), "table_strain and table_stress must have the same length; got 4 and 3."),
        ((0.001, 0.004, 0.01), (0.0, 1e8, 2e8), "the tabulated curve must start at (0, 0)."),
        ((0.0, 0.004, 0.01), (1.0, 1e8, 2e8), "the tabulated curve must start at (0, 0)."),
        ((0.0, 0.004, 0.004), (0.0, 1e8, 2e8), "table_strain must be strictly increasing."),
        ((0.0, 0.004, 0.01), (0.0, 2e8, 1e8), "table_stress must be non-decreasing."),
    ],
)
def test_bad_table_fields_name_the_problem(strain, stress, message):
    with pytest.raises(ValueError, match=exactly(message)):
        Material(**TABLE, table_strain=strain, table_stress=stress)


@pytest.mark.parametrize(
    ("name", "change", "message"),
    [
        ("youngs_modulus", {"youngs_modulus": 1e13}, "youngs_modulus must be in [1e+08, 1e+13] Pa; got 1e+13. " + STIFFNESS_WHY),
        # Fty = Ftu = 1e11 Pa needs a tabulated (perfectly plastic) curve and E = 1e13 Pa
        ("yield_stress", {"youngs_modulus": 1e13, "yield_stress": 1e11, "ultimate_stress": 1e11,
                          "table_strain": (0.0, 0.01, 0.1), "table_stress": (0.0, 1e11, 1e11)},
         "yield_stress must be in [100000, 1e+11] Pa; got 1e+11. " + STRENGTH_WHY),
        ("ultimate_stress", {"ultimate_stress": 1e11}, "ultimate_stress must be in (4e+08, 1e+11] Pa; got 1e+11."),
    ],
)
def test_upper_bounds_are_inclusive(name, change, message):
    # at the bound itself the material is accepted; the next float beyond it is not
    Material(**{**BASE, **change})
    with pytest.raises(ValueError, match=exactly(message)):
        Material(**{**BASE, **change, name: float(np.nextafter(change[name], np.inf))})


# --------------------------------------------------------------------------- past the ultimate strain
def test_a_law_given_by_n_alone_says_where_its_curve_ends_and_can_be_continued():
    from mjgear.structure.materials import MaterialCurveWarning
    from mjgear.structure.section import TubeSection, moment_curvature

    lib = get_material("Al7075-T6")
    props = dict(youngs_modulus=lib.youngs_modulus, poisson_ratio=0.33, density=2810.0,
                 yield_stress=lib.yield_stress, ultimate_stress=lib.ultimate_stress)
    # n = 10: the law reaches Ftu at ε_u = Ftu/E + 0.002 (Ftu/Fty)^10 = 1.53 %
    with pytest.warns(MaterialCurveWarning, match=r"ends at ε_u = 0\.01529, where the law reaches Ftu, and the hinge "
                                                   r"moment is held beyond it\. Give failure_strain"):
        alone = Material.ramberg_osgood("n-alone", ramberg_osgood_n=10.0, **props)
    capped = Material.ramberg_osgood("cap", ramberg_osgood_n=10.0, failure_strain=0.03, **props)
    continued = Material.ramberg_osgood("continue", ramberg_osgood_n=10.0, failure_strain=0.03,
                                        stress_beyond_ultimate="continue", **props)
    assert float(capped.stress(0.03)) == lib.ultimate_stress
    # continued: the law itself, ε(σ) = σ/E + 0.002 (σ/Fty)^n at σ(3 %)
    sigma = float(continued.stress(0.03))
    assert sigma > lib.ultimate_stress
    assert sigma / lib.youngs_modulus + 0.002 * (sigma / lib.yield_stress) ** 10 == pytest.approx(0.03, rel=1e-12)
    section = TubeSection.from_wall(0.0762, 0.00635)
    kappa = 0.03 / section.outer_radius
    m_flat, m_cap, m_cont = (float(moment_curvature(section, m).moment_at(kappa)) for m in (alone, capped, continued))
    # held past ε_u the moment is flat; continued (capped) it keeps rising, towards but below
    # the fully plastic moment at Ftu, Ftu (D³ − d³)/6; continued along the law, higher still
    plastic_moment = lib.ultimate_stress * (0.0762**3 - (0.0762 - 2 * 0.00635) ** 3) / 6.0
    assert m_flat < m_cap < plastic_moment < m_cont
    assert m_cap / m_flat - 1.0 > 0.05  # 9.4 % at 3 % strain for this law
    with pytest.raises(ValueError, match=r"stress_beyond_ultimate must be one of 'cap', 'continue'; got 'extend'"):
        Material.ramberg_osgood("x", ramberg_osgood_n=10.0, failure_strain=0.03, stress_beyond_ultimate="extend", **props)


# --------------------------------------------------------------------------- the laws' table
def test_the_built_in_laws_are_entries_of_the_table():
    """The two built-in laws are entered in the laws' table: a material names its law (by
    default "tabulated" with a table, else "ramberg_osgood"), the same whether named or not, and
    its dict is as it always was (no law keys); the table guards its entries."""
    from mjgear.structure.materials import (BUILTIN_LAWS, MaterialEntry, MaterialLaw, law_names, material_law,
                                            material_table, read_material, register_material_law,
                                            unregister_material_law)

    assert law_names()[:2] == BUILTIN_LAWS == ("ramberg_osgood", "tabulated")
    ro = Material(**BASE)
    table = Material.from_table("c", [0.0, 0.004, 0.006, 0.01], [0.0, 280e6, 290e6, 300e6], **COUPON)
    assert (ro.law, table.law) == ("ramberg_osgood", "tabulated")
    assert Material(**BASE, law="ramberg_osgood") == ro and ro.law_parameters == ()
    assert Material.from_dict({**table.to_dict(), "law": "tabulated"}) == table
    assert not {"law", "law_parameters"} & (set(ro.to_dict()) | set(table.to_dict()))
    # a deck written from code: the keys it has always had, read back to the same material
    assert list(material_table(ro)) == ["youngs_modulus", "poisson_ratio", "density", "yield_stress", "ultimate_stress",
                                        "ramberg_osgood_n", "failure_strain", "basis", "source"]
    assert list(material_table(table)) == ["table_strain", "table_stress", "poisson_ratio", "density", "basis", "source"]
    for m in (ro, table, get_material("Al7075-T6")):
        assert read_material(MaterialEntry(m.name, material_table(m), where="m")) == m
    assert material_law("tabulated").allows_plateau and not material_law("ramberg_osgood").allows_plateau
    with pytest.raises(ValueError, match=exactly("unknown material law 'bilinear'; known laws: ramberg_osgood, tabulated.")):
        Material(**BASE, law="bilinear")
    with pytest.raises(ValueError, match=exactly("the 'tabulated' law needs table_strain and table_stress.")):
        Material(**BASE, law="tabulated")
    with pytest.raises(ValueError, match="a Ramberg–Osgood material has no table_strain and table_stress"):
        Material(**BASE, table_strain=(0.0, 0.004, 0.01), table_stress=(0.0, 280e6, 480e6), law="ramberg_osgood")
    with pytest.raises(ValueError, match=r"material law 'ramberg_osgood' takes the parameters \(\); got \(h\)"):
        Material(**BASE, law_parameters={"h": 1.0})
    with pytest.raises(ValueError, match="is a built-in material law; it stays"):
        unregister_material_law("tabulated")
    law = material_law("ramberg_osgood")
    assert register_material_law(law) is law  # the same entry twice: a no-op
    with pytest.raises(ValueError, match="a material law 'ramberg_osgood' is registered already"):
        register_material_law(MaterialLaw("ramberg_osgood", law.strain, law.stress, law.read, keys=law.keys))
    with pytest.raises(TypeError, match="law must be a MaterialLaw"):
        register_material_law("bilinear")
    with pytest.raises(ValueError, match="a material law's name is letters"):
        MaterialLaw("bi linear", law.strain, law.stress, law.read, keys=())
    with pytest.raises(ValueError, match="'law' names the law"):
        MaterialLaw("x", law.strain, law.stress, law.read, keys=("law",))


def test_the_library_reads_a_tabulated_curve_by_its_law(tmp_path):
    """The library reads any law of the table by its keys: a tabulated entry (SI) is the
    material of :meth:`Material.from_table`; a key of no law is an error listing them."""
    from mjgear.structure.library import load_material_library

    path = tmp_path / "materials.toml"
    path.write_text('["coupon"]\ntable_strain = [0.0, 0.004, 0.006, 0.01]\ntable_stress = [0.0, 280e6, 290e6, 300e6]\n'
                    'poisson_ratio = 0.3\ndensity = 2800.0\nsource = "a test"\n', encoding="utf-8")
    coupon = load_material_library(path)["coupon"]
    assert coupon == Material.from_table("coupon", [0.0, 0.004, 0.006, 0.01], [0.0, 280e6, 290e6, 300e6],
                                         source="a test", **COUPON)
    bad = tmp_path / "bad.toml"
    bad.write_text(path.read_text(encoding="utf-8") + "colour = 'red'\n", encoding="utf-8")
    with pytest.raises(ValueError, match=r"material 'coupon' has unknown keys \['colour'\]; valid keys: \[.*'law'.*\]"):
        load_material_library(bad)


def test_a_tabulated_entry_reads_as_its_table_says_in_its_stress_unit():
    """The law table's reader of a σ–ε table (decks and the library use it): the material is
    Material.from_table of the same points, stresses scaled by the file's unit (MPa here);
    the properties a table defines itself may not be given beside it."""
    from mjgear.structure.materials import MaterialEntry, read_material

    strain, stress = [0.0, 0.005, 0.02, 0.1], [0.0, 350.0, 480.0, 520.0]
    data = {"table_strain": strain, "table_stress": stress, "poisson_ratio": 0.33, "density": 2800.0,
            "basis": "S", "source": "a test"}
    material = read_material(MaterialEntry("T", data, where="deck: materials.T", stress_factor=1e6))
    expected = Material.from_table("T", strain, [1e6 * s for s in stress], poisson_ratio=0.33, density=2800.0,
                                   basis="S", source="a test")
    assert material == expected and material.law == "tabulated"
    assert material.youngs_modulus == pytest.approx(350e6 / 0.005, rel=1e-12)
    plain = read_material(MaterialEntry("T", {k: v for k, v in data.items() if k not in ("basis", "source")},
                                        where="w", default_source="the deck", stress_factor=1e6))
    assert plain.basis == "test data" and plain.source == "the deck"
    for extra in ({"youngs_modulus": 70e3}, {"failure_strain": 0.1}, {"stress_beyond_ultimate": "cap"}):
        with pytest.raises(ValueError, match=r"deck: materials.T: a tabulated curve defines .* itself; remove them"):
            read_material(MaterialEntry("T", {**data, **extra}, where="deck: materials.T", stress_factor=1e6))


# --------------------------------------------------------------------------- the law table's words
def test_a_material_law_is_checked_with_messages_that_name_the_law():
    from mjgear.structure.materials import MaterialLaw

    def f(material, x):
        return x

    def read(entry):
        return None

    for kwargs, message in (
        (dict(name="my law"), "a material law's name is letters, digits, '-' and '_'; got 'my law'."),
        (dict(name=""), "a material law's name is letters, digits, '-' and '_'; got ''."),
        (dict(name=5), "a material law's name is letters, digits, '-' and '_'; got 5."),
        (dict(name="toy", strain=3), "strain of material law 'toy' must be callable."),
        (dict(name="toy", check=3), "check of material law 'toy' must be callable or None."),
        (dict(name="toy", keys="youngs_modulus"), "keys of material law 'toy' must be a sequence of names; "
                                                  "got 'youngs_modulus'."),
        (dict(name="toy", parameters=("h", 2)), "parameters of material law 'toy' must be a sequence of names; "
                                                "got ('h', 2)."),
        (dict(name="toy", keys=("law",)), "keys of material law 'toy': 'law' names the law; leave it out."),
    ):
        arguments = {"name": "toy", "strain": f, "stress": f, "read": read, "keys": ("youngs_modulus",), **kwargs}
        with pytest.raises(ValueError, match=exactly(message)):
            MaterialLaw(**arguments)


def test_law_parameters_errors_and_lookups_name_what_is_wrong():
    from mjgear.structure.materials import _law_parameters

    assert _law_parameters("toy", {"b": [1, 2], "a": 3}) == (("a", 3.0), ("b", (1.0, 2.0)))
    assert _law_parameters("toy", [("a", 1)]) == (("a", 1.0),)
    for bad in ([("a",)], [(1, 2.0)], ["ab"]):
        with pytest.raises(TypeError, match=exactly(f"law_parameters of law 'toy' must map names to numbers; "
                                                    f"got {bad!r}.")):
            _law_parameters("toy", bad)
    for value in ("x", ["x"], None):
        with pytest.raises(TypeError, match=exactly(f"law_parameters['h'] of law 'toy' must be a number or a list of "
                                                    f"numbers; got {value!r}.")):
            _law_parameters("toy", {"h": value})
    steel = get_material("Steel4130")
    with pytest.raises(KeyError, match=re.escape("material 'Steel4130' (law 'ramberg_osgood') has no parameter 'h'; "
                                                 "it has none.")):
        steel.law_parameter("h")


def test_an_entry_with_another_laws_keys_is_refused_naming_them_and_the_laws_own():
    from mjgear.structure.materials import MaterialEntry, read_material

    data = {"table_strain": [0.0, 0.005, 0.02, 0.1], "table_stress": [0.0, 350e6, 480e6, 520e6], "poisson_ratio": 0.33,
            "density": 2800.0, "colour": "grey", "age": 3}
    with pytest.raises(ValueError, match=exactly("w: the 'tabulated' law takes no age, colour; its keys are "
                                                 "table_strain, table_stress, poisson_ratio, density, basis, source.")):
        read_material(MaterialEntry("T", data, where="w"))
    with pytest.raises(ValueError, match=exactly("w: missing density.")):
        read_material(MaterialEntry("T", {k: v for k, v in data.items() if k != "density"}, where="w"))


def test_a_ramberg_osgood_entry_reads_its_optional_words_with_their_defaults():
    from mjgear.structure.materials import MaterialEntry, read_material

    data = {"youngs_modulus": 71.0e3, "poisson_ratio": 0.33, "density": 2810.0, "yield_stress": 503.0,
            "ultimate_stress": 572.0, "failure_strain": 0.11}
    plain = read_material(MaterialEntry("R", data, where="w", default_source="the deck", stress_factor=1e6))
    assert (plain.basis, plain.source, plain.stress_beyond_ultimate) == ("", "the deck", "cap")
    assert plain.youngs_modulus == pytest.approx(71e9, rel=1e-12)
    given = read_material(MaterialEntry("R", {**data, "basis": "A", "source": "MMPDS", "stress_beyond_ultimate":
                                              "continue"}, where="w", stress_factor=1e6))
    assert (given.basis, given.source, given.stress_beyond_ultimate) == ("A", "MMPDS", "continue")
    assert given.to_dict()["stress_beyond_ultimate"] == "continue"
    assert Material.from_dict(given.to_dict()) == given


def test_a_built_in_laws_material_pickles_as_a_plain_dataclass():
    import pickle

    steel = get_material("Steel4130")
    assert steel.__reduce_ex__(2)[0] is not None and pickle.loads(pickle.dumps(steel)) == steel
    assert "_material_of_law" not in repr(steel.__reduce_ex__(2)[0])


# --------------------------------------------------------------------------- mutation testing's finds
def test_a_list_parameter_of_a_law_is_a_list_in_plain_data_and_in_the_table():
    """A law's parameter may be a list of numbers (a tuple inside the frozen material): its
    plain data (to_dict, and the deck table material_table writes) give it back as a list,
    which reads back to the same material; a missing parameter's error lists the others."""
    from mjgear.structure.materials import (MaterialEntry, MaterialLaw, material_table, read_material,
                                            register_material_law, unregister_material_law)

    ro = material_law_of("ramberg_osgood")

    def read(entry):
        return Material(**{**BASE, "name": entry.name}, law="weighted",
                        law_parameters={"weights": entry.values("weights"), "scale": entry.value("scale")})

    register_material_law(MaterialLaw("weighted", ro.strain, ro.stress, read, keys=("weights", "scale"),
                                      parameters=("weights", "scale")))
    try:
        m = Material(**BASE, law="weighted", law_parameters={"weights": [1.0, 2.0, 3.0], "scale": 2.0})
        assert m.law_parameter("weights") == (1.0, 2.0, 3.0)
        assert m.to_dict()["law_parameters"] == {"scale": 2.0, "weights": [1.0, 2.0, 3.0]}
        assert type(m.to_dict()["law_parameters"]["weights"]) is list
        table = material_table(m)
        assert table == {"weights": [1.0, 2.0, 3.0], "scale": 2.0, "law": "weighted"}
        assert type(table["weights"]) is list
        assert read_material(MaterialEntry("m", table, where="materials.m")) == m
        with pytest.raises(KeyError, match=re.escape("material 'm' (law 'weighted') has no parameter 'h'; it has "
                                                     "scale, weights.")):
            m.law_parameter("h")

        def number(value, where):  # a reader's own conversion (a deck's evaluates expressions) names the place
            if not isinstance(value, float):
                raise ValueError(f"{where} must be a number; got {value!r}.")
            return value

        with pytest.raises(ValueError, match=exactly("material law 'weighted' takes the parameters (weights, scale); "
                                                     "got (h).")):
            Material(**BASE, law="weighted", law_parameters={"h": 1.0})
        with pytest.raises(ValueError, match=exactly("materials.m.weights[1] must be a number; got 'x'.")):
            read_material(MaterialEntry("m", {**table, "weights": [1.0, "x"]}, where="materials.m", number=number))
    finally:
        unregister_material_law("weighted")


def material_law_of(name):
    from mjgear.structure.materials import material_law

    return material_law(name)


def test_a_tabulated_curve_refuses_every_property_it_defines_itself_by_name():
    """Each of E, Fty, Ftu, n, ε_f and the beyond-ultimate rule beside a table is refused, the
    message listing all of those given, sorted; half a table is refused before any law reads it."""
    from mjgear.structure.materials import MaterialEntry, read_material

    data = {"table_strain": [0.0, 0.005, 0.02, 0.1], "table_stress": [0.0, 350e6, 480e6, 520e6], "poisson_ratio": 0.33,
            "density": 2800.0}
    for key in ("youngs_modulus", "yield_stress", "ultimate_stress", "ramberg_osgood_n", "failure_strain"):
        with pytest.raises(ValueError, match=exactly(f"w: a tabulated curve defines {key} itself; remove them.")):
            read_material(MaterialEntry("T", {**data, key: 1.0}, where="w"))
    with pytest.raises(ValueError, match=exactly("w: a tabulated curve defines ramberg_osgood_n, yield_stress itself; "
                                                 "remove them.")):
        read_material(MaterialEntry("T", {**data, "yield_stress": 1.0, "ramberg_osgood_n": 9.0}, where="w"))
    for half in ({"table_strain": (0.0, 0.004, 0.01)}, {"table_stress": (0.0, 280e6, 480e6)}):
        with pytest.raises(ValueError, match=exactly("table_strain and table_stress must be given together.")):
            Material(**BASE, law="tabulated", **half)


def test_the_ramberg_osgood_factory_and_the_material_check_their_inputs_by_name():
    """E exactly 1e8 Pa is allowed (the bound); a failure strain of 0 or above 1 is refused
    before n is fitted through it; the words of the law's own checks and warnings."""
    props = dict(poisson_ratio=0.3, density=2800.0, yield_stress=400e6, ultimate_stress=480e6)
    soft = dict(props, yield_stress=1e6, ultimate_stress=1.2e6)
    assert Material.ramberg_osgood("x", youngs_modulus=1e8, ramberg_osgood_n=10.0, failure_strain=0.5,
                                   **soft).youngs_modulus == 1e8
    assert Material(**{**BASE, "youngs_modulus": 1e8, "yield_stress": 1e6, "ultimate_stress": 1.2e6,
                       "failure_strain": 0.5}).youngs_modulus == 1e8
    for strain, words in ((0.0, "failure_strain must be in (0, 1]; got 0."),
                          (1.5, "failure_strain must be in (0, 1]; got 1.5.")):
        with pytest.raises(ValueError, match=exactly(words)):
            Material.ramberg_osgood("x", youngs_modulus=70e9, failure_strain=strain, **props)
    with pytest.warns(Warning, match=exactly(
            "material 'x' is given by ramberg_osgood_n alone: its moment–curvature curve ends at ε_u = ")[:-1]) as record:
        Material.ramberg_osgood("x", youngs_modulus=70e9, ramberg_osgood_n=15.0, **props)
    assert str(record[0].message).endswith("Give failure_strain (the elongation) to continue the curve, held at Ftu "
                                           "(stress_beyond_ultimate = 'cap') or along the law ('continue').")
    with pytest.raises(TypeError, match=exactly("law must be the name of a material law; got 5.")):
        Material(**BASE, law=5)
    with pytest.raises(TypeError, match=exactly("law_parameters['h'] of law 'ramberg_osgood' must be a number or a list "
                                                "of numbers; got 'x'.")):
        Material(**BASE, law_parameters={"h": "x"})
    with pytest.raises(ValueError, match=exactly("material law 'ramberg_osgood' takes the parameters (); got (a, h).")):
        Material(**BASE, law_parameters={"h": 1.0, "a": 2.0})
    with pytest.raises(ValueError, match=exactly("a Ramberg–Osgood material has no table_strain and table_stress: a "
                                                 "table is the 'tabulated' law.")):
        Material(**BASE, table_strain=(0.0, 0.004, 0.01), table_stress=(0.0, 280e6, 480e6), law="ramberg_osgood")


def test_a_readers_number_conversion_is_told_where_the_value_is():
    from mjgear.structure.materials import MaterialEntry

    seen = []

    def number(value, where):
        seen.append(where)
        return float(value)

    entry = MaterialEntry("m", {"density": "2800"}, where="materials.m", number=number)
    assert entry.value("density") == 2800.0 and seen == ["materials.m.density"]
