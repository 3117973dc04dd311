"""The paper's four design tasks (DESIGN.md §8), end to end, with the table for the README.

Run from the repository root: ``.venv/bin/python benchmarks/paper_tasks.py [--tasks 1 2 3 4]
[--workers 2] [--fresh]`` (``make paper-tasks``). Each task runs as ``mjgear optimize`` would
(run directory ``out/optimize/<task>``, archive, plots), then its best design is dropped
again from scratch and checked against every constraint. Task 4 starts from the result of
task 3, so run 3 before 4. ``--fresh`` deletes earlier run directories first, so the wall
times are those of complete runs (otherwise a run resumes from its archive).

Prints a table (load factor, peak strain, strain variation, wall time, drops) side by side
with the paper's figures and writes it to ``out/optimize/paper_tasks.json``.
"""

from __future__ import annotations

import argparse
import math
import shutil
import time
from pathlib import Path

import mjgear
from mjgear.optimize.evaluation import FEASIBILITY_TOLERANCE
from mjgear.io import read_json, write_json
from mjgear.optimize.run import optimize, prepare_run_dir, save_result
from mjgear.present.plots import plot_optimization
from mjgear.optimize.problem import evaluate_expression

TASKS = {
    1: ("task1-2025kg-n_min", "3.44 g and 3.21 g (two designs), strain peaks up to 15,000 µε"),
    2: ("task2-2025kg-strain_uniformity", "3.39 g with ≤ 12,000 µε; 3.5 g with ≤ 10,000 µε"),
    3: ("task3-3375kg-n_min", "feasible after two iterations, 3.21 g, strain peak 15,000 µε"),
    4: ("task4-3375kg-strain_uniformity", "≈ 10,000 µε, nearly uniform over most of both members"),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", type=int, nargs="+", default=[1, 2, 3, 4], choices=sorted(TASKS))
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--out", default="out/optimize")
    parser.add_argument("--fresh", action="store_true", help="delete earlier run directories first")
    args = parser.parse_args()
    rows = []
    summary_path = Path(args.out) / "paper_tasks.json"
    for task in args.tasks:
        name, paper = TASKS[task]
        run_dir = Path(args.out) / name
        if args.fresh and run_dir.exists():
            shutil.rmtree(run_dir)
        problem = prepare_run_dir(Path("data/problems") / f"{name}.toml", run_dir, resume=False)
        start = time.perf_counter()
        result = optimize(problem, run_dir=run_dir, workers=args.workers, progress=True)
        wall = time.perf_counter() - start
        save_result(result, problem, run_dir)
        plot_optimization(result, problem, run_dir)
        # the best design dropped again, from scratch, in every case of the problem
        checks = []
        for case in problem.cases:
            metrics = mjgear.drop(result.design, case, settings=problem.settings).metrics
            for c in problem.metric_constraints:
                checks.append(c.margin(getattr(metrics, c.metric)) >= -FEASIBILITY_TOLERANCE)
        for c in problem.geometry_constraints:
            checks.append(c.margin(evaluate_expression(c.expression, result.design)) >= -FEASIBILITY_TOLERANCE)
        row = {
            "task": task, "name": name, "objective": problem.objective, "fun": result.fun,
            "load_factor": metrics.load_factor, "max_strain": metrics.max_strain,
            "strain_variation": metrics.strain_variation, "clearance": metrics.clearance,
            "delta_deflection": metrics.delta_deflection,
            "initial_load_factor": result.initial.metric("load_factor"),
            "initial_feasible": result.initial.feasible, "feasible_resimulated": all(checks),
            "wall_time": wall, "drops": result.nfev, "drops_from_archive": result.nfev_cached,
            "nit": result.nit, "message": result.message, "paper": paper,
            "noise": result.noise, "accuracy": {k: [a.r2, a.rmse] for k, a in result.accuracy.items()},
        }
        previous = {r["task"]: r for r in read_json(summary_path)} if summary_path.is_file() else {}
        if result.nfev == 0 and task in previous:  # resumed from a finished run: keep its cost
            row.update(wall_time=previous[task]["wall_time"], drops=previous[task]["drops"], resumed=True)
        rows.append(row)
        wall = row["wall_time"]
        print(f"\ntask {task} ({name}): n {row['load_factor']:.3f} g, ε_max {row['max_strain'] * 1e6:,.0f} µε, "
              f"f_Δε {row['strain_variation'] * 1e6:,.0f} µε, feasible (re-simulated) {row['feasible_resimulated']}, "
              f"{wall / 60:.1f} min, {row['drops']} drops — {result.message}", flush=True)
        previous[task] = row
        write_json(summary_path, [previous[k] for k in sorted(previous)])
    print("\n| task | mjgear: load factor | peak strain | strain variation | feasible | wall time | drops | paper |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        print(f"| {r['task']} {r['name']} | {r['load_factor']:.2f} g (from {r['initial_load_factor']:.2f}) | "
              f"{r['max_strain'] * 1e6:,.0f} µε | {r['strain_variation'] * 1e6:,.0f} µε | "
              f"{'yes' if r['feasible_resimulated'] else 'NO'} | {r['wall_time'] / 60:.1f} min | {r['drops']} | {r['paper']} |")
    if any(not math.isfinite(r["fun"]) for r in rows):
        raise SystemExit(1)


if __name__ == "__main__":
    main()
