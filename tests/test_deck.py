"""Gear decks (issue #15): a gear described by its members, read from TOML.

What must hold:
- a GearDesign is one generator of decks: the deck it writes reads back to the same model,
  bit for bit (the MJCF text is equal), so every drop of a design is a drop of its deck;
- lengths in mm, m or in and angles in deg or rad give the same gear (to rounding, 1e-12 m);
- the attachments are what they say: a deck's forward member pushed over on its pinned or
  axially free attachments gives the curve of the same half member on explicit supports
  (a symmetry plane and a roller, :mod:`mjgear.gear.supports`) within 0.5 % (two independent
  model builders; measured 0.025 %), and the axial restraint carries membrane tension (the
  pinned peak above the axially free one);
- the example deck in data/decks/, which GearDesign cannot express, drops from the CLI with
  its energy balanced (0.5 %, as the gear drop's accuracy tests) and left–right symmetric;
- bad decks are refused with the member and the key named; nothing missing is defaulted;
- optimization varies a deck's named parameters.
"""

from __future__ import annotations

import dataclasses
import io
import json
import math
import re
import tomllib

import numpy as np
import pytest
from scipy.integrate import quad

from mjgear.cli import main
from mjgear.gear.deck import GearDeck, dict_to_toml, load_gear
from mjgear.gear.design import GearDesign
from mjgear.gear.geometry import gear_geometry
from mjgear.io import resource_path
from mjgear.model.mjcf import gear_model
from mjgear.analyses.pushover import pushover
from mjgear.gear.supports import Support

EXAMPLE = resource_path("data", "decks", "straight-leg-2700kg.toml")


def _example_data() -> dict:
    return tomllib.loads(EXAMPLE.read_text(encoding="utf-8"))


_NUMBER = re.compile(r"-?\d+(?:\.\d*)?(?:e[-+]?\d+)?")


def assert_same_model(xml: str, expected: str) -> None:
    """The same MJCF: equal text between the numbers, numbers equal to rounding (a TOML
    round trip moves positions by 1e-16 m and products of inertia of 1e-33 kg·m²)."""
    assert _NUMBER.sub("#", xml) == _NUMBER.sub("#", expected)
    a = np.array([float(x) for x in _NUMBER.findall(xml)])
    b = np.array([float(x) for x in _NUMBER.findall(expected)])
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)  # lengths to 1 pm


# ======================================================================= a design is a deck
def test_a_design_is_built_through_its_deck():
    # gear_geometry builds a design through GearDeck.from_design: the same arrays, bit for bit
    design = GearDesign.reference()
    direct = gear_geometry(design)
    through = gear_geometry(GearDeck.from_design(design))
    for name, member in direct.members.items():
        assert np.array_equal(through.members[name].points, member.points)



@pytest.mark.parametrize("changes", [{}, {"attachment": "clamped", "fwd_inclination": 0.1, "tread": 2.5, "height": 0.6,
                                          "rear_sleeve_length": 0.0}])
def test_a_design_and_the_deck_file_it_writes_make_the_same_model(changes):
    design = dataclasses.replace(GearDesign.reference(), **changes)
    deck = GearDeck.from_dict(tomllib.loads(GearDeck.from_design(design).to_toml()))
    for kwargs in ({"scene": "drop"}, {"scene": "drop", "symmetric": True}, {"scene": "pushover"}):
        assert_same_model(gear_model(deck, **kwargs).xml, gear_model(design, **kwargs).xml)


def _converted(data: dict, unit: str, angle_unit: str) -> dict:
    """A deck in SI (as a design writes it) rewritten in other length and angle units."""
    k = {"m": 1.0, "mm": 1e3, "in": 1.0 / 0.0254}[unit]
    a = {"rad": 1.0, "deg": 180.0 / math.pi}[angle_unit]
    out = json.loads(json.dumps(data))
    out.update(unit=unit, angle_unit=angle_unit)
    for role in ("fwd", "rear"):
        m = out[role]
        m["x"] *= k
        m["inclination"] *= a
        m["inner_diameter"] *= k
        m["outer_diameter"] = [[s if isinstance(s, str) else s * k, d * k] for s, d in m["outer_diameter"]]
        m["sleeves"] = [{key: v * k for key, v in sleeve.items()} for sleeve in m.get("sleeves", [])]
        m["attachment"]["at"] *= k
        m["axis"]["centre_height"] *= k
        m["axis"]["pieces"] = [{"straight": p["straight"] * k} if "straight" in p else
                               {"arc": p["arc"] * k, "turn": p["turn"] * a} for p in m["axis"]["pieces"]]
    for key in ("outer_diameter", "inner_diameter", "length", "x"):
        out["skids"][key] *= k
    for key in ("at", "length"):
        out["dampers"][key] *= k
    for key in ("cg_x", "cg_height"):
        out["fuselage"][key] *= k
    out["fuselage"]["belly"] = {key: v * k for key, v in out["fuselage"]["belly"].items()}
    return out


@pytest.mark.parametrize("unit, angle_unit", [("mm", "deg"), ("in", "rad"), ("m", "deg")])
def test_units_are_converted_at_the_edge(unit, angle_unit):
    design = dataclasses.replace(GearDesign.reference(), fwd_inclination=0.12, rear_inclination=-0.05)
    si = GearDeck.from_design(design).to_dict()
    base = gear_geometry(design)
    other = gear_geometry(GearDeck.from_dict(_converted(si, unit, angle_unit)))
    for name, member in base.members.items():
        np.testing.assert_allclose(other.members[name].points, member.points, rtol=0, atol=1e-12)
        np.testing.assert_allclose(other.members[name].diameter_values, member.diameter_values, rtol=0, atol=1e-12)
        np.testing.assert_allclose(other.members[name].sleeves, member.sleeves, rtol=0, atol=1e-12)
    np.testing.assert_allclose(other.cg, base.cg, atol=1e-12)
    np.testing.assert_allclose(other.belly_points, base.belly_points, atol=1e-12)


def test_the_example_deck_is_a_gear_no_design_describes():
    deck = load_gear(EXAMPLE)
    geometry = gear_geometry(deck)
    fwd = geometry.members["fwd_L"]
    # straight legs meeting the skids at an angle: a GearDesign's legs end vertical
    end_tangent = fwd.tangent_at(fwd.length * (1 - 1e-9))[0]
    assert abs(end_tangent[1]) > 0.5  # leaves the skid splayed by asin(0.5) = 30° or more
    assert fwd.points[-1, 2] == pytest.approx(0.5 * deck.skid_outer_diameter, abs=1e-12)  # on the skid axis
    assert deck.tread == pytest.approx(2.25, abs=1e-12)
    # a material by its properties, not in the library (MPa → Pa)
    assert deck.fwd.material.name == "Al7075-T73"
    assert deck.fwd.material.yield_stress == pytest.approx(435e6)
    assert deck.fwd.material.youngs_modulus == pytest.approx(71.0e9)
    assert len(fwd.diameter_values) == 5
    np.testing.assert_allclose(fwd.sleeves, [(0.33, 0.47, 0.0015)], rtol=1e-12)
    assert geometry.attachments == {"fwd": "pinned_axially_free", "rear": "pinned"}
    model = gear_model(deck).compile()
    assert model.jnt_stiffness[model.joint("fwd_L_axial").id] == 0.0  # free to slide along the span
    # the rear member's central pin turns about the member plane's normal (x), unless clamped
    assert tuple(model.jnt_axis[model.joint("rear_attach").id]) == (1.0, 0.0, 0.0)
    clamped = dataclasses.replace(deck, rear=dataclasses.replace(deck.rear, attachment="clamped"))
    clamped_model = gear_model(clamped).compile()
    names = {clamped_model.joint(j).name for j in range(clamped_model.njnt)}
    assert "rear_attach" not in names and "fwd_L_attach" in names


# ======================================================================= attachments
@pytest.mark.slow
def test_the_attachments_match_the_member_on_explicit_supports():
    deck = load_gear(EXAMPLE)
    b = deck.fwd.attachment_arc_length
    stroke = 0.16
    peaks = {}
    for kind in ("pinned_axially_free", "pinned"):
        gear = dataclasses.replace(deck, fwd=dataclasses.replace(deck.fwd, attachment=kind))
        whole = pushover(gear, stroke, member="forward", friction=0.35, unload=False, speed=0.4)
        half_member = gear_geometry(gear).members["fwd_L"]
        supports = [Support(0.0, fixed="x rot")]  # the symmetry plane; the attachment a roller
        if kind == "pinned":
            # held along the span through the tube's own axial stiffness, the centre span's
            # pieces in series: 1 / ∫₀ᵇ ds / (E A(s)), A with the sleeve over 330–470 mm
            compliance, _ = quad(lambda s: 1.0 / half_member.section_at(s).area, 0.0, b, points=[0.33], limit=200)
            k_axial = half_member.material.youngs_modulus / compliance
            model = gear_model(gear).compile()
            assert model.jnt_stiffness[model.joint("fwd_L_axial").id] == pytest.approx(k_axial, rel=1e-3)
            supports.append(Support(b, fixed="x", stiffness=k_axial))
        half = pushover(half_member, stroke, friction=0.35, supports=supports, drive_arc_length=b, unload=False,
                        speed=0.4)
        x = np.linspace(0.15, 0.98, 40) * stroke  # past the start-up ramp
        ratio = 0.5 * np.interp(x, whole.displacement, whole.force) / np.interp(x, half.displacement, half.force)
        assert np.abs(ratio - 1.0).max() < 5e-3, kind
        peaks[kind] = half.force.max()
    # membrane tension: the axially restrained span carries more (17 % at this stroke)
    assert peaks["pinned"] > 1.05 * peaks["pinned_axially_free"]


# ======================================================================= the example's drop
@pytest.mark.slow
def test_the_example_deck_drops_from_the_command_line(tmp_path, capsys):
    status = main(["drop", "--design", str(EXAMPLE), "--no-margin", "-o", str(tmp_path)])
    assert status == 0
    metrics = json.loads((tmp_path / "metrics.json").read_text())["metrics"]
    assert metrics["energy_error"] < 5e-3
    # a level, symmetric landing: left and right corners alike (the full model runs both)
    assert metrics["deflection_fwd_left"] == pytest.approx(metrics["deflection_fwd_right"], rel=1e-3)
    assert 1.0 < metrics["load_factor"] < 10.0
    assert "straight-leg-2700kg" in capsys.readouterr().out


def test_the_geometry_and_deck_commands(tmp_path):
    assert main(["geometry", str(EXAMPLE), "-o", str(tmp_path / "gear.png")]) == 0
    assert (tmp_path / "gear.png").stat().st_size > 20_000
    assert main(["deck", "-o", str(tmp_path / "reference.toml")]) == 0
    deck = load_gear(tmp_path / "reference.toml")
    assert_same_model(gear_model(deck).xml, gear_model(GearDesign.reference()).xml)
    # written for people (issue #27): mm and degrees, knots as fractions of S, at most 12 digits
    import re

    text = (tmp_path / "reference.toml").read_text(encoding="utf-8")
    assert 'unit = "mm"' in text and 'angle_unit = "deg"' in text and '"S/3", 74.8' in text
    digits = [len(re.sub(r"[^0-9]", "", n).strip("0")) for n in re.findall(r"-?\d+\.\d+", text)]
    assert max(digits) <= 12


# ======================================================================= validation
def _broken(path: str, value) -> dict:
    data = _example_data()
    keys = path.split(".")
    table = data
    for key in keys[:-1]:
        table = table[key]
    if value is None:
        del table[keys[-1]]
    else:
        table[keys[-1]] = value
    return data


@pytest.mark.parametrize("path, value, message", [
    ("fwd.inner_diameter", None, r"missing fwd\.inner_diameter \(every value of a deck must be given\)"),
    ("fuselage.mass", None, r"missing fuselage\.mass"),
    ("structure", None, r"missing \[structure\]"),
    ("fwd.attachment.kind", "welded", r"fwd\.attachment\.kind must be one of 'clamped', 'pinned', 'pinned_axially_free'"),
    ("rear.attachment.kind", "pinned_axially_free", r"the rear member hangs from one pin at its centre"),
    ("unit", "ft", r"unit must be one of 'm', 'mm', 'in'; got 'ft'"),
    ("fwd.material", "unobtainium", r"fwd\.material = 'unobtainium' is neither in the deck's \[materials\]"),
    ("fwd.inner_diameter", 70.5, r"fwd\.outer_diameter at s = 994\.4 mm: outer diameter 73 mm and inner diameter "
                                 r"70\.5 mm leave a wall of 1\.25 mm, below the manufacturing minimum 1\.5 mm"),
    ("fwd.outer_diameter", [[0, 76.0], [500.0, 71.0]], r"fwd\.outer_diameter must span the half member"),
    ("fwd.axis.points", [[0, "height"], [700.0, "height"], ["tread/2", 30.0]], r"fwd\.axis ends \+30\.00 mm from the "
                                                                                r"skid axis"),
    ("rear.axis.points", [[0, "height"], [650.0, "height"], ["tread/2 - 40", 80.0], ["tread/2 + 20", 0]],
     r"the members end on skids at different treads"),
    ("fwd.axis.bend_radii", [2000.0], r"the bends at points\[0\] and points\[1\] do not fit on the 700 long segment"),
    ("fwd.x", "heigth + 1", r"fwd\.x 'heigth \+ 1': unknown parameter 'heigth'; valid parameters are height, tread"),
    ("fuselage.inertia", [1800.0, 8000.0], r"fuselage\.inertia must be \[I_xx, I_yy, I_zz\]"),
    ("skids.x", 3000.0, r"fwd meets the skids at x = 0\.78 m, off them"),
    ("fwd.sleeves", [{"start": 400.0, "end": 300.0, "thickness": 1.0}], r"fwd\.sleeves\[0\]\.end must be in \(0\.4"),
    ("materials.Al7075-T73.yield_stress", None, r"missing materials\.Al7075-T73\.yield_stress"),
    ("kind", "gear", r'kind must be "gear-deck"'),
    ("fwd.colour", "blue", r"fwd has unknown keys \['colour'\]"),
    ("stress_unit", "psi", r"deck\.toml: stress_unit must be one of 'Pa', 'MPa', 'ksi'; got 'psi'"),
    ("parameters.height", {"value": 900.0, "low": 380.0, "high": 560.0},
     r"parameters\.height = 900 lies outside its own range \[380, 560\]"),
    ("fwd.attachment.at", 1000.0, r"fwd\.attachment\.at must be in \(0, 0\.633\d*\] m; got 1"),  # on the leg
    ("fwd.axis.points", [[0, -100.0], [700.0, -100.0], ["tread/2", 0]], r"fwd\.axis\.points\[0\]\[1\] must be in "
                                                                        r"\(0, 5\] m; got -0\.1"),
    ("fwd.axis", {"points": [[0, "height"], [700.0, "height"], [900.0, -200.0], ["tread/2", 0]],
                  "bend_radii": [100.0, 50.0]}, r"fwd\.axis dips 1\d\d\.\d mm below the skid axis"),
])
def test_a_bad_deck_is_refused_naming_the_member_and_the_key(path, value, message):
    with pytest.raises((ValueError, TypeError), match=message):
        GearDeck.from_dict(_broken(path, value), source="deck.toml")


def test_a_deck_written_back_reads_the_same():
    deck = load_gear(EXAMPLE).replace_parameters(height=500.0)
    again = GearDeck.from_dict(tomllib.loads(deck.to_toml()))
    assert again.parameters == deck.parameters
    assert gear_model(again).xml == gear_model(deck).xml
    assert again.height == pytest.approx(0.5 + 0.0, abs=1e-12)  # 500 mm, the parameter changed
    text = dict_to_toml({"a": {"b c": 1.0}})
    assert tomllib.loads(text) == {"a": {"b c": 1.0}}  # keys that are not bare are quoted


def test_a_deck_changed_in_code_writes_what_it_is():
    deck = load_gear(EXAMPLE)
    # a member changed: its source no longer says what it is, so it is written in SI
    changed = dataclasses.replace(deck, fwd=dataclasses.replace(deck.fwd, attachment="pinned"), name="changed")
    data = changed.to_dict()
    assert data["name"] == "changed" and data["fwd"]["attachment"]["kind"] == "pinned" and data["unit"] == "m"
    assert data != deck.to_dict()  # so its evaluations are not taken from the original's archive entries
    assert_same_model(gear_model(GearDeck.from_dict(data)).xml, gear_model(changed).xml)
    # the fuselage changed (as a certification does): still the deck in its units, with its parameters
    heavier = dataclasses.replace(deck, mass=3000.0, cg_x=0.05)
    assert heavier.to_dict()["unit"] == "mm" and heavier.to_dict()["fuselage"]["mass"] == 3000.0
    moved = heavier.replace_parameters(height=500.0)
    assert moved.mass == 3000.0 and moved.cg_x == pytest.approx(0.05) and moved.height == pytest.approx(0.5)
    # a tabulated material (test data) is written as its table and read back the same
    from mjgear.structure.materials import Material

    table = Material.from_table("coupon", [0.0, 0.006, 0.02, 0.08], [0.0, 426e6, 480e6, 505e6],
                                poisson_ratio=0.33, density=2810.0)
    tabulated = dataclasses.replace(deck, rear=dataclasses.replace(deck.rear, material=table))
    again = GearDeck.from_dict(tabulated.to_dict())
    assert again.rear.material == table
    assert_same_model(gear_model(again).xml, gear_model(tabulated).xml)
    # ... but its named parameters no longer describe it: varying them is refused
    with pytest.raises(ValueError, match=r"was changed in code .* its named parameters no longer describe it"):
        changed.replace_parameters(height=500.0)
    data = _example_data()
    data["materials"]["coupon"] = {"table_strain": [0.0, 0.006, 0.02], "table_stress": [0.0, 426.0, 480.0],
                                   "poisson_ratio": 0.33, "density": 2810.0, "stress_beyond_ultimate": "continue"}
    with pytest.raises(ValueError, match=r"a tabulated curve defines stress_beyond_ultimate itself"):
        GearDeck.from_dict(data)


def test_named_parameters_stay_in_their_range_and_drive_every_value():
    deck = load_gear(EXAMPLE)
    with pytest.raises(ValueError, match=r"parameters\.height = 600 lies outside its own range \[380, 560\]"):
        deck.replace_parameters(height=600.0)
    # the fuselage's mass and inertia as expressions follow their parameter (a second read keeps them)
    data = _example_data()
    data["parameters"]["m"] = {"value": 2700.0, "low": 2000.0, "high": 3500.0}
    data["fuselage"]["mass"] = "m"
    data["fuselage"]["inertia"][0] = "1800 * m / 2700"
    heavier = GearDeck.from_dict(data).replace_parameters(m=3000.0).replace_parameters(height=500.0)
    assert heavier.mass == 3000.0 and heavier.inertia_xx == pytest.approx(2000.0)
    assert heavier.to_dict()["fuselage"]["mass"] == "m"


# ======================================================================= optimization
def test_an_optimization_varies_the_decks_named_parameters(tmp_path):
    from mjgear.optimize.run import optimize, save_result
    from mjgear.optimize.problem import problem_from_dict

    problem = problem_from_dict({
        "name": "deck", "formulation": "n_min", "start": str(EXAMPLE), "model": "analytic",
        "variables": {"names": ["height", "tread"], "bounds": {"tread": [2100.0, 2400.0]}},
        "constraints": [{"expression": "tread * height / 1e6", "max": 1.1}],
        "optimizer": {"method": "trust-region", "max_drops": 10},
    })
    assert problem.on_deck and problem.variable_unit("height") == ""
    np.testing.assert_allclose(problem.lower, [380.0, 2100.0])  # the deck's range, then the problem's
    design = problem.design([500.0, 2300.0])
    assert design.height == pytest.approx(0.5) and design.tread == pytest.approx(2.3)
    assert [c.expression for c in problem.geometry_constraints] == ["tread * height / 1e6"]  # no tread × height [SI]
    result = optimize(problem, run_dir=tmp_path, workers=1)
    save_result(result, problem, tmp_path)
    best = load_gear(tmp_path / "best_design.toml")
    assert isinstance(best, GearDeck)
    assert best.parameters["tread"] * best.parameters["height"] / 1e6 <= 1.1 + 1e-9
    with pytest.raises(ValueError, match=r"variables\.bounds\.tread must lie within the deck's own range "
                                         r"\[2000, 2500\] \(its parameters\.tread\); got \[2520, 2600\]"):
        problem_from_dict({"start": str(EXAMPLE), "variables": {"names": ["tread"], "bounds": {"tread": [2520, 2600]}}})
    with pytest.raises(ValueError, match=r"variables\.names: 'mass' is not a named parameter of deck"):
        problem_from_dict({"start": str(EXAMPLE), "variables": {"names": ["mass"]}})
    with pytest.raises(ValueError, match=r"variables\.bounds\.fwd_outer_diameter|a deck parameter has no range"):
        data = _example_data()
        data["parameters"]["fwd_outer_diameter"] = 76.0
        path = tmp_path / "deck.toml"
        path.write_text(dict_to_toml(data), encoding="utf-8")
        problem_from_dict({"start": str(path), "variables": {"names": ["fwd_outer_diameter"]}})
    assert math.isfinite(result.fun)
    # the command line shows a deck's parameters as they are, in the deck's units
    problem_file = tmp_path / "problem.toml"
    problem_file.write_text(f'start = "{EXAMPLE}"\nmodel = "analytic"\nformulation = "n_min"\n'
                            '[variables]\nnames = ["height"]\n[optimizer]\nmax_drops = 6\n', encoding="utf-8")
    out = io.StringIO()
    assert main(["optimize", str(problem_file), "-o", str(tmp_path / "cli"), "--workers", "1"], out=out) == 0
    row = next(line for line in out.getvalue().splitlines() if line.startswith("height"))
    assert row.split()[1] == "470" and row.split()[-1] == "deck"  # 470 mm as written, not 470,000
