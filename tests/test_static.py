"""Quasi-static pushover curves."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from mjgear.gear.design import GearDesign
from mjgear.gear.geometry import TubeMember
from mjgear.structure.library import get_material
from mjgear.analyses.pushover import initial_stiffness, pushover


def test_the_documented_example_runs():
    # the public example of the issue, as written
    member = TubeMember.straight(length=0.8, outer_diameter=0.0762, inner_diameter=0.0635,
                                 material=get_material("Al7075-T6"))
    curve = pushover(member, max_displacement=0.08)
    assert curve.displacement.shape == curve.force.shape
    assert curve.displacement[curve.loading].max() >= 0.08
    assert curve.force[-1] <= 0.0 < curve.max_force  # unloaded to zero load
    # yielded: a permanent set remains, first yield before the end of loading
    assert 0.0 < curve.residual_deflection < 0.08
    assert 0.0 < curve.yield_deflection < 0.08
    # the elastic–plastic cantilever's force–deflection curve is concave: between a linear
    # spring (½) and a rectangle (1)
    assert 0.5 <= curve.efficiency < 1.0


def test_the_callback_is_installed_only_for_the_run():
    from mjgear.simulation.controller import control_callback

    seen = []
    member = TubeMember.straight(0.5, 0.05, 0.04, get_material("Al7075-T6"))
    assert mujoco.get_mjcb_control() is None
    pushover(member, 0.005, unload=False)
    assert mujoco.get_mjcb_control() is None  # restored after the run

    def sentinel(model, data):
        seen.append(data.time)

    with control_callback(sentinel):
        assert mujoco.get_mjcb_control() is sentinel
        with pytest.raises(RuntimeError):
            with control_callback(lambda m, d: None):
                raise RuntimeError("a run that fails")
        assert mujoco.get_mjcb_control() is sentinel  # restored on errors too
    assert mujoco.get_mjcb_control() is None


def test_elastic_pushover_leaves_no_permanent_set(al7075):
    member = TubeMember.straight(0.8, 0.0762, 0.0635, al7075)
    curve = pushover(member, 0.08, plastic=False)
    # an elastic chain returns to zero at zero load (< 0.1 mm: servo and contact noise)
    assert abs(curve.residual_deflection) < 1e-4


@pytest.mark.slow
def test_inertia_is_negligible_halving_the_speed():
    # Issue bar: halving the loading speed changes R_V by < 0.5 %.
    design = GearDesign()
    base = pushover(design, 0.12, member="rear", unload=False)
    slow = pushover(design, 0.12, member="rear", unload=False, speed=_default_speed(design, 0.12) / 2)
    for delta in (0.04, 0.08, 0.115):
        f_base = np.interp(delta, base.displacement, base.force)
        f_slow = np.interp(delta, slow.displacement, slow.force)
        assert f_slow == pytest.approx(f_base, rel=5e-3)


def _default_speed(design, stroke):
    import math

    from mjgear.gear.geometry import discretize, gear_geometry
    from mjgear.model.mjcf import first_mode_frequency
    from mjgear.analyses.pushover import PERIODS_PER_STROKE

    disc = discretize(gear_geometry(design).members["rear_L"])
    return stroke / (PERIODS_PER_STROKE * 2 * math.pi / first_mode_frequency(disc))


@pytest.mark.slow
def test_friction_stiffens_a_member_and_holds_the_skid_end():
    design = GearDesign()
    sliding = pushover(design, 0.05, member="forward", friction=0.0, plastic=False, unload=False)
    gripping = pushover(design, 0.05, member="forward", friction=0.35, plastic=False, unload=False)
    k_free = initial_stiffness(sliding.displacement, sliding.force)
    k_friction = initial_stiffness(gripping.displacement, gripping.force)
    assert k_friction > 1.1 * k_free
    assert gripping.horizontal_displacement[-1] < sliding.horizontal_displacement[-1]


def test_bad_pushover_input(al7075):
    member = TubeMember.straight(0.8, 0.0762, 0.0635, al7075)
    with pytest.raises(ValueError, match=r"max_displacement must be in \(0, 2\] m; got -0\.1\."):
        pushover(member, -0.1)
    with pytest.raises(ValueError, match="member must be one of 'forward', 'rear', 'gear'; got 'nose'"):
        pushover(GearDesign(), 0.1, member="nose")
    with pytest.raises(TypeError, match="target must be a TubeMember, a GearDesign or a GearDeck"):
        pushover("gear", 0.1)


def test_load_point_option_gives_the_midspan_cantilever_stiffness(al7075):
    # elastic cantilever loaded at a = L/2: stiffness at the load point 3EI/a³ (discretized
    # with hinges at midpoints, N = 20: error −1/(4N²)-like, < 1 %)
    from mjgear.gear.geometry import ModelSettings
    from mjgear.structure.section import TubeSection

    member = TubeMember.straight(0.8, 0.0762, 0.0635, al7075)
    curve = pushover(member, 0.001, plastic=False, unload=False, load_arc_length=0.4,
                     settings=ModelSettings(element_length=0.04))
    stiffness = curve.force[-1] / curve.displacement[-1]
    ei = al7075.youngs_modulus * TubeSection(0.0762, 0.0635).second_moment
    assert stiffness == pytest.approx(3 * ei / 0.4**3, rel=0.01)
    with pytest.raises(ValueError, match=r"load_arc_length must be in \(0, 0\.8\] m; got 1\."):
        pushover(member, 0.001, load_arc_length=1.0)
