"""The drop is a smooth function of the design (issue #12).

Before: a 1e-9 change of the tread moved the load factor by 0.26 %, and the optimizer's
noise probe (steps of 0.2 % of the box) measured σ = 0.02–0.35 % of it. Two causes, both
removed: the touchdown (each skid segment, level within round-off, made its first contact
on the first or the second step: the gear now starts half a step of travel above the
ground) and MuJoCo's skid friction (stick–slip events falling on one step or the next: the
friction is now the callback's continuous law, mjgear.simulation.friction). Measured now: a 1e-6
change of any of the paper's 18 variables moves the load factor by ≤ 1e-6 relative and the
max strain by ≤ 2e-6 (linear response); the probe's σ is 0.000 % of the load factor.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import mjgear
from mjgear.gear.design import PARAMETER_TABLE, paper_design_variables
from mjgear.simulation.cases import DropCase
from mjgear.optimize.run import NOISE_OFFSETS, NOISE_SPACING
from mjgear.optimize.problem import load_problem
from mjgear.io import resource_path


def _nudged(design: mjgear.GearDesign, name: str, relative: float) -> mjgear.GearDesign:
    value = getattr(design, name)
    up = value * (1.0 + relative)
    return dataclasses.replace(design, **{name: up if up <= PARAMETER_TABLE[name].high else value * (1.0 - relative)})


@pytest.mark.slow
def test_a_1e6_change_of_any_paper_variable_moves_the_drop_by_less_than_the_bars(reference_drop):
    # issue bars: load factor ≤ 0.01 %, max strain ≤ 0.05 %
    base = reference_drop.metrics
    worst = {}
    for name in paper_design_variables():
        m = mjgear.drop(_nudged(reference_drop.design, name, 1e-6)).metrics
        worst[name] = (abs(m.load_factor / base.load_factor - 1.0), abs(m.max_strain / base.max_strain - 1.0))
    assert max(w[0] for w in worst.values()) <= 1e-4, worst
    assert max(w[1] for w in worst.values()) <= 5e-4, worst


@pytest.mark.slow
def test_a_1e9_change_of_the_tread_moves_the_drop_by_its_derivative_only(reference_drop):
    """A 1e-9 m wider tread moves the load factor and the max strain by ~1e-9 relative (measured
    8.9e-10 and 7.6e-10): the skids' segments all touch in the first step, half a step of sink
    travel deep (docs/model.md, *Touchdown half a step above the ground*). Started on the ground,
    each segment's first contact falls on the first or second step by round-off: 1.3e-5 and
    1.4e-4. Bound 1e-7: 100 times the derivative, 100 times below the round-off jump."""
    base = mjgear.drop(reference_drop.design, DropCase(unload=False)).metrics
    wider = mjgear.drop(dataclasses.replace(reference_drop.design, tread=reference_drop.design.tread + 1e-9),
                        DropCase(unload=False)).metrics
    assert abs(wider.load_factor / base.load_factor - 1.0) <= 1e-7
    assert abs(wider.max_strain / base.max_strain - 1.0) <= 1e-7


@pytest.mark.slow
def test_the_optimizers_noise_probe_sees_no_noise():
    # the probe of mjgear.optimize.run._measure_noise, at task 1's start along two random
    # directions: the scatter of the load factor about a parabola through the five drops
    # (issue bar σ ≤ 0.05 % of the load factor)
    problem = load_problem(resource_path("data", "problems", "task1-2025kg-n_min.toml"))
    case = problem.cases[0]
    u0 = problem.to_unit(problem.x0)
    offsets = np.array((0,) + NOISE_OFFSETS, dtype=float) * NOISE_SPACING
    for seed in (0, 1):
        direction = np.random.default_rng(seed).normal(size=problem.dimension)
        direction /= np.linalg.norm(direction)
        values = np.array([mjgear.drop(problem.design(problem.from_unit(np.clip(u0 + t * direction, 0.0, 1.0))), case,
                                       settings=problem.settings).metrics.load_factor for t in offsets])
        residual = values - np.polyval(np.polyfit(offsets, values, 2), offsets)
        sigma = float(np.sqrt(np.sum(residual**2) / (len(offsets) - 3)))
        assert sigma <= 5e-4 * values[0], (seed, values)
        assert np.ptp(values) > 100 * sigma  # the probe did see the design change


@pytest.mark.slow
def test_the_max_strain_is_continuous_where_the_attachment_meets_the_bend():
    """The attachment at 0.4 m, on the end of the central straight (``fwd_center_half_length``
    = 0.4 m, the lower bound of the paper's box, where task 1's optimizer went). Moving the
    bend's start out by 1e-9 m is a change the drop cannot feel. Before issue #25 the bend's
    start was a hard element edge: 1e-9 m from the attachment it left a sliver element whose
    stiff hinge read the joint moment at the load point, and the max strain jumped from
    21,918 to 33,271 µε (both far from the mesh-converged ≈ 27,000 µε). Bend ends are now soft
    edges (dropped within 0.4 elements of an edge), the attachment is graded, and the forward
    axial slide runs along the span's chord (the tangent at the attachment jumped to the
    arc's first chord when the bend started exactly there). Bar (issue #25): ε_max moves by
    ≤ 0.05 % (measured: 0), the load factor by ≤ 1e-4."""
    from pathlib import Path

    design = mjgear.GearDesign.from_toml(Path(__file__).parent / "designs" / "attachment-at-bend-2025kg.toml")
    case = mjgear.DropCase(sink_speed=2.0, lift_ratio=2.0 / 3.0, friction=0.35)  # task 1's
    at = mjgear.drop(design, case).metrics
    beyond = mjgear.drop(dataclasses.replace(design, fwd_center_half_length=design.fwd_center_half_length + 1e-9),
                         case).metrics
    assert beyond.load_factor == pytest.approx(at.load_factor, rel=1e-4)
    assert beyond.max_strain == pytest.approx(at.max_strain, rel=5e-4)
    assert at.governing_member == "fwd_L" and at.max_strain_arc_length == pytest.approx(0.4, abs=1e-9)
