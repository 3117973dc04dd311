"""The verification suite (mjgear verify): every canonical case within its tolerance."""

from __future__ import annotations

import pytest

from mjgear.verification import frame_end_flexibility, frame_ground_stiffness, reference_arch, run_verification


@pytest.fixture(scope="module")
def rows():
    return run_verification()


@pytest.mark.slow
def test_every_case_passes(rows):
    # tolerances (from the issue): 1 % elastic cantilever (discretization −1/(4N²) = −0.06 %
    # at N = 20), 2 % load and 5 % permanent set against the elastica (plastic zone resolved by
    # 20 hinges), 2 % for the arch against the linear frame (friction, contact, discretization)
    failed = [f"{r.case} {r.quantity}: {r.value:.6g} vs {r.reference:.6g} ({100 * r.error:+.2f} %)" for r in rows if not r.passed]
    assert not failed, failed
    assert {r.case for r in rows} == {"1 elastic cantilever", "2 plastic cantilever", "3 arch on ground"}


@pytest.mark.slow
def test_friction_stiffens_and_bend_flexibility_softens_the_arch(rows):
    by_quantity = {r.quantity: r for r in rows}
    assert by_quantity["friction / frictionless stiffness"].value > 1.1
    assert by_quantity["stiffness ratio k = B31.3 / k = 1"].value < 0.97


def test_frame_solution_of_a_straight_cantilever(al7075):
    # the unit-load integrals of a straight clamped tube are L³/3EI, L²/2EI, L/EI... in the
    # plane: a vertical end force on a horizontal cantilever gives f_vv = L³/3EI exactly
    from mjgear.geometry import TubeMember
    from mjgear.section import TubeSection

    member = TubeMember.straight(0.8, 0.0762, 0.0635, al7075)
    ei = al7075.youngs_modulus * TubeSection(0.0762, 0.0635).second_moment
    f = frame_end_flexibility(member)
    assert f[1, 1] == pytest.approx(0.8**3 / (3 * ei), rel=1e-6)
    assert f[0, 0] == pytest.approx(0.0, abs=1e-18)  # an axial force bends nothing


def test_frame_friction_regimes():
    f = frame_end_flexibility(reference_arch())
    assert frame_ground_stiffness(f, 0.0) < frame_ground_stiffness(f, 0.35) < frame_ground_stiffness(f, 10.0)
    # above the stick ratio the end sticks: stiffness no longer grows with μ
    assert frame_ground_stiffness(f, 10.0) == pytest.approx(frame_ground_stiffness(f, 100.0))
