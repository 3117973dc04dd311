"""Drop metrics: the behaviour that mutation testing (issue #11, docs/mutation-testing.md)
found untested in :mod:`mjgear.simulation.metrics`.

- :class:`~mjgear.simulation.metrics.DropMetrics` plain-data round trip;
- :func:`~mjgear.simulation.metrics.edge_strains` on synthetic one-member histories whose moment is
  piecewise linear in the arc length with kinks only at declared point loads (a straight
  beam between point loads): there the documented recovery is exact, so the expected
  edge moments are the field's own values (1e-9 relative: a few round-off steps of the
  line through two hinges);
- :func:`~mjgear.simulation.metrics.compute_metrics`' strain distributions (two points at a step of
  section, lower side first), the residual window, the efficiency's peak force and the
  energy error of small inputs;
- :func:`~mjgear.simulation.metrics.cfc_filter`'s padding and its short-signal rule.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from mjgear.structure.hinge import HingeLaw
from mjgear.simulation.metrics import (
    DropMetrics,
    _member_edge_moments,
    _on,
    cfc_filter,
    compute_metrics,
    edge_strains,
    failure_strain_ratio,
    filtered_ground_force,
    landing_failure,
    member_title,
)
from mjgear.structure.section import TubeSection
from mjgear.simulation.history import DropHistory, ENERGY_TERMS, RESIDUAL_WINDOW, unloading_window_mean
from histories import BARE, DT, EDGES, STEP, T_IMPACT_END, WEIGHT, _time, synthetic_history
from histories import BELLY_HEIGHT as BELLY
from histories import CORNER_HEIGHT as CORNER
from histories import one_member_history as _member

def _field(knots: dict[float, float]):
    """M(s) [N·m]: piecewise linear through ``{s: M}``."""
    x, y = np.array(list(knots)), np.array(list(knots.values()))
    return lambda s: np.interp(s, x, y)


def _on_backbone(law: HingeLaw, hinge: int, moment: float) -> float:
    """Outer-fibre strain of ``hinge`` (by position) at ``moment`` on its backbone [-]."""
    return float(np.interp(moment, np.maximum.accumulate(law.moment_table[hinge]), law.backbone_outer_strain()[hinge]))


def _merge(*histories: DropHistory) -> DropHistory:
    """Several one-member histories (same samples) as one: hinges, steps and loads joined."""
    per_sample = {"moment": 1, "strain": 1}
    names = ("moment", "strain", "hinge_member", "hinge_arc_length", "hinge_length", "section_step_member",
             "section_step_arc_length", "load_point_member", "load_point_arc_length", "backbone_moment",
             "backbone_strain")
    fields = {n: np.concatenate([getattr(h, n) for h in histories], axis=per_sample.get(n, 0)) for n in names}
    return dataclasses.replace(histories[0], **fields)


def _first_samples(history: DropHistory, n: int) -> DropHistory:
    """``history`` cut to its first ``n`` samples."""
    return dataclasses.replace(history.first_samples(n), n_steps=n)


# ================================================================ DropMetrics plain data


def _drop_metrics() -> DropMetrics:
    """Every scalar a different value (two of them not finite), arrays of unequal lengths."""
    scalars = {name: 0.5 + k for k, name in enumerate(DropMetrics.SCALARS)}
    scalars["margin_of_safety"] = math.nan
    scalars["residual_deflection_rear"] = math.inf
    return DropMetrics(**scalars, strain_fwd=np.array([1e-3, 2.5e-3, 4e-3]), strain_rear=np.array([7e-3, 6e-3]),
                       strain_fwd_arc_length=np.array([0.0, 0.1, 0.3]), strain_rear_arc_length=np.array([0.05, 0.2]),
                       governing_member="rear_R", strain_distributions=DISTRIBUTIONS)


# the four half members' distributions, of unequal lengths (arc length [m], strain [-])
DISTRIBUTIONS = {"fwd_L": (np.array([0.0, 0.1, 0.3]), np.array([1e-3, 2.5e-3, 4e-3])),
                 "fwd_R": (np.array([0.0, 0.3]), np.array([1e-3, 3e-3])),
                 "rear_L": (np.array([0.05]), np.array([5e-3])),
                 "rear_R": (np.array([0.05, 0.2]), np.array([7e-3, 6e-3]))}
DISTRIBUTIONS_DATA = {member: {"arc_length": s.tolist(), "strain": e.tolist()} for member, (s, e) in DISTRIBUTIONS.items()}


def test_to_dict_is_plain_data_with_a_schema_version():
    data = _drop_metrics().to_dict()
    expected = {"schema_version": 3}
    expected.update({name: 0.5 + k for k, name in enumerate(DropMetrics.SCALARS)})
    expected["margin_of_safety"] = None  # not finite → None (JSON has no NaN / inf)
    expected["residual_deflection_rear"] = None
    expected.update(strain_fwd=[1e-3, 2.5e-3, 4e-3], strain_rear=[7e-3, 6e-3],
                    strain_fwd_arc_length=[0.0, 0.1, 0.3], strain_rear_arc_length=[0.05, 0.2],
                    governing_member="rear_R", strain_distributions=DISTRIBUTIONS_DATA, failure="", failure_time=None)
    assert data == expected
    # schema_version first, then SCALARS' order, the arrays, the governing member, the four
    # distributions, the landing's failure
    assert list(data) == list(expected)
    # plain Python floats (json and sqlite take no numpy scalars)
    for name in DropMetrics.SCALARS:
        assert data[name] is None or type(data[name]) is float, name
    for name in ("strain_fwd", "strain_rear", "strain_fwd_arc_length", "strain_rear_arc_length"):
        assert type(data[name]) is list and all(type(v) is float for v in data[name]), name


def test_from_dict_inverts_to_dict():
    original = _drop_metrics()
    back = DropMetrics.from_dict(original.to_dict())
    for name in DropMetrics.SCALARS:
        a, b = getattr(original, name), getattr(back, name)
        assert type(b) is float, name
        if math.isfinite(a):
            assert b == a, name  # floats pass through unchanged
        else:
            assert math.isnan(b), name  # None comes back as nan
    for name in ("strain_fwd", "strain_rear", "strain_fwd_arc_length", "strain_rear_arc_length"):
        value = getattr(back, name)
        assert value.dtype == np.float64, name
        np.testing.assert_array_equal(value, getattr(original, name))
    assert back.governing_member == "rear_R"
    assert set(back.strain_distributions) == set(DISTRIBUTIONS)
    for member, (s, e) in DISTRIBUTIONS.items():
        np.testing.assert_array_equal(back.strain_distributions[member][0], s)
        np.testing.assert_array_equal(back.strain_distributions[member][1], e)


def test_from_dict_takes_integers_and_no_schema_version():
    # JSON integers (a hand-written record) come back as floats; schema_version is optional
    data = {name: k for k, name in enumerate(DropMetrics.SCALARS)}
    data.update(strain_fwd=[0, 1], strain_rear=[], strain_fwd_arc_length=[0, 2], strain_rear_arc_length=[],
                governing_member="fwd_L", strain_distributions=DISTRIBUTIONS_DATA)
    back = DropMetrics.from_dict(data)
    assert all(type(getattr(back, n)) is float and getattr(back, n) == k for k, n in enumerate(DropMetrics.SCALARS))
    for name in ("strain_fwd", "strain_rear", "strain_fwd_arc_length", "strain_rear_arc_length"):
        assert getattr(back, name).dtype == np.float64, name
    np.testing.assert_array_equal(back.strain_fwd_arc_length, [0.0, 2.0])


def test_from_dict_reads_a_record_without_failure_as_a_landing_that_held():
    data = _drop_metrics().to_dict()
    del data["failure"], data["failure_time"]
    back = DropMetrics.from_dict(data)
    assert back.failure == "" and not back.failed and math.isnan(back.failure_time)


def test_from_dict_refuses_an_older_schema_naming_what_it_lacks():
    # schema 2 had neither corners nor the four half members: its deflections were heights
    # lost, not compressions, so they are not read as today's
    data = _drop_metrics().to_dict()
    for name in ("governing_member", "strain_distributions", "deflection_fwd_left"):
        del data[name]
    data["schema_version"] = 2
    with pytest.raises(ValueError, match=re.escape("metric keys ['deflection_fwd_left', 'governing_member', "
                                                   "'strain_distributions'] are missing")):
        DropMetrics.from_dict(data)


def test_from_dict_rejects_unknown_keys_naming_them_and_the_valid_ones():
    data = _drop_metrics().to_dict()
    data["zeta"] = 1.0
    data["alpha"] = 2.0
    valid = sorted([*DropMetrics.SCALARS, "strain_fwd", "strain_rear", "strain_fwd_arc_length",
                    "strain_rear_arc_length", "schema_version", "failure", "failure_time", "governing_member",
                    "strain_distributions", "derived"])
    message = f"unknown metric keys ['alpha', 'zeta']; valid keys are {valid}."
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        DropMetrics.from_dict(data)


# ================================================================ edge moments


def test_edge_moments_list_has_one_entry_per_edge():
    # N hinges, N + 1 edges (the docstring), None at free ends
    s = 0.5 * (EDGES[:-1] + EDGES[1:])
    moment = np.outer([1.0], 1.0e3 * (1.0 - s))
    out = _member_edge_moments(moment, s, EDGES, [False] * EDGES.size, False)
    assert len(out) == s.size + 1
    assert out[0] is None and out[-1] is None


# concave fields (a peak at every interior load point): kinks only at the loads
ADJACENT_LOADS = {
    (0.3, 0.35): _field({0.0: 2.0e3, 0.3: 5.0e3, 0.35: 5.2e3, 1.0: 1.0e3}),
    (0.4, 0.45): _field({0.0: 2.0e3, 0.4: 5.0e3, 0.45: 5.2e3, 1.0: 1.0e3}),
}


@pytest.mark.parametrize("inner", list(ADJACENT_LOADS))
def test_loads_on_neighbouring_edges_are_recovered(al7075, inner):
    # two loads one element apart: at each, the extrapolation from the side of the other
    # load would cross it and is not used; the one from the free side meets the peak
    field = ADJACENT_LOADS[inner]
    history, law, s = _member(al7075, field, loads=(0.0, *inner, 1.0), amplitudes=(0.4, 1.0))
    edges = edge_strains(history)
    np.testing.assert_allclose(edges.arc_length, EDGES, rtol=0.0, atol=1e-15)  # connected ends included (s ± l/2: round-off)
    # exact for this field (module docstring): 1e-9 relative covers the round-off of a line
    np.testing.assert_allclose(edges.peak_moment, field(EDGES), rtol=1e-9, atol=0.0)
    # the hinges alone (and interpolation between them) read lower at both loads
    for x in inner:
        assert float(np.interp(x, s, history.moment[-1])) < 0.995 * float(field(x))


def test_a_load_one_element_from_the_far_end_is_recovered(al7075):
    # the mirror image of tests/test_metrics.py's load at 0.2: the end at 1.0 takes the line
    # through its hinge and the load edge's moment, not the line across the load
    field = _field({0.0: 1.0e3, 0.6: 6.0e3, 1.0: 2.0e3})
    history, law, s = _member(al7075, field, loads=(0.0, 0.6, 1.0))
    edges = edge_strains(history)
    np.testing.assert_allclose(edges.arc_length, EDGES, rtol=0.0, atol=1e-15)  # s ± l/2: round-off
    np.testing.assert_allclose(edges.peak_moment, field(EDGES), rtol=1e-9, atol=0.0)  # exact: round-off of a line


def test_loads_next_to_free_ends_are_recovered(al7075):
    # a skid-like member: free ends (M = 0 there, no edge strain), loads one element in
    field = _field({0.0: 0.0, 0.2: 3.0e3, 0.6: 4.0e3, 1.0: 0.0})
    history, law, s = _member(al7075, field, loads=(0.2, 0.6))
    edges = edge_strains(history)
    np.testing.assert_allclose(edges.arc_length, EDGES[1:-1], rtol=0.0, atol=1e-15)  # s ± l/2: round-off
    np.testing.assert_allclose(edges.peak_moment, field(EDGES[1:-1]), rtol=1e-9, atol=0.0)  # exact: round-off of a line


def test_a_load_between_two_loaded_edges_takes_the_interpolation(al7075):
    # loads at 0.3, 0.35 and 0.4: at 0.35 either extrapolation would cross a load, so the
    # edge keeps the interpolation between its two hinges (an underestimate at a kink)
    field = _field({0.0: 2.0e3, 0.3: 5.0e3, 0.35: 5.5e3, 0.4: 5.2e3, 1.0: 1.0e3})
    history, law, s = _member(al7075, field, loads=(0.0, 0.3, 0.35, 0.4, 1.0))
    edges = edge_strains(history)
    at = int(np.flatnonzero(np.isclose(edges.arc_length, 0.35, rtol=0.0, atol=1e-12))[0])  # edges 5 cm apart
    # the hinges at 0.325 and 0.375 are equidistant: the mean of their moments
    expected = 0.5 * float(field(0.325) + field(0.375))
    assert edges.peak_moment[at] == pytest.approx(expected, rel=1e-9)  # round-off of two lines
    assert expected < float(field(0.35))
    # the two loads beside it have a free side each: exact there (round-off of a line)
    for x in (0.3, 0.4):
        assert edges.peak_moment[np.isclose(edges.arc_length, x, rtol=0.0, atol=1e-12)][0] == pytest.approx(float(field(x)), rel=1e-9)


def test_a_one_element_connected_member_takes_its_hinge_moment_at_both_ends(al7075):
    # one hinge: no line through two, both connected ends read the hinge's moment
    history, law, s = _member(al7075, lambda x: np.full_like(x, 3.0e3), edges=[0.0, 0.5], loads=(0.0, 0.5),
                              amplitudes=(0.5, 1.0, 0.8))
    edges = edge_strains(history)
    np.testing.assert_allclose(edges.arc_length, [0.0, 0.5], rtol=0.0, atol=1e-15)  # round-off
    np.testing.assert_allclose(edges.peak_moment, [3.0e3, 3.0e3], rtol=1e-12, atol=0.0)  # a copy: exact
    np.testing.assert_array_equal(edges.hinges, [[-1, 0], [0, -1]])


def test_a_free_end_is_left_out_when_only_the_other_end_is_loaded(al7075):
    # a load at s = 0 only: the end at 1.0 carries no connection, so it gets no edge strain
    history, law, s = _member(al7075, lambda x: 2.0e3 * (1.0 - x), loads=(0.0,))
    edges = edge_strains(history)
    assert not np.isclose(edges.arc_length, 1.0).any()
    for x in EDGES[1:-1]:  # every interior edge is there
        assert np.isclose(edges.arc_length, x, rtol=0.0, atol=1e-12).any()  # s ± l/2 is off by round-off only


def test_on_means_within_one_nanometre():
    # a load point within (strictly) 1e-9 m of an edge is on it, on the same member only;
    # 1e-9 itself is representable exactly as the distance from 0
    points = {("fwd_L", 0.0), ("rear_L", 0.5)}
    assert _on(points, "fwd_L", 0.5e-9)
    assert not _on(points, "fwd_L", 1e-9)
    assert not _on(points, "fwd_L", 0.5)
    assert _on(points, "rear_L", 0.5)


# ====================================================== edge strains: sides and tapers


def test_a_taper_stored_out_of_order_interpolates_every_interior_edge(al7075):
    # every hinge a different wall (a taper, no declared step), the hinges stored out of
    # order (stored index 0 is the fourth along the member): each edge names the hinges
    # below and above it by stored index (−1 beyond an end), and interior edges take the
    # interpolation of the two hinges' backbone strains to the edge's position
    walls = {x: 0.0635 + 0.002 * k for k, x in enumerate(0.5 * (EDGES[:-1] + EDGES[1:]))}
    permutation = np.array([3, 0, 6, 1, 5, 2, 4])  # stored hinge k is at position permutation[k]
    field = lambda x: 1.0e4 * (1.1 - x)  # noqa: E731 — linear: exact at every edge
    history, law, s = _member(al7075, field, sections=lambda x: TubeSection(0.0762, walls[x]),
                              permutation=permutation)
    edges = edge_strains(history)
    stored = np.argsort(permutation)  # stored index of the hinge at each position
    expected_hinges = [(-1 if i == 0 else stored[i - 1], -1 if i == s.size else stored[i]) for i in range(EDGES.size)]
    np.testing.assert_array_equal(edges.hinges, expected_hinges)
    np.testing.assert_array_equal(edges.member, ["fwd_L"] * EDGES.size)
    np.testing.assert_allclose(edges.peak_moment, field(EDGES), rtol=1e-9, atol=0.0)  # exact: round-off of a line
    for i, x in enumerate(EDGES):
        m = float(field(x))
        if i == 0:
            expected = [math.nan, _on_backbone(law, 0, m)]
        elif i == s.size:
            expected = [_on_backbone(law, s.size - 1, m), math.nan]
        else:
            w = (x - s[i - 1]) / (s[i] - s[i - 1])
            expected = [(1 - w) * _on_backbone(law, i - 1, m) + w * _on_backbone(law, i, m)] * 2
        # interpolation in a 801-point table at the same moment: round-off only
        np.testing.assert_allclose(edges.side_strain[i], expected, rtol=1e-9, atol=0.0)
    # the sections do differ: the wall grows along the member, the strain falls
    assert edges.side_strain[1, 0] != pytest.approx(_on_backbone(law, 0, float(field(EDGES[1]))), rel=1e-3)


def test_a_member_without_edges_gives_empty_typed_arrays(al7075):
    # one element with free ends: no interior edge and no connected end
    history, law, s = _member(al7075, lambda x: np.full_like(x, 1.0e3), edges=[0.0, 0.4], loads=(),
                              amplitudes=(0.5, 1.0))
    edges = edge_strains(history)
    assert edges.member.shape == (0,) and edges.member.dtype.kind == "U"
    assert edges.hinges.shape == (0, 2) and edges.hinges.dtype == np.intp
    assert edges.arc_length.shape == (0,) and edges.peak_moment.shape == (0,)
    assert edges.side_strain.shape == (0, 2)
    assert edges.strain.shape == (0,) and edges.strain.dtype == np.float64
    # compute_metrics then takes max_strain from the hinges alone
    metrics = compute_metrics(history)
    assert metrics.max_strain == pytest.approx(_on_backbone(law, 0, 1.0e3), rel=1e-12)  # the same interpolation
    assert metrics.max_strain == float(history.strain.max())


def test_edge_strain_errors_have_their_whole_message(al7075):
    history, law, s = _member(al7075, lambda x: 1.0e3 * (1.0 - x), amplitudes=(1.0, 1.0))
    with pytest.raises(ValueError, match=r"^rows selects no sample of the history; edge strains need at least one\.$"):
        edge_strains(history, np.zeros(2, dtype=bool))
    bad = history.moment.copy()
    bad[1, 2] = np.inf
    with pytest.raises(ValueError, match=r"^the history's hinge moments are not finite: no edge strains can be recovered\.$"):
        edge_strains(dataclasses.replace(history, moment=bad))


# =================================================== compute_metrics' strain distribution


def _two_member_gear(al7075, fwd_sections=None, fwd_steps=(STEP,)):
    """fwd_L with a sleeve up to 0.35 m (a declared step) and rear_L bare, both with a
    linear moment (largest at the centre, s = 0) and connected ends; an unloading phase
    at 1.5 times the impact's moments, which the impact's metrics must not see."""
    fwd_field = lambda x: 1.0e4 * (1.3 - x)  # noqa: E731
    rear_field = lambda x: 0.8e4 * (1.3 - x)  # noqa: E731
    fwd, fwd_law, s = _member(al7075, fwd_field, steps=fwd_steps, sections=fwd_sections, amplitudes=(0.3, 1.0, 0.6),
                              unloading=(1.5, 1.5))
    rear, rear_law, _ = _member(al7075, rear_field, sections=lambda x: BARE, amplitudes=(0.3, 1.0, 0.6),
                                unloading=(1.5, 1.5), name="rear_L")
    return _merge(fwd, rear), (fwd_field, fwd_law), (rear_field, rear_law), s


def test_strain_distribution_has_both_sides_of_a_step_lower_side_first(al7075):
    history, (fwd_field, fwd_law), (rear_field, rear_law), s = _two_member_gear(al7075)
    metrics = compute_metrics(history)
    for member, field, law, two_sided in (("fwd", fwd_field, fwd_law, True), ("rear", rear_field, rear_law, False)):
        positions, values = [], []
        for j, x in enumerate(s):  # hinges: their own strain at the impact's peak (amplitude 1)
            positions.append(x)
            values.append(_on_backbone(law, j, float(field(x))))
        for i, x in enumerate(EDGES):  # edges: below side (hinge i − 1), then above side (hinge i)
            m = float(field(x))
            below = _on_backbone(law, i - 1, m) if i > 0 else None
            above = _on_backbone(law, i, m) if i < s.size else None
            if two_sided and x == STEP:
                positions += [x, x]
                values += [below, above]
            else:
                positions.append(x)
                values.append(above if below is None else below if above is None else max(below, above))
        order = np.argsort(positions, kind="stable")
        got_s = getattr(metrics, f"strain_{member}_arc_length")
        got_e = getattr(metrics, f"strain_{member}")
        np.testing.assert_allclose(got_s, np.array(positions)[order], rtol=0.0, atol=1e-15)  # s ± l/2: round-off
        # table interpolation at the same moments: round-off only
        np.testing.assert_allclose(got_e, np.array(values)[order], rtol=1e-9, atol=0.0)
    # at the step the distribution jumps up: sleeved side, then the bare side
    at = np.flatnonzero(metrics.strain_fwd_arc_length == STEP)
    assert at.size == 2 and metrics.strain_fwd[at[1]] > 1.25 * metrics.strain_fwd[at[0]]
    # the largest strain is at an edge (the centre, s = 0, of the larger moment, or the step),
    # above every hinge's, and the impact's (the unloading's 1.5 times more is not seen)
    expected_max = max(metrics.strain_fwd.max(), metrics.strain_rear.max())
    assert metrics.max_strain == expected_max
    assert metrics.max_strain > 1.01 * float(history.strain[history.phase == 0].max())
    # no dampers: no damper force
    assert metrics.max_damper_force == 0.0


def test_a_step_between_nearly_equal_sections_still_gives_two_points(al7075):
    # the two sides' strains differ by about 1e-7 relative: still two points (only sides
    # equal to 1e-9 relative, i.e. one section, merge)
    near = TubeSection(0.0762, 0.0635 * (1.0 + 1e-7))
    history, *_ = _two_member_gear(al7075, fwd_sections=lambda x: BARE if x < STEP else near)
    sides = edge_strains(history).side_strain[3]
    assert 1e-9 < sides[1] / sides[0] - 1.0 < 1e-6  # the premise
    metrics = compute_metrics(history)
    at = np.flatnonzero(metrics.strain_fwd_arc_length == STEP)
    assert at.size == 2
    np.testing.assert_array_equal(metrics.strain_fwd[at], sides)


# ================================================== compute_metrics: windows and scales


def test_residual_window_off_the_sample_grid():
    # a record sampled every 0.35 ms: t_end − RESIDUAL_WINDOW falls between samples
    # (0.03 / 0.00035 = 85.7), so the window holds the last 86 samples; the attachments sit
    # at the residual there and 20 mm lower just before
    dt = 3.5e-4
    n = 1000
    time = np.arange(n) * dt
    phase = (time > 0.1).astype(np.int8)
    base = np.array([0.55, 0.56, 0.50, 0.51])
    residual = np.array([0.003, 0.002, 0.006, 0.004])
    window = time >= time[-1] - RESIDUAL_WINDOW
    assert window.sum() == 86 and (time[-1] - RESIDUAL_WINDOW - time[-87]) / dt > 0.2  # the premise
    above = np.tile(base, (n, 1))
    above[phase == 1] = base - 0.02
    above[window] = base - residual
    settled = unloading_window_mean(time, phase, above)
    history = dataclasses.replace(_first_samples(synthetic_history(), n), time=time, phase=phase,
                                  corner_height=above, settled_corner_height=settled)
    metrics = compute_metrics(history)
    # a mean of 86 equal numbers: round-off, 1e-12 m
    np.testing.assert_allclose(metrics.residual_deflection_fwd, 0.003, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(metrics.residual_deflection_rear, 0.006, rtol=0.0, atol=1e-12)


def test_efficiency_takes_the_peak_force_of_the_compression_stroke_only():
    # force rising linearly through the bottom (0.05 s) and beyond; stroke linear in time
    # (up 0.05 s, then back): F is linear in the stroke up to the bottom, the trapezoid rule
    # exact, η = ∫F ds / (F(bottom) · S) = ½. A peak force taken one sample past the
    # bottom would give ½ · 250/251 (0.4 % less). The filter keeps a ramp (zero phase,
    # odd padding); its transients from the start (decayed by exp(−27) at the bottom) and
    # the lift-off at 0.1 s leave a little (measured 1.6e-7 in η; tolerance 1e-6, well
    # below the 2e-3 of the wrong peak force).
    t = _time()
    t_bottom = 0.05
    stroke = np.where(t <= t_bottom, t, np.maximum(2 * t_bottom - t, 0.0)) * 1.0  # 1 m/s
    force = np.where(t <= T_IMPACT_END, 1.0e6 * t, 0.0)
    metrics = compute_metrics(synthetic_history(ground_force=force, cg_height=1.2 - stroke))
    np.testing.assert_allclose(metrics.efficiency, 0.5, rtol=0.0, atol=1e-6)


def test_energy_error_is_relative_to_the_input_or_the_weights_work_over_a_millimetre():
    # a 0.01 J imbalance: against a 100 J input 1e-4; against a 0.5 J input (a touchdown with
    # next to no energy) not 2 % but against the weight's work over ENERGY_FLOOR_HEIGHT (1 mm)
    from mjgear.simulation.history import ENERGY_FLOOR_HEIGHT

    n = _time().size
    for level, scale in ((100.0, 100.0), (0.5, WEIGHT * ENERGY_FLOOR_HEIGHT)):
        e_input = np.full(n, level)
        terms = {name: e_input / len(ENERGY_TERMS) for name in ENERGY_TERMS}
        terms["kinetic"] = terms["kinetic"] - 0.01
        metrics = compute_metrics(synthetic_history(energy={"input": e_input, **terms}))
        # a sum of seven terms: round-off, 1e-12 relative
        np.testing.assert_allclose(metrics.energy_error, 0.01 / scale, rtol=1e-9, atol=0.0)


def test_filtered_ground_force_depends_on_the_sample_interval_not_the_start_time():
    # a record whose clock starts at 1 s filters as one starting at 0 (the interval is
    # t[1] − t[0]); a 100 Hz sine comes out at 1/√2 (CFC 60's corner), not as if sampled at 2 s
    t = _time()
    force = np.sin(2.0 * math.pi * 100.0 * t)
    history = synthetic_history(ground_force=force)
    shifted = dataclasses.replace(history, time=t + 1.0)
    # the same interval gives the same arithmetic: 1e-12 of the unit sine is round-off
    np.testing.assert_allclose(filtered_ground_force(shifted), cfc_filter(force, DT), rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(filtered_ground_force(shifted), filtered_ground_force(history), rtol=0.0, atol=1e-12)
    middle = (t > 0.05) & (t < 0.17)
    # J211's tolerance of the corner amplitude (as tests/test_metrics_known.py): ±0.005;
    # the sampled crest (50 samples a period, none on the crest) is 0.1 % low
    assert abs(np.abs(filtered_ground_force(shifted)[middle]).max() - 1.0 / math.sqrt(2.0)) < 0.005


# ========================================================================= CFC filter


def test_cfc_filter_keeps_a_ramp_to_its_ends():
    # zero phase and odd padding: a straight line comes out straight, ends included. What
    # is left is the start-up transient of the padded record (60 samples, 12 ms, after
    # the forward pass's initial state for a constant): measured 0.011 of the ramp's rise
    # per sample, at the ends; tolerance 0.05. Without the padding (or with even or
    # constant padding) the ends are off by 2 to 9 times the rise per sample.
    t = np.arange(1001) * DT
    ramp = 3.0 + 2.0e3 * t  # a constant offset and a slope
    filtered = cfc_filter(ramp, DT)
    slope_step = 2.0e3 * DT  # the ramp's rise per sample
    np.testing.assert_allclose(filtered, ramp, rtol=0.0, atol=0.05 * slope_step)


def test_cfc_filter_of_short_records():
    # fewer than 10 samples: returned unfiltered, as a float copy
    short = [0, 0, 0, 1, 0, 0, 0, 0, 0]
    out = cfc_filter(short, DT)
    assert out.dtype == np.float64
    np.testing.assert_array_equal(out, short)
    x = np.array(short, dtype=float)
    out = cfc_filter(x, DT)
    assert out is not x
    # 10 samples: filtered (a one-sample spike at 5 kHz is mostly above 100 Hz), with the
    # padding the record allows (9 samples)
    ten = np.array([0, 0, 0, 0, 1, 0, 0, 0, 0, 0], dtype=float)
    filtered = cfc_filter(ten, DT)
    assert filtered.shape == (10,) and filtered[4] < 0.5
    # 30 samples: still filtered (the padding is cut to the record)
    thirty = np.zeros(30)
    thirty[15] = 1.0
    assert cfc_filter(thirty, DT)[15] < 0.5


def _j211_reference(x: np.ndarray, dt: float, pad: int) -> np.ndarray:
    """SAE J211-1 Appendix C's CFC 60 by hand: its published coefficients, the record
    extended at each end by ``pad`` samples of odd reflection (2 x_0 − x_k), the 2-pole
    filter run forward from the steady state of the first padded sample, then backward
    from the steady state of the last output, the padding cut off."""
    from scipy.signal import lfilter, lfilter_zi

    wd = 2.0 * math.pi * 60.0 * 2.0775
    wa = math.tan(wd * dt / 2.0)
    a0 = wa**2 / (1.0 + math.sqrt(2.0) * wa + wa**2)
    a = [1.0, 2.0 * (wa**2 - 1.0) / (1.0 + math.sqrt(2.0) * wa + wa**2),
         (1.0 - math.sqrt(2.0) * wa + wa**2) / (1.0 + math.sqrt(2.0) * wa + wa**2)]
    b = [a0, 2.0 * a0, a0]
    ext = np.concatenate([2.0 * x[0] - x[pad:0:-1], x, 2.0 * x[-1] - x[-2:-pad - 2:-1]])
    zi = lfilter_zi(b, a)
    forward = lfilter(b, a, ext, zi=zi * ext[0])[0]
    backward = lfilter(b, a, forward[::-1], zi=zi * forward[-1])[0][::-1]
    return backward[pad:-pad]


@pytest.mark.parametrize("n, pad", [(1001, 60), (61, 60), (40, 39), (12, 11)])
def test_cfc_filter_is_j211_with_60_samples_of_odd_padding(n, pad):
    # the ground-load metrics of archived drops (keyed by METRICS_VERSION) depend on the
    # padding near the record's ends, so it is pinned: 60 samples (12 ms at 5 kHz, 6.6
    # decay times of the filter), or all the record allows (n − 1) when shorter. A load
    # pulse that starts at the record's first sample shows the padding most.
    t = np.arange(n) * DT
    x = 1.0e4 * np.exp(-0.5 * ((t - 0.3 * t[-1]) / (0.2 * t[-1] + DT)) ** 2) + 2.0e3 * np.sin(2.0 * math.pi * 300.0 * t)
    # the operations of scipy's filtfilt, written out: measured identical; tolerance 1e-5 N,
    # 1e-9 of the 1e4 N pulse (one sample more or less of padding moves the output by
    # 0.37 N or more, measured for these four records)
    np.testing.assert_allclose(cfc_filter(x, DT), _j211_reference(x, DT, pad), rtol=0.0, atol=1e-5)


# --------------------------------------------------------------------------- a drop's own record
@pytest.fixture(scope="module")
def failed_drop_history():
    """The prototype at 4 m/s without lift: an element edge of the rear tube reaches its
    failure strain at 86 ms (a real record: hinges, edges and their own sections)."""
    import mjgear
    from mjgear.simulation.cases import DropCase

    return mjgear.drop(mjgear.GearDesign(), DropCase(sink_speed=4.0, lift_ratio=0.0, unload=False)).history


def _reader_of(h: DropHistory, yield_fraction: float = 0.5):
    from mjgear.gear.edge_sections import EdgeBackbones
    from mjgear.simulation.metrics import StrainReader

    edges = EdgeBackbones(member=h.edge_member, arc_length=h.edge_arc_length, moment=h.edge_backbone_moment,
                          strain=h.edge_backbone_strain)
    failure = h.backbone_strain[:, -1]
    return StrainReader(hinge_member=h.hinge_member, hinge_arc_length=h.hinge_arc_length, hinge_length=h.hinge_length,
                        steps=zip(h.section_step_member, h.section_step_arc_length),
                        loads=zip(h.load_point_member, h.load_point_arc_length), backbone_moment=h.backbone_moment,
                        backbone_strain=h.backbone_strain, edges=edges, yield_strain=yield_fraction * failure,
                        failure_strain=failure)


def test_the_strain_reader_reads_a_state_as_the_drop_reads_its_record(failed_drop_history):
    """Pushovers and member drops read their states with a StrainReader; a drop reads its record
    with edge_strains. Given the drop's own hinges, edges and sections, both read the same
    numbers (to the bit): the peak over the impact's first 300 samples, and one state's largest
    strain with its ratios to the yield (here half the failure strain) and failure strains."""
    h = failed_drop_history
    reader = _reader_of(h)
    rows = np.arange(h.time.size) < 300
    mine, theirs = reader.edges(h.moment[rows]), edge_strains(h, rows)
    for name in ("member", "arc_length", "hinges", "peak_moment", "side_strain", "strain"):
        np.testing.assert_array_equal(getattr(mine, name), getattr(theirs, name), err_msg=name)
    i = 250
    largest, to_yield, to_failure = reader.read(h.moment[i], h.strain[i])
    one = np.arange(h.time.size) == i
    at_i = edge_strains(h, one)
    assert largest == max(float(h.strain[i].max()), float(np.nanmax(at_i.side_strain)))
    assert to_failure == pytest.approx(failure_strain_ratio(h, one), rel=1e-12)
    assert to_yield == pytest.approx(2.0 * to_failure, rel=1e-12)
    assert 0.1 < to_failure < 1.0  # a strained state, short of failure, at 50 ms


def test_a_failure_at_an_element_edge_is_found_at_its_first_sample(failed_drop_history):
    """The landing fails at the first sample whose edges reach the failure strain (bisection
    over the record): the ratio is 1 up to that sample and below 1 before it; the message
    names the member and the edge, where the ratio is largest then."""
    h = failed_drop_history
    why, when = landing_failure(h, belly_ground=False)
    i = int(np.flatnonzero(h.time == when)[0])
    upto, before = np.arange(h.time.size) <= i, np.arange(h.time.size) < i
    assert failure_strain_ratio(h, upto) >= 1.0 - 1e-12 > failure_strain_ratio(h, before)
    edges = edge_strains(h, upto)
    failure = h.backbone_strain[:, -1]
    ratio = np.fmax(edges.side_strain[:, 0] / np.where(edges.hinges[:, 0] >= 0, failure[edges.hinges[:, 0]], np.nan),
                    edges.side_strain[:, 1] / np.where(edges.hinges[:, 1] >= 0, failure[edges.hinges[:, 1]], np.nan))
    j = int(np.nanargmax(ratio))
    assert why == (f"the {member_title(str(edges.member[j]))} passes its failure strain at the element edge at arc "
                   f"length {edges.arc_length[j]:.3f} m at t = {when:.4f} s")
    assert why.startswith("the left rear cross member") and 0.08 < when < 0.09


def test_member_titles_and_the_failure_headline_in_words():
    from mjgear.simulation.metrics import failure_headline

    assert [member_title(m) for m in ("fwd_L", "fwd_R", "rear_L", "rear_R", "skid_L", "skid_R", "fwd", "nose_L", "x")] == [
        "left forward cross member", "right forward cross member", "left rear cross member", "right rear cross member",
        "left skid", "right skid", "forward cross member", "left nose", "x"]
    metrics = compute_metrics(synthetic_history())
    assert failure_headline(metrics) == ""
    failed = dataclasses.replace(metrics, failure="the left skid passes its failure strain at t = 0.0123 s",
                                 failure_time=0.0123)
    assert failure_headline(failed) == ("LANDING FAILED at t = 12.3 ms: the left skid passes its failure strain; "
                                        "values up to the failure")


def test_registered_metrics_are_computed_and_a_failing_one_is_nan_with_a_warning():
    """The registry's evaluation (tests/test_extension_points.py runs it through drops): each
    registered metric's value in ``derived`` and by ``value``; one that raises is nan, its
    error the warning's text; the built-ins by ``value`` too, an unknown name a KeyError."""
    from mjgear.simulation.metrics import MetricDefinition, metrics_registered

    def doubled(history, metrics):
        return 2.0 * metrics.load_factor

    def broken(history, metrics):
        raise ZeroDivisionError("no")

    plain = compute_metrics(synthetic_history())
    assert plain.derived == {} and plain.value("load_factor") == plain.load_factor
    with metrics_registered((MetricDefinition("doubled", doubled), MetricDefinition("broken", broken))):
        with pytest.warns(RuntimeWarning, match=r"metric 'broken' could not be computed \(ZeroDivisionError: no\)"):
            metrics = compute_metrics(synthetic_history())
    assert metrics.derived["doubled"] == metrics.value("doubled") == 2.0 * metrics.load_factor
    assert math.isnan(metrics.value("broken")) and list(metrics.derived) == ["doubled", "broken"]
    with pytest.raises(KeyError, match="no metric 'tripled' in these metrics"):
        metrics.value("tripled")


def test_a_failed_landings_maxima_include_the_failure_sample_and_nothing_after():
    """A hinge at the end of its table (2 %, exactly) from sample 300 fails the landing there:
    the compression and the clearance are those of samples 0–300 (the failure's own included,
    none after), no residual set; a belly below the ground is no failure with belly_ground
    False (a one-skid landing), and is one with it."""
    base = synthetic_history()
    n = base.time.size
    ramp = np.minimum(np.arange(n), 400) * 1e-4  # the gear compresses 0.1 mm per sample up to sample 400
    corner = np.tile(CORNER, (n, 1)) - ramp[:, None] * np.array([1.0, 1.1, 1.2, 1.3])
    strain = np.zeros_like(base.strain)
    strain[300:, 3] = 0.02
    belly = np.tile(BELLY, (n, 1)) - ramp[:, None] * 2.0
    m = compute_metrics(synthetic_history(corner_height=corner, strain=strain, belly_height=belly))
    assert m.failed and m.failure_time == base.time[300]
    assert m.deflection_rear_right == pytest.approx(300 * 1e-4 * 1.3, rel=1e-12)  # sample 300, not 299 or 400
    assert m.deflection_fwd_left == pytest.approx(300 * 1e-4, rel=1e-12)
    assert m.delta_deflection == pytest.approx(300 * 1e-4 * 0.2, rel=1e-9)  # fwd against rear on each side
    assert m.clearance == pytest.approx(float(BELLY.min()) - 2.0 * 300 * 1e-4, rel=1e-12)
    assert math.isnan(m.residual_deflection_fwd) and math.isnan(m.residual_deflection_rear)
    held = compute_metrics(synthetic_history(corner_height=corner))
    assert not held.failed and held.deflection_rear_right == pytest.approx(400 * 1e-4 * 1.3, rel=1e-12)
    assert math.isfinite(held.residual_deflection_fwd)
    under = np.tile(BELLY, (n, 1))
    under[200:, 1] = -0.01
    assert compute_metrics(synthetic_history(belly_height=under), belly_ground=False).failure == ""
    assert compute_metrics(synthetic_history(belly_height=under)).failure.startswith("the fuselage reaches the ground")


def test_each_hinge_fails_against_its_own_table_and_the_message_names_it():
    """Two hinges past 1.5 %: the one whose table ends at 1.5 % fails, not the one at the larger
    strain whose table runs to 3 %; the message names its member and place."""
    base = synthetic_history()
    strain = np.zeros_like(base.strain)
    strain[250:, 1] = 0.016  # fwd_L, its table to 1.5 %
    strain[250:, 5] = 0.025  # rear_R, its table to 3 %
    backbone = base.backbone_strain.copy()
    backbone[1] = np.linspace(0.0, 0.015, 5)
    backbone[5] = np.linspace(0.0, 0.03, 5)
    why, when = landing_failure(synthetic_history(strain=strain, backbone_strain=backbone))
    assert when == base.time[250]
    assert why.startswith(f"the {member_title(str(base.hinge_member[1]))} passes its failure strain 0.015 at arc "
                          f"length {base.hinge_arc_length[1]:.3f} m (strain 0.016)")


def test_the_governing_side_of_a_member_is_the_one_strained_more():
    """strain_fwd and strain_rear are the distributions of the member's more strained side (the
    right one here for the rear member, the left for the forward), and governing_member names
    the member and side of the largest strain."""
    base = synthetic_history()
    strain = np.zeros_like(base.strain)
    members = base.hinge_member
    strain[100:, members == "fwd_L"] = 0.004
    strain[100:, members == "fwd_R"] = 0.003
    strain[100:, members == "rear_L"] = 0.005
    strain[100:, members == "rear_R"] = 0.006
    m = compute_metrics(synthetic_history(strain=strain))
    assert max(m.strain_fwd) == pytest.approx(0.004) and max(m.strain_rear) == pytest.approx(0.006)
    assert m.governing_member == "rear_R" and m.max_strain == pytest.approx(0.006)


def test_an_edge_is_read_on_its_own_section_and_a_half_model_mirrors_its_left_half(failed_drop_history):
    """On a drop's record (half model, symmetric): every cross-member edge strain is the
    interpolation of the edge's peak moment on its own section's backbone (its row of
    edge_backbone_*, found by member and arc length), computed here independently; the right halves' distributions are
    the left ones'; the largest strain and where it is are the largest of hinges and edges."""
    h = failed_drop_history
    rows = np.arange(h.time.size) < 300
    edges = edge_strains(h, rows)
    own = {(str(m), round(float(x), 9)): k for k, (m, x) in enumerate(zip(h.edge_member, h.edge_arc_length))}
    checked = 0
    for k in range(edges.member.size):
        row = own.get((str(edges.member[k]), round(float(edges.arc_length[k]), 9)))
        if str(edges.member[k]).startswith("skid"):
            assert row is None  # the skids' edges read their hinges' backbones
            continue
        assert row is not None, (edges.member[k], edges.arc_length[k])
        for side in (0, 1):
            if edges.hinges[k, side] < 0:
                continue
            backbone = np.maximum.accumulate(np.nan_to_num(h.edge_backbone_moment[row, side], nan=0.0))
            expected = np.interp(edges.peak_moment[k], backbone, h.edge_backbone_strain[row, side])
            assert edges.side_strain[k, side] == pytest.approx(expected, rel=1e-12, abs=1e-15)
            checked += 1
    assert checked > 20
    m = compute_metrics(dataclasses.replace(h, phase=np.where(rows, 0, 1).astype(np.int8)))
    for member in ("fwd", "rear"):
        for a, b in zip(m.strain_distributions[f"{member}_L"], m.strain_distributions[f"{member}_R"]):
            np.testing.assert_array_equal(a, b)
    hinge_peak = h.strain[rows].max(axis=0)
    j, e = int(np.argmax(hinge_peak)), int(np.nanargmax(edges.strain))
    expected = (hinge_peak[j], h.hinge_member[j], h.hinge_arc_length[j]) if hinge_peak[j] >= edges.strain[e] else \
        (edges.strain[e], edges.member[e], edges.arc_length[e])
    assert (m.max_strain, m.governing_member, m.max_strain_arc_length) == (float(expected[0]), str(expected[1]),
                                                                           float(expected[2]))


# --------------------------------------------------------------------------- edges with their own sections
# The synthetic gear's hinges, backbone 0–2 % up to 2 kN·m (tests/histories.py), with the cross
# members' ends connected (load points) and every cross-member edge its own section's table:
# the same backbone on each side that has a hinge (NaN beyond a member end, as EdgeBackbones).
CROSS = ("fwd_L", "fwd_R", "rear_L", "rear_R")
TABLE_END = 2.0e3  # [N·m], strain 0.02


def _edged(**fields) -> DropHistory:
    base = synthetic_history()
    members, positions, ends = [], [], []
    for name in CROSS:
        j = base.hinge_member == name
        s, length = base.hinge_arc_length[j], base.hinge_length[j]
        edge = np.concatenate([s - 0.5 * length, [s[-1] + 0.5 * length[-1]]])
        members += [name] * edge.size
        positions += edge.tolist()
        ends += [(name, edge[0]), (name, edge[-1])]
    n_points = base.backbone_moment.shape[1]
    moment = np.tile(base.backbone_moment[0], (len(members), 2, 1))
    strain = np.tile(base.backbone_strain[0], (len(members), 2, 1))
    starts = np.r_[True, np.array(members[1:]) != np.array(members[:-1])]
    finishes = np.r_[np.array(members[1:]) != np.array(members[:-1]), True]
    moment[starts, 0], strain[starts, 0] = np.nan, np.nan
    moment[finishes, 1], strain[finishes, 1] = np.nan, np.nan
    assert moment.shape == (len(members), 2, n_points)
    edged = dataclasses.replace(
        base, load_point_member=np.array([m for m, _ in ends]), load_point_arc_length=np.array([x for _, x in ends]),
        edge_member=np.array(members), edge_arc_length=np.array(positions), edge_backbone_moment=moment,
        edge_backbone_strain=strain)
    return dataclasses.replace(edged, **fields)


def _member_moment(history: DropHistory, member: str, field, from_sample: int = 0, to_sample: int | None = None):
    """The history's moments with ``member``'s hinges at ``field(s)`` [N·m] over the samples given."""
    moment = history.moment.copy()
    j = history.hinge_member == member
    moment[from_sample:to_sample, j] = field(history.hinge_arc_length[j])
    return moment


def test_an_edge_that_fails_at_the_first_sample_fails_the_landing_there():
    """The bisection's first sample: a moment over the table's end from sample 0, at the edges only
    (the hinges' own strains stay 0), fails the landing at t = 0; cut to that one sample, too."""
    h = _edged()
    h = dataclasses.replace(h, moment=_member_moment(h, "fwd_L", lambda s: np.full(s.size, 1.05 * TABLE_END)))
    why, when = landing_failure(h)
    assert when == 0.0 and "at the element edge at arc length 0.000 m" in why
    one = _first_samples(h, 1)
    assert landing_failure(one)[1] == 0.0


def test_an_edge_is_read_beside_the_models_first_hinge_and_failure_counts_the_unloading():
    """The moment falls along the left forward member from 2.1 kN·m at its root (s = 0, an edge
    whose only hinge is the model's first, index 0) and is held from sample 600, in the
    unloading: only that edge passes the table's end, so the landing fails there and then, and
    its strain ratio is 1 over the whole record, below 1 over the impact."""
    h = _edged()
    h = dataclasses.replace(h, moment=_member_moment(h, "fwd_L", lambda s: 2.1e3 * (1.0 - s), from_sample=600))
    assert h.hinge_member[0] == "fwd_L" and h.phase[600] == 1
    why, when = landing_failure(h)
    assert when == h.time[600]
    assert why == (f"the left forward cross member passes its failure strain at the element edge at arc length 0.000 m "
                   f"at t = {h.time[600]:.4f} s")
    assert failure_strain_ratio(h, np.ones(h.time.size, dtype=bool)) == 1.0
    assert failure_strain_ratio(h) == 0.0  # the impact: no moment yet


def test_a_history_without_edge_tables_fails_at_an_edge_on_its_hinges_backbones():
    """Without tables of their own the edges read their hinges' backbones (edge_strains): an edge
    past the end of that table fails the landing as one with tables does."""
    h = synthetic_history()
    moment = h.moment.copy()
    j = np.flatnonzero(h.hinge_member == "fwd_L")
    moment[40:, j] = [2.1e3, 1.9e3]  # the interior edge at 0.1 m: 2.05 kN·m, past the table's end
    why, when = landing_failure(dataclasses.replace(h, moment=moment))
    assert when == h.time[40] and "at the element edge at arc length 0.100 m" in why


def test_edges_failing_together_name_the_first_and_a_tie_of_hinge_and_edge_goes_to_the_hinge():
    """Every edge of the left forward member at the table's end at once: the message names the
    first (its root, 0.000 m). A hinge of the same member at the same strain as an edge of the
    rear member (0.02 both, the table's end): the largest strain is the hinge's."""
    h = _edged()
    h = dataclasses.replace(h, moment=_member_moment(h, "fwd_L", lambda s: np.full(s.size, 1.1 * TABLE_END), 100))
    assert "at arc length 0.000 m" in landing_failure(h)[0]
    g = _edged()
    strain = g.strain.copy()
    strain[100:, 0] = 0.02  # fwd_L's first hinge at its table's end
    g = dataclasses.replace(g, strain=strain, moment=_member_moment(g, "rear_L", lambda s: np.full(s.size, 1.1 * TABLE_END), 100))
    m = compute_metrics(g)
    assert m.max_strain == 0.02 and m.governing_member == "fwd_L"
    assert m.max_strain_arc_length == g.hinge_arc_length[0]


def test_a_failed_landings_edge_strains_stop_at_its_failure():
    """A hinge fails the landing at sample 300; the left forward member's moments rise from 1 to
    1.5 kN·m after it: its distribution reads 1 %, the strain before the failure, not 1.5 %."""
    h = _edged()
    strain = h.strain.copy()
    strain[300:, 3] = 0.02
    moment = _member_moment(h, "fwd_L", lambda s: np.full(s.size, 1.0e3), 0, 301)
    moment[301:, h.hinge_member == "fwd_L"] = 1.5e3
    m = compute_metrics(dataclasses.replace(h, strain=strain, moment=moment))
    assert m.failure_time == h.time[300]
    assert np.max(m.strain_distributions["fwd_L"][1]) == pytest.approx(0.01, rel=1e-12)


def test_equal_peaks_of_the_two_sides_take_the_left():
    """strain_fwd is the left side's distribution when both sides peak alike (the left is the
    half model's)."""
    base = synthetic_history()
    strain = np.zeros_like(base.strain)
    strain[10:, base.hinge_member == "fwd_L"] = [0.004, 0.001]
    strain[10:, base.hinge_member == "fwd_R"] = [0.002, 0.004]
    m = compute_metrics(synthetic_history(strain=strain))
    np.testing.assert_array_equal(m.strain_fwd, m.strain_distributions["fwd_L"][1])
    assert m.strain_fwd[0] == pytest.approx(0.004) and not np.array_equal(m.strain_fwd, m.strain_distributions["fwd_R"][1])


def test_the_deflection_difference_compares_each_sides_own_corners():
    """delta_deflection: the forward against the rear corner of the same side, the larger of the
    two sides (here the left, 0.5 against the right's 0.1, per 0.1 mm)."""
    base = synthetic_history()
    n = base.time.size
    ramp = np.minimum(np.arange(n), 400) * 1e-4
    corner = np.tile(CORNER, (n, 1)) - ramp[:, None] * np.array([1.0, 1.1, 1.5, 1.2])
    m = compute_metrics(synthetic_history(corner_height=corner))
    assert m.delta_deflection == pytest.approx(400 * 1e-4 * 0.5, rel=1e-9)


def test_the_larger_of_two_sets_is_nan_if_either_is():
    from mjgear.simulation.metrics import _larger

    assert _larger(1.0, 2.0) == 2.0 and _larger(3.0, 2.0) == 3.0
    for a, b in ((math.nan, 1.0), (1.0, math.nan), (math.nan, math.nan)):
        assert math.isnan(_larger(a, b))


def test_the_failure_strain_ratio_is_each_hinges_against_its_own_table_over_the_impact():
    """Hinge 1 at 1.2 % of a table to 1.5 % (0.8), hinge 5 at 2 % of one to 3 % (0.667): the ratio
    is 0.8, not the largest strain over the smallest limit; a larger strain in the unloading
    (phase 1) is not the impact's."""
    base = synthetic_history()
    strain = np.zeros_like(base.strain)
    strain[100:501, 1] = 0.012
    strain[100:501, 5] = 0.02
    strain[600:, 1] = 0.014
    backbone = base.backbone_strain.copy()
    backbone[1] = np.linspace(0.0, 0.015, 5)
    backbone[5] = np.linspace(0.0, 0.03, 5)
    h = synthetic_history(strain=strain, backbone_strain=backbone)
    assert failure_strain_ratio(h) == pytest.approx(0.8, rel=1e-12)
    assert failure_strain_ratio(h, np.ones(h.time.size, dtype=bool)) == pytest.approx(0.014 / 0.015, rel=1e-12)


def test_the_strain_reader_takes_the_hinges_ratios_where_they_govern():
    """No moment (edges at 0), hinge strains 1.2 % (table to 1.5 %) and 2 % (to 3 %), the yield at
    half the failure strain: largest 2 %, to failure 0.8, to yield 1.6."""
    base = synthetic_history()
    backbone = base.backbone_strain.copy()
    backbone[1] = np.linspace(0.0, 0.015, 5)
    backbone[5] = np.linspace(0.0, 0.03, 5)
    h = _edged(backbone_strain=backbone)
    reader = _reader_of(h)
    strain = np.zeros(h.hinge_member.size)
    strain[1], strain[5] = 0.012, 0.02
    largest, to_yield, to_failure = reader.read(np.zeros(h.hinge_member.size), strain)
    assert largest == 0.02
    assert to_failure == pytest.approx(0.8, rel=1e-12) and to_yield == pytest.approx(1.6, rel=1e-12)


def test_the_failure_headline_rounds_the_time_in_milliseconds():
    metrics = compute_metrics(synthetic_history())
    failed = dataclasses.replace(metrics, failure="the left skid passes its failure strain at t = 0.0863 s",
                                 failure_time=0.0863)
    assert failure_headline_of(failed).startswith("LANDING FAILED at t = 86.3 ms: ")


def failure_headline_of(metrics):
    from mjgear.simulation.metrics import failure_headline

    return failure_headline(metrics)


def test_plain_data_of_metrics_types_its_arrays_and_keeps_a_derived_nan():
    """Integers in a record's distributions read as floats; a registered metric that is nan is
    None in plain data and nan again when read."""
    m = dataclasses.replace(_drop_metrics(), derived={"a": 1.5, "b": math.nan})
    data = m.to_dict()
    assert data["derived"] == {"a": 1.5, "b": None}
    data["strain_distributions"]["fwd_L"] = {"arc_length": [0, 1], "strain": [0, 2]}
    back = DropMetrics.from_dict(data)
    s, e = back.strain_distributions["fwd_L"]
    assert s.dtype == e.dtype == np.float64
    assert back.derived["a"] == 1.5 and math.isnan(back.derived["b"])


def test_errors_of_the_metric_registry_list_the_metrics():
    from mjgear.simulation.metrics import MetricDefinition, metric_names

    with pytest.raises(KeyError, match=re.escape(f"no metric 'x' in these metrics; valid metrics are "
                                                 f"{', '.join(metric_names())}.")):
        _drop_metrics().value("x")
    with pytest.raises(ValueError, match=re.escape("compute of metric 'm' must be callable; got 3.")):
        MetricDefinition("m", 3)


def test_a_fuselage_on_the_ground_fails_a_landing_by_default():
    """landing_failure's belly check is on unless asked off (a one-skid landing)."""
    h = synthetic_history()
    belly = np.tile(BELLY, (h.time.size, 1))
    belly[200:, 1] = -0.01
    under = dataclasses.replace(h, belly_height=belly)
    why, when = landing_failure(under)
    assert why.startswith("the fuselage reaches the ground (belly point 1)") and when == h.time[200]
    assert landing_failure(under, belly_ground=False)[0] == ""


def test_the_drops_strain_variation_includes_each_elements_own_spread():
    """compute_metrics' f_Δε is strain_statistics with the edge strains (each element's own
    spread): with the left forward member's moment falling along it, larger than the hinges'
    spread alone."""
    from mjgear.simulation.metrics import strain_statistics

    h = _edged()
    moment = _member_moment(h, "fwd_L", lambda s: 1.5e3 * (1.0 - s), 10)
    backbone = np.maximum.accumulate(h.backbone_moment, axis=1)
    strain = np.column_stack([np.interp(moment[:, j], backbone[j], h.backbone_strain[j]) for j in range(moment.shape[1])])
    h = dataclasses.replace(h, moment=moment, strain=strain)
    m = compute_metrics(h)
    impact = h.phase == 0
    peak = h.strain[impact].max(axis=0)
    with_edges = strain_statistics(h, peak, edge_strains(h, impact))
    assert (m.strain_average, m.strain_variation) == with_edges
    assert m.strain_variation > strain_statistics(h, peak)[1]
