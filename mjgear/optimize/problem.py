"""Optimization problems: what is varied, what is dropped, what is minimized and what must hold.

A problem is read from a TOML file (``data/problems/`` holds the paper's four tasks)::

    name = "task1-2025kg-n_min"
    formulation = "n_min"              # or "strain_uniformity" (then n_max = 3.5), or give [objective]
    start = "reference"                # "reference", a design TOML, or { run = "out/task3" }
    model = "drop"                     # the evaluation: "drop" (MuJoCo) or "analytic" (tests)

    [fixed]                            # overrides of the start design [SI]
    mass = 2025.0

    [variables]
    names = "paper"                    # required: the paper's 18, or a list of GearDesign parameters
    bounds = { tread = [1.8, 2.6] }    # optional; default: PAPER_VARIABLE_BOUNDS for "paper",
                                       # else the parameter table's range

    [[cases]]                          # one or more drops (DropCase fields); default: DropCase()
    sink_speed = 2.0

    [[constraints]]                    # on metrics (worst over the cases) or on the geometry
    metric = "clearance"
    min = 0.370
    [[constraints]]
    expression = "tread * height"
    max = 1.0

    [optimizer]                        # pipeline sizes (see OptimizerSettings)
    doe_size = 36

Both formulations carry the paper's constraint set (``PAPER_CONSTRAINTS``). With several
drop cases the objective and every ``max`` constraint take the largest value over the
cases, every ``min`` constraint the smallest. Unknown keys and names are errors that list
the valid ones.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from mjgear._expressions import evaluate
from mjgear._validation import check_range
from mjgear.gear.deck import GearDeck, load_gear
from mjgear.gear.design import DESIGN_BOUNDS, PAPER_VARIABLE_BOUNDS, PARAMETER_TABLE, GearDesign, paper_design_variables
from mjgear.gear.geometry import ModelSettings, validate_design
from mjgear.optimize.methods import BUILTIN_METHODS, method_names
from mjgear.simulation.metrics import DropMetrics, metric_names
from mjgear.simulation.cases import DropCase

FloatArray = npt.NDArray[np.float64]

METRICS: tuple[str, ...] = DropMetrics.SCALARS
"""The built-in metric names usable as objective or constraint (docs/design.md §5); a
registered metric (:func:`mjgear.simulation.metrics.register_metric`) is usable too
(:func:`mjgear.simulation.metrics.metric_names`)."""
MODELS: tuple[str, ...] = ("drop", "analytic")
FORMULATIONS: tuple[str, ...] = ("n_min", "strain_uniformity")
DEFAULT_N_MAX = 3.5
METHODS: tuple[str, ...] = BUILTIN_METHODS
"""The built-in optimization methods (``[optimizer] method``, ``mjgear optimize --method``);
a registered one (:func:`mjgear.optimize.methods.register_method`) may be named too."""


@dataclass(frozen=True)
class Constraint:
    """``value(metric or expression) <= upper`` or ``>= lower``.

    Attributes
    ----------
    metric : str
        A drop metric name (empty for a geometry constraint).
    expression : str
        A product/sum of design parameters, e.g. ``"tread * height"`` (empty for a metric).
    lower, upper : float
        Bounds in SI units (±inf when absent).
    """

    metric: str = ""
    expression: str = ""
    lower: float = -math.inf
    upper: float = math.inf

    @property
    def label(self) -> str:
        what = self.metric or self.expression
        return f"{what} ≥ {self.lower:g}" if math.isfinite(self.lower) else f"{what} ≤ {self.upper:g}"

    @property
    def scale(self) -> float:
        """Normalization of the margin: |bound| (1 when the bound is 0)."""
        bound = self.lower if math.isfinite(self.lower) else self.upper
        return abs(bound) if bound != 0.0 else 1.0

    def margin(self, value: float) -> float:
        """Normalized margin, ≥ 0 when satisfied: (upper − v)/scale or (v − lower)/scale."""
        if not math.isfinite(value):
            return -math.inf
        if math.isfinite(self.lower):
            return (value - self.lower) / self.scale
        return (self.upper - value) / self.scale


PAPER_CONSTRAINTS: tuple[Constraint, ...] = (
    Constraint(metric="clearance", lower=0.370),
    Constraint(metric="delta_deflection", upper=0.025),
    Constraint(metric="max_strain", upper=0.022),
    Constraint(expression="tread * height", upper=1.0),
)
"""The paper's constraint set (docs/design.md §7–8): clearance ≥ 370 mm, Δδ ≤ 25 mm,
ε_max ≤ 22,000 µε, tread × height ≤ 1.0 m²."""


@dataclass(frozen=True)
class OptimizerSettings:
    """The method and its sizes and knobs (mjgear.optimize.run, mjgear.optimize.trust_region).

    Attributes
    ----------
    method : str
        "trust-region" (the default: model-managed trust region on GP surrogates of every
        drop so far, mjgear.optimize.trust_region), "paper" (the paper's pipeline: design of
        experiments → GP screening → finite-difference SQP) or "sqp" (finite-difference
        SQP on the real simulation from the start design).
    max_drops : int
        Drops of a trust-region run, its re-verification included (``--budget`` may stop
        it sooner).
    initial_radius, min_radius : float
        Trust-region half-widths (unit box): the first (also the stencil's step), and the
        one at which the run ends (the noise scale: a 1e-3 step moves the drop's outputs
        by ≈ 1e-3 of their range, far above its measured noise, σ ≈ 1e-5 relative).
    doe_size : int or None
        Latin-hypercube points (the start design is added); None: 2·d + 4.
    infill_rounds, infill_per_round : int
        Surrogate screening rounds and candidates verified by real drops per round.
    screening_starts : int
        SLSQP starts on the GP means per round.
    feasibility_sigma : float
        GP constraint means must hold by this many standard deviations during screening.
    sqp_iterations : int
        Most SLSQP iterations on the real simulation.
    sqp_tolerance : float
        SLSQP ``ftol`` on the normalized objective.
    fd_step : float or None
        Finite-difference step in unit-box coordinates; None: from the measured noise.
    seed : int
    """

    method: str = "trust-region"
    max_drops: int = 160
    initial_radius: float = 0.2
    min_radius: float = 1e-3
    doe_size: int | None = None
    infill_rounds: int = 5
    infill_per_round: int = 2
    screening_starts: int = 12
    feasibility_sigma: float = 1.0
    sqp_iterations: int = 4
    sqp_tolerance: float = 1e-4
    fd_step: float | None = None
    seed: int = 1

    def __post_init__(self) -> None:
        from mjgear._validation import check_integer, check_range

        if self.method not in method_names():
            raise ValueError(f"optimizer.method must be one of {', '.join(repr(m) for m in method_names())}; "
                             f"got {self.method!r}.")
        check_integer(max_drops=self.max_drops, low=1, high=1_000_000)
        check_range(initial_radius=self.initial_radius, low=1e-4, high=0.5)
        check_range(min_radius=self.min_radius, low=1e-8, high=self.initial_radius)

        if self.doe_size is not None:
            check_integer(doe_size=self.doe_size, low=2, high=10000)
        check_integer(infill_rounds=self.infill_rounds, low=0, high=100)
        check_integer(infill_per_round=self.infill_per_round, low=1, high=100)
        check_integer(screening_starts=self.screening_starts, low=1, high=1000)
        check_range(feasibility_sigma=self.feasibility_sigma, low=0.0, high=10.0)
        check_integer(sqp_iterations=self.sqp_iterations, low=0, high=1000)
        check_range(sqp_tolerance=self.sqp_tolerance, low=0.0, low_inclusive=False, high=1.0)
        if self.fd_step is not None:
            check_range(fd_step=self.fd_step, low=1e-8, high=0.5)
        check_integer(seed=self.seed, low=0, high=2**32 - 1)


@dataclass(frozen=True)
class Problem:
    """A design optimization problem (see the module docstring for the file format).

    Attributes
    ----------
    name : str
    start : GearDesign
        Start design with the fixed overrides applied.
    variables : tuple of str
    lower, upper : ndarray
        Bounds of the variables [SI].
    cases : tuple of DropCase
    objective : str
        Metric minimized (worst over the cases).
    constraints : tuple of Constraint
    model : {"drop", "analytic"}
    settings : ModelSettings
        Discretization of the drop model.
    optimizer : OptimizerSettings
    source : str
        Where the problem was read from.
    """

    name: str
    start: GearDesign
    variables: tuple[str, ...]
    lower: FloatArray = field(repr=False)
    upper: FloatArray = field(repr=False)
    cases: tuple[DropCase, ...] = (DropCase(),)
    objective: str = "load_factor"
    constraints: tuple[Constraint, ...] = PAPER_CONSTRAINTS
    model: str = "drop"
    settings: ModelSettings = ModelSettings()
    optimizer: OptimizerSettings = OptimizerSettings()
    source: str = ""

    def __post_init__(self) -> None:
        if self.model not in MODELS:
            raise ValueError(f"model must be one of {', '.join(MODELS)}; got {self.model!r}.")
        _check_metric("objective", self.objective)
        for c in self.constraints:
            if c.metric:
                _check_metric("constraints.metric", c.metric)
            else:
                evaluate_expression(c.expression, self.start)  # names checked here
        if not self.cases:
            raise ValueError("cases: a problem needs at least one drop case.")
        if self.lower.shape != (len(self.variables),) or self.upper.shape != (len(self.variables),):
            raise ValueError("lower and upper must have one value per variable.")

    @property
    def dimension(self) -> int:
        return len(self.variables)

    @property
    def on_deck(self) -> bool:
        """Whether the variables are a gear deck's named parameters (in the deck's units)."""
        return isinstance(self.start, GearDeck)

    def variable_unit(self, name: str) -> str:
        """The unit a variable's values are in: its SI unit for a design parameter, "" for a
        deck's named parameter (in the deck's own units)."""
        return "" if self.on_deck else PARAMETER_TABLE[name].unit

    @property
    def metric_constraints(self) -> tuple[Constraint, ...]:
        return tuple(c for c in self.constraints if c.metric)

    @property
    def geometry_constraints(self) -> tuple[Constraint, ...]:
        return tuple(c for c in self.constraints if c.expression)

    # ----------------------------------------------------------- unit box
    def to_unit(self, x: npt.ArrayLike) -> FloatArray:
        """Design-variable values [SI] → unit box [0, 1]^d."""
        return (np.asarray(x, dtype=float) - self.lower) / (self.upper - self.lower)

    def from_unit(self, u: npt.ArrayLike) -> FloatArray:
        """Unit box → design-variable values [SI] (clipped to the bounds)."""
        return self.lower + np.clip(np.asarray(u, dtype=float), 0.0, 1.0) * (self.upper - self.lower)

    def design(self, x: npt.ArrayLike) -> GearDesign:
        """The design at variable values ``x`` [SI] (raises ValueError if it is invalid)."""
        return self.start.from_vector(list(self.variables), x)

    def buildable(self, u: npt.ArrayLike) -> bool:
        """Whether the design at unit point ``u`` can be built (sections, geometry closing)."""
        try:
            validate_design(self.design(self.from_unit(u)))
        except ValueError:
            return False
        return True

    @property
    def x0(self) -> FloatArray:
        """Variables of the start design, clipped into the bounds."""
        return np.clip(self.start.to_vector(list(self.variables)), self.lower, self.upper)

    def geometry_margins(self, x: npt.ArrayLike) -> FloatArray:
        """Normalized margins of the geometry constraints at ``x`` (no simulation)."""
        values = dict(zip(self.variables, np.asarray(x, dtype=float)))
        base = _named_values(self.start)
        base.update(values)
        return np.array([c.margin(_evaluate(c.expression, base)) for c in self.geometry_constraints])

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "start": self.start.to_dict(),
            "variables": {n: [float(a), float(b)] for n, a, b in zip(self.variables, self.lower, self.upper)},
            "cases": [c.to_dict() for c in self.cases],
            "objective": self.objective,
            "constraints": [dataclasses.asdict(c) for c in self.constraints],
            "model": self.model,
            "settings": dataclasses.asdict(self.settings),
            "optimizer": dataclasses.asdict(self.optimizer),
            "source": self.source,
        }


# --------------------------------------------------------------------------- expressions
def _evaluate(expression: str, values: dict[str, float]) -> float:
    return evaluate(expression, values, where="constraints.expression", known=", ".join(PARAMETER_TABLE))


def _named_values(design: GearDesign | GearDeck) -> dict[str, float]:
    """The values a geometry expression may name: a design's parameters [SI], or a deck's
    named parameters [deck units]."""
    if isinstance(design, GearDeck):
        return dict(design.parameters)
    return {n: getattr(design, n) for n in PARAMETER_TABLE}


def evaluate_expression(expression: str, design: GearDesign | GearDeck) -> float:
    """Value of a geometry expression (design parameters, + − × ÷ and powers) for ``design``
    [SI; a deck's named parameters in its units]."""
    if isinstance(design, GearDeck):
        return evaluate(expression, design.parameters, where="constraints.expression",
                        known=", ".join(design.parameters) or "(none: the deck has no [parameters])")
    return _evaluate(expression, _named_values(design))


def _check_metric(key: str, name: str) -> None:
    names = metric_names()
    if name not in names:
        raise ValueError(f"{key}: unknown metric {name!r}; valid metrics are {', '.join(names)}.")


# --------------------------------------------------------------------------- formulations
def formulation(kind: str, *, n_max: float = DEFAULT_N_MAX) -> tuple[str, tuple[Constraint, ...]]:
    """Objective and constraints of the paper's formulations.

    ``n_min``: minimize load_factor under PAPER_CONSTRAINTS. ``strain_uniformity``: minimize
    strain_variation under PAPER_CONSTRAINTS and load_factor ≤ ``n_max``.
    """
    if kind == "n_min":
        return "load_factor", PAPER_CONSTRAINTS
    if kind == "strain_uniformity":
        return "strain_variation", PAPER_CONSTRAINTS + (Constraint(metric="load_factor", upper=n_max),)
    raise ValueError(f"formulation must be one of {', '.join(FORMULATIONS)}; got {kind!r}.")


# --------------------------------------------------------------------------- TOML
_TOP_KEYS = ("name", "formulation", "n_max", "start", "model", "fixed", "variables", "cases", "objective",
             "constraints", "optimizer", "settings")


def _check_keys(where: str, data: dict, allowed: tuple[str, ...] | list[str]) -> None:
    if not isinstance(data, dict):
        raise TypeError(f"{where} must be a table (keys {', '.join(allowed)}); got {data!r:.80}.")
    unknown = sorted(set(data) - set(allowed))
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {unknown}; valid keys are {', '.join(allowed)}.")


def _variable_names(names: Any) -> Any:
    """variables.names: "paper" or a list of parameter names."""
    if names == "paper":
        return names
    if isinstance(names, str) or not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise TypeError(f'variables.names must be a list of parameter names (e.g. ["tread", "height"]) or "paper"; '
                        f"got {names!r:.80}.")
    return names


def _bounds_table(bounds: Any) -> dict:
    if not isinstance(bounds, dict):
        raise TypeError(f"variables.bounds must be a table of name = [low, high] (e.g. {{ tread = [1.9, 2.4] }}); "
                        f"got {bounds!r:.80}.")
    return bounds


def _bound_pair(name: str, pair: Any) -> tuple[float, float]:
    """variables.bounds.<name> as two numbers."""
    from mjgear._validation import check_range

    if isinstance(pair, (str, bytes)) or not isinstance(pair, (list, tuple)) or len(pair) != 2:
        raise TypeError(f"variables.bounds.{name} must be [low, high] (two numbers); got {pair!r:.80}.")
    return tuple(check_range(**{f"variables.bounds.{name}": v}) for v in pair)  # numbers, finite


def _constraint_from(where: str, entry: dict) -> Constraint:
    _check_keys(where, entry, ("metric", "expression", "min", "max"))
    if ("metric" in entry) == ("expression" in entry):
        raise ValueError(f"{where}: give exactly one of 'metric' or 'expression'.")
    if ("min" in entry) == ("max" in entry):
        raise ValueError(f"{where}: give exactly one of 'min' or 'max'.")
    for bound in ("min", "max"):
        if bound in entry:
            check_range(**{f"{where}.{bound}": entry[bound]})  # a number, finite (nan bounds nothing)
    return Constraint(
        metric=str(entry.get("metric", "")), expression=str(entry.get("expression", "")),
        lower=float(entry.get("min", -math.inf)), upper=float(entry.get("max", math.inf)),
    )


def resolve_start(spec: Any, base_dir: Path) -> GearDesign:
    """The start design of a problem: "reference", a design TOML path, or {run = DIR}
    (the best design of another run: DIR/best_design.toml). Relative paths are tried
    against the working directory, then the problem file's folder."""
    if spec is None or spec == "reference":
        return GearDesign.reference()
    if isinstance(spec, dict):
        _check_keys("start", spec, ("run", "design"))
        if "run" in spec:
            if not isinstance(spec["run"], str):
                raise ValueError(f"start.run must be a run directory; got {spec['run']!r}.")
            run_dir = _find(Path(spec["run"]), base_dir)
            path = run_dir / "best_design.toml"
            if not path.is_file():
                raise ValueError(f"start.run = {spec['run']!r}: {path} does not exist; run that problem first.")
            return load_gear(path)
        spec = spec.get("design", "reference")
        return resolve_start(spec, base_dir)
    if isinstance(spec, str):
        path = _find(Path(spec), base_dir)
        if not path.is_file():
            raise ValueError(f"start = {spec!r}: no design file {path} (a path is tried against the working "
                             "directory, then the problem file's folder).")
        return load_gear(path)
    raise ValueError(f"start must be 'reference', a design file or {{ run = DIR }}; got {spec!r}.")


def _find(path: Path, base_dir: Path) -> Path:
    if path.is_absolute() or path.exists():
        return path
    return base_dir / path


def problem_from_dict(data: dict[str, Any], *, source: str = "problem", base_dir: Path | None = None,
                      start: GearDesign | None = None) -> Problem:
    """A Problem from parsed TOML (see the module docstring); ``start`` overrides the file's start."""
    base_dir = base_dir or Path.cwd()
    _check_keys(source, data, _TOP_KEYS)
    design = start if start is not None else resolve_start(data.get("start", "reference"), base_dir)
    if isinstance(design, GearDeck):
        return _deck_problem(data, design, source)
    fixed = data.get("fixed", {})
    if not isinstance(fixed, dict):
        raise ValueError(f"{source}: [fixed] must be a table of parameter = value.")
    for name in fixed:
        if name not in PARAMETER_TABLE and name not in ("attachment", "material", "skid_material", "name"):
            raise ValueError(f"fixed: unknown parameter {name!r}; valid parameters are {', '.join(PARAMETER_TABLE)}.")
    design = dataclasses.replace(design, **fixed)

    if "variables" not in data or "names" not in data["variables"]:
        # an empty or partial file is not the paper's task by default: say which variables
        raise ValueError(f'{source}: no [variables] names: give the design variables, e.g. names = ["tread", '
                         '"height"], or names = "paper" for the paper\'s 18.')
    variables_spec = data["variables"]
    _check_keys("variables", variables_spec, ("names", "bounds"))
    names = _variable_names(variables_spec["names"])
    paper = names == "paper"
    names = paper_design_variables() if paper else list(names)
    if not names:
        raise ValueError('variables.names: give at least one design variable (or "paper" for the paper\'s 18).')
    for name in names:
        if name not in PARAMETER_TABLE:
            raise ValueError(f"variables.names: unknown parameter {name!r}; valid parameters are {', '.join(PARAMETER_TABLE)}.")
    both = sorted(set(names) & set(fixed))
    if both:
        raise ValueError(f"{', '.join(both)}: both fixed (in [fixed]) and a variable (in variables.names); "
                         "choose one.")
    if len(set(names)) != len(names):
        raise ValueError(f"variables.names: repeated names in {names}.")
    bounds = {n: (PAPER_VARIABLE_BOUNDS if paper else DESIGN_BOUNDS)[n] for n in names}
    for name, pair in _bounds_table(variables_spec.get("bounds", {})).items():
        if name not in bounds:
            raise ValueError(f"variables.bounds: {name!r} is not a variable; variables are {', '.join(names)}.")
        low, high = _bound_pair(name, pair)
        table_low, table_high = DESIGN_BOUNDS[name]
        if not table_low <= low < high <= table_high:
            raise ValueError(
                f"variables.bounds.{name} must satisfy {table_low:g} ≤ low < high ≤ {table_high:g} "
                f"{PARAMETER_TABLE[name].unit}; got [{low:g}, {high:g}]."
            )
        bounds[name] = (low, high)

    return _finish_problem(data, source, design, names, bounds)


def _deck_problem(data: dict[str, Any], deck: GearDeck, source: str) -> Problem:
    """A problem whose start is a gear deck: its variables are the deck's named parameters
    (in the deck's units), bounded by the problem's [variables] bounds or the deck's own."""
    fixed = data.get("fixed", {})
    if not isinstance(fixed, dict):
        raise ValueError(f"{source}: [fixed] must be a table of parameter = value.")
    known = ", ".join(deck.parameters) or "(none: add a [parameters] table to the deck)"
    for name in fixed:
        if name not in deck.parameters:
            raise ValueError(f"fixed: {name!r} is not a named parameter of deck {deck.name!r}; its parameters are {known}.")
    if fixed:
        deck = deck.replace_parameters(**{k: float(v) for k, v in fixed.items()})
    if "variables" not in data or "names" not in data["variables"]:
        raise ValueError(f'{source}: no [variables] names: give the deck parameters to vary, e.g. names = ["height"] '
                         f"(deck {deck.name!r} has {known}).")
    variables_spec = data["variables"]
    _check_keys("variables", variables_spec, ("names", "bounds"))
    names = variables_spec["names"]
    if names == "paper" or isinstance(names, str):
        raise ValueError(f"variables.names: the paper's variables are GearDesign parameters; a deck's variables are its "
                         f"named parameters: {known}.")
    names = list(_variable_names(names))
    if not names or len(set(names)) != len(names):
        raise ValueError(f"variables.names: give distinct deck parameters; got {names}.")
    for name in names:
        if name not in deck.parameters:
            raise ValueError(f"variables.names: {name!r} is not a named parameter of deck {deck.name!r}; its parameters "
                             f"are {known}.")
        if name in fixed:
            raise ValueError(f"{name}: both fixed (in [fixed]) and a variable (in variables.names); choose one.")
    given = _bounds_table(variables_spec.get("bounds", {}))
    bounds = {}
    for name in names:
        if name in given:
            low, high = _bound_pair(name, given[name])
        elif name in deck.parameter_bounds:
            low, high = deck.parameter_bounds[name]
        else:
            raise ValueError(f"variables.bounds.{name}: a deck parameter has no range of its own; give it in the problem "
                             f"(bounds = {{ {name} = [low, high] }}, deck units) or in the deck "
                             f"({name} = {{ value = ..., low = ..., high = ... }}).")
        if not low < high:
            raise ValueError(f"variables.bounds.{name} must satisfy low < high; got [{low:g}, {high:g}].")
        own = deck.parameter_bounds.get(name)
        if own is not None and not own[0] <= low < high <= own[1]:
            raise ValueError(f"variables.bounds.{name} must lie within the deck's own range [{own[0]:g}, {own[1]:g}] "
                             f"(its parameters.{name}); got [{low:g}, {high:g}]: widen the deck's range to search beyond it.")
        bounds[name] = (low, high)
    for name in given:
        if name not in names:
            raise ValueError(f"variables.bounds: {name!r} is not a variable; variables are {', '.join(names)}.")
    return _finish_problem(data, source, deck, names, bounds)


def _finish_problem(data: dict[str, Any], source: str, design: GearDesign | GearDeck, names: list[str],
                    bounds: dict[str, tuple[float, float]]) -> Problem:
    kind = data.get("formulation")
    if kind is not None:
        if kind not in FORMULATIONS:
            raise ValueError(f"formulation must be one of {', '.join(FORMULATIONS)}; got {kind!r}.")
        if "n_max" in data and kind != "strain_uniformity":
            raise ValueError(f'n_max is only used with formulation = "strain_uniformity"; this problem is {kind!r}.')
        n_max = check_range(n_max=data.get("n_max", DEFAULT_N_MAX), low=1.0, high=20.0, unit="g")
        objective, constraints = formulation(kind, n_max=n_max)
    else:
        if "n_max" in data:
            raise ValueError("n_max is only used with formulation = \"strain_uniformity\".")
        objective, constraints = "load_factor", PAPER_CONSTRAINTS
    if "objective" in data:
        entry = data["objective"]
        entry = {"metric": entry} if isinstance(entry, str) else entry
        _check_keys("objective", entry, ("metric",))
        if not isinstance(entry.get("metric"), str):
            raise ValueError(f"objective: give its metric, a metric's name (e.g. metric = \"load_factor\"); got "
                             f"{entry.get('metric')!r}.")
        objective = entry["metric"]
    if isinstance(design, GearDeck):
        # the formulations' geometry limits (tread × height) name GearDesign parameters [SI]; a
        # deck's own limits are the problem's [[constraints]] expressions over its parameters
        constraints = tuple(c for c in constraints if c.metric)
    if "constraints" in data:
        if not isinstance(data["constraints"], list):
            raise TypeError(f"constraints must be an array of tables ([[constraints]] metric = ...); got "
                            f"{data['constraints']!r:.80}.")
        extra = [_constraint_from(f"constraints[{i}]", e) for i, e in enumerate(data["constraints"])]
        keys = {(c.metric, c.expression) for c in extra}
        constraints = tuple(c for c in constraints if (c.metric, c.expression) not in keys) + tuple(extra)

    cases = []
    listed = data.get("cases", [{}])
    if not isinstance(listed, list) or not listed:
        raise TypeError(f"cases must be an array of tables ([[cases]] sink_speed = ...); got {listed!r:.80}.")
    for i, entry in enumerate(listed):
        allowed = [f.name for f in dataclasses.fields(DropCase)]
        _check_keys(f"cases[{i}]", entry, allowed)
        cases.append(DropCase(**entry))
    optimizer = data.get("optimizer", {})
    _check_keys("optimizer", optimizer, [f.name for f in dataclasses.fields(OptimizerSettings)])
    settings = data.get("settings", {})
    _check_keys("settings", settings, [f.name for f in dataclasses.fields(ModelSettings)])
    return Problem(
        name=str(data.get("name", Path(source).stem)),
        start=design,
        variables=tuple(names),
        lower=np.array([bounds[n][0] for n in names]),
        upper=np.array([bounds[n][1] for n in names]),
        cases=tuple(cases),
        objective=objective,
        constraints=tuple(constraints),
        model=str(data.get("model", "drop")),
        settings=ModelSettings(**settings),
        optimizer=OptimizerSettings(**optimizer),
        source=source,
    )


def load_problem(path: str | Path, *, start: GearDesign | None = None) -> Problem:
    """Read a problem TOML file (errors name the file and the offending key)."""
    from mjgear.io import read_toml

    path = Path(path)
    return problem_from_dict(read_toml(path), source=str(path), base_dir=path.parent, start=start)
