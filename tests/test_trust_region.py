"""The trust-region method (mjgear.optimize.trust_region) on stand-in models with known answers.

The analytic model (``mjgear.optimize.evaluation.analytic_metrics``) has its constrained optimum at
the corner clearance = 0.37 m, tread × height = 1 m² (n = 3.15970). Failures are exercised
with a stand-in whose simulation "diverges" next to its optimum.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mjgear.optimize import evaluation
from mjgear.errors import SimulationError
from mjgear.optimize.evaluation import DesignEvaluation
from mjgear.optimize.run import optimize
from mjgear.optimize.problem import problem_from_dict
from mjgear.optimize.trust_region import (
    ANGLE_ROUNDING,
    LENGTH_ROUNDING,
    REPLICATES,
    ROUNDING_ALLOWANCE,
    candidates_by_posterior_mean,
    round_design,
)

from test_optimize import EXACT_F, EXACT_X, analytic_problem


def test_trust_region_finds_the_known_constrained_optimum_in_few_drops(tmp_path):
    result = optimize(analytic_problem(method="trust-region"), run_dir=tmp_path / "tr", workers=1)
    assert result.success, result.message
    # the steps keep ROUNDING_ALLOWANCE (1e-4, normalized) on both active constraints:
    # height ≥ 0.37 (1 + 1e-4), tread ≤ (1 − 1e-4)/height; at the corner dn/dtread =
    # 8 (tread − 2.9) = −1.58 /m and tread moves by ≈ 5e-4 m: n within 1e-3 of the exact
    assert result.fun == pytest.approx(EXACT_F, abs=1e-3)
    np.testing.assert_allclose(result.x, EXACT_X, rtol=5e-4)
    # the recommendation is re-verified: REPLICATES real drops, feasible on their mean
    v = result.verification
    assert v is not None and v.feasible and v.replicates == REPLICATES
    assert v.objective_spread < 1e-6  # the analytic "noise" is 1e-7 sin(1e4 tread)
    assert result.fun == pytest.approx(v.objective_mean)
    # it pays: it reaches the optimum (within 1e-3) in fewer drops than the paper's pipeline
    # and plain SQP (the rest of its drops are restarts that confirm it, spending the budget)
    paper = optimize(analytic_problem(method="paper"), run_dir=tmp_path / "paper", workers=1)
    sqp = optimize(analytic_problem(method="sqp", sqp_iterations=30), run_dir=tmp_path / "sqp", workers=1)

    def drops_to_optimum(r) -> int:
        return next(i + 1 for i, h in enumerate(r.history) if h.feasible and h.objective <= EXACT_F + 1e-3)

    assert drops_to_optimum(result) <= 12
    assert drops_to_optimum(result) < drops_to_optimum(paper) and drops_to_optimum(result) < drops_to_optimum(sqp)
    assert result.nfev <= 30


def test_the_budget_is_planned_and_ends_in_a_verified_design(tmp_path):
    """``--budget N`` (trust region): the run plans N drops, verification included, and
    returns a re-verified design; a later resume goes on from the archive."""
    problem = analytic_problem(method="trust-region")
    planned = optimize(problem, run_dir=tmp_path, workers=1, budget=9)
    assert planned.nfev <= 9 and planned.verification is not None and planned.verification.feasible
    resumed = optimize(problem, run_dir=tmp_path, workers=1)
    assert resumed.nfev_cached >= 1 and resumed.fun <= planned.fun + 1e-12


def test_max_drops_bounds_the_run(tmp_path):
    result = optimize(analytic_problem(method="trust-region", max_drops=8), run_dir=tmp_path, workers=1)
    assert result.nfev <= 8 and result.verification is not None


def _diverging_before_the_optimum(design, case, settings):
    """n = 3 + 4 (tread − 2.5)² + 10 (height − 0.40)²; the simulation fails for tread >
    2.45 m, before the unconstrained optimum (as soft designs fail next to the best ones;
    the start is tread 2.2 m, height 0.45 m): the best design that runs is on the wall."""
    if design.tread > 2.45:
        raise SimulationError(f"stand-in diverged (tread = {design.tread:.4g} m > 2.45 m).")
    metrics = evaluation.analytic_metrics(design, case, settings)
    n = 3.0 + 4.0 * (design.tread - 2.5) ** 2 + 10.0 * (design.height - 0.40) ** 2
    metrics.update(load_factor=n, ground_load_factor=n - case.lift_ratio)
    return metrics


def test_failed_drops_are_a_hidden_constraint(tmp_path, monkeypatch):
    """The viability model keeps the steps on the side of the designs that ran: in 40 drops
    the run ends on the wall of failures with 11 distinct failed designs (measured; 18 with
    the viability model switched off, which the bound of 14 catches)."""
    monkeypatch.setitem(evaluation.MODEL_FUNCTIONS, "analytic", _diverging_before_the_optimum)
    problem = analytic_problem(method="trust-region", initial_radius=0.3, max_drops=40)
    result = optimize(problem, run_dir=tmp_path, workers=1)
    failed = {tuple(d.x) for d in result.history if not math.isfinite(d.objective)}  # distinct designs
    assert result.success, result.message
    assert 2.44 <= result.x[0] <= 2.45 and result.x[1] == pytest.approx(0.40, abs=0.01)
    # the best design that runs: n = 3 + 4 (2.45 − 2.5)² = 3.01 on the wall; within 2e-4
    # (measured 3.01003; accepting every step, without the ratio test, ends at 3.01071)
    assert result.fun <= 3.01 + 2e-4
    assert 1 <= len(failed) <= 14, len(failed)


def test_the_recommendation_is_by_posterior_mean_not_the_luckiest_drop():
    """With noisy drops the lowest raw value is biased low: over 10 seeds of 60 drops with
    noise σ = 0.05 on f = (u − 0.3)², the GP's posterior-mean pick lies truly lower than the
    luckiest drop in ≥ 8 seeds and by a factor ≥ 3 on average (measured: 9 of 10, 0.0015
    against 0.0093)."""
    problem = problem_from_dict({"name": "1d", "model": "analytic", "variables": {"names": ["tread"]}})
    true = lambda u: (u - 0.3) ** 2  # noqa: E731
    by_mean, luckiest = [], []
    for seed in range(10):
        rng = np.random.default_rng(seed)
        u = rng.random(60)
        noisy = true(u) + 0.05 * rng.standard_normal(u.size)
        history = [DesignEvaluation(problem.from_unit([ui]), (), float(f), np.array([1.0])) for ui, f in zip(u, noisy)]
        by_mean.append(true(problem.to_unit(candidates_by_posterior_mean(problem, history, seed)[0].x)[0]))
        luckiest.append(true(u[np.argmin(noisy)]))
    assert sum(a <= b for a, b in zip(by_mean, luckiest)) >= 8
    assert np.mean(by_mean) * 3 <= np.mean(luckiest)


def test_rounding_of_the_recommended_design():
    problem = problem_from_dict({"name": "r", "model": "analytic",
                                 "variables": {"names": ["tread", "height", "fwd_inclination"]}})
    x = np.array([2.1234567891, 0.41234567891, 0.0123456789])
    rounded = round_design(problem, x)
    assert rounded[0] == pytest.approx(2.12346, abs=1e-12) and rounded[1] == pytest.approx(0.41235, abs=1e-12)
    assert abs(rounded[2] - x[2]) <= ANGLE_ROUNDING / 2 and abs(rounded[0] - x[0]) <= LENGTH_ROUNDING / 2
    # on the tread × height = 1 m² bound, the nearest values break it: rounded the other way
    on_bound = np.array([2.1825685504202323, 1.0 / 2.1825685504202323, 0.0])
    assert np.prod(np.round(on_bound[:2], 5)) > 1.0  # the nearest grid values break the bound
    fixed = round_design(problem, on_bound)
    assert problem.geometry_margins(fixed)[0] >= 0.0
    assert np.max(np.abs(fixed[:2] - on_bound[:2])) <= LENGTH_ROUNDING
    assert ROUNDING_ALLOWANCE > 2 * LENGTH_ROUNDING * (2.18 + 0.46) / 1.0  # the steps leave room for it
