"""The optimization pipeline: problems, archive, surrogates, SQP, resume, failures, parallel paths.

Most tests use the analytic stand-in model (``mjgear.evaluation.analytic_metrics``), whose
constrained optimum is known in closed form; one runs the whole pipeline on real drops.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sqlite3
from pathlib import Path

import numpy as np
import pytest

from mjgear.archive import Archive, evaluation_key
from mjgear.evaluation import analytic_metrics
from mjgear.optimize import optimize
from mjgear.problem import PAPER_CONSTRAINTS, evaluate_expression, load_problem, problem_from_dict
from mjgear.surrogate import Surrogate

REPO = Path(__file__).resolve().parents[1]
# closed-form optimum of the analytic problem: the corner clearance = 0.37, tread·height = 1
EXACT_X = np.array([1.0 / 0.37, 0.37])
EXACT_F = 3.0 + 4.0 * (1.0 / 0.37 - 2.9) ** 2 + 10.0 * 0.02**2


def analytic_problem(**optimizer):
    settings = {"doe_size": 10, "sqp_iterations": 15, "sqp_tolerance": 1e-9}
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
    result = optimize(analytic_problem(surrogate=False, sqp_iterations=30), run_dir=tmp_path, workers=1)
    assert result.fun == pytest.approx(EXACT_F, abs=1e-4)
    assert all(r.stage in ("start", "noise", "sqp") for r in result.history)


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
    from mjgear.evaluation import Evaluator

    with Archive(tmp_path / "archive.sqlite") as archive:
        # a wall below the 1.5 mm minimum cannot be built: failed, infeasible, nothing run
        bad = problem_from_dict({"model": "analytic", "variables": {"names": ["inner_diameter"]}})
        evaluator = Evaluator(bad, archive)
        (result,) = evaluator.evaluate([np.array([0.0745])])
        assert not result.ok and not result.feasible and "wall" in result.message
        assert evaluator.new_evaluations == 0


# --------------------------------------------------------------------------- archive, cache, resume
def test_identical_designs_are_never_simulated_twice(tmp_path):
    problem = analytic_problem()
    first = optimize(problem, run_dir=tmp_path, workers=1)
    second = optimize(problem, run_dir=tmp_path, workers=1)
    assert first.nfev > 0 and second.nfev == 0
    assert second.nfev_cached >= first.nfev
    assert second.fun == first.fun
    np.testing.assert_array_equal(second.x, first.x)


def test_resume_after_a_budget_stop_redoes_nothing(tmp_path):
    problem = analytic_problem()
    whole = optimize(problem, run_dir=tmp_path / "whole", workers=1)
    stopped = optimize(problem, run_dir=tmp_path / "parts", workers=1, budget=7)
    assert stopped.nfev == 7 and not stopped.success and "budget" in stopped.message
    resumed = optimize(problem, run_dir=tmp_path / "parts", workers=1)
    assert resumed.nfev == whole.nfev - 7
    assert archive_rows(tmp_path / "parts" / "archive.sqlite") == archive_rows(tmp_path / "whole" / "archive.sqlite")
    assert resumed.fun == whole.fun


def _killed_run(run_dir: str) -> None:
    """Child process: run the analytic problem and die by SIGKILL after the DOE (no cleanup)."""
    def kill_after_doe(state):
        if state.stage.startswith("screening"):
            os.kill(os.getpid(), signal.SIGKILL)

    optimize(analytic_problem(), run_dir=run_dir, workers=1, callback=kill_after_doe)


def test_resume_after_a_killed_process(tmp_path):
    context = multiprocessing.get_context("spawn")
    child = context.Process(target=_killed_run, args=(str(tmp_path),))
    child.start()
    child.join(120)
    assert child.exitcode == -signal.SIGKILL
    with sqlite3.connect(tmp_path / "archive.sqlite") as connection:  # not corrupted
        assert connection.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    done = len(archive_rows(tmp_path / "archive.sqlite"))
    assert done >= 11  # the start design and the 10 DOE points were committed before the kill
    whole = optimize(analytic_problem(), run_dir=tmp_path / "whole", workers=1)
    resumed = optimize(analytic_problem(), run_dir=tmp_path, workers=1)
    assert resumed.nfev == whole.nfev - done
    assert resumed.fun == whole.fun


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


# --------------------------------------------------------------------------- parallel paths
def test_process_pool_writes_the_same_archive_as_in_process(tmp_path):
    problem = analytic_problem(doe_size=6, sqp_iterations=4)
    local = optimize(problem, run_dir=tmp_path / "local", workers=1)
    pooled = optimize(problem, run_dir=tmp_path / "pool", workers=2)
    assert archive_rows(tmp_path / "local" / "archive.sqlite") == archive_rows(tmp_path / "pool" / "archive.sqlite")
    assert pooled.fun == local.fun


@pytest.mark.slow
def test_dask_cluster_writes_the_same_archive_as_the_local_path(tmp_path):
    distributed = pytest.importorskip("distributed")
    problem = analytic_problem(doe_size=6, sqp_iterations=4)
    local = optimize(problem, run_dir=tmp_path / "local", workers=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        remote = optimize(problem, run_dir=tmp_path / "dask", executor=client.get_executor())
    assert archive_rows(tmp_path / "local" / "archive.sqlite") == archive_rows(tmp_path / "dask" / "archive.sqlite")
    assert remote.fun == local.fun


# --------------------------------------------------------------------------- surrogates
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
def test_paper_tasks_load():
    for name in ("task1-2025kg-n_min", "task2-2025kg-strain_uniformity", "task3-3375kg-n_min"):
        problem = load_problem(REPO / "data" / "problems" / f"{name}.toml")
        assert problem.dimension == 18
        assert set(PAPER_CONSTRAINTS) <= set(problem.constraints)
    task2 = load_problem(REPO / "data" / "problems" / "task2-2025kg-strain_uniformity.toml")
    assert task2.objective == "strain_variation"
    assert any(c.metric == "load_factor" and c.upper == 3.5 for c in task2.constraints)
    task3 = load_problem(REPO / "data" / "problems" / "task3-3375kg-n_min.toml")
    assert task3.start.mass == 3375.0


def test_a_problem_can_start_from_another_runs_result(tmp_path):
    result = optimize(analytic_problem(), run_dir=tmp_path / "first", workers=1)
    from mjgear.optimize import save_result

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
])
def test_problem_errors_name_the_offending_key(data, names):
    with pytest.raises(ValueError) as error:
        problem_from_dict(data)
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
def test_optimize_cli_end_to_end_with_real_drops(tmp_path):
    """The smoke problem (3 variables, 4 LHS points, 1 infill round, 1 SQP iteration) through
    the CLI, with real drops on two workers, then resumed: nothing is re-run."""
    from mjgear.cli import main
    from mjgear.design import GearDesign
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
    assert main(["drop", "--design", str(tmp_path / "best_design.toml")], out=out) == 0
    assert "load factor" in out.getvalue()
    from mjgear.io import read_json

    result = read_json(tmp_path / "result.json")["result"]
    assert result["best"]["feasible"]
    # the prototype at 2025 kg is too stiff (n ≈ 4.4): even this tiny run lowers n
    assert result["fun"] < result["initial"]["objective"]
    rows = archive_rows(tmp_path / "archive.sqlite")
    assert all(r[5] == "ok" for r in rows)
    out = io.StringIO()
    assert main(["optimize", "--resume", str(tmp_path), "--workers", "1"], out=out) == 0
    assert "0 drops run" in out.getvalue()
    assert archive_rows(tmp_path / "archive.sqlite") == rows
