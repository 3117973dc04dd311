"""A non-editable install finds templates/ and data/ from any directory."""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.slow
def test_wheel_install_ships_data_and_templates(tmp_path):
    # `pip install .` (non-editable, build isolation) into a fresh venv, then import it from
    # an unrelated folder with this environment's dependencies on PYTHONPATH (.pth files are
    # not read from PYTHONPATH, so the editable mjgear of the dev venv stays hidden).
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    python = venv / "bin" / "python"
    install = subprocess.run([python, "-m", "pip", "install", "--quiet", "--no-deps", str(ROOT)],
                             capture_output=True, text=True)
    assert install.returncode == 0, install.stderr[-3000:]
    target = Path(subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                                 check=True, capture_output=True, text=True).stdout.strip())
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {**os.environ, "PYTHONPATH": sysconfig.get_paths()["purelib"]}
    script = (
        "import mjgear, mjgear.io as io; "
        "from mjgear.structure.library import get_material; "
        "print(mjgear.__file__); print(io.resource_path('data', 'materials.toml')); "
        "print(io.resource_path('data', 'decks', 'straight-leg-2700kg.toml')); "
        "print(get_material('Al7075-T6').yield_stress)"
    )
    result = subprocess.run([python, "-c", script], cwd=elsewhere, env=env, check=True, capture_output=True, text=True)
    module_file, data_file, deck_file, yield_stress = result.stdout.split()
    assert Path(module_file).is_relative_to(target)
    assert Path(data_file).is_relative_to(target) and Path(deck_file).is_relative_to(target)
    assert float(yield_stress) == 503e6
    cli = subprocess.run([python, "-m", "mjgear", "section", "--outer", "0.05", "--wall", "0.004"], cwd=elsewhere, env=env,
                         capture_output=True, text=True)
    assert cli.returncode == 0, cli.stderr
    assert "plastic modulus Z" in cli.stdout

    # the README's examples, run by the installed wheel from an unrelated folder: the reference
    # drop, a drop of the example deck (read from the wheel's own data) and a level-only
    # certification of it
    deck = Path(deck_file)
    for args, report in ((["drop", "-o", "drop"], "drop/metrics.json"),
                         (["drop", "--design", str(deck), "-o", "deck"], "deck/metrics.json"),
                         (["certify", str(deck), "--attitudes", "0:0", "-o", "cert"], "cert/certification.json")):
        run = subprocess.run([python, "-m", "mjgear", *args], cwd=elsewhere, env=env, capture_output=True, text=True)
        assert run.returncode in (0, 1), (args, run.stderr[-3000:])  # certify: 1 when a case fails
        assert (elsewhere / report).is_file(), (args, run.stdout[-2000:])
    import json

    metrics = json.loads((elsewhere / "drop" / "metrics.json").read_text())
    # the same code as the checkout's: the reference drop's 3.718 g (README) to 0.5 %, the step's reach
    assert abs(metrics["metrics"]["load_factor"] / 3.718 - 1.0) < 0.005, metrics["metrics"]["load_factor"]
