"""Metrics of asymmetric landings (issue #14): every corner, every half member.

A roll drop loads one side harder. Its max strain must be the largest of every hinge and
element edge of all four half members, its governing member named; its deflections are the
gear's compression at each corner in the fuselage frame (blind to the fuselage's rigid
motion); and a level drop must still give the paper's two-member values.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import mjgear
from mjgear.simulation.cases import DropCase
from mjgear.simulation.metrics import corner_deflections, edge_strains
from mjgear.units import STANDARD_GRAVITY

pytestmark = pytest.mark.slow

HALF_MEMBERS = ("fwd_L", "fwd_R", "rear_L", "rear_R")


@pytest.fixture(scope="module")
def roll_drop():
    """3° roll left side down, 3000 kg, from 0.3 m (the case issue #14 was found with). The
    left skid lands first, yet the right half of the rear member strains most (35,000 µε
    against 21,000 on the left): the rear member pivots on its central pin and the right
    damper and leg take the fuselage's roll."""
    design = dataclasses.replace(mjgear.GearDesign.reference(), mass=3000.0)
    return mjgear.drop(design, DropCase(sink_speed=math.sqrt(2.0 * STANDARD_GRAVITY * 0.3), roll=math.radians(3.0)))


def test_a_roll_drops_max_strain_is_the_largest_of_every_hinge_and_edge(roll_drop):
    m, h = roll_drop.metrics, roll_drop.history
    impact = h.phase == 0
    edges = edge_strains(h, impact)
    every = max(float(h.strain[impact].max()), float(edges.strain.max()))
    assert m.max_strain == every  # the same numbers: exact
    # the premise: rolled, the two sides differ: the right rear half reads more than the left
    # (what the metrics and plots covered before) by more than round-off, and the max over the
    # four halves is the largest of them. (Since issue #25 the left forward attachment, graded
    # and read on its own section, governs; before it the right rear half did, at 30,900 µε.)
    peaks = {name: float(m.strain_distributions[name][1].max()) for name in HALF_MEMBERS}
    assert peaks["rear_R"] > 1.05 * peaks["rear_L"]
    assert m.max_strain == max(peaks.values()) and peaks[m.governing_member] == m.max_strain
    # the governing member's own distribution holds the max at the named arc length
    s, strain = m.strain_distributions[m.governing_member]
    k = int(np.argmax(strain))
    assert strain[k] == m.max_strain and s[k] == pytest.approx(m.max_strain_arc_length, abs=1e-12)
    # every half member has its own distribution (hinges and edges of that member only)
    for name in HALF_MEMBERS:
        s, strain = m.strain_distributions[name]
        hinges = h.hinge_member == name
        assert strain.size >= hinges.sum() > 0 and np.all(np.diff(s) >= 0.0), name
        assert strain.max() >= h.strain[impact][:, hinges].max(), name
    # the plotted member distributions are each member's governing side
    for kind in ("fwd", "rear"):
        peaks = {side: m.strain_distributions[f"{kind}_{side}"][1].max() for side in "LR"}
        side = max(peaks, key=peaks.get)
        np.testing.assert_array_equal(getattr(m, f"strain_{kind}"), m.strain_distributions[f"{kind}_{side}"][1])


def test_each_member_deflection_is_its_larger_corner(roll_drop):
    m = roll_drop.metrics
    assert m.deflection_fwd == max(m.deflection_fwd_left, m.deflection_fwd_right)
    assert m.deflection_rear == max(m.deflection_rear_left, m.deflection_rear_right)
    # left side down: the left corners compress more, by more than 5 mm (measured 11 mm)
    assert m.deflection_fwd_left > m.deflection_fwd_right + 0.005
    assert m.deflection_rear_left > m.deflection_rear_right + 0.005
    compression = corner_deflections(roll_drop.history)
    impact = roll_drop.history.phase == 0
    per_side = np.abs(compression[impact][:, [0, 1]] - compression[impact][:, [2, 3]]).max()
    assert m.delta_deflection == per_side


@pytest.mark.parametrize("attitude", [dict(roll=math.radians(5.0)), dict(pitch=math.radians(8.0)),
                                      dict(roll=math.radians(-4.0), pitch=math.radians(-3.0))],
                         ids=["roll 5°", "pitch 8°", "roll −4° pitch −3°"])
@pytest.mark.filterwarnings("ignore::mjgear.errors.TruncatedImpactWarning")  # cut short on purpose
def test_corner_heights_are_measured_in_the_fuselage_frame(attitude):
    # at touchdown the gear is undeformed whatever the attitude: each corner's height along
    # the fuselage's vertical axis is the level gear's. A height read along the world's
    # vertical would change by the corner's lateral (0.7 m) or longitudinal offset times
    # the sine of the angle, 30–60 mm here. What differs is the gear's sag under its own
    # weight before touchdown (0.3 mm; measured 6 µm), re-pointed by the tilt: at most
    # 0.3 mm × sin 8° = 42 µm, the tolerance (5e-5 m).
    design = mjgear.GearDesign.reference()
    case = dict(duration=0.002, unload=False, symmetry="full")
    level = mjgear.drop(design, DropCase(**case)).history.corner_height[0]
    tilted = mjgear.drop(design, DropCase(**case, **attitude)).history.corner_height[0]
    np.testing.assert_allclose(tilted, level, rtol=0.0, atol=5e-5)
    assert np.all(level > 0.3)  # attachments 0.45 m above the skid axes, less the saddle


def test_a_level_drop_gives_the_papers_two_deflections(reference_drop_full):
    """Level: both sides agree, and the compression is the attachment's height lost since
    contact (the paper's reading) but for the leg end's own descent into the ground, which
    the skid's contact penetration bounds (peak 2.9 mm; measured difference 0.07 mm). On the
    full model, where the two sides are computed apart: they agree to the round-off the
    full model's level drop keeps its symmetry to (1e-6, tests/test_drop.py)."""
    m, h = reference_drop_full.metrics, reference_drop_full.history
    assert not h.half_model
    assert m.deflection_fwd_left == pytest.approx(m.deflection_fwd_right, rel=1e-6)
    assert m.deflection_rear_left == pytest.approx(m.deflection_rear_right, rel=1e-6)
    impact = h.phase == 0
    lost = h.attachment_height[0] - h.attachment_height
    paper_fwd, paper_rear = 0.5 * (lost[:, 0] + lost[:, 1]), lost[:, 2]
    assert m.deflection_fwd == pytest.approx(paper_fwd[impact].max(), abs=m.peak_penetration)
    assert m.deflection_rear == pytest.approx(paper_rear[impact].max(), abs=m.peak_penetration)
    assert m.delta_deflection == pytest.approx(np.abs(paper_fwd - paper_rear)[impact].max(), abs=m.peak_penetration)
    # each half member's distribution, computed apart, matches its mirror
    for kind in ("fwd", "rear"):
        left, right = m.strain_distributions[f"{kind}_L"], m.strain_distributions[f"{kind}_R"]
        np.testing.assert_allclose(left[0], right[0], rtol=0.0, atol=1e-12)
        np.testing.assert_allclose(left[1], right[1], rtol=1e-5, atol=1e-9)

