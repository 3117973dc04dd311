"""The trust region's levers against the 40-drop bar, one change at a time (``make bench-tr-levers``).

Run from the repository root: ``.venv/bin/python benchmarks/bench_tr_levers.py [--seeds 5]
[--budget 40] [--task task1-2025kg-n_min] [--levers baseline,sigma-0,...] [--jobs 2]``.

Issue #13 asks ``mjgear optimize data/problems/task1-2025kg-n_min.toml --budget 40`` for a
re-verified feasible design within 1 % of the best known load factor (2.363 g, found by the
trust region in 160 drops, ``make bench-optimizers``). This script runs exactly that
(``mjgear.optimize.run.optimize`` with ``budget=40``, the start jittered by 1e-9 per seed as
``bench_optimizers.py`` does) once with the default method and once per lever, each lever a
single change from the default:

- the issue's own levers: the stencil radius, the GP noise term (fitted, or set at the
  measured noise), the σ-tightening of the metric constraints, the extra drop where the GP
  is unsure along a step, the ratio test's shrink factor and largest region, the merit's
  penalty;
- model choices: the outputs modelled as logarithms (the strain grows steeply once a tube
  yields), the max strain modelled zone by zone, a linear trend in the GP kernel, the
  hyperparameters re-optimized at every step;
- a diagnostic, not a lever: the same problem without its strain constraint, which shows
  what that constraint costs the method at this budget (its result does not meet the
  problem and is not compared with the bar).

A lever is applied in the worker process by setting a module constant or a setting, or by
replacing the trust region's surrogate or models class with a subclass; ``LEVERS`` names each
attribute it touches, and ``tests/test_benchmarks.py`` checks that they still exist.

``--trace SEED`` instead prints the default method's steps on one seed, each drop against
what the GPs predicted there. ``--offline [ARCHIVES]`` instead measures how well four models of the max strain predict the
next drop of the trust region's runs of ``make bench-optimizers`` (no drop is run), then
runs 5 drops along the steepest descent of the first run's stencil gradient.

Results: ``out/bench-tr-levers/results.json`` (each finished run is written at once, and a
rerun skips it) and a Markdown table on stdout: per seed the re-verified load factor and
whether the replicates' mean met every constraint, the median, and the change of the
median from the default.
"""

from __future__ import annotations

import os

for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import argparse  # noqa: E402
import concurrent.futures
import dataclasses
import math
import multiprocessing
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

OUT = Path("out/bench-tr-levers")
BEST_KNOWN = 2.363
"""The best re-verified task-1 load factor any optimizer has found [g] (README, "The
optimizers compared", 2026-12-17); the bar is 1 % above it."""


# --------------------------------------------------------------------------- the levers
def _surrogate_subclass(kind: str) -> type:
    """A ``mjgear.optimize.surrogate.Surrogate`` subclass for the model-choice levers."""
    from sklearn.gaussian_process.kernels import ConstantKernel, DotProduct, WhiteKernel

    from mjgear.optimize.surrogate import Surrogate

    class LeverSurrogate(Surrogate):
        def __init__(self, dimension: int, *, seed: int = 0, restarts: int = 2, kernel=None) -> None:
            super().__init__(dimension, seed=seed, restarts=restarts, kernel=kernel)
            self._log = False
            if kernel is not None:
                return
            matern = self.gp.kernel.k1  # the default kernel is (constant × Matérn) + white noise
            if kind == "trend":
                self.gp.kernel = (matern + ConstantKernel(0.1, (1e-4, 1e2)) * DotProduct(1.0, "fixed")
                                  + WhiteKernel(1e-4, (1e-10, 1e-1)))
            elif kind.startswith("noise"):
                self.gp.kernel = matern + WhiteKernel(float(kind.split("=")[1]), "fixed")

        def fit(self, u, y):
            y = np.asarray(y, float)
            finite = y[np.isfinite(y)]
            self._log = kind == "log" and finite.size > 0 and bool(np.all(finite > 0.0))
            return super().fit(u, np.log(y) if self._log else y)

        def predict(self, u):
            mean, std = super().predict(u)
            # the median and the delta-method σ of the output: the trust region tightens a
            # constraint by mean ± k σ, which is e^m (1 ± k s), not the log-normal quantile
            # e^(m ± k s); the two differ by (k s)²/2 relative
            if self._log:
                mean = np.exp(mean)
                return mean, mean * std
            return mean, std

    return LeverSurrogate


ZONES = 4
"""The strain-zones lever splits each half cross member into this many equal parts of its
arc length (centre span, upper bend, leg, lower bend on the reference)."""


def zone_strains(d) -> list[float]:
    """Peak strain of each zone of the governing forward and rear half members, worst over
    the design's drop cases [-] (their maximum is the design's ``max_strain`` when the
    skids do not govern)."""
    zones = []
    for e in d.evaluations:
        row = []
        for member in ("fwd", "rear"):
            strain = np.asarray(e.metrics[f"strain_{member}"], float)
            s = np.asarray(e.metrics[f"strain_{member}_arc_length"], float)
            s = s / s[-1]
            row += [float(strain[(s >= k / ZONES) & (s <= (k + 1) / ZONES)].max()) for k in range(ZONES)]
        zones.append(row)
    return list(np.max(zones, axis=0))


def _zone_models_class() -> type:
    """``mjgear.optimize.trust_region._Models`` with the max strain modelled zone by zone: one GP per
    zone's peak strain, and the max-strain margin the least of the zones' (a max of smooth
    functions is not smooth where the governing zone changes; each zone's peak is)."""
    import mjgear.optimize.trust_region as tr

    class ZoneModels(tr._Models):
        def __init__(self, run, previous) -> None:
            super().__init__(run, previous)
            names = run.outputs()
            self.zone_output = names.index("max_strain") if "max_strain" in names[1:] else None
            self.zones: list = []
            if self.zone_output is None:
                return
            ok = [d for d in run.evaluator.history if d.ok]
            u = np.array([run.problem.to_unit(d.x) for d in ok])
            z = np.array([zone_strains(d) for d in ok])
            held = previous is not None and previous.zones and previous.n_optimized == self.n_optimized
            for k in range(z.shape[1]):
                kernel = previous.zones[k].gp.kernel_ if held else None
                self.zones.append(tr.Surrogate(run.problem.dimension, seed=run.settings.seed, restarts=0,
                                               kernel=kernel).fit(u, z[:, k]))

        def predict(self, points):
            out = super().predict(points)
            if self.zone_output is None:
                return out
            j = self.zone_output - 1
            constraint = self.constraints[j]
            means, stds = (np.array(v) for v in zip(*(m.predict(points) for m in self.zones)))
            out["mean_margins"][:, j] = tr._margins(constraint, means).min(axis=0)
            out["safe_margins"][:, j] = (tr._margins(constraint, means + self.sigma * stds)
                                         - tr.ROUNDING_ALLOWANCE).min(axis=0)
            return out

    return ZoneModels


@dataclasses.dataclass(frozen=True)
class Lever:
    """One change from the default method.

    Attributes
    ----------
    name : str
    change : str
        What it changes, for the table.
    constants : dict
        ``mjgear.optimize.trust_region`` module constants to set.
    settings : dict
        ``OptimizerSettings`` fields to replace.
    surrogate : str
        "" (the default GP), "log", "trend" or "noise=<variance>" (``_surrogate_subclass``).
    zones : bool
        The max strain modelled zone by zone (``_zone_models_class``).
    drop_constraints : tuple of str
        Metric constraints removed (the diagnostic).
    """

    name: str
    change: str
    constants: dict = dataclasses.field(default_factory=dict)
    settings: dict = dataclasses.field(default_factory=dict)
    surrogate: str = ""
    zones: bool = False
    drop_constraints: tuple = ()


LEVERS: tuple[Lever, ...] = (
    Lever("baseline", "the default method"),
    Lever("stencil-0.1", "stencil and first region radius 0.1 (default 0.2)", settings={"initial_radius": 0.1}),
    Lever("stencil-0.3", "stencil and first region radius 0.3", settings={"initial_radius": 0.3}),
    Lever("noise-1e-8", "GP noise fixed at variance 1e-8 of the standardized output (near the measured noise)",
          surrogate="noise=1e-8"),
    Lever("noise-1e-6", "GP noise set at variance 1e-6, not fitted", surrogate="noise=1e-6"),
    Lever("sigma-0", "metric constraints tightened by 0 σ (default 1)", settings={"feasibility_sigma": 0.0}),
    Lever("sigma-2", "metric constraints tightened by 2 σ", settings={"feasibility_sigma": 2.0}),
    Lever("midpoint-always", "the midpoint verified at every step (default: where σ > 2× the predicted decrease)",
          constants={"UNSURE": 0.0}),
    Lever("midpoint-never", "the midpoint never verified", constants={"UNSURE": math.inf}),
    Lever("shrink-0.75", "a poor step shrinks the region to 0.75 of it (default 0.5)", constants={"SHRINK": 0.75}),
    Lever("max-radius-1", "largest region half-width 1.0 (default 0.5)", constants={"MAX_RADIUS": 1.0}),
    Lever("penalty-3", "L1 merit penalty 3 (default 10)", constants={"MERIT_PENALTY": 3.0}),
    Lever("penalty-30", "L1 merit penalty 30", constants={"MERIT_PENALTY": 30.0}),
    Lever("log-outputs", "every positive output modelled as its logarithm", surrogate="log"),
    Lever("linear-trend", "a linear trend (dot-product kernel) added to every GP", surrogate="trend"),
    Lever("strain-zones", f"the max strain modelled as {ZONES} zones per half member, one GP each", zones=True),
    Lever("refit-every-step", "GP hyperparameters re-optimized at every step (default: at 25 % more data)",
          constants={"REFIT_GROWTH": 1.0}),
    Lever("no-strain-constraint", "diagnostic: the problem without its strain constraint",
          drop_constraints=("max_strain",)),
)


def apply(lever: Lever) -> None:
    """Apply ``lever`` to this process's ``mjgear.optimize.trust_region``."""
    import mjgear.optimize.trust_region as tr

    for name, value in lever.constants.items():
        if not hasattr(tr, name):
            raise AttributeError(f"lever {lever.name}: mjgear.optimize.trust_region has no {name}")
        setattr(tr, name, value)
    for name, wanted in (("Surrogate", lever.surrogate), ("_Models", lever.zones)):
        if wanted and not hasattr(tr, name):
            raise AttributeError(f"lever {lever.name}: mjgear.optimize.trust_region has no {name}")
    if lever.surrogate:
        tr.Surrogate = _surrogate_subclass(lever.surrogate)
    if lever.zones:
        tr._Models = _zone_models_class()


def lever_problem(task: str, seed: int, budget: int, lever: Lever):
    from bench_optimizers import seeded_problem

    problem = seeded_problem(task, seed, "trust-region", budget)
    if lever.settings:
        problem = dataclasses.replace(problem, optimizer=dataclasses.replace(problem.optimizer, **lever.settings))
    if lever.drop_constraints:
        problem = dataclasses.replace(problem, constraints=tuple(c for c in problem.constraints
                                                                 if c.metric not in lever.drop_constraints))
    return problem


def run_one(task: str, seed: int, budget: int, lever_name: str) -> dict[str, Any]:
    """One ``--budget`` run of the trust region with one lever (in a fresh worker process)."""
    from mjgear.optimize.run import optimize

    lever = next(lv for lv in LEVERS if lv.name == lever_name)
    apply(lever)
    problem = lever_problem(task, seed, budget, lever)
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as run_dir:
        result = optimize(problem, run_dir=run_dir, workers=1, budget=budget)
    verification = result.verification
    return {"task": task, "seed": seed, "lever": lever_name, "budget": budget,
            "load_factor": float(verification.objective_mean) if verification else None,
            "feasible": bool(verification.feasible) if verification else False,
            "drops": int(result.nfev), "wall_time": time.perf_counter() - start, "code": code_version()}


def code_version() -> str:
    """SHA-256 (first 16 hex digits) of what a run depends on: the package, its templates
    and data, and the two benchmark scripts. A rerun reuses a finished run only when it
    matches (a run of older code is run again, not silently kept)."""
    import hashlib

    root = Path(__file__).resolve().parent.parent
    digest = hashlib.sha256()
    files = [p for folder in ("mjgear", "templates", "data") for p in sorted((root / folder).rglob("*"))
             if p.is_file() and "__pycache__" not in p.parts]
    files += [root / "benchmarks" / "bench_tr_levers.py", root / "benchmarks" / "bench_optimizers.py"]
    for path in files:
        digest.update(str(path.relative_to(root)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _job(args: tuple) -> dict[str, Any]:
    return run_one(*args)


def table(runs: list[dict], levers: list[str], seeds: int) -> str:
    by = {(r["lever"], r["seed"]): r for r in runs}
    base = [by[("baseline", s)]["load_factor"] for s in range(1, seeds + 1) if ("baseline", s) in by]
    base_median = float(np.median(base)) if base else math.nan
    lines = ["| lever | change | " + " | ".join(f"seed {s}" for s in range(1, seeds + 1))
             + " | median [g] | Δ median |",
             "| --- | --- | " + " | ".join("---" for _ in range(seeds)) + " | --- | --- |"]
    for name in levers:
        lever = next(lv for lv in LEVERS if lv.name == name)
        cells, values = [], []
        for s in range(1, seeds + 1):
            r = by.get((name, s))
            if r is None or r["load_factor"] is None:
                cells.append("–")
                continue
            if r["feasible"]:  # the median is of the re-verified feasible designs
                values.append(r["load_factor"])
            cells.append(f"{r['load_factor']:.3f}" + ("" if r["feasible"] else " (infeasible)"))
        median = float(np.median(values)) if values else math.nan
        delta = "" if name == "baseline" else f"{100 * (median / base_median - 1):+.1f} %"
        lines.append(f"| `{name}` | {lever.change} | " + " | ".join(cells) + f" | {median:.3f} | {delta} |")
    return "\n".join(lines)


# --------------------------------------------------------------------------- diagnostics
def _archive_runs(task: str, archives: Path) -> list[tuple[Any, list]]:
    """The successful drops of every trust-region run of ``make bench-optimizers`` on ``task``,
    in the order they ran: (problem, [(unit point, metrics dict)])."""
    import json
    import sqlite3

    from mjgear.optimize.problem import load_problem

    problem = load_problem(Path("data/problems") / f"{task}.toml")
    runs = []
    for path in sorted((archives / task).glob("trust-region-seed*/archive.sqlite")):
        rows = []
        with sqlite3.connect(path) as db:
            for design, metrics, status in db.execute(
                    "select design, metrics, status from evaluations order by sequence"):
                if status != "ok":
                    continue
                parameters = json.loads(design)["parameters"]
                x = np.array([parameters[name]["value"] for name in problem.variables])
                rows.append((problem.to_unit(x), json.loads(metrics)))
        runs.append(rows)
    if not runs:
        raise SystemExit(f"no trust-region archives under {archives / task}: run make bench-optimizers first")
    return problem, runs


def offline_strain_models(task: str, archives: Path, limit: float = 0.022) -> str:
    """One-step-ahead error of the strain margin, (limit − ε)/limit, predicted by a GP
    trained on the first k drops of each trust-region run (k = 19, 23, …, 79), for four
    models of the max strain: itself, its logarithm, the stress it takes (σ(ε) of the
    material's Ramberg–Osgood law), and the largest of ZONES zones per half member."""
    from types import SimpleNamespace

    from mjgear.structure.library import get_material
    from mjgear.optimize.surrogate import Surrogate

    problem, runs = _archive_runs(task, archives)
    material = get_material(problem.start.material)
    strain_grid = np.linspace(0.0, material.failure_strain, 20001)
    stress_grid = material.stress(strain_grid)  # monotone up to Ftu at ε_f
    transforms = {
        "max strain": (lambda e: e, lambda y: y),
        "its logarithm": (np.log, np.exp),
        "the stress it takes": (lambda e: np.interp(e, strain_grid, stress_grid) / material.yield_stress,
                                lambda y: np.interp(y * material.yield_stress, stress_grid, strain_grid)),
    }
    errors: dict[str, list[float]] = {name: [] for name in [*transforms, f"{ZONES} zones per half member"]}
    for rows in runs:
        u = np.array([r[0] for r in rows])
        strain = np.array([r[1]["max_strain"] for r in rows])
        zones = np.array([zone_strains(SimpleNamespace(evaluations=[SimpleNamespace(metrics=r[1])])) for r in rows])
        for k in range(19, min(80, len(rows) - 1), 4):
            actual = (limit - strain[k]) / limit
            for name, (forward, back) in transforms.items():
                model = Surrogate(problem.dimension, seed=0, restarts=0).fit(u[:k], forward(strain[:k]))
                predicted = back(model.predict(u[k][None, :])[0])[0]
                errors[name].append((limit - predicted) / limit - actual)
            predicted = max(Surrogate(problem.dimension, seed=0, restarts=0).fit(u[:k], zones[:k, j])
                            .predict(u[k][None, :])[0][0] for j in range(zones.shape[1]))
            errors[f"{ZONES} zones per half member"].append((limit - predicted) / limit - actual)
    lines = ["| model of the max strain | predictions | median abs. error of the margin | 90th percentile |",
             "| --- | --- | --- | --- |"]
    for name, e in errors.items():
        e = np.abs(e)
        lines.append(f"| {name} | {e.size} | {np.median(e):.3f} | {np.percentile(e, 90):.3f} |")
    return "\n".join(lines)


DESCENT_STEPS = (0.1, 0.2, 0.3, 0.45, 0.6)


def descent_line(task: str, archives: Path) -> str:
    """Real drops along the steepest descent of the load factor's stencil gradient (the first
    seed's start and its 18 coordinate drops, from the archive of ``make bench-optimizers``),
    u = clip(u₀ − α g/|g|∞, 0, 1), without the geometry limit; their margins."""
    import tempfile

    from mjgear.optimize.archive import Archive
    from mjgear.optimize.evaluation import Evaluator

    problem, runs = _archive_runs(task, archives)
    rows = runs[0][:problem.dimension + 1]
    u0, f0 = rows[0][0], rows[0][1][problem.objective]
    moved = [int(np.sum(np.abs(u - u0) > 1e-2)) for u, _ in rows[1:]]  # the grid moves the others by < 1e-3
    axes = {int(np.argmax(np.abs(u - u0))) for u, _ in rows[1:]}
    if len(rows) < problem.dimension + 1 or moved != [1] * problem.dimension or len(axes) != problem.dimension:
        raise SystemExit("the first run's first drops are not the start and a full coordinate stencil "
                         "(a stencil drop failed?): no gradient to follow")
    gradient = np.zeros(problem.dimension)
    for u, metrics in rows[1:]:
        i = int(np.argmax(np.abs(u - u0)))
        gradient[i] = (metrics[problem.objective] - f0) / (u[i] - u0[i])
    direction = -gradient / np.max(np.abs(gradient))
    names = [c.label for c in problem.constraints]
    lines = ["| α | " + problem.objective + " | " + " | ".join(f"margin: {n}" for n in names) + " |",
             "| --- | --- | " + " | ".join("---" for _ in names) + " |"]
    with tempfile.TemporaryDirectory() as folder, Archive(Path(folder) / "archive.sqlite") as archive:
        points = [problem.from_unit(np.clip(u0 + a * direction, 0.0, 1.0)) for a in DESCENT_STEPS]
        for a, d in zip(DESCENT_STEPS, Evaluator(problem, archive).evaluate(points)):
            cells = " | ".join(f"{m:+.3f}" for m in d.margins) if d.ok else d.message
            lines.append(f"| {a} | {d.objective:.3f} | {cells} |")
    return "\n".join(lines)


def trace(task: str, seed: int, budget: int) -> str:
    """The default method's steps on one seed: the region, and per output the drop's value
    against the GP means' prediction there (objective; normalized margins of the metric
    constraints), and whether the step moved the centre."""
    import mjgear.optimize.trust_region as tr
    from mjgear.optimize.run import optimize

    steps: list[dict] = []
    subproblem, evaluate = tr._subproblem, tr._evaluate_on_grid

    def traced_subproblem(models, centre, radius, scale):
        steps.append({"centre": np.array(centre, float), "radius": radius, "models": models})
        return subproblem(models, centre, radius, scale)

    def traced_evaluate(run, units):
        results = evaluate(run, units)
        if steps and "results" not in steps[-1] and run.stage.startswith("tr "):
            prediction = steps[-1]["models"].predict(np.array(units))
            steps[-1].update(results=results, points=[np.array(u, float) for u in units], prediction=prediction)
        return results

    tr._subproblem, tr._evaluate_on_grid = traced_subproblem, traced_evaluate
    problem = lever_problem(task, seed, budget, LEVERS[0])
    with tempfile.TemporaryDirectory() as run_dir:
        optimize(problem, run_dir=run_dir, workers=1, budget=budget)
    steps = [s for s in steps if "results" in s]
    names = [c.metric for c in problem.metric_constraints]
    lines = ["| step | region Δ | " + problem.objective + ": drop / GP | "
             + " | ".join(f"{n} margin: drop / GP" for n in names) + " | centre moved |",
             "| --- | --- | --- | " + " | ".join("---" for _ in names) + " | --- |"]
    for k, step in enumerate(steps):
        d, p = step["results"][0], step["prediction"]
        moved = "" if k + 1 == len(steps) else ("yes" if not np.array_equal(steps[k + 1]["centre"], step["centre"])
                                                else "no")
        if d.ok:
            cells = " | ".join(f"{d.margins[j]:+.3f} / {p['mean_margins'][0, j]:+.3f}" for j in range(len(names)))
            lines.append(f"| {k + 1} | {step['radius']:.3g} | {d.objective:.3f} / {p['f'][0]:.3f} | {cells} | {moved} |")
        else:
            lines.append(f"| {k + 1} | {step['radius']:.3g} | failed: {d.message} | " + " | ".join("" for _ in names)
                         + f" | {moved} |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="task1-2025kg-n_min")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--budget", type=int, default=40)
    parser.add_argument("--levers", default=",".join(lv.name for lv in LEVERS))
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=OUT)
    parser.add_argument("--offline", type=Path, nargs="?", const=Path("out/bench-optimizers"), default=None,
                        metavar="ARCHIVES", help="instead of the levers: the strain models' one-step-ahead errors "
                        "on the trust region's drops of make bench-optimizers (default out/bench-optimizers), "
                        "and 5 drops along the steepest descent of its first stencil")
    parser.add_argument("--trace", type=int, metavar="SEED", default=None,
                        help="instead of the levers: the default method's steps on one seed, drop against GP")
    args = parser.parse_args()
    from mjgear.io import read_json, write_json

    if args.trace is not None:
        print(trace(args.task, args.trace, args.budget))
        return

    if args.offline is not None:
        print(offline_strain_models(args.task, args.offline))
        print()
        print(descent_line(args.task, args.offline))
        return

    levers = args.levers.split(",")
    unknown = sorted(set(levers) - {lv.name for lv in LEVERS})
    if unknown:
        parser.error(f"--levers: unknown {unknown}; known: {[lv.name for lv in LEVERS]}")
    path = args.out / "results.json"
    code = code_version()
    runs: list[dict] = [r for r in (read_json(path)["runs"] if path.exists() else []) if r.get("code") == code]
    done = {(r["task"], r["seed"], r["lever"], r["budget"]) for r in runs}
    jobs = [(args.task, s, args.budget, name) for name in levers for s in range(1, args.seeds + 1)
            if (args.task, s, name, args.budget) not in done]
    start = time.perf_counter()
    # one process per run: a lever patches module state, which must not leak into the next run
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs, mp_context=context,
                                                max_tasks_per_child=1) as pool:
        futures = [pool.submit(_job, job) for job in jobs]
        try:
            for k, future in enumerate(concurrent.futures.as_completed(futures), 1):
                r = future.result()
                runs.append(r)
                args.out.mkdir(parents=True, exist_ok=True)
                write_json(path, {"best_known": BEST_KNOWN, "code": code, "runs": runs})
                value = "no design" if r["load_factor"] is None else f"{r['load_factor']:.4f} g"
                print(f"[{k}/{len(jobs)}] {r['lever']} seed {r['seed']}: {value}"
                      f"{'' if r['feasible'] else ' infeasible'}, {r['drops']} drops, {r['wall_time']:.0f} s "
                      f"({time.perf_counter() - start:.0f} s in all)", file=sys.stderr, flush=True)
        except BaseException:
            pool.shutdown(cancel_futures=True)  # the finished runs are written; a rerun does the rest
            raise
    mine = [r for r in runs if r["task"] == args.task and r["budget"] == args.budget]
    print(table(mine, levers, args.seeds))
    print(f"\nbar: {1.01 * BEST_KNOWN:.3f} g (1 % above the best known {BEST_KNOWN} g); {path}")


if __name__ == "__main__":
    main()
