"""Command-line interface ``mjgear``. The only module that uses argparse and print.

It parses arguments, calls the API, converts units for display and writes
results through :mod:`mjgear.io` and :mod:`mjgear.present.plots`.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TextIO

# The command line is where the environment is set. Off-screen rendering (animations) needs an
# OpenGL backend chosen before mujoco is imported: without a display, EGL (a MUJOCO_GL set by
# the user wins). From Python the user chooses (mjgear.present.render says how).
if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or sys.platform == "darwin"):
    os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from mjgear import __version__
from mjgear.structure.library import get_material, material_names
from mjgear.structure.materials import Material
from mjgear.structure.section import DEFAULT_N_POINTS, MomentCurvature, TubeSection, moment_curvature
from mjgear.errors import SimulationError
from mjgear.optimize.problem import METHODS
from mjgear.simulation.metrics import member_title
from mjgear.units import INCH, KNM_PER_NM, MICROSTRAIN_PER_STRAIN, MM_PER_M

# Outer-fibre strains at which `mjgear section` tabulates both methods [-].
_SECTION_TABLE_STRAINS = (0.004, 0.008, 0.010, 0.015, 0.020, 0.030, 0.050, 0.080)


NOTE_WIDTH = 24
"""A table's last column wider than this [characters] is a column of notes: left-aligned and
not padded, so that one long note does not push every line to its width."""


def _table(rows: list[tuple[str, ...]], out: TextIO) -> None:
    """The first column left-aligned, the others right-aligned, a notes column (the last,
    when wide) left-aligned after them; no trailing blanks."""
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    notes = len(widths) > 1 and widths[-1] > NOTE_WIDTH
    if notes:
        widths[-1] = len(rows[0][-1])

    def cell(i: int, text: str) -> str:
        return text.ljust(widths[i]) if i == 0 or (notes and i == len(widths) - 1) else text.rjust(widths[i])

    for k, row in enumerate(rows):
        out.write("  ".join(cell(i, text) for i, text in enumerate(row)).rstrip() + "\n")
        if k == 0:
            out.write("  ".join("-" * w for w in widths) + "\n")


def _cmd_section(args: argparse.Namespace, out: TextIO) -> int:
    material = get_material(args.material)
    section = _tube_section(args)
    fiber = moment_curvature(section, material, "fiber", n_points=args.points)
    cozzone = moment_curvature(section, material, "cozzone", n_points=args.points)
    _write_section_heading(section, material, out)
    _table(_section_properties(section, material, fiber), out)
    out.write("\n")
    _table(_section_moments(section, material, fiber, cozzone), out)
    if args.output is not None:
        csv_path, plot_path = _write_moment_curvature(Path(args.output), section, material, fiber, cozzone)
        out.write(f"\nwrote {csv_path}\nwrote {plot_path}\n")
    return 0


def _tube_section(args: argparse.Namespace) -> TubeSection:
    """The section ``mjgear section`` describes: by --inner or by --wall (default 0.00635 m)."""
    if args.wall is not None and args.inner is not None:
        raise ValueError("give --wall or --inner, not both.")
    if args.inner is not None:
        return TubeSection(args.outer, args.inner, args.sleeve)
    return TubeSection.from_wall(args.outer, args.wall if args.wall is not None else 0.00635, sleeve_thickness=args.sleeve)


def _write_section_heading(section: TubeSection, material: Material, out: TextIO) -> None:
    """The title line and the line saying the tube, its sleeve and its material."""
    out.write(f"mjgear {__version__} — tube section\n")
    out.write(
        # the bare tube (its own diameter and wall), then the sleeve over it
        f"tube {section.outer_diameter * MM_PER_M:.2f} × "
        f"{0.5 * (section.outer_diameter - section.inner_diameter) * MM_PER_M:.2f} mm"
        + (f" + sleeve {section.sleeve_thickness * MM_PER_M:.2f} mm (outside {section.effective_outer_diameter * MM_PER_M:.2f}"
           f" × {section.wall_thickness * MM_PER_M:.2f} mm)" if section.sleeve_thickness else "")
        + f", {material.name} ({material.basis}): E {material.youngs_modulus / 1e9:.1f} GPa, "
        f"Fty {material.yield_stress / 1e6:.0f} MPa, Ftu {material.ultimate_stress / 1e6:.0f} MPa, "
        f"n {material.ramberg_osgood_n:.1f}, failure strain {material.failure_strain * MICROSTRAIN_PER_STRAIN:.0f} µε\n\n"
    )


def _section_properties(section: TubeSection, material: Material, fiber: MomentCurvature) -> list[tuple[str, ...]]:
    """The rows of the section-property table."""
    return [
        ("property", "value", "unit"),
        ("area A", f"{section.area * 1e6:.1f}", "mm²"),
        ("second moment I", f"{section.second_moment * 1e12 / 1e4:.2f}", "10⁴ mm⁴"),
        ("polar moment J", f"{section.polar_moment * 1e12 / 1e4:.2f}", "10⁴ mm⁴"),
        ("half-section first moment Q", f"{section.first_moment_half * 1e9:.0f}", "mm³"),
        ("elastic modulus S", f"{section.elastic_section_modulus * 1e9:.0f}", "mm³"),
        ("plastic modulus Z", f"{section.plastic_section_modulus * 1e9:.0f}", "mm³"),
        ("shape factor k = Z/S", f"{section.shape_factor:.4f}", "-"),
        ("mass per length", f"{section.mass_per_length(material.density):.3f}", "kg/m"),
        ("bending stiffness EI", f"{fiber.bending_stiffness / 1e3:.2f}", "kN·m²"),
    ]


def _section_moments(section: TubeSection, material: Material, fiber: MomentCurvature,
                     cozzone: MomentCurvature) -> list[tuple[str, ...]]:
    """The rows of the moment table: both methods' characteristic moments, then their
    moments at the tabulated strains below the failure strain."""
    def diff(a: float, b: float) -> str:
        return f"{100.0 * (a / b - 1.0):+.2f}"

    moments = [
        ("moment", "fiber [kN·m]", "cozzone [kN·m]", "cozzone−fiber [%]"),
        ("first yield S·Fty (elastic limit)", f"{section.elastic_section_modulus * material.yield_stress * KNM_PER_NM:.3f}",
         "", ""),
        (f"0.2 % offset (outer fibre at Fty, {material.yield_strain * MICROSTRAIN_PER_STRAIN:,.0f} µε)",
         f"{fiber.yield_moment * KNM_PER_NM:.3f}", f"{cozzone.yield_moment * KNM_PER_NM:.3f}",
         diff(cozzone.yield_moment, fiber.yield_moment)),
        (f"ultimate (at the failure strain, {material.failure_strain * MICROSTRAIN_PER_STRAIN:,.0f} µε)",
         f"{fiber.ultimate_moment * KNM_PER_NM:.3f}", f"{cozzone.ultimate_moment * KNM_PER_NM:.3f}", diff(cozzone.ultimate_moment, fiber.ultimate_moment)),
        ("fully plastic Z·Fty", f"{section.plastic_section_modulus * material.yield_stress * KNM_PER_NM:.3f}", "", ""),
    ]
    for strain in _SECTION_TABLE_STRAINS:
        if strain < material.failure_strain:
            kappa = strain / section.outer_radius
            mf, mc = float(fiber.moment_at(kappa)), float(cozzone.moment_at(kappa))
            moments.append((f"at {strain * MICROSTRAIN_PER_STRAIN:,.0f} µε", f"{mf * KNM_PER_NM:.3f}", f"{mc * KNM_PER_NM:.3f}", diff(mc, mf)))
    return moments


def _write_moment_curvature(directory: Path, section: TubeSection, material: Material, fiber: MomentCurvature,
                            cozzone: MomentCurvature) -> tuple[Path, Path]:
    """``mjgear section -o``: the moment–curvature CSV and plot in ``directory``."""
    from mjgear import io
    from mjgear.present import plots

    directory.mkdir(parents=True, exist_ok=True)
    strain = fiber.outer_strain(fiber.curvature)
    m_c = cozzone.moment_at(fiber.curvature)
    rows = [
        (float(k), float(e), float(mf), float(mc), float(mc / mf - 1.0) if mf > 0 else 0.0)
        for k, e, mf, mc in zip(fiber.curvature, strain, fiber.moment, m_c)
    ]
    csv_path = io.write_csv(
        directory / "moment_curvature.csv",
        ("curvature_1_per_m", "outer_strain", "moment_fiber_Nm", "moment_cozzone_Nm", "relative_difference"),
        rows,
        comments=(
            f"mjgear {__version__} moment-curvature, SI units",
            f"tube outer_diameter={section.outer_diameter} m inner_diameter={section.inner_diameter} m "
            f"sleeve_thickness={section.sleeve_thickness} m material={material.name}",
        ),
    )
    plot_path = plots.plot_moment_curvature(
        [fiber, cozzone],
        directory / "moment_curvature.png",
        title=f"{section.outer_diameter * MM_PER_M:.1f} × {section.wall_thickness * MM_PER_M:.2f} mm {material.name}",
        max_outer_strain=material.failure_strain,
        first_yield_moment=section.elastic_section_modulus * material.yield_stress,
    )
    return csv_path, plot_path


def _load_design(path: str | None):
    """The reference design, a design file, or a gear deck (``kind = "gear-deck"``)."""
    from mjgear.gear.deck import load_gear
    from mjgear.gear.design import GearDesign

    return GearDesign.reference() if path is None else load_gear(path)


def _cmd_geometry(args: argparse.Namespace, out: TextIO) -> int:
    from mjgear.present.drawing import plot_geometry

    gear = _load_design(args.design)
    out.write(f"wrote {plot_geometry(gear, args.output)}\n")
    return 0


def _cmd_deck(args: argparse.Namespace, out: TextIO) -> int:
    from mjgear.gear.deck import GearDeck
    from mjgear.gear.design import GearDesign

    gear = _load_design(args.design)
    if isinstance(gear, GearDesign):  # a design's deck, made in code: written in mm and degrees
        from mjgear import io
        from mjgear.gear.deck import deck_in_units, dict_to_toml

        data = deck_in_units(GearDeck.from_design(gear).to_dict())
        text = dict_to_toml(data, notes=f"gear deck of {gear.name} (mjgear {__version__}); lengths in mm, angles "
                                        "in degrees, each to 12 significant digits")
        if args.output:
            with io.atomic_open(args.output, "w", encoding="utf-8") as handle:
                handle.write(text)
    else:  # a deck as the user wrote it, with its own units
        text = gear.to_toml(args.output, notes=f"gear deck of {gear.name} (mjgear {__version__})")
    if args.output:
        out.write(f"wrote {args.output}\n")
    else:
        out.write(text)
    return 0


def _cmd_template(args: argparse.Namespace, out: TextIO) -> int:
    import time

    from mjgear import io
    from mjgear.model.mjcf import SCENES, gear_model

    if args.list:
        for name, text in SCENES.items():
            out.write(f"{name:10s} {text}\n")
        return 0
    design = _load_design(args.design)
    start = time.perf_counter()
    generated = gear_model(design, scene=args.scene)
    generation = time.perf_counter() - start
    start = time.perf_counter()
    model = generated.compile()
    compile_time = time.perf_counter() - start
    if args.output:
        with io.atomic_open(args.output, "w", encoding="utf-8") as handle:
            handle.write(generated.xml)
        out.write(f"wrote {args.output}\n")
    else:
        out.write(generated.xml)
    sys.stderr.write(
        f"{design.name}, scene {args.scene}: {model.nbody} bodies, {model.njnt} joints, {model.nv} dofs, "
        f"{generated.hinges.n_hinges} plastic hinges, time step {generated.timestep * 1e6:.1f} µs; "
        f"generated in {generation * 1e3:.0f} ms, compiled in {compile_time * 1e3:.0f} ms\n"
    )
    return 0


def _cmd_curve(args: argparse.Namespace, out: TextIO) -> int:
    from mjgear import io
    from mjgear.present import plots
    from mjgear.analyses.pushover import pushover

    design = _load_design(args.design)
    what = CURVE_MEMBER_TITLES[args.member]
    _stage("curve", f"pushover of {what} to {args.max_deflection * MM_PER_M:.0f} mm and back (a few seconds) ...")
    curve = pushover(design, args.max_deflection, member=args.member, friction=args.friction)
    failure = ("not reached", "", f"no tube at its failure strain by {args.max_deflection * MM_PER_M:.0f} mm") \
        if not np.isfinite(curve.failure_deflection) else (f"{curve.failure_deflection * 1e3:.1f}", "mm",
                                                           "first hinge or element edge at the failure strain")
    rows = [
        ("quantity", "value", "unit", "note"),
        ("max load R_V", f"{curve.max_force / 1e3:.2f}", "kN", "loading branch"),
        ("yield δ_Y", f"{curve.yield_deflection * 1e3:.1f}", "mm",
         "first hinge or edge at the 0.2 % offset strain (outer fibre at Fty); the curve bends earlier, at first "
         "yield S·Fty"),
        ("failure δ_U", *failure),
        ("residual δ_res", f"{curve.residual_deflection * 1e3:.1f}", "mm", "at zero load after unloading"),
        ("efficiency η", f"{curve.efficiency:.3f}", "-", "∫F dδ / (F_max δ_max), loading branch"),
        ("max strain", f"{curve.max_strain.max() * 1e6:,.0f}", "µε", "hinges and element edges"),
        ("wall time", f"{curve.wall_time:.1f}", "s", ""),
    ]
    out.write(f"mjgear {__version__} — pushover of {what} ({design.name}, friction {args.friction})\n")
    _table(rows, out)
    if args.output:
        directory = Path(args.output)
        csv_path = io.write_csv(
            directory / f"curve_{args.member}.csv",
            ("deflection_m", "force_N", "horizontal_m", "max_strain", "loading"),
            [(float(a), float(b), float(c), float(e), int(g)) for a, b, c, e, g in zip(
                curve.displacement, curve.force, curve.horizontal_displacement, curve.max_strain, curve.loading)],
            comments=(f"mjgear {__version__} pushover, member {args.member}, design {design.name}, SI units",),
        )
        plot_path = plots.plot_static_curve(curve, directory / f"curve_{args.member}.png",
                                            title=f"{design.name}: {what} (η = {curve.efficiency:.2f})")
        out.write(f"\nwrote {csv_path}\nwrote {plot_path}\n")
    return 0


CURVE_MEMBER_TITLES = {"forward": "the forward cross member (half, on its supports)",
                       "rear": "the rear cross member (half, on its supports)", "gear": "the whole gear"}
"""``mjgear curve --member`` in words."""

# the paper's constraint set (docs/design.md §7) shown next to the drop metrics
PAPER_LIMITS = {"clearance": (">=", 0.370), "delta_deflection": ("<=", 0.025), "max_strain": ("<=", 0.022)}


OPTION_OF_PARAMETER = {
    "sink_speed": "--sink-speed", "drop_height": "--drop-height", "lift_ratio": "--lift", "friction": "--friction",
    "forward_speed": "--forward-speed", "limit_drop_height": "--drop-height", "minimum_weight": "--weights",
    "maximum_weight": "--weights", "cg_x": "--cg", "limit_load_factor": "--limit-load-factor", "pitch": "--attitudes",
    "roll": "--attitudes",
}
"""The option that sets each parameter whose range check speaks of the parameter."""


class _OptionNames:
    """Re-raise a range error of a parameter with the option that gave it in front."""

    def __enter__(self) -> None:
        return None

    def __exit__(self, kind, error, traceback) -> bool:
        if isinstance(error, ValueError):
            name = str(error).split(" ", 1)[0]
            if name in OPTION_OF_PARAMETER:
                raise ValueError(f"{OPTION_OF_PARAMETER[name]}: {error}") from error
        return False


def _drop_case(args: argparse.Namespace):
    from mjgear.simulation.cases import ATTITUDE_LIMIT, DropCase

    if args.sink_speed is not None and args.drop_height is not None:
        raise ValueError("give --sink-speed or --drop-height, not both.")
    limit = math.degrees(ATTITUDE_LIMIT)  # DropCase's limit in radians, said in the option's degrees
    for option, value in (("--pitch", args.pitch), ("--roll", args.roll)):
        if not abs(value) <= limit:
            raise ValueError(f"{option} must be in [{-limit:.1f}, {limit:.1f}]°; got {value:g}.")
    common = dict(friction=args.friction, pitch=np.radians(args.pitch), roll=np.radians(args.roll),
                  forward_speed=args.forward_speed, lift_ratio=args.lift)
    with _OptionNames():
        if args.drop_height is not None:
            return DropCase.from_drop_height(args.drop_height, **common)
        return DropCase(sink_speed=2.0 if args.sink_speed is None else args.sink_speed, **common)


def drop_height_rule(drop_height: float) -> str:
    """Which FAR 27 drop a height is [m]: a limit drop (27.725, 8–13 in), a reserve-energy
    drop (27.727, 1.5 × that) or neither."""
    from mjgear.simulation.cases import LIMIT_DROP_HEIGHTS

    low, high = LIMIT_DROP_HEIGHTS
    inches = drop_height / INCH
    limit = low - 1e-9 <= drop_height <= high + 1e-9
    reserve = 1.5 * low - 1e-9 <= drop_height <= 1.5 * high + 1e-9
    if limit and reserve:
        return (f"{inches:.1f} in: a FAR 27.725 limit-drop height (8–13 in), and the 27.727 reserve-energy height "
                f"of a {inches / 1.5:.1f} in limit drop")
    if limit:
        return f"{inches:.1f} in: a FAR 27.725 limit-drop height (8–13 in)"
    if reserve:
        return f"{inches:.1f} in: a FAR 27.727 reserve-energy height (1.5 × 8–13 in = 12–19.5 in)"
    return f"{inches:.1f} in: outside the FAR 27.725 (8–13 in) and 27.727 (12–19.5 in) heights"


def _design_with_mass(args: argparse.Namespace):
    import dataclasses

    design = _load_design(args.design)
    return design if args.mass is None else dataclasses.replace(design, mass=args.mass)


def _cmd_drop(args: argparse.Namespace, out: TextIO) -> int:
    from mjgear.simulation.drop import drop

    design = _design_with_mass(args)
    case = _drop_case(args)
    level = case.paper_limits_apply
    notes = _drop_notes(case, level)
    failure_deflection, margin_note = _drop_failure_deflection(args, design, case)
    result = drop(design, case, failure_deflection=failure_deflection)
    m = result.metrics
    rows = _drop_rows(design, result, level, failure_deflection, margin_note)
    _write_drop_heading(args, design, case, out)
    for note in notes:
        out.write(f"note: {note}\n")
    if m.failed:
        from mjgear.simulation.metrics import failure_headline

        out.write(f"{failure_headline(m)} (exit 1).\n")
    _table(rows, out)
    study = _check_mesh(design, case, result, out) if args.check_mesh else None
    if args.output:
        from mjgear.present.report import save_report

        written = save_report(result, args.output, convergence=study)
        out.write("\n" + "\n".join(f"wrote {p}" for p in written) + "\n")
    return 1 if m.failed else 0


def _drop_notes(case, level: bool) -> list[str]:
    """The notes ``mjgear drop`` prints above its table: a lift of the whole weight, an attitude."""
    notes = []
    if case.lift_ratio >= 1.0:
        notes.append("lift = W: the rotor carries the whole weight, so the gear absorbs only the kinetic energy "
                     "and the helicopter does not come back down after the rebound (FAR 27.727's largest lift).")
    if not level:
        notes.append("the paper's limits (clearance, Δδ, strain) are for its level, symmetric drop: here they are "
                     "shown for reference, without a verdict (mjgear certify applies each rule's own).")
    return notes


def _drop_failure_deflection(args: argparse.Namespace, design, case) -> tuple[float, str]:
    """The gear's failure deflection for the margin of safety (NaN with --no-margin), and the
    note the margin's row shows instead of it ("" when there is none)."""
    from mjgear.analyses.pushover import gear_failure_deflection

    if args.no_margin:
        return math.nan, "not computed (--no-margin): it needs a pushover of the gear to failure, about 4 s"
    _stage("drop", "pushover of the gear to its failure strain, for the margin of safety (about 4 s) ...")
    failure_deflection = gear_failure_deflection(design, friction=case.friction)
    margin_note = "" if np.isfinite(failure_deflection) else (
        f"no tube reaches its failure strain before the attachments come down by the gear's height "
        f"({design.height * MM_PER_M:.0f} mm): the margin is unbounded by failure")
    return failure_deflection, margin_note


def _drop_rows(design, result, level: bool, failure_deflection: float, margin_note: str) -> list[tuple[str, ...]]:
    """The rows of ``mjgear drop``'s table: each metric, with the paper's limit on a level
    drop (else a note)."""
    m = result.metrics

    def mm(x: float) -> str:
        return "n/a" if not np.isfinite(x) else f"{x * 1e3:.1f}"

    def check(name: str, value: float) -> str:
        if name not in PAPER_LIMITS:
            return ""
        sense, limit = PAPER_LIMITS[name]
        shown = f"{sense} {limit * (1e3 if name != 'max_strain' else 1e6):g}"
        if not level:
            return f"({shown}, level drop)"
        ok = value >= limit if sense == ">=" else value <= limit
        return f"{shown} {'ok' if ok else 'VIOLATED'}"

    def corners(kind: str) -> str:
        left, right = (getattr(m, f"{kind}_{side}") for side in ("left", "right"))
        if not (np.isfinite(left) or np.isfinite(right)):
            return "none after a failed landing" if m.failed and kind.startswith("residual") else ""
        return "" if abs(left - right) < 1e-6 else f"left {mm(left)}, right {mm(right)}"

    margin = f"{m.margin_of_safety:.2f}" if np.isfinite(m.margin_of_safety) else "n/a"
    return [
        ("metric", "value", "unit", "paper limit" if level else "note"),
        ("load factor n_LG", f"{m.load_factor:.3f}", "g", ""),
        ("ground load factor", f"{m.ground_load_factor:.3f}", "g", ""),
        ("peak ground reaction (CFC 60)", f"{m.peak_ground_force / 1e3:.1f}", "kN", ""),
        ("gear compression forward", mm(m.deflection_fwd), "mm", corners("deflection_fwd")),
        ("gear compression rear", mm(m.deflection_rear), "mm", corners("deflection_rear")),
        ("compression difference Δδ", mm(m.delta_deflection), "mm", check("delta_deflection", m.delta_deflection)),
        ("clearance", mm(m.clearance), "mm", check("clearance", m.clearance)),
        ("residual deflection forward", mm(m.residual_deflection_fwd), "mm", corners("residual_deflection_fwd")),
        ("residual deflection rear", mm(m.residual_deflection_rear), "mm", corners("residual_deflection_rear")),
        ("max strain", f"≥ {m.max_strain * 1e6:,.0f}" if m.failed_at_failure_strain else f"{m.max_strain * 1e6:,.0f}", "µε",
         "the failure strain: a failure, not a reading" if m.failed_at_failure_strain else check("max_strain", m.max_strain)),
        ("  where", f"{member_title(m.governing_member)} ({m.governing_member})", "",
         f"arc length {m.max_strain_arc_length * MM_PER_M:.0f} mm"
         + (" from the centre" if m.governing_member.startswith(("fwd", "rear")) else "")),
        ("strain average", f"{m.strain_average * 1e6:,.0f}", "µε", ""),
        ("strain variation", f"{m.strain_variation * 1e6:,.0f}", "µε", ""),
        ("efficiency", f"{m.efficiency:.3f}", "-", ""),
        ("margin of safety δ_U/δ0 − 1", margin, "-",
         margin_note or f"δ_U {failure_deflection * MM_PER_M:.0f} mm (pushover)"),
        ("max damper force", f"{m.max_damper_force / 1e3:.2f}", "kN", "")
        if getattr(design, "has_dampers", True) else ("max damper force", "n/a", "kN", "the gear has no dampers"),
        ("peak skid penetration", f"{m.peak_penetration * 1e3:.2f}", "mm", ""),
        ("energy error", f"{100 * m.energy_error:.2f}", "%", ""),
        ("wall time", f"{result.history.wall_time:.1f}", "s", f"{result.history.n_steps} steps"),
    ] + _registered_rows(m)


def _registered_rows(m) -> list[tuple[str, ...]]:
    """A row for each metric registered with mjgear.simulation.metrics.register_metric (SI)."""
    from mjgear.simulation.metrics import registered_metrics

    units = {d.name: d.unit for d in registered_metrics()}
    return [(name, f"{value:.6g}", units.get(name, "-"), "registered") for name, value in m.derived.items()]


def _write_drop_heading(args: argparse.Namespace, design, case, out: TextIO) -> None:
    """The title line of ``mjgear drop``: the design, its mass and the drop case."""
    height = f" (drop height {args.drop_height:g} m = {drop_height_rule(args.drop_height)})" if args.drop_height else ""
    out.write(
        f"mjgear {__version__} — drop of {design.name}: {design.mass:.0f} kg, sink {case.sink_speed:.3f} m/s{height}, "
        f"lift {case.lift_ratio:.3f} W, friction {case.friction}, pitch {args.pitch}°, roll {args.roll}°\n"
    )


MESH_STUDY_UNITS = {"load_factor": (1.0, "g", ".4f"), "max_strain": (1e6, "µε", ",.0f"),
                    "strain_variation": (1e6, "µε", ",.0f")}


def _check_mesh(design, case, result, out: TextIO, *, settings=None):
    """``--check-mesh``: the mesh study of the drop just run (``result``), as a table."""
    from mjgear.simulation.convergence import convergence

    _stage("mesh", "study: the drop on meshes 2 and 4 times finer, and at half the step ...")
    study = convergence(design, case, coarse=result, settings=settings,
                        progress=lambda done, total, what: _stage("mesh", f"study {done}/{total}: {what}")
                        if done < total else None)
    h = [f"{1e3 * x:.0f} mm" if x >= 0.01 else f"{1e3 * x:.1f} mm" for x in study.element_lengths]
    rows = [("metric", f"h = {h[0]}", h[1], h[2], "order p", "converged", "error at h", "GCI", "half step", "unit")]
    for name, m in study.metrics.items():
        scale, unit, fmt = MESH_STUDY_UNITS.get(name, (1e3, "mm", ".2f"))

        def show(x: float, fmt: str = fmt, scale: float = scale) -> str:
            return "n/a" if not np.isfinite(x) else format(scale * x, fmt)

        order = f"{m.observed_order:.2f}" if m.behaviour == "monotone" else m.behaviour
        rows.append((name, show(m.values[0]), show(m.values[1]), show(m.values[2]), order, show(m.extrapolated),
                     f"{100 * m.relative_coarse_error:+.2f} %", f"{100 * m.relative_gci:.2f} %",
                     f"{100 * m.step_error / abs(m.values[0]):+.2f} %" if m.values[0] else "n/a", unit))
    out.write(f"\nmesh study (grid convergence index, Roache; ASME V&V 20), wall "
              f"{' / '.join(f'{t:.1f}' for t in study.wall_times)} s:\n")
    _table(rows, out)
    out.write("converged: Richardson's extrapolation where the order is monotone, else the finest mesh; error at h: "
              "the default mesh against it; GCI: its uncertainty band (F_s 1.25 with an order, 3 without).\n")
    return study


def _floats(text: str, option: str, count: int | None = None) -> tuple[float, ...]:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise ValueError(f"{option} takes comma-separated numbers; got {text!r}.") from None
    if count is not None and len(values) != count:
        raise ValueError(f"{option} takes {count} comma-separated numbers; got {text!r}.")
    return values


def _case_limit(text: str) -> tuple[str, str, float]:
    """``--limit RULE:METRIC=VALUE`` (SI) as a certification case limit."""
    rule, colon, rest = text.partition(":")
    metric, equals, value = rest.partition("=")
    if not (colon and equals and rule and metric):
        raise ValueError(f"--limit takes RULE:METRIC=VALUE (SI), e.g. 27.725:residual_deflection=0.05; got {text!r}.")
    try:
        upper = float(value)
    except ValueError:
        raise ValueError(f"--limit {text}: the limit must be a number in SI units (m, -); got {value!r}.") from None
    return rule.strip(), metric.strip(), upper


def _cmd_certify(args: argparse.Namespace, out: TextIO) -> int:
    from mjgear.simulation.cases import ATTITUDE_LIMIT
    from mjgear.certify.certification import CertificationSettings, certify, planned_drops, rule_label
    from mjgear.present.certification_report import COLUMNS, table_rows, write_certification

    design = _load_design(args.design)
    options = {}
    if args.weights is not None:
        options["weights"] = _floats(args.weights, "--weights", 2)
    if args.cg is not None:
        options["cg_positions"] = _floats(args.cg, "--cg")
    if args.drop_height is not None:
        options["limit_drop_height"] = args.drop_height
    if args.attitudes is not None:
        pairs = []
        for item in args.attitudes.split(","):
            pitch, _, roll = item.partition(":")
            try:
                pairs.append((math.radians(float(pitch)), math.radians(float(roll or 0.0))))
            except ValueError:
                raise ValueError(f"--attitudes takes PITCH:ROLL pairs in degrees, comma-separated; got {item!r}.") from None
        limit = math.degrees(ATTITUDE_LIMIT)
        for pitch, roll in pairs:
            if max(abs(pitch), abs(roll)) > ATTITUDE_LIMIT:
                raise ValueError(f"--attitudes: pitch and roll must be in [{-limit:.1f}, {limit:.1f}]°; got "
                                 f"{math.degrees(pitch):g}:{math.degrees(roll):g}.")
        options["attitudes"] = tuple(pairs)
    if args.limit:
        options["case_limits"] = tuple(_case_limit(text) for text in args.limit)
    with _OptionNames():
        settings = CertificationSettings.for_design(design, limit_load_factor=args.limit_load_factor,
                                                    paper_limits=args.paper_limits, **options)
    output = Path(args.output) if args.output else Path("out") / "certify" / design.name
    _stage("certify", f"{planned_drops(settings)} drops and a pushover, about {planned_drops(settings) * 1.5:.0f} s ...")
    certification = certify(design, settings, progress=_Progress("certify", unit="drops"))
    failing = [o for o in certification.outcomes if not o.passed]
    out.write(f"mjgear {__version__} — certification of {design.name}: "
              f"{'COMPLIANT' if certification.passed else 'NOT COMPLIANT'}, {len(certification.outcomes) - len(failing)} "
              f"of {len(certification.outcomes)} cases pass ({certification.wall_time:.0f} s)\n")
    _table([COLUMNS[:-1] + ("verdict",), *[row for row in table_rows(certification)]], out)
    from mjgear.present.certification_report import governing_title

    for key, outcome in certification.governing().items():
        out.write(f"governing {governing_title(key)}: {outcome.spec.title}, {outcome.spec.mass:.0f} kg "
                  f"({rule_label(outcome.spec.rule)})\n")
    written = write_certification(certification, output)
    converged = True
    if args.check_mesh:
        written += _check_certification_mesh(certification, output, out)
        converged = json.loads((output / "mesh_study.json").read_text(encoding="utf-8"))["holds_on_all_meshes"]
    out.write("\n" + "\n".join(f"wrote {p}" for p in written) + "\n")
    return 0 if certification.passed and converged else 1


def _check_certification_mesh(certification, output: Path, out: TextIO) -> list[Path]:
    """``certify --check-mesh``: each governing case on three meshes, each limit's verdict on
    each (:mod:`mjgear.certify.mesh_check`); ``mesh_study.json`` and a plot per case."""
    from mjgear import io
    from mjgear.present import plots
    from mjgear.certify.mesh_check import certification_mesh_check, check_key, governing_cases

    _stage("mesh", f"study: {len(governing_cases(certification))} governing cases on meshes 2 and 4 times finer "
                   "and at half the step ...")
    checks = certification_mesh_check(certification, progress=lambda what: _stage("mesh", what))
    written = []
    out.write("\nmesh check of the governing cases (default mesh / 2× / 4× finer):\n")
    for c in checks:
        spec = c.outcome.spec
        out.write(f"  {spec.title}, {spec.mass:.0f} kg (governs {', '.join(c.governs)}):\n")
        for check in c.outcome.checks:
            key = check_key(check)
            factor, unit = (MM_PER_M, "mm") if check.unit == "m" else (1.0, "")
            shown = " / ".join("n/a" if not np.isfinite(v) else f"{factor * v:.3g}" for v in c.values[key])
            verdict = "holds on all three" if all(c.verdicts[key]) else (
                "BROKEN on " + ", ".join(m for m, ok in zip(("the default mesh", "2× finer", "4× finer"), c.verdicts[key])
                                         if not ok))
            out.write(f"    {key} {check.sense} {factor * check.limit:g}{(' ' + unit) if unit else ''}: {shown}"
                      f"{(' ' + unit) if unit else ''} — {verdict}\n")
        written.append(plots.plot_convergence(c.study, output / f"convergence-{spec.key}.png",
                                              title=f"mesh convergence: {spec.title}, {spec.mass:.0f} kg"))
    held = all(c.holds for c in checks)
    out.write(f"  {'every governing verdict holds on all three meshes' if held else 'a verdict changes under refinement: it is not converged'}\n")
    written.append(output / "mesh_study.json")
    io.write_json(written[-1], {"cases": [c.to_dict() for c in checks], "holds_on_all_meshes": held})
    return written


def _add_drop_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--design", default=None, help="design TOML or gear deck (default: the reference prototype)")
    parser.add_argument("--mass", type=float, default=None, help="drop mass [kg] (default: the design's)")
    parser.add_argument("--sink-speed", type=float, default=None, help="sink speed at contact [m/s] (default 2)")
    parser.add_argument("--drop-height", type=float, default=None,
                        help="free drop height [m] (FAR 27.725 limit: 0.2032–0.3302; 27.727 reserve: 1.5 × that)")
    parser.add_argument("--lift", type=float, default=2.0 / 3.0, help="rotor lift / weight, 0–1 (default 2/3)")
    parser.add_argument("--friction", type=float, default=0.35, help="skid–ground friction (default 0.35)")
    parser.add_argument("--pitch", type=float, default=0.0, help="pitch attitude, nose up [deg]")
    parser.add_argument("--roll", type=float, default=0.0, help="roll attitude [deg]")
    parser.add_argument("--forward-speed", type=float, default=0.0, help="forward speed [m/s]")


def _cmd_animate(args: argparse.Namespace, out: TextIO) -> int:
    import time

    from mjgear.present.animation import animate
    from mjgear.simulation.drop import drop

    start = time.perf_counter()
    design = _design_with_mass(args)
    _stage("animate", "drop ...")
    result = drop(design, _drop_case(args))
    info = animate(result, args.output, n_frames=args.frames, fps=args.fps, renderer=args.renderer,
                   progress=_Progress("animate"))
    out.write(
        f"wrote {info.path}: {info.n_frames} frames, rendered by {info.renderer}; drop {result.history.wall_time:.1f} s, "
        f"animation {info.wall_time:.1f} s, total {time.perf_counter() - start:.1f} s\n"
    )
    return 0


def has_display() -> bool:
    """Whether an interactive window can be opened (X11/Wayland, or macOS)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or sys.platform == "darwin")


def _cmd_view(args: argparse.Namespace, out: TextIO) -> int:
    from mjgear.model.mjcf import gear_model
    from mjgear.present.render import view_drop

    if not has_display():
        sys.stderr.write(
            "mjgear view: no display (DISPLAY and WAYLAND_DISPLAY are unset): the interactive viewer needs one. "
            "Use 'mjgear animate -o drop.gif' for an off-screen animation.\n"
        )
        return 1
    design = _design_with_mass(args)
    case = _drop_case(args)
    view_drop(design, case, gear_model(design, friction=case.friction))
    return 0


DISPLAY_UNITS = {"m": (MM_PER_M, "mm"), "N": (1e-3, "kN"), "N/m": (1e-3, "kN/m")}
"""SI unit → (factor, unit) shown at the command line (the files keep SI)."""


def _cmd_verify(args: argparse.Namespace, out: TextIO) -> int:
    from mjgear.analyses.verification import run_verification

    cases = tuple(args.case) if args.case else ("1", "2", "3")
    rows = []
    for i, case in enumerate(cases, 1):
        _stage("verify", f"case {case} ({i} of {len(cases)}) ...")
        rows += run_verification((case,))
    table = [("case", "quantity", "mjgear", "reference", "unit", "error", "tolerance", "pass")]
    for r in rows:
        scale, unit = DISPLAY_UNITS.get(r.unit, (1.0, r.unit or "-"))
        table.append((r.case, r.quantity, f"{r.value * scale:.6g}", f"{r.reference * scale:.6g}", unit,
                      f"{100 * r.error:+.3f} %", f"{100 * r.tolerance:.1f} %", "pass" if r.passed else "FAIL"))
    _table(table, out)
    failed = sum(not r.passed for r in rows)
    out.write(f"\n{len(rows) - failed} passed, {failed} failed\n")
    return 0 if failed == 0 else 1


def _cmd_optimize(args: argparse.Namespace, out: TextIO) -> int:
    from mjgear.present import plots
    import warnings

    from mjgear.errors import BudgetWarning
    from mjgear.optimize.run import optimize, prepare_run_dir, run_budget, save_result, short_budget_plan, writable

    if args.resume is None and args.problem is None:
        raise ValueError("give a problem file, or --resume DIR.")
    run_dir = Path(args.resume or args.output or Path("out") / "optimize" / Path(args.problem).stem)
    problem = prepare_run_dir(args.problem, run_dir, resume=args.resume is not None, method=args.method)
    budget, budget_note = run_budget(run_dir, args.budget,
                                     continuing=args.resume is not None or (run_dir / "archive.sqlite").is_file())
    executor, client = None, None
    if args.scheduler:
        try:
            from distributed import Client
        except ImportError as error:
            raise ValueError("--scheduler needs dask and distributed: pip install 'mjgear[dask]'.") from error
        client = Client(args.scheduler)
        executor = client.get_executor()
    out.write(
        f"mjgear {__version__} — optimize {problem.name}: minimize {problem.objective} over {problem.dimension} "
        f"variables, {len(problem.cases)} drop case(s), method {problem.optimizer.method}, constraints: "
        f"{', '.join(_constraint_label(c) for c in problem.constraints)}\n"
        f"run directory {run_dir}" + (" (resumed)" if args.resume else "") + "\n"
    )
    if budget_note:
        out.write(budget_note + "\n")
    plan = short_budget_plan(problem, budget) if budget is not None else ""
    if plan:
        out.write(f"warning: {plan}\n")
    out.flush()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", BudgetWarning)  # written above
            result = optimize(problem, run_dir=run_dir, workers=args.workers, executor=executor, budget=budget,
                              progress=True)
    except KeyboardInterrupt:
        sys.stderr.write(f"\ninterrupted; every finished drop is in {run_dir / 'archive.sqlite'}: "
                         f"continue with  mjgear optimize --resume {run_dir}\n")
        return 130
    finally:
        if client is not None:
            client.close()
    _optimization_summary(result, problem, out)
    if not writable(run_dir):
        out.write(f"\n{run_dir} is read-only: the run was re-read from its archive; nothing was written.\n")
        return 0
    written = save_result(result, problem, run_dir)
    written += plots.plot_optimization(result, problem, run_dir)
    if args.check_mesh:
        written += _check_best_design_mesh(problem, run_dir, out)
    out.write("\n" + "\n".join(f"wrote {p}" for p in written) + "\n")
    return 0


def _refined_summary(refined, problem, out: TextIO) -> None:
    """The recommended design on a mesh twice as fine: met, or which constraints it breaks there
    and by how much (values in display units)."""
    from mjgear.optimize.evaluation import FEASIBILITY_TOLERANCE
    from mjgear.units import display_unit

    e = refined.evaluation
    head = "\non a mesh twice as fine (every element split in two; --check-mesh for a mesh study): "
    if not e.ok:
        out.write(head + f"the drop failed ({e.message})\n")
        return
    broken = []
    for c, margin in zip(problem.metric_constraints + problem.geometry_constraints, e.margins):
        if margin >= -FEASIBILITY_TOLERANCE:
            continue
        if c.metric:
            value = e.metric(c.metric, "max" if math.isfinite(c.upper) else "min")
            limit = c.lower if math.isfinite(c.lower) else c.upper
            factor, unit = display_unit(c.metric)
            broken.append(f"{c.metric} {value * factor:,.4g} {unit} against {limit * factor:,.4g} {unit}")
        else:
            broken.append(c.label)
    out.write(head + ("every constraint met\n" if not broken else
                      "NOT feasible: " + "; ".join(broken) + " (the default mesh under-reads this design)\n"))


def _check_best_design_mesh(problem, run_dir: Path, out: TextIO) -> list[Path]:
    """``optimize --check-mesh``: the mesh study of ``best_design.toml`` in each of the
    problem's cases, and whether each metric constraint holds on all three meshes."""
    from mjgear import io
    from mjgear.present import plots
    from mjgear.simulation.drop import drop

    design = _load_design(str(run_dir / "best_design.toml"))
    written, studies = [], []
    for k, case in enumerate(problem.cases):
        out.write(f"\nbest design, case {k + 1} of {len(problem.cases)}:")
        study = _check_mesh(design, case, drop(design, case, settings=problem.settings), out,
                            settings=problem.settings)
        for constraint in problem.constraints:
            if constraint.metric in study.metrics:
                values = study.metrics[constraint.metric].values
                held = [constraint.margin(v) >= 0.0 for v in values]
                out.write(f"  {_constraint_label(constraint)}: {'holds' if all(held) else 'BROKEN'} on the three meshes "
                          f"({', '.join('holds' if h else 'broken' for h in held)})\n")
        studies.append(study.to_dict())
        suffix = "" if len(problem.cases) == 1 else f"-case{k + 1}"
        written.append(plots.plot_convergence(study, run_dir / f"convergence{suffix}.png",
                                              title=f"mesh convergence: {design.name}"))
    written.append(run_dir / "mesh_study.json")
    io.write_json(written[-1], {"design": "best_design.toml", "cases": studies})
    return written


def _display(name: str, value: float) -> tuple[str, str]:
    """A design parameter or metric in engineering units: (text, unit)."""
    from mjgear.gear.design import PARAMETER_TABLE

    if not np.isfinite(value):
        return "n/a", ""
    if name in ("max_strain", "strain_variation", "strain_average"):
        return f"{value * MICROSTRAIN_PER_STRAIN:,.0f}", "µε"
    if name in ("load_factor", "ground_load_factor"):
        return f"{value:.3f}", "g"
    unit = PARAMETER_TABLE[name].unit if name in PARAMETER_TABLE else ("m" if "deflection" in name or name == "clearance" else "")
    if unit == "m":
        return f"{value * MM_PER_M:.1f}", "mm"
    return f"{value:.4g}", unit


def _constraint_label(constraint) -> str:
    """``clearance ≥ 370 mm``: a constraint in the units of the CLI's tables."""
    from mjgear.units import display_unit

    bound = constraint.lower if math.isfinite(constraint.lower) else constraint.upper
    sign = "≥" if math.isfinite(constraint.lower) else "≤"
    if constraint.expression:
        unit = " m²" if constraint.expression.replace(" ", "") == "tread*height" else ""
        return f"{constraint.expression} {sign} {bound:g}{unit}"
    factor, unit = display_unit(constraint.metric)
    return f"{constraint.metric} {sign} {bound * factor:,.6g} {unit}".rstrip()


LOW_R2 = 0.5
"""A surrogate whose leave-one-out R² is below this is reported with a warning."""
LOW_R2_MEANING = {
    "trust-region": "its steps are only taken where real drops confirm the predicted decrease (the ratio test), "
                    "and the trust region shrinks where they do not, so a poor surrogate costs drops, not the result",
    "paper": "its screening candidates are then little better than random points; the SQP on real drops "
             "that follows does not use the surrogate",
    "sqp": "it is not used by the SQP",
}


def _optimization_summary(result, problem, out: TextIO) -> None:
    out.write(f"\n{result.message}; feasible: {result.best.feasible}; {result.nfev} drops run, "
              f"{result.nfev_cached} from the archive; {result.nit} iterations; {result.wall_time:.0f} s\n\n")
    rows = [("design variable", "initial", "best", "unit")]
    for name, a, b in zip(problem.variables, result.initial.x, result.x):
        if problem.on_deck:  # a deck's named parameter, in the deck's own units
            (ta, tb), unit = (f"{a:.6g}", f"{b:.6g}"), "deck"
        else:
            (ta, unit), (tb, _) = _display(name, a), _display(name, b)
        rows.append((name, ta, tb, unit))
    _table(rows, out)
    names = [problem.objective] + [c.metric for c in problem.metric_constraints if c.metric != problem.objective]
    rows = [("metric (worst case)", "initial", "best", "unit", "constraint")]
    for name in dict.fromkeys(names + ["deflection_fwd", "deflection_rear", "strain_average"]):
        constraint = next((c.label for c in problem.metric_constraints if c.metric == name), "")
        a, b = result.initial.metric(name), result.best.metric(name)
        (ta, unit), (tb, _) = _display(name, a), _display(name, b)
        rows.append((name, ta, tb, unit, _constraint_label(next(
            c for c in problem.metric_constraints if c.metric == name)) if constraint else ""))
    for c in problem.geometry_constraints:
        from mjgear.optimize.problem import evaluate_expression

        a = evaluate_expression(c.expression, problem.design(result.initial.x))
        b = evaluate_expression(c.expression, result.design)
        unit = "deck" if problem.on_deck else "m²" if c.expression.replace(" ", "") == "tread*height" else "SI"
        rows.append((c.expression, f"{a:.4g}", f"{b:.4g}", unit, _constraint_label(c)))
    out.write("\n")
    _table(rows, out)
    v = result.verification
    if v is not None:
        from mjgear.units import display_unit

        factor, unit = display_unit(problem.objective)
        rounding = "6 significant digits" if problem.on_deck else "lengths to 0.01 mm, angles to 0.001°"
        checked = (f"re-verified by {v.replicates} drops ({v.replicates - 1} jittered by 1e-9)" if v.replicates > 1 else
                   "the start design, by its own drop (no re-verified design beat it)")
        out.write(f"\nbest design as written to best_design.toml ({rounding}), {checked}: {problem.objective} "
                  f"{v.objective_mean * factor:.4f} {unit}, spread {v.objective_spread * factor:.2g} {unit}; "
                  f"{'every constraint met' if v.feasible else 'NOT feasible'}\n")
    if result.refined is not None:
        _refined_summary(result.refined, problem, out)
    if result.accuracy:
        out.write("\nsurrogate leave-one-out accuracy: " + ", ".join(
            f"{k} R² {a.r2:.3f} RMSE {a.rmse:.3g}" for k, a in result.accuracy.items()) + "\n")
        poor = [k for k, a in result.accuracy.items() if math.isfinite(a.r2) and a.r2 < LOW_R2]
        if poor:
            out.write(f"warning: the surrogate of {', '.join(poor)} has a leave-one-out R² below {LOW_R2}: it predicts "
                      f"poorly; with method {problem.optimizer.method} "
                      f"{LOW_R2_MEANING[problem.optimizer.method]}.\n")
    if result.noise:
        out.write("numerical noise (std): " + ", ".join(f"{k} {v:.3g}" for k, v in result.noise.items()) + "\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``mjgear``."""
    parser = argparse.ArgumentParser(prog="mjgear", description="Helicopter skid landing-gear design with MuJoCo.")
    parser.add_argument("--version", action="version", version=f"mjgear {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the traceback of an error")
    commands = parser.add_subparsers(dest="command", required=True)
    for add_command_parser in (_add_section_parser, _add_geometry_parser, _add_deck_parser, _add_template_parser,
                               _add_curve_parser, _add_drop_parser, _add_certify_parser, _add_animate_parser,
                               _add_view_parser, _add_optimize_parser, _add_verify_parser):
        add_command_parser(commands)
    return parser


def _add_section_parser(commands: argparse._SubParsersAction) -> None:
    """``mjgear section``: its options."""
    section = commands.add_parser("section", help="tube section properties and moment–curvature curves")
    section.add_argument("--outer", type=float, default=0.0762, help="outer diameter [m] (default 0.0762)")
    section.add_argument("--wall", type=float, default=None, help="wall thickness [m] (default 0.00635)")
    section.add_argument("--inner", type=float, default=None, help="inner diameter [m] (instead of --wall)")
    section.add_argument("--sleeve", type=float, default=0.0, help="reinforcing sleeve thickness [m] (default 0)")
    section.add_argument("--material", default="Al7075-T6", help=f"material name (known: {', '.join(material_names())})")
    section.add_argument("--points", type=_at_least(3), default=DEFAULT_N_POINTS, help="curvature samples (≥ 3)")
    section.add_argument("-o", "--output", default=None, help="folder for the CSV and the plot")
    section.set_defaults(handler=_cmd_section)


def _add_geometry_parser(commands: argparse._SubParsersAction) -> None:
    """``mjgear geometry``: its options."""
    geometry = commands.add_parser("geometry", help="dimensioned front and side drawing of a design or deck")
    geometry.add_argument("design", nargs="?", default=None,
                          help="design TOML or gear deck (default: the reference prototype)")
    geometry.add_argument("-o", "--output", default="gear.png", help="image to write (default gear.png; .svg, .pdf work)")
    geometry.set_defaults(handler=_cmd_geometry)


def _add_deck_parser(commands: argparse._SubParsersAction) -> None:
    """``mjgear deck``: its options."""
    deck = commands.add_parser("deck", help="write a design as a gear deck (members, sections, attachments)")
    deck.add_argument("design", nargs="?", default=None, help="design TOML (default: the reference prototype)")
    deck.add_argument("-o", "--output", default=None, help="deck TOML to write (default: stdout)")
    deck.set_defaults(handler=_cmd_deck)


def _add_template_parser(commands: argparse._SubParsersAction) -> None:
    """``mjgear template``: its options."""
    template = commands.add_parser("template", help="write the MJCF of a gear for a scene")
    template.add_argument("--design", default=None, help="design TOML or gear deck (default: the reference prototype)")
    template.add_argument("--scene", default="drop", choices=("drop", "pushover"))
    template.add_argument("-o", "--output", default=None, help="MJCF file to write (default: stdout)")
    template.add_argument("--list", action="store_true", help="list the scenes")
    template.set_defaults(handler=_cmd_template)


def _add_curve_parser(commands: argparse._SubParsersAction) -> None:
    """``mjgear curve``: its options."""
    curve = commands.add_parser("curve", help="static pushover curve of a member or the gear (Fig. 8)")
    curve.add_argument("--design", default=None, help="design TOML or gear deck (default: the reference prototype)")
    curve.add_argument("--member", default="forward", choices=("forward", "rear", "gear"))
    curve.add_argument("--max-deflection", type=float, default=0.15, help="deflection at the end of loading [m]")
    curve.add_argument("--friction", type=float, default=0.35, help="ground friction coefficient (0: frictionless)")
    curve.add_argument("-o", "--output", default=None, help="folder for the CSV and the plot")
    curve.set_defaults(handler=_cmd_curve)


def _add_drop_parser(commands: argparse._SubParsersAction) -> None:
    """``mjgear drop``: the drop options and its own."""
    drop = commands.add_parser("drop", help="drop test of a gear: metrics, histories and plots")
    _add_drop_options(drop)
    drop.add_argument("-o", "--output", default=None,
                      help="folder for metrics.json, history.npz, history.csv, model.xml, plots")
    drop.add_argument("--no-margin", action="store_true",
                      help="skip the gear pushover to failure (about 4 s) that gives the margin of safety")
    drop.add_argument("--check-mesh", action="store_true",
                      help="run the drop again on meshes 2 and 4 times finer and at half the step, and report "
                           "each metric's discretization error (grid convergence index)")
    drop.set_defaults(handler=_cmd_drop)


def _add_certify_parser(commands: argparse._SubParsersAction) -> None:
    """``mjgear certify``: its options."""
    certify_parser = commands.add_parser(
        "certify", help="every FAR 27 landing condition of a skid gear (27.725, 27.727, 27.501), one report")
    certify_parser.add_argument("design", nargs="?", default=None,
                                help="design TOML or gear deck (default: the reference prototype)")
    certify_parser.add_argument("-o", "--output", default=None,
                                help="report folder (default out/certify/<design name>)")
    certify_parser.add_argument("--weights", default=None, metavar="MIN,MAX",
                                help="minimum and maximum drop mass [kg] (default: 0.75 × and 1 × the design's)")
    certify_parser.add_argument("--cg", default=None, metavar="X1[,X2...]",
                                help="CG positions cg_x to run every case at [m] (default: the design's)")
    certify_parser.add_argument("--drop-height", type=float, default=None,
                                help="declared FAR 27.725 limit drop height [m], 0.2032–0.3302 (default 13 in)")
    certify_parser.add_argument("--attitudes", default=None, metavar="PITCH:ROLL[,...]",
                                help="FAR 27.725 attitudes to sweep [deg] (default 0:0,5:0,10:0,-5:0,0:5,5:5; "
                                     "level is always run)")
    certify_parser.add_argument("--limit-load-factor", type=float, default=None,
                                help="declared limit landing load factor (27.473) the limit cases must not exceed")
    certify_parser.add_argument("--paper-limits", action="store_true",
                                help="also judge the level limit drop against the paper's design limits")
    certify_parser.add_argument("--limit", action="append", default=[], metavar="RULE:METRIC=VALUE",
                                help="a limit of your own on every case of a rule, SI (repeatable), e.g. a permanent "
                                     "set 27.725:residual_deflection=0.05 or a strain 27.727:max_strain=0.06")
    certify_parser.add_argument("--check-mesh", action="store_true",
                                help="run each governing case again on meshes 2 and 4 times finer and at half the step, "
                                     "and judge its limits on each (mesh_study.json; exit 1 if a verdict changes)")
    certify_parser.set_defaults(handler=_cmd_certify)


def _add_animate_parser(commands: argparse._SubParsersAction) -> None:
    """``mjgear animate``: the drop options and its own."""
    animate = commands.add_parser("animate", help="animation of a drop (front and side views, strain colours)")
    _add_drop_options(animate)
    animate.add_argument("-o", "--output", default="drop.gif", help="drop.gif (or .mp4 where ffmpeg exists)")
    animate.add_argument("--frames", type=_in_range(2, MAX_FRAMES), default=60,
                         help=f"number of frames (2 to {MAX_FRAMES}, default 60)")
    animate.add_argument("--fps", type=_positive, default=12.0, help="frames per second (> 0, default 12)")
    animate.add_argument("--renderer", default="auto", choices=("auto", "mujoco", "matplotlib"),
                         help="MuJoCo's off-screen renderer where OpenGL (MUJOCO_GL=egl|osmesa) works, else matplotlib")
    animate.set_defaults(handler=_cmd_animate)


def _add_view_parser(commands: argparse._SubParsersAction) -> None:
    """``mjgear view``: the drop options."""
    view = commands.add_parser("view", help="MuJoCo's interactive viewer running the drop (needs a display)")
    _add_drop_options(view)
    view.set_defaults(handler=_cmd_view)


def _add_optimize_parser(commands: argparse._SubParsersAction) -> None:
    """``mjgear optimize``: its options."""
    optimize = commands.add_parser("optimize", help="optimize a design problem on real drops (GP trust region by default)")
    optimize.add_argument("problem", nargs="?", default=None, help="problem TOML (see data/problems/)")
    optimize.add_argument("-o", "--output", default=None, help="run directory (default out/optimize/<problem>)")
    optimize.add_argument("--workers", type=_at_least(1), default=None,
                          help="local worker processes (≥ 1, default: the cores)")
    optimize.add_argument("--scheduler", default=None, help="Dask scheduler address, e.g. tcp://host:8786")
    optimize.add_argument("--resume", default=None, metavar="DIR", help="continue the run in DIR")
    optimize.add_argument("--budget", type=_at_least(1), default=None,
                          help="most drops of the run (≥ 1), those in its archive included; the trust region "
                               "plans them (its re-verification included), the other methods stop with the best so "
                               "far. A resumed run keeps the budget it was started with")
    optimize.add_argument("--method", choices=METHODS, default=None,
                          help="the problem file's [optimizer] method for a new run (default trust-region)")
    optimize.add_argument("--check-mesh", action="store_true",
                          help="a mesh study of the best design (meshes 2 and 4 times finer, half the step): each "
                               "metric's discretization error and whether each constraint holds on every mesh")
    optimize.set_defaults(handler=_cmd_optimize)


def _add_verify_parser(commands: argparse._SubParsersAction) -> None:
    """``mjgear verify``: its options."""
    verify = commands.add_parser("verify", help="run the verification suite")
    verify.add_argument("--case", action="append", choices=("1", "2", "3"), help="run only this case (repeatable)")
    verify.set_defaults(handler=_cmd_verify)


def main(argv: Sequence[str] | None = None, *, out: TextIO | None = None) -> int:
    """Entry point; returns the exit status: 0 ok, 1 a failed check or landing, 2 bad input
    (or any other error: one line, ``mjgear --debug ...`` for the traceback), 3 a
    simulation that failed."""
    out = out if out is not None else sys.stdout
    args = build_parser().parse_args(argv)
    try:
        _check_outputs(args)  # before anything is computed: no result is lost to a late error
        return int(args.handler(args, out))
    except Exception as error:
        if args.debug:
            raise
        sys.stderr.write(f"mjgear {args.command}: {_error_line(error)}\n")
        return 3 if isinstance(error, SimulationError) else 2


def _error_line(error: Exception) -> str:
    """One line for an error: what went wrong, with the file it concerns."""
    if isinstance(error, SimulationError):
        return f"simulation failed: {error}"
    if isinstance(error, OSError) and error.filename is not None:
        return f"error: {error.filename}: {error.strerror or error}."
    if isinstance(error, (ValueError, TypeError, OSError)):  # TypeError: a value of the wrong kind
        return f"error: {error}"
    return f"error: {type(error).__name__}: {error} (run 'mjgear --debug ...' for the traceback)"


def _stage(command: str, what: str) -> None:
    """A line on stderr saying what a command is doing (commands run for seconds)."""
    sys.stderr.write(f"mjgear {command}: {what}\n")
    sys.stderr.flush()


class _Progress:
    """``progress(stage, done, total)`` on stderr: one line rewritten in place on a
    terminal; otherwise (a log) a line when a stage starts and at each quarter of it."""

    def __init__(self, command: str, *, unit: str = "") -> None:
        self.command = command
        self.unit = f" {unit}" if unit else ""
        self.in_place = sys.stderr.isatty()
        self.last: tuple[str, int] = ("", -1)

    def __call__(self, stage: str, done: int, total: int) -> None:
        quarter = 4 * done // max(total, 1)
        if self.in_place:
            end = "\n" if done == total else ""
            sys.stderr.write(f"\rmjgear {self.command}: {stage} {done}/{total}{self.unit}{end}")
        elif (stage, quarter) != self.last:
            self.last = (stage, quarter)
            sys.stderr.write(f"mjgear {self.command}: {stage} {done}/{total}{self.unit}\n")
        sys.stderr.flush()


def _check_outputs(args: argparse.Namespace) -> None:
    """Refuse an output that cannot be written (a file where a folder goes, a folder that
    cannot be created or written) before any work is done."""
    for option in ("output", "design", "resume", "problem"):
        value = getattr(args, option, None)
        if isinstance(value, str) and not value.strip():
            flag = {"output": "-o/--output", "design": "the design", "resume": "--resume", "problem": "the problem"}
            raise ValueError(f"{flag[option]}: an empty path; give a file or folder name.")
    output = getattr(args, "output", None)
    if output is None or args.command == "optimize":
        return  # optimize prepares its run directory itself
    path = Path(output)
    single_file = args.command in ("animate", "geometry", "deck", "template")
    folder = path.parent if single_file else path
    if single_file and path.is_dir():
        raise ValueError(f"-o {output}: is a folder; give the file to write.")
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"-o {output}: {folder} is a file, not a folder.")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise ValueError(f"-o {output}: cannot create the folder {folder}: {error.strerror or error}.") from error
    from mjgear.io import writable

    if not writable(folder):
        raise ValueError(f"-o {output}: the folder {folder} is not writable.")


MAX_FRAMES = 2000
"""Most frames of an animation (about 6 minutes of rendering; 20 s of film at 100 fps)."""


def _in_range(low: int, high: int):
    """An argparse type: an integer in [low, high], else an error naming the range."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer; got {text!r}.")
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"must be in [{low}, {high}]; got {value}.")
        return value
    return parse


def _at_least(low: int):
    """An argparse type: an integer ≥ ``low``, else an error naming the range."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer; got {text!r}.")
        if not value >= low:
            raise argparse.ArgumentTypeError(f"must be ≥ {low:g}; got {text}.")
        return value
    return parse


def _positive(text: str) -> float:
    """An argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number; got {text!r}.")
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0; got {text}.")
    return value


if __name__ == "__main__":
    raise SystemExit(main())
