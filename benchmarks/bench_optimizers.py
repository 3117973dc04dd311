"""Optimizers against each other at equal budgets of real drops (``make bench-optimizers``).

Run from the repository root: ``.venv/bin/python benchmarks/bench_optimizers.py [--tasks
task1-2025kg-n_min,task3-3375kg-n_min] [--seeds 5] [--budget 160] [--jobs 2]``.

For every task and seed, four arms solve the same problem from the same start, each with a
budget of ``--budget`` drops:

- ``sqp``: finite-difference SLSQP on the real simulation (``method = "sqp"``);
- ``paper``: the paper's pipeline, design of experiments → GP screening → SQP (``"paper"``);
- ``trust-region``: the model-managed trust region on GP surrogates (``"trust-region"``,
  the default; its own re-verification counts in its budget);
- ``cobyqa``: ``scipy.optimize.minimize(method="COBYQA")`` on the unit box, initial trust
  radius 0.1 (the trust region's), constraints as the normalized margins.

The SQP iterations of ``sqp`` and ``paper`` are not capped: the budget ends them. A seed
sets a 1e-9 relative jitter of the start design and the method's random state. Every drop
counts: design of experiments, stencil, finite differences, line searches, verification,
failures (the drops that a run asked for and the archive did not hold: its distinct drops).

At 20, 40, 60, 100 and 160 drops each arm's recommended design (the trust region's: best
feasible by GP posterior mean; the others': their best feasible drop) is rounded as
``best_design.toml`` is and re-evaluated by 3 real drops, two jittered by 1e-9; it counts as
feasible only if the replicates' mean meets every constraint. Drops-to-target: the first
drop count at which an arm's best feasible drop so far is within 1 % of the best feasible
re-verified value any arm found (``target``), read on every drop, not only at the checkpoints.

Every design that re-verifies feasible at the full budget (and each task's best) is then
evaluated once more at half the element length (``subdivision = 2``): the table says how many
stay feasible and by how much the others miss (``--refined-only`` reruns that stage alone).

Every run keeps its archive under ``out/bench-optimizers/<task>/<arm>-seed<k>/``: a rerun
resumes and simulates only what had not finished. Results: ``out/bench-optimizers/results.json``,
a Markdown table on stdout and ``out/bench-optimizers/convergence.png``.
"""

from __future__ import annotations

import os

# Two runs share the two cores: BLAS threads would oversubscribe them (a trust-region run,
# whose GP predictions are small matrix products, took 3.5× as long beside another run).
for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import argparse  # noqa: E402
import concurrent.futures
import dataclasses
import json
import math
import multiprocessing
import sys
import time
from pathlib import Path

import numpy as np

OUT = Path("out/bench-optimizers")
ARMS = ("sqp", "paper", "trust-region", "cobyqa")
CHECKPOINTS = (20, 40, 60, 100, 160)
TARGET_FACTOR = 1.01
SAME_VALUE = 1e-3
"""A raw drop "reaches" sqp's final value within this relative amount (the re-verified value
is of the rounded design, which moves the load factor by ~1e-4)."""
JITTER = 1e-9


# --------------------------------------------------------------------------- one arm
def seeded_problem(task: str, seed: int, arm: str, budget: int):
    """The task's problem with its start design jittered (seed) and the arm's method."""
    from mjgear.optimize.problem import load_problem

    problem = load_problem(Path("data/problems") / f"{task}.toml")
    rng = np.random.default_rng([seed, 2026])
    x0 = problem.x0 * (1.0 + JITTER * rng.standard_normal(problem.dimension))
    start = problem.start.from_vector(list(problem.variables), np.clip(x0, problem.lower, problem.upper))
    method = "trust-region" if arm == "cobyqa" else arm
    optimizer = dataclasses.replace(problem.optimizer, method=method, seed=seed, max_drops=budget,
                                    sqp_iterations=1000)
    return dataclasses.replace(problem, start=start, optimizer=optimizer)


def _cobyqa(problem, evaluator, budget: int) -> None:
    """COBYQA on the unit box through the evaluator (its archive, its budget)."""
    from scipy.optimize import NonlinearConstraint, minimize

    from mjgear.optimize.evaluation import BudgetExhausted

    cache: dict[bytes, tuple[float, np.ndarray]] = {}
    first: dict[str, float] = {}

    def point(u: np.ndarray) -> tuple[float, np.ndarray]:
        u = np.clip(np.asarray(u, float), 0.0, 1.0)
        key = u.tobytes()
        if key not in cache:
            d = evaluator.evaluate([problem.from_unit(u)])[0]
            if d.ok:
                scale = first.setdefault("scale", abs(d.objective) or 1.0)
                cache[key] = (d.objective / scale, d.margins)
            else:  # a failed drop: worse than the start, every constraint violated
                cache[key] = (10.0, np.full(len(d.margins), -1.0))
        return cache[key]

    n_margins = len(problem.metric_constraints) + len(problem.geometry_constraints)
    try:
        minimize(lambda u: point(u)[0], problem.to_unit(problem.x0), method="COBYQA",
                 bounds=[(0.0, 1.0)] * problem.dimension,
                 constraints=[NonlinearConstraint(lambda u: point(u)[1], np.zeros(n_margins), np.inf)],
                 options={"maxfev": budget, "initial_tr_radius": 0.1, "final_tr_radius": 1e-3})
    except BudgetExhausted:
        pass


def run_arm(task: str, seed: int, arm: str, budget: int, out: Path = OUT) -> dict:
    """Run one arm (in this process; a rerun resumes from its archive) and return its drop
    sequence, read back from the archive in the order the drops ran."""
    from mjgear.optimize.archive import Archive
    from mjgear.optimize.evaluation import Evaluator
    from mjgear.optimize.run import optimize

    problem = seeded_problem(task, seed, arm, budget)
    run_dir = Path(out) / task / f"{arm}-seed{seed}"
    run_dir.mkdir(parents=True, exist_ok=True)
    with Archive(run_dir / "archive.sqlite") as archive:
        done = len(archive)
    left = max(0, budget - done)  # the budget is the run's, not this invocation's
    start = time.perf_counter()
    if arm == "cobyqa":
        with Archive(run_dir / "archive.sqlite") as archive:
            _cobyqa(problem, Evaluator(problem, archive, budget=left), budget)
    elif left > 0 or arm == "trust-region":
        try:
            optimize(problem, run_dir=run_dir, workers=1, budget=left)
        except RuntimeError:  # nothing could be evaluated: the sequence says so
            pass
    wall = time.perf_counter() - start
    with Archive(run_dir / "archive.sqlite") as archive:
        rows = archive.rows()[:budget]
        evaluator = Evaluator(problem, archive, budget=0)
        designs = []
        for row in rows:  # each distinct design once, in the order its first drop ran
            design = json.loads(row[2])
            x = [float(design["parameters"][name]["value"]) for name in problem.variables]
            if x not in designs:
                designs.append(x)
        history = evaluator.evaluate([np.array(x) for x in designs], record=False)
    return {"task": task, "seed": seed, "arm": arm, "wall_time": wall, "sequence": _sequence(history)}


def _sequence(history) -> list[dict]:
    """Each evaluation in order with the count of distinct drops (archive keys) up to it."""
    seen: set[str] = set()
    rows = []
    for d in history:
        seen.update(e.key for e in d.evaluations)
        rows.append({"drops": len(seen), "x": [float(v) for v in d.x], "ok": d.ok,
                     "objective": float(d.objective) if math.isfinite(d.objective) else None,
                     "feasible": bool(d.feasible), "failed_landing": "landing failed" in d.message,
                     "failed_run": bool(d.message) and "landing failed" not in d.message and bool(d.evaluations)})
    return rows


# --------------------------------------------------------------------------- re-verification
def recommended(problem, arm: str, rows: list[dict], seed: int) -> list[list[float]]:
    """The arm's recommended designs after the rows given, best first (variables [SI]):
    the trust region's by GP posterior mean, the others' by their drops' objective. The
    re-verification takes the first whose replicates are feasible (of MAX_CANDIDATES), as
    the trust-region method itself does."""
    from mjgear.optimize.trust_region import MAX_CANDIDATES, candidates_by_posterior_mean

    if arm == "trust-region":
        ranked = [d for d in candidates_by_posterior_mean(problem, _as_evaluations(problem, rows), seed) if d.feasible]
        xs = [list(map(float, d.x)) for d in ranked]
    else:
        xs = [r["x"] for r in sorted((r for r in rows if r["feasible"]), key=lambda r: r["objective"])]
    return xs[:MAX_CANDIDATES]


def _as_evaluations(problem, rows):
    """Light DesignEvaluation stand-ins for candidates_by_posterior_mean (x, objective, feasibility)."""
    from mjgear.optimize.evaluation import DesignEvaluation

    out = []
    for r in rows:
        n = len(problem.metric_constraints) + len(problem.geometry_constraints)
        margins = np.zeros(n) if r["feasible"] else np.full(n, -1.0)
        out.append(DesignEvaluation(np.array(r["x"]), (), r["objective"] if r["ok"] else math.nan, margins,
                                    "" if r["ok"] else "failed"))
    return out


def reverify(task: str, items: list[tuple[int, str, int, list[list[float]]]], out: Path = OUT) -> list[dict]:
    """Re-evaluate recommended designs (seed, arm, checkpoint, candidates) by 3 replicates
    each: the first candidate whose replicates' mean meets every constraint counts."""
    from mjgear.optimize.archive import Archive
    from mjgear.optimize.evaluation import Evaluator
    from mjgear.optimize.problem import load_problem
    from mjgear.optimize.trust_region import REPLICATES, round_design

    problem = load_problem(Path("data/problems") / f"{task}.toml")
    rows = []
    with Archive(Path(out) / task / "verify.sqlite") as archive:
        evaluator = Evaluator(problem, archive)
        for seed, arm, checkpoint, candidates in items:
            row = {"seed": seed, "arm": arm, "checkpoint": checkpoint, "objective": None, "feasible": False,
                   "spread": None, "tried": 0}
            for x in candidates:
                x = round_design(problem, np.array(x))
                rng = np.random.default_rng([seed, checkpoint, 7919])
                points = [x] + [np.clip(x * (1 + JITTER * rng.standard_normal(x.size)), problem.lower, problem.upper)
                                for _ in range(REPLICATES - 1)]
                results = evaluator.evaluate(points, record=False)
                row["tried"] += 1
                if not all(r.ok for r in results):
                    continue
                margins = np.mean([r.margins for r in results], axis=0)
                row.update(objective=float(np.mean([r.objective for r in results])),
                           spread=float(np.ptp([r.objective for r in results])),
                           feasible=bool(np.all(margins >= -1e-9)), x=[float(v) for v in x])
                if row["feasible"]:
                    break
            rows.append(row)
    return rows


# --------------------------------------------------------------------------- refined re-verification
REFINEMENT = 2
"""The refined re-verification splits every element of the layout in this many (half the
element length, ``ModelSettings.subdivision``): issue #25 asks that a recommended design be
feasible there, or that the table say by how much it is not."""


def refined_check(task: str, rows: list[dict], out: Path = OUT) -> list[dict]:
    """Each re-verified feasible design of ``rows`` (results.json's ``verified``) evaluated
    once more at half the element length: its objective, its worst normalized margin and the
    constraint that sets it (a margin −0.01 is 1 % past the bound)."""
    from mjgear.optimize.archive import Archive
    from mjgear.optimize.evaluation import Evaluator
    from mjgear.optimize.problem import load_problem

    problem = load_problem(Path("data/problems") / f"{task}.toml")
    refined = dataclasses.replace(problem, settings=dataclasses.replace(problem.settings, subdivision=REFINEMENT))
    labels = [c.label for c in problem.metric_constraints + problem.geometry_constraints]
    checked = []
    with Archive(Path(out) / task / "refined.sqlite") as archive:
        evaluator = Evaluator(refined, archive)
        for row in rows:
            d = evaluator.evaluate([np.array(row["x"])], record=False)[0]
            worst = int(np.argmin(d.margins)) if d.ok and len(d.margins) else None
            checked.append({"seed": row["seed"], "arm": row["arm"], "checkpoint": row["checkpoint"],
                            "objective": row["objective"],
                            "refined_objective": float(d.objective) if d.ok else None,
                            "refined_feasible": bool(d.feasible),
                            "worst_margin": float(d.margins[worst]) if worst is not None else None,
                            "worst_constraint": labels[worst] if worst is not None else d.message})
    return checked


def refined_table(checked: list[dict]) -> str:
    """Per task and arm: how many recommended designs (160 drops) stay feasible at half the
    element length, and the worst margin among them."""
    lines = ["| task | arm | feasible at h/2 | objective change (median) | worst margin at h/2 (constraint) |",
             "| --- | --- | --- | --- | --- |"]
    for task in dict.fromkeys(c["task"] for c in checked):
        for arm in dict.fromkeys(c["arm"] for c in checked if c["task"] == task):
            mine = [c for c in checked if c["task"] == task and c["arm"] == arm]
            changes = [c["refined_objective"] / c["objective"] - 1.0 for c in mine if c["refined_objective"] is not None]
            worst = min((c for c in mine if c["worst_margin"] is not None), key=lambda c: c["worst_margin"], default=None)
            worst_text = "—" if worst is None else f"{100 * worst['worst_margin']:+.2f} % ({worst['worst_constraint']})"
            change_text = f"{100 * float(np.median(changes)):+.2f} %" if changes else "—"
            lines.append(f"| {task} | {arm} | {sum(c['refined_feasible'] for c in mine)} of {len(mine)} | "
                         f"{change_text} | {worst_text} |")
    return "\n".join(lines)


def _refined_items(verified: list[dict], budget: int) -> dict[str, list[dict]]:
    """The feasible re-verified designs at the full budget, and each task's best at any checkpoint."""
    final = max(c for c in CHECKPOINTS if c <= budget)
    items: dict[str, list[dict]] = {}
    for v in verified:
        if v["feasible"] and v.get("x") is not None and v["checkpoint"] == final:
            items.setdefault(v["task"], []).append(v)
    for task in dict.fromkeys(v["task"] for v in verified):
        feasible = [v for v in verified if v["task"] == task and v["feasible"] and v.get("x") is not None]
        if feasible:
            best = min(feasible, key=lambda v: v["objective"])
            if best not in items.setdefault(task, []):
                items[task].append(best)
    return items


def run_refined_check(data: dict, out: Path, jobs: int) -> list[dict]:
    items = _refined_items(data["verified"], data["budget"])
    context = multiprocessing.get_context("forkserver")
    checked: list[dict] = []
    with concurrent.futures.ProcessPoolExecutor(max_workers=jobs, mp_context=context) as pool:
        for task, result in zip(items, pool.map(refined_check, list(items), list(items.values()), [out] * len(items))):
            checked += [dict(c, task=task) for c in result]
    return checked


# --------------------------------------------------------------------------- summary
def drops_to(rows: list[dict], target: float) -> int | None:
    best = math.inf
    for r in rows:
        if r["feasible"] and r["objective"] is not None:
            best = min(best, r["objective"])
        if best <= target:
            return r["drops"]
    return None


def summarize(runs: list[dict], verified: list[dict], tasks: list[str], seeds: int, budget: int) -> dict:
    summary: dict = {}
    for task in tasks:
        mine = [v for v in verified if v["task"] == task]
        feasible = [v["objective"] for v in mine if v["feasible"] and v["objective"] is not None]
        best = min(feasible) if feasible else math.nan
        target = TARGET_FACTOR * best
        arms = {}
        for arm in ARMS:
            arm_runs = [r for r in runs if r["task"] == task and r["arm"] == arm]
            if not arm_runs:
                continue
            checkpoints = {}
            for c in CHECKPOINTS:
                if c > budget:
                    continue
                values = [v["objective"] if v["feasible"] else math.inf for v in mine if v["arm"] == arm and v["checkpoint"] == c]
                finite = np.array(values, float)
                checkpoints[c] = {"median": _q(finite, 50), "q25": _q(finite, 25), "q75": _q(finite, 75),
                                  "feasible": int(np.sum(np.isfinite(finite))), "n": len(values)}
            to_target = [drops_to(r["sequence"], target) for r in arm_runs]
            reached = [t for t in to_target if t is not None]
            arms[arm] = {
                "checkpoints": checkpoints,
                "drops_to_target": to_target,
                "median_drops_to_target": (float(np.median([t if t is not None else math.inf for t in to_target]))
                                           if to_target else None),
                "reached": len(reached),
                "failed_runs": sum(sum(1 for s in r["sequence"] if s["failed_run"]) for r in arm_runs),
                "failed_landings": sum(sum(1 for s in r["sequence"] if s["failed_landing"]) for r in arm_runs),
                "drops": [r["sequence"][-1]["drops"] if r["sequence"] else 0 for r in arm_runs],
                "wall_time_median": float(np.median([r["wall_time"] for r in arm_runs])),
            }
        # the same optimum in fewer drops: when does each arm's best drop so far reach the
        # median value sqp's recommended design re-verifies at at the full budget?
        sqp_final = arms.get("sqp", {}).get("checkpoints", {}).get(max(c for c in CHECKPOINTS if c <= budget), {})
        level = sqp_final.get("median")
        for arm, a in arms.items():
            arm_runs = [r for r in runs if r["task"] == task and r["arm"] == arm]
            reach = [drops_to(r["sequence"], level * (1 + SAME_VALUE)) for r in arm_runs] if level is not None else []
            a["drops_to_sqp_final"] = reach
            a["median_drops_to_sqp_final"] = (float(np.median([t if t is not None else math.inf for t in reach]))
                                              if reach else None)
        summary[task] = {"best_feasible": best, "target": target, "sqp_final": level, "arms": arms}
    return summary


def _q(values: np.ndarray, q: float) -> float | None:
    if values.size == 0:
        return None
    v = float(np.percentile(values, q, method="inverted_cdf"))
    return v if math.isfinite(v) else None


def table(summary: dict, budget: int) -> str:
    lines = []
    for task, s in summary.items():
        level = "—" if s.get("sqp_final") is None else f"{s['sqp_final']:.4f}"
        lines.append(f"\n{task}: best feasible re-verified {s['best_feasible']:.4f}, target (+1 %) {s['target']:.4f}; "
                     f"sqp's median at {budget} drops {level}\n")
        head = "| arm | " + " | ".join(f"{c} drops" for c in CHECKPOINTS if c <= budget) + \
            " | drops to target (median; per seed) | drops to sqp's final value (median; per seed) | " \
            "failed drops / landings |"
        lines += [head, "|" + " --- |" * (head.count("|") - 1)]
        for arm, a in s["arms"].items():
            cells = []
            for c in CHECKPOINTS:
                if c > budget:
                    continue
                p = a["checkpoints"][c]
                if p["median"] is None:
                    cells.append(f"none feasible ({p['feasible']}/{p['n']})")
                else:
                    low = "∞" if p["q25"] is None else f"{p['q25']:.3f}"
                    high = "∞" if p["q75"] is None else f"{p['q75']:.3f}"
                    cells.append(f"{p['median']:.3f} [{low}–{high}] ({p['feasible']}/{p['n']})")
            texts = []
            for key in ("drops_to_target", "drops_to_sqp_final"):
                per_seed = ", ".join("—" if t is None else str(t) for t in a[key])
                median = a[f"median_{key}"]
                texts.append(("—" if median is None or not math.isfinite(median) else f"{median:.0f}") + f" ({per_seed})")
            lines.append(f"| {arm} | " + " | ".join(cells) + f" | {texts[0]} | {texts[1]} | "
                         f"{a['failed_runs']} / {a['failed_landings']} |")
    return "\n".join(lines)


def plot(summary: dict, runs: list[dict], budget: int, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = list(summary)
    figure, axes = plt.subplots(1, len(tasks), figsize=(6.5 * len(tasks), 4.8), squeeze=False)
    colours = dict(zip(ARMS, ("tab:blue", "tab:orange", "tab:green", "tab:red")))
    for ax, task in zip(axes[0], tasks):
        s = summary[task]
        for arm, a in s["arms"].items():
            xs = [c for c in CHECKPOINTS if c <= budget and a["checkpoints"][c]["median"] is not None]
            med = [a["checkpoints"][c]["median"] for c in xs]
            low = [a["checkpoints"][c]["q25"] or np.nan for c in xs]
            high = [a["checkpoints"][c]["q75"] if a["checkpoints"][c]["q75"] is not None else np.nan for c in xs]
            ax.plot(xs, med, "o-", color=colours[arm], label=f"{arm} (re-verified median)")
            ax.fill_between(xs, low, high, color=colours[arm], alpha=0.15)
            for r in (r for r in runs if r["task"] == task and r["arm"] == arm):
                best, trace = math.inf, []
                for row in r["sequence"]:
                    if row["feasible"] and row["objective"] is not None:
                        best = min(best, row["objective"])
                    trace.append((row["drops"], best))
                t = np.array(trace, float)
                ax.step(t[:, 0], t[:, 1], where="post", color=colours[arm], alpha=0.25, lw=0.8)
        ax.axhline(s["target"], color="k", ls="--", lw=0.8, label="target (+1 % of the best)")
        ax.set_title(task)
        ax.set_xlabel("real drops")
        ax.set_ylabel("load factor [g]")
        ax.set_xlim(0, budget)
        starts = [r["sequence"][0]["objective"] for r in runs if r["task"] == task and r["sequence"]
                  and r["sequence"][0]["objective"] is not None]
        if math.isfinite(s["best_feasible"]) and starts:
            ax.set_ylim(s["best_feasible"] * 0.97, max(starts) * 1.02)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="lower left")
    figure.suptitle("Best feasible design against real drops (lines: each seed's best drop so far)")
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=120)
    plt.close(figure)


def _run_arm_job(args: tuple) -> dict:
    return run_arm(*args)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", default="task1-2025kg-n_min,task3-3375kg-n_min")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--budget", type=int, default=160)
    parser.add_argument("--arms", default=",".join(ARMS))
    parser.add_argument("--jobs", type=int, default=2, help="arm runs at once (each runs its drops in-process)")
    parser.add_argument("--out", type=Path, default=OUT, help="folder of the runs and results")
    parser.add_argument("--from-results", action="store_true",
                        help="only the summary, table and plot again, from OUT/results.json")
    parser.add_argument("--refined-only", action="store_true",
                        help="only the re-verification at half the element length, from OUT/results.json")
    args = parser.parse_args()
    out = args.out
    if args.refined_only:
        from mjgear.io import read_json, write_json

        data = read_json(out / "results.json")
        data["refined"] = run_refined_check(data, out, args.jobs)
        write_json(out / "results.json", data)
        print(refined_table(data["refined"]))
        return
    if args.from_results:
        from mjgear.io import read_json, write_json

        data = read_json(out / "results.json")
        tasks = list(dict.fromkeys(r["task"] for r in data["runs"]))
        data["summary"] = summarize(data["runs"], data["verified"], tasks, data["seeds"], data["budget"])
        write_json(out / "results.json", data)
        plot(data["summary"], data["runs"], data["budget"], out / "convergence.png")
        print(table(data["summary"], data["budget"]))
        return
    tasks = args.tasks.split(",")
    arms = args.arms.split(",")
    jobs = [(task, seed, arm, args.budget, out) for task in tasks for seed in range(1, args.seeds + 1) for arm in arms]
    start = time.perf_counter()
    runs: list[dict] = []
    context = multiprocessing.get_context("forkserver")
    with concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs, mp_context=context) as pool:
        futures = {pool.submit(_run_arm_job, job): job for job in jobs}
        for future in concurrent.futures.as_completed(futures):
            r = future.result()
            runs.append(r)
            last = r["sequence"][-1]["drops"] if r["sequence"] else 0
            print(f"[{len(runs)}/{len(jobs)}] {r['task']} {r['arm']} seed {r['seed']}: {last} drops, "
                  f"{r['wall_time']:.0f} s ({time.perf_counter() - start:.0f} s in all)", file=sys.stderr, flush=True)
    # re-verify the recommended designs at the checkpoints, one task per job
    items: dict[str, list] = {task: [] for task in tasks}
    for r in runs:
        problem = seeded_problem(r["task"], r["seed"], r["arm"], args.budget)
        for c in CHECKPOINTS:
            if c > args.budget:
                continue
            rows = [row for row in r["sequence"] if row["drops"] <= c]
            items[r["task"]].append((r["seed"], r["arm"], c, recommended(problem, r["arm"], rows, r["seed"])))
    verified: list[dict] = []
    with concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs, mp_context=context) as pool:
        for task, result in zip(tasks, pool.map(reverify, tasks, [items[t] for t in tasks], [out] * len(tasks))):
            verified += [dict(v, task=task) for v in result]
    summary = summarize(runs, verified, tasks, args.seeds, args.budget)
    out.mkdir(parents=True, exist_ok=True)
    from mjgear.io import write_json

    data = {"budget": args.budget, "seeds": args.seeds, "summary": summary, "verified": verified, "runs": runs}
    data["refined"] = run_refined_check(data, out, args.jobs)
    data["wall_time"] = time.perf_counter() - start
    write_json(out / "results.json", data)
    plot(summary, runs, args.budget, out / "convergence.png")
    print(table(summary, args.budget))
    print("\nAt half the element length:\n" + refined_table(data["refined"]))
    print(f"\n{len(jobs)} runs in {time.perf_counter() - start:.0f} s; {out / 'results.json'}, {out / 'convergence.png'}")


if __name__ == "__main__":
    main()
