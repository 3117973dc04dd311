"""Ablation: plain SQP from the prototype (no surrogate) against the surrogate pipeline.

Run from the repository root: ``.venv/bin/python benchmarks/bench_ablation.py [--task
task1-2025kg-n_min] [--sqp-iterations N]``. Both arms solve the same problem file; the
pipeline arm reuses ``out/optimize/<task>`` when a finished run is there (from
``benchmarks/paper_tasks.py``), otherwise it runs it. For each arm it prints the number of
distinct real drops (rows of its archive), the final objective and whether the final
design is feasible, and the wall time of the arms run here.
"""

from __future__ import annotations

import argparse
import dataclasses
import shutil
import time
from pathlib import Path

from mjgear.archive import Archive
from mjgear.io import write_json
from mjgear.optimize import optimize, prepare_run_dir


def arm(problem, run_dir: Path, workers: int | None) -> dict:
    start = time.perf_counter()
    result = optimize(problem, run_dir=run_dir, workers=workers, progress=True)
    wall = time.perf_counter() - start
    with Archive(run_dir / "archive.sqlite") as archive:
        drops = len(archive)
    return {"drops": drops, "fun": result.fun, "feasible": result.best.feasible, "initial": result.initial.objective,
            "message": result.message, "wall_time_here": wall, "nit": result.nit}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="task1-2025kg-n_min")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--sqp-iterations", type=int, default=None, help="SQP iterations of the plain arm")
    parser.add_argument("--fresh", action="store_true", help="rerun the plain-SQP arm from scratch")
    args = parser.parse_args()
    source = Path("data/problems") / f"{args.task}.toml"
    pipeline_dir = Path("out/optimize") / args.task
    plain_dir = Path("out/ablation") / f"{args.task}-plain-sqp"
    if args.fresh and plain_dir.exists():
        shutil.rmtree(plain_dir)
    problem = prepare_run_dir(source, pipeline_dir, resume=(pipeline_dir / "problem.toml").is_file())
    surrogate = arm(problem, pipeline_dir, args.workers)
    options = {"surrogate": False}
    if args.sqp_iterations is not None:
        options["sqp_iterations"] = args.sqp_iterations
    plain_problem = dataclasses.replace(problem, optimizer=dataclasses.replace(problem.optimizer, **options))
    plain_dir.mkdir(parents=True, exist_ok=True)
    plain = arm(plain_problem, plain_dir, args.workers)
    print(f"\n{args.task}: minimize {problem.objective} (start {surrogate['initial']:.4g})")
    print("| arm | real drops | final objective | feasible | SQP iterations |")
    print("| --- | --- | --- | --- | --- |")
    for name, r in (("plain SQP from the prototype", plain), ("surrogate pipeline", surrogate)):
        print(f"| {name} | {r['drops']} | {r['fun']:.4g} | {'yes' if r['feasible'] else 'no'} | {r['nit']} |")
    write_json(Path("out/ablation") / f"{args.task}.json", {"plain_sqp": plain, "surrogate": surrogate})


if __name__ == "__main__":
    main()
