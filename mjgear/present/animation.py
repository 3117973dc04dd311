"""Seeing a landing: animation frames of a drop, rendered by MuJoCo or drawn by matplotlib.

MuJoCo's own off-screen renderer is used where an OpenGL backend is available (EGL or
OSMesa, chosen with ``MUJOCO_GL``); otherwise the same frames are drawn with
matplotlib from the replayed positions. Either way the figure shows the front view
(the paper's Fig. 4 idea) and the side view with hinges coloured by strain, and the
load-factor trace with a moving time marker.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mjgear.present import plots
from mjgear.simulation.drop import DropResult
from mjgear.simulation.metrics import filtered_ground_force
from mjgear.present.render import geom_names, render_offscreen, replay_frames

RENDERERS = ("auto", "mujoco", "matplotlib")


@dataclass(frozen=True)
class AnimationInfo:
    """What :func:`animate` produced."""

    path: Path
    n_frames: int
    renderer: str
    wall_time: float


def _frame_indices(result: DropResult, n_frames: int) -> np.ndarray:
    n = result.history.time.size
    return np.unique(np.linspace(0, n - 1, min(n_frames, n)).round().astype(int))


def _geom_colours(result: DropResult, strain_rows: np.ndarray) -> np.ndarray:
    """Per-frame geom RGBA: each tube segment coloured by the larger strain of its hinges."""
    h = result.history
    names, base = geom_names(result.xml)
    max_strain = float(h.strain.max())
    colours = np.repeat(base[None], strain_rows.shape[0], axis=0)
    members = {str(m): np.flatnonzero(h.hinge_member == m) for m in dict.fromkeys(h.hinge_member)}
    for g, name in enumerate(names):
        if "_g" not in name:
            continue
        member, _, index = name.rpartition("_g")
        if member not in members or not index.isdigit():
            continue
        hinges = members[member]
        j = int(index)
        adjacent = [k for k in (j - 1, j) if 0 <= k < hinges.size]
        strain = strain_rows[:, hinges[adjacent]].max(axis=1)
        colours[:, g] = plots.strain_rgba(strain, max_strain)
    return colours


def frame_data(result: DropResult, indices: np.ndarray, *, renderer: str = "auto",
               progress: Callable[[int, int], None] | None = None) -> tuple[list[dict], str]:
    """The data of each frame and the renderer used ("mujoco" or "matplotlib");
    ``progress(done, total)`` after each frame MuJoCo renders."""
    if renderer not in RENDERERS:
        raise ValueError(f"renderer must be one of {', '.join(repr(r) for r in RENDERERS)}; got {renderer!r}.")
    h = result.history
    load_factor = filtered_ground_force(h) / h.weight + h.lift / h.weight
    title = f"{result.design.name}, {result.design.mass:.0f} kg, {result.case.sink_speed:.2f} m/s: " + plots.record_note(result)
    common = dict(time_ms=h.time * 1e3, load_factor=load_factor, max_strain=float(h.strain.max()),
                  hinge_member=h.hinge_member, title=title)
    images = None
    used = "matplotlib"
    if renderer in ("auto", "mujoco"):
        try:
            colours = _geom_colours(result, h.strain[indices])
            images = render_offscreen(result.xml, h.qpos[indices], colours, progress=progress)
            used = "mujoco"
        except RuntimeError:
            if renderer == "mujoco":
                raise
    frames = replay_frames(result.xml, h.qpos[indices], h.hinge_member) if images is None else [None] * len(indices)
    data = []
    for k, index in enumerate(indices):
        item = dict(common, frame=frames[k], strain=h.strain[index], now_ms=float(h.time[index] * 1e3))
        if images is not None:
            item["images"] = images[k]
        data.append(item)
    return data, used


def whole_gear(result: DropResult) -> DropResult:
    """``result`` on the full model: a drop that ran on the half model by symmetry is run
    again with ``symmetry="full"`` (the same answer within 0.05 %, tests/test_drop.py), so that
    pictures show both halves of the gear."""
    if not result.history.half_model:
        return result
    from mjgear.simulation.drop import drop

    return drop(result.design, dataclasses.replace(result.case, symmetry="full"))


def animate(result: DropResult, path: str | Path, *, n_frames: int = 90, fps: float = 15.0,
            renderer: str = "auto", progress: Callable[[str, int, int], None] | None = None) -> AnimationInfo:
    """Write the animation of a drop to ``path`` (.gif, or .mp4 where ffmpeg exists); a
    half-model drop is animated from its full-model run (:func:`whole_gear`).

    ``progress(stage, done, total)`` reports the work as it goes: stage "full model" (0 of
    1, then 1 of 1) while a half-model drop is run again whole, "rendering" per frame MuJoCo
    renders, "writing" per frame written.
    """
    def report(stage: str) -> Callable[[int, int], None] | None:
        return None if progress is None else (lambda done, total: progress(stage, done, total))

    start = time.perf_counter()
    if result.history.half_model and progress is not None:
        progress("full model", 0, 1)
    result = whole_gear(result)
    if progress is not None:
        progress("full model", 1, 1)
    indices = _frame_indices(result, n_frames)
    data, used = frame_data(result, indices, renderer=renderer, progress=report("rendering"))
    written = plots.write_animation(data, path, fps=fps, max_strain=float(result.history.strain.max()),
                                    progress=report("writing"))
    return AnimationInfo(written, len(indices), used, time.perf_counter() - start)


def peak_load_still(result: DropResult, path: str | Path, *, renderer: str = "auto") -> Path:
    """A still of the gear at the instant of peak load (front and side views, strain colours;
    a half-model drop from its full-model run, :func:`whole_gear`)."""
    result = whole_gear(result)
    force = filtered_ground_force(result.history)
    impact = result.history.phase == 0
    peak = int(np.argmax(np.where(impact, force, -np.inf)))
    data, _ = frame_data(result, np.array([peak]), renderer=renderer)
    return plots.plot_frame(data[0], path, max_strain=float(result.history.strain.max()))
