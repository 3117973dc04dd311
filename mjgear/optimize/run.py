"""Optimization of gear designs on real drops (docs/design.md §7, docs/optimization.md).

:func:`optimize` runs a problem with the method its ``[optimizer] method`` names: the
default trust region on GP surrogates (:mod:`mjgear.optimize.trust_region`), or, here, the paper's
pipeline (``"paper"``) or plain finite-difference SQP (``"sqp"``, steps 4 alone). Every
method ends by re-verifying its best design as ``best_design.toml`` writes it.

The paper's pipeline, on the unit box of the problem's design variables:

1. **Design of experiments**: the start design and a Latin hypercube
   (``scipy.stats.qmc``), simulated by real drops.
2. **Surrogates**: one Gaussian process per output (objective, each metric constraint),
   :mod:`mjgear.optimize.surrogate`, with leave-one-out accuracy.
3. **Screening**: multi-start SLSQP on the GP means, each metric constraint holding by
   ``feasibility_sigma`` GP standard deviations, geometry constraints exact; the best
   distinct candidates are verified by real drops and added to the data (a few infill rounds).
4. **SQP refinement**: SLSQP on the real simulation from the best verified feasible point
   (if none is feasible, a first phase minimizes the constraint violation), with
   forward finite-difference gradients whose step is chosen above the simulation's
   measured numerical noise; the perturbed drops of a gradient run in parallel.

Every drop goes through :class:`mjgear.optimize.evaluation.Evaluator` and its SQLite archive, so a
rerun of the same problem in the same directory (``--resume``) redoes nothing that
finished: every stage is deterministic given the archive (seeded sampling and fits).
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import math
import multiprocessing
import os
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.optimize import minimize
from scipy.stats import qmc
from threadpoolctl import threadpool_limits

from mjgear.optimize.archive import Archive
from mjgear.gear.deck import load_gear
from mjgear.gear.design import GearDesign
from mjgear.io import writable
from mjgear.optimize.methods import Method, method_named, register_method
from mjgear.optimize.evaluation import BudgetExhausted, DesignEvaluation, Evaluator, Progress, default_workers
from mjgear.simulation.metrics import DropMetrics
from mjgear.optimize.problem import Problem
from mjgear.optimize.surrogate import Accuracy, Surrogate
from mjgear.errors import BudgetWarning, StopRequested

FloatArray = npt.NDArray[np.float64]

NOISE_OFFSETS = (-2, -1, 1, 2)
"""Offsets (in units of NOISE_SPACING) of the noise probe along a random direction."""
NOISE_SPACING = 2.0e-3
"""Spacing of the noise probe in unit-box coordinates."""
FD_STEP_RANGE = (0.01, 0.15)
"""Finite-difference steps are kept in this range of the unit box."""
FD_SIGNAL_TO_NOISE = 10.0
"""A finite-difference step should change an output by this many noise standard deviations."""
TRUST_RADIUS = 0.15
"""Half-width (unit box) of the box each SLSQP call on the real simulation is confined to."""
MERIT_PENALTY = 10.0
"""L1 merit f/|f₀| + MERIT_PENALTY Σ violation: picks the SQP start among the evaluated
designs (a nearly feasible design with a much better objective beats a feasible poor one)
and decides whether a trust box is moved."""
DEDUPE_DISTANCE = 0.02
"""Screening candidates closer than this (unit box) to a known point are not re-run."""


@dataclass(frozen=True)
class OptimizationState:
    """What a callback sees: the stage, the SQP iteration, the best design so far."""

    stage: str
    nit: int
    nfev: int
    x: FloatArray
    fun: float
    feasible: bool


@dataclass(frozen=True)
class StageRecord:
    """One row of the history: a design evaluated during a stage."""

    stage: str
    iteration: int
    x: FloatArray
    objective: float
    violation: float
    feasible: bool


BLAS_THREADS = 1
"""BLAS threads of the optimization's own process. Its GP solves are small: on the two cores,
100 trust-region steps on the analytic stand-in took 30 s with the BLAS's default threads beside
other work and 10 s with one (the triangular solves 11 times faster); the drops run in worker
processes (docs/performance.md)."""

REFINED_MODELS = ("drop",)
"""Evaluation models with a mesh: their recommended design is dropped again on a mesh twice as fine."""


@dataclass(frozen=True, eq=False)
class RefinedCheck:
    """The recommended design dropped once more, in every case, on a mesh twice as fine (every
    element split in two: ``ModelSettings.subdivision``), beyond the budget: whether it still
    meets every constraint there. Reported, not judged: the design sits where the optimizer's
    mesh put it, and a miss says by how much the default mesh under-reads it (docs/optimization.md).

    Attributes
    ----------
    subdivision : int
        The finer mesh's ``ModelSettings.subdivision``.
    evaluation : DesignEvaluation
        The design on it.
    """

    subdivision: int
    evaluation: DesignEvaluation

    @property
    def feasible(self) -> bool:
        return self.evaluation.feasible

    def to_dict(self, problem: Problem | None = None) -> dict[str, Any]:
        e = self.evaluation
        return {"subdivision": self.subdivision, "feasible": e.feasible, "message": e.message,
                "objective": float(e.objective) if math.isfinite(e.objective) else None,
                "constraints": (constraint_table(problem, e) if problem is not None
                                else [float(m) if math.isfinite(m) else None for m in e.margins])}


@dataclass(frozen=True, eq=False)
class OptimizationResult:
    """The outcome of :func:`optimize` (scipy's field names plus the design and its metrics).

    Attributes
    ----------
    x : ndarray
        Best design variables [SI].
    fun : float
        Objective at x (worst over the cases).
    success : bool
        x is feasible and the run ended normally (not by budget or callback).
    message : str
    nit : int
        SQP iterations on the real simulation.
    nfev : int
        Drops run (new, not from the archive).
    nfev_cached : int
        Drops answered by the archive.
    design : GearDesign
        The best design.
    metrics : DropMetrics or None
        Its metrics in the first drop case.
    initial : DesignEvaluation
    best : DesignEvaluation
    history : list of StageRecord
        Every evaluated design, in order.
    accuracy : dict
        Output name → LOO :class:`mjgear.optimize.surrogate.Accuracy` of the last fit.
    noise : dict
        Measured numerical noise (standard deviation) of each output and the chosen
        finite-difference step (unit box).
    variables : tuple of str
    wall_time : float
        [s]
    verification : mjgear.optimize.trust_region.Verification or None
        The trust-region method's recommended design re-verified by real drops (x and fun
        are then its rounded variables and the replicates' mean objective).
    refined : RefinedCheck or None
        The recommended design on a mesh twice as fine (drop problems).
    """

    x: FloatArray
    fun: float
    success: bool
    message: str
    nit: int
    nfev: int
    nfev_cached: int
    design: GearDesign
    metrics: DropMetrics | None
    initial: DesignEvaluation
    best: DesignEvaluation
    history: list[StageRecord] = field(repr=False)
    accuracy: dict[str, Accuracy] = field(default_factory=dict)
    noise: dict[str, float] = field(default_factory=dict)
    variables: tuple[str, ...] = ()
    wall_time: float = 0.0
    verification: Any = None
    refined: RefinedCheck | None = None

    def to_dict(self, problem: Problem | None = None) -> dict[str, Any]:
        """Plain data (SI) for result.json; with ``problem``, each constraint's margin by
        name with its value, limit and unit (:func:`constraint_table`)."""
        def clean(v: float) -> float | None:
            return float(v) if math.isfinite(v) else None

        return {
            "x": dict(zip(self.variables, map(float, self.x))),
            "fun": clean(self.fun),
            "success": self.success,
            "message": self.message,
            "nit": self.nit,
            "nfev": self.nfev,
            "nfev_cached": self.nfev_cached,
            "wall_time": self.wall_time,
            "initial": {"x": dict(zip(self.variables, map(float, self.initial.x))),
                        "objective": clean(self.initial.objective), "feasible": self.initial.feasible,
                        "violation": clean(self.initial.violation)},
            "best": {"objective": clean(self.best.objective), "feasible": self.best.feasible,
                     "constraints": (constraint_table(problem, self.best) if problem is not None
                                     else [clean(m) for m in self.best.margins])},
            "verification": (None if self.verification is None else self.verification.to_dict(
                self.variables, [c.label for c in problem.metric_constraints + problem.geometry_constraints]
                if problem is not None else [])),
            "refined": None if self.refined is None else self.refined.to_dict(problem),
            "metrics": None if self.metrics is None else self.metrics.to_dict(),
            "accuracy": {k: dataclasses.asdict(a) for k, a in self.accuracy.items()},
            "noise": {k: clean(v) for k, v in self.noise.items()},
            "history": [
                {"stage": r.stage, "iteration": r.iteration, "objective": clean(r.objective),
                 "violation": clean(r.violation), "feasible": r.feasible} for r in self.history
            ],
        }


def constraint_table(problem: Problem, evaluation: DesignEvaluation) -> dict[str, dict[str, Any]]:
    """Each constraint of ``problem`` at ``evaluation``, by its label: the value (worst over
    the cases), the limit, their SI unit and the normalized margin (≥ 0: met)."""
    from mjgear.gear.design import PARAMETER_TABLE
    from mjgear.optimize.problem import evaluate_expression

    metric_units = {"load_factor": "g", "ground_load_factor": "g", "max_strain": "-", "strain_variation": "-",
                    "strain_average": "-"}
    table: dict[str, dict[str, Any]] = {}
    design = problem.design(evaluation.x) if evaluation.ok or not evaluation.message.startswith("ValueError") else None
    for c, margin in zip(problem.metric_constraints + problem.geometry_constraints, evaluation.margins):
        if c.metric:
            value = evaluation.metric(c.metric, "max" if math.isfinite(c.upper) else "min")
            unit = metric_units.get(c.metric, "m")
        else:
            value = evaluate_expression(c.expression, design) if design is not None else math.nan
            names = [] if problem.on_deck else [n for n in PARAMETER_TABLE if n in c.expression]
            unit = "·".join(PARAMETER_TABLE[n].unit for n in names) if "*" in c.expression else \
                (PARAMETER_TABLE[names[0]].unit if names else "")
            unit = unit.replace("m·m", "m²")
        limit = c.lower if math.isfinite(c.lower) else c.upper
        table[c.label] = {"value": float(value) if math.isfinite(value) else None, "limit": float(limit),
                          "kind": "min" if math.isfinite(c.lower) else "max", "unit": unit,
                          "margin": float(margin) if math.isfinite(margin) else None}
    return table


# --------------------------------------------------------------------------- the run
class OptimizationRun:
    """State of one optimization: what a method (:mod:`mjgear.optimize.methods`) works on.

    A method evaluates designs with :meth:`evaluate` (unit-box points) or :meth:`evaluate_x`
    (variable values [SI]), which go through the run's archive, budget and progress; it may
    name its stages (:meth:`set_stage`), call the user's callback (:meth:`notify`), fit GP
    surrogates of the outputs (:meth:`fit`), set ``message`` and, if it re-verifies its own
    recommendation, ``recommended``."""

    def __init__(self, problem: Problem, evaluator: Evaluator, callback: Callable | None) -> None:
        self.problem = problem
        self.evaluator = evaluator
        self.callback = callback
        self.settings = problem.optimizer
        self.rng = np.random.default_rng(self.settings.seed)
        self.records: list[StageRecord] = []
        self.nit = 0
        self.accuracy: dict[str, Accuracy] = {}
        self.noise: dict[str, float] = {}
        self.stage = ""
        self.message = ""
        self.recommended: Any = None  # (DesignEvaluation, Verification): the re-verified recommendation
        self.stop_requested = False  # the callback asked the run to stop

    # ----------------------------------------------------------- evaluation
    def evaluate(self, units: list[FloatArray]) -> list[DesignEvaluation]:
        """Evaluate designs at unit-box points (real drops, or the archive's)."""
        return self.evaluate_x([self.problem.from_unit(u) for u in units])

    def evaluate_x(self, points: list[FloatArray]) -> list[DesignEvaluation]:
        """Evaluate designs at variable values [SI]."""
        results = self.evaluator.evaluate(points)
        for r in results:
            self.records.append(StageRecord(self.stage, self.nit, r.x, r.objective, r.violation, r.feasible))
        return results

    def notify(self) -> None:
        if self.callback is None:
            return
        best = self.evaluator.best
        x = best.x if best is not None else self.problem.x0
        state = OptimizationState(self.stage, self.nit, self.evaluator.new_evaluations, x,
                                  best.objective if best is not None else math.nan, bool(best and best.feasible))
        try:
            stop = self.callback(state)
        except StopIteration:
            stop = True
        if stop:
            raise StopRequested("stopped by the callback")

    def set_stage(self, stage: str) -> None:
        self.stage = stage
        self.evaluator.stage = stage

    # ----------------------------------------------------------- data for the surrogates
    def outputs(self) -> list[str]:
        return [self.problem.objective] + [c.metric for c in self.problem.metric_constraints]

    def output_values(self, d: DesignEvaluation) -> list[float]:
        """The outputs of ``outputs()`` for one design: the objective, then each metric
        constraint's worst value over the cases (largest for ≤, smallest for ≥)."""
        return [d.objective] + [d.metric(c.metric, "max" if math.isfinite(c.upper) else "min")
                                for c in self.problem.metric_constraints]

    def training_data(self) -> tuple[FloatArray, FloatArray]:
        usable = [d for d in self.evaluator.history if d.ok]
        u = np.array([self.problem.to_unit(d.x) for d in usable])
        return u, np.array([self.output_values(d) for d in usable])

    def fit(self) -> list[Surrogate]:
        u, y = self.training_data()
        models = []
        for j, name in enumerate(self.outputs()):
            model = Surrogate(self.problem.dimension, seed=self.settings.seed).fit(u, y[:, j])
            self.accuracy[name] = model.loo()
            models.append(model)
        return models


DOE_OVERSAMPLING = 8
"""The design of experiments picks its points from a Latin hypercube this many times larger."""


def _design_of_experiments(problem: Problem, n: int, seed: int, start: FloatArray) -> FloatArray:
    """``n`` space-filling points of the unit box whose designs can be built.

    Much of a box of 18 variables is not a gear (walls below the minimum, axes that do not
    close). A Latin hypercube of DOE_OVERSAMPLING·n points is drawn, the buildable ones kept,
    and n of them chosen greedily by maximin distance (from the start design onward),
    among those that also meet the geometry constraints when there are enough of them."""
    candidates = qmc.LatinHypercube(d=problem.dimension, seed=seed).random(DOE_OVERSAMPLING * n)
    valid = np.array([u for u in candidates if problem.buildable(u)])
    # the geometry constraints are known without a drop: sample inside them if there is room
    inside = np.array([bool(np.all(problem.geometry_margins(problem.from_unit(u)) >= 0.0)) for u in valid])
    if inside.sum() >= n:
        valid = valid[inside]
    if len(valid) <= n:
        return valid
    chosen = [start]
    distance = np.linalg.norm(valid - start, axis=1)
    picked = []
    for _ in range(n):
        k = int(np.argmax(distance))
        picked.append(valid[k])
        chosen.append(valid[k])
        distance = np.minimum(distance, np.linalg.norm(valid - valid[k], axis=1))
    return np.array(picked)


def _screen(run: OptimizationRun, models: list[Surrogate], known: FloatArray) -> list[FloatArray]:
    """Candidates from multi-start SLSQP on the GP means (distinct from ``known``)."""
    problem, settings = run.problem, run.settings
    sigma = settings.feasibility_sigma
    constraints = problem.metric_constraints
    d = problem.dimension
    h = 1e-4
    memo: dict[bytes, tuple[FloatArray, FloatArray]] = {}

    def batch(points: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Objective (n,) and pessimistic margins (n, m) at unit points (n, d)."""
        predictions = [m.predict(points) for m in models]
        objective = predictions[0][0]
        margins = []
        for c, (mean, std) in zip(constraints, predictions[1:]):
            pessimistic = mean + sigma * std if math.isfinite(c.upper) else mean - sigma * std
            margins.append(np.array([c.margin(float(v)) for v in pessimistic]))
        geometry = np.array([problem.geometry_margins(problem.from_unit(p)) for p in points])
        return objective, np.column_stack(margins + ([geometry] if geometry.size else []))

    def at(u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Values and forward-difference derivatives at u: one batched GP call."""
        key = np.asarray(u, float).tobytes()
        if key not in memo:
            points = np.vstack([u] + [u + h * e for e in np.eye(d)])
            objective, margins = batch(points)
            memo[key] = (np.concatenate([[objective[0]], (objective[1:] - objective[0]) / h]),
                         np.vstack([margins[0], (margins[1:] - margins[0]) / h]))
        return memo[key]

    scale = abs(float(np.nanmedian(run.training_data()[1][:, 0]))) or 1.0
    ranked = sorted((e for e in run.evaluator.history if e.ok), key=lambda e: (e.violation, e.objective))
    starts = [problem.to_unit(e.x) for e in ranked[:max(1, settings.screening_starts // 2)]]
    starts += list(run.rng.random((settings.screening_starts - len(starts), d)))
    solutions = []
    for u0 in starts:
        result = minimize(
            lambda u: at(u)[0][0] / scale, np.clip(u0, 0, 1), jac=lambda u: at(u)[0][1:] / scale, method="SLSQP",
            bounds=[(0.0, 1.0)] * d,
            constraints=[{"type": "ineq", "fun": lambda u: at(u)[1][0], "jac": lambda u: at(u)[1][1:].T}],
            options={"maxiter": 100, "ftol": 1e-6},
        )
        u = np.clip(result.x, 0.0, 1.0)
        objective, margins = batch(u[None, :])
        if np.all(margins[0] >= -1e-6) and problem.buildable(u):
            solutions.append((float(objective[0]), u))
    solutions.sort(key=lambda s: s[0])
    chosen: list[FloatArray] = []
    for _, u in solutions:
        existing = np.vstack([known] + chosen) if chosen else known
        if np.min(np.linalg.norm(existing - u, axis=1)) > DEDUPE_DISTANCE:
            chosen.append(u)
        if len(chosen) == settings.infill_per_round:
            break
    return chosen


def _measure_noise(run: OptimizationRun, u0: FloatArray, models: list[Surrogate] | None) -> float:
    """Measure the simulation's numerical noise and choose the finite-difference step.

    The outputs are probed at u0 and at ±1, ±2 NOISE_SPACING along a random direction; the
    scatter about a parabola through them is the noise σ of each output (a drop with
    MuJoCo's skid friction is chaotic at the 0.5 % level; the controller's friction law is smooth). The step
    h (unit box) is then chosen so that a forward difference moves each output by
    FD_SIGNAL_TO_NOISE σ: h = FD_SIGNAL_TO_NOISE σ / |∇μ| with the gradient of the GP mean
    at u0 (the median over the variables), the largest over the outputs, clipped to
    FD_STEP_RANGE. Without surrogates the upper end of the range is used."""
    problem = run.problem
    direction = run.rng.normal(size=problem.dimension)
    direction /= np.linalg.norm(direction)
    offsets = np.array((0,) + NOISE_OFFSETS, dtype=float) * NOISE_SPACING
    room = np.min(np.where(direction > 0, (1 - u0) / np.maximum(direction, 1e-12), u0 / np.maximum(-direction, 1e-12)))
    if room < offsets.max():  # keep the probe inside the box
        u0 = np.clip(u0 - direction * (offsets.max() - room), 0.0, 1.0)
    results = run.evaluate([np.clip(u0 + t * direction, 0.0, 1.0) for t in offsets])
    if not all(r.ok for r in results):
        run.noise["fd_step"] = FD_STEP_RANGE[1]
        return FD_STEP_RANGE[1]
    steps = []
    table = np.array([run.output_values(r) for r in results])
    for j, name in enumerate(run.outputs()):
        values = table[:, j]
        residual = values - np.polyval(np.polyfit(offsets, values, 2), offsets)
        noise = float(np.sqrt(np.sum(residual**2) / (len(offsets) - 3)))
        run.noise[f"{name}_noise"] = noise
        if models is not None and noise > 0.0:
            slope = float(np.median(np.abs(_gp_gradient(models[j], u0))))
            if slope > 0.0:
                steps.append(FD_SIGNAL_TO_NOISE * noise / slope)
    step = float(np.clip(max(steps), *FD_STEP_RANGE)) if steps else FD_STEP_RANGE[1]
    run.noise["fd_step"] = step
    return step


def _gp_gradient(model: Surrogate, u: FloatArray, h: float = 0.02) -> FloatArray:
    """Central-difference gradient of a GP mean in the unit box."""
    d = u.size
    points = np.vstack([np.clip(u + h * e, 0, 1) for e in np.eye(d)] + [np.clip(u - h * e, 0, 1) for e in np.eye(d)])
    mean, _ = model.predict(points)
    spans = points[:d] - points[d:]
    return (mean[:d] - mean[d:]) / np.maximum(np.diag(spans), 1e-12)


def _sqp(run: OptimizationRun, u0: FloatArray, step: float, *, phase: str) -> Any:
    """SLSQP on the real simulation; ``phase`` "feasibility" minimizes the violation."""
    start = run.evaluate([u0])[0]
    functions = _SimulationFunctions(run, start, step, phase)
    # SLSQP stops when the objective changes less than ftol: not below the noise
    noise = run.noise.get(f"{run.problem.objective}_noise", 0.0) / functions.scale if phase == "objective" else 0.0
    ftol = max(run.settings.sqp_tolerance, noise)
    constraints = [] if phase == "feasibility" else [
        {"type": "ineq", "fun": lambda u: functions.point(u)[1], "jac": lambda u: functions.gradients(u)[1]}
    ]
    # SLSQP has no trust region: on a noisy simulation its first steps can leap across the
    # box. Each SLSQP call is confined to a box of ±TRUST_RADIUS around its start; when it
    # stops on that box with a better merit, the next call starts there.
    left = run.settings.sqp_iterations
    u = np.clip(u0, 0.0, 1.0)
    result: Any = None
    while left > 0:
        lower, upper = np.maximum(0.0, u - TRUST_RADIUS), np.minimum(1.0, u + TRUST_RADIUS)
        try:
            result, iterations = _slsqp_in_box(run, functions, u, lower, upper, constraints, left, ftol)
        except _Feasible as found:
            return found
        left -= max(1, iterations)
        u_new = np.clip(result.x, lower, upper)
        if not (_on_inner_edge(u_new, lower, upper) and functions.merit(u_new) < functions.merit(u)):
            break
        u = u_new
    return result


class _SimulationFunctions:
    """What SLSQP sees of the real simulation in one phase of :func:`_sqp`: the scaled
    objective (or, in the feasibility phase, the squared violation) and the margins at a
    unit point, their finite-difference gradients and the L1 merit. Every drop is kept by
    its unit point rounded to 1e-12, so that no point is run twice."""

    def __init__(self, run: OptimizationRun, start: DesignEvaluation, step: float, phase: str) -> None:
        self.run = run
        self.dimension = run.problem.dimension
        self.start = start
        self.step = step
        self.phase = phase
        self.scale = abs(start.objective) if math.isfinite(start.objective) and start.objective != 0 else 1.0
        self.cache: dict[tuple, tuple[float, FloatArray]] = {}
        self.failed: set[tuple] = set()
        self.last_good: dict[str, Any] = {"f": 1.0, "m": None}

    def values(self, result: DesignEvaluation) -> tuple[float, FloatArray]:
        """The function value and the margins SLSQP sees for one evaluated design."""
        last_good = self.last_good
        if not result.ok:  # a failed drop: worse than anything seen, every constraint violated
            m = last_good["m"] if last_good["m"] is not None else np.zeros(len(self.start.margins))
            return last_good["f"] + 1.0, m - 1.0
        margins = result.margins
        if self.phase == "feasibility":
            return float(np.sum(np.minimum(margins, 0.0) ** 2)), margins
        f = result.objective / self.scale
        last_good.update(f=f, m=margins)
        return f, margins

    def point(self, u: FloatArray) -> tuple[float, FloatArray]:
        """The function value and the margins at unit point ``u`` (clipped to the box)."""
        key = tuple(np.round(np.clip(u, 0, 1), 12))
        if key not in self.cache:
            result = self.run.evaluate([np.array(key)])[0]
            self.cache[key] = self.values(result)
            if not result.ok:
                self.failed.add(key)
        return self.cache[key]

    def run_batch(self, points: list[FloatArray]) -> None:
        """Evaluate the points not yet kept, in one batch (their drops run in parallel)."""
        todo = [tuple(np.round(p, 12)) for p in points]
        todo = [k for k in dict.fromkeys(todo) if k not in self.cache]
        for key, result in zip(todo, self.run.evaluate([np.array(k) for k in todo]) if todo else []):
            self.cache[key] = self.values(result)
            if not result.ok:
                self.failed.add(key)

    def gradients(self, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Forward differences (backward at the upper bound); a component whose perturbed
        drop fails is taken from the other side, or set to 0 if both fail."""
        d, step = self.dimension, self.step
        base = np.clip(u, 0.0, 1.0)
        f0, m0 = self.point(base)
        signs = np.where(base + step <= 1.0, 1.0, -1.0)
        perturbed = [base + signs[i] * step * np.eye(d)[i] for i in range(d)]
        self.run_batch(perturbed)
        retry = [i for i, p in enumerate(perturbed) if tuple(np.round(p, 12)) in self.failed]
        for i in retry:
            signs[i] = -signs[i]
            perturbed[i] = np.clip(base + signs[i] * step * np.eye(d)[i], 0.0, 1.0)
        self.run_batch([perturbed[i] for i in retry])
        grad_f = np.zeros(d)
        grad_m = np.zeros((len(m0), d))
        for i, p in enumerate(perturbed):
            key = tuple(np.round(p, 12))
            if key in self.failed or abs(p[i] - base[i]) < 1e-12:
                continue
            fi, mi = self.cache[key]
            grad_f[i] = (fi - f0) / (p[i] - base[i])
            grad_m[:, i] = (mi - m0) / (p[i] - base[i])
        return grad_f, grad_m

    def merit(self, u: FloatArray) -> float:
        """The function value plus, in the objective phase, MERIT_PENALTY × the violation."""
        f, m = self.point(u)
        return f + (0.0 if self.phase == "feasibility" else MERIT_PENALTY * float(np.sum(np.maximum(0.0, -m))))


def _slsqp_in_box(run: OptimizationRun, functions: _SimulationFunctions, u: FloatArray, lower: FloatArray, upper: FloatArray,
                  constraints: list[dict[str, Any]], left: int, ftol: float) -> tuple[Any, int]:
    """One SLSQP call from ``u`` confined to [lower, upper], of at most ``left`` iterations:
    its result and the iterations it took. Each iteration counts in ``run.nit`` and is
    notified; in the feasibility phase, the first feasible iterate ends it (:class:`_Feasible`)."""
    done = {"n": 0}

    def on_iteration(x: FloatArray) -> None:
        done["n"] += 1
        run.nit += 1
        run.notify()
        if functions.phase == "feasibility" and functions.point(x)[0] <= 0.0:
            raise _Feasible(x)

    result = minimize(
        lambda x: functions.point(x)[0], u, jac=lambda x: functions.gradients(x)[0], method="SLSQP",
        bounds=list(zip(lower, upper)), constraints=constraints, callback=on_iteration,
        options={"maxiter": left, "ftol": ftol},
    )
    return result, done["n"]


def _on_inner_edge(u: FloatArray, lower: FloatArray, upper: FloatArray) -> bool:
    """``u`` lies on a side of the box [lower, upper] that is not a side of the unit box."""
    return bool(np.any((np.abs(u - lower) < 1e-6) & (lower > 0.0))
                or np.any((np.abs(u - upper) < 1e-6) & (upper < 1.0)))


class _Feasible(Exception):
    def __init__(self, u: FloatArray) -> None:
        super().__init__("feasible point found")
        self.x = u
        self.success = True
        self.message = "feasible point found"


def _sqp_start(run: OptimizationRun) -> DesignEvaluation:
    """The evaluated design with the best L1 merit (objective scaled by the start's, plus
    MERIT_PENALTY times the normalized violation)."""
    ok = [d for d in run.evaluator.history if d.ok]
    scale = abs(ok[0].objective) or 1.0
    return min(ok, key=lambda d: d.objective / scale + MERIT_PENALTY * d.violation)


def planned_evaluations(problem: Problem) -> int:
    """Drops the problem's method plans (for the progress bar): its table entry's ``planned_drops``."""
    return method_named(problem.optimizer.method).planned_drops(problem)


def short_budget_plan(problem: Problem, drops: int) -> str:
    """What the problem's method does when the run has only ``drops`` drops (its archive's and
    the budget's new ones), where that is too few for it to start ('' otherwise): the method's
    ``short_budget``."""
    method = method_named(problem.optimizer.method)
    return method.short_budget(problem, drops) if method.short_budget is not None else ""


BUDGET_FILE = "budget"
"""A run directory's budget: the most drops the run may hold, its archive's included (a
number, or ``none``), kept so that ``--resume`` goes on with the budget the run started with."""


def run_budget(run_dir: str | Path, requested: int | None, *, continuing: bool) -> tuple[int | None, str]:
    """The budget of one call of ``mjgear optimize`` in ``run_dir`` (the run's drops, its
    archive's included: :func:`optimize`, which keeps it in ``DIR/budget``), and what to tell
    the user ('' when nothing).

    A new run takes ``requested`` (None: no budget). A run that goes on (``continuing``:
    ``--resume``, or the same problem into the same directory) keeps the budget it was started
    with, unless ``requested`` is given: then that is the run's budget, its archive's drops
    included."""
    run_dir = Path(run_dir)
    path = run_dir / BUDGET_FILE
    archived = archived_drops(run_dir)
    stored = path.read_text(encoding="utf-8").strip() if path.is_file() else "none"
    if stored != "none" and not stored.isdigit():
        raise ValueError(f"{path} holds {stored!r}, not a number of drops: give --budget N (or delete the file).")
    if not continuing or (archived == 0 and not path.is_file()):
        return requested, ""
    if requested is not None:
        started = "no budget" if stored == "none" else f"a budget of {stored}"
        return requested, (f"budget: {requested} drops in all, the {archived} in the run's archive included (it was "
                           f"started with {started})")
    if stored == "none":
        return None, "budget: none, as the run was started (--budget N limits it to N drops in all)"
    return int(stored), (f"budget: the {stored} drops the run was started with, {archived} of them in its archive "
                         "(--budget N sets another, in all)")


def _store_budget(run_dir: Path, budget: int | None) -> None:
    """``DIR/budget`` (under the run's lock), for a resume to go on with."""
    from mjgear.io import atomic_open

    with atomic_open(run_dir / BUDGET_FILE, "w", encoding="utf-8") as handle:
        handle.write(("none" if budget is None else str(budget)) + "\n")


def archived_drops(run_dir: str | Path) -> int:
    """Drops in a run directory's archive (0 without one)."""
    path = Path(run_dir) / "archive.sqlite"
    if not path.is_file():
        return 0
    with Archive(path, read_only=True) as archive:
        return len(archive)


def _planned_sqp_drops(problem: Problem) -> int:
    """Drops the paper's pipeline or plain SQP plans: DOE, infill, noise probe, SQP."""
    s = problem.optimizer
    d = problem.dimension
    surrogate = s.method == "paper"
    doe = (s.doe_size if s.doe_size is not None else 2 * d + 4) if surrogate else 0
    infill = s.infill_rounds * s.infill_per_round if surrogate else 0
    per_case = 1 + doe + infill + len(NOISE_OFFSETS) + s.sqp_iterations * (d + 2)
    return per_case * len(problem.cases)


def optimize(
    problem: Problem,
    *,
    run_dir: str | Path | None = None,
    workers: int | None = None,
    executor: concurrent.futures.Executor | None = None,
    callback: Callable[[OptimizationState], bool | None] | None = None,
    budget: int | None = None,
    progress: bool | Progress = False,
) -> OptimizationResult:
    """Optimize ``problem``: DOE → GP surrogates → screening → SQP on real drops.

    Parameters
    ----------
    problem : Problem
    run_dir : path, optional
        Holds ``archive.sqlite``; a second call with the same directory resumes (no
        finished evaluation is redone). Default: a temporary directory.
    workers : int, optional
        Local worker processes (default: the cores of this machine; 1 runs in-process).
    executor : concurrent.futures.Executor, optional
        Run evaluations there instead (e.g. ``distributed.Client(addr).get_executor()``).
    callback : callable, optional
        Called with an :class:`OptimizationState` after each stage and SQP iteration;
        returning True (or raising StopIteration) stops the run with the best design so far.
    budget : int, optional
        Most drops of the run, those found in ``run_dir``'s archive included (a resumed run
        replays them: the same budget gives the same run); the run stops with the best
        design so far when it is spent. Too few for the method to start is a
        :class:`mjgear.errors.BudgetWarning` that says what the run does instead.
    progress : bool or Progress
        Show a progress bar on stderr.
    """
    import time

    start_time = time.perf_counter()
    run_dir, read_only = _open_run_dir(run_dir)
    # a finished run in a read-only folder is re-read: every drop from the archive, none new,
    # nothing written
    lock, archive = _lock_and_open_archive(run_dir, read_only)
    if not read_only:
        _store_budget(run_dir, budget)
    planned = planned_evaluations(problem)
    if budget is not None and not read_only:
        planned = min(planned, budget)
        plan = short_budget_plan(problem, budget)
        if plan:
            warnings.warn(plan, BudgetWarning, stacklevel=2)
    if problem.model in REFINED_MODELS:
        planned += len(problem.cases)  # the recommended design on the finer mesh
    bar = progress if isinstance(progress, Progress) else (Progress(planned, problem.objective) if progress else None)
    own_pool = None
    if executor is None and not read_only:
        own_pool = _worker_pool(default_workers() if workers is None else workers)
        executor = own_pool
    evaluator = Evaluator(problem, archive, executor=executor, budget=budget, progress=bar,
                          new_limit=0 if read_only else None)
    run = OptimizationRun(problem, evaluator, callback)
    try:
        # one BLAS thread: the surrogates' solves are small (a few hundred points), and threads
        # that wait for cores the drops hold made them 10 times slower (BLAS_THREADS)
        with threadpool_limits(limits=BLAS_THREADS, user_api="blas"):
            message, finished = _run_pipeline(run)
        refined = None if run.stop_requested else _refined_check(run)  # not after the callback asked to stop
    finally:
        if own_pool is not None:
            own_pool.shutdown(wait=True, cancel_futures=True)
        if bar is not None:
            bar.close()
        archive.close()
        if lock is not None:
            lock.release()
    return dataclasses.replace(_assemble_result(run, message, finished, run_dir, read_only, start_time), refined=refined)


def _refined_check(run: OptimizationRun) -> RefinedCheck | None:
    """The recommended design (else the best evaluated) on a mesh twice as fine, in every
    case, beyond the budget (:class:`RefinedCheck`); None for a model without a mesh, a mesh
    that cannot be refined further, or a read-only re-read whose archive lacks it."""
    problem, evaluator = run.problem, run.evaluator
    best = evaluator.best
    if problem.model not in REFINED_MODELS or (run.recommended is None and best is None):
        return None
    x = run.recommended[1].x if run.recommended is not None else best.x
    try:
        finer = dataclasses.replace(problem.settings, subdivision=2 * problem.settings.subdivision)
    except ValueError:  # already at the finest subdivision, or the smallest element
        return None
    run.set_stage("h/2 check")
    try:  # beyond the budget, and not counted among the method's drops
        (evaluation,) = evaluator.evaluate([x], record=False, settings=dataclasses.asdict(finer), counted=False)
    except BudgetExhausted:  # a read-only re-read: no new drop
        return None
    except Exception as error:  # the run's result stands without it (its drops are archived)
        warnings.warn(f"the recommended design could not be checked on a mesh twice as fine "
                      f"({type(error).__name__}: {error}).", RuntimeWarning, stacklevel=3)
        return None
    return RefinedCheck(finer.subdivision, evaluation)


def _open_run_dir(run_dir: str | Path | None) -> tuple[Path, bool]:
    """The run directory (a new temporary one for None) and whether it is read-only; a
    writable one is created."""
    import tempfile

    if run_dir is None:
        run_dir = tempfile.mkdtemp(prefix="mjgear-opt-")
    run_dir = Path(run_dir)
    read_only = run_dir.is_dir() and not writable(run_dir)
    if not read_only:
        run_dir.mkdir(parents=True, exist_ok=True)
    return run_dir, read_only


def _lock_and_open_archive(run_dir: Path, read_only: bool) -> tuple[RunLock | None, Archive]:
    """The run directory's lock (none for a read-only one) and its archive; the lock is
    released again when the archive cannot be opened."""
    lock = None if read_only else RunLock(run_dir)  # one optimization per run directory at a time
    try:
        archive = Archive(run_dir / "archive.sqlite", read_only=read_only)
    except BaseException:
        if lock is not None:
            lock.release()
        raise
    return lock, archive


def _worker_pool(workers: int) -> concurrent.futures.ProcessPoolExecutor | None:
    """A pool of ``workers`` local processes that end with this one; None for one worker
    (the drops then run in-process)."""
    if workers <= 1:
        return None
    return concurrent.futures.ProcessPoolExecutor(
        max_workers=workers, mp_context=multiprocessing.get_context("forkserver"),
        initializer=end_with_parent, initargs=(os.getpid(),))


def _run_pipeline(run: OptimizationRun) -> tuple[str, bool]:
    """Run the method: its message and whether it ended normally (not by the budget or the
    callback)."""
    try:
        _pipeline(run)
    except BudgetExhausted as stop:
        return f"stopped: {stop}", False
    except StopRequested as stop:
        run.stop_requested = True
        return f"stopped: {stop}", False
    return run.message, True


def _assemble_result(run: OptimizationRun, message: str, finished: bool, run_dir: Path, read_only: bool,
                     start_time: float) -> OptimizationResult:
    """The :class:`OptimizationResult` of a run that has ended; ``start_time`` is the
    ``time.perf_counter()`` it started at."""
    import time

    problem, evaluator = run.problem, run.evaluator
    best = evaluator.best
    verification = None
    if run.recommended is not None:  # the trust-region method's re-verified recommendation
        best, verification = run.recommended
    initial = next((d for d in evaluator.history), None)
    if best is None or initial is None:
        if read_only:
            raise ValueError(f"{run_dir} is read-only and its archive does not hold the run's first drops: "
                             "resume it where it can be written.")
        raise RuntimeError(f"no design could be evaluated ({message or 'every evaluation failed'}).")
    if read_only and not finished:
        message = (f"{message}; {run_dir} is read-only: the run is re-read from its archive up to where it "
                   "stopped, and can go on only where it can be written")
    metrics = None
    if best.evaluations and best.evaluations[0].ok:
        data = {k: v for k, v in best.evaluations[0].metrics.items() if not k.startswith("trace_")}
        metrics = DropMetrics.from_dict(data) if problem.model == "drop" else None
    feasible = best.feasible if verification is None else verification.feasible
    if not feasible:
        message = (message + "; " if message else "") + (
            "no feasible design found" if verification is None or not best.feasible
            else "the recommended design's re-verification is not feasible")
    x = best.x if verification is None else verification.x
    return OptimizationResult(
        x=x, fun=best.objective if verification is None else verification.objective_mean,
        success=finished and feasible, message=message, nit=run.nit,
        nfev=evaluator.new_evaluations, nfev_cached=evaluator.cached_evaluations, design=problem.design(x),
        metrics=metrics, initial=initial, best=best, history=run.records, accuracy=dict(run.accuracy),
        noise=dict(run.noise), variables=problem.variables, wall_time=time.perf_counter() - start_time,
        verification=verification,
    )


def _pipeline(run: OptimizationRun) -> None:
    """Run the problem's method (its entry in :mod:`mjgear.optimize.methods`)."""
    run.message = ""
    method_named(run.settings.method).solve(run)


def _solve_trust_region(run: OptimizationRun) -> None:
    """The ``trust-region`` method (:func:`mjgear.optimize.trust_region.trust_region`)."""
    from mjgear.optimize.trust_region import trust_region

    trust_region(run)


def _solve_sqp(run: OptimizationRun) -> None:
    """The ``paper`` method (design of experiments → GP screening → SQP) and plain ``sqp``
    (SQP on the real drops from the start design), then the best design re-verified."""
    problem, settings = run.problem, run.settings
    run.set_stage("start")
    u_start = problem.to_unit(problem.x0)
    run.evaluate([u_start])
    run.notify()

    fitted = False
    models = None
    surrogate = settings.method == "paper"
    if surrogate:
        run.set_stage("doe")
        n_doe = settings.doe_size if settings.doe_size is not None else 2 * problem.dimension + 4
        run.evaluate(list(_design_of_experiments(problem, n_doe, settings.seed, u_start)))
        run.notify()
    for round_index in range(settings.infill_rounds if surrogate else 0):
        if len(run.training_data()[0]) < 3:
            break  # too few successful drops for a surrogate
        fitted = True
        run.set_stage(f"screening {round_index + 1}")
        models = run.fit()
        known = np.array([problem.to_unit(d.x) for d in run.evaluator.history])
        candidates = _screen(run, models, known)
        if not candidates:
            break
        run.evaluate(candidates)
        run.notify()
    if fitted:
        models = run.fit()  # accuracy with the infill points included

    best = run.evaluator.best
    if best is None:
        run.message = "every evaluation failed"
        return
    u_best = problem.to_unit(_sqp_start(run).x)
    run.set_stage("noise")
    step = settings.fd_step if settings.fd_step is not None else _measure_noise(run, u_best, models)
    if settings.fd_step is not None:
        run.noise["fd_step"] = step
    if settings.sqp_iterations == 0:
        run.message = "screening only (sqp_iterations = 0)"
        return
    if not best.feasible:
        run.set_stage("feasibility")
        _sqp(run, u_best, step, phase="feasibility")
        u_best = problem.to_unit(_sqp_start(run).x)
    run.set_stage("sqp")
    result = _sqp(run, u_best, step, phase="objective")
    run.message = f"SQP: {result.message}"
    run.notify()
    # the best design as best_design.toml writes it (rounded), re-verified by real drops
    from mjgear.optimize.trust_region import not_worse_than_start, round_design, verify

    best = run.evaluator.best
    if best is not None and best.ok:
        run.set_stage("verify")
        run.recommended = not_worse_than_start(run, (best, verify(run, round_design(problem, best.x))[0]))
        run.notify()


# --------------------------------------------------------------------------- run directories
class RunLock:
    """An exclusive lock on a run directory (``DIR/.lock``, holding the owner's pid), so
    that two optimizations on one ``-o`` do not both run every drop. The operating system
    releases it when its process ends, killed or not."""

    def __init__(self, run_dir: Path) -> None:
        self.path = Path(run_dir) / ".lock"
        self._handle = self.path.open("a+", encoding="utf-8")
        try:
            import fcntl
        except ImportError:  # not POSIX: no lock
            return
        try:
            fcntl.flock(self._handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as error:
            self._handle.seek(0)
            owner = self._handle.read().strip() or "another process"
            self._handle.close()
            raise ValueError(f"{run_dir} is in use by another mjgear optimize (pid {owner}); wait for it, or give "
                             "another -o.") from error
        self._handle.seek(0)
        self._handle.truncate()
        self._handle.write(str(os.getpid()))
        self._handle.flush()

    def release(self) -> None:
        if not self._handle.closed:
            self._handle.close()  # closing releases the lock


def end_with_parent(parent: int, interval: float = 1.0) -> None:
    """Worker initializer: end this worker once process ``parent`` has gone (killed with
    SIGKILL, the pool's parent cannot shut its workers down: they idled on, ≈ 600 MB)."""
    import threading
    import time

    def watch() -> None:
        while True:
            time.sleep(interval)
            try:
                os.kill(parent, 0)
            except ProcessLookupError:
                os._exit(1)
            except PermissionError:  # alive, another user's
                pass

    threading.Thread(target=watch, name="mjgear-parent-watch", daemon=True).start()


def problem_fingerprint(text: str) -> str:
    """SHA-256 of a problem file's text (``DIR/problem.sha256`` records the run's)."""
    import hashlib

    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def prepare_run_dir(problem_path: str | Path | None, run_dir: str | Path, *, resume: bool,
                    method: str | None = None) -> Problem:
    """Set up (or reopen, ``resume``) a run directory and return its problem.

    A new run copies the problem file to ``DIR/problem.toml`` and its resolved start design
    to ``DIR/start_design.toml``; a resumed run reads both back, so it does not depend on
    the working directory or on another run having changed since. ``method`` (``--method``)
    overrides the file's ``[optimizer] method`` for a new run and is kept in ``DIR/method``;
    a resumed run keeps its method.
    """
    from mjgear.io import atomic_open
    from mjgear.optimize.problem import load_problem

    run_dir = Path(run_dir)
    stored_problem, stored_start = run_dir / "problem.toml", run_dir / "start_design.toml"
    stored_hash = run_dir / "problem.sha256"
    if resume:
        if not stored_problem.is_file() or not stored_start.is_file():
            raise ValueError(f"--resume {run_dir}: not a run directory (no problem.toml and start_design.toml).")
        text = stored_problem.read_text(encoding="utf-8")
        if not stored_hash.is_file():
            raise ValueError(f"--resume {run_dir}: its fingerprint {stored_hash.name} is missing, so nothing tells "
                             f"whether {stored_problem.name} is still the problem its archive's drops were run for: start "
                             "a new run in another directory (copy archive.sqlite there to reuse its drops).")
        if stored_hash.read_text(encoding="utf-8").strip() != problem_fingerprint(text):
            raise ValueError(f"--resume {run_dir}: {stored_problem} was edited after the run started, and its archive "
                             "holds the drops of the problem as it was: restore the file, or start a new run with the "
                             "edited problem in another directory.")
        if problem_path is not None and Path(problem_path).read_text(encoding="utf-8") != text:
            raise ValueError(f"--resume {run_dir}: {problem_path} is not the problem of that run ({stored_problem}); "
                             "give --resume alone, or the same problem file.")
        problem = load_problem(stored_problem, start=load_gear(stored_start))
        stored_method = _stored_method(run_dir, problem)
        if method is not None and method != stored_method:
            raise ValueError(f"--resume {run_dir}: the run uses --method {stored_method}; give --method {stored_method} "
                             f"or none, or start a new run with {method} in another directory.")
        return _with_method(problem, stored_method)
    if problem_path is None:
        raise ValueError("a problem file is needed (or --resume DIR).")
    problem = load_problem(problem_path)
    text = Path(problem_path).read_text(encoding="utf-8")
    if stored_problem.is_file():
        return _same_run(problem, text, run_dir, method)
    run_dir.mkdir(parents=True, exist_ok=True)
    with atomic_open(stored_problem, "w", encoding="utf-8") as handle:
        handle.write(text)
    with atomic_open(stored_hash, "w", encoding="utf-8") as handle:
        handle.write(problem_fingerprint(text) + "\n")
    problem.start.to_toml(stored_start, notes=f"start design of {problem.name} (resolved from {problem_path})")
    problem = _with_method(problem, method or problem.optimizer.method)
    with atomic_open(run_dir / "method", "w", encoding="utf-8") as handle:
        handle.write(problem.optimizer.method + "\n")
    return problem


def _stored_method(run_dir: Path, problem: Problem) -> str:
    """The method a run directory's run uses: ``DIR/method``, else its problem's."""
    path = run_dir / "method"
    return path.read_text(encoding="utf-8").strip() if path.is_file() else problem.optimizer.method


def _same_run(problem: Problem, text: str, run_dir: Path, method: str | None) -> Problem:
    """A new run asked for in a directory that holds one: allowed only as the same run (the same
    problem, method and start design), and then nothing in it is rewritten."""
    stored_problem, stored_start = run_dir / "problem.toml", run_dir / "start_design.toml"
    if stored_problem.read_text(encoding="utf-8") != text:
        raise ValueError(f"{run_dir} holds a run of another problem; choose another -o or use --resume {run_dir}.")
    stored_method = _stored_method(run_dir, problem)
    chosen = method or problem.optimizer.method
    if chosen != stored_method:
        raise ValueError(f"{run_dir} holds a run with --method {stored_method}; continue it with --resume {run_dir}, or "
                         f"run {chosen} in another directory (-o).")
    if stored_start.is_file():
        def body(toml: str) -> str:
            return "\n".join(line for line in toml.splitlines() if not line.startswith("#"))

        if body(stored_start.read_text(encoding="utf-8")) != body(problem.start.to_toml()):
            raise ValueError(f"{run_dir}: the start design has changed since the run started ({stored_start.name} "
                             f"holds the run's): continue the run as it started with --resume {run_dir}, or start the "
                             "edited one in another directory (-o).")
    return _with_method(problem, chosen)


def _with_method(problem: Problem, method: str) -> Problem:
    """``problem`` solved by ``method``."""
    if method == problem.optimizer.method:
        return problem
    return dataclasses.replace(problem, optimizer=dataclasses.replace(problem.optimizer, method=method))


def save_result(result: OptimizationResult, problem: Problem, run_dir: str | Path) -> list[Path]:
    """Write ``best_design.toml`` (a GearDesign file for ``mjgear drop``) and ``result.json``."""
    from mjgear.io import write_json

    run_dir = Path(run_dir)
    design = dataclasses.replace(result.design, name=f"{problem.name}-best")
    best = run_dir / "best_design.toml"
    design.to_toml(best, notes=f"best design of {problem.name}: {problem.objective} = {result.fun:.6g}, "
                               f"feasible = {result.best.feasible}")
    out = write_json(run_dir / "result.json", {"problem": problem.to_dict(), "result": result.to_dict(problem)})
    return [best, out]


def _trust_region_short_budget(problem: Problem, budget: int) -> str:
    from mjgear.optimize.trust_region import short_budget

    return short_budget(problem, budget)


def _sqp_short_budget(problem: Problem, budget: int) -> str:
    """What ``paper`` and ``sqp`` do with a budget too small for their first SQP iteration."""
    first = _planned_sqp_drops(dataclasses.replace(problem, optimizer=dataclasses.replace(problem.optimizer,
                                                                                          sqp_iterations=1)))
    if budget >= first:
        return ""
    d = problem.dimension
    probes = 0 if problem.optimizer.fd_step is not None else len(NOISE_OFFSETS)
    plan = (f"A budget of {budget} drops is below the {first} method {problem.optimizer.method!r} needs for its first SQP "
            f"iteration (the start design" + (", the design of experiments and its infill" if problem.optimizer.method ==
                                               "paper" else "")
            + (f", {probes} noise probes" if probes else "") + f" and a {d + 2}-drop finite-difference gradient). ")
    if budget < len(problem.cases):
        return plan + f"With {budget} not even the start design can be dropped. Give --budget {first} or more."
    return plan + (f"With {budget} it stops before that iteration with the best design evaluated (the start "
                   f"included). Give --budget {first} or more.")


register_method(Method("trust-region", _solve_trust_region, lambda problem: problem.optimizer.max_drops,
                       "model-managed trust region on GP surrogates (the default)", _trust_region_short_budget))
register_method(Method("paper", _solve_sqp, _planned_sqp_drops,
                       "the paper's pipeline: design of experiments, GP screening, SQP on real drops", _sqp_short_budget))
register_method(Method("sqp", _solve_sqp, _planned_sqp_drops, "finite-difference SLSQP on the real drops",
                       _sqp_short_budget))

