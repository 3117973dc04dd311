"""Any TOML document either loads or is refused with the package's own error and a
message (property-based: hypothesis builds the parsed documents, as tomllib gives them).

The error types are the style guide's: ValueError for a bad value, TypeError for a value
of the wrong kind; anything else (KeyError, AttributeError, a NumPy error) is a bug that
would reach the user as a traceback.
"""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from mjgear.gear.design import PARAMETERS, GearDesign
from mjgear.optimize.problem import problem_from_dict

NAMES = [p.name for p in PARAMETERS]
UNITS = ["m", "mm", "kg", "lb", "N", "rad", "deg", "-", "N·s/m", "kg·m²", "furlong", ""]
scalars = st.one_of(st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
                    st.text(max_size=8), st.sampled_from(["reference", "paper", "pinned", "Al7075-T6", "n_min"]))
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                       st.dictionaries(st.text(max_size=6), inner, max_size=3)),
                      max_leaves=8)


def _entry(draw) -> object:
    """A parameter entry: mostly well formed, sometimes not."""
    kind = draw(st.integers(0, 5))
    if kind == 0:
        return draw(values)
    entry = {"value": draw(st.one_of(st.floats(0.0, 5000.0), scalars)), "unit": draw(st.sampled_from(UNITS))}
    if kind == 1:
        entry.pop(draw(st.sampled_from(["value", "unit"])))
    if kind == 2:
        entry[draw(st.text(max_size=5))] = draw(scalars)
    return entry


@st.composite
def design_documents(draw) -> dict:
    document = {}
    for key in ("schema_version", "name", "material", "skid_material", "attachment", "base", "notes"):
        if draw(st.booleans()):
            document[key] = draw(values)
    if draw(st.booleans()):
        names = draw(st.lists(st.sampled_from(NAMES + ["colour", ""]), max_size=6, unique=True))
        document["parameters"] = {n: _entry(draw) for n in names}
    if draw(st.integers(0, 4)) == 0:
        document[draw(st.text(max_size=6))] = draw(values)
    return document


def _loads_or_refuses(load, document) -> None:
    try:
        load(document)
    except (ValueError, TypeError) as error:
        assert str(error).strip(), document
        assert "Traceback" not in str(error)


@settings(max_examples=300)
@given(design_documents())
def test_a_design_document_loads_or_is_refused_with_a_message(document):
    _loads_or_refuses(lambda d: GearDesign.from_dict(d, source="fuzz.toml"), document)


@settings(max_examples=150)
@given(st.builds(lambda base, changes: {**base, **changes},
                 st.just({"base": "reference"}),
                 st.fixed_dictionaries({}, optional={"parameters": st.dictionaries(
                     st.sampled_from(NAMES), st.builds(dict, value=st.one_of(st.floats(), scalars),
                                                       unit=st.sampled_from(UNITS)), max_size=4)})))
def test_a_design_on_the_reference_base_loads_or_names_what_is_wrong(document):
    _loads_or_refuses(lambda d: GearDesign.from_dict(d, source="fuzz.toml"), document)


TOP = ["name", "formulation", "n_max", "start", "model", "fixed", "variables", "cases", "objective", "constraints",
       "optimizer", "settings"]


@st.composite
def problem_documents(draw) -> dict:
    document = {}
    for key in draw(st.lists(st.sampled_from(TOP + ["extra"]), max_size=7, unique=True)):
        if key == "variables":
            document[key] = draw(st.one_of(values, st.fixed_dictionaries(
                {"names": st.one_of(st.just("paper"), st.lists(st.sampled_from(NAMES[:6] + ["nope"]), max_size=3))},
                optional={"bounds": st.dictionaries(st.sampled_from(NAMES[:6]),
                                                    st.lists(st.floats(-1, 5), min_size=0, max_size=3), max_size=2)})))
        elif key == "cases":
            document[key] = draw(st.lists(st.dictionaries(st.sampled_from(["sink_speed", "roll", "lift_ratio", "x"]),
                                                          scalars, max_size=2), max_size=2))
        elif key == "constraints":
            document[key] = draw(st.lists(st.dictionaries(st.sampled_from(["metric", "expression", "min", "max"]),
                                                          st.one_of(scalars, st.sampled_from(
                                                              ["clearance", "tread * height", "tread / 0",
                                                               "tread ** 1e9"])), max_size=3), max_size=2))
        elif key == "optimizer":
            document[key] = draw(st.dictionaries(st.sampled_from(["doe_size", "infill_rounds", "fd_step", "seed"]),
                                                 scalars, max_size=2))
        elif key == "start":
            document[key] = draw(st.one_of(st.just("reference"), st.text(max_size=6),
                                           st.dictionaries(st.sampled_from(["run", "design"]), st.text(max_size=6),
                                                           max_size=1)))
        else:
            document[key] = draw(values)
    return document


@settings(max_examples=200)
@given(document=problem_documents())
def test_a_problem_document_loads_or_is_refused_with_a_message(document, tmp_path_factory):
    base = tmp_path_factory.getbasetemp()
    _loads_or_refuses(lambda d: problem_from_dict(d, source="fuzz.toml", base_dir=base), document)


def test_the_fuzzed_loaders_still_load_the_real_files():
    """The property holds trivially if everything is refused: the shipped files load."""
    from pathlib import Path

    from mjgear.optimize.problem import load_problem

    repo = Path(__file__).resolve().parents[1]
    assert math.isclose(GearDesign.from_toml(repo / "data" / "designs" / "prototype-2700kg.toml").tread, 2.2)
    for path in sorted((repo / "data" / "problems").glob("task[123]*.toml")):
        assert load_problem(path).dimension > 0
