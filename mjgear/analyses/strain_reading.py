"""The largest strain of a pushover's or a member drop's state, hinges and element edges, as a
drop reads it (:class:`mjgear.simulation.metrics.StrainReader` on a model and its hinge controller)."""

from __future__ import annotations

import mujoco
import numpy as np
import numpy.typing as npt

from mjgear.simulation.controller import PlasticHingeController
from mjgear.gear.edge_sections import steps_and_loads
from mjgear.simulation.metrics import StrainReader
from mjgear.model.mjcf import GeneratedModel

FloatArray = npt.NDArray[np.float64]


def strain_reader(generated: GeneratedModel, controller: PlasticHingeController) -> StrainReader:
    """The :class:`~mjgear.simulation.metrics.StrainReader` of a pushover or member-drop model: its
    hinges, and the edges of every member but the skids, each connected end a load point
    (the gear's cross members at the centre and the saddle, a member rig at its supports,
    drive and ground shoe)."""
    hinges = generated.hinges
    steps, loads = steps_and_loads(generated.discretizations)
    law = controller.law
    return StrainReader(
        hinge_member=np.array(hinges.member), hinge_arc_length=hinges.arc_length, hinge_length=hinges.element_length,
        steps=steps, loads=loads, backbone_moment=law.moment_table,
        backbone_strain=law.backbone_outer_strain(controller.flexibility), edges=generated.edge_backbones,
        yield_strain=[float(c.outer_strain(c.yield_curvature)) for c in hinges.curves],
        failure_strain=[float(c.outer_strain(c.failure_curvature)) for c in hinges.curves],
    )


def hinge_moments(controller: PlasticHingeController, data: mujoco.MjData) -> FloatArray:
    """Bending moment magnitude of every hinge [N·m]: k_e |θ − θ_p| over both bending axes."""
    elastic = controller.bending_rotation(data) - controller.state.plastic_rotation
    return controller.law.bending_stiffness * np.hypot(elastic[0], elastic[1])
