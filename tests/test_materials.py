"""Materials: the Ramberg–Osgood law, its inverse, the library, tabulated curves, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mjgear.materials import Material, get_material, material_names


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
    assert al7075.strain(al7075.ultimate_stress) == pytest.approx(al7075.failure_strain, rel=1e-12)
    n_expected = math.log((0.11 - 572e6 / 71e9) / 0.002) / math.log(572 / 503)
    assert al7075.ramberg_osgood_n == pytest.approx(n_expected, rel=1e-12)


def test_stress_is_capped_at_ultimate_beyond_failure(al7075):
    strain = np.array([al7075.failure_strain, 0.15, 0.5, -0.3])
    np.testing.assert_allclose(al7075.stress(strain), [572e6, 572e6, 572e6, -572e6], rtol=1e-12)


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
        ({"youngs_modulus": -1.0}, r"youngs_modulus must be in \(0, 1e\+13\] Pa; got -1\."),
        ({"yield_stress": float("nan")}, r"yield_stress must be in \(0, 1e\+11\] Pa; got nan\."),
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
