"""Optimization on real drops: problems (:mod:`~mjgear.optimize.problem`), the archive of
evaluated drops (:mod:`~mjgear.optimize.archive`), evaluation with budget and progress
(:mod:`~mjgear.optimize.evaluation`), GP surrogates (:mod:`~mjgear.optimize.surrogate`),
the trust region (:mod:`~mjgear.optimize.trust_region`) and the run
(:mod:`~mjgear.optimize.run`: :func:`optimize`, the methods' table, results on disk).
Imports: :mod:`mjgear.simulation` and below.

``from mjgear.optimize import optimize`` (the function) keeps working as before the package
had floors; the run's other names are :mod:`mjgear.optimize.run`'s.
"""

from __future__ import annotations

from typing import Any


def __getattr__(name: str) -> Any:
    # the run module is imported on first use: its import pulls in scikit-learn
    import importlib

    run = importlib.import_module("mjgear.optimize.run")

    if name in ("optimize", "OptimizationResult"):
        return getattr(run, name)
    if hasattr(run, name) and not name.startswith("_"):
        import warnings

        warnings.warn(f"mjgear.optimize.{name} moved to mjgear.optimize.run.{name}; the old path goes in the "
                      "next release.", DeprecationWarning, stacklevel=2)
        globals()[name] = getattr(run, name)  # warned once
        return globals()[name]
    raise AttributeError(f"module 'mjgear.optimize' has no attribute {name!r}")
