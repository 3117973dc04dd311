"""The command-line tool, called in-process through cli.main."""

from __future__ import annotations

import csv
import io
import math

import numpy as np
import pytest

from mjgear.cli import main


def test_section_command_prints_both_methods_and_writes_files(tmp_path):
    out = io.StringIO()
    status = main(["section", "--outer", "0.0762", "--wall", "0.00635", "--material", "Al7075-T6", "-o", str(tmp_path)], out=out)
    text = out.getvalue()
    assert status == 0
    assert "shape factor k = Z/S" in text and "1.3814" in text
    assert "0.2 % offset (outer fibre at Fty" in text and "first yield S·Fty" in text and "cozzone−fiber [%]" in text
    png = tmp_path / "moment_curvature.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with (tmp_path / "moment_curvature.csv").open() as handle:
        rows = [r for r in csv.reader(line for line in handle if not line.startswith("#"))]
    header, data = rows[0], np.array(rows[1:], dtype=float)
    assert header[:3] == ["curvature_1_per_m", "outer_strain", "moment_fiber_Nm"]
    # Elastic start: M = EI κ in the first samples (E I = 60.84 kN·m² for this tube).
    assert data[1, 2] / data[1, 0] == pytest.approx(71e9 * 8.5686e-7, rel=1e-3)


def test_section_command_rejects_bad_input(capsys):
    assert main(["section", "--material", "Unobtainium"], out=io.StringIO()) == 2
    assert "unknown material 'Unobtainium'" in capsys.readouterr().err
    assert main(["section", "--outer", "0.05", "--wall", "0.03"], out=io.StringIO()) == 2
    assert "wall_thickness must be in (0, 0.025] m; got 0.03." in capsys.readouterr().err


def test_template_command(tmp_path, capsys):
    import mujoco

    out = io.StringIO()
    assert main(["template", "--list"], out=out) == 0
    assert "drop" in out.getvalue() and "pushover" in out.getvalue()
    path = tmp_path / "model.xml"
    assert main(["template", "--scene", "drop", "-o", str(path)], out=io.StringIO()) == 0
    model = mujoco.MjModel.from_xml_path(str(path))
    assert model.body("fuselage").mass[0] == pytest.approx(2700.0)
    assert "compiled in" in capsys.readouterr().err


def test_template_command_with_a_design_file(tmp_path):
    import dataclasses

    from mjgear.gear.design import GearDesign

    design = dataclasses.replace(GearDesign(), mass=2025.0, name="light")
    design_path = tmp_path / "light.toml"
    design.to_toml(design_path)
    out = io.StringIO()
    assert main(["template", "--design", str(design_path)], out=out) == 0
    # the printed MJCF is the design file's gear: its name, and its 2025 kg (the default is 2700 kg)
    import mujoco

    model = mujoco.MjModel.from_xml_string(out.getvalue())
    assert model.names.split(b"\0")[0] == b"light-drop"  # MuJoCo's names start with the model name
    assert model.body("fuselage").mass[0] == pytest.approx(2025.0, rel=1e-12)


def test_curve_command(tmp_path):
    out = io.StringIO()
    assert main(["curve", "--member", "rear", "--max-deflection", "0.06", "-o", str(tmp_path)], out=out) == 0
    text = out.getvalue()
    assert "max load R_V" in text and "efficiency" in text
    assert (tmp_path / "curve_rear.png").read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "curve_rear.csv").exists()


@pytest.mark.slow
def test_verify_command(capsys):
    out = io.StringIO()
    assert main(["verify", "--case", "1"], out=out) == 0
    text = out.getvalue()
    assert "2 passed, 0 failed" in text
    header = text.splitlines()[0]
    assert "unit" in header and "N/m" in text and "Hz" in text  # the table says its units
    assert "mjgear verify: case 1 (1 of 1) ..." in capsys.readouterr().err  # what runs, while it runs


@pytest.mark.slow
def test_drop_command_writes_the_report(tmp_path):
    import json

    out = io.StringIO()
    assert main(["drop", "--mass", "2700", "-o", str(tmp_path)], out=out) == 0
    text = out.getvalue()
    assert "load factor n_LG" in text and "clearance" in text and ">= 370" in text
    assert "note:" not in text  # a level drop: the paper's limits apply, with a verdict
    # the margin of safety from the gear's pushover to failure (δ_U 303 mm, δ0 144 mm: 1.11;
    # 304–310 mm on meshes 2 and 4 times finer with the law before its review fix. It read 357 mm before issue #25, when the
    # pushover judged its hinges' strains only, and 293 mm with the elements' plastic rotation
    # lumped at their midpoint's section, 292.6–293.8 mm on the three meshes)
    margin = next(line for line in text.splitlines() if line.startswith("margin of safety"))
    assert "δ_U 303 mm (pushover)" in margin and float(margin.split()[6]) == pytest.approx(1.11, abs=0.02)
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["metrics"]["load_factor"] > 1.0 and metrics["design"]["name"] == "prototype-2700kg"
    history = np.load(tmp_path / "history.npz")
    assert history["ground_force"].shape == history["time"].shape
    for name in ("load_factor", "deflection", "dampers", "strain", "energy", "peak_load"):
        assert (tmp_path / f"{name}.png").read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "model.xml").read_text().startswith("<!--")
    # the time histories as CSV: a column per channel, its unit in the header, SI
    lines = (tmp_path / "history.csv").read_text().splitlines()
    header = next(line for line in lines if not line.startswith("#")).split(",")
    assert header[0] == "time [s]" and "ground_force_cfc60 [N]" in header and "deflection_rear_right [m]" in header
    header_row = next(i for i, line in enumerate(lines) if not line.startswith("#"))
    table = np.loadtxt(tmp_path / "history.csv", delimiter=",", comments="#", skiprows=header_row + 1)
    np.testing.assert_allclose(table[:, 0], history["time"], rtol=1e-9)  # 10 significant digits
    np.testing.assert_allclose(table[:, header.index("ground_force [N]")], history["ground_force"], rtol=1e-9, atol=1e-6)
    strains = (tmp_path / "hinge_strain.csv").read_text().splitlines()
    columns = next(line for line in strains if not line.startswith("#")).split(",")
    assert len(columns) == 1 + history["strain"].shape[1] and columns[1].startswith("fwd_L s=")


@pytest.mark.slow
def test_a_drop_whose_landing_fails_says_so_and_exits_1():
    """15 m/s, inside the accepted sink speeds: the rear tube's section just past its sleeve end
    (an element edge, 0.300 m) reaches its failure strain (11 %) at 19.5 ms, before any hinge's
    mean strain does (the forward tube's, at 28 ms), and the fuselage later goes 0.9 m below the
    ground. Once reported as a normal row with exit 0; then tabulated past the failure."""
    out = io.StringIO()
    assert main(["drop", "--sink-speed", "15", "--no-margin"], out=out) == 1
    text = out.getvalue()
    assert ("LANDING FAILED at t = 19.5 ms: the left rear cross member passes its failure strain at the element "
            "edge at arc length 0.300 m; values up to the failure (exit 1)") in text
    out = io.StringIO()
    assert main(["drop", "--no-margin"], out=out) == 0 and "LANDING FAILED" not in out.getvalue()
    assert "not computed (--no-margin)" in out.getvalue()


def test_drop_command_rejects_conflicting_options(capsys):
    assert main(["drop", "--sink-speed", "2", "--drop-height", "0.25"], out=io.StringIO()) == 2
    assert "give --sink-speed or --drop-height, not both" in capsys.readouterr().err
    assert main(["drop", "--drop-height", "0"], out=io.StringIO()) == 2
    assert "drop_height must be in (0, 11.4718] m; got 0." in capsys.readouterr().err


def test_drop_heights_cover_the_reserve_energy_drop_and_say_their_rule():
    from mjgear.cli import build_parser, _drop_case, drop_height_rule

    # 1.5 × 13 in = 19.5 in = 0.4953 m, the FAR 27.727 reserve-energy drop of a 13 in limit drop
    case = _drop_case(build_parser().parse_args(["drop", "--drop-height", "0.4953"]))
    assert case.sink_speed == pytest.approx(math.sqrt(2 * 9.80665 * 0.4953), rel=1e-12)
    assert "FAR 27.727 reserve-energy height" in drop_height_rule(0.4953)
    assert "FAR 27.725 limit-drop height" in drop_height_rule(0.2032)
    assert "outside" in drop_height_rule(0.6)


def test_a_lift_above_the_weight_is_refused_with_the_physics(capsys):
    assert main(["drop", "--lift", "1.2"], out=io.StringIO()) == 2
    err = capsys.readouterr().err
    assert "lift_ratio must be in [0, 1]; got 1.2. A rotor lift above the weight lifts the helicopter off" in err
