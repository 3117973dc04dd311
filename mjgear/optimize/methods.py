"""The optimization methods' table: one entry per method, the one place a method is added.

Like ``scipy.optimize.minimize(method=...)``, :func:`mjgear.optimize.run.optimize` looks the
problem's ``[optimizer] method`` up here and calls the entry's ``solve`` on the run; the
progress bar's plan is the entry's ``planned_drops``. The built-in methods (``trust-region``,
``paper``, ``sqp``) are entered by :mod:`mjgear.optimize.run`; a method of your own is one
:func:`register_method` call (tests/test_extension_points.py adds one)::

    from mjgear.optimize.methods import Method, register_method

    def random_search(run) -> None:  # run: mjgear.optimize.run.OptimizationRun
        rng = np.random.default_rng(run.problem.optimizer.seed)
        while True:
            run.evaluate([run.problem.from_unit(rng.random(run.problem.dimension))])

    register_method(Method("random", random_search, lambda problem: problem.optimizer.max_drops))

A method evaluates designs through the run (its archive, budget and progress); it ends when
it returns or when the run's budget is spent, and the run then reports the best feasible
design it evaluated.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

from mjgear._registry import Registry


class MethodRun(Protocol):
    """What a method sees of its run (:class:`mjgear.optimize.run.OptimizationRun` is one): the
    problem and its ``[optimizer]`` settings, the evaluator (archive, budget, history, best
    design), and the calls below. Typed here so that methods need not import the run."""

    problem: Any  # mjgear.optimize.problem.Problem
    settings: Any  # mjgear.optimize.problem.OptimizerSettings
    evaluator: Any  # mjgear.optimize.evaluation.Evaluator
    message: str
    nit: int
    recommended: Any
    accuracy: dict

    def evaluate(self, units: list) -> list: ...  # unit-box points -> DesignEvaluation list

    def evaluate_x(self, points: list) -> list: ...  # variable values [SI] -> DesignEvaluation list

    def set_stage(self, stage: str) -> None: ...

    def notify(self) -> None: ...

    def outputs(self) -> list[str]: ...

    def output_values(self, d: Any) -> list[float]: ...


BUILTIN_METHODS: tuple[str, ...] = ("trust-region", "paper", "sqp")
"""The methods mjgear ships (:mod:`mjgear.optimize.run` enters them in the table)."""


@dataclass(frozen=True)
class Method:
    """One optimization method.

    Attributes
    ----------
    name : str
        Its name in ``[optimizer] method`` and ``mjgear optimize --method``.
    solve : callable (run) -> None
        Runs the method on an :class:`mjgear.optimize.run.OptimizationRun`: evaluates designs
        with ``run.evaluate`` until it is done (or the budget ends it, raising
        :class:`mjgear.errors.BudgetExhausted` out of ``run.evaluate``).
    planned_drops : callable (Problem) -> int
        How many drops the method plans for a problem (the progress bar's total).
    description : str
        What it is, in a line (``mjgear optimize --help``).
    short_budget : callable (Problem, budget) -> str, optional
        What the method does with a budget of new drops too small for it to start (its start
        design and what it samples before its first step), in words, with the budget it
        needs; "" when the budget is enough. ``optimize`` warns with it
        (:class:`mjgear.errors.BudgetWarning`).
    """

    name: str
    solve: Callable[[MethodRun], None]
    planned_drops: Callable[[Any], int]  # (mjgear.optimize.problem.Problem) -> int: this floor's bottom
    description: str = ""
    short_budget: Callable[[Any, int], str] | None = None

    def __post_init__(self) -> None:
        if not self.name or not all(c.isalnum() or c in "-_" for c in self.name):
            raise ValueError(f"a method's name is letters, digits, '-' and '_'; got {self.name!r}.")
        for what in ("solve", "planned_drops"):
            if not callable(getattr(self, what)):
                raise ValueError(f"{what} of method {self.name!r} must be callable.")
        if self.short_budget is not None and not callable(self.short_budget):
            raise ValueError(f"short_budget of method {self.name!r} must be callable or None.")


_TABLE: Registry[Method] = Registry("method", Method, builtin=BUILTIN_METHODS)


def register_method(method: Method) -> Method:
    """Enter ``method`` in the table (the same entry twice is a no-op; another under a
    taken name is an error)."""
    return _TABLE.register(method)


def unregister_method(name: str) -> None:
    """Remove a method of your own from the table (the built-in ones stay)."""
    _TABLE.unregister(name)


def method_names() -> tuple[str, ...]:
    """Every method a problem may name: the built-in ones, then the registered ones."""
    return BUILTIN_METHODS + tuple(n for n in _TABLE if n not in BUILTIN_METHODS)


def method_named(name: str) -> Method:
    """The table's entry for ``name`` (the built-in entries load with mjgear.optimize.run)."""
    if name in BUILTIN_METHODS and name not in _TABLE:
        import importlib

        importlib.import_module("mjgear.optimize.run")  # enters the built-in methods
    method = _TABLE.get(name)
    if method is None:
        raise ValueError(f"optimizer.method must be one of {', '.join(repr(m) for m in method_names())}; got {name!r}.")
    return method
