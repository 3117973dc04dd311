"""A sweep of bad input over every entry point that takes it (issue #27): each design
parameter, drop case field, model setting, optimizer setting, certification setting,
material property and every number of the example deck, given a value outside its range,
not a number, infinite, text, a boolean or a list. Every one must be refused with a
ValueError or TypeError whose message names the input; anything else (another exception, a
silent acceptance) fails. No case runs a simulation, so none can hang.

The count is asserted (at least 400 cases): a sweep that shrinks without notice proves less.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from pathlib import Path

import pytest

from mjgear.certify.certification import CertificationSettings
from mjgear.gear.deck import gear_from_dict
from mjgear.gear.design import PARAMETERS, GearDesign
from mjgear.gear.geometry import ModelSettings
from mjgear.io import read_toml, resource_path
from mjgear.optimize.problem import OptimizerSettings
from mjgear.simulation.cases import ATTITUDE_LIMIT, MAX_LIFT_RATIO, MAX_SINK_SPEED, DropCase
from mjgear.structure.materials import Material

NOT_NUMBERS = (math.nan, math.inf, -math.inf, "2.0", True, [1.0], None)
"""Values no numeric input may take."""


def _out_of(low: float, high: float, *, low_open: bool = False) -> list[float]:
    """Numbers just outside [low, high] (the bound itself where it is open)."""
    values = [high * 1.5 + 1.0 if high > 0 else high + 1.0]
    if math.isfinite(low):
        values.append(low if low_open else (low - abs(low) * 0.5 - 1e-3))
    return values


def _numeric_cases(where: str, build, name: str, low: float, high: float, *, low_open: bool = False):
    for value in (*_out_of(low, high, low_open=low_open), *NOT_NUMBERS):
        yield (f"{where}.{name}={value!r}", lambda v=value: build(name, v), name)


def _design_cases():
    def build(name, value):
        return dataclasses.replace(GearDesign(), **{name: value})

    for p in PARAMETERS:
        yield from _numeric_cases("GearDesign", build, p.name, p.low, p.high)
    for key, value in (("material", "unobtainium"), ("material", 7), ("skid_material", ""), ("attachment", "glued"),
                       ("attachment", None), ("name", 12), ("name", "a/b"), ("name", "")):
        yield (f"GearDesign.{key}={value!r}", lambda k=key, v=value: build(k, v), key)


DROP_CASE_RANGES = {
    "sink_speed": (0.0, MAX_SINK_SPEED, True), "lift_ratio": (0.0, MAX_LIFT_RATIO, False), "friction": (0.0, 2.0, False),
    "pitch": (-ATTITUDE_LIMIT, ATTITUDE_LIMIT, False), "roll": (-ATTITUDE_LIMIT, ATTITUDE_LIMIT, False),
    "forward_speed": (0.0, 40.0, False), "side_speed": (-40.0, 40.0, False), "duration": (1e-3, 10.0, False),
    "timestep": (1e-5, 1e-3, False),
}


def _drop_case_cases():
    def build(name, value):
        return DropCase(**{name: value})

    for name, (low, high, low_open) in DROP_CASE_RANGES.items():
        for value in (*_out_of(low, high, low_open=low_open), *NOT_NUMBERS):
            if value is None and name in ("duration", "timestep"):
                continue  # None is their default: "until the rebound", "from the model"
            yield (f"DropCase.{name}={value!r}", lambda n=name, v=value: build(n, v), name)
    for name, value in (("unloading", "none"), ("symmetry", "quarter"), ("ground_under", "neither"), ("unload", "no"),
                        ("plastic", 1), ("symmetry", "half-and-half"), ("unloading", None)):
        yield (f"DropCase.{name}={value!r}", lambda n=name, v=value: build(n, v), name)
    yield ("DropCase.symmetry='half' rolled", lambda: DropCase(symmetry="half", roll=0.1), "symmetry")


def _model_settings_cases():
    def build(name, value):
        return ModelSettings(**{name: value})

    for name, low, high in (("element_length", 0.01, 1.0), ("skid_element_length", 0.01, 2.0)):
        yield from _numeric_cases("ModelSettings", build, name, low, high)
    for name, low, high in (("n_curve_points", 11, 20001), ("refine_factor", 1, 8), ("subdivision", 1, 8)):
        for value in (low - 1, high + 1, low + 0.5, "4", True, math.nan, None):
            yield (f"ModelSettings.{name}={value!r}", lambda n=name, v=value: build(n, v), name)
    for name in ("friction_model", "cone", "friction_point", "solver", "plastic_zone", "moment_curvature_method"):
        yield (f"ModelSettings.{name}='bogus'", lambda n=name: build(n, "bogus"), name)


def _optimizer_cases():
    def build(name, value):
        return OptimizerSettings(**{name: value})

    for name, low, high in (("max_drops", 1, 1_000_000), ("infill_rounds", 0, 100), ("infill_per_round", 1, 100),
                            ("screening_starts", 1, 1000), ("sqp_iterations", 0, 1000), ("seed", 0, 2**32 - 1),
                            ("doe_size", 2, 10000)):
        for value in (low - 1, high + 1, 2.5, "3", True):
            yield (f"OptimizerSettings.{name}={value!r}", lambda n=name, v=value: build(n, v), name)
    for name, low, high in (("initial_radius", 1e-4, 0.5), ("feasibility_sigma", 0.0, 10.0), ("sqp_tolerance", 0.0, 1.0),
                            ("fd_step", 1e-8, 0.5)):
        for value in (*_out_of(low, high, low_open=name == "sqp_tolerance"), math.nan, "0.1", True):
            yield (f"OptimizerSettings.{name}={value!r}", lambda n=name, v=value: build(n, v), name)
    yield ("OptimizerSettings.method='simplex'", lambda: build("method", "simplex"), "method")


def _certification_cases():
    def build(name, value):
        return CertificationSettings(**{"weights": (2025.0, 2700.0), name: value})

    for name, low, high in (("limit_drop_height", 8 * 0.0254, 13 * 0.0254), ("limit_lift_ratio", 0.0, 2.0 / 3.0),
                            ("friction", 0.0, 2.0), ("limit_load_factor", 1.0, 20.0)):
        for value in (*_out_of(low, high), *NOT_NUMBERS[:-1]):
            yield (f"CertificationSettings.{name}={value!r}", lambda n=name, v=value: build(n, v), name)
    for value, needle in (((2700.0,), "weights"), ((2700.0, 2025.0), "maximum_weight"), ((0.0, 2700.0), "minimum_weight"),
                          ((math.nan, 2700.0), "minimum_weight")):
        yield (f"CertificationSettings.weights={value!r}", lambda v=value: CertificationSettings(weights=v), needle)
    for value in ((2.0,), (math.nan,)):
        yield (f"CertificationSettings.cg_positions={value!r}", lambda v=value: build("cg_positions", v), "cg_x")
    for value in (((1.0, 0.0),), ((0.0, -1.0),)):
        yield (f"CertificationSettings.attitudes={value!r}", lambda v=value: build("attitudes", v), "pitch" if
               value[0][0] else "roll")
    for value in ((("27.725", "max_strain", 0.0),), (("27.725", "max_strain"),), ("27.725",), (("nope", "max_strain", 1.0),)):
        yield (f"CertificationSettings.case_limits={value!r}", lambda v=value: build("case_limits", v), "case_limits")


AL7075 = dict(name="x", youngs_modulus=71.0e9, poisson_ratio=0.33, density=2810.0, yield_stress=503e6,
              ultimate_stress=572e6, ramberg_osgood_n=None, failure_strain=0.11)


def _material_cases():
    def build(name, value):
        return Material.ramberg_osgood(**{**AL7075, name: value})

    for name, low, high in (("youngs_modulus", 1e8, 1e13), ("yield_stress", 1e5, 1e11), ("poisson_ratio", 0.0, 0.5),
                            ("density", 0.0, 1e5), ("failure_strain", 0.0, 1.0)):
        for value in (*_out_of(low, high, low_open=name in ("density", "failure_strain")), math.nan, "1", True):
            yield (f"Material.{name}={value!r}", lambda n=name, v=value: build(n, v), name)


def _deck_leaves(data, path=()):
    """(path, value) of every number in a deck's parsed TOML."""
    if isinstance(data, dict):
        for key, value in data.items():
            yield from _deck_leaves(value, (*path, key))
    elif isinstance(data, list):
        for k, value in enumerate(data):
            yield from _deck_leaves(value, (*path, k))
    elif isinstance(data, (int, float)) and not isinstance(data, bool):
        yield path, data


def _deck_cases():
    source = read_toml(Path(resource_path("data", "decks", "straight-leg-2700kg.toml")))
    for path, _ in _deck_leaves(source):
        if path[0] == "parameters" and path[-1] in ("low", "high"):
            continue  # a parameter's search range: any numbers may bound it
        for bad in (math.nan, "no_such_name", True):
            def build(p=path, v=bad):
                data = copy.deepcopy(source)
                node = data
                for step in p[:-1]:
                    node = node[step]
                node[p[-1]] = v
                return gear_from_dict(data, source="deck.toml")

            yield (f"deck.{'.'.join(map(str, path))}={bad!r}", build, str(path[-2] if isinstance(path[-1], int) and
                                                                           len(path) > 1 else path[-1]))


CASES = [*_design_cases(), *_drop_case_cases(), *_model_settings_cases(), *_optimizer_cases(), *_certification_cases(),
         *_material_cases(), *_deck_cases()]


def test_the_sweep_has_at_least_400_cases():
    assert len(CASES) >= 400, len(CASES)


@pytest.mark.parametrize(("build", "needle"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_refused_naming_it(build, needle):
    with pytest.raises((ValueError, TypeError)) as refused:
        build()
    message = str(refused.value)
    assert message.strip() and "Traceback" not in message
    assert needle in message or needle.replace("_", " ") in message, message
