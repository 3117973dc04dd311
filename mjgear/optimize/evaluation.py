"""Evaluating designs for an optimization: archive look-up, parallel drops, budget, progress.

:func:`run_evaluation` is the one function workers run (a plain top-level function of
plain data, so it pickles to a process pool or a Dask cluster). :class:`Evaluator` owns
the archive: it looks every (design, case) up by its key, sends only the missing ones
to the executor, stores each result as it arrives (in submission order, so a local and
a Dask run write the same archive) and raises :class:`BudgetExhausted` when the run's
budget of new evaluations is spent.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import math
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mjgear.optimize.archive import Archive, Evaluation, evaluation_key
from mjgear.gear.deck import gear_from_dict
from mjgear.gear.design import GearDesign
from mjgear.gear.geometry import ModelSettings, validate_design
from mjgear.simulation.metrics import METRICS_VERSION, MetricDefinition, metrics_registered, registered_metrics
from mjgear.optimize.problem import Problem
from mjgear.simulation.cases import DropCase
from mjgear.errors import SimulationError
from mjgear.errors import BudgetExhausted

FEASIBILITY_TOLERANCE = 1e-9
"""A normalized constraint margin above −this counts as satisfied (SLSQP ends on active
constraints to round-off: tread × height = 1 + 4e-13 m² is on the 1 m² bound)."""
TRACE_POINTS = 300
"""Samples of the filtered load-factor trace kept with each evaluation (for plots)."""


# --------------------------------------------------------------------------- workers
def _version() -> str:
    from mjgear import __version__

    return __version__


def _drop_metrics(design: GearDesign, case: DropCase, settings: ModelSettings) -> dict[str, Any]:
    from mjgear.simulation.drop import drop
    from mjgear.simulation.metrics import filtered_ground_force

    result = drop(design, case, settings=settings)
    metrics = result.metrics.to_dict()
    history = result.history
    impact = history.phase == 0
    load_factor = filtered_ground_force(history)[impact] / history.weight + history.lift_ratio
    pick = np.unique(np.linspace(0, load_factor.size - 1, min(TRACE_POINTS, load_factor.size)).astype(int))
    metrics["trace_time"] = [float(t) for t in history.time[impact][pick]]
    metrics["trace_load_factor"] = [float(n) for n in load_factor[pick]]
    return metrics


def analytic_metrics(design: GearDesign, case: DropCase, settings: ModelSettings) -> dict[str, Any]:
    """A cheap stand-in for a drop with a known constrained optimum (for tests).

    load_factor = 3 + 4 (tread − 2.9)² + 10 (height − 0.35)² + 1e-7 sin(1e4 tread) (a little
    "numerical noise"), clearance = height, delta_deflection = 0.01 m, max_strain = 0.015.
    With the paper's constraints (clearance ≥ 0.37 m, tread × height ≤ 1 m²) the optimum
    of ``n_min`` over (tread, height) is the corner tread = 1/0.37 m, height = 0.37 m,
    load_factor = 3 + 4 (1/0.37 − 2.9)² + 10 · 0.02². Designs with tread > 2.95 m "diverge"
    (raise SimulationError), to exercise failure handling.
    """
    if design.tread > 2.95:
        raise SimulationError(f"analytic model diverged (tread = {design.tread:.4g} m > 2.95 m, by construction).")
    n = 3.0 + 4.0 * (design.tread - 2.9) ** 2 + 10.0 * (design.height - 0.35) ** 2 + 1e-7 * math.sin(1e4 * design.tread)
    metrics: dict[str, Any] = {name: 0.0 for name in _scalar_names()}
    metrics.update(
        load_factor=n, ground_load_factor=n - case.lift_ratio, clearance=design.height, delta_deflection=0.01,
        max_strain=0.015, strain_variation=0.003 + 0.01 * (design.tread - 2.5) ** 2, deflection_fwd=0.15,
        deflection_rear=0.15, strain_average=0.006,
    )
    metrics["strain_fwd"] = metrics["strain_rear"] = [0.01, 0.015, 0.01]
    metrics["strain_fwd_arc_length"] = metrics["strain_rear_arc_length"] = [0.0, 0.5, 1.0]
    metrics["trace_time"] = [0.0, 0.05, 0.1]
    metrics["trace_load_factor"] = [case.lift_ratio, n, case.lift_ratio]
    return metrics


def _scalar_names() -> tuple[str, ...]:
    from mjgear.simulation.metrics import DropMetrics

    return DropMetrics.SCALARS


MODEL_FUNCTIONS: dict[str, Callable[[GearDesign, DropCase, ModelSettings], dict[str, Any]]] = {
    "drop": _drop_metrics,
    "analytic": analytic_metrics,
}


def run_evaluation(model: str, design: dict, case: dict, settings: dict,
                   derived: tuple[MetricDefinition, ...] = ()) -> dict[str, Any]:
    """Evaluate one design in one case (runs in a worker).

    ``derived``: the metrics the submitting process registered
    (:func:`mjgear.simulation.metrics.register_metric`), registered here for the evaluation.
    Returns ``{"status": "ok"|"failed", "message", "metrics", "wall_time"}``. A diverging
    simulation (SimulationError) or a design whose geometry cannot be built (ValueError)
    is a failed evaluation, not an exception.
    """
    start = time.perf_counter()
    try:
        with metrics_registered(derived):
            metrics = MODEL_FUNCTIONS[model](
                gear_from_dict(design), DropCase.from_dict(case), ModelSettings(**settings)
            )
        status, message = "ok", ""
    except (SimulationError, ValueError) as error:
        metrics, status, message = None, "failed", f"{type(error).__name__}: {error}"
    return {"status": status, "message": message, "metrics": metrics, "wall_time": time.perf_counter() - start}


def archive_key(model: str, design: dict, case: dict, settings: dict) -> str:
    """The archive key of one evaluation, as :class:`Evaluator` builds it.

    Everything that determines a result: the evaluation model, the design, the drop case,
    the model settings and the version of the metric definitions (``METRICS_VERSION``), so
    that archived metrics are never reused after the definitions change, and the names of
    the registered metrics where there are any (a drop archived without one is run again).
    """
    extra = {"metrics_version": METRICS_VERSION}
    names = [d.name for d in registered_metrics()]
    if names:
        extra["registered_metrics"] = names
    return evaluation_key(model, design, case, {**settings, **extra})


# --------------------------------------------------------------------------- results per design
def _worst(values: Sequence[float], worst: str = "max") -> float:
    """max or min of ``values``, nan if there are none or any is nan (Python's max/min
    would drop a nan that is not first)."""
    if not values or any(math.isnan(v) for v in values):
        return math.nan
    return float(max(values) if worst == "max" else min(values))


@dataclass(frozen=True)
class DesignEvaluation:
    """A design evaluated in every case of a problem.

    Attributes
    ----------
    x : ndarray
        Design-variable values [SI].
    evaluations : tuple of Evaluation
        One per drop case (empty if the design could not even be built).
    objective : float
        Worst (largest) objective over the cases; nan if any case failed or lacks it.
    margins : ndarray
        Normalized constraint margins (metric constraints, worst over the cases, then the
        geometry ones); ≥ 0 when satisfied, −inf for a failed evaluation or landing.
    message : str
        Why it failed ('' when every case is ok): a drop that could not run, or a landing
        that failed (``DropMetrics.failure``).
    """

    x: np.ndarray
    evaluations: tuple[Evaluation, ...]
    objective: float
    margins: np.ndarray
    message: str = ""

    @property
    def ok(self) -> bool:
        return not self.message

    @property
    def violation(self) -> float:
        """Sum of the normalized constraint violations (inf when failed)."""
        if not self.ok:
            return math.inf
        return float(np.sum(np.maximum(0.0, -self.margins)))

    @property
    def feasible(self) -> bool:
        return self.ok and bool(np.all(self.margins >= -FEASIBILITY_TOLERANCE))

    def metric(self, name: str, worst: str = "max") -> float:
        """Worst value of a metric over the cases: the largest (``worst="max"``) or the
        smallest (``"min"``); nan if any case lacks it."""
        return _worst([e.value(name) for e in self.evaluations], worst)


def combine(problem: Problem, x: np.ndarray, evaluations: Sequence[Evaluation], message: str = "") -> DesignEvaluation:
    """Objective and margins of a design from its per-case evaluations."""
    geometry = problem.geometry_margins(x)
    failed = [e.message for e in evaluations if not e.ok]
    # a landing that fails (the fuselage on the ground, a tube broken) is infeasible
    # whatever its metrics say: they are numbers past the failure
    failed += [f"landing failed: {e.metrics['failure']}" for e in evaluations if e.ok and e.metrics and e.metrics.get("failure")]
    if message or failed:
        margins = np.full(len(problem.metric_constraints) + geometry.size, -np.inf)
        return DesignEvaluation(np.asarray(x, float), tuple(evaluations), math.nan, margins, message or failed[0])
    objective = _worst([e.value(problem.objective) for e in evaluations])
    margins = []
    for c in problem.metric_constraints:
        values = [e.value(c.metric) for e in evaluations]
        margins.append(min(c.margin(v) for v in values))
    return DesignEvaluation(np.asarray(x, float), tuple(evaluations), float(objective),
                            np.concatenate([np.array(margins), geometry]))


# --------------------------------------------------------------------------- the evaluator
class Progress:
    """A one-line text progress bar on stderr: evaluations done / planned, best feasible objective."""

    def __init__(self, planned: int, objective: str, *, stream=None, width: int = 30) -> None:
        self.planned = max(1, planned)
        self.objective = objective
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.done = 0
        self.best = math.nan
        self.stage = ""

    def update(self, done: int, best: float, stage: str = "") -> None:
        self.done, self.best, self.stage = done, best, stage or self.stage
        self.planned = max(self.planned, done)
        filled = int(self.width * min(1.0, done / self.planned))
        best_text = f"{best:.4g}" if math.isfinite(best) else "none yet"
        line = (f"\r[{'#' * filled}{'.' * (self.width - filled)}] {done}/{self.planned} drops  "
                f"best feasible {self.objective}: {best_text}  {self.stage:<12s}")
        self.stream.write(line)
        self.stream.flush()

    def close(self) -> None:
        self.stream.write("\n")
        self.stream.flush()


class Evaluator:
    """Runs and archives the evaluations of a problem.

    Parameters
    ----------
    problem : Problem
    archive : Archive
    executor : concurrent.futures.Executor, optional
        Where evaluations run (a process pool, ``distributed.Client.get_executor()``);
        None runs them in this process.
    budget : int, optional
        Most drops of the run: distinct evaluations, new or found in the archive (a resumed
        run's replayed drops count, so that the same budget replays the same run); then
        BudgetExhausted. A design evaluated twice in a run counts once.
    progress : Progress, optional
    new_limit : int, optional
        Most new evaluations (0: a read-only re-read of an archive); then BudgetExhausted.
    """

    def __init__(self, problem: Problem, archive: Archive, *, executor: concurrent.futures.Executor | None = None,
                 budget: int | None = None, progress: Progress | None = None, new_limit: int | None = None) -> None:
        self.problem = problem
        self.new_limit = new_limit
        self.archive = archive
        self.executor = executor
        self.budget = budget
        self.progress = progress
        self.new_evaluations = 0
        self.cached_evaluations = 0
        self._spent: set[str] = set()  # the run's distinct evaluations (archive keys), new or archived
        self.history: list[DesignEvaluation] = []
        self.stage = ""
        self._settings = dataclasses.asdict(problem.settings)
        self._cases = [c.to_dict() for c in problem.cases]

    @property
    def best(self) -> DesignEvaluation | None:
        """Best feasible design so far (else the least infeasible)."""
        feasible = [d for d in self.history if d.feasible]
        if feasible:
            return min(feasible, key=lambda d: d.objective)
        ok = [d for d in self.history if d.ok]
        return min(ok, key=lambda d: (d.violation, d.objective)) if ok else None

    @property
    def spent(self) -> int:
        """Drops of the run so far against its budget: distinct evaluations, new or archived."""
        return len(self._spent)

    def best_feasible_objective(self) -> float:
        values = [d.objective for d in self.history if d.feasible]
        return min(values) if values else math.nan

    def evaluate(self, points: Sequence[np.ndarray], *, record: bool = True,
                 settings: dict[str, Any] | None = None, counted: bool = True) -> list[DesignEvaluation]:
        """Evaluate designs at variable values ``points`` [SI] in every case, in parallel;
        ``settings`` (a ``ModelSettings`` as a dict) replaces the problem's model settings.
        ``counted`` False runs them beyond the budget and leaves them out of the run's counts
        (a check of the result, not a drop of the method); ``new_limit`` still holds."""
        settings = self._settings if settings is None else settings
        jobs: list[tuple[int, str, dict, dict]] = []  # (point index, key, design, case)
        invalid: dict[int, str] = {}
        for i, x in enumerate(points):
            try:
                design = self.problem.design(x)
                validate_design(design)
            except ValueError as error:
                invalid[i] = f"ValueError: {error}"
                continue
            design_dict = design.to_dict()
            for case in self._cases:
                jobs.append((i, archive_key(self.problem.model, design_dict, case, settings), design_dict, case))
        found: dict[str, Evaluation] = {}
        missing: list[tuple[int, str, dict, dict]] = []
        for job in jobs:
            stored = found.get(job[1]) or self.archive.get(job[1])
            if stored is not None:
                found[job[1]] = stored
            elif all(job[1] != m[1] for m in missing):
                missing.append(job)
        if counted:
            self.cached_evaluations += len(jobs) - len(missing)
        archived = {key for key in found if key not in self._spent} if counted else set()
        stop = ""
        if counted and self.budget is not None and len(self._spent | archived) + len(missing) > self.budget:
            room = max(0, self.budget - len(self._spent))
            archived = set(sorted(archived)[:room])
            missing = missing[: max(0, room - len(archived))]
            stop = f"the budget of {self.budget} drops is spent"
        self._spent |= archived
        if self.new_limit is not None and self.new_evaluations + len(missing) > self.new_limit:
            missing = missing[: max(0, self.new_limit - self.new_evaluations)]
            stop = stop or f"no more than {self.new_limit} new drops may run"
        self._run(missing, found, settings, counted)
        if stop:
            raise BudgetExhausted(stop)
        results = []
        for i, x in enumerate(points):
            if i in invalid:
                results.append(combine(self.problem, x, (), invalid[i]))
            else:
                results.append(combine(self.problem, x, [found[j[1]] for j in jobs if j[0] == i]))
        if record:
            self.history.extend(results)
        self._report()
        return results

    def _run(self, missing: list[tuple[int, str, dict, dict]], found: dict[str, Evaluation],
             settings: dict[str, Any] | None = None, counted: bool = True) -> None:
        if not missing:
            return
        settings = self._settings if settings is None else settings
        version = _version()
        derived = registered_metrics()
        args = [(self.problem.model, design, case, settings, derived) for _, _, design, case in missing]
        if self.executor is None:
            outputs = (run_evaluation(*a) for a in args)
        else:
            futures = [self.executor.submit(run_evaluation, *a) for a in args]
            outputs = (f.result() for f in futures)  # archived in submission order
        for (_, key, design, case), output in zip(missing, outputs):
            found[key] = self.archive.put(
                key=key, model=self.problem.model, design=design, case=case, settings=settings,
                status=output["status"], message=output["message"], metrics=output["metrics"],
                wall_time=output["wall_time"], version=version,
            )
            if counted:
                self.new_evaluations += 1
                self._spent.add(key)
            self._report()

    def _report(self) -> None:
        if self.progress is not None:
            self.progress.update(self.new_evaluations + self.cached_evaluations, self.best_feasible_objective(), self.stage)


def default_workers() -> int:
    """Cores available to this process."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1
