"""Replaying, rendering and viewing drops: gear positions from recorded ``qpos``,
MuJoCo's off-screen renderer and its interactive viewer."""

from __future__ import annotations

import math

from collections.abc import Callable
from dataclasses import dataclass, field

import mujoco
import numpy as np
import numpy.typing as npt

from mjgear.simulation.cases import DropCase
from mjgear.simulation.controller import control_callback
from mjgear.model.mjcf import GeneratedModel
from mjgear.simulation.runner import start_drop

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class GearFrame:
    """Positions of the gear at one sample, for drawing.

    Attributes
    ----------
    members : dict of str -> ndarray, shape (n_points, 3)
        Polyline of every tube (hinge sites in arc-length order, plus its ends) [m].
    hinge_points : dict of str -> ndarray, shape (n_hinges, 3)
        Hinge positions of every tube [m], in arc-length order (the history's order).
    belly : ndarray, shape (4, 3)
        Fuselage reference points [m].
    cg : ndarray, shape (3,)
    """

    members: dict[str, FloatArray] = field(repr=False)
    hinge_points: dict[str, FloatArray] = field(repr=False)
    belly: FloatArray = field(repr=False)
    cg: FloatArray = field(repr=False)


def replay_frames(xml: str, qpos: FloatArray, hinge_member: npt.NDArray[np.str_]) -> list[GearFrame]:
    """Gear positions for each row of ``qpos`` (shape (n_frames, nq)) of the model ``xml``."""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    members = list(dict.fromkeys(str(m) for m in hinge_member))
    hinge_sites = {}
    for name in members:
        count = int(np.sum(hinge_member == name))
        hinge_sites[name] = np.array([model.site(f"{name}_h{k:02d}").id for k in range(count)])
    end_sites = {}
    for name in members:
        if not name.startswith("skid"):
            prefix, side = name.split("_")
            end_sites[name] = model.site(f"{prefix}_{side}_end").id
    belly = np.array([model.site(f"belly_{i}").id for i in range(4)])
    cg = model.site("cg").id
    frames = []
    for row in qpos:
        data.qpos[:] = row
        mujoco.mj_kinematics(model, data)
        polylines, hinges = {}, {}
        for name in members:
            points = data.site_xpos[hinge_sites[name]].copy()
            hinges[name] = points
            if name in end_sites:
                points = np.vstack([points, data.site_xpos[end_sites[name]]])
            polylines[name] = points
        # join the halves of each cross member at its centre
        for prefix in ("fwd", "rear"):
            left, right = f"{prefix}_L", f"{prefix}_R"
            if left in polylines and right in polylines:
                centre = 0.5 * (hinges[left][0] + hinges[right][0])
                polylines[left] = np.vstack([centre, polylines[left]])
                polylines[right] = np.vstack([centre, polylines[right]])
        frames.append(GearFrame(polylines, hinges, data.site_xpos[belly].copy(), data.site_xpos[cg].copy()))
    return frames


def offscreen_unavailable() -> str:
    """Why MuJoCo's off-screen renderer cannot run in this process, or "" if it may.

    MuJoCo picks its OpenGL backend when ``mujoco`` is imported (``MUJOCO_GL``; GLFW by
    default). GLFW needs a display: without one, creating a renderer aborts the whole process
    (not an exception), so it is not tried. EGL and OSMesa run headless; their own failures are
    exceptions, caught by :func:`render_offscreen`."""
    import os
    import sys

    backend = getattr(mujoco, "GLContext", None)  # what mujoco's import chose (MuJoCo 3 and 4)
    module = getattr(backend, "__module__", "")
    if backend is None:
        return "MuJoCo was imported with MUJOCO_GL disabled"
    headless = sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    if module.endswith("glfw") and headless:
        return "MuJoCo chose GLFW, which needs a display, and there is none"
    return ""


def render_offscreen(
    xml: str,
    qpos: FloatArray,
    geom_rgba: FloatArray,
    *,
    width: int = 640,
    height: int = 400,
    progress: Callable[[int, int], None] | None = None,
) -> list[tuple[npt.NDArray[np.uint8], npt.NDArray[np.uint8]]]:
    """Front and side views rendered by MuJoCo's own off-screen renderer.

    Parameters
    ----------
    qpos : ndarray, shape (n_frames, nq)
    geom_rgba : ndarray, shape (n_frames, ngeom, 4)
        Colour of every geom in every frame (strain colours).
    progress : callable, optional
        ``progress(done, total)`` after each rendered frame.

    Raises
    ------
    RuntimeError
        When no OpenGL backend is available (``MUJOCO_GL`` = egl or osmesa).
    """
    why = offscreen_unavailable()
    if why:
        raise RuntimeError(f"MuJoCo's off-screen renderer is unavailable ({why}); set MUJOCO_GL=egl or osmesa "
                           "before mujoco is imported.")
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    try:
        renderer = mujoco.Renderer(model, height=height, width=width)
    except Exception as error:  # noqa: BLE001 - any GL failure means: no renderer here
        raise RuntimeError(f"MuJoCo's off-screen renderer is unavailable ({error}); set MUJOCO_GL=egl or osmesa.") from error
    images = []
    option = mujoco.MjvOption()
    option.sitegroup[:] = 0  # the sites (CG, belly points, hinge markers) are bookkeeping, not parts
    try:
        data.qpos[:] = qpos[0]
        mujoco.mj_forward(model, data)
        cameras = _gear_cameras(model, data, width / height)
        for row, rgba in zip(qpos, geom_rgba):
            data.qpos[:] = row
            mujoco.mj_forward(model, data)
            model.geom_rgba[:] = rgba
            views = []
            for camera in cameras:
                renderer.update_scene(data, camera=camera, scene_option=option)
                views.append(renderer.render().copy())
            images.append((views[0], views[1]))
            if progress is not None:
                progress(len(images), len(qpos))
    finally:
        renderer.close()
    return images


FIELD_OF_VIEW = 45.0
"""MuJoCo's default vertical field of view of a free camera [deg]."""
FRAME_MARGIN = 1.35
"""The views show the gear's extent times this [-]."""


def _gear_cameras(model: mujoco.MjModel, data: mujoco.MjData, aspect: float) -> tuple[mujoco.MjvCamera, ...]:
    """The front camera (looking aft along −x) and the side camera (looking along +y), each
    at the distance that fits the gear's tubes and skids (not the fuselage box above them)
    into the frame of ``aspect`` (width / height) with FRAME_MARGIN, the nearest parts included."""
    parts = [g for g in range(model.ngeom) if model.geom(g).name.startswith(("fwd_", "rear_", "skid_"))]
    points = data.geom_xpos[parts] if parts else data.geom_xpos
    low, high = points.min(axis=0), points.max(axis=0)
    centre = 0.5 * (low + high)
    extent = high - low  # [m]: x (skid length), y (tread), z (height)
    visible = 2.0 * math.tan(math.radians(0.5 * FIELD_OF_VIEW))  # frame height per metre of distance
    cameras = []
    for azimuth, across, depth in ((180.0, extent[1], extent[0]), (270.0, extent[0], extent[1])):
        camera = mujoco.MjvCamera()
        camera.lookat[:] = centre
        fit = max(FRAME_MARGIN * across / (visible * aspect), FRAME_MARGIN * extent[2] / visible)
        camera.distance = fit + 0.5 * depth  # the nearest parts fit too
        camera.azimuth = azimuth
        camera.elevation = -8.0
        cameras.append(camera)
    return tuple(cameras)


def view_drop(design, case: DropCase, generated: GeneratedModel) -> None:
    """Run the drop in MuJoCo's interactive viewer with the plastic hinge callback active."""
    import mujoco.viewer

    model = generated.compile()
    data = mujoco.MjData(model)
    controller = start_drop(model, data, generated, design, case)
    with control_callback(controller):
        mujoco.viewer.launch(model, data)


def geom_names(xml: str) -> tuple[list[str], FloatArray]:
    """Names and default RGBA of the geoms of a model, in MuJoCo's order."""
    model = mujoco.MjModel.from_xml_string(xml)
    return [model.geom(g).name for g in range(model.ngeom)], model.geom_rgba.copy()
