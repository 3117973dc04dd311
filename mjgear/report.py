"""A drop's report on disk: metrics, histories, the model that ran, and the figures.

``mjgear drop -o DIR`` writes it; from Python, :func:`save_report` does::

    from mjgear.report import save_report
    save_report(mjgear.drop(design), "out/my-drop")
"""

from __future__ import annotations

from pathlib import Path

from mjgear.landing import DropResult


def save_report(result: DropResult, directory: str | Path, *, plots: bool = True) -> list[Path]:
    """Write the drop's report to ``directory`` (created if needed) and return its paths.

    ``metrics.json`` (version, design, case, metrics; SI), ``history.npz`` (every history
    array; SI), ``model.xml`` (the MJCF that ran) and, with ``plots``, the report's figures
    (load factor and ground reaction, deflections, dampers, strains, energy balance, the
    gear at peak load). Each file is written atomically.
    """
    from mjgear import __version__, io

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    io.write_json(directory / "metrics.json", {
        "mjgear_version": __version__, "design": result.design.to_dict(), "case": result.case.to_dict(),
        "metrics": result.metrics.to_dict(),
    })
    io.write_npz(directory / "history.npz", result.history.arrays())
    with io.atomic_open(directory / "model.xml", "w", encoding="utf-8") as handle:
        handle.write(result.xml)
    written = [directory / "metrics.json", directory / "history.npz", directory / "model.xml"]
    if plots:
        from mjgear import plots as figures
        from mjgear.animation import peak_load_still

        written += figures.plot_drop_report(result, directory)
        written.append(peak_load_still(result, directory / "peak_load.png"))
    return written
