"""Plots of results (matplotlib, non-interactive Agg backend; the design drawings are
:mod:`mjgear.present.drawing`'s).

Every function takes results (SI) and a path, converts to engineering units for
the axes, writes the figure atomically and returns the path.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from mjgear.io import atomic_open  # noqa: E402
from mjgear.structure.section import MomentCurvature  # noqa: E402
from mjgear.simulation.history import ENERGY_LABELS, ENERGY_TERMS  # noqa: E402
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
    first_yield_moment: float | None = None,
) -> Path:
    """M–κ curves of several methods against outer-fibre strain (the paper's Fig. 3 idea).

    Top: moment [kN·m] vs outer-fibre strain [µε]; bottom: each curve's difference
    to the first one [%]. Marked: each curve's 0.2 % offset point (outer fibre at Fty) and
    ultimate (its last point), and the first yield S·Fty [N·m] if given.
    """
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(7.0, 6.5), sharex=True, height_ratios=(3, 1.4))
    reference = curves[0]
    for curve in curves:
        strain = curve.outer_strain(curve.curvature)
        keep = strain <= (max_outer_strain if max_outer_strain is not None else strain[-1])
        line = top.plot(strain[keep] * MICROSTRAIN_PER_STRAIN, curve.moment[keep] * KNM_PER_NM, label=curve.method)[0]
        top.plot(curve.yield_curvature * curve.outer_radius * MICROSTRAIN_PER_STRAIN, curve.yield_moment * KNM_PER_NM,
                 "o", color=line.get_color(), label=f"{curve.method}: 0.2 % offset (outer fibre at Fty)")
        top.plot(strain[keep][-1] * MICROSTRAIN_PER_STRAIN, curve.moment[keep][-1] * KNM_PER_NM, "s",
                 color=line.get_color(), mfc="none", label=f"{curve.method}: last point (ultimate at the failure strain)"
                 if keep.all() else f"{curve.method}: last point shown")
        if curve is not reference:
            base = reference.moment_at(curve.curvature[keep])
            with_load = base > 0
            bottom.plot(
                strain[keep][with_load] * MICROSTRAIN_PER_STRAIN,
                100.0 * (curve.moment[keep][with_load] / base[with_load] - 1.0),
                color=line.get_color(),
                label=f"{curve.method} − {reference.method}",
            )
    if first_yield_moment is not None:
        top.axhline(first_yield_moment * KNM_PER_NM, color="0.5", ls=":", lw=1.0,
                    label=f"first yield S·Fty = {first_yield_moment * KNM_PER_NM:.2f} kN·m")
    top.set_ylabel("bending moment [kN·m]")
    top.set_title(title or "Moment–curvature")
    top.grid(True, alpha=0.3)
    top.legend(fontsize=8, loc="lower right")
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
        (curve.yield_deflection, "δ_Y (0.2 % offset strain)", ":"),
        (curve.failure_deflection, "δ_U", "-."),
        (curve.residual_deflection, "δ_res", "--"),
    ):
        if np.isfinite(value):  # named in the legend: a label on the plot hid behind it
            left.axvline(value * MM_PER_M, ls=style, color="0.4", lw=1.0, label=f"{label} = {value * MM_PER_M:.1f} mm")
    left.set_xlabel("deflection δ [mm]")
    left.set_ylabel("vertical load R_V [kN]")
    left.set_title(title or f"pushover (η = {curve.efficiency:.2f})")
    left.grid(True, alpha=0.3)
    left.legend(loc="upper left", fontsize=9)
    right.plot(d, curve.horizontal_displacement * MM_PER_M, color="C2")
    right.set_xlabel("deflection δ [mm]")
    right.set_ylabel("skid-end outward travel [mm]")
    right.grid(True, alpha=0.3)
    return _save(figure, path)


MAX_STRAIN_LIMIT = 0.022
"""The paper's strain limit [-] (22,000 µε, docs/design.md §7), drawn on strain figures."""


def _finish_strain_figure(figure, axes, names, ylabel: str, path, *, paper_limit: bool = True) -> Path:
    """Axis labels, grid, the paper's strain limit (``paper_limit``: only where the paper's
    limits apply, its level drop) and one legend below both panels, gathered from both (it
    covered the rear sleeve-end peak inside the axes); saves it."""
    from mjgear.units import MICROSTRAIN_PER_STRAIN

    for axis, name in zip(axes, names):
        axis.set_xlabel(f"arc length from centre, {name} member, each half [mm]")
        axis.grid(True, alpha=0.3)
        if paper_limit:
            axis.axhline(MAX_STRAIN_LIMIT * MICROSTRAIN_PER_STRAIN, color="C3", ls="-.", lw=1.2,
                         label=f"paper's limit {MAX_STRAIN_LIMIT * MICROSTRAIN_PER_STRAIN:,.0f} µε (level drop)")
            axis.set_ylim(bottom=0.0, top=max(axis.get_ylim()[1], 1.08 * MAX_STRAIN_LIMIT * MICROSTRAIN_PER_STRAIN))
        else:
            axis.set_ylim(bottom=0.0)
    axes[0].set_ylabel(ylabel)
    legend: dict[str, object] = {}
    for axis in axes:  # each label once, from the panel that drew it first
        for handle, label in zip(*axis.get_legend_handles_labels()):
            legend.setdefault(label, handle)
    figure.legend(list(legend.values()), list(legend), loc="lower center", ncol=min(3, len(legend)), frameon=False,
                  bbox_to_anchor=(0.5, -0.02))
    rows = -(-len(legend) // 3)
    figure.tight_layout(rect=(0.0, min(0.06 + 0.045 * rows, 0.4), 1.0, 1.0))
    return _save(figure, path)


def _mark_failure(axis, metrics) -> None:
    """A failed landing on a time plot [ms]: a line at the failure and the record past it shaded."""
    if not metrics.failed:
        return
    at = metrics.failure_time * 1e3
    limits = axis.get_xlim()
    axis.axvline(at, color="C3", lw=1.5, zorder=6, label=f"failure, {at:.1f} ms")
    axis.axvspan(at, limits[1], facecolor="white", alpha=0.65, edgecolor="0.7", hatch="///", lw=0.0, zorder=5,
                 label="past the failure (greyed): not a result")
    axis.set_xlim(limits)


def record_note(result) -> str:
    """What the record covers, in words: where it ends and where the residual set comes from."""
    h, m = result.history, result.metrics
    if m.failed:
        return f"the landing FAILED at {m.failure_time * 1e3:.1f} ms; the record past it is not a result"
    impact_end = float(h.time[h.phase == 0][-1]) * 1e3
    if (h.phase == 1).any():
        return f"impact to {impact_end:.0f} ms, then the lift taken off until the gear settles (dynamic unloading)"
    if np.isfinite(h.settled_corner_height).all():
        return (f"record to {impact_end:.0f} ms (the rebound has passed, the lift still {h.lift_ratio:.2f} W); "
                "the residual set from a static solve of the unloaded gear")
    return f"record to {impact_end:.0f} ms (no unloading)"


def _drop_title(result) -> str:
    """The report's figure title: design name, mass [kg], sink speed [m/s] and lift ratio [-];
    a failed landing's headline on a second line."""
    from mjgear.simulation.metrics import failure_headline

    title = f"{result.design.name}, {result.design.mass:.0f} kg, {result.case.sink_speed:.2f} m/s, L = {result.case.lift_ratio:.2f}"
    headline = failure_headline(result.metrics)
    return f"{title}\n{_wrap(headline, 95)}" if headline else title


def _wrap(text: str, width: int) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(text, width))


def _plot_load_factor(t: np.ndarray, history, metrics, force: np.ndarray, title: str, directory: Path,
                      result=None) -> Path:
    """load_factor.png: the ground reaction [kN] (raw, CFC 60 ``force`` [N], left skid) and the
    load factor [-] against time ``t`` [ms]."""
    from mjgear.units import KN_PER_N

    h, m = history, metrics
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    top.plot(t, h.ground_force * KN_PER_N, color="0.75", lw=0.8, label="F_z raw")
    top.plot(t, force * KN_PER_N, color="C0", label="F_z CFC 60")
    top.plot(t, h.ground_force_left * KN_PER_N, color="C1", lw=0.8, ls="--", label="left skid (raw)")
    top.set_ylabel("ground reaction [kN]")
    top.set_title(title, fontsize=10)
    bottom.plot(t, force / h.weight + h.lift / h.weight, color="C0")
    bottom.axhline(m.load_factor, color="C3", ls=":", label=f"n_LG = {m.load_factor:.2f}")
    bottom.set_ylabel("load factor F_z/W + L [-]")
    bottom.set_xlabel(f"time [ms] ({record_note(result)})" if result is not None else "time [ms]", fontsize=9)
    for axis in (top, bottom):
        _mark_failure(axis, m)
        axis.grid(True, alpha=0.3)
    top.legend(fontsize=8)
    bottom.legend(fontsize=8)
    return _save(figure, directory / "load_factor.png")


def _plot_deflection(t: np.ndarray, history, metrics, impact: np.ndarray, title: str, directory: Path) -> Path:
    """deflection.png: the gear compression at each corner [mm] (one per member when the drop
    is symmetric) and the CG travel [mm] against time ``t`` [ms], the permanent set marked."""
    from mjgear.simulation.history import CORNERS
    from mjgear.simulation.metrics import corner_deflections
    from mjgear.units import MM_PER_M

    h, m = history, metrics
    figure, axis = plt.subplots(figsize=(10.5, 4.6))
    compression = corner_deflections(h)
    symmetric = np.allclose(compression[:, 0], compression[:, 1], rtol=0.0, atol=1e-5) and \
        np.allclose(compression[:, 2], compression[:, 3], rtol=0.0, atol=1e-5)
    corners = ((0, "forward", "C0", "-"), (2, "rear", "C1", "-")) if symmetric else \
        ((0, "forward left", "C0", "-"), (1, "forward right", "C0", "--"), (2, "rear left", "C1", "-"),
         (3, "rear right", "C1", "--"))
    for k, name, color, style in corners:
        corner = CORNERS[k]
        peak = getattr(m, f"deflection_{corner}")
        residual = getattr(m, f"residual_deflection_{corner}")
        label = f"{name} (max {peak * MM_PER_M:.0f} mm"
        label += f", residual {residual * MM_PER_M:.1f} mm)" if np.isfinite(residual) else ")"
        axis.plot(t, compression[:, k] * MM_PER_M, color=color, ls=style, label=label)
        if np.isfinite(residual):  # the permanent set, drawn past the end of the record
            static = not (~impact).any()
            axis.plot([t[-1]], [residual * MM_PER_M], marker="<", color=color, clip_on=False, ls="none",
                      label=("residual set: static solve of the unloaded gear" if static else
                             "residual set: settled after the lift is taken off") if k == 0 else None,
                      **(dict(ms=10, mfc="none", mew=1.5) if k < 2 else dict(ms=6)))
    axis.plot(t, (h.cg_height[0] - h.cg_height) * MM_PER_M, color="k", lw=1.0, ls=":", zorder=5,
              label="CG travel (fuselage sinking, not the gear)")
    axis.axhline(0.0, color="0.6", lw=0.8)
    if (~impact).any():
        axis.axvspan(t[~impact][0], t[-1], color="0.9", label="unloading (lift → W)")
    axis.set_xlabel("time [ms]")
    axis.set_ylabel("gear compression at the attachment [mm]")
    axis.set_title(f"{title}\nattachment height above the skid lost since touchdown, fuselage frame", fontsize=10)
    _mark_failure(axis, m)
    axis.grid(True, alpha=0.3)
    axis.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)  # beside the data
    figure.tight_layout()
    return _save(figure, directory / "deflection.png")


def _plot_member_strain(axis, kind: str, name: str, history, metrics, impact: np.ndarray,
                        instants: list[tuple[int, str]]) -> None:
    """One panel of strain.png: a cross member's (``kind`` "fwd" or "rear") outer-fibre strain
    [µε] along its arc length [mm], its maximum over time at hinges and edges, and on the
    governing side the hinge strains at the ``instants`` (record index, label)."""
    from mjgear.units import MM_PER_M

    h, m = history, metrics
    left, right = m.strain_distributions[f"{kind}_L"], m.strain_distributions[f"{kind}_R"]
    same = left[0].shape == right[0].shape and np.allclose(left[1], right[1], rtol=1e-6, atol=1e-9)
    sides = (("L", "left = right" if h.half_model or same else "left", "C0", "-"),) if same else \
        (("L", "left", "C0", "-"), ("R", "right", "C2", "--"))
    governing = "R" if not same and right[1].max(initial=0.0) > left[1].max(initial=0.0) else "L"
    for side, side_name, color, style in sides:
        s_peak, strain_peak = m.strain_distributions[f"{kind}_{side}"]
        axis.plot(s_peak * MM_PER_M, strain_peak * MICROSTRAIN_PER_STRAIN, ls=style, color=color,
                  label=f"max over time, {side_name} (hinges and element edges)")
        member = f"{kind}_{side}" if (h.hinge_member == f"{kind}_{side}").any() else f"{kind}_L"
        mask = h.hinge_member == member
        s_h = h.hinge_arc_length[mask]
        order = np.argsort(s_h)
        axis.plot(s_h[order] * MM_PER_M, h.strain[impact][:, mask].max(axis=0)[order] * MICROSTRAIN_PER_STRAIN,
                  "o", color=color, ms=4, mfc="none" if side == "R" else color,
                  label=f"  at hinges, {side_name} (element mean)")
        if side == governing:
            for index, label in instants:
                axis.plot(s_h[order] * MM_PER_M, h.strain[index, mask][order] * MICROSTRAIN_PER_STRAIN, ".:",
                          lw=0.9, label=f"{label}, {side_name}")
    axis.axhline(m.strain_average * MICROSTRAIN_PER_STRAIN, color="0.5", ls=":", label="ε_AVE (both members)")
    axis.set_title(f"{name} member" + (f" (governing: {member_label(m.governing_member)}, "
                                        f"{m.max_strain * MICROSTRAIN_PER_STRAIN:,.0f} µε)"
                                        if m.governing_member.startswith(kind) else ""), fontsize=10)


def _plot_strain(t: np.ndarray, history, metrics, impact: np.ndarray, force: np.ndarray, directory: Path, *,
                 title: str, paper_limit: bool) -> Path:
    """strain.png: both cross members' strain distributions [µε], with the hinge strains at
    the peak of the filtered ground ``force`` [N] and at the end of the impact (a failed
    landing's: up to and at its failure)."""
    if metrics.failed:
        impact = impact & (history.time <= metrics.failure_time)
    figure, axes = plt.subplots(1, 2, figsize=(11, 4.6), sharey=True)
    peak = int(np.argmax(np.where(impact, force, -np.inf)))
    last = int(np.flatnonzero(impact)[-1])
    instants = [(peak, f"at peak load, {t[peak]:.0f} ms"),
                (last, f"at the failure, {t[last]:.0f} ms" if metrics.failed else "end of impact")]
    for axis, kind, name in zip(axes, ("fwd", "rear"), ("forward", "rear")):
        _plot_member_strain(axis, kind, name, history, metrics, impact, instants)
    figure.suptitle(title, fontsize=10)
    return _finish_strain_figure(figure, axes, ("forward", "rear"), "outer-fibre bending strain [µε]",
                                 directory / "strain.png", paper_limit=paper_limit)


def _plot_energy(t: np.ndarray, history, metrics, title: str, directory: Path) -> Path:
    """energy.png: the energy terms stacked [J] and the input energy against time ``t`` [ms]."""
    figure, axis = plt.subplots(figsize=(10.5, 4.6))
    e = history.energy
    parts = list(ENERGY_TERMS)
    axis.stackplot(t, *[e[p] for p in parts], labels=[ENERGY_LABELS[p] for p in parts], alpha=0.8)
    axis.plot(t, e["input"], "k", lw=1.5, label=f"input (error {100 * metrics.energy_error:.2f} %)")
    axis.set_xlabel("time [ms]")
    axis.set_ylabel("energy [J]")
    axis.set_title(title, fontsize=10)
    _mark_failure(axis, metrics)
    axis.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)  # beside the data
    axis.grid(True, alpha=0.3)
    figure.tight_layout()
    return _save(figure, directory / "energy.png")


def plot_drop_report(result, directory: str | os.PathLike[str]) -> list[Path]:
    """The drop report's figures (PNG) in ``directory``: load, deflection, dampers, strain, energy."""
    from mjgear.simulation.metrics import filtered_ground_force

    directory = Path(directory)
    h = result.history
    m = result.metrics
    t = h.time * 1e3
    impact = h.phase == 0
    title = _drop_title(result)
    force = filtered_ground_force(h)
    paths = [
        _plot_load_factor(t, h, m, force, title, directory, result),
        _plot_deflection(t, h, m, impact, title, directory),
    ]
    if h.damper_force.shape[1] > 0:  # a gear deck may have no dampers
        figure = dampers_figure(h, result.design.damper_cutoff_force, title, metrics=m)
        paths.append(_save(figure, directory / "dampers.png"))
    paths.append(_plot_strain(t, h, m, impact, force, directory, title=title,
                              paper_limit=result.case.paper_limits_apply))
    paths.append(_plot_energy(t, h, m, title, directory))
    return paths


# --------------------------------------------------------------------------- gear drawings
STRAIN_COLORMAP = "inferno"


def dampers_figure(history, cutoff: float, title: str, *, metrics=None):
    """dampers.png: the damper forces [kN] against time [ms], signed as the history is
    (:data:`mjgear.simulation.history.DAMPER_SIGN_CONVENTION`: + resists compression), with
    the cut-off ±``cutoff`` [N]."""
    from mjgear.units import KN_PER_N

    t, forces, cutoff = history.time * 1e3, history.damper_force * KN_PER_N, cutoff * KN_PER_N
    figure, axis = plt.subplots(figsize=(10, 4.2))
    if forces.shape[1] == 2 and np.array_equal(forces[:, 0], forces[:, 1]):
        axis.plot(t, forces[:, 0], color="C0", label="left = right damper (symmetric drop)")
    else:  # the right one dashed over the left one, so that neither hides the other
        for k, style in zip(range(forces.shape[1]), (dict(color="C0", lw=2.2), dict(color="C1", lw=1.2, ls="--"))):
            axis.plot(t, forces[:, k], label=("left", "right")[k] + " damper", **style)
    for sign in (1.0, -1.0):
        axis.axhline(sign * cutoff, color="C3", ls=":", label=f"cut-off ±{cutoff:.1f} kN" if sign > 0 else None)
    axis.set_xlabel("time [ms]")
    axis.set_ylabel("damper force [kN]\n+ resists compression, − resists extension")
    axis.set_title(title, fontsize=10)
    if metrics is not None:
        _mark_failure(axis, metrics)
    axis.grid(True, alpha=0.3)
    axis.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)  # beside the data
    figure.tight_layout()
    return figure


def strain_rgba(strain: np.ndarray, max_strain: float) -> np.ndarray:
    """RGBA colours [0, 1] of strains [-] on the strain colour map, 0 to ``max_strain``."""
    cmap = matplotlib.colormaps[STRAIN_COLORMAP]
    return cmap(np.clip(np.asarray(strain) / max(max_strain, 1e-12), 0.0, 1.0) * 0.9)


def _draw_gear(axis, frame, strain_by_member: dict, max_strain: float, *, horizontal: int, title: str) -> None:
    """Tubes as lines, hinges as dots coloured by strain; ``horizontal`` is 1 (y, front) or 0 (x, side)."""
    from mjgear.units import MM_PER_M

    axis.cla()
    for name, points in frame.members.items():
        axis.plot(points[:, horizontal] * MM_PER_M, points[:, 2] * MM_PER_M, color="0.55", lw=2.5, zorder=1)
    for name, points in frame.hinge_points.items():
        colors = strain_rgba(strain_by_member[name], max_strain)
        axis.scatter(points[:, horizontal] * MM_PER_M, points[:, 2] * MM_PER_M, c=colors, s=28, zorder=3,
                     edgecolors="k", linewidths=0.3)
    belly = frame.belly[np.argsort(frame.belly[:, horizontal])]
    axis.plot(belly[:, horizontal] * MM_PER_M, belly[:, 2] * MM_PER_M, color="C0", lw=4, alpha=0.5, label="belly")
    axis.axhline(0.0, color="k", lw=1)
    axis.set_aspect("equal")
    axis.set_xlabel(("x" if horizontal == 0 else "y") + " [mm]")
    axis.set_ylabel("z [mm]")
    axis.set_title(title, fontsize=9)


def _strain_by_member(hinge_member: np.ndarray, strain: np.ndarray) -> dict:
    return {str(name): strain[hinge_member == name] for name in dict.fromkeys(hinge_member)}


def _trace(axis, time_ms, load_factor, now_ms) -> None:
    axis.cla()
    axis.plot(time_ms, load_factor, color="C0")
    axis.axvline(now_ms, color="C3")
    axis.set_xlabel("time [ms]")
    axis.set_ylabel("load factor [-]")
    axis.grid(True, alpha=0.3)


def _layout(max_strain: float, *, figsize: tuple[float, float] = (12.0, 6.6), views: float = 1.3):
    """Front and side views over the load-factor trace, with the strain colour bar;
    ``views`` is the views' height relative to the trace's."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    figure = plt.figure(figsize=figsize, dpi=80)
    grid = figure.add_gridspec(2, 3, width_ratios=(1.25, 1.0, 0.05), height_ratios=(views, 1.0))
    front = figure.add_subplot(grid[0, 0])
    side = figure.add_subplot(grid[0, 1])
    trace = figure.add_subplot(grid[1, 0:2])
    bar = figure.add_subplot(grid[0, 2])  # beside the views it colours, not the trace
    mappable = ScalarMappable(norm=Normalize(0.0, max_strain * 1e6 / 0.9), cmap=STRAIN_COLORMAP)
    figure.colorbar(mappable, cax=bar, label="outer-fibre bending strain [µε]")
    return figure, front, side, trace


def draw_animation_frame(axes, frame_data: dict) -> None:
    """One animation frame: front and side views (drawn or rendered images), load-factor trace."""
    front, side, trace = axes
    images = frame_data.get("images")
    if images is None:
        strain = _strain_by_member(frame_data["hinge_member"], frame_data["strain"])
        _draw_gear(front, frame_data["frame"], strain, frame_data["max_strain"], horizontal=1, title="front view")
        _draw_gear(side, frame_data["frame"], strain, frame_data["max_strain"], horizontal=0, title="side view")
    else:
        for axis, image, title in ((front, images[0], "front view (MuJoCo)"), (side, images[1], "side view (MuJoCo)")):
            axis.cla()
            axis.imshow(image)
            axis.set_axis_off()
            axis.set_title(title, fontsize=9)
    _trace(trace, frame_data["time_ms"], frame_data["load_factor"], frame_data["now_ms"])
    trace.set_title(frame_data["title"], fontsize=9)


def write_animation(frames: list[dict], path: str | os.PathLike[str], *, fps: float, max_strain: float,
                    progress: Callable[[int, int], None] | None = None) -> Path:
    """Write frames (see :func:`draw_animation_frame`) as a GIF (Pillow) or an MP4 (ffmpeg);
    ``progress(done, total)`` is called after each frame."""
    from matplotlib import animation

    path = Path(path)
    figure, front, side, trace = _layout(max_strain)
    if path.suffix.lower() == ".mp4":
        if not animation.FFMpegWriter.isAvailable():
            plt.close(figure)
            raise ValueError(f"writing {path.name} needs ffmpeg, which is not installed; write a .gif instead.")
        writer = animation.FFMpegWriter(fps=fps)
    elif path.suffix.lower() == ".gif":
        writer = animation.PillowWriter(fps=fps)
    else:
        plt.close(figure)
        raise ValueError(f"output must end in .gif or .mp4; got {path.name!r}.")
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.name}.tmp{path.suffix}")
    with writer.saving(figure, str(temporary), dpi=80):
        for done, frame_data in enumerate(frames, start=1):
            draw_animation_frame((front, side, trace), frame_data)
            writer.grab_frame()
            if progress is not None:
                progress(done, len(frames))
    plt.close(figure)
    os.replace(temporary, path)
    return path


def plot_frame(frame_data: dict, path: str | os.PathLike[str], *, max_strain: float) -> Path:
    """A still of one animation frame (PNG), larger than a frame: a figure for a report."""
    figure, front, side, trace = _layout(max_strain, figsize=(15.0, 10.0), views=2.2)
    draw_animation_frame((front, side, trace), frame_data)
    return _save(figure, path)


# --------------------------------------------------------------------------- optimization
STAGE_FAMILIES = {"tr": "trust-region steps", "restart": "restarts", "sqp": "SQP iterations",
                  "screening": "surrogate screening", "doe": "space-filling start", "stencil": "stencil", "start": "start",
                  "verify": "re-verification", "feasibility": "feasibility", "noise": "noise probe"}
"""A run's stages by kind ("tr 3" → "trust-region steps"), one colour each in history.png."""


def stage_family(stage: str) -> str:
    """The kind of step of an optimization stage's name ("tr 3", "restart 4", "verify")."""
    head = stage.split(" ", 1)[0].rstrip("0123456789")
    return STAGE_FAMILIES.get(head, stage)


def plot_optimization(result, problem, directory: str | os.PathLike[str]) -> list[Path]:
    """Figures of an optimization run (PNG) in ``directory``.

    ``history.png``: objective and constraint violation of every evaluated design, by
    stage (the paper's Figs. 10a/12a); ``load_factor.png``: load factor vs time, initial
    and best design (Fig. 10b); ``strain.png``: peak strain along the left half of each
    member, initial and best (Figs. 11/14); ``variables.png``: the design variables of the
    best-so-far design, normalized to their bounds (Fig. 13).
    """
    from mjgear.units import MICROSTRAIN_PER_STRAIN, MM_PER_M

    directory = Path(directory)
    paths = []
    records = result.history
    index = np.arange(len(records))
    objective = np.array([r.objective for r in records], dtype=float)
    violation = np.array([r.violation for r in records], dtype=float)
    feasible = np.array([r.feasible for r in records])
    stages = [r.stage for r in records]

    from mjgear.units import display_unit

    factor, unit = display_unit(problem.objective)
    objective = objective * factor
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(10.5, 6.5), sharex=True)
    families = [stage_family(s) for s in stages]  # "tr 3" and "restart 4": one colour per kind of step
    for k, family in enumerate(dict.fromkeys(families)):
        mask = np.array([f == family for f in families])
        if (mask & feasible).any():
            top.plot(index[mask & feasible], objective[mask & feasible], "o", ms=4, color=f"C{k % 10}",
                     label=f"{family} (feasible)")
    if (~feasible).any():
        top.plot(index[~feasible], objective[~feasible], "x", ms=4, color="0.6", label="infeasible")
    best_so_far = np.minimum.accumulate(np.where(feasible, objective, np.inf))
    top.step(index, np.where(np.isfinite(best_so_far), best_so_far, np.nan), "k", where="post", label="best feasible")
    top.set_ylabel(f"{problem.objective.replace('_', ' ')} [{unit}]")
    top.set_title(f"{problem.name}: every drop evaluation (x: infeasible)")
    top.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)  # beside the data
    bottom.semilogy(index, np.where(violation > 0, violation, np.nan), ".", color="C3")
    bottom.set_ylabel("constraint violation Σ max(0, −margin) [-]")
    bottom.set_xlabel("evaluation")
    for axis in (top, bottom):
        axis.grid(True, alpha=0.3)
    figure.tight_layout()
    paths.append(_save(figure, directory / "history.png"))

    pairs = [("initial", result.initial), ("best", result.best)]
    figure, axis = plt.subplots(figsize=(8, 4.2))
    for label, evaluation in pairs:
        if evaluation.evaluations and evaluation.evaluations[0].ok:
            m = evaluation.evaluations[0].metrics
            axis.plot(np.array(m["trace_time"]) * 1e3, m["trace_load_factor"],
                      label=f"{label}: n = {evaluation.evaluations[0].value('load_factor'):.2f}")
    axis.set_xlabel("time [ms]")
    axis.set_ylabel("load factor (CFC 60) [g]")
    axis.set_title(f"{problem.name}: first drop case")
    axis.grid(True, alpha=0.3)
    axis.legend()
    paths.append(_save(figure, directory / "load_factor.png"))

    figure, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for axis, member in zip(axes, ("fwd", "rear")):
        for label, evaluation in pairs:
            if evaluation.evaluations and evaluation.evaluations[0].ok:
                m = evaluation.evaluations[0].metrics
                axis.plot(np.array(m[f"strain_{member}_arc_length"]) * MM_PER_M,
                          np.array(m[f"strain_{member}"]) * MICROSTRAIN_PER_STRAIN, "o-", ms=3, label=label)
    for axis, title in zip(axes, ("forward cross member", "rear cross member")):
        axis.set_title(f"{title}: peak strain over the drop")
    limits = [c.upper for c in problem.constraints if c.metric == "max_strain" and math.isfinite(c.upper)]
    for axis in axes:  # the problem's own strain limit, not the paper's unless it is the problem's
        for upper in limits:
            axis.axhline(upper * MICROSTRAIN_PER_STRAIN, color="C3", ls="-.", lw=1.2,
                         label=f"the problem's limit {upper * MICROSTRAIN_PER_STRAIN:,.0f} µε")
    paths.append(_finish_strain_figure(figure, axes, ("forward", "rear"), "peak outer-fibre strain [µε]",
                                       directory / "strain.png", paper_limit=False))

    figure, axis = plt.subplots(figsize=(9, 4.6))
    best_x, best_value, rows = None, np.inf, []
    for r in records:
        if r.feasible and r.objective < best_value:
            best_value, best_x = r.objective, r.x
        rows.append(problem.to_unit(best_x if best_x is not None else records[0].x))
    rows = np.array(rows)
    for j, name in enumerate(problem.variables):
        scale, unit = display_unit(name, problem.variable_unit(name))
        low, high = problem.lower[j] * scale, problem.upper[j] * scale
        axis.plot(index, rows[:, j], lw=1.2, label=f"{name}: {low:.4g}–{high:.4g} {unit}".rstrip())
    axis.set_xlabel("evaluation")
    axis.set_ylabel("best feasible design, (x − low)/(high − low) [-]")
    axis.set_title(f"{problem.name}: design variables of the best design so far (legend: their bounds)")
    axis.set_ylim(-0.05, 1.05)
    axis.grid(True, alpha=0.3)
    axis.legend(fontsize=6, ncol=3, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    paths.append(_save(figure, directory / "variables.png"))
    return paths


# --------------------------------------------------------------------------- certification
def plot_certification(certification, directory: str | os.PathLike[str]) -> list[Path]:
    """The certification report's figures (PNG) in ``directory``: every case's load factor
    and worst strain against its limits (``certification_cases.png``), the FAR 27.725
    attitude sweep (``certification_attitudes.png``) and the strains along the four half
    members in the case nearest its failure strain (``certification_strain.png``)."""
    from mjgear.units import MM_PER_M

    directory = Path(directory)
    outcomes = certification.outcomes
    paths = []
    labels = [f"{o.spec.title}, {o.spec.mass:.0f} kg" + (f", cg {o.spec.cg_x * MM_PER_M:+.0f} mm" if o.spec.cg_x else "")
              for o in outcomes]
    y = np.arange(len(outcomes))
    figure, (left, right) = plt.subplots(1, 2, figsize=(12, 0.32 * len(outcomes) + 1.8), sharey=True)
    left.barh(y, [o.metrics.load_factor for o in outcomes], color=[_verdict_color(o, ("load_factor",)) for o in outcomes])
    left.set_xlabel("load factor n = F_z/W + L [-]")
    if certification.settings.limit_load_factor is not None:
        left.axvline(certification.settings.limit_load_factor, color="k", ls="--", label="declared limit (27.473)")
        left.legend(loc="lower right", fontsize=8)
    strains = np.array([o.metrics.max_strain for o in outcomes]) * MICROSTRAIN_PER_STRAIN
    right.barh(y, strains, color=[_verdict_color(o, ("failure_strain_ratio", "max_strain")) for o in outcomes])
    failure_material = _weakest_cross_member_material(certification)
    failure = float(failure_material.failure_strain)
    if np.isfinite(failure):
        right.axvline(failure * MICROSTRAIN_PER_STRAIN, color="k", ls="--",
                      label=f"{failure_material.name} failure strain")
        right.legend(loc="lower right", fontsize=8)
    right.set_xlabel("worst strain, hinges and element edges [µε]")
    left.set_yticks(y, labels, fontsize=8)
    left.invert_yaxis()
    for axis in (left, right):
        axis.grid(True, axis="x", alpha=0.3)
    figure.suptitle(f"{certification.design.name}: every case (green: passes; red: fails on this panel's limit; "
                    "orange: fails on another)", fontsize=11)
    figure.tight_layout()
    paths.append(_save(figure, directory / "certification_cases.png"))

    limit = [o for o in outcomes if o.spec.rule == "27.725"]
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6.2), sharex=True)
    names = list(dict.fromkeys(o.spec.title.removeprefix("limit drop, ") for o in limit))
    points = sorted({(o.spec.mass, o.spec.cg_x) for o in limit})
    width = 0.8 / len(points)
    for k, (mass, cg_x) in enumerate(points):
        group = {o.spec.title.removeprefix("limit drop, "): o for o in limit if (o.spec.mass, o.spec.cg_x) == (mass, cg_x)}
        x = np.arange(len(names)) + (k - 0.5 * (len(points) - 1)) * width
        label = f"{mass:.0f} kg" + (f", cg {cg_x * MM_PER_M:+.0f} mm" if len({c for _, c in points}) > 1 else "")
        top.bar(x, [group[n].metrics.load_factor for n in names], width=width, label=label)
        bottom.bar(x, [group[n].metrics.max_strain * MICROSTRAIN_PER_STRAIN for n in names], width=width, label=label)
    top.set_ylabel("load factor [-]")
    bottom.set_ylabel("worst strain [µε]")
    bottom.set_xticks(np.arange(len(names)), names, rotation=20, ha="right", fontsize=8)
    top.set_title("FAR 27.725 limit drops: the attitude sweep", fontsize=10)
    for axis in (top, bottom):
        axis.grid(True, axis="y", alpha=0.3)
        axis.legend(fontsize=8)
    figure.tight_layout()
    paths.append(_save(figure, directory / "certification_attitudes.png"))

    governing = certification.governing().get("failure_strain_ratio")  # the case nearest its failure strain
    if governing is not None:
        m = governing.metrics
        figure, axis = plt.subplots(figsize=(9, 4.2))
        for member, style in (("fwd_L", dict(color="C0")), ("fwd_R", dict(color="C0", ls="--")),
                              ("rear_L", dict(color="C1")), ("rear_R", dict(color="C1", ls="--"))):
            s, strain = m.strain_distributions[member]
            axis.plot(s * MM_PER_M, strain * MICROSTRAIN_PER_STRAIN, label=member_label(member), **style)
        if np.isfinite(failure):
            axis.axhline(failure * MICROSTRAIN_PER_STRAIN, color="k", ls="--", label="failure strain")
        axis.set_xlabel("arc length from the centre [mm]")
        axis.set_ylabel("max strain over the case [µε]")
        reading = "reaches its failure strain, the strains up to that instant" if m.failed_at_failure_strain else f"{m.max_strain * MICROSTRAIN_PER_STRAIN:,.0f} µε"
        axis.set_title(f"nearest the failure strain: {governing.spec.title}, {governing.spec.mass:.0f} kg\n"
                       f"({member_label(m.governing_member)}: {reading})", fontsize=10)
        axis.grid(True, alpha=0.3)
        axis.legend(fontsize=8)
        figure.tight_layout()
        paths.append(_save(figure, directory / "certification_strain.png"))
    return paths


def _verdict_color(outcome, names: tuple[str, ...]) -> str:
    """A case's bar colour on a panel of the limits ``names``: red if it fails one of them,
    orange if it fails another limit, green if it passes."""
    if any(not c.passed for c in outcome.checks if c.name in names):
        return "C3"
    return "C2" if outcome.passed else "C1"


def member_label(member: str) -> str:
    from mjgear.simulation.metrics import member_title

    return member_title(member)


def _weakest_cross_member_material(certification):
    """The cross tubes' material with the smaller failure strain (the strain plot's line)."""
    from mjgear.gear.geometry import gear_geometry

    members = gear_geometry(certification.design).members
    return min((members["fwd_L"].material, members["rear_L"].material), key=lambda m: m.failure_strain)


CONVERGENCE_UNITS = {"load_factor": (1.0, "g"), "max_strain": (MICROSTRAIN_PER_STRAIN, "µε"),
                     "strain_variation": (MICROSTRAIN_PER_STRAIN, "µε")}
"""Display scale and unit of the mesh study's metrics (the rest are lengths, in mm)."""


METRIC_WORDS = {
    "load_factor": "load factor n", "ground_load_factor": "ground load factor", "deflection_fwd": "compression, forward",
    "deflection_rear": "compression, rear", "delta_deflection": "compression difference Δδ", "clearance": "clearance",
    "max_strain": "max strain", "strain_average": "strain average ε_AVE", "strain_variation": "strain variation f_Δε",
    "residual_deflection_fwd": "residual set, forward", "residual_deflection_rear": "residual set, rear",
    "efficiency": "efficiency η", "margin_of_safety": "margin of safety", "peak_ground_force": "peak ground reaction",
}
"""A metric's name in words, for figure titles (the files keep the names)."""


def plot_convergence(result, path: str | os.PathLike[str], *, title: str = "") -> Path:
    """A mesh study (:class:`mjgear.simulation.convergence.ConvergenceResult`): each metric against the
    element length, with its extrapolated value and the coarse mesh's GCI band."""
    names = list(result.metrics)
    columns = 3
    rows = (len(names) + columns - 1) // columns
    figure, axes = plt.subplots(rows, columns, figsize=(11.0, 2.9 * rows), squeeze=False)
    h = 1e3 * np.array(result.element_lengths)
    for ax, name in zip(axes.flat, names):
        m = result.metrics[name]
        scale, unit = CONVERGENCE_UNITS.get(name, (1e3, "mm"))
        values = scale * np.array(m.values)
        ax.plot(h, values, "o-", color="C0", label="mesh")
        if np.isfinite(m.half_step_value):
            ax.plot([h[0]], [scale * m.half_step_value], "s", color="C2", mfc="none", label="half step")
        if np.isfinite(m.extrapolated):
            ext = scale * m.extrapolated
            ax.axhline(ext, color="C1", lw=0.9, ls="--", label="converged (extrapolated, or the finest)")
            band = scale * m.gci
            ax.fill_between([0.0, 1.05 * h[0]], ext - band, ext + band, color="C1", alpha=0.12, lw=0,
                            label="GCI of the coarse mesh")
        order = f", p = {m.observed_order:.2f}" if np.isfinite(m.observed_order) else ""
        ax.set_title(f"{METRIC_WORDS.get(name, name.replace('_', ' '))}\n{m.behaviour}{order}, GCI "
                     f"{100 * m.relative_gci:.2f} %", fontsize=9)
        ax.set_xlim(0.0, 1.05 * h[0])
        ax.set_xlabel("element length [mm]", fontsize=8)
        ax.set_ylabel(unit, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(names):]:
        ax.axis("off")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="lower center", ncol=4, fontsize=8, frameon=False)
    figure.suptitle(title or "mesh convergence", fontsize=11)
    figure.tight_layout(rect=(0, 0.04, 1, 0.97))
    return _save(figure, path)
