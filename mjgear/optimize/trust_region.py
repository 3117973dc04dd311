"""Model-managed trust-region optimization on Gaussian-process surrogates (docs/design.md §7).

The default method (``method = "trust-region"``). On the unit box of the problem's
variables, every real drop so far trains one GP per simulated output (objective and each
metric constraint, :class:`mjgear.optimize.surrogate.Surrogate`, white noise fitted); the geometry
constraints stay exact and analytic. Each iteration:

1. solves the SQP subproblem on the GP means inside the trust region |u − c|∞ ≤ Δ (SLSQP,
   elastic L1 form: slacks on every constraint, so that an infeasible region still gives
   the step of least violation), with each metric constraint tightened by
   ``feasibility_sigma`` GP standard deviations and the viability model held ≥ 0;
2. verifies the step with one real drop, two where the objective's GP is unsure along the
   step (its σ at the step is more than twice the predicted decrease: the midpoint too);
3. compares the actual decrease of the L1 merit φ = f/|f₀| + P Σ max(0, −margin) with the
   decrease the GP means predicted, ρ = actual / predicted: ρ ≥ 0.1 moves the centre
   there, ρ ≥ 0.75 with the step on the region's edge doubles Δ, ρ < 0.25 halves it;
4. stops when Δ reaches ``min_radius`` (the noise scale of the unit box) or the drops run out.

It starts as SQP does, from the start design, with a coordinate stencil of n + 1 drops of
``initial_radius``. Drops that fail (the simulation could not run, or the landing failed:
a tube broken, the fuselage on the ground) are a hidden constraint: a viability GP fitted
on +1 (ran) / −1 (failed) keeps the steps on the side of the designs that ran.

The recommended design (:func:`recommend`) is the evaluated feasible design whose GP
posterior mean is lowest (the best raw drop of many is biased low by its noise), rounded
to 0.01 mm and 0.001° and re-verified by three real drops of the rounded design, two of
them jittered by 1e-9 (relative); their mean must meet every constraint.

Every decision depends only on the drops (in order) and the seed, so a run replays from
its archive on ``--resume`` and simulates only what had not finished.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
from scipy.optimize import minimize

from mjgear.optimize.evaluation import FEASIBILITY_TOLERANCE, DesignEvaluation
from mjgear.optimize.surrogate import Surrogate

from mjgear.optimize.methods import MethodRun as OptimizationRun

if TYPE_CHECKING:
    from mjgear.optimize.problem import Problem

FloatArray = npt.NDArray[np.float64]

MERIT_PENALTY = 10.0
"""P of the L1 merit f/|f₀| + P Σ max(0, −margin) (margins normalized by their bounds)."""
ACCEPT_RATIO = 0.1
"""A step is taken when the actual merit decrease is at least this share of the predicted."""
GOOD_RATIO, POOR_RATIO = 0.75, 0.25
"""ρ above GOOD_RATIO with the step on the edge doubles the radius; below POOR_RATIO shrinks it."""
SHRINK = 0.5
"""The factor a poor step (ρ < POOR_RATIO) shrinks the radius by."""
MAX_RADIUS = 0.5
"""Largest trust-region half-width (unit box)."""
UNSURE = 2.0
"""The GP is unsure along a step when its σ of the objective at the step exceeds this
share of the predicted decrease: the midpoint is verified too."""
MAX_RESTARTS = 10
"""Restarts from the best design with the first radius after convergence, while drops are left."""
REFIT_GROWTH = 1.25
"""GP hyperparameters are re-optimized when the data have grown by this factor since the
last optimization (in between, the GPs are refitted with the kernels held: milliseconds)."""
ROUNDING_ALLOWANCE = 1e-4
"""Normalized margin the steps keep on every constraint, metric and geometry, so that the
design as rounded for ``best_design.toml`` (0.01 mm, 0.001°) still meets it: 0.04 mm of
clearance, 2 µε of strain, 1e-4 m² of tread × height; rounding moves them by a few 1e-5."""
REPLICATES = 3
"""Real drops that re-verify the recommended design (one as rounded, the others jittered)."""
JITTER = 1e-9
"""Relative jitter of the replicates' design variables."""
LENGTH_ROUNDING = 1e-5
"""The recommended design's lengths are rounded to 0.01 mm [m]."""
ANGLE_ROUNDING = math.radians(1e-3)
"""… and its angles to 0.001° [rad]."""


@dataclass(frozen=True)
class Verification:
    """The recommended design re-verified by real drops.

    Attributes
    ----------
    x : ndarray
        The design variables as written to ``best_design.toml`` (rounded) [SI].
    objective_mean, objective_spread : float
        Mean and max − min of the objective over the replicates.
    margins_mean : ndarray
        Mean normalized margins over the replicates (metric constraints, then geometry).
    feasible : bool
        Every replicate ran and the mean margins meet every constraint.
    replicates : int
    """

    x: FloatArray
    objective_mean: float
    objective_spread: float
    margins_mean: FloatArray
    feasible: bool
    replicates: int

    def to_dict(self, names: tuple[str, ...], margin_names: list[str]) -> dict[str, Any]:
        def clean(v: float) -> float | None:
            return float(v) if math.isfinite(v) else None

        return {"x": dict(zip(names, map(float, self.x))), "objective_mean": clean(self.objective_mean),
                "objective_spread": clean(self.objective_spread), "feasible": self.feasible,
                "replicates": self.replicates,
                "margins_mean": {n: clean(m) for n, m in zip(margin_names, self.margins_mean)}}


# --------------------------------------------------------------------------- models
class _Models:
    """The GPs of one iteration: objective, metric constraints, viability."""

    def __init__(self, run: OptimizationRun, previous: _Models | None) -> None:
        problem = run.problem
        self.problem = problem
        history = run.evaluator.history
        ok = [d for d in history if d.ok]
        u = np.array([problem.to_unit(d.x) for d in ok])
        y = np.array([run.output_values(d) for d in ok])
        n = len(ok)
        refit = previous is None or n >= REFIT_GROWTH * previous.n_optimized
        self.n_optimized = n if refit else previous.n_optimized
        self.outputs: list[Surrogate] = []
        for j in range(y.shape[1]):
            kernel = None if refit else previous.outputs[j].gp.kernel_
            self.outputs.append(Surrogate(problem.dimension, seed=run.settings.seed, restarts=0, kernel=kernel)
                                .fit(u, y[:, j]))
        failed = [d for d in history if not d.ok]  # a drop that failed, or a design that cannot be built
        self.viability: Surrogate | None = None
        if failed:
            u_all = np.vstack([u, [problem.to_unit(d.x) for d in failed]])
            labels = np.concatenate([np.ones(n), -np.ones(len(failed))])
            kernel = None if refit or previous.viability is None else previous.viability.gp.kernel_
            self.viability = Surrogate(problem.dimension, seed=run.settings.seed, restarts=0,
                                       kernel=kernel).fit(u_all, labels)
        self.sigma = run.settings.feasibility_sigma
        self.constraints = problem.metric_constraints

    def predict(self, points: FloatArray) -> dict[str, FloatArray]:
        """At unit points (n, d): objective mean and σ, mean and pessimistic metric
        margins (n, m), geometry margins (n, g), viability mean (n,)."""
        problem = self.problem
        f_mean, f_std = self.outputs[0].predict(points)
        mean_margins, safe_margins = [], []
        for c, model in zip(self.constraints, self.outputs[1:]):
            mean, std = model.predict(points)
            pessimistic = mean + self.sigma * std if math.isfinite(c.upper) else mean - self.sigma * std
            mean_margins.append(_margins(c, mean))
            safe_margins.append(_margins(c, pessimistic) - ROUNDING_ALLOWANCE)
        geometry = np.array([problem.geometry_margins(problem.from_unit(p)) for p in points]).reshape(len(points), -1)
        viability = (self.viability.predict(points)[0] if self.viability is not None else np.ones(len(points)))
        empty = np.zeros((len(points), 0))
        return {"f": f_mean, "f_std": f_std,
                "mean_margins": np.array(mean_margins).T if mean_margins else empty,
                "safe_margins": np.array(safe_margins).T if safe_margins else empty,
                "geometry": geometry, "viability": viability}


def _margins(constraint, values: FloatArray) -> FloatArray:
    """Normalized margins of many values (``Constraint.margin``, vectorized)."""
    if math.isfinite(constraint.lower):
        return (values - constraint.lower) / constraint.scale
    return (constraint.upper - values) / constraint.scale


def merit(objective: float, margins: FloatArray, scale: float) -> float:
    """The L1 merit of a design: objective/scale + MERIT_PENALTY × total normalized violation."""
    if not math.isfinite(objective) or not np.all(np.isfinite(margins)):
        return math.inf
    return objective / scale + MERIT_PENALTY * float(np.sum(np.maximum(0.0, -margins)))


def _real_merit(d: DesignEvaluation, scale: float) -> float:
    return merit(d.objective, d.margins, scale) if d.ok else math.inf


# --------------------------------------------------------------------------- the subproblem
def _subproblem(models: _Models, centre: FloatArray, radius: float, scale: float) -> tuple[FloatArray, float, float]:
    """The step: minimize the GP-mean objective + P Σ slacks in the region, subject to
    pessimistic metric margins + slack ≥ 0, geometry margins + slack ≥ 0, viability ≥ 0.
    Returns the point, the model merit there (means) and the model merit at the centre."""
    d = centre.size
    lower, upper = np.maximum(0.0, centre - radius), np.minimum(1.0, centre + radius)
    h = 1e-5
    memo: dict[bytes, tuple[FloatArray, FloatArray]] = {}

    def values(p: FloatArray) -> tuple[float, FloatArray, float]:
        """Objective/scale, all constraint margins (pessimistic metric, geometry), viability."""
        prediction = models.predict(np.atleast_2d(p))
        margins = np.concatenate([prediction["safe_margins"][0], prediction["geometry"][0] - ROUNDING_ALLOWANCE])
        return float(prediction["f"][0]) / scale, margins, float(prediction["viability"][0])

    def at(u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """[f, margins..., viability] and their forward-difference Jacobian, one batched call."""
        key = u.tobytes()
        if key not in memo:
            points = np.vstack([u] + [u + h * e for e in np.eye(d)])
            prediction = models.predict(points)
            table = np.column_stack([prediction["f"] / scale, prediction["safe_margins"],
                                     prediction["geometry"] - ROUNDING_ALLOWANCE, prediction["viability"]])
            memo[key] = (table[0], (table[1:] - table[0]) / h)
        return memo[key]

    _, m0, _ = values(centre)
    n_margins = m0.size
    slack0 = np.maximum(0.0, -m0)

    def objective(z: FloatArray) -> float:
        return float(at(z[:d])[0][0] + MERIT_PENALTY * np.sum(z[d:]))

    def objective_jac(z: FloatArray) -> FloatArray:
        return np.concatenate([at(z[:d])[1][:, 0], np.full(n_margins, MERIT_PENALTY)])

    def constraint(z: FloatArray) -> FloatArray:
        row = at(z[:d])[0]
        return np.concatenate([row[1:1 + n_margins] + z[d:], row[-1:]])

    def constraint_jac(z: FloatArray) -> FloatArray:
        jac = at(z[:d])[1]
        top = np.hstack([jac[:, 1:1 + n_margins].T, np.eye(n_margins)])
        bottom = np.hstack([jac[:, -1:].T, np.zeros((1, n_margins))])
        return np.vstack([top, bottom])

    bounds = list(zip(lower, upper)) + [(0.0, None)] * n_margins
    gradient = at(np.array(centre, float))[1][:, 0]
    starts = [centre, np.clip(centre - radius * np.sign(gradient), lower, upper)]
    best: tuple[float, FloatArray] | None = None
    for u0 in starts:
        z0 = np.concatenate([np.asarray(u0, float), np.maximum(slack0, np.maximum(0.0, -values(u0)[1]))])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            result = minimize(objective, z0, jac=objective_jac, method="SLSQP", bounds=bounds,
                              constraints=[{"type": "ineq", "fun": constraint, "jac": constraint_jac}],
                              options={"maxiter": 60, "ftol": 1e-8})
        u = np.clip(result.x[:d], lower, upper)
        if values(u)[2] < 0.0:  # the viability model says it would fail
            continue
        value = model_merit(models, u, scale)
        if best is None or value < best[0]:
            best = (value, u)
    if best is None:
        return np.array(centre, float), math.inf, model_merit(models, centre, scale)
    return best[1], best[0], model_merit(models, centre, scale)


def model_merit(models: _Models, u: FloatArray, scale: float) -> float:
    """The merit the GP means predict at unit point ``u`` (mean margins, exact geometry)."""
    prediction = models.predict(np.atleast_2d(u))
    margins = np.concatenate([prediction["mean_margins"][0], prediction["geometry"][0]])
    return merit(float(prediction["f"][0]), margins, scale)


# --------------------------------------------------------------------------- the method
def _stencil(run: OptimizationRun, centre: FloatArray, radius: float, models: _Models | None = None) -> list[FloatArray]:
    """Coordinate stencil around ``centre``: one point per variable, +radius (−radius at
    the upper bound, where the + side cannot be built, or where the viability model of
    ``models`` says it would fail)."""
    points = []
    for i in range(centre.size):
        for sign in (1.0, -1.0):
            p = centre.copy()
            p[i] = centre[i] + sign * radius
            if not (0.0 <= p[i] <= 1.0 and run.problem.buildable(p)):
                continue
            if models is not None and models.viability is not None and models.viability.predict(p[None, :])[0][0] < 0:
                continue
            points.append(p)
            break
    return points


def drops_used(run: OptimizationRun) -> int:
    """Drops of the run so far (new and from the archive), each design in every case."""
    return sum(len(d.evaluations) for d in run.evaluator.history)


def drops_allowed(run: OptimizationRun) -> int:
    """The run's drops: ``max_drops``, or fewer when ``--budget`` leaves fewer (a design
    evaluated twice costs its budget once)."""
    allowed = run.settings.max_drops
    evaluator = run.evaluator
    if evaluator.budget is not None:
        allowed = min(allowed, drops_used(run) + evaluator.budget - evaluator.spent)
    return allowed


def _run_stencil(run: OptimizationRun, centre: FloatArray, radius: float, reserve: int, models: _Models | None = None) -> None:
    """The stencil's drops (as many as the budget leaves beyond ``reserve``). A stencil
    drop that fails tells the models nothing about its variable: the other side, or half
    the step, instead (once)."""
    problem, cases = run.problem, len(run.problem.cases)
    stencil = [on_grid(problem, p) for p in _stencil(run, centre, radius, models)]
    room = max(0, (drops_allowed(run) - drops_used(run) - reserve) // cases)
    results = _evaluate_on_grid(run, stencil[:room])
    retry = []
    for p, r in zip(stencil, results):
        if r.ok:
            continue
        i = int(np.argmax(np.abs(p - centre)))
        for q in (2.0 * centre[i] - p[i], 0.5 * (centre[i] + p[i])):
            other = centre.copy()
            other[i] = q
            if 0.0 <= q <= 1.0 and problem.buildable(other):
                retry.append(on_grid(problem, other))
                break
    room = max(0, (drops_allowed(run) - drops_used(run) - reserve) // cases)
    if retry and room:
        _evaluate_on_grid(run, retry[:room])


def trust_region(run: OptimizationRun) -> None:
    """Run the method on ``run`` (mjgear.optimize.run's state); sets ``run.recommended``."""
    region = _start(run)
    while True:
        converged = _convergence(run, region)
        if converged:
            if region.restarts >= MAX_RESTARTS:
                run.message = f"converged: {converged}" + (f" ({region.restarts} restarts)" if region.restarts else "")
                break
            _restart(run, region)
        left = drops_allowed(run) - drops_used(run) - region.reserve
        if left < region.cases:
            break
        _iterate(run, region, left)
    _finish(run, region.models)


@dataclass
class _Region:
    """The state of the trust region between iterations."""

    scale: float
    """|f₀| of the start design, the objective's scale in the merit (1 if it is 0 or failed)."""
    cases: int
    """Drop cases per design."""
    reserve: int
    """Drops kept for the re-verification of the recommended design."""
    centre: FloatArray
    centre_merit: float
    radius: float
    models: _Models | None = None
    iteration: int = 0
    last_step: float = math.inf
    """Length (∞-norm, unit box) of the last step the models proposed."""
    restarts: int = 0
    improved: bool = True
    """A step was taken since the last restart."""


def _start(run: OptimizationRun) -> _Region:
    """The start design, then a coordinate stencil of ``initial_radius`` around it; the
    region is centred on the best of them by the real merit."""
    problem, settings = run.problem, run.settings
    cases = len(problem.cases)
    reserve = REPLICATES * cases
    run.set_stage("start")
    centre = problem.to_unit(problem.x0)
    start = run.evaluate([centre])[0]
    run.notify()
    scale = abs(start.objective) if start.ok and start.objective != 0.0 else 1.0
    radius = settings.initial_radius
    run.set_stage("stencil")
    _run_stencil(run, centre, radius, reserve)
    run.notify()
    best = min((d for d in run.evaluator.history), key=lambda d: _real_merit(d, scale))
    run.message = "drops spent"
    return _Region(scale=scale, cases=cases, reserve=reserve, centre=problem.to_unit(best.x),
                   centre_merit=_real_merit(best, scale), radius=radius)


def _convergence(run: OptimizationRun, region: _Region) -> str:
    """Why the region has converged (its radius, or the models' last step, below
    ``min_radius``); "" while it has not."""
    min_radius = run.settings.min_radius
    if region.radius < min_radius:
        return f"the trust region ({region.radius:.2g}) is below min_radius {min_radius:g}"
    if region.models is not None and region.last_step < min_radius:
        return f"the models' best step ({region.last_step:.2g}) is below min_radius {min_radius:g}"
    return ""


def _restart(run: OptimizationRun, region: _Region) -> None:
    """After convergence, while drops are left: restart from the best design with the first
    radius (the models keep every drop, so a restart sees more than the last one)."""
    problem, settings, scale = run.problem, run.settings, region.scale
    region.restarts, region.radius, region.last_step = region.restarts + 1, settings.initial_radius, math.inf
    run.set_stage(f"restart {region.restarts}")
    if not region.improved:
        # the last restart took no step: the models are wrong around the best
        # design; make them right there first, with a stencil of the first radius
        # halved at each restart (the criticality step of derivative-free trust
        # regions, Conn, Scheinberg & Vicente 2009, §10.3)
        _run_stencil(run, region.centre, settings.initial_radius * 0.5**region.restarts, region.reserve,
                     _Models(run, region.models))
        best = min(run.evaluator.history, key=lambda d: _real_merit(d, scale))
        if _real_merit(best, scale) < region.centre_merit:
            region.centre, region.centre_merit = problem.to_unit(best.x), _real_merit(best, scale)
        run.notify()
    region.improved = False


def _iterate(run: OptimizationRun, region: _Region, left: int) -> None:
    """One iteration, with ``left`` drops to spend: refit the models, solve the subproblem,
    verify its step by real drops (the midpoint too where the objective's GP is unsure),
    then move the centre and resize the region by the ratio of actual to predicted decrease."""
    problem, settings, scale, cases = run.problem, run.settings, region.scale, region.cases
    centre, radius = region.centre, region.radius
    region.iteration += 1
    run.set_stage(f"tr {region.iteration}")
    run.nit = region.iteration
    models = region.models = _Models(run, region.models)
    step, predicted, centre_model = _subproblem(models, centre, radius, scale)
    predicted_decrease = centre_model - predicted
    if not math.isfinite(predicted) or predicted_decrease <= 1e-12 * max(1.0, abs(centre_model)):
        region.radius = radius * 0.5  # the models see no better point here: look closer
        return
    step = on_grid(problem, step)  # every design run is one best_design.toml can hold
    region.last_step = float(np.max(np.abs(step - centre)))
    if region.last_step < settings.min_radius:
        return
    points = [step]
    f_std = float(models.predict(step[None, :])["f_std"][0]) / scale
    midpoint = on_grid(problem, 0.5 * (centre + step))
    if f_std > UNSURE * predicted_decrease and left >= 2 * cases:
        points.append(midpoint)
    results = _evaluate_on_grid(run, points)
    run.notify()
    merits = [_real_merit(r, scale) for r in results]
    k = int(np.argmin(merits))
    predicted_at = predicted if k == 0 else model_merit(models, midpoint, scale)
    decrease = centre_model - predicted_at
    ratio = (region.centre_merit - merits[k]) / decrease if decrease > 0 else -math.inf
    on_edge = np.max(np.abs(points[k] - centre)) >= 0.99 * radius
    if ratio >= ACCEPT_RATIO:
        region.centre, region.centre_merit, region.improved = points[k], merits[k], True
    if ratio >= GOOD_RATIO and on_edge:
        region.radius = min(2.0 * radius, MAX_RADIUS)
    elif ratio < POOR_RATIO:
        region.radius = SHRINK * radius


def _finish(run: OptimizationRun, models: _Models | None) -> None:
    """The last models' accuracy for the report, then the recommended design re-verified."""
    if models is not None:  # the accuracy of the last models, for the report
        for name, model in zip(run.outputs(), models.outputs):
            run.accuracy[name] = model.loo()
    run.set_stage("verify")
    run.recommended = recommend_and_verify(run)
    run.notify()


# --------------------------------------------------------------------------- recommendation
def _grid(unit: str, value: float) -> float:
    """The rounding step of a variable in ``unit``."""
    if unit == "m":
        return LENGTH_ROUNDING
    if unit == "rad":
        return ANGLE_ROUNDING
    return 10.0 ** (math.floor(math.log10(abs(value))) - 5) if value != 0.0 else 1e-9


def round_design(problem: Problem, x: FloatArray) -> FloatArray:
    """Design variables rounded as ``best_design.toml`` writes them: lengths to 0.01 mm,
    angles to 0.001°, others to 6 significant digits; inside the bounds. Where the nearest
    grid values break a geometry constraint the design met (tread × height = 1 m² rounds
    up to 1.00001), variables are rounded the other way, one at a time, while that
    restores it."""

    x = np.asarray(x, float)
    steps = np.array([_grid(problem.variable_unit(n), v) for n, v in zip(problem.variables, x)])
    nearest = np.clip(np.round(x / steps) * steps, problem.lower, problem.upper)
    if not problem.geometry_constraints:
        return _clean(nearest)

    def shortfall(candidate: FloatArray) -> float:
        """Total geometry violation."""
        return float(np.sum(np.maximum(0.0, -problem.geometry_margins(candidate))))

    rounded = nearest.copy()
    for i in np.argsort(-np.abs(nearest - x) / steps):  # the largest rounding first
        if shortfall(rounded) == 0.0:
            break
        other = rounded.copy()
        other[i] = np.clip((np.floor(x[i] / steps[i]) if nearest[i] > x[i] else np.ceil(x[i] / steps[i])) * steps[i],
                           problem.lower[i], problem.upper[i])
        if shortfall(other) < shortfall(rounded):
            rounded = other
    return _clean(rounded)


def on_grid(problem: Problem, u: FloatArray) -> FloatArray:
    """Unit point ``u`` moved onto the rounding grid of :func:`round_design` (0.01 mm,
    0.001°): the trust region runs only designs that ``best_design.toml`` holds exactly, so
    that rounding cannot break a constraint afterwards (0.01 mm of a 0.6 mm sleeve moved
    the max strain by 90 µε)."""
    return problem.to_unit(round_design(problem, problem.from_unit(u)))


def _evaluate_on_grid(run: OptimizationRun, units: list[FloatArray]) -> list[DesignEvaluation]:
    """Evaluate grid points with their exact grid values [SI] (the unit box's round trip
    would move them by an ulp, and the re-verification of the same design would then be a
    new drop)."""
    return run.evaluate_x([round_design(run.problem, run.problem.from_unit(u)) for u in units])


def _clean(x: FloatArray) -> FloatArray:
    """Grid values without the binary residue of the rounding (2.1825700000000003 → 2.18257)."""
    return np.array([float(f"{v:.12g}") for v in x])


def candidates_by_posterior_mean(problem: Problem, history: list[DesignEvaluation], seed: int) -> list[DesignEvaluation]:
    """The evaluated feasible designs, best first by the objective's GP posterior mean
    (a GP fitted on every successful drop of ``history``); with none feasible, the least
    infeasible ones."""
    ok = [d for d in history if d.ok]
    feasible = [d for d in ok if d.feasible]
    if not feasible:
        return sorted(ok, key=lambda d: (d.violation, d.objective))
    u = np.array([problem.to_unit(d.x) for d in ok])
    y = np.array([d.objective for d in ok])
    if len(ok) < 3 or not np.all(np.isfinite(y)):
        return sorted(feasible, key=lambda d: d.objective)
    model = Surrogate(problem.dimension, seed=seed, restarts=0).fit(u, y)
    mean, _ = model.predict(np.array([problem.to_unit(d.x) for d in feasible]))
    order = np.argsort(mean, kind="stable")
    return [feasible[i] for i in order]


def verify(run: OptimizationRun, x: FloatArray) -> tuple[Verification, list[DesignEvaluation]]:
    """Re-verify design ``x`` (already rounded): REPLICATES real drops, all but the first
    with a JITTER relative change of every variable (seeded)."""
    problem = run.problem
    rng = np.random.default_rng([run.settings.seed, 7919])
    points = [x] + [x * (1.0 + JITTER * rng.standard_normal(x.size)) for _ in range(REPLICATES - 1)]
    points = [np.clip(p, problem.lower, problem.upper) for p in points]
    results = run.evaluate_x(points)
    ran = all(r.ok for r in results)
    objectives = np.array([r.objective for r in results])
    margins = np.mean([r.margins for r in results], axis=0)
    feasible = ran and bool(np.all(margins >= -FEASIBILITY_TOLERANCE))
    spread = float(np.ptp(objectives)) if ran else math.nan
    return Verification(np.asarray(x, float), float(np.mean(objectives)) if ran else math.nan, spread, margins,
                        feasible, len(results)), results


MAX_CANDIDATES = 3
"""Candidates tried, best posterior mean first, until one is re-verified feasible."""


def recommend_and_verify(run: OptimizationRun) -> tuple[DesignEvaluation, Verification] | None:
    """The recommended design and its re-verification (:func:`candidates_by_posterior_mean`,
    rounded, :func:`verify`); the next candidate when the replicates' mean is infeasible,
    while the budget lasts; never worse than the start (:func:`not_worse_than_start`). None
    when nothing ran."""
    problem = run.problem
    history = [d for d in run.evaluator.history]
    chosen = None
    for candidate in candidates_by_posterior_mean(problem, history, run.settings.seed)[:MAX_CANDIDATES]:
        if drops_allowed(run) - drops_used(run) < REPLICATES * len(problem.cases):
            break
        verification, _ = verify(run, round_design(problem, candidate.x))
        chosen = (candidate, verification)
        if verification.feasible:
            break
    return not_worse_than_start(run, chosen)


def not_worse_than_start(run: OptimizationRun, chosen: tuple[DesignEvaluation, Verification] | None
                         ) -> tuple[DesignEvaluation, Verification] | None:
    """``chosen`` (a design and its re-verification), or the start design (the run's first
    evaluation, its own drops its verification) where the start is feasible and ``chosen`` is
    not re-verified feasible or its replicates' mean objective is worse than the start's; the
    run's message then says so."""
    history = run.evaluator.history
    start = history[0] if history else None
    if start is None or not start.feasible or (chosen is not None and np.array_equal(chosen[0].x, start.x)):
        return chosen  # (the start's own re-verification stands as it is)
    if chosen is not None and chosen[1].feasible and chosen[1].objective_mean <= start.objective:
        return chosen
    why = ("its re-verification is not feasible" if chosen is not None and not chosen[1].feasible else
           "no design was re-verified" if chosen is None else
           f"the best re-verified design reads {chosen[1].objective_mean:.6g}, the start {start.objective:.6g}")
    run.message = (run.message + "; " if run.message else "") + f"the start design is recommended ({why})"
    return start, Verification(np.asarray(start.x, float), float(start.objective), 0.0, np.asarray(start.margins, float),
                               True, 1)


def short_budget(problem: Problem, budget: int) -> str:
    """What the trust region does with ``budget`` new drops when that is too few for one model
    step ('' when it is enough): it needs the start design, its coordinate stencil (one point
    per variable) and REPLICATES re-verification drops, then a drop per step, each in every
    case."""
    cases, d = len(problem.cases), problem.dimension
    need = (1 + d + REPLICATES + 1) * cases
    if budget >= need:
        return ""
    per_case = budget // cases
    plan = (f"A budget of {budget} drops is below the {need} the trust region needs for one model step (the start design, "
            f"its {d}-point coordinate stencil, {REPLICATES} re-verification drops and the step"
            + (f", each in {cases} cases" if cases > 1 else "") + "). ")
    if per_case < 1:
        return plan + f"With {budget} not even the start design can be dropped. Give --budget {need} or more."
    stencil = min(d, max(0, per_case - 1 - REPLICATES))
    if per_case - 1 - stencil >= REPLICATES and stencil > 0:
        what = (f"the start and {stencil} of the {d} stencil points, then re-verifies the best of them "
                f"({REPLICATES} drops): the result moves from the start along at most one of the {stencil} "
                f"variable{'s' if stencil != 1 else ''} sampled, and is never worse than a feasible start")
    elif per_case - 1 >= REPLICATES:
        what = f"the start and re-verifies it ({REPLICATES} drops): the result is the start design"
    else:
        what = "the start and no re-verification: the result is the start design"
    return plan + f"With {budget} it runs {what}. Give --budget {need} or more."
