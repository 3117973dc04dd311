"""A drop's report on disk: metrics, histories, the model that ran, and the figures.

``mjgear drop -o DIR`` writes it; from Python, :func:`save_report` does::

    from mjgear.present.report import save_report
    save_report(mjgear.drop(design), "out/my-drop")
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mjgear.simulation.history import CORNERS, DropHistory
from mjgear.simulation.drop import DropResult


def history_channels(history: DropHistory) -> dict[str, np.ndarray]:
    """The drop's time histories as named channels, one column each, the unit in the name
    after ``[`` (SI): what ``history.csv`` holds."""
    from mjgear.simulation.metrics import corner_deflections, filtered_ground_force

    force = filtered_ground_force(history)
    channels: dict[str, np.ndarray] = {
        "time [s]": history.time,
        "phase [0=impact 1=unloading]": history.phase.astype(float),
        "ground_force [N]": history.ground_force,
        "ground_force_cfc60 [N]": force,
        "ground_force_left [N]": history.ground_force_left,
        "ground_force_right [N]": history.ground_force_right,
        "load_factor [-]": (force + history.lift) / history.weight,
        "cg_height [m]": history.cg_height,
        "cg_velocity [m/s]": history.cg_velocity,
        "pitch [rad]": history.pitch,
        "roll [rad]": history.roll,
        "lift [N]": history.lift,
    }
    compression = corner_deflections(history)
    for k, corner in enumerate(CORNERS):
        channels[f"deflection_{corner} [m]"] = compression[:, k]
    for k, corner in enumerate(CORNERS):
        channels[f"corner_height_{corner} [m]"] = history.corner_height[:, k]
    for k, name in enumerate(("fwd_left", "fwd_right", "rear")):
        channels[f"attachment_height_{name} [m]"] = history.attachment_height[:, k]
    for k in range(history.belly_height.shape[1]):
        channels[f"belly_height_{k} [m]"] = history.belly_height[:, k]
    for k in range(history.damper_force.shape[1]):
        side = ("left", "right")[k] if history.damper_force.shape[1] == 2 else str(k)
        channels[f"damper_force_{side} [N]"] = history.damper_force[:, k]
        channels[f"damper_velocity_{side} [m/s]"] = history.damper_velocity[:, k]
    channels["max_hinge_strain [-]"] = history.strain.max(axis=1)
    channels["penetration [m]"] = history.penetration
    channels["momentum [N*s]"] = history.momentum
    for name, values in history.energy.items():
        channels[f"energy_{name} [J]"] = values
    return channels


def write_history_csv(history: DropHistory, directory: str | Path, *, provenance: str = "") -> list[Path]:
    """``history.csv`` (:func:`history_channels`) and ``hinge_strain.csv`` (time and the
    outer-fibre strain of every hinge, one column each, named by member and arc length in
    mm) in ``directory``, each written atomically. Returns their paths."""
    from mjgear import io

    directory = Path(directory)
    channels = history_channels(history)
    from mjgear.simulation.history import DAMPER_SIGN_CONVENTION

    comments = [line for line in (provenance, "SI units; the unit of each column is in its name",
                                  DAMPER_SIGN_CONVENTION) if line]
    paths = [io.write_csv(directory / "history.csv", list(channels),
                          np.column_stack(list(channels.values())).tolist(), comments=comments)]
    names = [f"{member} s={1e3 * s:.1f}mm [-]" for member, s in zip(history.hinge_member, history.hinge_arc_length)]
    rows = np.column_stack([history.time, history.strain]).tolist()
    half = ["the half model's hinges (left half; the right half mirrors it)"] if history.half_model else []
    paths.append(io.write_csv(directory / "hinge_strain.csv", ["time [s]", *names], rows,
                              comments=[*comments, "outer-fibre bending strain of every hinge", *half]))
    return paths


def save_report(result: DropResult, directory: str | Path, *, plots: bool = True, convergence=None) -> list[Path]:
    """Write the drop's report to ``directory`` (created if needed) and return its paths.

    ``metrics.json`` (version, design, case, metrics; SI), ``history.npz`` (every history
    array; SI), ``history.csv`` and ``hinge_strain.csv`` (the time histories, a column per
    channel with its unit, :func:`write_history_csv`), ``model.xml`` (the MJCF that ran)
    and, with ``plots``, the report's figures
    (load factor and ground reaction, deflections, dampers, strains, energy balance, the
    gear at peak load). Each file is written atomically. With ``convergence`` (a
    :class:`mjgear.simulation.convergence.ConvergenceResult` of the same drop) ``metrics.json`` also
    holds each metric's discretization error under ``discretization_error``, and the
    figures ``convergence.png``.
    """
    from mjgear import __version__, io

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    content = {
        "mjgear_version": __version__, "design": result.design.to_dict(), "case": result.case.to_dict(),
        "metrics": result.metrics.to_dict(),
    }
    if convergence is not None:
        content["discretization_error"] = convergence.to_dict()
    io.write_json(directory / "metrics.json", content)
    io.write_npz(directory / "history.npz", result.history.arrays())
    with io.atomic_open(directory / "model.xml", "w", encoding="utf-8") as handle:
        handle.write(result.xml)
    written = [directory / "metrics.json", directory / "history.npz", directory / "model.xml"]
    written += write_history_csv(result.history, directory, provenance=(
        f"mjgear {__version__} drop of {result.design.name}, {result.design.mass:g} kg, sink "
        f"{result.case.sink_speed:.4g} m/s"))
    if plots:
        from mjgear.present import plots as figures
        from mjgear.present.animation import peak_load_still

        written += figures.plot_drop_report(result, directory)
        if convergence is not None:
            written.append(figures.plot_convergence(convergence, directory / "convergence.png",
                                                    title=f"mesh convergence: {result.design.name}"))
        written.append(peak_load_still(result, directory / "peak_load.png"))
    return written
