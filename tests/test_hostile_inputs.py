"""Input that once broke mjgear or slipped through (issue #27), each refused the same way: at
the command line exit 2, a message that names the input, and nothing written; from Python a
ValueError or TypeError that names the parameter."""

from __future__ import annotations

import re

import dataclasses
import io
import math
from pathlib import Path

import pytest

import mjgear
from mjgear._expressions import evaluate
from mjgear.cli import main
from mjgear.gear.geometry import ModelSettings, gear_geometry
from mjgear.io import resource_path
from mjgear.simulation.cases import DropCase

DESIGN = Path(resource_path("data", "designs", "prototype-2700kg.toml")).read_text(encoding="utf-8")
DECK = Path(resource_path("data", "decks", "straight-leg-2700kg.toml")).read_text(encoding="utf-8")
PROBLEM = Path(resource_path("data", "problems", "smoke-2025kg-n_min.toml")).read_text(encoding="utf-8")
VARIABLES = 'names = ["height", "fwd_diameter_2", "rear_diameter_2"]'


def _edit(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def _design(old: str, new: str) -> str:
    return _edit(DESIGN, old, new)


def _problem(old: str, new: str) -> str:
    return _edit(PROBLEM, old, new)


# (id, command, the file it reads (its text) or None, extra arguments, words the message must hold)
CLI_CASES = [
    ("unit as a list", "drop", _design('tread = { value = 2.2, unit = "m" }', 'tread = { value = 2.2, unit = ["m"] }'),
     ["--no-margin"], ["parameter 'tread'", "unit must be a string"]),
    ("name a number", "certify", _design('name = "prototype-2700kg"', "name = 123"),
     ["--weights", "2700,2700", "--attitudes", "0:0"], ["name must be a string", "123"]),
    ("name an absolute path", "certify", _design('name = "prototype-2700kg"', 'name = "/tmp/elsewhere"'),
     ["--weights", "2700,2700", "--attitudes", "0:0"], ["name must be", "usable as a file name", "/tmp/elsewhere"]),
    ("name a parent folder", "drop", _design('name = "prototype-2700kg"', 'name = ".."'), ["--no-margin"],
     ["name must be", "'..'"]),
    ("inertias no body has", "drop",
     _design('inertia_xx = { value = 1800.0, unit = "kg·m²" }', 'inertia_xx = { value = 1.0, unit = "kg·m²" }'),
     ["--no-margin"], ["inertia_yy", "at most the sum of the other two"]),
    ("unknown material", "drop", _design('material = "Al7075-T6"', 'material = "unobtainium"'), ["--no-margin"],
     ["material", "unknown material 'unobtainium'", "Al7075-T6"]),
    ("a deck in MPa read as Pa", "drop", _edit(DECK, 'stress_unit = "MPa"', 'stress_unit = "Pa"'), ["--no-margin"],
     ["youngs_modulus must be in", "MPa read as Pa"]),
    ("a deck's belly under the ground", "drop", _edit(DECK, "belly = { offset = -50.0,", "belly = { offset = 900.0,"),
     ["--no-margin"], ["puts the fuselage's belly", "under the ground"]),
    ("variables a number", "optimize", _problem(VARIABLES, "names = 5"), [], ["variables.names must be a list", "got 5"]),
    ("bounds a number", "optimize", _problem(VARIABLES, 'names = ["height"]\nbounds = 2.0'), [],
     ["variables.bounds must be a table", "got 2.0"]),
    ("bounds text", "optimize", _problem(VARIABLES, 'names = ["height"]\nbounds = "ab"'), [],
     ["variables.bounds must be a table", "'ab'"]),
    ("bounds of three", "optimize", _problem(VARIABLES, 'names = ["height"]\nbounds = { height = [0.3, 0.4, 0.5] }'),
     [], ["variables.bounds.height must be [low, high]"]),
    ("bounds of text", "optimize", _problem(VARIABLES, 'names = ["height"]\nbounds = { height = ["a", "b"] }'),
     [], ["variables.bounds.height must be a number"]),
    ("objective a number", "optimize", _problem('formulation = "n_min"\n', 'objective = 5\n'), [],
     ["objective must be a table", "5"]),
    ("objective without a metric", "optimize", _problem('formulation = "n_min"\n', "objective = {}\n"), [],
     ["objective: give its metric"]),
    ("cases not tables", "optimize", _problem("[[cases]]\nsink_speed = 2.0", "").replace(
        'start = "reference"', 'start = "reference"\ncases = [1]'), [], ["cases[0] must be a table"]),
    ("seed text", "optimize", _problem("max_drops = 12", 'max_drops = 12\nseed = "abc"'), [],
     ["seed must be an integer", "'abc'"]),
    ("seed a fraction", "optimize", _problem("max_drops = 12", "max_drops = 12\nseed = 1.5"), [],
     ["seed must be an integer", "1.5"]),
    ("seed negative", "optimize", _problem("max_drops = 12", "max_drops = 12\nseed = -1"), [], ["seed must be in", "-1"]),
    ("max drops a boolean", "optimize", _problem("max_drops = 12", "max_drops = true"), [],
     ["max_drops must be an integer", "True"]),
    ("a fixed unknown material", "optimize", _problem("mass = 2025.0", 'mass = 2025.0\nmaterial = "unobtainium"'), [],
     ["unknown material 'unobtainium'"]),
]


@pytest.mark.parametrize(("command", "text", "extra", "needles"), [c[1:] for c in CLI_CASES],
                         ids=[c[0] for c in CLI_CASES])
def test_bad_input_at_the_command_line_exits_2_naming_it_and_writes_nothing(tmp_path, capsys, command, text, extra,
                                                                           needles):
    source = tmp_path / "input.toml"
    source.write_text(text, encoding="utf-8")
    output = tmp_path / "out"
    argv = [command, str(source)] if command in ("certify", "optimize") else [command, "--design", str(source)]
    status = main([*argv, *extra, "-o", str(output)], out=io.StringIO())
    message = capsys.readouterr().err
    assert status == 2, message
    assert "Traceback" not in message and "--debug" not in message, message
    for needle in needles:
        assert needle in message, (needle, message)
    assert not output.exists() or not any(output.rglob("*")), sorted(output.rglob("*"))


OPTION_CASES = [
    ("an empty design path", ["drop", "--design", ""], ["the design: an empty path"]),
    ("an empty output path", ["drop", "-o", ""], ["-o/--output: an empty path"]),
    ("a million frames", ["animate", "--frames", "1000000"], ["--frames", "must be in [2, 2000]"]),
    ("a template onto a folder", ["template", "-o", "{tmp}"], ["is a folder; give the file to write"]),
]


@pytest.mark.parametrize(("argv", "needles"), [c[1:] for c in OPTION_CASES], ids=[c[0] for c in OPTION_CASES])
def test_bad_options_exit_2_naming_them(tmp_path, capsys, argv, needles):
    before = sorted(tmp_path.rglob("*"))
    try:
        status = main([a.replace("{tmp}", str(tmp_path)) for a in argv], out=io.StringIO())
    except SystemExit as exit_:  # argparse's own refusals
        status = exit_.code
    message = capsys.readouterr().err
    assert status == 2, message
    for needle in needles:
        assert needle in message, (needle, message)
    assert sorted(tmp_path.rglob("*")) == before  # nothing written, no temporary file left


def test_plain_si_numbers_are_taken_in_a_design_file_as_in_a_deck(tmp_path):
    """``tread = 2.1`` is 2.1 m, as a deck reads it; booleans and text are still refused."""
    path = tmp_path / "plain.toml"
    path.write_text(_design('tread = { value = 2.2, unit = "m" }', "tread = 2.1"), encoding="utf-8")
    assert mjgear.GearDesign.from_toml(path).tread == 2.1
    path.write_text(_design('tread = { value = 2.2, unit = "m" }', "tread = true"), encoding="utf-8")
    with pytest.raises(ValueError, match="parameter 'tread' must be a number in SI"):
        mjgear.GearDesign.from_toml(path)


def _deck_with_rear_axis(points, radii):
    import copy

    from mjgear.gear.deck import gear_from_dict
    from mjgear.io import read_toml

    data = copy.deepcopy(read_toml(Path(resource_path("data", "decks", "straight-leg-2700kg.toml"))))
    data["rear"]["axis"] = {"points": points, "bend_radii": radii}
    return gear_from_dict(data, source="deck.toml")


def _certify(*arguments):
    from mjgear.certify.certification import certify

    return certify(*arguments)


API_CASES = [
    ("a design as text", lambda: mjgear.drop("prototype"), TypeError, r"must be a GearDesign or a GearDeck .*; got str"),
    ("no design", lambda: mjgear.drop(None), TypeError, "got NoneType"),
    ("a design as a dict", lambda: mjgear.drop({"tread": 2.0}), TypeError, "got dict"),
    ("a case as text", lambda: mjgear.drop(mjgear.GearDesign(), "level"), TypeError, "case must be a DropCase"),
    ("settings as a dict", lambda: mjgear.drop(mjgear.GearDesign(), settings={"element_length": 0.1}), TypeError,
     "settings must be a ModelSettings"),
    ("a negative failure deflection", lambda: mjgear.drop(mjgear.GearDesign(), failure_deflection=-1.0), ValueError,
     "failure_deflection must be a positive"),
    ("a microsecond impact", lambda: DropCase(duration=1e-6), ValueError, r"duration must be in \[0.001, 10\] s"),
    ("a step of 0.1 us", lambda: DropCase(timestep=1e-7), ValueError, r"timestep must be in \[1e-05, 0.001\] s"),
    ("unload as text", lambda: DropCase(unload="no"), TypeError, "unload must be true or false"),
    ("plastic as text", lambda: DropCase(plastic="yes"), TypeError, "plastic must be true or false"),
    ("a sink speed as a boolean", lambda: DropCase(sink_speed=True), TypeError, "sink_speed must be a number"),
    ("2 mm elements", lambda: ModelSettings(element_length=0.002), ValueError, r"element_length must be in \[0.01, 1\]"),
    ("too fine a subdivision", lambda: ModelSettings(element_length=0.05, subdivision=8), ValueError,
     "element_length / subdivision"),
    ("a fractional curve", lambda: ModelSettings(n_curve_points=11.5), TypeError, "n_curve_points must be an integer"),
    ("a fractional refinement", lambda: ModelSettings(refine_factor=2.5), TypeError, "refine_factor must be an integer"),
    ("names as one string", lambda: mjgear.GearDesign().from_vector("tread", [2.0]), TypeError,
     "names must be a list of parameter names"),
    ("a design from a number", lambda: mjgear.GearDesign.from_dict(5), TypeError, "a design is a table"),
    ("legs that run through each other", lambda: gear_geometry(dataclasses.replace(
        mjgear.GearDesign(), height=0.7, fwd_x=0.2, rear_x=-0.2, fwd_inclination=-0.35, rear_inclination=0.35)),
     ValueError, "the forward and rear cross members come -80 mm apart"),
    ("a belly under the ground", lambda: gear_geometry(dataclasses.replace(mjgear.GearDesign(), belly_offset=1.0,
                                                                           height=0.25)),
     ValueError, "belly_offset = 1 m puts the fuselage's belly 0.712 m under the ground"),
    ("certify a name", lambda: _certify("prototype"), TypeError, "design must be a GearDesign or a GearDeck; got str"),
    ("certify settings as a dict", lambda: _certify(mjgear.GearDesign(), {"weights": (2025.0, 2700.0)}), TypeError,
     "settings must be a CertificationSettings"),
    ("a deck axis that crosses itself", lambda: gear_geometry(_deck_with_rear_axis(
        [[0, "height"], [900.0, "height"], [900.0, 150.0], [400.0, 150.0], [700.0, 350.0], ["tread/2", 0]], [20.0] * 4)),
     ValueError, "the rear_L axis crosses itself at outboard 900.0 mm"),
    ("a deck axis across the plane of symmetry", lambda: gear_geometry(_deck_with_rear_axis(
        [[0, "height"], [300.0, "height"], [-200.0, 250.0], ["tread/2", 0]], [20.0] * 2)),
     ValueError, "crosses the plane of symmetry"),
    ("a 60,000-term expression", lambda: evaluate("+".join(["1"] * 60000), {}, where="x"), ValueError,
     "an expression of 119,999 characters; at most 2,000"),
    ("a deeply nested expression", lambda: evaluate("-" * 1500 + "1", {}, where="x"), ValueError, "nested too deeply"),
    ("an expression that is no text", lambda: evaluate(["S"], {}, where="x"), TypeError, "must be an arithmetic"),
]


@pytest.mark.parametrize(("call", "kind", "match"), [c[1:] for c in API_CASES], ids=[c[0] for c in API_CASES])
def test_bad_input_from_python_is_refused_naming_it(call, kind, match):
    with pytest.raises(kind, match=match):
        call()


def test_a_touchdown_at_a_micrometre_per_second_under_full_lift_runs():
    """A valid input that once failed the energy balance (31 % of next to nothing): the
    mismatch is measured against at least the weight's work over 1 mm."""
    from mjgear.simulation.history import ENERGY_FLOOR_HEIGHT

    result = mjgear.drop(mjgear.GearDesign(), DropCase(sink_speed=1e-6, lift_ratio=1.0))
    assert result.metrics.energy_error < 0.01
    assert math.isclose(ENERGY_FLOOR_HEIGHT, 1e-3)


# --------------------------------------------------------------------------- run directories and archives
def _analytic_problem(tmp_path: Path, start: str = '"reference"') -> Path:
    path = tmp_path / "problem.toml"
    path.write_text(f'name = "toy"\nmodel = "analytic"\nformulation = "n_min"\nstart = {start}\n\n[variables]\n'
                    'names = ["tread", "height"]\n\n[optimizer]\nmethod = "trust-region"\nmax_drops = 12\n',
                    encoding="utf-8")
    return path


def test_an_archive_without_its_table_or_with_a_damaged_row_is_refused(tmp_path):
    """Neither starts the run over silently nor crashes on the row: an ArchiveError that says
    what is wrong and that nothing was written."""
    import sqlite3

    from mjgear.errors import ArchiveError
    from mjgear.optimize.archive import Archive

    path = tmp_path / "archive.sqlite"
    with Archive(path) as archive:
        archive.put(key="k1", model="drop", design={}, case={}, settings={}, status="ok", message="",
                    metrics={"load_factor": 3.0}, wall_time=0.1, version="x")
    connection = sqlite3.connect(path)
    connection.execute("UPDATE evaluations SET metrics = '{not json'")
    connection.commit()
    connection.close()
    with Archive(path) as archive, pytest.raises(ArchiveError, match="evaluation 1 .* cannot be read"):
        archive.get("k1")
    with Archive(path) as archive, pytest.raises(ArchiveError, match=f"^{re.escape(str(path))}: evaluation 1 "):
        list(archive)  # replaying the archive names it too
    connection = sqlite3.connect(path)
    connection.execute("DROP TABLE evaluations")
    connection.commit()
    connection.close()
    with pytest.raises(ArchiveError, match=re.escape(
            f"{path}: the archive cannot be read (it has no evaluations table); nothing was written. Restore it from a "
            "copy, or move it away to start the run afresh (its drops would be run again).")):
        Archive(path)


def test_a_run_directory_is_never_rewritten_by_another_run(tmp_path):
    """Asked again without --resume, a run directory takes only the same run and rewrites
    nothing: another --method, or a start design edited since, is refused with the files as
    they were; a resume without the problem's fingerprint is refused too (an edited problem.toml
    could not be told from the run's)."""
    from mjgear.optimize.run import prepare_run_dir

    design = tmp_path / "start.toml"
    mjgear.GearDesign().to_toml(design)
    problem_path = _analytic_problem(tmp_path, start=f'"{design}"')
    run_dir = tmp_path / "run"
    prepare_run_dir(problem_path, run_dir, resume=False)
    files = {p.name: p.read_bytes() for p in run_dir.iterdir()}
    assert prepare_run_dir(problem_path, run_dir, resume=False).optimizer.method == "trust-region"  # the same run
    with pytest.raises(ValueError, match="holds a run with --method trust-region"):
        prepare_run_dir(problem_path, run_dir, resume=False, method="sqp")
    edited = mjgear.GearDesign().to_toml().replace("value = 2.2,", "value = 2.3,")
    design.write_text(edited, encoding="utf-8")
    with pytest.raises(ValueError, match="the start design has changed since the run started"):
        prepare_run_dir(problem_path, run_dir, resume=False)
    assert {p.name: p.read_bytes() for p in run_dir.iterdir()} == files
    assert prepare_run_dir(None, run_dir, resume=True).start.tread == 2.2  # the run as it started
    (run_dir / "problem.sha256").unlink()
    with pytest.raises(ValueError, match="fingerprint problem.sha256 is missing"):
        prepare_run_dir(None, run_dir, resume=True)


def test_a_full_disk_while_storing_a_drop_says_so_and_keeps_the_archive(tmp_path):
    """SQLite rolls a failed write back itself on a full disk; the archive's own ROLLBACK then
    failed with "cannot rollback - no transaction is active", which hid the cause. Now the
    error says what could not be stored and why, and the archive keeps what it had."""
    import sqlite3

    from mjgear.errors import ArchiveError
    from mjgear.optimize.archive import Archive

    class FullDisk:
        """The archive's connection, with a disk that fills at the first INSERT."""

        def __init__(self, connection):
            self.connection = connection

        def execute(self, sql, *arguments):
            if sql.startswith("INSERT"):
                self.connection.execute("ROLLBACK")  # what SQLite does on SQLITE_FULL
                raise sqlite3.OperationalError("database or disk is full")
            return self.connection.execute(sql, *arguments)

        def __getattr__(self, name):
            return getattr(self.connection, name)

    row = dict(model="drop", design={}, case={}, settings={}, status="ok", message="", metrics={"n": 1.0},
               wall_time=0.1, version="x")
    with Archive(tmp_path / "archive.sqlite") as archive:
        archive.put(key="k1", **row)
        archive._connection = FullDisk(archive._connection)
        with pytest.raises(ArchiveError, match=r"evaluation 2 could not be stored \(database or disk is full\); the "
                                               r"archive keeps the 1 before it"):
            archive.put(key="k2", **row)
        archive._connection = archive._connection.connection
        assert len(archive) == 1 and archive.get("k1") is not None
