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
  Their max strain is within 3 % (measured ≤ 2.4 %): MuJoCo's friction itself moves it by
  ±2 % under any change of the numerics (2.0 % between β and β/2 on the old model), which
  is why it was replaced. The default's friction
  law moves it (reference drop: load factor −0.9 %, deflections −3.9 %, max strain −5.2 %;
  its skids dissipate 55 % more, what Coulomb friction says); that change is judged
  against independent solutions in tests/test_friction.py, as the issue asks.
* The static unloading against the dynamic one it replaces: residual deflections within
  0.5 mm (the issue's bar; measured ≤ 0.41 mm).
"""

from __future__ import annotations

import dataclasses

import pytest

import mjgear
from mjgear.geometry import ModelSettings
from mjgear.io import read_json, resource_path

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
    assert metrics.max_strain == pytest.approx(reference["max_strain"], rel=0.03)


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


@pytest.mark.slow
def test_a_drop_whose_welds_go_unstable_runs_again_at_a_smaller_step(monkeypatch):
    """A task-1 DOE design (a 12 mm last element under the rear saddle's weld): at the
    default step the weld pumps energy in (844 % of the input by t = 0.025 s); the drop is
    run again at a smaller step (half or a quarter: this design needs one or the other
    with the last digits of its TOML) and succeeds. Without the retry it fails, saying the
    welds did it."""
    from mjgear import simulate
    from mjgear.mjcf import gear_model

    design = mjgear.GearDesign.from_toml(DESIGNS / "weld-unstable-2025kg.toml")
    result = mjgear.drop(design)
    step = gear_model(design, symmetric=True).timestep
    assert any(result.history.timestep == pytest.approx(f * step, rel=1e-12) for f in (0.5, 0.25))
    assert result.metrics.energy_error < 0.01
    monkeypatch.setattr(simulate, "WELD_RETRY_FACTORS", (1.0,))
    with pytest.raises(mjgear.SimulationError, match="welds put"):
        mjgear.drop(design)


@pytest.mark.slow
def test_the_static_unloading_converges_on_a_self_stressed_design():
    # a task-1 design whose loop carries large internal forces after yielding: the
    # Gauss–Newton steps (the joints' stiffness alone) stalled at 1e-5; the full tangent
    # (mjgear.unloading._tangent) converges (measured: 18 iterations)
    design = mjgear.GearDesign.from_toml(DESIGNS / "slow-unloading-2025kg.toml")
    metrics = mjgear.drop(design).metrics
    assert 0.0 < metrics.residual_deflection_fwd < metrics.deflection_fwd
