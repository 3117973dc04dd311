"""Strain recovery at element edges (mjgear.simulation.metrics.edge_strains) on synthetic histories.

The moment fields below are piecewise linear in the arc length, the case the recovery is
built for (a beam between point loads), so the recovered edge strains must equal the
backbone strain at the exact moment to round-off (tolerance 1e-9 relative, interpolation
of a 401-sample table is exact on its own samples and linear between them).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mjgear.structure.hinge import HingeLaw
from mjgear.simulation.metrics import edge_strains
from mjgear.structure.section import TubeSection, moment_curvature
from mjgear.simulation.history import DropHistory

from histories import EDGES, STEP, one_member_history


def _history(al7075, moment_of_s, amplitudes, steps=(STEP,), loads=(0.0, 1.0)) -> tuple[DropHistory, HingeLaw, np.ndarray]:
    """A one-member history with hinges at element midpoints and moments M(s) · a(t);
    ``steps`` are declared steps of section, ``loads`` point loads (the ends: connected) [m]."""
    return one_member_history(al7075, moment_of_s, steps=steps, loads=loads, amplitudes=amplitudes)


def _strain_on_backbone(law: HingeLaw, hinge: int, moment: float) -> float:
    table = law.backbone_outer_strain()[hinge]
    return float(np.interp(moment, np.maximum.accumulate(law.moment_table[hinge]), table))


def test_backbone_strain_is_the_section_curve(al7075):
    # monotonic loading: the hinge table's strain is the moment–curvature curve's κ·D/2
    section = TubeSection(0.0762, 0.0635)
    curve = moment_curvature(section, al7075)
    law = HingeLaw.from_curves([curve], [0.1])
    np.testing.assert_allclose(law.backbone_outer_strain()[0], curve.curvature * curve.outer_radius, rtol=1e-9, atol=1e-15)


def test_linear_moment_at_a_sleeve_end_is_recovered_exactly(al7075):
    # cantilever clamped at s = 0 with a tip load: M(s) = F (1 − s); yields past the sleeve end
    bare = moment_curvature(TubeSection(0.0762, 0.0635), al7075)
    force = float(np.interp(0.015, bare.curvature * bare.outer_radius, bare.moment)) / (1.0 - STEP)  # 15,000 µε at the step
    history, law, s = _history(al7075, lambda x: force * (1.0 - x), np.array([0.0, 0.5, 1.0, 0.7]))
    edges = edge_strains(history)
    at_step = int(np.flatnonzero(np.isclose(edges.arc_length, STEP))[0])
    weak = int(np.flatnonzero(s > STEP)[0])
    assert edges.peak_moment[at_step] == pytest.approx(force * (1.0 - STEP), rel=1e-9)
    expected = _strain_on_backbone(law, weak, force * (1.0 - STEP))
    assert edges.strain[at_step] == pytest.approx(expected, rel=1e-9)
    # the sleeved side of the same edge strains less; the weaker side governs
    sleeved, bare_side = edges.side_strain[at_step]
    assert bare_side == pytest.approx(expected, rel=1e-9)
    assert sleeved < 0.8 * bare_side
    # the lumped hinge beside the step sees the moment half an element out: less strain
    assert _strain_on_backbone(law, weak, float(history.moment[:, weak].max())) < 0.9 * expected
    # member ends: one-sided extrapolation, exact for a linear field
    assert edges.peak_moment[np.isclose(edges.arc_length, 0.0)][0] == pytest.approx(force, rel=1e-9)
    assert edges.peak_moment[np.isclose(edges.arc_length, 1.0)][0] == pytest.approx(0.0, abs=1e-6 * force)


def test_kink_under_a_point_load_on_an_edge_is_recovered(al7075):
    # simply supported span with a point load at s = 0.45 (an element edge): M peaks there
    load_at = 0.45
    peak = 5.0e3
    field = lambda x: np.where(x <= load_at, peak * x / load_at, peak * (1.0 - x) / (1.0 - load_at))  # noqa: E731
    history, law, s = _history(al7075, field, np.array([1.0]), loads=(0.0, load_at, 1.0))
    edges = edge_strains(history)
    at_load = int(np.flatnonzero(np.isclose(edges.arc_length, load_at))[0])
    # interpolation alone would give less; the extrapolations from both sides meet at the peak
    assert edges.peak_moment[at_load] == pytest.approx(peak, rel=1e-9)
    assert history.moment.max() < peak
    # every other edge too (no line through two hinges may straddle the load)
    np.testing.assert_allclose(edges.peak_moment, field(edges.arc_length), rtol=1e-9, atol=1e-9 * peak)
    # undeclared, the load is missed: interpolation across the kink reads low there
    plain = edge_strains(_history(al7075, field, np.array([1.0]))[0])
    assert plain.peak_moment[at_load] < 0.97 * peak


@pytest.mark.parametrize("load_at", [0.2, 0.3])
def test_a_load_one_element_from_a_connected_end_is_recovered(al7075, load_at):
    # a load on the first or second interior edge: the end's extrapolation must not cross it
    # (0.2: one element from the end; 0.3: two)
    peak, end_moment = 6.0e3, 2.0e3
    field = lambda x: np.where(x <= load_at, end_moment + (peak - end_moment) * x / load_at,  # noqa: E731
                               peak * (1.0 - x) / (1.0 - load_at))
    history, law, s = _history(al7075, field, np.array([0.3, 1.0]), loads=(0.0, load_at, 1.0))
    edges = edge_strains(history)
    np.testing.assert_allclose(edges.peak_moment, field(edges.arc_length), rtol=1e-9, atol=1e-9 * peak)


def test_free_ends_are_left_out(al7075):
    # a member whose ends carry no connection (a skid's): no edge at either end
    history, law, s = _history(al7075, lambda x: 1.0e3 * np.sin(np.pi * x), np.array([1.0]), loads=())
    edges = edge_strains(history)
    assert edges.arc_length.min() == pytest.approx(EDGES[1]) and edges.arc_length.max() == pytest.approx(EDGES[-2])


def test_non_finite_moments_and_empty_rows_raise(al7075):
    history, law, s = _history(al7075, lambda x: 1.0e3 * (1.0 - x), np.array([1.0, 1.0]))
    with pytest.raises(ValueError, match="no sample"):
        edge_strains(history, np.zeros(2, dtype=bool))
    bad = history.moment.copy()
    bad[1, 2] = np.nan
    with pytest.raises(ValueError, match="not finite"):
        edge_strains(dataclasses.replace(history, moment=bad))


def test_no_edge_strain_exceeds_its_neighbours_in_a_uniform_member(al7075):
    # one section throughout (no step), a curved moment (distributed load) and no point
    # load inside: every interior edge lies between its hinges in moment, hence in
    # strain (no extrapolation invents a peak)
    history, law, s = _history(al7075, lambda x: 8.0e3 * np.sin(np.pi * x), np.array([1.0]))
    history = dataclasses.replace(history, backbone_moment=np.repeat(law.moment_table[-1:], s.size, axis=0),
                                  backbone_strain=np.repeat(law.backbone_outer_strain()[-1:], s.size, axis=0))
    edges = edge_strains(history)
    hinge_strain = np.array([_strain_on_backbone(law, s.size - 1, m) for m in history.moment[0]])
    interior = (edges.hinges >= 0).all(axis=1)
    below, above = hinge_strain[edges.hinges[interior, 0]], hinge_strain[edges.hinges[interior, 1]]
    assert np.all(edges.strain[interior] <= np.maximum(below, above) * (1 + 1e-9))
    assert np.all(edges.strain[interior] >= np.minimum(below, above) * (1 - 1e-9))


def test_a_section_change_that_is_not_a_step_is_interpolated(al7075):
    # the same two sections, but the change at 0.35 m declared continuous (a taper): the
    # edge's strain lies between the two sides' backbone strains, at the edge's position
    history, law, s = _history(al7075, lambda x: 3.0e4 * (1.0 - x), np.array([1.0]), steps=())
    edges = edge_strains(history)
    e = int(np.flatnonzero(np.isclose(edges.arc_length, STEP))[0])
    below, above = edges.hinges[e]
    moment = edges.peak_moment[e]
    w = (STEP - s[below]) / (s[above] - s[below])
    expected = (1 - w) * _strain_on_backbone(law, below, moment) + w * _strain_on_backbone(law, above, moment)
    assert edges.strain[e] == pytest.approx(expected, rel=1e-9)
    assert edges.side_strain[e, 0] == edges.side_strain[e, 1]
    assert _strain_on_backbone(law, below, moment) < edges.strain[e] < _strain_on_backbone(law, above, moment)
