"""``mjgear certify`` (issue #14): each rule's case definition, the physics of the cases that
stand in for a rule's load, and the report's content.

The case definitions are checked against the rules' numbers (FAR 27.725: 13 in or a
declared 8–13 in, lift ≤ 2/3 W; 27.727: 1.5 × the height, lift 1.5 × but ≤ W; 27.501(c):
drag 50 %, (d): side 25 % both ways, (e): one skid with the level landing's reaction).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math

import mujoco
import numpy as np
import pytest

import mjgear
from mjgear.simulation.cases import DropCase
from mjgear.certify.certification import (
    DRAG_FORWARD_SPEED, DRAG_RATIO, LIMIT_ATTITUDES, ONE_SKID_TOLERANCE, RULES, SIDE_RATIO, SIDE_SPEED, CaseOutcome,
    ONE_SKID_ITERATIONS, ONE_SKID_MAX_FACTOR, CertificationSettings, Check, attitude_name, ground_load_cases,
    limit_cases, one_skid_mass_factor, reserve_cases, search_mass_factor, weight_points,
)
from mjgear.cli import main
from mjgear.units import INCH, STANDARD_GRAVITY

DESIGN = mjgear.GearDesign.reference()


def _settings(**kwargs) -> CertificationSettings:
    return CertificationSettings.for_design(DESIGN, **kwargs)


# ================================================================= case definitions


def test_limit_drops_are_far_27_725s():
    settings = _settings()
    assert settings.limit_drop_height == pytest.approx(13 * INCH)  # 13 in unless a lower one is declared
    cases = limit_cases(settings, 2700.0, 0.0, "maximum")
    assert [c.rule for c in cases] == ["27.725"] * len(LIMIT_ATTITUDES)
    for spec in cases:
        assert spec.case.sink_speed == pytest.approx(math.sqrt(2 * STANDARD_GRAVITY * 13 * INCH), rel=1e-12)  # 2.545
        assert spec.case.lift_ratio == pytest.approx(2 / 3)  # 27.473
        assert spec.mass == 2700.0 and spec.case.friction == settings.friction
    # the sweep: level first (27.501(b) and (e) build on it), nose up and down, roll
    assert (cases[0].case.pitch, cases[0].case.roll) == (0.0, 0.0) and cases[0].title == "limit drop, level"
    pitches = {round(math.degrees(c.case.pitch)) for c in cases}
    assert {-5, 0, 5, 10} <= pitches and any(c.case.roll != 0.0 for c in cases)
    # a declared height of at least 8 in
    declared = limit_cases(_settings(limit_drop_height=8 * INCH), 2700.0, 0.0, "maximum")[0]
    assert declared.case.sink_speed == pytest.approx(1.997, abs=1e-3)


def test_the_limit_drop_height_and_lift_are_refused_outside_the_rules():
    with pytest.raises(ValueError, match=r"limit_drop_height must be in \[0.2032, 0.3302\] m; got 0.2. FAR 27.725"):
        _settings(limit_drop_height=0.2)
    with pytest.raises(ValueError, match=r"limit_lift_ratio must be in \[0, 0.666667\]; got 0.7. FAR 27.473"):
        _settings(limit_lift_ratio=0.7)
    with pytest.raises(ValueError, match=r"maximum_weight must be in \[2700, 100000\] kg; got 2000"):
        _settings(weights=(2700.0, 2000.0))


def test_weights_default_to_the_design_and_three_quarters_of_it():
    settings = _settings()
    assert settings.weights == (0.75 * DESIGN.mass, DESIGN.mass)
    assert weight_points(settings) == [("minimum", 2025.0), ("maximum", 2700.0)]
    assert weight_points(_settings(weights=(2700.0, 2700.0))) == [("minimum and maximum", 2700.0)]


def test_the_sweep_always_runs_level_first_once():
    settings = _settings(attitudes=((math.radians(5), 0.0), (0.0, 0.0), (math.radians(5), 0.0)))
    assert settings.attitudes == ((0.0, 0.0), (math.radians(5), 0.0))
    assert attitude_name(math.radians(5), math.radians(-3)) == "roll -3°, nose up 5°"
    assert attitude_name(-math.radians(5), 0.0) == "nose down 5°" and attitude_name(0.0, 0.0) == "level"


@pytest.mark.parametrize("limit_lift, reserve_lift", [(2 / 3, 1.0), (0.5, 0.75), (0.0, 0.0)])
def test_reserve_energy_drops_are_far_27_727s(limit_lift, reserve_lift):
    settings = _settings(limit_drop_height=10 * INCH, limit_lift_ratio=limit_lift)
    critical = (math.radians(10), 0.0)
    cases = reserve_cases(settings, 2700.0, 0.0, "maximum", critical)
    assert [c.rule for c in cases] == ["27.727", "27.727"]
    for spec in cases:  # 1.5 × the limit drop height, lift 1.5 × the limit lift but at most W
        assert spec.case.sink_speed == pytest.approx(math.sqrt(2 * STANDARD_GRAVITY * 15 * INCH), rel=1e-12)
        assert spec.case.lift_ratio == pytest.approx(reserve_lift)
    assert [(c.case.pitch, c.case.roll) for c in cases] == [(0.0, 0.0), critical]  # level and the critical one
    assert len(reserve_cases(settings, 2700.0, 0.0, "maximum", (0.0, 0.0))) == 1


def test_drag_and_side_load_cases_are_far_27_501_c_and_d():
    settings = _settings()
    drag, inward_left, inward_right = ground_load_cases(settings, 2700.0, 0.0, "maximum")
    assert (drag.rule, inward_left.rule, inward_right.rule) == ("27.501(c)", "27.501(d)", "27.501(d)")
    assert drag.case.friction == DRAG_RATIO == 0.5 and drag.case.forward_speed == DRAG_FORWARD_SPEED
    assert inward_left.case.friction == inward_right.case.friction == SIDE_RATIO == 0.25
    # drifting left (+y) the ground pushes both skids right: inward on the left skid; and back
    assert inward_left.case.side_speed == SIDE_SPEED > 0 and inward_right.case.side_speed == -SIDE_SPEED
    for spec in (drag, inward_left, inward_right):  # level, the limit drop's sink speed and lift
        assert spec.case.pitch == spec.case.roll == 0.0
        assert spec.case.sink_speed == pytest.approx(math.sqrt(2 * STANDARD_GRAVITY * 13 * INCH))
        assert spec.case.lift_ratio == pytest.approx(2 / 3)


def test_the_one_skid_mass_factor_brings_half_the_mass_to_the_skid():
    # a rigid fuselage (mass k m, roll inertia k I) struck at y = tread/2 from its CG has the
    # effective mass 1/(1/(k m) + y²/(k I)) there: k makes it m/2, a skid's share when level
    k = one_skid_mass_factor(DESIGN)
    m, inertia, y = DESIGN.mass, DESIGN.inertia_xx, 0.5 * DESIGN.tread
    assert 1.0 / (1.0 / (k * m) + y**2 / (k * inertia)) == pytest.approx(0.5 * m, rel=1e-12)
    assert k > 1.0  # a rolling fuselage brings less than half its mass to one skid


@pytest.mark.parametrize("law, target, stop", [
    (lambda k: 50e3 * k**0.2, 48e3, "reached"),  # the first guess overshoots on a yielding gear
    (lambda k: 30e3 * math.sqrt(k), 43e3, "reached"),  # elastic: the reaction grows as √k
    (lambda k: 31e3 * min(1.0, k / 1.2), 43e3, "capacity"),  # a mechanism: it stops growing
    (lambda k: 10e3 * math.sqrt(k), 43e3, "largest factor"),  # it would take k = 18
], ids=["overshoot", "elastic", "collapse", "too weak"])
def test_the_one_skid_search_finds_the_rules_reaction_or_says_why_not(law, target, stop):
    runs, why = search_mass_factor(lambda k: (law(k), False, None), 1.4, target)
    assert why == stop and len(runs) <= ONE_SKID_ITERATIONS
    best = min(runs, key=lambda r: abs(r[1] / target - 1.0))
    if stop == "reached":
        assert abs(best[1] / target - 1.0) <= ONE_SKID_TOLERANCE
        assert best[1] == pytest.approx(law(best[0]))
    else:  # short of it: the most the gear carried
        assert best[1] < (1.0 - ONE_SKID_TOLERANCE) * target
    assert all(r[0] <= ONE_SKID_MAX_FACTOR for r in runs)


def test_every_case_is_traced_to_a_paragraph():
    settings = _settings()
    specs = limit_cases(settings, 2700.0, 0.0, "maximum") + reserve_cases(settings, 2700.0, 0.0, "maximum", (0.0, 0.0)) \
        + ground_load_cases(settings, 2700.0, 0.0, "maximum")
    for spec in specs:
        assert spec.rule in RULES and RULES[spec.rule].startswith(f"FAR {spec.rule.split('(')[0]}")
    assert {"27.725", "27.727", "27.501(b)", "27.501(c)", "27.501(d)", "27.501(e)"} == set(RULES)
    assert len({s.key for s in specs}) == len(specs)


def test_checks_pass_and_fail_on_their_sense():
    assert Check("x", 1.0, "<=", 1.0, "-", "").passed and not Check("x", 1.0, "<", 1.0, "-", "").passed
    assert Check("x", 1.0, ">=", 1.0, "-", "").passed and not Check("x", 1.0, ">", 1.0, "-", "").passed
    assert not Check("x", math.nan, "<=", 1.0, "-", "").passed  # a missing value never passes


# ================================================================= the cases' physics


@pytest.mark.slow
@pytest.mark.parametrize("case, axis, ratio", [
    (DropCase(sink_speed=2.545, friction=DRAG_RATIO, forward_speed=DRAG_FORWARD_SPEED, unload=False), 0, DRAG_RATIO),
    (DropCase(sink_speed=2.545, friction=SIDE_RATIO, side_speed=SIDE_SPEED, unload=False), 1, SIDE_RATIO),
], ids=["drag 27.501(c)", "side 27.501(d)"])
def test_sliding_landings_load_the_ground_by_the_rules_ratio(case, axis, ratio):
    """The horizontal ground impulse is the rule's ratio of the vertical one: the skids slide
    throughout, so friction is at μN everywhere and always. Measured 0.5 % (drag) and 0.1 %
    (side) off, from the fuselage's speed change times the whole mass; 2 % leaves room for
    the tubes' own motion relative to the fuselage, which that reading ignores."""
    result = mjgear.drop(DESIGN, case)
    h = result.history
    model = mujoco.MjModel.from_xml_string(result.xml)
    joint = model.joint("fuselage_x") if h.half_model else model.joint("fuselage")
    position = h.qpos[:, int(joint.qposadr[0]) + (0 if h.half_model else axis)]
    velocity = np.gradient(position, h.time)
    impulse_vertical = np.trapezoid(h.ground_force, h.time)
    impulse_horizontal = -h.total_mass * (velocity[-1] - velocity[0])
    assert impulse_horizontal == pytest.approx(ratio * impulse_vertical, rel=0.02)
    assert velocity[-1] > 0.2 * velocity[0]  # still sliding at the end of the impact


# ================================================================= the run and its report


@pytest.fixture(scope="module")
def certified(tmp_path_factory):
    """``mjgear certify`` of the prototype at one weight, with a two-attitude sweep (20 s).

    The prototype is given as its gear deck (``mjgear deck``): the same model bit for bit
    (tests/test_deck.py), so these checks also show that certification takes a deck."""
    directory = tmp_path_factory.mktemp("certify")
    deck = directory / "prototype-deck.toml"
    assert main(["deck", "-o", str(deck)], out=io.StringIO()) == 0
    out = io.StringIO()
    status = main(["certify", str(deck), "--weights", "2700,2700", "--attitudes", "0:0,0:5", "-o", str(directory / "report")],
                  out=out)
    return status, out.getvalue(), directory / "report"


@pytest.mark.slow
def test_certify_runs_every_case_and_says_which_fail(certified):
    status, text, directory = certified
    data = json.loads((directory / "certification.json").read_text())
    assert data["design"]["kind"] == "gear-deck" and data["design"]["name"] == "prototype-2700kg"
    titles = [c["title"] for c in data["cases"]]
    assert titles == ["limit drop, level", "limit drop, roll 5°", "level landing", "reserve energy, level",
                      "reserve energy, roll 5°", "level landing with drag", "side load, inward on the left skid",
                      "side load, inward on the right skid", "one-skid landing (left)"]
    for case in data["cases"]:
        assert case["paragraph"] == RULES[case["rule"]] and case["mass"] == 2700.0
        assert case["passed"] == (not case["failure"] and all(check["passed"] for check in case["checks"]))
    # the prototype (sized for the paper's 8 in drop) fails the 13 in side loads and one skid: an
    # element edge of the forward tube reaches its failure strain (with the plastic zone under the
    # moment gradient, before the review fix of its ratchet, the default mesh read 0.98 there and
    # refined meshes 1.07 / 1.19: `certify --check-mesh`)
    failing = {c["title"] for c in data["cases"] if not c["passed"]}
    assert {"side load, inward on the left skid", "one-skid landing (left)"} <= failing
    assert status == 1 and "NOT COMPLIANT" in text and data["passed"] is False
    # the critical attitude is the sweep's largest strain, and the reserve drop runs it
    sweep = [c for c in data["cases"] if c["rule"] == "27.725"]
    worst = max(sweep, key=lambda c: c["max_strain"])
    assert data["critical_attitudes"] == {"2700kg, cg 0.000 m": worst["title"].removeprefix("limit drop, ")}
    # 27.501(b) is the level limit drop's result
    level, level_b = data["cases"][0], data["cases"][2]
    assert level_b["load_factor"] == level["load_factor"] and level_b["max_strain"] == level["max_strain"]


@pytest.mark.slow
def test_the_governing_case_of_each_limit_is_the_one_nearest_to_it(certified):
    _, text, directory = certified
    data = json.loads((directory / "certification.json").read_text())
    governing = data["governing"]
    # only cases judged on a limit compete for it: the one-skid case has no clearance check,
    # the drifting ones no margin of safety
    by_key = {c["key"]: c for c in data["cases"]}
    assert by_key[governing["clearance"]]["rule"] != "27.501(e)"
    assert by_key[governing["margin_of_safety"]]["rule"] in ("27.725", "27.501(b)", "27.727")
    # the prototype's failure strain is governed by a side load, which reaches it (ratio 1)
    failing = by_key[governing["failure_strain_ratio"]]
    assert failing["rule"] == "27.501(d)"
    assert next(c for c in failing["checks"] if c["name"] == "failure_strain_ratio")["value"] >= 1.0
    assert "governing failure strain" in text and "governing 27.501(e): the one-skid reaction" in text

@pytest.mark.slow
def test_the_one_skid_case_ends_at_the_rules_load_or_fails(certified):
    _, _, directory = certified
    data = json.loads((directory / "certification.json").read_text())
    one = next(c for c in data["cases"] if c["rule"] == "27.501(e)")
    ratio = next(c for c in one["checks"] if c["name"] == "reaction_ratio")
    assert ratio["limit"] == pytest.approx(1.0 - ONE_SKID_TOLERANCE)
    # the prototype's rear member hangs from one pin: on one skid the gear carries 0.72 × the
    # level landing's 43 kN, as its note says, and the case fails on that
    assert ratio["value"] < 0.9 and not ratio["passed"] and not one["passed"]
    # the note's capacity and ratio are the check's (measured 0.72 × 43 kN before issue #25's
    # graded attachments, now 0.7x)
    note = next(note for note in one["notes"] if "carried at most" in note)
    assert f"{ratio['value']:.2f} ×" in note
    assert one["case"]["ground_under"] == "left" and one["residual_deflection"] is None
    # its metrics end at the peak the search matched: the peak reaction it reports is the one
    # the ratio is of (the level landing's left skid: its ground force halved, half model)
    level = next(c for c in data["cases"] if c["title"] == "limit drop, level")
    level_left = 0.5 * level["metrics"]["peak_ground_force"]
    assert one["metrics"]["peak_ground_force"] == pytest.approx(ratio["value"] * level_left, rel=0.01)
    # and no tube had failed by then: its failure-strain ratio is below 1
    assert next(c for c in one["checks"] if c["name"] == "failure_strain_ratio")["value"] < 1.0


@pytest.mark.slow
def test_the_report_holds_the_table_the_plots_and_the_rules(certified):
    _, text, directory = certified
    data = json.loads((directory / "certification.json").read_text())
    md = (directory / "certification.md").read_text()
    page = (directory / "certification.html").read_text()
    for case in data["cases"]:  # a row per case, with its rule, in both
        assert f"| {case['title']} | FAR {case['rule']} |" in md
        assert f"<td>{case['title']}</td><td>FAR {case['rule']}</td>" in page.replace("&#x27;", "'")
    for rule, paragraph in RULES.items():
        if any(c["rule"] == rule for c in data["cases"]):
            assert paragraph in md
    # self-contained: the three plots embedded, nothing fetched
    assert page.count('src="data:image/png;base64,') == 3 and "http" not in page
    for name in ("certification_cases.png", "certification_attitudes.png", "certification_strain.png"):
        assert (directory / name).read_bytes()[:4] == b"\x89PNG" and f"]({name})" in md
    failing = [c for c in data["cases"] if not c["passed"]]
    assert failing and all("| FAIL" in next(line for line in md.splitlines() if line.startswith(f"| {c['title']} |"))
                           for c in failing)
    assert 'class="fail"' in page and 'class="pass"' in page
    # the CSV: a row per case, SI
    lines = [line for line in (directory / "certification.csv").read_text().splitlines() if not line.startswith("#")]
    rows = list(csv.DictReader(lines))
    assert list(rows[0])[:3] == ["key", "case", "rule"] and len(rows) == len(data["cases"])
    for row, case in zip(rows, data["cases"]):
        assert row["case"] == case["title"] and float(row["load_factor"]) == pytest.approx(case["load_factor"], rel=1e-9)
        assert float(row["mass_kg"]) == 2700.0 and row["passed"] == str(int(case["passed"]))


def test_certify_refuses_bad_options_before_running(capsys):
    assert main(["certify", "--weights", "2700"], out=io.StringIO()) == 2
    assert "--weights takes 2 comma-separated numbers; got '2700'." in capsys.readouterr().err
    assert main(["certify", "--attitudes", "45:0"], out=io.StringIO()) == 2
    assert "--attitudes: pitch and roll must be in [-28.6, 28.6]°; got 45:0." in capsys.readouterr().err
    assert main(["certify", "--drop-height", "0.4"], out=io.StringIO()) == 2
    assert "limit_drop_height must be in [0.2032, 0.3302] m; got 0.4." in capsys.readouterr().err


def test_a_case_with_a_failed_landing_does_not_pass():
    metrics = dataclasses.replace(_fake_metrics(), failure="the fuselage reaches the ground")
    spec = limit_cases(_settings(), 2700.0, 0.0, "maximum")[0]
    assert not CaseOutcome(spec=spec, case=spec.case, metrics=metrics, checks=()).passed
    assert CaseOutcome(spec=spec, case=spec.case, metrics=_fake_metrics(), checks=()).passed


def _fake_metrics():
    from mjgear.simulation.metrics import DropMetrics

    empty = np.zeros(0)
    return DropMetrics(**{name: 0.0 for name in DropMetrics.SCALARS}, strain_fwd=empty, strain_rear=empty,
                       strain_fwd_arc_length=empty, strain_rear_arc_length=empty, governing_member="fwd_L",
                       strain_distributions={})



@pytest.mark.slow
def test_the_mesh_check_judges_each_governing_case_on_three_meshes(tmp_path):
    """``certify --check-mesh``'s core (mjgear.certify.mesh_check) on a one-case certification:
    the level limit drop of the prototype at 2700 kg, which governs every limit of it. Each of its
    limits is judged again on each mesh's own drop: the default mesh's verdicts and values are the
    certification's own (the same drop), the refined meshes' come from their own drops (every
    value differs between the meshes), each verdict is the limit applied to that mesh's value, and
    the JSON and the plot are written."""
    from mjgear.certify.certification import Certification, CertificationSettings, _run, limit_cases
    from mjgear.certify.mesh_check import certification_mesh_check, check_key
    from mjgear.cli import _check_certification_mesh

    design = mjgear.GearDesign.reference()
    settings = CertificationSettings.for_design(design, weights=(2700.0, 2700.0), attitudes=((0.0, 0.0),))
    spec = next(s for s in limit_cases(settings, 2700.0, design.cg_x, "maximum") if s.title == "limit drop, level")
    outcome = _run(design, spec, 0.30, True, settings)
    certification = Certification(design, settings, (outcome,), 0.30, {}, 0.0)
    [check] = certification_mesh_check(certification)
    assert set(check.governs) == {check_key(c) for c in outcome.checks}
    for c in outcome.checks:
        values, verdicts = check.values[check_key(c)], check.verdicts[check_key(c)]
        assert values[0] == c.value and verdicts[0] == c.passed  # the default mesh is the certification's drop
        assert all(np.isfinite(values)) and len(set(values)) > 1  # the refined meshes are their own drops
        assert verdicts == tuple(_holds_at(c, v) for v in values)
    assert check.holds == all(all(v) for v in check.verdicts.values())
    out = io.StringIO()
    written = _check_certification_mesh(certification, tmp_path, out)
    data = json.loads((tmp_path / "mesh_study.json").read_text())
    assert data["cases"][0]["key"] == spec.key and len(data["cases"][0]["checks"]) == len(outcome.checks)
    assert all(p.exists() for p in written) and "mesh check of the governing cases" in out.getvalue()


def _holds_at(check, value: float) -> bool:
    """Check.passed of ``check`` at another value."""
    return dataclasses.replace(check, value=value).passed
