"""The package's extension points (issue #26), each used as a user would: a metric added in one
place (:func:`mjgear.simulation.metrics.register_metric`) reaches the drop's metrics, their
files, the mesh study, a problem's constraints and the archive's keys; an optimization method
added in one place (:func:`mjgear.optimize.methods.register_method`) runs through
:func:`mjgear.optimize.run.optimize` with its archive, budget, progress and result."""

from __future__ import annotations

import concurrent.futures
import dataclasses
import multiprocessing

import numpy as np
import pytest

import mjgear
from mjgear.optimize.archive import Archive
from mjgear.optimize.evaluation import Evaluator, archive_key
from mjgear.optimize.problem import Constraint, Problem
from mjgear.simulation.metrics import (DropMetrics, MetricDefinition, metric_names, register_metric,
                                       registered_metrics, unregister_metric)


def peak_force_per_mass(history, metrics) -> float:
    """The toy metric: the filtered peak ground force per kilogram of the whole dropped mass [N/kg]."""
    return metrics.peak_ground_force / history.total_mass


TOY = MetricDefinition("peak_force_per_mass", peak_force_per_mass, unit="N/kg",
                       description="filtered peak ground force per kg of the dropped mass")


@pytest.fixture
def toy_metric():
    register_metric(TOY)
    yield TOY
    unregister_metric(TOY.name)


@pytest.fixture(scope="module")
def prototype_drop():
    return mjgear.drop(mjgear.GearDesign())


def test_a_registered_metric_is_in_every_drops_metrics_and_their_files(toy_metric, prototype_drop):
    """Registered once, the metric is computed with the others: on the prototype's drop it is
    the filtered peak force over the dropped mass, i.e. (n − L)·g·W/(m g) = ground load factor ×
    weight / mass (to round-off: the same numbers)."""
    history = prototype_drop.history
    metrics = mjgear.simulation.metrics.compute_metrics(history)
    value = metrics.value("peak_force_per_mass")
    assert value == metrics.derived["peak_force_per_mass"]
    assert value == pytest.approx(metrics.ground_load_factor * history.weight / history.total_mass, rel=1e-12)
    assert 20.0 < value < 60.0  # ≈ 3 g of ground load on a gear a little heavier than its weight
    again = DropMetrics.from_dict(metrics.to_dict())  # metrics.json and the archive keep it
    assert again.value("peak_force_per_mass") == value
    assert "peak_force_per_mass" in metric_names()


def test_without_a_registered_metric_nothing_changes(prototype_drop):
    """No registration, no trace: the metrics' dictionary and the archive's keys are as before."""
    assert registered_metrics() == ()
    metrics = prototype_drop.metrics
    assert metrics.derived == {} and "derived" not in metrics.to_dict()
    with pytest.raises(KeyError, match="no metric 'peak_force_per_mass'"):
        metrics.value("peak_force_per_mass")


def test_a_registered_metric_can_constrain_a_problem_and_keys_its_drops(toy_metric, tmp_path):
    """A problem constrains the new metric by name; the Evaluator's drop computes it and
    the margin follows from it; the archive key names it, so a drop archived before the
    registration is not taken for one with it."""
    design = mjgear.GearDesign()
    problem = Problem(name="toy", start=design, variables=("tread",), lower=np.array([2.0]), upper=np.array([2.6]),
                      constraints=(Constraint(metric="peak_force_per_mass", upper=40.0),))
    with Archive(tmp_path / "archive.sqlite") as archive:
        result = Evaluator(problem, archive).evaluate([problem.x0])[0]
    assert result.ok, result.message
    value = result.evaluations[0].value("peak_force_per_mass")
    assert np.isfinite(value)
    assert result.margins[0] == pytest.approx((40.0 - value) / 40.0, rel=1e-12)
    keyed = archive_key("drop", design.to_dict(), problem.cases[0].to_dict(), dataclasses.asdict(problem.settings))
    unregister_metric(TOY.name)
    plain = archive_key("drop", design.to_dict(), problem.cases[0].to_dict(), dataclasses.asdict(problem.settings))
    assert keyed != plain
    with pytest.raises(ValueError, match="unknown metric 'peak_force_per_mass'"):
        Problem(name="toy", start=design, variables=("tread",), lower=np.array([2.0]), upper=np.array([2.6]),
                constraints=(Constraint(metric="peak_force_per_mass", upper=40.0),))


def test_a_metric_definition_is_checked():
    with pytest.raises(ValueError, match="built-in metric"):
        MetricDefinition("load_factor", peak_force_per_mass)
    with pytest.raises(ValueError, match="identifier"):
        MetricDefinition("peak force", peak_force_per_mass)
    with pytest.raises(TypeError, match="MetricDefinition"):
        register_metric("peak_force_per_mass")
    register_metric(TOY)
    try:
        register_metric(TOY)  # the same twice: a no-op
        with pytest.raises(ValueError, match="registered already"):
            register_metric(MetricDefinition("peak_force_per_mass", peak_force_per_mass, unit="N"))
    finally:
        unregister_metric(TOY.name)


@pytest.mark.slow
def test_a_registered_metric_travels_to_worker_processes(toy_metric, tmp_path):
    """The Evaluator's workers (a fresh forkserver process knows no registration) get the
    definition with each evaluation and compute it: the same value as in-process."""
    design = mjgear.GearDesign()
    problem = Problem(name="toy", start=design, variables=("tread",), lower=np.array([2.0]), upper=np.array([2.6]),
                      constraints=(Constraint(metric="peak_force_per_mass", upper=40.0),))
    context = multiprocessing.get_context("forkserver")
    with concurrent.futures.ProcessPoolExecutor(1, mp_context=context) as pool, \
            Archive(tmp_path / "pool.sqlite") as archive:
        pooled = Evaluator(problem, archive, executor=pool).evaluate([problem.x0])[0]
    with Archive(tmp_path / "local.sqlite") as archive:
        local = Evaluator(problem, archive).evaluate([problem.x0])[0]
    assert pooled.ok, pooled.message
    assert pooled.evaluations[0].value("peak_force_per_mass") == local.evaluations[0].value("peak_force_per_mass")


# --------------------------------------------------------------------------- a method of one's own
def random_search(run) -> None:
    """The toy method: the start, then uniform random points of the unit box until the budget ends it."""
    rng = np.random.default_rng(run.problem.optimizer.seed)
    run.set_stage("start")
    run.evaluate([run.problem.to_unit(run.problem.x0)])
    run.set_stage("random")
    while True:
        run.evaluate([rng.random(run.problem.dimension)])
        run.notify()


def test_a_registered_method_runs_through_optimize(tmp_path):
    """The toy method, entered once in the table, is named by the problem and run by
    ``optimize``: it spends the budget (its plan), the archive holds its drops, and the
    result is the best feasible design it evaluated (the analytic stand-in: feasible iff
    height ≥ 0.37 m and tread × height ≤ 1 m²)."""
    from mjgear.optimize.methods import Method, method_names, register_method, unregister_method
    from mjgear.optimize.problem import problem_from_dict
    from mjgear.optimize.run import optimize, planned_evaluations

    register_method(Method("random", random_search, lambda problem: problem.optimizer.max_drops, "toy random search"))
    try:
        assert "random" in method_names()
        problem = problem_from_dict({"name": "toy", "model": "analytic", "formulation": "n_min",
                                     "variables": {"names": ["tread", "height"]},
                                     "optimizer": {"method": "random", "max_drops": 25, "seed": 3}})
        assert planned_evaluations(problem) == 25
        result = optimize(problem, run_dir=tmp_path, workers=1, budget=25)
        assert result.nfev == 25 and "budget" in result.message
        with Archive(tmp_path / "archive.sqlite") as archive:
            assert len(archive) == 25
        feasible = [r for r in result.history if r.feasible]
        assert feasible and result.fun == min(r.objective for r in feasible)
        height = result.x[list(problem.variables).index("height")]
        tread = result.x[list(problem.variables).index("tread")]
        assert height >= 0.37 - 1e-9 and tread * height <= 1.0 + 1e-9
    finally:
        unregister_method("random")
    with pytest.raises(ValueError, match="optimizer.method must be one of"):
        problem_from_dict({"name": "toy", "model": "analytic", "formulation": "n_min",
                           "variables": {"names": ["tread", "height"]}, "optimizer": {"method": "random"}})
    with pytest.raises(ValueError, match="built-in"):
        unregister_method("sqp")
