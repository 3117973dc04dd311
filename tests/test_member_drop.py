"""The member drop (issue #15): a lumped mass dropped on one member, as engineers compare
with their own finite-element drop models.

Checks against solutions built independently of the drop's time loop:
- an elastic member is a single-degree-of-freedom system whose spring is its own elastic
  pushover curve F(δ) (geometrically nonlinear: at 17 cm the arch has softened): the drop's
  peak deflection, peak ground force (raw and CFC 60) and time of peak match the SDOF
  solution M ẍ = (1 − L) M g − F(x) within 1 %, the issue's bar (measured +0.43 %, +0.43 %,
  +0.11 %: the member's own 5 kg, 0.25 % of the mass, and its vibration ride on top), and it
  springs back to no residual deflection (within 0.5 mm of 171 mm);
- a plastic drop on friction leaves the residual deflection of the same member pushed
  quasi-statically to the drop's largest deflection and unloaded, within 1 % (measured
  0.14 %: the hinge law has no rate effect, so only the plastic state at the deepest point
  counts); an elastic one on friction springs back (within 0.5 mm; measured 0.14 mm);
- the energy booked step by step balances the input within 0.5 % (elastic; measured 0.05 %)
  and 0.2 % (plastic, friction, 5 % damping; measured 0.07 %).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mjgear.gear.design import GearDesign
from mjgear.gear.geometry import gear_geometry
from mjgear.analyses.member_drop import member_drop
from mjgear.analyses.pushover import pushover
from mjgear.gear.supports import Support
from mjgear.units import STANDARD_GRAVITY

HALF_MEMBER = gear_geometry(GearDesign.reference()).members["fwd_L"]  # centre (s = 0) to skid
SYMMETRY = [Support(0.0, fixed="x rot")]  # the mass at the centre: the member's plane of symmetry
MASS, LIFT = 2000.0, 2.0 / 3.0


def _sdof(curve, mass: float, sink_speed: float, lift_ratio: float) -> tuple[float, float]:
    """(largest deflection [m], its time [s]) of a mass on the spring F(δ) of ``curve``."""
    def spring(x: float) -> float:
        return float(np.interp(x, curve.displacement, curve.force))

    def turning(t, y):
        return y[1]

    turning.terminal, turning.direction = True, -1
    solution = solve_ivp(lambda t, y: [y[1], (1.0 - lift_ratio) * STANDARD_GRAVITY - spring(y[0]) / mass],
                         (0.0, 2.0), [0.0, sink_speed], events=turning, rtol=1e-10, atol=1e-12, max_step=1e-3)
    return float(solution.y_events[0][0][0]), float(solution.t_events[0][0])


@pytest.mark.slow
def test_an_elastic_member_drop_is_the_sdof_of_its_own_pushover():
    sink_speed = 0.45
    curve = pushover(HALF_MEMBER, 0.2, friction=0.0, supports=SYMMETRY, drive_arc_length=0.0, plastic=False,
                     unload=False)
    result = member_drop(HALF_MEMBER, MASS, sink_speed, LIFT, supports=SYMMETRY, mass_arc_length=0.0, friction=0.0,
                         plastic=False)
    x_max, t_peak = _sdof(curve, MASS, sink_speed, LIFT)
    force = float(np.interp(x_max, curve.displacement, curve.force))
    assert result.max_deflection == pytest.approx(x_max, rel=0.01)
    assert result.peak_ground_force == pytest.approx(force, rel=0.01)
    assert result.peak_ground_force_filtered == pytest.approx(force, rel=0.01)
    assert result.time_of_peak == pytest.approx(t_peak, rel=0.01)
    assert abs(result.residual_deflection) < 5e-4
    assert result.energy_error < 5e-3
    # the record holds the whole impact: the elastic member throws the mass back off the ground
    assert result.ground_force[-1] < 0.01 * result.peak_ground_force
    assert result.deflection[-1] < 0.2 * result.max_deflection


@pytest.mark.slow
def test_a_plastic_member_drop_leaves_the_static_residual_deflection():
    # on friction 0.35 (the far end slides out, then is held) and at 5 % structural damping:
    # the damping takes 0.48 % of the input and the ground 16 %, so that a term lost from the
    # ledger (which closes to 0.07 % here) shows against the 0.2 % bar
    result = member_drop(HALF_MEMBER, MASS, 1.0, LIFT, supports=SYMMETRY, mass_arc_length=0.0, friction=0.35,
                         damping_ratio=0.05)
    static = pushover(HALF_MEMBER, result.max_deflection, friction=0.35, supports=SYMMETRY, drive_arc_length=0.0,
                      unload=True)
    assert result.settled
    assert result.residual_deflection > 0.3 * result.max_deflection  # well into the plastic range
    assert result.residual_deflection == pytest.approx(static.residual_deflection, rel=0.01)
    assert result.energy_error < 2e-3
    e = result.energy
    assert e["plastic"][-1] > 0.4 * e["input"].max()  # the impact's energy went mostly into plastic work


@pytest.mark.slow
def test_an_elastic_member_on_friction_springs_back_once_unloaded():
    # the far end slides out under load and, with friction, must slide back as the load comes
    # off: the residual is read only once the member has settled (a fixed 50 ms hold read
    # 23 mm here, a review's find); measured −0.14 mm of 143 mm
    result = member_drop(HALF_MEMBER, MASS, 0.45, LIFT, supports=SYMMETRY, mass_arc_length=0.0, friction=0.35,
                         plastic=False)
    assert result.settled
    assert abs(result.residual_deflection) < 5e-4
    assert result.energy_error < 5e-3


def test_a_member_drop_refuses_what_is_not_a_drop():
    with pytest.raises(ValueError, match=r"holds z: in a member drop the supports move with the member"):
        member_drop(HALF_MEMBER, MASS, 1.0, supports=[Support(0.3, fixed="z")], mass_arc_length=0.0)
    with pytest.raises(ValueError, match=r"lift_ratio must be in \[0, 1\); got 1"):
        member_drop(HALF_MEMBER, MASS, 1.0, 1.0, supports=SYMMETRY)
    with pytest.raises(ValueError, match=r"mass must be in \(0, 100000\] kg; got 0"):
        member_drop(HALF_MEMBER, 0.0, 1.0, supports=SYMMETRY)
    with pytest.raises(ValueError, match=r"sink_speed must be in \(0"):
        member_drop(HALF_MEMBER, MASS, -1.0, supports=SYMMETRY)
    with pytest.raises(ValueError, match=r"no support holds rot: the member would turn freely"):
        member_drop(HALF_MEMBER, MASS, 1.0, supports=())
    with pytest.raises(ValueError, match=r"mass_arc_length must be in \[0, 1\.26054\) m; got 1\.26054\. The far end"):
        member_drop(HALF_MEMBER, MASS, 1.0, supports=SYMMETRY, mass_arc_length=HALF_MEMBER.length)
