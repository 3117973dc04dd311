"""Drops over each paper task's design box: every design must simulate (issue #12).

Run: ``.venv/bin/python benchmarks/lhs_failures.py [--designs 100] [--tasks 1 2 3 4]``
(``make lhs``; about four minutes on one core for 4 × 100 drops). For each task the
buildable designs of a Latin hypercube of its box (the optimizer's own design of
experiments, :func:`mjgear.optimize.run._design_of_experiments`, seed 12) are dropped in every
case of the task. Prints the failures with their messages, the largest energy error and
the wall times; writes ``out/lhs_failures.json``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import mjgear
from mjgear.io import write_json
from mjgear.optimize.run import _design_of_experiments
from mjgear.optimize.problem import load_problem

TASKS = {1: "task1-2025kg-n_min", 2: "task2-2025kg-strain_uniformity", 3: "task3-3375kg-n_min",
         4: "task4-3375kg-strain_uniformity"}


def _start(task: int) -> mjgear.GearDesign:
    """The reference prototype as the start (task 4's own is task 3's optimum: the box is
    the problem's either way)."""
    return mjgear.GearDesign.reference()


def lhs_designs(task: int, n: int, seed: int = 12) -> tuple:
    """The task's problem and ``n`` buildable designs of its box."""
    # task 4 starts from task 3's result; the box is the same either way
    problem = load_problem(Path("data/problems") / f"{TASKS[task]}.toml", start=_start(task))
    start = problem.to_unit(problem.x0)
    points = _design_of_experiments(problem, n, seed, start)
    return problem, [problem.design(problem.from_unit(u)) for u in points]


def run_task(task: int, n: int) -> dict:
    problem, designs = lhs_designs(task, n)
    failures, errors, walls = [], [], []
    for i, design in enumerate(designs):
        for case in problem.cases:
            start = time.perf_counter()
            try:
                metrics = mjgear.drop(design, case, settings=problem.settings).metrics
                errors.append(metrics.energy_error)
            except Exception as error:  # noqa: BLE001 - every failure is counted and reported
                failures.append({"design": i, "error": f"{type(error).__name__}: {error}", "values": design.to_dict()})
            walls.append(time.perf_counter() - start)
    return {"task": TASKS[task], "designs": len(designs), "drops": len(walls), "failures": failures,
            "max_energy_error": float(max(errors)) if errors else float("nan"),
            "median_wall_time": float(np.median(walls)), "max_wall_time": float(max(walls))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=100)
    parser.add_argument("--tasks", type=int, nargs="+", default=sorted(TASKS), choices=sorted(TASKS))
    parser.add_argument("--out", default="out/lhs_failures.json")
    args = parser.parse_args()
    results = []
    for task in args.tasks:
        result = run_task(task, args.designs)
        results.append(result)
        print(f"{result['task']}: {result['drops']} drops of {result['designs']} designs, "
              f"{len(result['failures'])} failures, largest energy error {result['max_energy_error']:.3%}, "
              f"wall time median {result['median_wall_time']:.2f} s, max {result['max_wall_time']:.2f} s", flush=True)
        for failure in result["failures"]:
            print(f"  design {failure['design']}: {failure['error']}")
    write_json(args.out, {"designs_per_task": args.designs, "results": results})


if __name__ == "__main__":
    main()
