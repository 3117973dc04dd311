"""Every error path of the command line ends in one line that names the input, exit 2.

Bad options and unwritable outputs are refused before any simulation runs (a drop's
result was once computed and then lost to an unwritable -o). None of these runs a drop.
"""

from __future__ import annotations

import io
import re
from pathlib import Path

import pytest

from mjgear.cli import main

from unprivileged import can_drop_root, run_mjgear

REPO = Path(__file__).resolve().parents[1]
REFERENCE = REPO / "data" / "designs" / "prototype-2700kg.toml"
SMOKE = REPO / "data" / "problems" / "smoke-2025kg-n_min.toml"


def _run(argv, capsys) -> tuple[int, str]:
    """Exit status and stderr of ``mjgear argv`` (argparse's refusals included)."""
    try:
        status = main([str(a) for a in argv], out=io.StringIO())
    except SystemExit as stop:  # argparse: usage and one error line
        status = stop.code
    return status, capsys.readouterr().err


def _edited(tmp_path: Path, source: Path, old: str, new: str, name: str = "edited.toml") -> Path:
    text = source.read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


def _one_error_line(err: str, *needles: str) -> None:
    lines = [line for line in err.splitlines() if "error" in line]
    assert len(lines) == 1 and "Traceback" not in err, err
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])


def test_a_folder_given_as_an_input_file(tmp_path, capsys):
    for argv in (["drop", "--design", tmp_path], ["optimize", tmp_path, "-o", tmp_path / "run"]):
        status, err = _run(argv, capsys)
        assert status == 2
        _one_error_line(err, str(tmp_path), "Is a directory")


def test_outputs_that_cannot_be_written_are_refused_before_the_drop(tmp_path, capsys):
    a_file = tmp_path / "taken"
    a_file.write_text("x")
    status, err = _run(["drop", "-o", a_file], capsys)
    assert status == 2
    _one_error_line(err, f"-o {a_file}", "is a file, not a folder")
    status, err = _run(["animate", "-o", tmp_path], capsys)
    assert status == 2
    _one_error_line(err, f"-o {tmp_path}", "is a folder")
    status, err = _run(["drop", "-o", a_file / "below"], capsys)
    assert status == 2
    _one_error_line(err, "-o", "cannot create the folder", "Not a directory")


@pytest.mark.skipif(not can_drop_root(), reason="needs POSIX permissions (and Linux capabilities under root)")
def test_a_read_only_output_folder_is_refused(tmp_path):
    """Run in a child that permissions bind even under root (see tests/unprivileged.py)."""
    folder = tmp_path / "locked"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        done = run_mjgear(["drop", "-o", folder])
    finally:
        folder.chmod(0o700)
    assert done.returncode == 2, done.stderr
    _one_error_line(done.stderr, f"-o {folder}", "not writable")
    assert list(folder.iterdir()) == []  # and no drop ran to be lost: nothing was written


@pytest.mark.parametrize(("argv", "option", "rule"), [
    (["animate", "--frames", "0"], "--frames", "in [2, 2000]"),
    (["animate", "--frames", "-5"], "--frames", "in [2, 2000]"),
    (["animate", "--fps", "0"], "--fps", "> 0"),
    (["animate", "--fps", "nan"], "--fps", "> 0"),
    (["optimize", SMOKE, "--budget", "0"], "--budget", "≥ 1"),
    (["optimize", SMOKE, "--workers", "0"], "--workers", "≥ 1"),
    (["optimize", SMOKE, "--workers", "two"], "--workers", "an integer"),
    (["section", "--points", "2"], "--points", "≥ 3"),
])
def test_options_out_of_range_are_refused_by_the_parser(argv, option, rule, capsys):
    status, err = _run(argv, capsys)
    assert status == 2
    _one_error_line(err, option, rule)


@pytest.mark.parametrize(("old", "new", "needles"), [
    ("tread = { value = 2.2,", 'tread = { value = "2.2",', ("tread must be a number", "'2.2'")),
    ("damper_rate = { value = 12000.0,", "damper_rate = { value = true,", ("damper_rate must be a number", "True")),
])
def test_a_design_value_of_the_wrong_kind_is_refused(tmp_path, capsys, old, new, needles):
    status, err = _run(["template", "--design", _edited(tmp_path, REFERENCE, old, new)], capsys)
    assert status == 2
    _one_error_line(err, *needles)


def test_problem_files_with_wrong_values_are_refused_naming_the_key(tmp_path, capsys):
    cases = [
        (("max_drops = 12", "max_drops = 4.5"), ("max_drops must be an integer", "4.5")),
        (('method = "trust-region"', 'method = "newton"'), ("optimizer.method must be one of", "'newton'")),
        (("mass = 2025.0", 'mass = "heavy"'), ("mass must be a number", "'heavy'")),
        (('names = ["height", "fwd_diameter_2", "rear_diameter_2"]', "names = []"), ("variables.names",)),
    ]
    for (old, new), needles in cases:
        problem = _edited(tmp_path, SMOKE, old, new)
        status, err = _run(["optimize", problem, "-o", tmp_path / "run"], capsys)
        assert status == 2, (old, new)
        _one_error_line(err, *needles)
    empty = tmp_path / "empty.toml"
    empty.write_text("")
    status, err = _run(["optimize", empty, "-o", tmp_path / "run"], capsys)
    assert status == 2
    _one_error_line(err, str(empty), "no [variables] names")


def test_toml_encodings(tmp_path, capsys):
    """A UTF-8 byte-order mark is read past; bytes that are not UTF-8 are an error that
    names the file and the line."""
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + REFERENCE.read_bytes())
    assert _run(["template", "--design", bom, "-o", tmp_path / "model.xml"], capsys)[0] == 0
    latin = tmp_path / "latin.toml"
    latin.write_bytes(REFERENCE.read_bytes().replace(b'name = "prototype-2700kg"', b'name = "prototype-\xe9"', 1))
    status, err = _run(["template", "--design", latin], capsys)
    assert status == 2
    _one_error_line(err, str(latin), "not UTF-8", "0xe9")
    line = REFERENCE.read_bytes().split(b"\n").index(b'name = "prototype-2700kg"') + 1
    assert re.search(rf"line {line}\b", err)


def test_debug_shows_the_traceback(tmp_path):
    with pytest.raises(IsADirectoryError):
        main(["--debug", "drop", "--design", str(tmp_path)], out=io.StringIO())


def test_attitude_limits_are_said_in_the_options_degrees(capsys):
    status, err = _run(["drop", "--pitch", "30"], capsys)
    assert status == 2
    _one_error_line(err, "--pitch must be in [-28.6, 28.6]°; got 30")
    status, err = _run(["drop", "--roll", "-45"], capsys)
    _one_error_line(err, "--roll must be in [-28.6, 28.6]°; got -45")


def test_the_section_header_gives_the_bare_tube_then_the_sleeve(capsys):
    out = io.StringIO()
    assert main(["section", "--outer", "0.0762", "--wall", "0.004", "--sleeve", "0.002"], out=out) == 0
    assert "tube 76.20 × 4.00 mm + sleeve 2.00 mm (outside 80.20 × 6.00 mm)" in out.getvalue()
