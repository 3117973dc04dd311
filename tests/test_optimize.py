"""The optimization pipeline: problems, archive, surrogates, SQP, resume, failures, parallel paths.

Most tests use the analytic stand-in model (``mjgear.optimize.evaluation.analytic_metrics``), whose
constrained optimum is known in closed form; one runs the whole pipeline on real drops.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import json
import math
import os
import signal
import sqlite3
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from mjgear.optimize.archive import Archive, Evaluation, evaluation_key
from mjgear.gear.design import PARAMETERS, GearDesign, paper_design_variables
from mjgear.optimize.evaluation import Evaluator, analytic_metrics, archive_key, combine
from mjgear.gear.geometry import ModelSettings
from mjgear.simulation.metrics import METRICS_VERSION
from mjgear.optimize.run import optimize
from mjgear.optimize.problem import PAPER_CONSTRAINTS, evaluate_expression, load_problem, problem_from_dict
from mjgear.simulation.cases import DropCase
from mjgear.optimize.surrogate import Surrogate

REPO = Path(__file__).resolve().parents[1]
# closed-form optimum of the analytic problem: the corner clearance = 0.37, tread·height = 1
EXACT_X = np.array([1.0 / 0.37, 0.37])
EXACT_F = 3.0 + 4.0 * (1.0 / 0.37 - 2.9) ** 2 + 10.0 * 0.02**2


METHODS = ("trust-region", "paper", "sqp")


def analytic_problem(**optimizer):
    """The analytic stand-in; the paper's pipeline unless ``method`` says otherwise."""
    settings = {"method": "paper", "doe_size": 10, "sqp_iterations": 15, "sqp_tolerance": 1e-9}
    settings.update(optimizer)
    return problem_from_dict({
        "name": "analytic", "model": "analytic", "formulation": "n_min",
        "variables": {"names": ["tread", "height"]}, "optimizer": settings,
    })


def archive_rows(path: Path) -> list[tuple]:
    with Archive(path) as archive:
        return archive.rows()


# --------------------------------------------------------------------------- the analytic optimum
def test_pipeline_finds_the_known_constrained_optimum(tmp_path):
    result = optimize(analytic_problem(), run_dir=tmp_path, workers=1)
    assert result.success, result.message
    # forward differences with the smallest step (1 % of the box) leave SLSQP within
    # O(h²) of the corner: 1e-4 in n (3e-5 relative), 1e-3 relative in the variables
    assert result.fun == pytest.approx(EXACT_F, abs=1e-4)
    np.testing.assert_allclose(result.x, EXACT_X, rtol=1e-3)
    assert result.best.feasible
    assert set(result.accuracy) == {"load_factor", "clearance", "delta_deflection", "max_strain"}
    # the load factor is a quadratic: the GP reproduces it well (LOO R² close to 1)
    assert result.accuracy["load_factor"].r2 > 0.95
    # the analytic model carries 1e-7 sin(1e4 tread) of "noise": the probe's points are
    # 2.8 mm of tread apart (28 rad of the sine), so it sees a scatter of ~1e-7/√2
    assert 1e-8 < result.noise["load_factor_noise"] < 3e-7
    assert result.noise["clearance_noise"] < 1e-12  # clearance = height exactly
    assert result.noise["fd_step"] == pytest.approx(0.01)  # tiny noise: the smallest step


def test_plain_sqp_without_surrogate_finds_it_too(tmp_path):
    result = optimize(analytic_problem(method="sqp", sqp_iterations=30), run_dir=tmp_path, workers=1)
    assert result.fun == pytest.approx(EXACT_F, abs=1e-4)
    assert all(r.stage in ("start", "noise", "sqp", "verify") for r in result.history)


def test_failing_evaluations_are_archived_and_skipped(tmp_path):
    # the analytic model "diverges" for tread > 2.95 m; the LHS over [1.6, 3.0] m hits it
    result = optimize(analytic_problem(doe_size=30), run_dir=tmp_path, workers=1)
    with Archive(tmp_path / "archive.sqlite") as archive:
        failed = [e for e in archive if not e.ok]
    assert failed, "the design of experiments should include diverging designs"
    assert all("SimulationError" in e.message and "diverged" in e.message for e in failed)
    assert all(e.metrics is None for e in failed)
    assert result.success and result.fun == pytest.approx(EXACT_F, abs=1e-4)


def test_invalid_geometry_is_a_failed_design_not_an_exception(tmp_path):
    from mjgear.optimize.evaluation import Evaluator

    with Archive(tmp_path / "archive.sqlite") as archive:
        # a wall below the 1.5 mm minimum cannot be built: failed, infeasible, nothing run
        bad = problem_from_dict({"model": "analytic", "variables": {"names": ["inner_diameter"]}})
        evaluator = Evaluator(bad, archive)
        (result,) = evaluator.evaluate([np.array([0.0745])])
        assert not result.ok and not result.feasible and "wall" in result.message
        assert evaluator.new_evaluations == 0


# --------------------------------------------------------------------------- archive, cache, resume
@pytest.mark.parametrize("method", METHODS)
def test_identical_designs_are_never_simulated_twice(tmp_path, method):
    problem = analytic_problem(method=method)
    first = optimize(problem, run_dir=tmp_path, workers=1)
    second = optimize(problem, run_dir=tmp_path, workers=1)
    assert first.nfev > 0 and second.nfev == 0
    assert second.nfev_cached >= first.nfev
    assert second.fun == first.fun
    np.testing.assert_array_equal(second.x, first.x)


@pytest.mark.parametrize("method", ["paper", "sqp"])  # the trust region plans its budget: test_trust_region.py
def test_resume_after_a_budget_stop_redoes_nothing(tmp_path, method):
    problem = analytic_problem(method=method)
    whole = optimize(problem, run_dir=tmp_path / "whole", workers=1)
    from mjgear.errors import BudgetWarning

    with pytest.warns(BudgetWarning, match=f"A budget of 7 drops is below the .* method '{method}' needs for its first "
                                           "SQP iteration"):
        stopped = optimize(problem, run_dir=tmp_path / "parts", workers=1, budget=7)
    assert stopped.nfev == 7 and not stopped.success and "budget" in stopped.message
    resumed = optimize(problem, run_dir=tmp_path / "parts", workers=1)
    assert resumed.nfev == whole.nfev - 7
    assert archive_rows(tmp_path / "parts" / "archive.sqlite") == archive_rows(tmp_path / "whole" / "archive.sqlite")
    assert resumed.fun == whole.fun


KILL_STAGE = {"paper": "screening", "trust-region": "tr 3"}
"""Where the killed run dies: after the paper pipeline's DOE, in the trust region's third iteration."""


def _killed_run(run_dir: str, method: str) -> None:
    """Child process: run the analytic problem and die by SIGKILL at KILL_STAGE (no cleanup)."""
    def kill(state):
        if state.stage.startswith(KILL_STAGE[method]):
            os.kill(os.getpid(), signal.SIGKILL)

    optimize(analytic_problem(method=method), run_dir=run_dir, workers=1, callback=kill)


@pytest.mark.parametrize(("method", "least_done"), [("paper", 11), ("trust-region", 5)])
def test_resume_after_a_killed_process(tmp_path, run_until_killed, method, least_done):
    assert run_until_killed(_killed_run, (str(tmp_path), method)) == -signal.SIGKILL
    with sqlite3.connect(tmp_path / "archive.sqlite") as connection:  # not corrupted
        assert connection.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    done = len(archive_rows(tmp_path / "archive.sqlite"))
    # committed before the kill: the start design and the 10 DOE points; or the start,
    # the stencil (2) and the steps of two trust-region iterations
    assert done >= least_done
    whole = optimize(analytic_problem(method=method), run_dir=tmp_path / "whole", workers=1)
    resumed = optimize(analytic_problem(method=method), run_dir=tmp_path, workers=1)
    assert resumed.nfev == whole.nfev - done
    assert resumed.fun == whole.fun
    assert archive_rows(tmp_path / "archive.sqlite") == archive_rows(tmp_path / "whole" / "archive.sqlite")


def test_callback_stops_the_run_with_the_best_so_far(tmp_path):
    stages = []

    def stop_after_doe(state):
        stages.append(state.stage)
        return state.stage == "doe"

    result = optimize(analytic_problem(), run_dir=tmp_path, workers=1, callback=stop_after_doe)
    assert stages == ["start", "doe"]
    assert not result.success and "callback" in result.message
    assert result.nfev == 11 and result.best.feasible


def test_archive_key_is_a_hash_of_design_case_and_settings():
    problem = analytic_problem()
    design = problem.start.to_dict()
    case = problem.cases[0].to_dict()
    key = evaluation_key("drop", design, case, {"element_length": 0.12})
    assert key == evaluation_key("drop", dict(reversed(list(design.items()))), case, {"element_length": 0.12})
    assert key != evaluation_key("drop", design, case, {"element_length": 0.06})
    assert key != evaluation_key("analytic", design, case, {"element_length": 0.12})
    assert len(key) == 64


def _another(name: str, value):
    """A different valid value of a design, case or settings field."""
    special = {"duration": 0.5, "timestep": 5e-5, "moment_curvature_method": "cozzone", "attachment": "clamped",
               "material": "Al2024-T3", "skid_material": "Al2024-T3", "unloading": "dynamic", "symmetry": "full",
               "friction_model": "mujoco", "cone": "elliptic", "ground_under": "left", "solver": "PGS",
               "plastic_zone": "midpoint", "friction_point": "axis"}
    if name in special:
        return special[name]
    if isinstance(value, bool):
        return not value
    if isinstance(value, int):
        return value + 1
    if isinstance(value, float):
        return value * 1.01 if value else 0.01
    if isinstance(value, str):
        return value + "-changed"
    raise AssertionError(f"no other value for {name} = {value!r}")


def _changed_design(name: str) -> GearDesign:
    """The reference design with one parameter moved by 1e-6 relative (up, or down if up is invalid)."""
    value = getattr(GearDesign(), name)
    if isinstance(value, str):
        return dataclasses.replace(GearDesign(), **{name: _another(name, value)})
    for factor in (1.0 + 1e-6, 1.0 - 1e-6):
        try:
            return dataclasses.replace(GearDesign(), **{name: value * factor if value else 1e-6})
        except ValueError:
            continue
    raise AssertionError(f"{name} = {value} cannot move by 1e-6")


def test_any_change_of_design_case_settings_or_metrics_version_gives_a_new_key(monkeypatch):
    """``archive_key`` is what the Evaluator hashes: every field of the design (each of its
    parameters moved by 1e-6, and its names), of the drop case and of the model settings,
    the evaluation model and METRICS_VERSION enter the key."""
    from mjgear.optimize import evaluation

    design, case, settings = GearDesign().to_dict(), DropCase().to_dict(), dataclasses.asdict(ModelSettings())
    keys = {"baseline": archive_key("drop", design, case, settings), "model": archive_key("analytic", design, case, settings)}
    names = [p.name for p in PARAMETERS] + ["name", "material", "skid_material", "attachment"]
    for name in names:
        keys[f"design.{name}"] = archive_key("drop", _changed_design(name).to_dict(), case, settings)
    for field in dataclasses.fields(DropCase):
        changed = dataclasses.replace(DropCase(), **{field.name: _another(field.name, getattr(DropCase(), field.name))})
        keys[f"case.{field.name}"] = archive_key("drop", design, changed.to_dict(), settings)
    for field in dataclasses.fields(ModelSettings):
        changed = dataclasses.replace(ModelSettings(), **{field.name: _another(field.name, getattr(ModelSettings(), field.name))})
        keys[f"settings.{field.name}"] = archive_key("drop", design, case, dataclasses.asdict(changed))
    monkeypatch.setattr(evaluation, "METRICS_VERSION", METRICS_VERSION + 1)
    keys["metrics_version"] = archive_key("drop", design, case, settings)
    # every variant has its own key: none collides with the baseline or with another
    repeated = {k: v for k, v in keys.items() if list(keys.values()).count(v) > 1}
    assert not repeated, sorted(repeated)
    assert len(keys) == 2 + len(names) + len(dataclasses.fields(DropCase)) + len(dataclasses.fields(ModelSettings)) + 1


def test_the_evaluator_runs_a_design_again_after_any_change_of_what_determines_it(tmp_path, monkeypatch):
    """Through the Evaluator (the key it builds itself): the same problem is served from the
    archive; a changed design, drop case, model setting or METRICS_VERSION is run again (the
    evaluation model is in the key test above: a "drop" here would be a real drop)."""
    from mjgear.optimize import evaluation

    base = {"name": "analytic", "model": "analytic", "variables": {"names": ["tread", "height"]}}
    x = np.array([2.2, 0.45])

    with Archive(tmp_path / "archive.sqlite") as archive:
        def new_drops(changes: dict, point: np.ndarray = x) -> int:
            evaluator = Evaluator(problem_from_dict({**base, **changes}), archive)
            evaluator.evaluate([point])
            return evaluator.new_evaluations

        assert new_drops({}) == 1
        assert new_drops({}) == 0  # identical: from the archive
        assert new_drops({}, np.array([2.2, 0.46])) == 1  # a design variable
        assert new_drops({"fixed": {"mass": 2025.0}}) == 1  # a fixed design parameter
        assert new_drops({"cases": [{"sink_speed": 2.2}]}) == 1  # the drop case
        assert new_drops({"cases": [{"friction": 0.3}]}) == 1
        assert new_drops({"settings": {"element_length": 0.06}}) == 1  # the model settings
        rows = archive.rows()
        # the archived key is archive_key of the archived model, design, case and settings
        for key, model, design, case, settings, *_ in rows:
            assert key == archive_key(model, json.loads(design), json.loads(case), json.loads(settings))
        monkeypatch.setattr(evaluation, "METRICS_VERSION", METRICS_VERSION + 1)
        assert new_drops({}) == 1  # new metric definitions: archived metrics are not reused
        assert len(archive) == len(rows) + 1


# --------------------------------------------------------------------------- several drop cases
def three_case_problem():
    """strain_uniformity over three drop cases: objective strain_variation, constraints
    clearance ≥ 0.37 (a min), Δδ ≤ 0.025, ε_max ≤ 0.022, n ≤ 3.5 (max) and tread·height ≤ 1."""
    return problem_from_dict({
        "model": "analytic", "formulation": "strain_uniformity", "variables": {"names": ["tread", "height"]},
        "cases": [{"sink_speed": 2.0}, {"sink_speed": 2.4}, {"sink_speed": 1.6, "roll": 0.05}],
    })


def case_evaluation(case: DropCase, **metrics) -> Evaluation:
    return Evaluation(key=str(case), status="ok", message="", metrics=metrics, wall_time=1.0, design={},
                      case=case.to_dict())


# each metric is worst in a different case: the worst of one case must not stand for another's
THREE_CASES = {
    "strain_variation": (0.004, 0.003, 0.002),  # largest in case 0
    "clearance": (0.40, 0.375, 0.39),  # smallest in case 1
    "delta_deflection": (0.010, 0.012, 0.024),  # largest in case 2
    "max_strain": (0.015, 0.021, 0.018),  # largest in case 1
    "load_factor": (3.45, 3.2, 3.3),  # largest in case 0
}


def three_case_evaluations(problem, values=THREE_CASES):
    return [case_evaluation(case, **{m: v[i] for m, v in values.items()}) for i, case in enumerate(problem.cases)]


def test_several_cases_take_the_worst_objective_and_the_worst_margin_of_each_constraint():
    problem = three_case_problem()
    assert [c.metric for c in problem.metric_constraints] == ["clearance", "delta_deflection", "max_strain", "load_factor"]
    x = np.array([2.2, 0.45])
    result = combine(problem, x, three_case_evaluations(problem))
    assert result.ok and result.feasible
    assert result.objective == 0.004  # the largest strain variation (case 0), not the smallest 0.002
    expected = [
        (0.375 - 0.37) / 0.37,  # min constraint: the smallest clearance (case 1)
        (0.025 - 0.024) / 0.025,  # max constraint: the largest Δδ (case 2)
        (0.022 - 0.021) / 0.022,  # the largest ε_max (case 1)
        (3.5 - 3.45) / 3.5,  # the largest load factor (case 0)
        1.0 - 2.2 * 0.45,  # geometry: tread · height ≤ 1 m², no case
    ]
    # the margins are these differences divided by the bound: a few ulps of round-off
    np.testing.assert_allclose(result.margins, expected, rtol=1e-12)
    assert result.metric("clearance", "min") == 0.375 and result.metric("clearance") == 0.40
    assert result.metric("max_strain") == 0.021 and result.metric("max_strain", "min") == 0.015
    assert result.metric("load_factor") == 3.45


def test_one_violating_case_makes_the_design_infeasible():
    problem = three_case_problem()
    for metric, case, value in (("clearance", 2, 0.36), ("delta_deflection", 0, 0.026), ("load_factor", 1, 3.6)):
        values = {m: list(v) for m, v in THREE_CASES.items()}
        values[metric][case] = value
        result = combine(problem, np.array([2.2, 0.45]), three_case_evaluations(problem, values))
        assert result.ok and not result.feasible, metric
        index = [c.metric for c in problem.metric_constraints].index(metric)
        margin = problem.metric_constraints[index].margin(value)
        assert margin < 0 and result.margins[index] == margin
        assert result.violation == pytest.approx(-margin, rel=1e-12)  # the only violated constraint


def test_a_failed_case_fails_the_design():
    problem = three_case_problem()
    evaluations = three_case_evaluations(problem)
    evaluations[1] = dataclasses.replace(evaluations[1], status="failed", metrics=None,
                                         message="SimulationError: diverged at t = 0.2 s")
    result = combine(problem, np.array([2.2, 0.45]), evaluations)
    assert math.isnan(result.objective)
    assert result.margins.shape == (5,) and np.all(result.margins == -np.inf)  # geometry included
    assert not result.ok and not result.feasible and result.violation == math.inf
    assert result.message == "SimulationError: diverged at t = 0.2 s"
    # a metric missing from one case (None: not finite in the drop) is unknown, not skipped,
    # whichever case lacks it
    for case in range(3):
        values = {m: list(v) for m, v in THREE_CASES.items()}
        values["strain_variation"][case] = None
        values["clearance"][case] = None
        result = combine(problem, np.array([2.2, 0.45]), three_case_evaluations(problem, values))
        assert math.isnan(result.objective), case
        assert math.isnan(result.metric("strain_variation")) and math.isnan(result.metric("clearance", "min"))
        assert result.margins[0] == -np.inf and not result.feasible


def test_a_failed_landing_in_any_case_makes_the_design_infeasible():
    """Metrics that satisfy every constraint, but one case's landing failed (its fuselage
    reached the ground): the design is infeasible, and says why."""
    problem = three_case_problem()
    for case in range(3):
        evaluations = three_case_evaluations(problem)
        failure = "the fuselage reaches the ground (belly point 1) at t = 0.1200 s"
        evaluations[case] = dataclasses.replace(evaluations[case], metrics={**evaluations[case].metrics,
                                                                            "failure": failure, "failure_time": 0.12})
        result = combine(problem, np.array([2.2, 0.45]), evaluations)
        assert not result.ok and not result.feasible and result.violation == math.inf, case
        assert np.all(result.margins == -np.inf) and result.message == f"landing failed: {failure}"
    # a landing that held (failure '') is a normal evaluation
    evaluations = [dataclasses.replace(e, metrics={**e.metrics, "failure": "", "failure_time": None})
                   for e in three_case_evaluations(problem)]
    assert combine(problem, np.array([2.2, 0.45]), evaluations).feasible


def test_the_evaluator_runs_every_case_of_every_design(tmp_path):
    problem = three_case_problem()
    with Archive(tmp_path / "archive.sqlite") as archive:
        evaluator = Evaluator(problem, archive)
        results = evaluator.evaluate([np.array([2.2, 0.45]), np.array([2.0, 0.4])])
        assert evaluator.new_evaluations == 6 and len(archive) == 6
        for result in results:
            assert [e.case for e in result.evaluations] == [c.to_dict() for c in problem.cases]


# --------------------------------------------------------------------------- parallel paths
class ReverseCompletingExecutor(concurrent.futures.Executor):
    """An executor whose futures complete in the reverse of their submission order.

    Each submission runs in its own thread; future i completes only after future i + 1,
    and the last of a batch of ``batch`` submissions 0.2 s after it was submitted (time for
    the caller to start waiting, so that a caller that took results in completion order,
    e.g. ``as_completed``, would see them last to first).
    """

    def __init__(self, batch: int) -> None:
        self.batch = batch
        self.completed: list[int] = []  # submission indices in completion order
        self._done = [threading.Event() for _ in range(batch)]
        self._submitted = 0

    def submit(self, fn, /, *args, **kwargs):
        index = self._submitted
        self._submitted += 1
        future: concurrent.futures.Future = concurrent.futures.Future()

        def work() -> None:
            result = fn(*args, **kwargs)
            if index + 1 < self.batch:
                released = self._done[index + 1].wait(30.0)
            else:
                time.sleep(0.2)
                released = True
            if not released:
                future.set_exception(RuntimeError(f"submission {index + 1} of {self.batch} never came"))
            else:
                self.completed.append(index)
                future.set_result(result)
            self._done[index].set()

        threading.Thread(target=work, daemon=True).start()
        return future


def test_archive_follows_the_submission_order_when_futures_complete_in_reverse(tmp_path):
    problem = analytic_problem()
    treads = [1.9, 2.0, 2.1, 2.2, 2.3]  # one drop case: one evaluation per point, all new
    executor = ReverseCompletingExecutor(batch=len(treads))
    with Archive(tmp_path / "archive.sqlite") as archive:
        Evaluator(problem, archive, executor=executor).evaluate([np.array([t, 0.45]) for t in treads])
        rows = archive.rows()
        iterated = [e.sequence for e in archive]
    assert executor.completed == [4, 3, 2, 1, 0]  # the stub did finish them last to first
    # rows() and iteration are in archive order: the sequence column counts 1, 2, ... in the
    # order the designs were submitted, whatever order they finished in
    assert [r[9] for r in rows] == iterated == [1, 2, 3, 4, 5]
    assert [json.loads(r[2])["parameters"]["tread"]["value"] for r in rows] == treads


@pytest.mark.parametrize("method", METHODS)
def test_process_pool_writes_the_same_archive_as_in_process(tmp_path, method):
    problem = analytic_problem(method=method, doe_size=6, sqp_iterations=4)
    local = optimize(problem, run_dir=tmp_path / "local", workers=1)
    pooled = optimize(problem, run_dir=tmp_path / "pool", workers=2)
    assert archive_rows(tmp_path / "local" / "archive.sqlite") == archive_rows(tmp_path / "pool" / "archive.sqlite")
    assert pooled.fun == local.fun


@pytest.mark.slow
@pytest.mark.parametrize("method", ["trust-region", "paper"])
def test_dask_cluster_writes_the_same_archive_as_the_local_path(tmp_path, method):
    distributed = pytest.importorskip("distributed")
    problem = analytic_problem(method=method, doe_size=6, sqp_iterations=4)
    local = optimize(problem, run_dir=tmp_path / "local", workers=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        remote = optimize(problem, run_dir=tmp_path / "dask", executor=client.get_executor())
    assert archive_rows(tmp_path / "local" / "archive.sqlite") == archive_rows(tmp_path / "dask" / "archive.sqlite")
    assert remote.fun == local.fun


# --------------------------------------------------------------------------- surrogates
def test_the_surrogates_fast_posterior_is_scikit_learns():
    """Surrogate.predict writes the Matérn 5/2 cross-covariance out and skips the input checks:
    its mean and σ equal GaussianProcessRegressor.predict's (destandardized) to 1e-10 on 18
    variables, fitted and with the kernel held; another kernel takes the general path."""
    from sklearn.gaussian_process.kernels import RBF

    rng = np.random.default_rng(5)
    u = rng.random((60, 18))
    y = np.sin(3.0 * u[:, 0]) + u[:, 1] ** 2 + 0.01 * rng.standard_normal(60)
    query = rng.random((19, 18))
    fitted = Surrogate(18, seed=0, restarts=0).fit(u, y)
    held = Surrogate(18, kernel=fitted.gp.kernel_).fit(u[:40], y[:40])
    other = Surrogate(18, kernel=RBF(np.full(18, 0.7))).fit(u, y)
    assert fitted._matern is not None and held._matern is not None and other._matern is None
    for model in (fitted, held, other):
        mean, std = model.predict(query)
        reference_mean, reference_std = model.gp.predict(query, return_std=True)
        np.testing.assert_allclose(mean, model.output_mean + model.output_scale * reference_mean, rtol=0, atol=1e-10)
        np.testing.assert_allclose(std, model.output_scale * reference_std, rtol=0, atol=1e-10)


def test_exact_leave_one_out_matches_refitting_without_each_point():
    rng = np.random.default_rng(3)
    u = rng.random((15, 2))
    y = np.sin(3 * u[:, 0]) + u[:, 1] ** 2
    model = Surrogate(2, seed=0).fit(u, y)
    accuracy = model.loo()
    from sklearn.gaussian_process import GaussianProcessRegressor

    residuals = []
    for i in range(len(y)):
        keep = np.arange(len(y)) != i
        # same hyperparameters; normalize_y re-standardizes on the n−1 points, so compare
        # to the closed form with the full-data standardization
        gp = GaussianProcessRegressor(kernel=model.gp.kernel_, optimizer=None, normalize_y=False)
        mean, scale = y.mean(), y.std()
        gp.fit(u[keep], (y[keep] - mean) / scale)
        residuals.append(y[i] - (gp.predict(u[i:i + 1])[0] * scale + mean))
    assert accuracy.rmse == pytest.approx(float(np.sqrt(np.mean(np.square(residuals)))), rel=1e-5)
    assert accuracy.r2 > 0.95  # a smooth 2-D function from 15 points


# --------------------------------------------------------------------------- problems
# docs/design.md §8 and the README's task table: mass [kg], objective, load-factor cap (None for
# n_min). Task 4's cap is 3.6, not the paper's 3.5: the README explains that 3.5 g is below
# every feasible 3375 kg design task 3 found (3.57 g).
PAPER_TASKS = {
    "task1-2025kg-n_min": (2025.0, "load_factor", None),
    "task2-2025kg-strain_uniformity": (2025.0, "strain_variation", 3.5),
    "task3-3375kg-n_min": (3375.0, "load_factor", None),
    "task4-3375kg-strain_uniformity": (3375.0, "strain_variation", 3.6),
}


def fake_task3_run(directory: Path) -> GearDesign:
    """A task 3 result where `mjgear optimize data/problems/task3-...toml` puts it
    (out/optimize/<problem file stem>/best_design.toml, cli.py) below ``directory``."""
    best = dataclasses.replace(GearDesign(), mass=3375.0, tread=2.05, height=0.47, name="task3-best")
    run = directory / "out" / "optimize" / "task3-3375kg-n_min"
    run.mkdir(parents=True)
    best.to_toml(run / "best_design.toml")
    return best


def test_paper_tasks_load(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # task 4 reads task 3's result relative to the working directory
    best3 = fake_task3_run(tmp_path)
    assert sorted(p.stem for p in (REPO / "data" / "problems").glob("task*.toml")) == sorted(PAPER_TASKS)
    for name, (mass, objective, n_max) in PAPER_TASKS.items():
        problem = load_problem(REPO / "data" / "problems" / f"{name}.toml")
        assert problem.name == name
        assert problem.dimension == 18 and problem.variables == tuple(paper_design_variables())
        assert problem.start.mass == mass and problem.objective == objective
        assert set(PAPER_CONSTRAINTS) <= set(problem.constraints)
        caps = [c.upper for c in problem.constraints if c.metric == "load_factor"]
        assert caps == ([] if n_max is None else [n_max])
        # the paper's drop: 2 m/s, lift 2/3 of the weight, friction 0.35 (docs/design.md §8)
        assert problem.cases == (DropCase(sink_speed=2.0, lift_ratio=2 / 3, friction=0.35),)
        # tasks 1–3 start from the prototype with the mass changed, task 4 from task 3's best
        start = best3 if name.startswith("task4") else dataclasses.replace(GearDesign.reference(), mass=mass)
        assert problem.start == start, name


def test_task4_needs_task3_run_first(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # no out/ here
    with pytest.raises(ValueError, match=r"start.run = 'out/optimize/task3-3375kg-n_min'.*run that problem first"):
        load_problem(REPO / "data" / "problems" / "task4-3375kg-strain_uniformity.toml")


def test_a_problem_can_start_from_another_runs_result(tmp_path):
    result = optimize(analytic_problem(), run_dir=tmp_path / "first", workers=1)
    from mjgear.optimize.run import save_result

    save_result(result, analytic_problem(), tmp_path / "first")
    follow = problem_from_dict({"model": "analytic", "start": {"run": str(tmp_path / "first")},
                                "variables": {"names": ["tread", "height"]}})
    np.testing.assert_allclose(follow.x0, result.x, rtol=1e-12)


@pytest.mark.parametrize(("data", "names"), [
    ({"objectiv": "load_factor"}, ["objectiv", "objective"]),
    ({"objective": "load_factr"}, ["load_factr", "load_factor"]),
    ({"variables": {"names": ["treads"]}}, ["treads", "tread"]),
    ({"variables": {"names": ["tread"], "bounds": {"tread": [1.0, 2.0]}}}, ["variables.bounds.tread", "1.6"]),
    ({"variables": {"names": ["tread"], "bounds": {"height": [0.3, 0.5]}}}, ["height", "not a variable"]),
    ({"constraints": [{"metric": "clearance", "minimum": 0.37}]}, ["minimum", "min"]),
    ({"constraints": [{"metric": "clearence", "min": 0.37}]}, ["clearence", "clearance"]),
    ({"constraints": [{"expression": "tread * heigth", "max": 1.0}]}, ["heigth", "height"]),
    ({"constraints": [{"expression": "__import__('os')", "max": 1.0}]}, ["only numbers"]),
    ({"cases": [{"sink_sped": 2.0}]}, ["cases[0]", "sink_sped", "sink_speed"]),
    ({"formulation": "n_max"}, ["formulation", "n_min", "strain_uniformity"]),
    ({"optimizer": {"doe": 3}}, ["doe", "doe_size"]),
    ({"fixed": {"mas": 2000.0}}, ["mas", "mass"]),
    ({"start": {"run": "no/such/run"}}, ["start.run", "best_design.toml"]),
    ({"optimizer": {"doe_size": 4.5}}, ["doe_size must be an integer", "4.5"]),
    ({"variables": {"names": []}}, ["variables.names", "at least one"]),
    ({"constraints": [{"expression": "tread / (height - height)", "max": 1.0}]}, ["division by zero"]),
    ({"constraints": [{"expression": "tread ** 1e6", "max": 1.0}]}, ["tread ** 1e6", "out of range"]),
    ({}, ["no [variables] names", '"paper"']),  # an empty file is not the paper's task by default
    ({"formulation": "n_min", "n_max": 3.5}, ["n_max is only used with", "'n_min'"]),
    ({"formulation": "strain_uniformity", "n_max": "3.5"}, ["n_max must be a number"]),
    ({"constraints": [{"metric": "clearance", "min": float("nan")}]}, ["constraints[0].min", "nan"]),
    ({"fixed": {"tread": 2.2}, "variables": {"names": ["tread", "height"]}}, ["tread: both fixed", "choose one"]),
    ({"name": "x", "variables": {}}, ["no [variables] names"]),
])
def test_problem_errors_name_the_offending_key(data, names):
    # the paper's variables where the case is about something else
    full = {"variables": {"names": "paper"}, **data} if data and "name" not in data else data
    with pytest.raises((ValueError, TypeError)) as error:
        problem_from_dict(full)
    for name in names:
        assert name in str(error.value)


def test_geometry_expression():
    problem = analytic_problem()
    assert evaluate_expression("tread * height", problem.start) == pytest.approx(2.2 * 0.45)
    assert evaluate_expression("2 * tread - height / 2", problem.start) == pytest.approx(4.4 - 0.225)
    margins = problem.geometry_margins(np.array([2.5, 0.5]))
    assert margins[0] == pytest.approx(1.0 - 1.25)  # violated by 25 % of the 1 m² bound


def test_analytic_model_matches_its_docstring():
    problem = analytic_problem()
    design = problem.design(EXACT_X)
    metrics = analytic_metrics(design, problem.cases[0], problem.settings)
    assert metrics["load_factor"] == pytest.approx(EXACT_F, abs=2e-7)
    assert metrics["clearance"] == pytest.approx(0.37)


# --------------------------------------------------------------------------- real drops, end to end
@pytest.mark.slow  # real drops (the smoke problem) on two workers, a resume and a `drop`
def test_optimize_cli_end_to_end_with_real_drops(tmp_path):
    """The smoke problem (3 variables, 12 drops of the trust region) through the CLI, with
    real drops on two workers, then resumed: nothing is re-run."""
    from mjgear.cli import main
    from mjgear.gear.design import GearDesign
    import io

    problem = REPO / "data" / "problems" / "smoke-2025kg-n_min.toml"
    out = io.StringIO()
    assert main(["optimize", str(problem), "-o", str(tmp_path), "--workers", "2"], out=out) == 0
    text = out.getvalue()
    assert "design variable" in text and "load_factor" in text
    for name in ("best_design.toml", "result.json", "history.png", "load_factor.png", "strain.png",
                 "variables.png", "archive.sqlite", "problem.toml", "start_design.toml"):
        assert (tmp_path / name).is_file(), name
    best = GearDesign.from_toml(tmp_path / "best_design.toml")
    assert best.mass == 2025.0
    out = io.StringIO()  # the best design is a design file for `mjgear drop`
    assert main(["drop", "--design", str(tmp_path / "best_design.toml"), "--no-margin"], out=out) == 0
    assert "load factor" in out.getvalue()
    from mjgear.io import read_json

    result = read_json(tmp_path / "result.json")["result"]
    assert result["best"]["feasible"] and len(rows := archive_rows(tmp_path / "archive.sqlite")) <= 12
    # the design written is the design re-verified: lengths on the 0.01 mm grid, 3 drops,
    # every constraint met on their mean; the margins carry their names, values and units
    assert result["verification"]["feasible"] and result["verification"]["replicates"] == 3
    for name, value in result["verification"]["x"].items():
        assert getattr(best, name) == value and abs(value * 1e5 - round(value * 1e5)) < 1e-6, name
    clearance = result["best"]["constraints"]["clearance ≥ 0.37"]
    assert clearance["unit"] == "m" and clearance["limit"] == 0.37 and clearance["margin"] >= 0.0
    assert "re-verified by 3 drops" in text and "clearance ≥ 370 mm" in text
    # the prototype at 2025 kg is too stiff (n ≈ 4.4): even this tiny run lowers n
    assert result["fun"] < result["initial"]["objective"]
    rows = archive_rows(tmp_path / "archive.sqlite")
    assert all(r[5] == "ok" for r in rows)
    out = io.StringIO()
    assert main(["optimize", "--resume", str(tmp_path), "--workers", "1"], out=out) == 0
    assert "0 drops run" in out.getvalue()
    assert archive_rows(tmp_path / "archive.sqlite") == rows


def test_the_optimizer_runs_its_surrogates_on_one_blas_thread(tmp_path):
    """The subproblems' small GP solves run on BLAS_THREADS (1) threads: with the library's
    default threads waiting for cores the drop workers hold they were 10 times slower
    (README, the paper's four tasks). Seen from the callback, inside the run; restored after."""
    from threadpoolctl import threadpool_info

    from mjgear.optimize.run import BLAS_THREADS

    def blas_threads():
        return {i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"}

    seen = []
    before = blas_threads()
    optimize(analytic_problem(method="trust-region", max_drops=8), run_dir=tmp_path, workers=1,
             callback=lambda state: seen.append(blas_threads()))
    assert seen and all(s == {BLAS_THREADS} for s in seen)  # numpy always links a BLAS
    assert blas_threads() == before
