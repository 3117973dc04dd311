"""The verification suite (mjgear verify): every canonical case within its tolerance."""

from __future__ import annotations

import pytest

from mjgear.analyses.verification import (
    TOLERANCES,
    frame_end_flexibility,
    frame_ground_stiffness,
    reference_arch,
    run_verification,
)

# The tolerance of every compared quantity, stated here with its physical reason (relative
# error |value − reference|/|reference|); mjgear.analyses.verification must not be looser.
STATED_TOLERANCES = {
    # Euler–Bernoulli closed forms 3EI/L³ and 3.516 √(EI/(m L⁴)): the hinge chain's
    # discretization error is −1/(4N²) = −0.06 % on the stiffness at N = 20
    # (physics-references.md); 1 % (the bar) bounds it and the lumped masses of the
    # frequency (README: +0.11 % and −0.18 % measured)
    ("1 elastic cantilever", "tip stiffness"): 0.01,
    ("1 elastic cantilever", "first frequency"): 0.01,
    # the large-deflection elastica with the exact fibre M(κ) and elastic unloading: the
    # plastic zone at the clamp is resolved by 20 hinges; the load follows from the whole
    # member (2 %), the permanent set only from its plastic part, a few hinges (5 %)
    # (README: +0.45 % and +0.62 % measured)
    ("2 plastic cantilever", "load at 0.08 m"): 0.02,
    ("2 plastic cantilever", "permanent tip deflection"): 0.05,
    # the linear curved frame by the unit-load method (bending only, no contact compliance):
    # friction, the soft contact and the discretization, 2 % on every stiffness and ratio
    # (README: −0.01 % to −0.65 % measured)
    ("3 arch on ground", "stiffness μ = 0, k = B31.3"): 0.02,
    ("3 arch on ground", "stiffness μ = 0.35, k = B31.3"): 0.02,
    ("3 arch on ground", "stiffness μ = 0, k = 1"): 0.02,
    ("3 arch on ground", "stiffness μ = 0.35, k = 1"): 0.02,
    ("3 arch on ground", "friction / frictionless stiffness"): 0.02,
    ("3 arch on ground", "stiffness ratio k = B31.3 / k = 1"): 0.02,
}


@pytest.fixture(scope="module")
def rows():
    return run_verification()


def test_the_module_tolerances_are_the_stated_ones_or_tighter():
    assert set(TOLERANCES) == set(STATED_TOLERANCES)  # every quantity has its stated tolerance
    looser = {k: (TOLERANCES[k], t) for k, t in STATED_TOLERANCES.items() if not 0.0 < TOLERANCES[k] <= t}
    assert not looser, looser


@pytest.mark.slow
def test_every_case_is_within_its_stated_tolerance(rows):
    assert {(r.case, r.quantity) for r in rows} == set(STATED_TOLERANCES)
    assert len(rows) == len(STATED_TOLERANCES)
    for r in rows:
        stated = STATED_TOLERANCES[(r.case, r.quantity)]
        assert r.tolerance <= stated, (r.case, r.quantity)  # the row's own pass/fail is not looser
        assert abs(r.value - r.reference) <= stated * abs(r.reference), (
            f"{r.case} {r.quantity}: {r.value:.6g} vs {r.reference:.6g} ({100 * r.error:+.2f} %, stated {100 * stated:g} %)"
        )
        assert r.passed


@pytest.mark.slow
def test_friction_stiffens_and_bend_flexibility_softens_the_arch(rows):
    by_quantity = {r.quantity: r for r in rows}
    assert by_quantity["friction / frictionless stiffness"].value > 1.1
    assert by_quantity["stiffness ratio k = B31.3 / k = 1"].value < 0.97


def test_frame_solution_of_a_straight_cantilever(al7075):
    # the unit-load integrals of a straight clamped tube are L³/3EI, L²/2EI, L/EI... in the
    # plane: a vertical end force on a horizontal cantilever gives f_vv = L³/3EI exactly
    from mjgear.gear.geometry import TubeMember
    from mjgear.structure.section import TubeSection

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
