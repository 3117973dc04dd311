"""Plots. The only module that imports matplotlib (non-interactive Agg backend).

Every function takes results (SI) and a path, converts to engineering units for
the axes, writes the figure atomically and returns the path.
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from mjgear.io import atomic_open  # noqa: E402
from mjgear.section import MomentCurvature  # noqa: E402
from mjgear.units import KNM_PER_NM, MICROSTRAIN_PER_STRAIN  # noqa: E402


def _save(figure: plt.Figure, path: str | os.PathLike[str]) -> Path:
    path = Path(path)
    with atomic_open(path, "wb") as handle:
        figure.savefig(handle, format=path.suffix.lstrip(".") or "png", dpi=130, bbox_inches="tight")
    plt.close(figure)
    return path


def plot_moment_curvature(
    curves: list[MomentCurvature],
    path: str | os.PathLike[str],
    *,
    title: str = "",
    max_outer_strain: float | None = None,
) -> Path:
    """M–κ curves of several methods against outer-fibre strain (the paper's Fig. 3 idea).

    Top: moment [kN·m] vs outer-fibre strain [µε]; bottom: each curve's difference
    to the first one [%]. Yield and ultimate points are marked.
    """
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(7.0, 6.5), sharex=True, height_ratios=(3, 1.4))
    reference = curves[0]
    for curve in curves:
        strain = curve.outer_strain(curve.curvature)
        keep = strain <= (max_outer_strain if max_outer_strain is not None else strain[-1])
        line = top.plot(strain[keep] * MICROSTRAIN_PER_STRAIN, curve.moment[keep] * KNM_PER_NM, label=curve.method)[0]
        top.plot(
            curve.yield_curvature * curve.outer_radius * MICROSTRAIN_PER_STRAIN,
            curve.yield_moment * KNM_PER_NM,
            "o",
            color=line.get_color(),
        )
        if curve is not reference:
            base = reference.moment_at(curve.curvature[keep])
            with_load = base > 0
            bottom.plot(
                strain[keep][with_load] * MICROSTRAIN_PER_STRAIN,
                100.0 * (curve.moment[keep][with_load] / base[with_load] - 1.0),
                color=line.get_color(),
                label=f"{curve.method} − {reference.method}",
            )
    top.set_ylabel("bending moment [kN·m]")
    top.set_title(title or "Moment–curvature (dots: outer fibre at Fty)")
    top.grid(True, alpha=0.3)
    top.legend()
    bottom.axhline(0.0, color="k", lw=0.6)
    bottom.set_xlabel("outer-fibre strain [µε]")
    bottom.set_ylabel("difference [%]")
    bottom.grid(True, alpha=0.3)
    if len(curves) > 1:
        bottom.legend()
    return _save(figure, path)


def plot_static_curve(curve, path: str | os.PathLike[str], *, title: str = "") -> Path:
    """Load–deflection curve of a pushover (the paper's Fig. 8): loading, unloading and the
    equal-energy bilinear idealization, with δ_Y, δ_U and δ_res marked."""
    from mjgear.units import KN_PER_N, MM_PER_M

    figure, (left, right) = plt.subplots(1, 2, figsize=(11.0, 4.6), width_ratios=(3, 2))
    d = curve.displacement * MM_PER_M
    f = curve.force * KN_PER_N
    left.plot(d[curve.loading], f[curve.loading], label="loading")
    if (~curve.loading).any():
        left.plot(d[~curve.loading], f[~curve.loading], label="unloading")
    k0, knee_d, knee_f, end_d = curve.bilinear()
    end_f = f[curve.loading][-1]
    left.plot([0, knee_d * MM_PER_M, end_d * MM_PER_M], [0, knee_f * KN_PER_N, end_f], "k--", lw=1, label="bilinear (equal energy)")
    for value, label, style in (
        (curve.yield_deflection, "δ_Y", ":"),
        (curve.failure_deflection, "δ_U", "-."),
        (curve.residual_deflection, "δ_res", "--"),
    ):
        if np.isfinite(value):
            left.axvline(value * MM_PER_M, ls=style, color="0.4", lw=0.8)
            left.text(value * MM_PER_M, 0.02 * max(f.max(), 1e-9), f" {label}", rotation=90, va="bottom", fontsize=8)
    left.set_xlabel("deflection δ [mm]")
    left.set_ylabel("vertical load R_V [kN]")
    left.set_title(title or f"pushover (η = {curve.efficiency:.2f})")
    left.grid(True, alpha=0.3)
    left.legend(loc="lower right")
    right.plot(d, curve.horizontal_displacement * MM_PER_M, color="C2")
    right.set_xlabel("deflection δ [mm]")
    right.set_ylabel("skid-end outward travel [mm]")
    right.grid(True, alpha=0.3)
    return _save(figure, path)
