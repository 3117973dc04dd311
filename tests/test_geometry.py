"""Tube members, discretization and the gear geometry."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from mjgear.gear.design import GearDesign
from mjgear.gear.geometry import ModelSettings, TubeMember, discretize, element_edges, gear_geometry, graded_sizes
from mjgear.structure.section import TubeSection, bend_flexibility_factor


@pytest.fixture(scope="module")
def cantilever(al7075):
    return TubeMember.straight(0.8, 0.0762, 0.0635, al7075)


def test_hinges_sit_at_element_midpoints(cantilever):
    disc = discretize(cantilever, ModelSettings(element_length=0.1))
    assert disc.n_hinges == 8 and disc.n_bodies == 9
    np.testing.assert_allclose(disc.hinge_arc_length, 0.05 + 0.1 * np.arange(8), atol=1e-12)
    np.testing.assert_allclose(disc.element_length, 0.1, rtol=1e-12)
    # half bodies at the free ends (physics-references.md: hinges at midpoints)
    np.testing.assert_allclose(np.diff(disc.cuts)[[0, -1]], [0.05, 0.05], atol=1e-12)


def test_body_mass_and_inertia_of_a_straight_tube(cantilever, al7075):
    disc = discretize(cantilever, ModelSettings(element_length=0.1))
    section = TubeSection(0.0762, 0.0635)
    lengths = np.diff(disc.cuts)
    np.testing.assert_allclose(disc.body_mass, al7075.density * section.area * lengths, rtol=1e-12)
    np.testing.assert_allclose(disc.body_com[:, 0], 0.5 * (disc.cuts[:-1] + disc.cuts[1:]), atol=1e-12)
    # hollow cylinder: I_axial = m (R² + r²)/2, I_transverse = m (3 (R² + r²) + L²)/12
    r2 = 0.0381**2 + 0.03175**2
    j = 3
    m, length = disc.body_mass[j], lengths[j]
    # Gauss quadrature of the line mass integrates the L² term exactly (polynomial)
    assert disc.body_inertia[j][0, 0] == pytest.approx(m * r2 / 2, rel=1e-10)
    assert disc.body_inertia[j][1, 1] == pytest.approx(m * (3 * r2 + length**2) / 12, rel=1e-10)
    assert disc.body_inertia[j][2, 2] == pytest.approx(m * (3 * r2 + length**2) / 12, rel=1e-10)


def test_hinge_stiffness_is_EI_over_l(cantilever, al7075):
    disc = discretize(cantilever, ModelSettings(element_length=0.1))
    ei = al7075.youngs_modulus * TubeSection(0.0762, 0.0635).second_moment
    np.testing.assert_allclose(disc.bending_stiffness(), ei / 0.1, rtol=1e-12)
    gj = al7075.shear_modulus * TubeSection(0.0762, 0.0635).polar_moment
    np.testing.assert_allclose(disc.torsional_stiffness(), gj / 0.1, rtol=1e-12)


def test_discrete_cantilever_tip_compliance_is_within_1_percent(cantilever, al7075):
    # Σ θ_i (L − s_i) with θ_i = P (L − s_i) l/EI is the tip deflection of the hinge chain;
    # at the default element length the error to P L³/3EI is −1/(4N²) < 1 % (the bar).
    disc = discretize(cantilever)
    ei = al7075.youngs_modulus * TubeSection(0.0762, 0.0635).second_moment
    arm = cantilever.length - disc.hinge_arc_length
    compliance = float(np.sum(arm**2 / disc.bending_stiffness()))
    exact = cantilever.length**3 / (3 * ei)
    n = disc.n_hinges
    assert compliance / exact - 1 == pytest.approx(-1 / (4 * n**2), abs=1e-12)
    assert abs(compliance / exact - 1) < 0.01


def test_features_are_edges_and_sleeve_ends_are_refined(al7075):
    member = dataclasses.replace(
        TubeMember.straight(1.0, 0.08, 0.0635, al7075), sleeves=((0.0, 0.3, 0.003),), features=(0.55,)
    )
    edges = element_edges(member, 0.1, refine_factor=2)
    assert np.any(np.isclose(edges, 0.3)) and np.any(np.isclose(edges, 0.55))
    sizes = np.diff(edges)
    step = int(np.flatnonzero(np.isclose(edges, 0.3))[0])
    # two elements of l/2 on either side of the sleeve end, then back to l: graded, not the whole piece
    np.testing.assert_allclose(sizes[step - 2:step + 2], 0.05, rtol=1e-9)
    assert sizes.max() <= 0.1 + 1e-12
    assert np.all(np.delete(sizes, range(step - 2, step + 2)) > 0.05 + 1e-9)
    disc = discretize(member, ModelSettings(element_length=0.1))
    inside = disc.hinge_arc_length < 0.3
    assert all(s.sleeve_thickness == 0.003 for s, i in zip(disc.hinge_sections, inside) if i)
    assert all(s.sleeve_thickness == 0.0 for s, i in zip(disc.hinge_sections, inside) if not i)


# Lengths where the grading of l = 0.12 m, smallest = 0.03 m changes, each taken just below
# and just above the change, where an element is at its longest or shortest relative to its
# neighbours. graded_sizes' ladder is 0.03, 0.03, 0.06 m; a ladder step is taken while it
# leaves a remainder at least as long, so one graded end takes its 1st, 2nd and 3rd steps at
# 0.06, 0.09 and 0.18 m, two graded ends (start first) at 0.06/0.09, 0.12/0.15 and
# 0.24/0.30 m; the uniform middle gains an element each time the remainder passes a multiple
# of its cap (0.06 m until both ladders are complete, then 0.12 m: 0.24 m for one end, 0.36 m
# for two). 0.01 and 0.0299 are shorter than one smallest element, 1.5 m a long piece;
# 0.179 m was graded 30, 30, 119 mm before the middle was capped at twice its neighbours,
# and 0.2995 m is the same for two graded ends (30, 30, 60, 119.5, 30, 30 mm). These 17
# lengths kill every hand-made mutant of graded_sizes (the middle's cap, the ladder, the
# remainder rule, the short-piece fallback, the end's order, the middle's count) that the
# 152 evenly spaced lengths of the earlier version killed, in 68 cases instead of 456.
GRADING_LENGTHS = [0.01, 0.0299, 0.0599, 0.0601, 0.0899, 0.0901, 0.1199, 0.1201, 0.1499, 0.179, 0.1801,
                   0.2399, 0.2401, 0.2995, 0.3001, 0.3601, 1.5]


@pytest.mark.parametrize("length", GRADING_LENGTHS)
@pytest.mark.parametrize("at_start, at_end", [(True, False), (False, True), (True, True), (False, False)])
def test_graded_sizes_tile_the_piece_and_double_away_from_the_step(length, at_start, at_end):
    l, smallest = 0.12, 0.03
    sizes = np.array(graded_sizes(length, l, smallest, at_start, at_end))
    assert sizes.sum() == pytest.approx(length, rel=1e-12)  # round-off of the sum only
    assert sizes.max() <= l * (1 + 1e-12)
    for graded, first, second in ((at_start, sizes[0], sizes[1:2]), (at_end, sizes[-1], sizes[-2:-1])):
        if graded:
            assert first <= smallest * (1 + 1e-12)  # the step's own element is at most l/r
            if length >= 5 * smallest:  # room for both ends' two smallest elements
                assert second[0] <= smallest * (1 + 1e-12)  # and so is its neighbour
    # neighbours never grow by more than the ladder's factor of 2 (plus the uniform middle's rounding)
    assert np.all(sizes[1:] / sizes[:-1] <= 2.0 + 1e-9) and np.all(sizes[:-1] / sizes[1:] <= 2.0 + 1e-9)
    # grading is cheap: each graded end costs at most two elements more than a uniform mesh at l
    # (its ladder 0.03 + 0.03 + 0.06 m spans one l in three elements)
    assert sizes.size <= math.ceil(length / l - 1e-9) + 2 * (at_start + at_end)


def test_bends_carry_the_flexibility_factor(al7075):
    geometry = gear_geometry(GearDesign())
    member = geometry.members["fwd_L"]
    on = discretize(member)
    off = discretize(member, ModelSettings(bend_flexibility=False))
    assert np.all(off.flexibility_factor == 1.0)
    in_bend = on.flexibility_factor > 1.0
    assert in_bend.any() and (~in_bend).any()
    for k in np.flatnonzero(in_bend):
        radius = member.bend_radius_at(on.hinge_arc_length[k])
        assert on.flexibility_factor[k] == pytest.approx(bend_flexibility_factor(on.hinge_sections[k], radius), rel=1e-12)
    # docs/design.md §3: 76.2 × 6.35 mm at R_b = 150 mm gives k ≈ 2.1
    assert bend_flexibility_factor(TubeSection.from_wall(0.0762, 0.00635), 0.15) == pytest.approx(2.11, abs=0.01)


def test_gear_geometry_is_symmetric_and_closes():
    design = GearDesign()
    geometry = gear_geometry(design)
    left, right = geometry.members["fwd_L"], geometry.members["fwd_R"]
    np.testing.assert_allclose(left.points * [1, -1, 1], right.points, atol=1e-15)
    for prefix, x in (("fwd", design.fwd_x), ("rear", design.rear_x)):
        end = geometry.members[f"{prefix}_L"].points[-1]
        np.testing.assert_allclose(end, [x, design.tread / 2, design.skid_outer_diameter / 2], atol=1e-9)
        top = geometry.members[f"{prefix}_L"].points[0]
        assert top[2] == pytest.approx(geometry.attachment_height)
    # the tubes' mass (integrated along the members) is the mass of the discretized MJCF
    # bodies below the fuselage: hollow-tube elements, sleeves and tapers lumped by element
    # (tolerance 0.5 %: tapers are lumped at element midpoints)
    from mjgear.model.mjcf import gear_model

    model = gear_model(design, scene="drop").compile()
    fuselage = model.body("fuselage").id
    assert geometry.member_mass() == pytest.approx(model.body_subtreemass[fuselage] - design.mass, rel=5e-3)


def test_inclination_moves_the_legs_forward():
    tilted = gear_geometry(dataclasses.replace(GearDesign(), fwd_inclination=0.2))
    end = tilted.members["fwd_L"].points[-1]
    assert end[0] == pytest.approx(0.75 + 0.45 * math.sin(0.2), abs=1e-9)


def test_from_points_member(al7075):
    pts = np.array([[0.0, 0.0], [0.3, 0.0], [0.6, -0.2]])
    member = TubeMember.from_points(pts, [0.08, 0.08, 0.07], 0.06, al7075)
    assert member.length == pytest.approx(0.3 + math.hypot(0.3, 0.2))
    np.testing.assert_allclose(member.plane_normal, [0, 1, 0], atol=1e-12)
    assert float(member.outer_diameter_at(member.length)) == pytest.approx(0.07)
    with pytest.raises(ValueError, match="inner_diameter must be in"):
        TubeMember.from_points(pts, 0.05, 0.06, al7075)
    with pytest.raises(ValueError, match="points must lie in one plane"):
        TubeMember.from_points([[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 1, 1]], 0.05, 0.04, al7075)
