"""What a user sees is true (issue #27): one damper sign convention, a failed landing
stamped and tabulated only up to its failure, a strain at its table's end read as a failure,
a truncated impact said, the paper's limits drawn only where they apply, both margins of
safety named, limits of one's own in certification, and the command line's words and units."""

from __future__ import annotations

import dataclasses
import io
import math
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import mjgear  # noqa: E402
from mjgear.cli import _table, main  # noqa: E402
from mjgear.errors import TruncatedImpactWarning  # noqa: E402
from mjgear.simulation.cases import DropCase  # noqa: E402
from mjgear.simulation.metrics import compute_metrics, corner_deflections, failure_headline, landing_failure  # noqa: E402

from histories import synthetic_history  # noqa: E402


@pytest.fixture(scope="module")
def reference_drop():
    return mjgear.drop(mjgear.GearDesign.reference())


@pytest.fixture(scope="module")
def failed_drop():
    """The prototype at 4 m/s without lift: a rear tube reaches its failure strain at 86 ms
    (its fuselage would go on sinking for 140 ms more in the record)."""
    return mjgear.drop(mjgear.GearDesign(), DropCase(sink_speed=4.0, lift_ratio=0.0))


# --------------------------------------------------------------------------- the damper's sign
def test_one_damper_sign_from_the_law_to_the_file_and_the_plot(reference_drop, tmp_path):
    """Through the compression stroke (the first 20 ms: the dampers shorten, v < 0) the force
    is positive, F = −c v: the history, history.csv (which states the convention) and
    dampers.png's line carry that same number, and the plot's axis says "+ resists
    compression"."""
    from mjgear.present.plots import dampers_figure
    from mjgear.present.report import write_history_csv
    from mjgear.simulation.history import DAMPER_SIGN_CONVENTION

    h = reference_drop.history
    stroke = (h.time < 0.02) & (h.phase == 0)
    assert (h.damper_velocity[stroke, 0] < 0.0).all() and (h.damper_force[stroke, 0] > 0.0).all()
    csv_path = write_history_csv(h, tmp_path)[0]
    lines = csv_path.read_text(encoding="utf-8").splitlines()
    assert any(DAMPER_SIGN_CONVENTION in line for line in lines if line.startswith("#"))
    header, *rows = [line.split(",") for line in lines if line and not line.startswith("#")]
    column = header.index("damper_force_left [N]")
    assert float(rows[10][column]) == pytest.approx(h.damper_force[10, 0], rel=1e-9)
    figure = dampers_figure(h, reference_drop.design.damper_cutoff_force, "reference")
    axis = figure.axes[0]
    np.testing.assert_allclose(axis.lines[0].get_ydata(), h.damper_force[:, 0] * 1e-3, rtol=1e-12)
    assert "+ resists compression" in axis.get_ylabel()
    plt.close(figure)


# --------------------------------------------------------------------------- a failed landing
def test_a_failed_landings_metrics_stop_at_its_failure(failed_drop):
    """Every maximum is taken up to the failure: the compression is the largest until then
    (not the 467 mm the record reaches later), the worst strain is the failure strain itself
    (an element edge at its table's end), no permanent set is claimed."""
    m, h = failed_drop.metrics, failed_drop.history
    assert m.failed and "failure strain" in m.failure and 0.05 < m.failure_time < h.time[-1] - 0.05
    until = (h.time <= m.failure_time) & (h.phase == 0)
    compression = corner_deflections(h)
    assert m.deflection_fwd == pytest.approx(compression[until][:, :2].max(), rel=1e-12)
    assert compression[h.phase == 0][:, :2].max() > 1.3 * m.deflection_fwd  # the record goes on
    assert m.max_strain == pytest.approx(float(h.backbone_strain[:, -1].max()), rel=1e-9)
    assert math.isnan(m.residual_deflection_fwd) and math.isnan(m.residual_deflection_rear)
    assert m.clearance == pytest.approx(float(h.belly_height[h.time <= m.failure_time].min()), rel=1e-12)
    headline = failure_headline(m)
    assert headline.startswith(f"LANDING FAILED at t = {m.failure_time * 1e3:.1f} ms: the left rear cross member")
    assert failure_headline(dataclasses.replace(m, failure="", failure_time=math.nan)) == ""


def test_a_strain_at_the_end_of_its_table_is_a_failure():
    """A hinge whose strain reads exactly its table's last strain (the law holds the last
    moment there) is a failure, not a reading."""
    h = synthetic_history()
    end = float(h.backbone_strain[0, -1])
    strain = h.strain.copy()
    strain[200:, 0] = end
    why, when = landing_failure(dataclasses.replace(h, strain=strain), belly_ground=False)
    assert "passes its failure strain" in why and when == pytest.approx(h.time[200])
    strain[200:, 0] = end * (1.0 - 1e-6)
    assert landing_failure(dataclasses.replace(h, strain=strain), belly_ground=False) == ("", pytest.approx(math.nan,
                                                                                                         nan_ok=True))


def test_a_failed_landing_is_stamped_on_its_table_and_plots(failed_drop, tmp_path):
    """``mjgear drop`` heads its table with the failure and shows the strain as the failure
    strain reached (≥), exit 1; each time plot marks the failure and greys the record past it."""
    from mjgear.present.plots import _drop_title, _mark_failure

    out = io.StringIO()
    status = main(["drop", "--sink-speed", "4", "--lift", "0", "--no-margin"], out=out)
    text = out.getvalue()
    assert status == 1
    assert "LANDING FAILED at t = 86.0 ms: the left rear cross member passes its failure strain" in text
    strain_row = next(line for line in text.splitlines() if line.startswith("max strain"))
    assert "≥ 110,000" in strain_row and "a failure, not a reading" in strain_row
    assert "LANDING FAILED" in _drop_title(failed_drop)
    figure, axis = plt.subplots()
    axis.plot([0.0, 200.0], [0.0, 1.0])
    limits = axis.get_xlim()
    _mark_failure(axis, failed_drop.metrics)
    assert axis.get_xlim() == limits  # the greyed span does not widen the axis
    labels = axis.get_legend_handles_labels()[1]
    assert "failure, 86.0 ms" in labels and any("past the failure" in label for label in labels)
    plt.close(figure)


def test_a_duration_that_cuts_the_impact_short_is_said():
    """10 ms of a 2 m/s drop leaves the fuselage sinking at 2 m/s: a warning says the metrics
    under-read; the full drop says nothing."""
    with pytest.warns(TruncatedImpactWarning, match="still sinking at 1.99"):
        short = mjgear.drop(mjgear.GearDesign(), DropCase(duration=0.01, unload=False))
    assert short.metrics.load_factor < 2.0
    with warnings.catch_warnings():
        warnings.simplefilter("error", TruncatedImpactWarning)
        mjgear.drop(mjgear.GearDesign(), DropCase(unload=False))


def test_a_drop_without_its_failure_deflection_says_how_to_get_the_margin():
    """The margin of safety needs δ_U (a pushover of the gear to failure, the CLI's): without
    it the result says how to get it; with it the margin is δ_U/δ − 1, δ the largest corner."""
    from mjgear.analyses.pushover import gear_failure_deflection

    design = mjgear.GearDesign()
    plain = mjgear.drop(design, DropCase(unload=False))
    assert math.isnan(plain.metrics.margin_of_safety)
    assert "failure_deflection=gear_failure_deflection(design)" in repr(plain)
    delta_u = gear_failure_deflection(design)
    given = mjgear.drop(design, DropCase(unload=False), failure_deflection=delta_u)
    m = given.metrics
    largest = max(getattr(m, f"deflection_{c}") for c in ("fwd_left", "fwd_right", "rear_left", "rear_right"))
    assert m.margin_of_safety == pytest.approx(delta_u / largest - 1.0, rel=1e-12)
    assert f"margin of safety {m.margin_of_safety:.3f}" in repr(given)
    with pytest.raises(TypeError, match="case must be a DropCase; got dict"):
        mjgear.drop(design, {"sink_speed": 2.0})


# --------------------------------------------------------------------------- strain plots
def test_the_papers_line_is_drawn_only_where_its_limits_apply():
    assert DropCase().paper_limits_apply
    for case in (DropCase(roll=0.05), DropCase(pitch=0.05), DropCase(side_speed=1.0), DropCase(forward_speed=5.0),
                 DropCase(ground_under="left")):
        assert not case.paper_limits_apply


def test_the_strain_legend_is_gathered_from_both_panels(tmp_path):
    """A label drawn on the forward panel only (its right side, on an asymmetric drop) is in
    the figure's legend; the paper's line is left out when asked."""
    from mjgear.present.plots import _finish_strain_figure

    figure, axes = plt.subplots(1, 2)
    axes[0].plot([0, 1], [0, 1], color="C2", label="max over time, right")
    axes[1].plot([0, 1], [0, 1], color="C0", label="max over time, left = right")
    _finish_strain_figure(figure, axes, ("forward", "rear"), "strain", tmp_path / "s.png", paper_limit=False)
    legend = figure.legends[0]
    texts = [t.get_text() for t in legend.get_texts()]
    assert texts == ["max over time, right", "max over time, left = right"]
    assert not any("paper" in t for t in texts)


# --------------------------------------------------------------------------- certification
def test_a_failed_checks_text_says_which_way_it_failed():
    from mjgear.certify.certification import Check
    from mjgear.present.certification_report import _check_text

    failed = Check("failure_strain_ratio", 1.0, "<", 1.0, "-", "no tube at its failure strain")
    assert _check_text(failed).startswith("failure strain ratio 1.000 ≥ 1.000, must be < 1.000")
    passed = Check("clearance", 0.35, ">", 0.0, "m", "above ground")
    assert _check_text(passed).startswith("clearance 350.0 > 0.0 mm")


def test_certification_settings_take_limits_of_ones_own():
    from mjgear.certify.certification import CaseSpec, CertificationSettings, _checks

    settings = CertificationSettings(weights=(2700.0, 2700.0), case_limits=[("27.725", "residual_deflection", 0.05)])
    assert settings.case_limits == (("27.725", "residual_deflection", 0.05),)
    for limits, match in (([("27.999", "max_strain", 0.05)], "rule must be one of"),
                          ([("27.725", "set", 0.05)], "metric must be one of"),
                          ([("27.725", "max_strain", "a lot")], "must be a number"),
                          ([("27.725", "max_strain", -1.0)], r"case_limits\[27.725 max_strain\] must be in"),
                          ("27.725", "a sequence of"), ([("27.725", "max_strain")], "each limit is")):
        with pytest.raises(ValueError, match=match):
            CertificationSettings(weights=(2700.0, 2700.0), case_limits=limits)
    h = synthetic_history()
    metrics = compute_metrics(h)
    spec = CaseSpec("725-level", "limit drop, level", "27.725", 2700.0, 0.0, "maximum", DropCase(), "")
    check = [c for c in _checks(spec, metrics, settings, h) if c.name == "residual_deflection"]
    assert len(check) == 1 and check[0].limit == 0.05 and check[0].source == "settings: 27.725 limit"
    other = dataclasses.replace(spec, rule="27.727")
    assert not [c for c in _checks(other, metrics, settings, h) if c.name == "residual_deflection"]


def test_the_load_margin_is_the_ultimate_capacity_over_the_ultimate_load():
    """F_U / (1.5 F) − 1 on the vertical landings, NaN on the others."""
    from mjgear.certify.certification import CaseOutcome, CaseSpec, Certification, CertificationSettings

    metrics = dataclasses.replace(compute_metrics(synthetic_history()), peak_ground_force=80e3)
    settings = CertificationSettings(weights=(2700.0, 2700.0))
    level = CaseSpec("725-level", "limit drop, level", "27.725", 2700.0, 0.0, "maximum", DropCase(), "")
    side = CaseSpec("501d", "side load", "27.501(d)", 2700.0, 0.0, "maximum", DropCase(side_speed=3.0), "")
    outcomes = tuple(CaseOutcome(spec=s, case=s.case, metrics=metrics, checks=()) for s in (level, side))
    certification = Certification(mjgear.GearDesign(), settings, outcomes, 0.3, {}, 0.0, failure_load=150e3)
    assert certification.load_margin(outcomes[0]) == pytest.approx(150e3 / (1.5 * 80e3) - 1.0, rel=1e-12)
    assert math.isnan(certification.load_margin(outcomes[1]))


def test_certify_limit_option_is_parsed_or_refused():
    from mjgear.cli import _case_limit

    assert _case_limit("27.725:residual_deflection=0.05") == ("27.725", "residual_deflection", 0.05)
    for text in ("27.725=0.05", "27.725:residual_deflection", ":max_strain=1"):
        with pytest.raises(ValueError, match="RULE:METRIC=VALUE"):
            _case_limit(text)
    with pytest.raises(ValueError, match="must be a number"):
        _case_limit("27.725:max_strain=lots")


# --------------------------------------------------------------------------- the command line's words
def test_section_shows_first_yield_and_the_offset_yield_named():
    out = io.StringIO()
    assert main(["section"], out=out) == 0
    text = out.getvalue()
    row = next(line for line in text.splitlines() if line.startswith("first yield S·Fty"))
    s_fty = mjgear.TubeSection(0.0762, 0.0762 - 2 * 0.00635).elastic_section_modulus * \
        mjgear.get_material("Al7075-T6").yield_stress
    assert float(row.split()[-1]) == pytest.approx(s_fty * 1e-3, abs=5e-4)
    assert "0.2 % offset (outer fibre at Fty, 9,085 µε)" in text and "at 80,000 µε" in text


def test_tables_do_not_pad_to_their_longest_note():
    out = io.StringIO()
    _table([("metric", "value", "note"), ("a", "1.0", ""), ("b", "2.0", "a long note " * 5)], out)
    lines = out.getvalue().splitlines()
    assert all(line == line.rstrip() for line in lines)
    assert len(lines[2]) < 20 and lines[3].endswith("a long note")


def test_the_package_exports_no_future_feature():
    assert not hasattr(mjgear, "annotations") and "annotations" not in dir(mjgear)


# --------------------------------------------------------------------------- pictures
@pytest.mark.parametrize("which", ["prototype", "deck"])
def test_the_drawings_labels_neither_overlap_nor_leave_their_view(which):
    """Every label, dimension and note of both views is inside its frame and clear of the
    others and of the legend, on the prototype (9 overlaps before the labels were moved) and
    on the example deck."""
    from mjgear.gear.deck import load_gear
    from mjgear.gear.geometry import gear_geometry
    from mjgear.io import resource_path
    from mjgear.present import drawing

    gear = mjgear.GearDesign() if which == "prototype" else \
        load_gear(resource_path("data", "decks", "straight-leg-2700kg.toml"))
    geometry = gear_geometry(gear)
    figure, (front, side) = plt.subplots(2, 1, figsize=(11.0, 11.0))
    drawing._front_view(front, gear, geometry, drawing._names(gear))
    drawing._side_view(side, geometry, drawing._names(gear))
    figure.suptitle("drawing")
    figure.tight_layout()
    figure.canvas.draw()
    renderer = figure.canvas.get_renderer()
    before = drawing.overlapping_texts(front, renderer) + drawing.overlapping_texts(side, renderer)
    assert before > 0  # the check can see a clash
    assert drawing.declutter(figure, (front, side)) == 0
    plt.close(figure)


def test_the_rendered_views_fit_the_gear():
    """The cameras stand where the whole gear fills the frame: at the gear's centre plane the
    view is FRAME_MARGIN to 2.3 times as wide as the gear across it (the nearest parts, half
    the depth closer, fill it: at 1.15 the skids' near ends ran off the front view's corners);
    at the old fixed 4.2 m the front view was 2.5 times the tread."""
    import mujoco

    from mjgear.gear.deck import as_deck
    from mjgear.model.mjcf import gear_model
    from mjgear.present.render import FIELD_OF_VIEW, FRAME_MARGIN, _gear_cameras

    design = mjgear.GearDesign.reference()
    model = gear_model(as_deck(design), scene="drop", symmetric=False).compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    front, side = _gear_cameras(model, data, 1.6)
    visible = 2.0 * math.tan(math.radians(0.5 * FIELD_OF_VIEW)) * 1.6  # frame width per metre of distance
    for camera, across in ((front, design.tread), (side, design.skid_length)):
        assert FRAME_MARGIN * across <= visible * camera.distance <= 2.3 * across


def test_an_optimizations_stages_are_coloured_by_their_kind():
    """history.png gave each "tr 3", "restart 4" its own colour from a 10-colour cycle (two
    stages shared one, and the legend ran to 17 entries); now one per kind of step."""
    from mjgear.present.plots import stage_family

    assert [stage_family(s) for s in ("start", "stencil", "tr 1", "tr 12", "restart 4", "verify", "screening 2", "sqp",
                                      "doe", "my own")] == [
        "start", "stencil", "trust-region steps", "trust-region steps", "restarts", "re-verification",
        "surrogate screening", "SQP iterations", "space-filling start", "my own"]


def test_the_record_note_says_where_the_record_ends_and_where_the_set_comes_from(reference_drop, failed_drop):
    """The still's title and load_factor.png: a record that stops after the rebound with the
    lift still on, and a set from a static solve (the reference drop), or a failure."""
    from mjgear.present.plots import record_note

    note = record_note(reference_drop)
    end = reference_drop.history.time[-1] * 1e3
    assert note == (f"record to {end:.0f} ms (the rebound has passed, the lift still 0.67 W); the residual set from "
                    "a static solve of the unloaded gear")
    assert record_note(failed_drop) == "the landing FAILED at 86.0 ms; the record past it is not a result"


def test_verdicts_colours_and_words_of_the_certification():
    """A bar is red on the panel whose limit the case fails, orange where it fails another;
    the one-skid shortfall reads as one; the energy terms and the verify units are words a
    user knows."""
    from mjgear.certify.certification import CaseOutcome, CaseSpec, Check
    from mjgear.cli import DISPLAY_UNITS
    from mjgear.present.certification_report import verdict
    from mjgear.present.plots import _verdict_color
    from mjgear.simulation.history import ENERGY_LABELS, ENERGY_TERMS

    metrics = compute_metrics(synthetic_history())
    spec = CaseSpec("501e", "one-skid landing (left)", "27.501(e)", 2700.0, 0.0, "maximum", DropCase(), "")
    short = CaseOutcome(spec=spec, case=spec.case, metrics=metrics,
                        checks=(Check("failure_strain_ratio", 0.5, "<", 1.0, "-", "x"),
                                Check("reaction_ratio", 0.9, ">=", 0.98, "-", "27.501(e)(1)")))
    assert verdict(short) == "FAIL: one-skid load not reached (the search fell short; not a structural failure)"
    assert _verdict_color(short, ("failure_strain_ratio", "max_strain")) == "C1"  # the strain panel: not its limit
    assert _verdict_color(short, ("reaction_ratio",)) == "C3"
    held = dataclasses.replace(short, checks=short.checks[:1])
    assert verdict(held) == "PASS" and _verdict_color(held, ("load_factor",)) == "C2"
    assert set(ENERGY_LABELS) == set(ENERGY_TERMS) and all("_" not in ENERGY_LABELS[t] for t in ENERGY_TERMS)
    assert DISPLAY_UNITS["m"] == (1e3, "mm") and DISPLAY_UNITS["N/m"] == (1e-3, "kN/m")


def test_curve_says_what_each_quantity_is(capsys):
    out = io.StringIO()
    assert main(["curve", "--max-deflection", "0.05"], out=out) == 0
    text = out.getvalue()
    assert "pushover of the forward cross member (half, on its supports)" in text
    assert "no tube at its failure strain by 50 mm" in text and "failure δ_U     not reached" in text
    assert "0.2 % offset strain" in text


def test_the_still_has_its_colour_bar_beside_the_views_only():
    from mjgear.present.plots import _layout

    figure, front, side, trace = _layout(0.02)
    bar = figure.axes[-1]
    assert bar.get_position().y0 >= trace.get_position().y1 - 1e-9  # not beside the trace
    plt.close(figure)
