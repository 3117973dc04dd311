"""The lever benchmark (benchmarks/bench_tr_levers.py) still changes what it says it does.

A lever sets a ``mjgear.trust_region`` constant, an ``OptimizerSettings`` field or the
trust region's surrogate class. Were one renamed, the lever would silently run the default
method and report a "no effect" that was never measured; these tests fail instead. No drop
is run.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import mjgear.trust_region as tr
from mjgear.problem import OptimizerSettings

BENCHMARKS = Path(__file__).resolve().parent.parent / "benchmarks"


@pytest.fixture(scope="module")
def levers():
    sys.path.insert(0, str(BENCHMARKS))
    try:
        spec = importlib.util.spec_from_file_location("bench_tr_levers", BENCHMARKS / "bench_tr_levers.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules["bench_tr_levers"] = module  # its dataclasses look their module up there
        spec.loader.exec_module(module)
        yield module
    finally:
        sys.modules.pop("bench_tr_levers", None)
        sys.path.remove(str(BENCHMARKS))


def test_every_lever_names_what_exists(levers):
    fields = {f.name for f in dataclasses.fields(OptimizerSettings)}
    names = [lv.name for lv in levers.LEVERS]
    assert len(names) == len(set(names))
    assert names[0] == "baseline"
    for lever in levers.LEVERS:
        for constant, value in lever.constants.items():
            assert hasattr(tr, constant), (lever.name, constant)
            assert getattr(tr, constant) != value, f"{lever.name}: {constant} is already {value} by default"
        for field, value in lever.settings.items():
            assert field in fields, (lever.name, field)
            assert getattr(OptimizerSettings(), field) != value, (lever.name, field)
        assert lever.surrogate in ("", "log", "trend") or lever.surrogate.startswith("noise=")


def test_a_lever_takes_effect_in_the_trust_region(levers, monkeypatch):
    lever = next(lv for lv in levers.LEVERS if lv.name == "shrink-0.75")
    monkeypatch.setattr(tr, "SHRINK", tr.SHRINK)  # restored after the test
    levers.apply(lever)
    assert tr.SHRINK == 0.75


def test_the_log_surrogate_models_the_logarithm(levers):
    """It trains on ln y and predicts exp of the mean, with the delta-method σ. On
    y = exp(2 u₀) sampled every 1/8, ln y is a straight line: between two samples the
    prediction is within 1e-3 of exp(2 u₀) (a smooth GP's interpolation error on a line)."""
    surrogate = levers._surrogate_subclass("log")
    u = np.linspace(0.0, 1.0, 9)[:, None] * np.ones((1, 2))
    y = np.exp(2.0 * u[:, 0])
    model = surrogate(2, seed=0, restarts=0).fit(u, y)
    assert model._log
    np.testing.assert_allclose(model.gp.y_train_ * model.gp._y_train_std + model.gp._y_train_mean, np.log(y),
                               rtol=1e-12)
    mean, std = model.predict(np.array([[0.5625, 0.5625]]))
    assert mean[0] == pytest.approx(math.exp(1.125), rel=1e-3)
    assert std[0] >= 0.0
    # with a non-positive output it falls back to the plain GP
    plain = surrogate(2, seed=0, restarts=0).fit(u, y - 2.0)
    assert not plain._log
