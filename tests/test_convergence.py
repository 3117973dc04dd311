"""Answers that hold under refinement (issue #25): the element layout, strains read on each
edge's own section, the grid convergence index, and ``drop --check-mesh``."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

import mjgear
from mjgear.simulation.convergence import SAFETY_FACTOR_NO_ORDER, SAFETY_FACTOR_THREE_GRIDS, grid_convergence
from mjgear.gear.geometry import ModelSettings, TubeMember, discretize, element_edges
from mjgear.structure.library import get_material
from mjgear.simulation.metrics import edge_strains
from mjgear.structure.section import fiber_moment

DESIGNS = Path(__file__).parent / "designs"
AT_BEND = DESIGNS / "attachment-at-bend-2025kg.toml"
AL7075 = get_material("Al7075-T6")


# --------------------------------------------------------------------------- the GCI
def test_grid_convergence_recovers_a_second_order_sequence_exactly():
    # φ(h) = 3 + 0.5 h² on h = 0.12, 0.06, 0.03: p = 2, φ_ext = 3, the coarse error 0.5 h²
    h = np.array([0.12, 0.06, 0.03])
    m = grid_convergence("x", 3.0 + 0.5 * h**2, 2.0)
    assert m.behaviour == "monotone"
    assert m.observed_order == pytest.approx(2.0, rel=1e-9)
    assert m.extrapolated == pytest.approx(3.0, rel=1e-12)
    assert m.coarse_error == pytest.approx(0.5 * 0.12**2, rel=1e-9)
    assert m.gci == pytest.approx(SAFETY_FACTOR_THREE_GRIDS * 0.5 * 0.12**2, rel=1e-9)
    assert m.relative_gci == pytest.approx(m.gci / 3.0, rel=1e-12)


def test_grid_convergence_of_a_first_order_sequence_at_ratio_three():
    h = np.array([0.09, 0.03, 0.01])
    m = grid_convergence("x", 1.0 - 2.0 * h, 3.0)
    assert m.observed_order == pytest.approx(1.0, rel=1e-9) and m.extrapolated == pytest.approx(1.0, rel=1e-12)


def test_grid_convergence_without_an_order_takes_the_finest_value_and_roaches_factor_three():
    m = grid_convergence("x", (1.0, 1.1, 1.05), 2.0)  # oscillating
    assert m.behaviour == "oscillating" and math.isnan(m.observed_order)
    assert m.extrapolated == 1.05
    assert m.gci == pytest.approx(SAFETY_FACTOR_NO_ORDER * 0.05, rel=1e-12)
    m = grid_convergence("x", (1.0 + 1e-2, 1.0 + 1e-3, 1.0 + 0.9e-3), 2.0)  # monotone, p = 6.5: not trusted
    assert m.behaviour == "unordered" and m.extrapolated == pytest.approx(1.0009)
    m = grid_convergence("x", (2.0, 2.0, 2.0), 2.0)
    assert m.behaviour == "converged" and m.gci == 0.0


def test_grid_convergence_refuses_what_it_cannot_use():
    with pytest.raises(ValueError, match="values must be three"):
        grid_convergence("x", (1.0, 2.0), 2.0)
    with pytest.raises(ValueError, match="refinement_ratio must be in"):
        grid_convergence("x", (1.0, 2.0, 3.0), 1.0)
    with pytest.raises(ValueError, match="refinement_ratio must be in"):
        mjgear.convergence(mjgear.GearDesign.reference(), refinement_ratio=3)
    with pytest.raises(ValueError, match="settings.subdivision must be 1"):
        mjgear.convergence(mjgear.GearDesign.reference(), settings=ModelSettings(subdivision=2))


def test_a_subdivided_mesh_nests_the_layout_it_refines():
    member = dataclasses.replace(TubeMember.straight(1.0, 0.08, 0.0635, AL7075), sleeves=((0.0, 0.3, 0.003),),
                                 features=(0.55,))
    coarse = discretize(member, ModelSettings(element_length=0.1), grade_features=True)
    fine = discretize(member, ModelSettings(element_length=0.1, subdivision=2), grade_features=True)
    np.testing.assert_allclose(fine.element_edges[::2], coarse.element_edges, rtol=0, atol=1e-15)
    np.testing.assert_allclose(fine.element_length, np.repeat(coarse.element_length / 2, 2), rtol=1e-12)
    with pytest.raises(ValueError, match="subdivision must be in"):
        ModelSettings(subdivision=0)


# --------------------------------------------------------------------------- layout
def test_hard_edges_closer_than_the_gap_are_one_and_features_are_graded():
    member = dataclasses.replace(TubeMember.straight(1.0, 0.08, 0.0635, AL7075), features=(0.4, 0.4 + 1e-9, 0.7))
    edges = element_edges(member, 0.12, refine_factor=4, grade_features=True)
    sizes = np.diff(edges)
    assert sizes.min() >= 0.03 - 1e-12  # no sliver: the two features 1e-9 m apart are one edge
    assert np.isclose(edges, 0.4).sum() == 1 and np.isclose(edges, 0.7).sum() == 1
    for x in (0.4, 0.7):  # the elements beside each load point are a quarter of the target
        k = int(np.flatnonzero(np.isclose(edges, x))[0])
        np.testing.assert_allclose(sizes[[k - 1, k]], 0.03, rtol=1e-9)
    plain = np.diff(element_edges(member, 0.12, refine_factor=4))  # as the member rigs: sleeve ends only
    assert plain.min() > 0.06


def test_a_bend_end_is_a_soft_edge_and_the_flexibility_moves_continuously_with_it():
    """A bend whose start lies 20 mm before a load point (a hard edge): the bend start is dropped
    as an edge (within 0.4 elements of the load), so an element straddles it, and its flexibility
    factor is its average over the part in the bend: strictly between 1 and the bend's k (the
    midpoint rule gives one or the other), and moving the bend start by 1e-6 m moves it in
    proportion (the midpoint rule jumped from 1 to k where the midpoint entered the bend)."""
    from mjgear.gear.axis import planar_path
    from mjgear.structure.section import bend_flexibility_factor, TubeSection

    def member(start: float) -> TubeMember:
        path = planar_path((0.0, 0.0), 0.0, [("straight", start, 0.0), ("arc", 0.15, -math.pi / 2),
                                             ("straight", 0.5, 0.0)])
        points = np.column_stack([path.points[:, 0], np.zeros(len(path.points)), path.points[:, 1]])
        return TubeMember.from_points(points, 0.0762, 0.0635, AL7075, bends=path.bends, features=(0.32,))

    settings = ModelSettings(element_length=0.12)
    a, b = (discretize(member(x), settings) for x in (0.30, 0.30 + 1e-6))
    assert a.n_hinges == b.n_hinges and not np.isclose(a.element_edges, 0.30, atol=1e-4).any()
    k_bend = bend_flexibility_factor(TubeSection(0.0762, 0.0635), 0.15)
    straddling = int(np.flatnonzero((a.element_edges[:-1] < 0.30) & (a.element_edges[1:] > 0.30))[0])
    inside = (a.element_edges[straddling + 1] - 0.30) / a.element_length[straddling]
    assert a.flexibility_factor[straddling] == pytest.approx(1.0 + inside * (k_bend - 1.0), rel=1e-9)
    assert 1.0 < a.flexibility_factor[straddling] < k_bend
    step = a.flexibility_factor[straddling] - b.flexibility_factor[straddling]  # the bend shrank by 1e-6 m
    assert step == pytest.approx(1e-6 / a.element_length[straddling] * (k_bend - 1.0), rel=1e-3)


# --------------------------------------------------------------------------- the edge's own section
def _exact_strain(section, moment: float) -> float:
    """The outer-fibre strain of ``section`` under ``moment``, by root finding on the fibre
    integral (independent of the backbone tables)."""
    failure = AL7075.failure_strain / section.outer_radius
    kappa = brentq(lambda k: float(fiber_moment(section, AL7075, k)) - moment, 0.0, failure, xtol=1e-14, rtol=1e-12)
    return kappa * section.outer_radius


@pytest.fixture(scope="module")
def at_bend_drop():
    return mjgear.drop(mjgear.GearDesign.from_toml(AT_BEND))


@pytest.mark.slow
def test_edge_strains_are_read_on_the_edges_own_section(at_bend_drop):
    """Every cross-member edge's strain is its own section's under the recovered peak
    moment: checked against root finding on the fibre integral, within the backbone table's
    interpolation (401 points to the 11 % failure strain: a strain step of 2.75e-4, and linear
    interpolation on the plateau errs by a fraction of it)."""
    from mjgear.gear.geometry import gear_geometry

    h = at_bend_drop.history
    edges = edge_strains(h)
    members = gear_geometry(at_bend_drop.design).members
    checked = 0
    for k in range(edges.member.size):
        name, s, moment = str(edges.member[k]), float(edges.arc_length[k]), float(edges.peak_moment[k])
        section = members[name].section_at(s)
        if moment >= float(fiber_moment(section, AL7075, AL7075.failure_strain / section.outer_radius)):
            continue
        exact = _exact_strain(section, moment)
        assert np.nanmax(edges.side_strain[k]) == pytest.approx(exact, abs=1.5e-4, rel=0.01), (name, s)
        checked += 1
    assert checked >= 20
    # a step of section (the prototype's rear sleeve end): each side on its own section, the
    # thin side the larger
    proto = mjgear.drop(mjgear.GearDesign.reference())
    steps = edge_strains(proto.history)
    rear = gear_geometry(proto.design).members["rear_L"]
    end = float(rear.section_steps[0])
    k = int(np.flatnonzero((steps.member == "rear_L") & np.isclose(steps.arc_length, end, atol=1e-9))[0])
    below, above = rear.section_at(end - 1e-6), rear.section_at(end + 1e-6)
    assert below.sleeve_thickness > 0.0 and above.sleeve_thickness == 0.0
    for side, section in ((0, below), (1, above)):
        exact = _exact_strain(section, float(steps.peak_moment[k]))
        assert steps.side_strain[k, side] == pytest.approx(exact, abs=1.5e-4, rel=0.01), side
    assert steps.side_strain[k, 1] > steps.side_strain[k, 0]
    # the premise: read the old way (each side's hinge, interpolated on tapers), some edge of
    # this tapered design differs by more than that tolerance
    old = edge_strains(dataclasses.replace(h, edge_member=np.zeros(0, dtype=str), edge_arc_length=np.zeros(0),
                                           edge_backbone_moment=np.zeros((0, 2, 2)),
                                           edge_backbone_strain=np.zeros((0, 2, 2))))
    assert np.nanmax(np.abs(old.strain / edges.strain - 1.0)) > 0.05


# --------------------------------------------------------------------------- the mesh study
@pytest.mark.slow
def test_drop_check_mesh_reports_each_metrics_discretization_error(tmp_path):
    """``mjgear drop --check-mesh`` on the attachment-at-bend design (the forward attachment where
    the bend starts: task 1's optimum before issue #25, whose max strain read 21,918 µε at the
    default mesh against ≈ 27,000 µε converged). Issue #25's bars for the default mesh against
    the mesh-converged value: n 0.5 %, deflections 1 %, clearance 1 mm, ε_max 2 %, f_Δε 3 %,
    residual set 2 %. The order is observed for some metrics only (the load factor and the
    clearance oscillate), so each is checked against the finest mesh's value (h/4 = 30 mm) and
    against the study's own converged value. Measured against the finest (the nested meshes,
    ModelSettings.subdivision): n 0.08 %, deflections 0.16 / 0.27 %, clearance 0.3 mm, ε_max 0.91 %,
    f_Δε 0.83 %, set 0.78 / 0.41 %."""
    from mjgear.cli import main
    from mjgear.io import read_json

    out = tmp_path / "out"
    text = tmp_path / "stdout.txt"
    with text.open("w") as handle:
        assert main(["drop", "--design", str(AT_BEND), "--no-margin", "--check-mesh", "-o", str(out)],
                    out=handle) == 0
    printed = text.read_text()
    assert "mesh study (grid convergence index" in printed and "max_strain" in printed
    study = read_json(out / "metrics.json")["discretization_error"]
    assert (out / "convergence.png").stat().st_size > 10_000
    assert study["element_lengths"] == pytest.approx([0.12, 0.06, 0.03])
    m = study["metrics"]
    for name, bar in (("load_factor", 0.005), ("deflection_fwd", 0.01), ("deflection_rear", 0.01),
                      ("max_strain", 0.02), ("strain_variation", 0.03), ("residual_deflection_fwd", 0.02),
                      ("residual_deflection_rear", 0.02)):
        coarse, fine = m[name]["values"][0], m[name]["values"][2]
        assert abs(coarse / fine - 1.0) <= bar, (name, m[name]["values"])
        assert abs(m[name]["relative_coarse_error"]) <= bar, name
    assert abs(m["clearance"]["values"][0] - m["clearance"]["values"][2]) <= 1e-3
    assert all(0 < e for e in study["wall_times"])


# --------------------------------------------------------------------------- the strain at a clamp
@pytest.fixture(scope="module")
def clamp_reference():
    """The clamped 76.2 × 6.35 mm, 0.8 m 7075-T6 cantilever under a tip dead load: the
    deflections at which the large-deflection elastic–plastic elastica's clamp strain is 1.4 %
    and 2.7 %."""
    from mjgear.analyses import elastica as _elastica
    from mjgear.structure.section import TubeSection, moment_curvature

    curve = moment_curvature(TubeSection(0.0762, 0.0635), AL7075, "fiber")
    targets = (0.014, 0.027)
    deflections = [brentq(lambda d: _elastica.cantilever_tip_load(curve, 0.8, d).curvature_max[0] * curve.outer_radius
                          - t, 0.03, 0.1, xtol=1e-8) for t in targets]
    return targets, deflections


@pytest.mark.slow
@pytest.mark.parametrize("element_length", [0.06, 0.12, 0.24])
def test_a_pushover_reads_the_clamps_strain_from_the_moment(clamp_reference, element_length):
    """The pushover's max strain is the largest of its hinges and element edges, each edge
    read on its own section (as a drop's). The hinge beside the clamp under-read the elastica
    by 35–49 % (hinge strain); with the edge moment and the midpoint section's lumping it read
    high, the lumped plastic zone making the cantilever stiff: +1.0 / +2.6 % (0.06 m), +2.2 /
    +5.1 % (0.12 m), +4.5 / +10.8 % (0.24 m) at 1.4 % / 2.7 % strain. With the plastic rotation
    integrated under the element's moment gradient (mjgear.structure.plastic_zone): +0.39 / +0.81 %,
    +1.25 / +1.99 %, +2.85 / +3.90 %. Issue #25's bars (2 % and 3 %) are asserted at 0.06 and
    0.12 m; at 0.24 m they are missed (what is left is the lumping of the rotation at the hinge,
    the elastic part's −1/(4n²) included), and the bar there is the measured figure + 0.5 %. The
    midpoint lumping is checked to stay worse (so that the gain cannot vanish unnoticed)."""
    from mjgear.analyses.pushover import pushover

    targets, deflections = clamp_reference
    member = TubeMember.straight(0.8, 0.0762, 0.0635, AL7075, name="cantilever")

    def errors(rule):
        curve = pushover(member, 1.05 * deflections[-1], unload=False,
                         settings=ModelSettings(element_length=element_length, plastic_zone=rule))
        return [float(np.interp(d, curve.displacement, curve.max_strain)) / t - 1.0
                for d, t in zip(deflections, targets)]

    measured = errors("gradient")
    bars = {0.06: (0.02, 0.03), 0.12: (0.02, 0.03), 0.24: (0.034, 0.044)}[element_length]
    assert 0.0 < measured[0] <= bars[0] and 0.0 < measured[1] <= bars[1], measured
    if element_length == 0.24:
        midpoint = errors("midpoint")
        assert midpoint[0] > measured[0] + 0.01 and midpoint[1] > measured[1] + 0.03, (midpoint, measured)


@pytest.mark.slow
@pytest.mark.parametrize("element_length", [0.06, 0.12, 0.24])
def test_a_member_drop_reads_the_clamps_strain_from_the_moment(element_length):
    """The same cantilever as a member drop: 400 kg on its clamped end (rotation held, free to
    fall), the far end on frictionless ground, at 1.32 and 1.72 m/s (about 1.4 % and 2.7 % at the
    clamp). The tube's 1.7 kg is small against the mass, so at the peak the moment is the
    elastica's for the peak tip deflection: the strain is compared with the elastica's clamp
    strain at the member drop's own max deflection. Measured with the plastic zone under the
    moment gradient: −0.02 / −0.25 % (0.06 m), +0.78 / +0.84 % (0.12 m), +2.42 / +2.56 % (0.24 m);
    with the midpoint lumping +3.9 % (0.12 m) and +9.3 % (0.24 m) at 2.7 %. Issue #25's bars (2 %,
    3 %) hold at 0.06 and 0.12 m and at 0.24 m for 2.7 %; at 0.24 m for 1.4 % the bar is the
    measured figure + 0.5 % (missed, as the pushover's)."""
    from mjgear.analyses import elastica as _elastica
    from mjgear.structure.section import TubeSection, moment_curvature
    from mjgear.analyses.member_drop import member_drop
    from mjgear.gear.supports import Support

    curve = moment_curvature(TubeSection(0.0762, 0.0635), AL7075, "fiber")
    member = TubeMember.straight(0.8, 0.0762, 0.0635, AL7075, name="cantilever")

    def error(sink_speed, rule="gradient"):
        result = member_drop(member, 400.0, sink_speed, 0.0, supports=[Support(0.0, fixed="x rot")],
                             mass_arc_length=0.0, friction=0.0,
                             settings=ModelSettings(element_length=element_length, plastic_zone=rule))
        exact = _elastica.cantilever_tip_load(curve, 0.8, result.max_deflection).curvature_max[0] * curve.outer_radius
        return result.max_strain / exact - 1.0, exact

    (low, strain_low), (high, strain_high) = error(1.32), error(1.72)
    assert 0.012 < strain_low < 0.016 and 0.025 < strain_high < 0.029  # the premise: 1.4 % and 2.7 %
    bars = {0.06: (0.02, 0.03), 0.12: (0.02, 0.03), 0.24: (0.029, 0.03)}[element_length]
    assert abs(low) <= bars[0] and abs(high) <= bars[1], (low, high)
    if element_length == 0.24:
        midpoint, _ = error(1.72, "midpoint")
        assert midpoint > high + 0.03, (midpoint, high)


# --------------------------------------------------------------------------- friction under refinement
def _half_member() -> TubeMember:
    from tests.test_supports import _reference_half_axis

    path = _reference_half_axis()
    return TubeMember.from_points(path.points, 0.0762, 0.0635, AL7075, features=(0.4,), bends=path.bends)


@pytest.mark.slow
def test_friction_on_supports_stays_coulomb_under_refinement():
    """The prototype's forward half member on a symmetry-plane support, driven at its attachment,
    its leg end on ground with μ = 0.35 (the Support API). Issue #25 measured it +2.5 % at 0.08 m
    and −18 % / −17 % at 0.04 / 0.02 m (the horizontal reaction 0.05–0.22 of the vertical). Bars
    (issue #25): the curves at 0.08, 0.04 and 0.02 m within 1 % of each other past start-up, the
    horizontal reaction μ times the vertical while sliding (1 %), and the elastic stiffness within
    1 % of an independent solution: the linear frame (unit-load integrals along the axis, the
    friction at the shoe's bottom, the drive reacting the end's vertical force;
    ``frame_end_flexibility(drive_arc_length=0.4)``). Measured: the elastic stiffness +0.01 /
    −0.08 % (0.08 / 0.04 m); pushed 0.15 m (first yield at 0.122 m, 1.18 % strain at the end) the
    curves within 0.08 / 0.13 % of the 0.08 m one, H/V = 0.3498–0.3500 while sliding."""
    from mjgear.analyses.pushover import pushover
    from mjgear.gear.supports import Support
    from mjgear.analyses.verification import frame_end_flexibility, frame_ground_stiffness

    member = _half_member()
    kwargs = dict(friction=0.35, supports=[Support(0.0, fixed="x rot")], drive_arc_length=0.4)
    exact = frame_ground_stiffness(frame_end_flexibility(member, contact_offset=0.0381, drive_arc_length=0.4), 0.35)
    for h in (0.08, 0.04):
        elastic = pushover(member, 0.01, plastic=False, unload=False, settings=ModelSettings(element_length=h), **kwargs)
        assert elastic.initial_stiffness == pytest.approx(exact, rel=0.01), h
    stroke = 0.15  # past first yield (at 0.122 m; 1.2 % strain at the end)
    curves = {h: pushover(member, stroke, unload=False, settings=ModelSettings(element_length=h), **kwargs)
              for h in (0.08, 0.04, 0.02)}
    grid = np.linspace(0.2, 1.0, 40) * stroke
    forces = {h: np.interp(grid, c.displacement[c.loading], c.force[c.loading]) for h, c in curves.items()}
    for h in (0.04, 0.02):
        np.testing.assert_allclose(forces[h], forces[0.08], rtol=0.01)
    for h, c in curves.items():
        assert c.max_strain.max() > AL7075.yield_strain, h  # plastic at the end
        sliding = c.loading & (c.displacement > 0.2 * stroke)
        ratio = -c.horizontal_reaction[sliding] / c.force[sliding]  # inward on the end sliding outward
        np.testing.assert_allclose(ratio, 0.35, rtol=0.01, err_msg=str(h))


@pytest.mark.slow
@pytest.mark.parametrize("point, offset", [("contact", 0.0381), ("axis", 0.0)])
def test_friction_acts_where_the_settings_say(point, offset):
    """The friction force at the shoe's bottom (the default: the moment it puts on the leg is the
    real one) or at the tube's axis (``friction_point="axis"``, as simple beam models do): the
    supported half member's elastic stiffness on μ = 0.35 ground against the linear frame with
    the friction at that height, at 0.08 and 0.04 m. The two frame solutions differ by 3.1 %;
    measured: within 0.08 % of its own (bar 1 %, issue #25), 3.0–3.1 % from the other's."""
    from mjgear.analyses.pushover import pushover
    from mjgear.gear.supports import Support
    from mjgear.analyses.verification import frame_end_flexibility, frame_ground_stiffness

    member = _half_member()
    kwargs = dict(friction=0.35, supports=[Support(0.0, fixed="x rot")], drive_arc_length=0.4)
    own = frame_ground_stiffness(frame_end_flexibility(member, contact_offset=offset, drive_arc_length=0.4), 0.35)
    other = frame_ground_stiffness(frame_end_flexibility(member, contact_offset=0.0381 - offset, drive_arc_length=0.4),
                                   0.35)
    for h in (0.08, 0.04):
        elastic = pushover(member, 0.01, plastic=False, unload=False,
                           settings=ModelSettings(element_length=h, friction_point=point), **kwargs)
        assert elastic.initial_stiffness == pytest.approx(own, rel=0.01), h
        assert abs(elastic.initial_stiffness / other - 1.0) > 0.02, h


# --------------------------------------------------------------------------- estimators
def test_initial_stiffness_is_the_exact_tangent_of_the_elastic_plastic_elastica():
    """The exact load–deflection curve of the clamped 7075-T6 cantilever (the elastica with the
    fibre backbone), elastic then plastic, to 0.04–0.12 m: the tangent at zero load is 3EI/L³.
    Bar (issue #25): 1 %; measured ≤ 0.27 % (the fit to the 0.2 % offset yield point read +4.4 %
    at 0.12 m, before ELASTIC_FIT_FRACTION)."""
    from mjgear.analyses import elastica as _elastica
    from mjgear.structure.section import TubeSection, moment_curvature
    from mjgear.analyses.pushover import initial_stiffness

    curve = moment_curvature(TubeSection(0.0762, 0.0635), AL7075, "fiber")
    tangent = 3.0 * curve.bending_stiffness / 0.8**3
    first_yield = curve.yield_moment / (tangent * 0.8)  # the clamp at the yield moment [m]
    for stroke in (0.04, 0.08, 0.12):
        d = np.linspace(1e-5, stroke, 200)
        f = _elastica.cantilever_load_deflection(curve, 0.8, d)
        assert initial_stiffness(d, f, elastic_limit=first_yield) == pytest.approx(tangent, rel=0.01), stroke


# --------------------------------------------------------------------------- a failed unloading
@pytest.mark.slow
def test_a_drop_whose_unloading_fails_keeps_its_impact(monkeypatch):
    """Only the residual deflections need the unloading: when it fails, the impact's metrics are
    kept (equal to a run that unloads), the residuals are NaN, and a warning says why."""
    from mjgear.simulation import runner as simulate
    from mjgear.errors import NumericalInstabilityError

    design = mjgear.GearDesign.reference()
    case = mjgear.DropCase(unloading="dynamic")
    sound = mjgear.drop(design, case).metrics

    def fails(*args, **kwargs):
        raise NumericalInstabilityError("unloading made to diverge")

    monkeypatch.setattr(simulate, "_unload_dynamic", fails)
    # a numerical divergence is tried again at the smaller steps first; none unloads, the first
    # impact stands
    with pytest.warns(simulate.UnloadingFailedWarning, match="diverged at 1, 0.5, 0.25 times the step.*made to "
                                                             "diverge.*impact's results are kept"):
        result = mjgear.drop(design, case)
    kept = result.metrics
    assert kept.load_factor == sound.load_factor and kept.max_strain == sound.max_strain
    assert math.isnan(kept.residual_deflection_fwd) and math.isnan(kept.residual_deflection_rear)
    assert (result.history.phase == 0).all()  # the impact's samples only

    def unloads_at_a_smaller_step(run, *args):  # diverges at the default step only
        if run.model.opt.timestep > 0.75 * step:
            raise NumericalInstabilityError("unloading made to diverge")
        return real(run, *args)

    monkeypatch.undo()
    real = simulate._unload_dynamic
    step = mjgear.drop(design, case).history.timestep
    monkeypatch.setattr(simulate, "_unload_dynamic", unloads_at_a_smaller_step)
    retried = mjgear.drop(design, case)
    assert retried.history.timestep == pytest.approx(0.5 * step) and np.isfinite(retried.metrics.residual_deflection_fwd)

    def not_numerical(*args, **kwargs):
        raise mjgear.SimulationError("unloading made to fail")

    monkeypatch.setattr(simulate, "_unload_dynamic", not_numerical)  # not numerical: no retry, the impact kept
    with pytest.warns(simulate.UnloadingFailedWarning, match="made to fail"):
        assert math.isnan(mjgear.drop(design, case).metrics.residual_deflection_fwd)


# --------------------------------------------------------------------------- optimize --check-mesh
@pytest.mark.slow
def test_optimize_check_mesh_studies_the_best_design(tmp_path):
    """``mjgear optimize --check-mesh``: after the run, the best design's mesh study (its table, each
    metric constraint's verdict on the three meshes, ``mesh_study.json``, ``convergence.png``). The
    smoke problem at a budget of 3 drops (its best design is the start's, rounded)."""
    from mjgear.cli import main
    from mjgear.io import read_json, resource_path

    text = tmp_path / "stdout.txt"
    run_dir = tmp_path / "run"
    with text.open("w") as handle:
        assert main(["optimize", str(resource_path("data", "problems", "smoke-2025kg-n_min.toml")), "-o", str(run_dir),
                     "--workers", "1", "--budget", "3", "--check-mesh"], out=handle) == 0
    printed = text.read_text()
    assert "best design, case 1 of 1" in printed and "mesh study (grid convergence index" in printed
    # the smoke start (the prototype at 2025 kg) holds every limit with room on all three meshes
    assert "max_strain ≤ 22,000 µε: holds on the three meshes (holds, holds, holds)" in printed
    assert "clearance ≥ 370 mm: holds on the three meshes" in printed
    study = read_json(run_dir / "mesh_study.json")
    assert study["design"] == "best_design.toml" and len(study["cases"]) == 1
    assert set(study["cases"][0]["metrics"]) >= {"load_factor", "max_strain", "clearance"}
    assert (run_dir / "convergence.png").stat().st_size > 10_000
    verdicts = [line for line in printed.splitlines() if "on the three meshes" in line]
    assert len(verdicts) == 3  # clearance, Δδ, max strain (tread × height is geometry)


def test_a_load_within_the_gap_of_a_sleeve_end_shares_its_edge_and_both_sides_stay():
    """A sleeve end at 0.3 m and a load point 0.5 mm beyond it: one edge, at the step (the load
    ≤ MIN_EDGE_GAP off), which stands for both (``edge_at``); the edge keeps the sleeved section
    below and the bare tube above (a review found both sides read sleeved when the load took the
    edge's place, and the load no longer recognised at it)."""
    from mjgear.gear.edge_sections import edge_backbones

    member = dataclasses.replace(TubeMember.straight(1.0, 0.08, 0.0635, AL7075), sleeves=((0.0, 0.3, 0.003),),
                                 features=(0.3005,))
    disc = discretize(member, ModelSettings(element_length=0.1), grade_features=True)
    assert np.isclose(disc.element_edges, 0.3, atol=1e-12).sum() == 1
    assert not np.isclose(disc.element_edges, 0.3005, atol=1e-6).any()
    assert disc.edge_at(0.3005) == pytest.approx(0.3, abs=1e-12) and disc.edge_at(0.5) == 0.5
    tables = edge_backbones({"member": disc}, method="fiber", n_points=201)
    k = int(np.flatnonzero(np.isclose(tables.arc_length, 0.3, atol=1e-12))[0])
    sleeved, bare = tables.moment[k, 0, -1], tables.moment[k, 1, -1]  # the ultimate moments
    assert sleeved > 1.3 * bare
