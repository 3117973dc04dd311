"""Accuracy of the fast drop (issue #12) against converged references in data/reference/.

* ``converged-drops.json``: the default numerics at half the step (β/2), for the reference
  design at 2025, 2700 and 3375 kg level, and at 2700 kg with pitch 5° and roll 5°
  (scripts/reference_converged.py). The issue's bars: 1 % on the load factor and the
  deflections, 2 % on the max strain. Measured: ≤ 0.03 %, ≤ 0.08 %, ≤ 0.09 %.
* ``converged-drops-before-12.json``: the same cases on the model before issue #12 (full
  model, elliptic cone, MuJoCo's contact friction, dynamic unloading) at β/2. The new
  numerics with MuJoCo's friction stay within 1 % on the load factor and the deflections
  for the level drops (measured ≤ 0.54 %, ≤ 0.60 %): the half model, the early end with
  the static unloading and the touchdown half a step above the ground keep the answer.
  Their max strain is no longer compared: issue #25 reads it on each edge's own section with
  graded elements at the attachments, which moved it by up to +6 % (to within 0.6 % of the
  mesh-converged value), beyond what the old model's reading can judge. The default's friction
  law moves it (reference drop: load factor −0.9 %, deflections −3.9 %, max strain −5.2 %;
  its skids dissipate 55 % more, what Coulomb friction says); that change is judged
  against independent solutions in tests/test_friction.py, as the issue asks.
* The static unloading against the dynamic one it replaces: residual deflections within
  0.5 mm (the issue's bar; measured ≤ 0.41 mm).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import mjgear
from mjgear.gear.geometry import ModelSettings
from mjgear.io import read_json, resource_path
from mjgear.simulation.metrics import corner_deflections

CONVERGED = read_json(resource_path("data", "reference", "converged-drops.json"))["cases"]
BEFORE = read_json(resource_path("data", "reference", "converged-drops-before-12.json"))["cases"]
LEVEL = [name for name in CONVERGED if name.startswith("level")]


def _drop(spec: dict, settings: ModelSettings | None = None, **changes) -> mjgear.DropResult:
    design = dataclasses.replace(mjgear.GearDesign.reference(), mass=spec["mass"])
    case = mjgear.DropCase.from_dict({**spec["case"], "timestep": None, **changes})
    return mjgear.drop(design, case, settings=settings)


def _within_bars(metrics: mjgear.DropMetrics, reference: dict) -> None:
    for name in ("load_factor", "deflection_fwd", "deflection_rear"):
        assert getattr(metrics, name) == pytest.approx(reference[name], rel=0.01), name
    assert metrics.max_strain == pytest.approx(reference["max_strain"], rel=0.02)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(CONVERGED))
def test_default_drop_matches_its_converged_reference(name):
    spec = CONVERGED[name]
    result = _drop(spec)
    assert result.history.half_model == (spec["case"]["roll"] == 0.0)
    _within_bars(result.metrics, spec["metrics"])
    assert result.metrics.energy_error < 0.01


@pytest.mark.slow
@pytest.mark.parametrize("name", LEVEL)
def test_new_numerics_with_mujoco_friction_match_the_model_before_them(name):
    metrics, reference = _drop(BEFORE[name], ModelSettings(friction_model="mujoco")).metrics, BEFORE[name]["metrics"]
    for quantity in ("load_factor", "deflection_fwd", "deflection_rear"):
        assert getattr(metrics, quantity) == pytest.approx(reference[quantity], rel=0.01), quantity
    # (no max strain: the model before #12 read it on the neighbouring hinges' sections and an
    # ungraded attachment; issue #25 moved the 3375 kg drop's by +6 %, to within 0.6 % of its
    # mesh-converged value, tests/test_convergence.py)


@pytest.mark.slow
@pytest.mark.parametrize("name", LEVEL)
def test_static_unloading_matches_the_dynamic_one(name):
    static = _drop(CONVERGED[name]).metrics
    dynamic = _drop(CONVERGED[name], unloading="dynamic").metrics
    for residual in ("residual_deflection_fwd", "residual_deflection_rear"):
        assert getattr(static, residual) == pytest.approx(getattr(dynamic, residual), abs=5e-4), residual
    # the impact's metrics do not depend on how the residuals are found
    assert static.load_factor == pytest.approx(dynamic.load_factor, rel=1e-9)
    assert static.max_strain == pytest.approx(dynamic.max_strain, rel=1e-9)


DESIGNS = resource_path("data", "designs").parent.parent / "tests" / "designs"


@pytest.mark.filterwarnings("ignore::mjgear.errors.TruncatedImpactWarning")  # cut short on purpose
@pytest.mark.slow
def test_a_drop_that_diverges_or_ends_corrupted_runs_again_at_a_smaller_step(monkeypatch):
    """A run that diverges numerically, or ends with an energy error beyond
    ACCEPTED_ENERGY_ERROR (0.5 %), is not a result: the drop is run again at half, then a
    quarter of the step. (Refined to 0.03 m elements, the reference drop's first try diverged
    and the second, at half the step, ran to the end with a 9 % energy error and 241,000 µε;
    it was accepted then. Now it is refused and the quarter step balances within 0.013 %.)
    Here the first try is made to fail, so that the test costs two ordinary drops."""
    from mjgear.simulation import runner as simulate
    from mjgear.errors import NumericalInstabilityError

    design = mjgear.GearDesign.reference()
    real = simulate._run_drop_once
    steps = []

    def first_fails(design, case, generated, wall_start):
        steps.append(case.timestep)
        if len(steps) == 1:
            raise NumericalInstabilityError("made to fail")
        return real(design, case, generated, wall_start)

    monkeypatch.setattr(simulate, "_run_drop_once", first_fails)
    result = mjgear.drop(design)
    assert result.history.timestep == pytest.approx(0.5 * steps[0], rel=1e-12) and len(steps) == 2
    assert result.metrics.energy_error < simulate.ACCEPTED_ENERGY_ERROR
    # every try ends beyond a zero limit: refused at each step, an error that says why
    monkeypatch.setattr(simulate, "_run_drop_once", real)
    monkeypatch.setattr(simulate, "ACCEPTED_ENERGY_ERROR", 0.0)
    with pytest.raises(mjgear.SimulationError, match=r"energy error of .* numerically corrupted.*0.5, 0.25 times"):
        mjgear.drop(design, mjgear.DropCase(duration=0.02))


@pytest.mark.slow
def test_the_static_unloading_converges_on_a_self_stressed_design():
    # a task-1 design whose loop carries large internal forces after yielding: the
    # Gauss–Newton steps (the joints' stiffness alone) stalled at 1e-5; the full tangent
    # (mjgear.simulation.unloading._tangent) converges (measured: 18 iterations)
    # (its 1.5 mm centre wall reaches the failure strain at an element edge at 24 ms, so its
    # metrics stop there and claim no set; the unloaded shape is the history's)
    design = mjgear.GearDesign.from_toml(DESIGNS / "slow-unloading-2025kg.toml")
    result = mjgear.drop(design)
    h = result.history
    residual = h.corner_height[0] - h.settled_corner_height  # CORNERS: fwd_left, fwd_right, rear_left, rear_right
    assert np.isfinite(residual).all()
    assert 0.0 < residual[0] < corner_deflections(h)[h.phase == 0][:, 0].max()
