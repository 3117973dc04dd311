"""Every design in the paper tasks' boxes simulates (issue #12: 0 failures over a Latin
hypercube of 100 designs per task with ``make lhs``, benchmarks/lhs_failures.py; here 5
per task, another seed). A failing drop would raise SimulationError (or any other error)
and fail the test with its message."""

from __future__ import annotations

import pytest

import mjgear
from mjgear.io import resource_path
from mjgear.optimize.run import _design_of_experiments
from mjgear.optimize.problem import load_problem

TASKS = ("task1-2025kg-n_min", "task2-2025kg-strain_uniformity", "task3-3375kg-n_min", "task4-3375kg-strain_uniformity")


def _start(task: str) -> mjgear.GearDesign:
    # task 4 starts from task 3's optimum; its box is the problem's, whatever the start
    return mjgear.GearDesign.reference()


@pytest.mark.slow
@pytest.mark.parametrize("task", TASKS)
def test_designs_across_the_task_box_simulate(task):
    problem = load_problem(resource_path("data", "problems", f"{task}.toml"), start=_start(task))
    points = _design_of_experiments(problem, 5, 2026, problem.to_unit(problem.x0))
    assert len(points) == 5
    for u in points:
        design = problem.design(problem.from_unit(u))
        for case in problem.cases:
            metrics = mjgear.drop(design, case, settings=problem.settings).metrics
            assert metrics.energy_error < 0.01, design
