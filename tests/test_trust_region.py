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
    the run ends on the wall of failures. Measured 2026-12-24 (one BLAS thread): 3.010045 with
    15 distinct failed designs; the hand mutants end at 3.011935 with 19 (the viability model
    ignored) and at 3.010708 with 8 (every step accepted). The path moves with round-off (with
    the BLAS's default threads: 3.010020, 14 failed), so the bounds sit between."""
    monkeypatch.setitem(evaluation.MODEL_FUNCTIONS, "analytic", _diverging_before_the_optimum)
    problem = analytic_problem(method="trust-region", initial_radius=0.3, max_drops=40)
    result = optimize(problem, run_dir=tmp_path, workers=1)
    failed = {tuple(d.x) for d in result.history if not math.isfinite(d.objective)}  # distinct designs
    assert result.success, result.message
    assert 2.44 <= result.x[0] <= 2.45 and result.x[1] == pytest.approx(0.40, abs=0.01)
    # the best design that runs: n = 3 + 4 (2.45 − 2.5)² = 3.01 on the wall; within 2e-4
    assert result.fun <= 3.01 + 2e-4
    assert 1 <= len(failed) <= 18, len(failed)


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


# --------------------------------------------------------------------------- budgets (issue #28)
def test_a_resumed_run_with_the_same_budget_replays_the_same_run(tmp_path):
    """A budget counts the run's drops, those in its archive included: the same budget on the
    same run directory replays the run from its archive (no new drop, the same design)."""
    problem = analytic_problem(method="trust-region")
    first = optimize(problem, run_dir=tmp_path, workers=1, budget=9)
    again = optimize(problem, run_dir=tmp_path, workers=1, budget=9)
    assert first.nfev <= 9 and again.nfev == 0 and again.nfev_cached >= 1
    np.testing.assert_array_equal(again.x, first.x)
    assert again.fun == first.fun
    more = optimize(problem, run_dir=tmp_path, workers=1, budget=12)
    # 12 in all: the start and its 2-point stencil come from the archive, at most 9 are new (a
    # larger budget plans the rest anew: the first run's re-verification came earlier)
    assert 1 <= more.nfev <= 9 and more.nfev_cached >= 3


def test_a_budget_too_small_to_start_warns_with_its_plan_and_shows_against_itself(tmp_path):
    """Two variables: the trust region needs 1 + 2 + 3 + 1 = 7 drops for one model step. With 5
    it warns what it does instead (the start, one stencil point, three re-verification drops),
    the progress bar counts to 5, and the result is not worse than the start."""
    import io

    from mjgear.errors import BudgetWarning
    from mjgear.optimize.evaluation import Progress

    stream = io.StringIO()
    expected = ("A budget of 5 drops is below the 7 the trust region needs for one model step (the start design, its "
                "2-point coordinate stencil, 3 re-verification drops and the step). With 5 it runs the start and 1 of "
                "the 2 stencil points, then re-verifies the best of them (3 drops): the result moves from the start "
                "along at most one of the 1 variable sampled, and is never worse than a feasible start. Give --budget 7 or "
                "more.")
    with pytest.warns(BudgetWarning) as record:
        result = optimize(analytic_problem(method="trust-region"), run_dir=tmp_path, workers=1, budget=5,
                          progress=Progress(5, "load_factor", stream=stream))
    assert str(record[0].message) == expected
    # not worse than the start: here the start itself, its re-verified mean within the analytic
    # model's 1e-7 "noise" of its own drop
    assert result.nfev <= 5 and result.fun <= result.initial.objective + 1e-7
    assert "/5 drops" in stream.getvalue() and "/6 drops" not in stream.getvalue()
    with pytest.warns(BudgetWarning, match="With 1 it runs the start and no re-verification: the result is the start"):
        optimize(analytic_problem(method="trust-region"), run_dir=tmp_path / "one", workers=1, budget=1)
    with pytest.warns(BudgetWarning, match=r"With 4 it runs the start and re-verifies it \(3 drops\): the result is the "
                                           "start design"):
        optimize(analytic_problem(method="trust-region"), run_dir=tmp_path / "four", workers=1, budget=4)
    from mjgear.optimize.run import short_budget_plan

    assert short_budget_plan(analytic_problem(method="trust-region"), 7) == ""
    sqp = short_budget_plan(analytic_problem(method="sqp"), 4)
    assert sqp == ("A budget of 4 drops is below the 9 method 'sqp' needs for its first SQP iteration (the start "
                   "design, 4 noise probes and a 4-drop finite-difference gradient). With 4 it stops before that iteration "
                   "with the best design evaluated (the start included). Give --budget 9 or more.")
    assert short_budget_plan(analytic_problem(method="sqp"), 9) == ""


def _evaluation(objective: float, margin: float = 1.0, x: float = 2.2) -> DesignEvaluation:
    return DesignEvaluation(np.array([x, 0.45]), (), objective, np.array([margin]))


def test_the_recommendation_is_never_worse_than_a_feasible_start():
    """not_worse_than_start: the re-verified design where it is feasible and no worse than the
    start's drop; else the start (its own drop its verification), and the run's message says
    why; an infeasible start recommends nothing in its place."""
    from types import SimpleNamespace

    from mjgear.optimize.trust_region import Verification, not_worse_than_start

    start, other = _evaluation(4.3795), _evaluation(4.3, x=2.3)

    def run(*history):
        return SimpleNamespace(evaluator=SimpleNamespace(history=list(history)), message="drops spent")

    def verified(objective: float, feasible: bool = True) -> Verification:
        return Verification(other.x, objective, 0.0, np.array([1.0]), feasible, REPLICATES)

    better = (other, verified(4.3))
    assert not_worse_than_start(run(start, other), better) is better
    r = run(start, other)
    chosen, v = not_worse_than_start(r, (other, verified(4.3815)))
    assert chosen is start and v.objective_mean == 4.3795 and v.replicates == 1 and v.feasible
    assert r.message == ("drops spent; the start design is recommended (the best re-verified design reads 4.3815, the "
                         "start 4.3795)")
    r = run(start, other)
    assert not_worse_than_start(r, (other, verified(4.0, feasible=False)))[0] is start
    assert r.message.endswith("(its re-verification is not feasible)")
    r = run(start)
    assert not_worse_than_start(r, None)[0] is start and r.message.endswith("(no design was re-verified)")
    own = (start, Verification(start.x, 4.38, 0.0, np.array([-0.1]), False, REPLICATES))
    assert not_worse_than_start(run(start, other), own) is own  # the start's own re-verification stands
    infeasible = _evaluation(3.0, margin=-0.5)
    worse = (other, verified(5.0))
    assert not_worse_than_start(run(infeasible, other), worse) is worse
    assert not_worse_than_start(run(), None) is None


def test_a_run_directory_keeps_its_budget_for_a_resume(tmp_path):
    """optimize keeps the run's budget in DIR/budget (under the run's lock); run_budget (mjgear
    optimize) reads it: a new run takes --budget, one that goes on keeps the stored budget (the
    run's drops, its archive's included) unless --budget sets another; a run started without one
    has none; a damaged file is an error that says what to do."""
    from mjgear.optimize.run import BUDGET_FILE, archived_drops, run_budget

    assert run_budget(tmp_path, 12, continuing=False) == (12, "")
    assert not (tmp_path / BUDGET_FILE).exists()  # nothing written before the run holds its lock
    optimize(analytic_problem(method="trust-region"), run_dir=tmp_path, workers=1, budget=12)
    assert (tmp_path / BUDGET_FILE).read_text() == "12\n"
    archived = archived_drops(tmp_path)
    assert 3 <= archived <= 12
    assert run_budget(tmp_path, None, continuing=True) == (
        12, f"budget: the 12 drops the run was started with, {archived} of them in its archive (--budget N sets another, "
            "in all)")
    assert run_budget(tmp_path, 20, continuing=True) == (
        20, f"budget: 20 drops in all, the {archived} in the run's archive included (it was started with a budget of 12)")
    free = tmp_path / "free"
    optimize(analytic_problem(method="trust-region", max_drops=6), run_dir=free, workers=1)
    assert (free / BUDGET_FILE).read_text() == "none\n"
    assert run_budget(free, None, continuing=True) == (
        None, "budget: none, as the run was started (--budget N limits it to N drops in all)")
    assert run_budget(free, 9, continuing=True)[1].endswith("(it was started with no budget)")
    assert archived_drops(tmp_path / "nothing") == 0
    (free / BUDGET_FILE).write_text("many\n")
    with pytest.raises(ValueError, match="budget holds 'many', not a number of drops: give --budget N"):
        run_budget(free, None, continuing=True)


def _mesh_sensitive(design, case, settings):
    """The analytic stand-in as a "drop" whose clearance reads 2 mm lower on a mesh twice as fine
    (as the trust region's optima do, issue #25)."""
    metrics = evaluation.analytic_metrics(design, case, settings)
    metrics["clearance"] = design.height - 0.002 * (settings.subdivision - 1)
    metrics["governing_member"] = "fwd_L"  # what a drop's record holds beyond the stand-in's
    metrics["strain_distributions"] = {m: {"arc_length": [0.0, 1.0], "strain": [0.01, 0.015]}
                                       for m in ("fwd_L", "fwd_R", "rear_L", "rear_R")}
    return metrics


def test_the_recommended_design_is_dropped_again_on_a_mesh_twice_as_fine(tmp_path, monkeypatch):
    """Drop problems: the recommendation is dropped once more in every case with every element
    split in two (beyond the budget), and the result says whether it still holds there. The
    optimum sits on clearance = 0.37 m, which the finer mesh reads 2 mm lower: reported NOT
    feasible, by name and value, in the result, result.json and the CLI's summary."""
    import io

    from mjgear.cli import _refined_summary
    from mjgear.optimize.run import save_result

    monkeypatch.setitem(evaluation.MODEL_FUNCTIONS, "drop", _mesh_sensitive)
    problem = problem_from_dict({"name": "mesh", "model": "drop", "formulation": "n_min",
                                 "variables": {"names": ["tread", "height"]},
                                 "optimizer": {"method": "trust-region", "max_drops": 30}})
    result = optimize(problem, run_dir=tmp_path, workers=1, budget=30)
    assert result.success and result.verification.feasible
    refined = result.refined
    assert refined is not None and refined.subdivision == 2 and not refined.feasible
    assert refined.evaluation.metric("clearance", "min") == pytest.approx(result.x[1] - 0.002, abs=1e-12)
    assert result.nfev <= 30  # the check on the finer mesh is not among the method's drops
    text = io.StringIO()
    _refined_summary(refined, problem, text)
    assert "on a mesh twice as fine" in text.getvalue() and "NOT feasible: clearance 368" in text.getvalue()
    assert "against 370 mm" in text.getvalue()
    save_result(result, problem, tmp_path)
    from mjgear.io import read_json

    stored = read_json(tmp_path / "result.json")["result"]["refined"]
    assert stored["subdivision"] == 2 and stored["feasible"] is False
    assert stored["constraints"]["clearance ≥ 0.37"]["margin"] < 0
    analytic = optimize(analytic_problem(method="trust-region", max_drops=8), run_dir=tmp_path / "a", workers=1)
    assert analytic.refined is None  # a model without a mesh
