"""GearDesign: the parameter table, TOML round trip, vectors, geometry closure errors."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import mjgear
from mjgear.gear.design import DESIGN_BOUNDS, MIN_WALL_THICKNESS, PARAMETERS, GearDesign, paper_design_variables
from mjgear.gear.geometry import gear_geometry, validate_design


def test_reference_is_the_shipped_prototype_and_is_exported():
    design = mjgear.GearDesign.reference()
    assert design == GearDesign()  # the file holds the table's defaults
    assert design.material == "Al7075-T6"
    # the paper's envelope: tread × height ≤ 1.0 m², dampers with ≈ 6000 N cut-off, 2700 kg
    assert design.tread * design.height <= 1.0
    assert design.damper_cutoff_force == pytest.approx(6000.0)
    assert design.mass == 2700.0


def test_every_parameter_has_unit_default_and_range():
    for p in PARAMETERS:
        assert p.unit and p.description
        assert p.low <= p.default <= p.high, p.name
        assert DESIGN_BOUNDS[p.name] == (p.low, p.high)


def test_paper_has_18_design_variables():
    names = paper_design_variables()
    assert len(names) == 18 and len(set(names)) == 18
    assert all(n in DESIGN_BOUNDS for n in names)


def test_toml_round_trip(tmp_path):
    design = dataclasses.replace(GearDesign(), tread=2.05, fwd_diameter_2=0.0781, attachment="clamped", name="x")
    path = tmp_path / "d.toml"
    design.to_toml(path, notes="a test design")
    assert GearDesign.from_toml(path) == design
    assert path.read_text().startswith("# a test design")


def test_toml_errors_name_the_key(tmp_path):
    good = GearDesign().to_toml()
    cases = {
        "unknown parameter": (good.replace("[parameters]", "[parameters]\ncolour = { value = 1.0, unit = \"-\" }"),
                              r"unknown parameter 'colour'; valid parameters are tread, height"),
        "unknown key": ("wheels = 3\n" + good, r"unknown keys \['wheels'\]"),
        "missing unit": (good.replace('tread = { value = 2.2, unit = "m" }', "tread = { value = 2.2 }"),
                         r"parameter 'tread' must be a number in SI \(m\) or \{ value = \.\.\., unit = \"m\" \}"),
        "unknown unit": (good.replace('tread = { value = 2.2, unit = "m" }', 'tread = { value = 2200, unit = "furlong" }'),
                         r"parameter 'tread': unit 'furlong' is not a unit of 'm'; give one of m, mm, cm, in"),
        "unit of another kind": (good.replace('tread = { value = 2.2, unit = "m" }', 'tread = { value = 2.2, unit = "kg" }'),
                                 r"parameter 'tread': unit 'kg' is not a unit of 'm'"),
        "missing parameter": (good.replace('tread = { value = 2.2, unit = "m" }', ""),
                              r"missing tread; give them, or base = \"reference\""),
        "missing table": (good.split("[parameters]")[0], r"missing .*tread, height"),
        "empty file": ("", r"missing material, skid_material, attachment, tread"),
        "unknown base": ('base = "mine"\n' + good, r'base must be "reference"'),
    }
    for name, (text, message) in cases.items():
        path = tmp_path / f"{name}.toml"
        path.write_text(text)
        with pytest.raises(ValueError, match=message):
            GearDesign.from_toml(path)


def test_other_units_are_converted_and_a_base_fills_in_explicitly(tmp_path):
    good = GearDesign().to_toml()
    converted = (good.replace('tread = { value = 2.2, unit = "m" }', 'tread = { value = 2050, unit = "mm" }')
                 .replace('mass = { value = 2700.0, unit = "kg" }', 'mass = { value = 6000, unit = "lb" }'))
    path = tmp_path / "units.toml"
    path.write_text(converted)
    design = GearDesign.from_toml(path)
    assert design.tread == pytest.approx(2.05, rel=1e-12)
    assert design.mass == pytest.approx(6000 * 0.45359237, rel=1e-12)  # the avoirdupois pound, exactly
    assert 'tread = { value = 2.05, unit = "m" }' in design.to_toml()  # written back in SI
    partial = tmp_path / "partial.toml"
    partial.write_text('base = "reference"\n[parameters]\ntread = { value = 2.4, unit = "m" }\n')
    design = GearDesign.from_toml(partial)
    assert design.tread == 2.4 and design.height == GearDesign().height


def test_vectors_for_any_subset():
    design = GearDesign()
    names = ["height", "rear_diameter_3", "mass"]
    x = design.to_vector(names)
    np.testing.assert_array_equal(x, [0.45, 0.0748, 2700.0])
    changed = design.from_vector(names, x * 1.01)
    assert changed.height == pytest.approx(0.4545) and changed.tread == design.tread
    assert GearDesign.bounds(names) == [DESIGN_BOUNDS[n] for n in names]
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) \['heigth'\]"):
        design.to_vector(["heigth"])


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"tread": 5.0}, r"tread must be in \[1\.6, 3\] m; got 5\."),
        ({"mass": float("nan")}, r"mass must be in \[100, 20000\] kg; got nan\."),
        ({"fwd_diameter_4": 0.0650}, r"fwd_diameter_4 = 0\.065 m and inner_diameter = 0\.0635 m leave a wall of 0\.75 mm"),
        ({"attachment": "glued"}, r"attachment must be one of 'pinned', 'clamped'; got 'glued'"),
        ({"fwd_attachment_half_span": 0.6}, r"fwd_attachment_half_span = 0\.6 m must lie on the central straight"),
        ({"fwd_x": 1.6}, r"fwd_x = 1\.6 m must lie on the skid"),
    ],
)
def test_bad_design_values(change, message):
    with pytest.raises(ValueError, match=message):
        dataclasses.replace(GearDesign(), **change)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"fwd_center_half_length": 0.75, "fwd_bend_radius": 0.38}, r"fwd_center_half_length \+ fwd_bend_radius = 1\.13 m reach beyond tread/2"),
        ({"height": 0.26, "rear_bend_radius": 0.3, "rear_lower_bend_radius": 0.3}, r"height = 0\.26 m must exceed rear_bend_radius|bends are too large"),
        ({"tread": 3.0, "height": 0.25, "fwd_center_half_length": 0.15, "fwd_attachment_half_span": 0.1,
          "fwd_bend_radius": 0.2, "fwd_lower_bend_radius": 0.05},
         r"bends are too large for tread and height"),
    ],
)
def test_geometry_that_cannot_close_names_the_parameters(change, message):
    design = dataclasses.replace(GearDesign(), **change)
    with pytest.raises(ValueError, match=message) as error:
        validate_design(design)
    assert "tread, height" in str(error.value)


@pytest.mark.parametrize("name", [f"{m}_diameter_{k}" for m in ("fwd", "rear") for k in range(1, 5)] + ["skid_outer_diameter"])
def test_wall_minimum_is_a_manufacturing_limit(name):
    design = GearDesign()
    inner = design.skid_inner_diameter if name == "skid_outer_diameter" else design.inner_diameter
    # exactly the 1.5 mm minimum wall is accepted ...
    at_minimum = dataclasses.replace(design, **{name: inner + 2 * MIN_WALL_THICKNESS})
    assert 0.5 * (getattr(at_minimum, name) - inner) == pytest.approx(MIN_WALL_THICKNESS, rel=1e-12)
    # ... 1 µm less is not, and the error names the diameter and the minimum
    with pytest.raises(ValueError, match=rf"{name} = [0-9.]+ m and \w*inner_diameter = [0-9.]+ m leave a wall of "
                                         r"1\.5 mm, below the manufacturing minimum 1\.5 mm"):
        dataclasses.replace(design, **{name: inner + 2 * (MIN_WALL_THICKNESS - 1e-6)})


@given(
    tread=st.floats(1.8, 2.8),
    height=st.floats(0.35, 0.6),
    half=st.floats(0.2, 0.5),
    r1=st.floats(0.08, 0.2),
    r2=st.floats(0.05, 0.15),
)
def test_closure_puts_the_skid_end_at_tread_over_two(tread, height, half, r1, r2):
    design = dataclasses.replace(GearDesign(), tread=tread, height=height, fwd_center_half_length=half,
                                 fwd_bend_radius=r1, fwd_lower_bend_radius=r2,
                                 fwd_attachment_half_span=min(0.4, half))
    try:
        geometry = gear_geometry(design)
    except ValueError as error:
        assert "fwd_" in str(error) or "height" in str(error)
        return
    end = geometry.members["fwd_L"].points[-1]
    # the axis closes exactly: skid end at y = tread/2 on the skid axis (brentq to 1e-13 rad)
    assert end[1] == pytest.approx(tread / 2, abs=1e-9)
    assert end[2] == pytest.approx(design.skid_outer_diameter / 2, abs=1e-9)
    assert 0.0 <= geometry.leg_angle["fwd"] <= math.radians(80)


HOSTILE_NAMES = ['quote " inside', "<xml & 'attr'> -->", "ünïcødé", "spaces and -- dashes", "#hash [and] {braces}"]
UNUSABLE_NAMES = ["new\nline", "back\\slash \\n", "tab\tand \x07 bell", "a/b", "..", ""]


@pytest.mark.parametrize("name", HOSTILE_NAMES)
def test_any_name_survives_the_toml_and_mjcf_round_trip(tmp_path, name):
    """Names were written into TOML and MJCF unescaped: a quote made the best design of a
    run unreadable. The design file reads back equal, and the model compiles."""
    from mjgear.model.mjcf import gear_model

    design = dataclasses.replace(GearDesign(), name=name)
    path = tmp_path / "d.toml"
    design.to_toml(path, notes=f"notes with the name: {name}")
    assert GearDesign.from_toml(path) == design
    model = gear_model(design, symmetric=True).compile()
    assert model.nbody > 10


@pytest.mark.parametrize("name", UNUSABLE_NAMES)
def test_a_name_that_is_no_file_name_is_refused(name):
    """Reports go to a folder named after the design: a name with a control character, a
    path separator, or "." / ".." would escape it or break it (issue #27)."""
    with pytest.raises(ValueError, match="name must be 1 to 100 characters usable as a file name"):
        dataclasses.replace(GearDesign(), name=name)
