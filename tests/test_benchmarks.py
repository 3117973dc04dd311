"""The lever benchmark (benchmarks/bench_tr_levers.py) still changes what it says it does.

A lever sets a ``mjgear.optimize.trust_region`` constant, an ``OptimizerSettings`` field, or the
trust region's surrogate or models class. Were one renamed, or no longer read by the code
that runs, the lever would silently run the default method and report a "no effect" that
was never measured; these tests fail instead. No drop is run.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import inspect
import math
import os
import sys
import types
from pathlib import Path

import numpy as np
import pytest

import mjgear.optimize.trust_region as tr
from mjgear.optimize.problem import load_problem
from mjgear.optimize.surrogate import Surrogate

BENCHMARKS = Path(__file__).resolve().parent.parent / "benchmarks"


@pytest.fixture(scope="module")
def levers():
    """The script as a module; sys.path, sys.modules and the environment (it sets the BLAS
    thread counts on import) are restored afterwards."""
    saved_path, saved_environ = list(sys.path), dict(os.environ)
    sys.path.insert(0, str(BENCHMARKS))
    try:
        spec = importlib.util.spec_from_file_location("bench_tr_levers", BENCHMARKS / "bench_tr_levers.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules["bench_tr_levers"] = module  # its dataclasses look their module up there
        spec.loader.exec_module(module)
        yield module
    finally:
        sys.modules.pop("bench_tr_levers", None)
        sys.modules.pop("bench_optimizers", None)
        sys.path[:] = saved_path
        os.environ.clear()
        os.environ.update(saved_environ)


def _names_read_by_trust_region() -> set[str]:
    """Global names read by the functions and methods of mjgear.optimize.trust_region."""
    names: set[str] = set()

    def visit(code: types.CodeType) -> None:
        names.update(code.co_names)
        for const in code.co_consts:
            if isinstance(const, types.CodeType):
                visit(const)

    for _, member in inspect.getmembers(tr):
        if inspect.isfunction(member) and member.__module__ == tr.__name__:
            visit(member.__code__)
        elif inspect.isclass(member) and member.__module__ == tr.__name__:
            for _, method in inspect.getmembers(member, inspect.isfunction):
                visit(method.__code__)
    return names


def test_every_lever_changes_what_the_method_reads(levers):
    read = _names_read_by_trust_region()
    task = load_problem(BENCHMARKS.parent / "data" / "problems" / "task1-2025kg-n_min.toml")
    fields = {f.name for f in dataclasses.fields(task.optimizer)}
    names = [lv.name for lv in levers.LEVERS]
    assert len(names) == len(set(names))
    assert names[0] == "baseline"
    metrics = {c.metric for c in task.metric_constraints}
    for lever in levers.LEVERS:
        for constant, value in lever.constants.items():
            assert hasattr(tr, constant), (lever.name, constant)
            assert constant in read, f"{lever.name}: no function of mjgear.optimize.trust_region reads {constant}"
            assert getattr(tr, constant) != value, f"{lever.name}: {constant} is already {value} by default"
        for field, value in lever.settings.items():
            assert field in fields, (lever.name, field)
            assert getattr(task.optimizer, field) != value, (lever.name, field)
        assert lever.surrogate in ("", "log", "trend") or lever.surrogate.startswith("noise=")
        assert set(lever.drop_constraints) <= metrics, lever.name
    # the class levers replace module globals the method looks up when it runs
    assert "Surrogate" in read and "_Models" in read
    assert "max_strain" in metrics  # what the strain-zones lever models


def test_a_lever_takes_effect_in_the_trust_region(levers, monkeypatch):
    for name in ("SHRINK", "Surrogate", "_Models"):
        monkeypatch.setattr(tr, name, getattr(tr, name))  # restored after the test
    levers.apply(next(lv for lv in levers.LEVERS if lv.name == "shrink-0.75"))
    assert tr.SHRINK == 0.75
    levers.apply(next(lv for lv in levers.LEVERS if lv.name == "log-outputs"))
    assert issubclass(tr.Surrogate, Surrogate) and tr.Surrogate is not Surrogate
    levers.apply(next(lv for lv in levers.LEVERS if lv.name == "strain-zones"))
    assert tr._Models.__name__ == "ZoneModels"


@pytest.mark.parametrize("kind", ["trend", "noise=1e-8"])
def test_the_kernel_levers_build_their_kernels(levers, kind):
    surrogate = levers._surrogate_subclass(kind)
    model = surrogate(2, seed=0, restarts=0)
    text = repr(model.gp.kernel)
    assert ("DotProduct" in text) if kind == "trend" else ("WhiteKernel(noise_level=1e-08)" in text)
    rng = np.random.default_rng(0)
    u = rng.random((8, 2))
    model.fit(u, u[:, 0] + 0.5 * u[:, 1])
    mean, _ = model.predict(u[:2])
    np.testing.assert_allclose(mean, u[:2, 0] + 0.5 * u[:2, 1], atol=1e-3)


def test_the_log_surrogate_models_the_logarithm(levers):
    """It trains on ln y and predicts exp of the mean, with the delta-method σ. On
    y = exp(2 u₀) sampled every 1/8, ln y is a straight line: between two samples the
    prediction is within 1e-3 of exp(2 u₀) (a smooth GP's interpolation error on a line)."""
    surrogate = levers._surrogate_subclass("log")
    u = np.linspace(0.0, 1.0, 9)[:, None] * np.ones((1, 2))
    y = np.exp(2.0 * u[:, 0])
    model = surrogate(2, seed=0, restarts=0).fit(u, y)
    assert model._log
    np.testing.assert_allclose(model.gp.y_train_ * model.output_scale + model.output_mean, np.log(y),
                               rtol=1e-12)
    point = np.array([[0.5625, 0.5625]])
    mean, std = model.predict(point)
    assert mean[0] == pytest.approx(math.exp(1.125), rel=1e-3)
    log_std = super(surrogate, model).predict(point)[1][0]
    assert std[0] == pytest.approx(mean[0] * log_std, rel=1e-12)
    # with a non-positive output it falls back to the plain GP
    plain = surrogate(2, seed=0, restarts=0).fit(u, y - 2.0)
    assert not plain._log
