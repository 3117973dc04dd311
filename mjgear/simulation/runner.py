"""The drop: a generated gear model run in MuJoCo from touchdown, with the plastic hinge
and damper callback (:mod:`mjgear.simulation.controller`), recorded into a :class:`DropHistory`.

One drop is: touchdown (:func:`start_drop`), the impact (:func:`run_drop` steps MuJoCo,
:class:`EnergyLedger` books the work of every force, :class:`Recorder` samples the
state), then the residual deflections, either from a static solve of the unloaded gear
(:mod:`mjgear.simulation.unloading`, the default) or from a dynamic unloading.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import replace

import mujoco
import numpy as np
import numpy.typing as npt

from mjgear.kernels import loop as _loop

from mjgear.kernels import native as _native
from mjgear.simulation.cases import DropCase
from mjgear.simulation.controller import DropController, control_callback, hinge_strain
from mjgear.gear.edge_sections import steps_and_loads
from mjgear.errors import NumericalInstabilityError, SimulationError, WeldInstabilityError, mujoco_diverged
from mjgear.simulation.friction import NO_FLOATS, NO_INDEX, contact_capacity
from mjgear.simulation.history import (ENERGY_TERMS, RECORD_INTERVAL, DropHistory, energy_error, energy_scale,
                                      unloading_window)
from mjgear.model.mjcf import WELD_TIMECONST_STEPS, GeneratedModel
from mjgear.units import STANDARD_GRAVITY
from mjgear.simulation.unloading import settled_corner_height
from mjgear.errors import UnloadingFailedWarning

FloatArray = npt.NDArray[np.float64]

MAX_IMPACT_DURATION = 1.0
"""Longest impact phase before unloading [s]."""
UNLOAD_RAMP = 0.05
"""Dynamic unloading: time over which the lift is ramped from L·W to W [s]."""
UNLOAD_HOLD = 0.07
"""Dynamic unloading: shortest settling time after the ramp; residuals are averaged over
its last RESIDUAL_WINDOW [s]."""
UNLOAD_MAX_HOLD = 2.0
"""Dynamic unloading: longest settling time after the ramp [s] (the hold ends sooner once
the attachments move by less than SETTLED_SPREAD over RESIDUAL_WINDOW)."""
SETTLED_SPREAD = 2.0e-5
"""Dynamic unloading: largest range of the attachment heights above the skids over the
last RESIDUAL_WINDOW of a settled gear [m]."""
UNLOAD_DAMPING_FACTOR = 10.0
"""Dynamic unloading: structural damping is raised this many times (the residual
deflection is a static quantity, so the ringing is damped out quickly)."""
LIFTOFF_FORCE = 0.01
"""Ground force below this fraction of W counts as the skids off the ground [-]."""
LIFTOFF_TIME = 0.01
"""The impact is over once the skids have been off the ground this long after the rebound [s]."""
PLASTIC_QUIET_TIME = 0.01
"""Static unloading: the impact ends once no hinge has yielded for this long [s] after
the largest compression, with the ground force below UNLOADED_FORCE_FRACTION of its peak."""
PLASTIC_QUIET_ROTATION = 1.0e-9
"""Growth of the summed accumulated plastic rotation Σα below which no hinge yields [rad]."""
UNLOADED_FORCE_FRACTION = 0.9
REBOUND_SPEED = 0.05
"""The gear rebounds once the fuselage rises faster than this after the largest compression [m/s]."""
SETTLED_SPEED = 0.02
"""A fuselage slower than this [m/s] after the largest compression, for SETTLE_TIME [s], has settled."""
SETTLE_TIME = 0.03
"""See SETTLED_SPEED [s]."""
ENERGY_ERROR_LIMIT = 0.10
"""An energy error beyond this fraction of the input stops the run as diverged."""
WELD_PUMPING_LIMIT = 0.05
"""A run that loses its energy balance while the welds have put more than this fraction of
the input in failed numerically (WeldInstabilityError), not physically."""
WELD_RETRY_FACTORS = (1.0, 0.5, 0.25)
"""Steps (fractions of the default) at which a drop whose welds went unstable is run again."""
ACCEPTED_ENERGY_ERROR = 0.005
"""A finished drop whose energy error (:func:`mjgear.simulation.history.energy_error`) is beyond this
fraction of the input is refused as numerically corrupted and run again at a smaller step
(WELD_RETRY_FACTORS). Sound drops balance within 0.01–0.06 %; on refined meshes (0.03 m
elements) a drop whose first try diverged ran to the end at half the step with a 9 % error and
241,000 µε (its hinges driven past their tables' end), and the same drop at a quarter of the
step balances within 0.013 % with 13,041 µε."""


CHECK_INTERVAL = 5.0e-3
"""The run is checked for divergence (finite state, MuJoCo's warnings, energy balance)
this often [s]."""


# =========================================================================== the model's parts
class DropSensors:
    """Where a drop model keeps what the drop reads (resolved once per model).

    In the half model (``generated.symmetric``) the right-side readings are those of
    the left side, and ``mirror`` = 2 scales the forces, energies and momentum of the
    half to the whole gear.
    """

    def __init__(self, model: mujoco.MjModel, generated: GeneratedModel, controller: DropController) -> None:
        self.half = bool(generated.symmetric)
        self.mirror = 2.0 if self.half else 1.0
        self.fuselage = model.body("fuselage").id
        if self.half:
            joints = [model.joint(f"fuselage_{n}") for n in ("x", "z", "pitch")]
            self.fuselage_qpos = np.array([int(j.qposadr[0]) for j in joints], dtype=np.intp)
            self.fuselage_dof = np.array([int(j.dofadr[0]) for j in joints], dtype=np.intp)
            self.vx_dof, self.vz_dof = int(self.fuselage_dof[0]), int(self.fuselage_dof[1])
        else:
            free = model.joint("fuselage")
            self.fuselage_qpos = int(free.qposadr[0]) + np.arange(7, dtype=np.intp)
            self.fuselage_dof = int(free.dofadr[0]) + np.arange(6, dtype=np.intp)
            self.vx_dof, self.vz_dof = int(self.fuselage_dof[0]), int(self.fuselage_dof[2])
        right = "L" if self.half else "R"
        site = lambda name: model.site(name).id  # noqa: E731
        self.attach = np.array([site("fwd_L_attach"), site(f"fwd_{right}_attach"), site("rear_attach")])
        # each forward attachment above its own leg end; the rear (one central pin) above
        # the mean of both rear leg ends
        self.end_a = np.array([site("fwd_L_end"), site(f"fwd_{right}_end"), site("rear_L_end")])
        self.end_b = np.array([site("fwd_L_end"), site(f"fwd_{right}_end"), site(f"rear_{right}_end")])
        self.belly = np.array([site(f"belly_{i}") for i in range(4)])
        # the corners of the gear (CORNERS): each member's attachment on that side (the rear's
        # one central pin for both) and that side's leg end
        self.corner_attach = np.array([site("fwd_L_attach"), site(f"fwd_{right}_attach"), site("rear_attach"),
                                       site("rear_attach")])
        self.corner_end = np.array([site("fwd_L_end"), site(f"fwd_{right}_end"), site("rear_L_end"),
                                    site(f"rear_{right}_end")])
        self.side_of_geom = np.zeros(model.ngeom, dtype=int)
        for g in range(model.ngeom):
            name = model.geom(g).name
            if name.startswith(("skid_L", "fwd_L", "rear_L")):
                self.side_of_geom[g] = 1
            elif name.startswith(("skid_R", "fwd_R", "rear_R")):
                self.side_of_geom[g] = -1
        self.roots = np.flatnonzero(model.body_parentid[1:] == 0) + 1  # the trees: fuselage (and carriers)
        self.root_mass = model.body_subtreemass[self.roots].copy()
        self.twist_qpos = controller.addresses.qpos[2]
        # other native springs (the forward span's axial compliance): elastic energy ½ k q²
        hinge_joints = {int(model.joint(n).id) for triple in generated.hinges.joint_names for n in triple}
        other = [j for j in range(model.njnt) if model.jnt_stiffness[j] > 0 and j not in hinge_joints]
        self.spring_qpos = model.jnt_qposadr[other].astype(np.intp)
        self.spring_stiffness = model.jnt_stiffness[other].copy()
        # MuJoCo's contacts are frictionless (the callback's friction law, or none): the
        # ground force is each contact's normal force (else mj_contactForce)
        self.frictionless_contacts = bool((model.geom_condim[model.geom_contype > 0] == 1).all()) and \
            bool((model.geom_condim[model.geom_conaffinity > 0] == 1).all())

    def corner_heights(self, data: mujoco.MjData) -> FloatArray:
        """Height of each corner's attachment above its leg end along the fuselage's vertical
        axis [m], shape (4,) (``DropHistory.corner_height``)."""
        up = data.xmat[self.fuselage].reshape(3, 3)[:, 2]
        return (data.site_xpos[self.corner_attach] - data.site_xpos[self.corner_end]) @ up

    def corner_heights_of(self, model: mujoco.MjModel, qpos: FloatArray) -> FloatArray:
        """:meth:`corner_heights` of recorded poses ``qpos`` (n, nq) [m], shape (n, 4)."""
        scratch = mujoco.MjData(model)
        out = np.empty((qpos.shape[0], 4))
        for i, q in enumerate(qpos):
            scratch.qpos[:] = q
            mujoco.mj_kinematics(model, scratch)
            out[i] = self.corner_heights(scratch)
        return out


def initial_pose(model: mujoco.MjModel, data: mujoco.MjData, *, pitch: float, roll: float, gap: float = 0.0) -> None:
    """Set the fuselage attitude about the CG and put the lowest skid point ``gap`` [m]
    above the ground."""
    half = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "fuselage") < 0
    if half:
        if roll != 0.0:
            raise ValueError(f"the half model cannot roll; got roll = {roll:.6g} rad.")
        # x forward, y left, z up: nose-up pitch is a rotation of −pitch about y
        data.qpos[model.joint("fuselage_pitch").qposadr[0]] = -pitch
        z_adr = int(model.joint("fuselage_z").qposadr[0])
    else:
        adr = int(model.joint("fuselage").qposadr[0])
        quat = np.zeros(4)
        # left-side-down roll is a rotation of −roll about x
        q_pitch = np.array([math.cos(-pitch / 2), 0.0, math.sin(-pitch / 2), 0.0])
        q_roll = np.array([math.cos(-roll / 2), math.sin(-roll / 2), 0.0, 0.0])
        mujoco.mju_mulQuat(quat, q_pitch, q_roll)
        data.qpos[adr + 3 : adr + 7] = quat
        z_adr = adr + 2
    mujoco.mj_kinematics(model, data)
    lowest = math.inf
    for g in range(model.ngeom):
        if model.geom_contype[g] and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE:
            axis = data.geom_xmat[g].reshape(3, 3)[:, 2] * model.geom_size[g, 1]
            centre = data.geom_xpos[g]
            lowest = min(lowest, centre[2] - abs(axis[2]) - model.geom_size[g, 0])
    data.qpos[z_adr] -= lowest - gap
    if half:
        _place_carriers(model, data)
    mujoco.mj_forward(model, data)


def _place_carriers(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """Move the half model's plane-of-symmetry carriers (world bodies ``*_sym``, see
    :func:`mjgear.model.mjcf.gear_model`) with the fuselage, so that their welds hold at touchdown."""
    fuselage = model.body("fuselage").id
    angle = float(data.qpos[model.joint("fuselage_pitch").qposadr[0]])
    shift = np.array([data.qpos[model.joint("fuselage_x").qposadr[0]], 0.0, data.qpos[model.joint("fuselage_z").qposadr[0]]])
    c, s = math.cos(angle), math.sin(angle)
    rotation = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])  # about +y
    cg0 = model.body_pos[fuselage]
    for b in range(model.nbody):
        name = model.body(b).name
        if model.body_parentid[b] != 0 or not name.endswith("_sym"):
            continue
        origin = model.body_pos[b]
        target = cg0 + shift + rotation @ (origin - cg0)
        data.qpos[model.joint(f"{name}_x").qposadr[0]] = target[0] - origin[0]
        data.qpos[model.joint(f"{name}_z").qposadr[0]] = target[2] - origin[2]
        data.qpos[model.joint(f"{name}_pitch").qposadr[0]] = angle


def start_drop(model: mujoco.MjModel, data: mujoco.MjData, generated: GeneratedModel, design, case: DropCase) -> DropController:
    """Put a drop model at touchdown (attitude, sink, forward and side speed, lift at the CG) and
    return its controller (not yet installed)."""
    controller = DropController(model, generated, rate=design.damper_rate, cutoff=design.damper_cutoff_force,
                                plastic=case.plastic)
    # Touchdown half a step of sink travel above the ground: a level skid's segments, whose
    # lowest points lie within round-off of each other, then all make contact in the first
    # step, half a step deep. On the ground itself each segment's first contact would fall
    # on the first or the second step by round-off, and a 1e-9 change of the design would
    # move the load factor by 3e-5 through the first impulse.
    gap = 0.5 * case.sink_speed * float(model.opt.timestep)
    initial_pose(model, data, pitch=case.pitch, roll=case.roll, gap=gap)
    sensors = DropSensors(model, generated, controller)
    data.qvel[sensors.vx_dof] = case.forward_speed
    if case.side_speed:
        if sensors.half:
            raise ValueError(f"the half model cannot drift sideways; got side_speed = {case.side_speed:.6g} m/s.")
        data.qvel[sensors.fuselage_dof[1]] = case.side_speed
    data.qvel[sensors.vz_dof] = -case.sink_speed
    fuselage_mass = float(model.body_mass[sensors.fuselage])  # half the drop mass in the half model
    data.xfrc_applied[sensors.fuselage, 2] = case.lift_ratio * fuselage_mass * STANDARD_GRAVITY
    mujoco.mj_forward(model, data)
    return controller


# =========================================================================== energy
class EnergyLedger:
    """The work of every force on the discrete system, booked step by step.

    The kinetic energy of MuJoCo's implicitfast step changes by h f·(v_n + v_{n+1})/2
    for each force f of the step (exactly for a constant mass matrix; its change and
    Coriolis are 0.03 J over the reference drop), so that is the work each force does.
    With f·v_{n+1} instead, the stiff contact forces, whose impulse changes the light
    skids' velocity a lot in one step, would be under-counted by ≈ h² fᵀM⁻¹f/2 a step. The
    structural damping is implicit: its force is −D v_{n+1} (D = dof_damping, the only
    velocity derivative of these models: checked here).

    Constraint work: all rows f·(J v_mid) = qfrc_constraint·v_mid; the welds' rows (the
    equality rows, MuJoCo's first ``ne``) apart: ideally none, a soft weld stores and
    loses a little; the rest is the ground contacts' (normal), to which the callback's
    friction adds its own (Jᵀ F·v_mid). The compiled step loop books it
    (:func:`mjgear.kernels.callback.after_drop_step`, which also hands the step's normal forces
    to the friction law) into ``works``.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, sensors: DropSensors, friction=None) -> None:
        if model.tendon_damping.any() or model.actuator_gainprm[:, 2].any() or model.actuator_biasprm[:, 2].any():
            raise ValueError("the drop model has tendon damping or velocity-dependent actuators: its energy "
                             "balance would not close; the dampers are forces from the control callback.")
        self.damping = model.dof_damping.copy()
        self.body_mass = model.body_mass.copy()
        self.vz_dof = sensors.vz_dof
        self.fuselage = sensors.fuselage
        self.friction = friction  # the callback's ground friction (its Jᵀ F of the step), or None
        self.kinetic0 = float(data.energy[1])
        self.potential0 = self.potential(data)
        self.works = np.zeros(5)  # damper, structural damping, contact, constraint, lift work so far [J]
        self._v_mid = np.empty(model.nv)
        self._no_friction = np.zeros(model.nv)
        self._sparse = bool(mujoco.mj_isSparse(model))

    def potential(self, data: mujoco.MjData) -> float:
        """Gravity potential of all bodies [J]."""
        return float(STANDARD_GRAVITY * self.body_mass @ data.xipos[:, 2])

    def kernel_arguments(self, qvel_before: FloatArray, qpos_before: FloatArray, h: float) -> tuple:
        """The ``ledger`` tuple of :func:`mjgear.kernels.loop.drop_steps` (step length ``h`` [s])."""
        friction = self.friction
        if friction is None:
            qfrc_friction, slots, normal = self._no_friction, NO_INDEX, NO_FLOATS
        else:
            qfrc_friction, slots, normal = friction.qfrc, friction.slots, friction.normal
        return (qvel_before, qpos_before, self.damping, self._v_mid, self.works, h, self.fuselage, self.vz_dof,
                self._sparse, self.damping.size, qfrc_friction, slots, normal)


# =========================================================================== recording
class Recorder:
    """Samples of the drop's state, taken after a step for the state it started from
    (q_n, v_n: MuJoCo's positions, contacts and forces of that step are still in ``data``).

    A sample keeps what cannot be recovered later (forces, energies booked so far, the
    plastic state, ``qpos``) in preallocated arrays; attitudes, strains, moments and hinge
    energies follow from those in :meth:`history`, vectorized.
    """

    SCALARS = ("time", "phase", "fz_left", "fz_right", "penetration", "cg_z", "cg_vz", "qw", "qx", "qy", "qz", "lift",
               "momentum", "e_input", "e_kinetic", "e_damper", "e_structural_damping", "e_contact", "e_constraint")
    _COLUMN = {name: i for i, name in enumerate(SCALARS)}

    def __init__(self, sensors: DropSensors, controller: DropController, model: mujoco.MjModel) -> None:
        self.sensors = sensors
        self.controller = controller
        self.n = 0
        self._sites = np.concatenate([sensors.attach, sensors.end_a, sensors.end_b, sensors.belly])
        n_hinges = controller.law.n_hinges
        n_dampers = controller.damper_tendons.size
        self._shapes = {"scalars": (len(self.SCALARS),), "sites": (self._sites.size,), "dampers": (2, n_dampers),
                        "qpos": (model.nq,), "plastic_rotation": (2, n_hinges), "equivalent_rotation": (n_hinges,),
                        "plastic_work": (n_hinges,)}
        self.arrays = {name: np.empty((256, *shape)) for name, shape in self._shapes.items()}

    def reserve(self, samples: int) -> None:
        """Make room for ``samples`` more samples."""
        while self.n + samples > self.arrays["qpos"].shape[0]:
            for name, array in self.arrays.items():
                self.arrays[name] = np.concatenate([array, np.empty_like(array)])

    def kernel_arguments(self, ledger: EnergyLedger, record_every: int) -> tuple:
        """The ``recorder`` tuple of :func:`mjgear.kernels.loop.drop_steps` (rebuilt after :meth:`reserve`)."""
        s, a = self.sensors, self.arrays
        return (record_every, a["scalars"], a["sites"], a["dampers"], a["qpos"], a["plastic_rotation"],
                a["equivalent_rotation"], a["plastic_work"], s.side_of_geom, s.half, s.frictionless_contacts, s.roots, s.root_mass,
                ledger.body_mass, STANDARD_GRAVITY, ledger.kinetic0, ledger.potential0, self._sites, s.mirror)

    def attachments_above_skids(self) -> FloatArray:
        """Attachment heights above their leg ends of every sample so far [m], shape (n, 3)
        (see DropHistory.attachment_above_skid)."""
        sites = self.arrays["sites"][: self.n]
        return sites[:, 0:3] - 0.5 * (sites[:, 3:6] + sites[:, 6:9])

    def last(self, name: str) -> float:
        """The last sample of a scalar (``SCALARS``)."""
        return float(self.arrays["scalars"][self.n - 1, self._COLUMN[name]])

    def column(self, name: str) -> FloatArray:
        """All samples of a scalar so far (a view)."""
        return self.arrays["scalars"][: self.n, self._COLUMN[name]]

    def hinge_energies(self, qpos: FloatArray, plastic_rotation: FloatArray, plastic_work: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Elastic (hinges and other springs) and plastic energy (the hinges' work, recorded
        per hinge) of samples [J] (of the model, not mirrored)."""
        c, s = self.controller, self.sensors
        law = c.law
        theta = np.stack([qpos[..., c.addresses.qpos[0]], qpos[..., c.addresses.qpos[1]]], axis=-2)
        bending = 0.5 * np.sum(law.bending_stiffness * np.sum((theta - plastic_rotation) ** 2, axis=-2), axis=-1)
        twist = 0.5 * np.sum(law.torsional_stiffness * qpos[..., s.twist_qpos] ** 2, axis=-1)
        springs = 0.5 * np.sum(s.spring_stiffness * qpos[..., s.spring_qpos] ** 2, axis=-1)
        plastic = np.sum(plastic_work, axis=-1)
        return bending + twist + springs, plastic

    def history(self, generated: GeneratedModel, model: mujoco.MjModel, *, weight: float, case: DropCase,
                settled: FloatArray, n_steps: int, wall_start: float) -> DropHistory:
        """The whole gear's histories (mirrored from the half model where it ran)."""
        s, c, n = self.sensors, self.controller, self.n
        a = {name: array[:n] for name, array in self.arrays.items()}
        col = {name: a["scalars"][:, i] for i, name in enumerate(self.SCALARS)}
        qpos, theta_p = a["qpos"], a["plastic_rotation"]
        theta = np.stack([qpos[:, c.addresses.qpos[0]], qpos[:, c.addresses.qpos[1]]], axis=1)  # (n, 2, n_hinges)
        elastic, plastic = self.hinge_energies(qpos, theta_p, a["plastic_work"])
        strain = hinge_strain(c.law, c.flexibility, theta.transpose(1, 0, 2), theta_p.transpose(1, 0, 2))
        moment = c.law.bending_stiffness * np.hypot(*(theta - theta_p).transpose(1, 0, 2))
        k = s.mirror
        energy = {"input": k * col["e_input"], "kinetic": k * col["e_kinetic"], "elastic": k * elastic,
                  "plastic": k * plastic, "damper": k * col["e_damper"],
                  "structural_damping": k * col["e_structural_damping"], "contact": k * col["e_contact"],
                  "constraint": k * col["e_constraint"]}
        damper_force, damper_velocity = a["dampers"][:, 0], a["dampers"][:, 1]
        if s.half:
            damper_force, damper_velocity = np.tile(damper_force, 2), np.tile(damper_velocity, 2)
        fz_left, fz_right = col["fz_left"].copy(), col["fz_right"].copy()
        w, x, y, z = col["qw"], col["qx"], col["qy"], col["qz"]
        # the case's conventions (nose up, left side down positive): minus the rotations about y, x
        pitch = -np.arcsin(np.clip(2.0 * (w * y - x * z), -1.0, 1.0))
        roll = -np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x**2 + y**2))
        sites = a["sites"]
        attach, belly = sites[:, 0:3], sites[:, 9:13]
        arr = {"time": col["time"].copy(), "phase": col["phase"], "cg_z": col["cg_z"].copy(), "cg_vz": col["cg_vz"].copy(),
               "pitch": pitch, "roll": roll, "attach": attach.copy(), "attach_skid": self.attachments_above_skids(),
               "belly": belly.copy(), "lift": col["lift"], "penetration": col["penetration"].copy(),
               "momentum": col["momentum"]}
        steps, loads = steps_and_loads(generated.discretizations)
        return DropHistory(
            time=arr["time"], phase=arr["phase"].astype(np.int8), ground_force=fz_left + fz_right,
            ground_force_left=fz_left, ground_force_right=fz_right, cg_height=arr["cg_z"], cg_velocity=arr["cg_vz"],
            pitch=arr["pitch"], roll=arr["roll"], attachment_height=arr["attach"],
            attachment_above_skid=arr["attach_skid"], belly_height=arr["belly"], damper_force=damper_force,
            damper_velocity=damper_velocity, lift=k * arr["lift"], strain=strain, moment=moment,
            penetration=arr["penetration"], momentum=k * arr["momentum"], qpos=qpos.copy(), energy=energy,
            hinge_member=np.array(generated.hinges.member), hinge_arc_length=generated.hinges.arc_length.copy(),
            hinge_length=generated.hinges.element_length.copy(),
            section_step_member=np.array([m for m, _ in steps], dtype=str),
            section_step_arc_length=np.array([x for _, x in steps], dtype=float),
            load_point_member=np.array([m for m, _ in loads], dtype=str),
            load_point_arc_length=np.array([x for _, x in loads], dtype=float),
            backbone_moment=c.law.moment_table.copy(), backbone_strain=c.law.backbone_outer_strain(c.flexibility),
            corner_height=s.corner_heights_of(model, qpos), settled_corner_height=np.asarray(settled, dtype=float),
            edge_member=generated.edge_backbones.member, edge_arc_length=generated.edge_backbones.arc_length,
            edge_backbone_moment=generated.edge_backbones.moment, edge_backbone_strain=generated.edge_backbones.strain,
            weight=weight,
            total_mass=k * float(model.body_mass.sum()), lift_ratio=case.lift_ratio,
            sink_speed=case.sink_speed, n_steps=n_steps, timestep=float(model.opt.timestep),
            wall_time=time.perf_counter() - wall_start, half_model=s.half,
        )


# =========================================================================== stepping
class DropRun:
    """A drop in progress: MuJoCo's model and data with the controller, the ledger and the
    recorder; :meth:`advance` takes steps, in one compiled call (:mod:`mjgear.kernels.loop`).

    A step is ``mj_step1``, the controller's kernel (hinges, friction, dampers: what
    MuJoCo's control callback would run there, so no callback is installed), ``mj_step2``;
    then, every ``record_every`` steps, a sample of the state the step started from, and
    the work of the step's forces booked by the ledger. ``weight`` [N], the design's, is what
    the energy check measures a mismatch against at the least (``history.energy_scale``).
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, generated: GeneratedModel,
                 controller: DropController, *, weight: float = 0.0) -> None:
        self.model, self.data, self.controller = model, data, controller
        self.weight = weight  # the design's weight [N]: the energy check's floor
        self.sensors = DropSensors(model, generated, controller)
        self.ledger = EnergyLedger(model, data, self.sensors, controller.friction)
        self.recorder = Recorder(self.sensors, controller, model)
        dt = float(model.opt.timestep)
        self.record_every = max(1, int(round(RECORD_INTERVAL / dt)))
        self.check_every = self.record_every * max(1, int(round(CHECK_INTERVAL / (self.record_every * dt))))
        self.counters = np.zeros(2, dtype=np.int64)  # steps, samples
        # a diverged step stops the loop (DIVERGED) instead of MuJoCo resetting the state
        # and rebuilding its contacts under the loop in the middle of a step
        model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
        data_offsets, contact_offsets, contact_size = _native.layout()
        self._addresses = np.concatenate([[model._address, data._address], _native.function_addresses()]).astype(np.int64)
        self._layout, self._contact_layout = data_offsets, np.append(contact_offsets, contact_size)
        d = data
        self._views = (d.qpos, d.qvel, d.qfrc_applied, d.ten_velocity, d.ctrl, d.geom_xpos, d.geom_xmat, d.cdof,
                       d.subtree_com, d.qfrc_constraint, d.qfrc_actuator, d.xfrc_applied, d.xipos, d.xquat,
                       d.subtree_linvel, d.site_xpos, d.energy)
        capacity = contact_capacity(model)
        self._contacts = (np.zeros((capacity, 2), dtype=np.int32), np.zeros((capacity, 3)), np.zeros((capacity, 9)),
                          np.zeros(capacity), np.zeros(capacity, dtype=np.int32), np.zeros(6))
        self._ledger = self.ledger.kernel_arguments(np.empty(model.nv), np.empty(model.nq), dt)

    @property
    def step(self) -> int:
        """Steps taken."""
        return int(self.counters[0])

    def advance(self, phase: int, steps: int = 1, *, t_end: float = math.inf, watch: ImpactWatch | None = None) -> int:
        """Take up to ``steps`` steps before the time ``t_end`` [s] (stopping where ``watch``
        says the impact is over); the status of :func:`mjgear.kernels.loop.drop_steps`."""
        c, recorder = self.controller, self.recorder
        recorder.reserve(steps // self.record_every + 1)
        self.counters[1] = recorder.n
        with control_callback(None):  # mj_step1 would run any callback left installed
            status = _loop.drop_steps(
                steps, t_end, float(phase), self._addresses, self._layout, self._contact_layout, self.counters,
                self._views, self._contacts, c._hinge_arguments, c._damper_arguments, c.friction is not None,
                c._friction_arguments, self._ledger, recorder.kernel_arguments(self.ledger, self.record_every),
                watch is not None, watch.arguments if watch is not None else ImpactWatch.UNWATCHED,
            )
        recorder.n = int(self.counters[1])
        if status == _loop.TOO_MANY_CONTACTS:
            raise SimulationError(f"drop stopped at t = {self.data.time:.6g} s (step {self.step}): {self.data.ncon} "
                                  f"contacts, more than the {self._contacts[0].shape[0]} the step loop holds.")
        if status == _loop.DIVERGED:
            self.check()  # names what MuJoCo found non-finite
            raise NumericalInstabilityError(f"drop diverged at step {self.step}: a non-finite state.")
        return status

    def check(self) -> None:
        """Raise SimulationError if the run has diverged (its last sample)."""
        data, recorder = self.data, self.recorder
        what = mujoco_diverged(data)
        if what:  # numerical: run again at a smaller step
            raise NumericalInstabilityError(f"drop diverged at t = {data.time:.6g} s (step {self.step}): MuJoCo "
                                            f"reports non-finite {what}.")
        if not (np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()):
            raise SimulationError(f"drop diverged at t = {data.time:.6g} s (step {self.step}): non-finite state.")
        i = recorder.n - 1
        a = recorder.arrays
        elastic, plastic = recorder.hinge_energies(a["qpos"][i], a["plastic_rotation"][i], a["plastic_work"][i])
        e_in = recorder.last("e_input")
        # as DropMetrics.energy_error (the recorder holds the half model's half)
        scale = energy_scale(float(recorder.column("e_input").max()), self.weight / self.sensors.mirror)
        e_out = float(elastic + plastic) + sum(recorder.last(f"e_{t}") for t in ENERGY_TERMS if t not in ("elastic", "plastic"))
        if scale > 0 and abs(e_in - e_out) > ENERGY_ERROR_LIMIT * scale:
            welds = recorder.last("e_constraint") * self.sensors.mirror
            if welds < -WELD_PUMPING_LIMIT * scale * self.sensors.mirror:
                raise WeldInstabilityError(
                    f"drop lost its energy balance at t = {data.time:.6g} s (step {self.step}): the loop-closing "
                    f"welds put {-welds:.4g} J in ({-welds / (scale * self.sensors.mirror):.0%} of the input; "
                    "MuJoCo's soft welds between light segments are unstable at this step)."
                )
            raise SimulationError(
                f"drop lost its energy balance at t = {data.time:.6g} s (step {self.step}): error "
                f"{abs(e_in - e_out) / scale:.1%} of the input, beyond {ENERGY_ERROR_LIMIT:.0%}."
            )


class ImpactWatch:
    """Decides from the samples when the impact phase is over (the compiled
    :func:`mjgear.kernels.loop.impact_over`, on this watch's state).

    Always over once the rebound has passed (apex reached, or the skids off the ground
    for LIFTOFF_TIME) or the gear has settled without rebound. With ``early`` (static
    unloading) also once the largest compression has passed, no hinge has yielded for
    PLASTIC_QUIET_TIME and the ground force is below UNLOADED_FORCE_FRACTION of its peak:
    the rest of the rebound is elastic and the unloaded shape follows from a static solve.
    """

    LIMITS = np.array([LIFTOFF_FORCE, LIFTOFF_TIME, PLASTIC_QUIET_ROTATION, PLASTIC_QUIET_TIME, UNLOADED_FORCE_FRACTION,
                       REBOUND_SPEED, SETTLED_SPEED, SETTLE_TIME])
    UNWATCHED = (_loop.initial_watch_state(), 0.0, False, LIMITS)
    """The ``watch`` tuple of a run without a watch."""

    def __init__(self, weight: float, *, early: bool) -> None:
        self.state = _loop.initial_watch_state()
        self.arguments = (self.state, float(weight), bool(early), self.LIMITS)

    def over(self, t: float, vz: float, ground_force: float, plastic_sum: float) -> bool:
        """Whether the impact is over after a sample at time ``t`` [s] with fuselage sink
        velocity ``vz`` [m/s], ground force [N] and summed plastic rotation Σα [rad]."""
        _, weight, early, limits = self.arguments
        return bool(_loop.impact_over(self.state, t, vz, ground_force, plastic_sum, weight, early, limits))


def _impact(run: DropRun, case: DropCase, weight: float) -> None:
    watch = ImpactWatch(weight, early=case.unload and case.unloading == "static") if case.duration is None else None
    t_end = case.duration if case.duration is not None else MAX_IMPACT_DURATION
    while run.advance(0, run.check_every - run.step % run.check_every, t_end=t_end, watch=watch) == _loop.STEPS_DONE:
        run.check()


def _unload_dynamic(run: DropRun, lift_force: float, weight: float) -> FloatArray:
    """Ramp the lift from L·W to W, settle, and return the mean corner heights
    (``DropHistory.corner_height``) over the last RESIDUAL_WINDOW [m], shape (4,).

    The hold lasts until the gear has settled: a fixed 0.07 s ended with the fuselage
    still bouncing on an elastic gear after a slow touchdown (2.3 Hz, hardly damped), and
    an elastic gear at 1 mm/s read 5.5 mm of residual deflection instead of its 0.3 mm.
    """
    model, data = run.model, run.data
    model.dof_damping[:] *= UNLOAD_DAMPING_FACTOR
    run.ledger.damping *= UNLOAD_DAMPING_FACTOR
    t0 = data.time
    fuselage = run.sensors.fuselage
    while data.time < t0 + UNLOAD_RAMP + UNLOAD_MAX_HOLD:
        w = min(1.0, (data.time - t0) / UNLOAD_RAMP)
        blend = 0.5 - 0.5 * math.cos(math.pi * w)
        data.xfrc_applied[fuselage, 2] = lift_force + blend * (weight - lift_force)
        run.advance(1)
        if run.step % run.check_every == 0:
            run.check()
            recorder = run.recorder
            window = unloading_window(recorder.column("time"), recorder.column("phase"))
            if data.time >= t0 + UNLOAD_RAMP + UNLOAD_HOLD and \
                    np.ptp(recorder.attachments_above_skids()[window], axis=0).max() < SETTLED_SPREAD:
                break
    recorder = run.recorder
    window = unloading_window(recorder.column("time"), recorder.column("phase"))
    return run.sensors.corner_heights_of(model, recorder.arrays["qpos"][: recorder.n][window]).mean(axis=0)


def _compile(generated: GeneratedModel, case: DropCase) -> mujoco.MjModel:
    model = generated.compile()
    if case.ground_under != "both":
        # the other side's geoms find no ground (they collide with nothing else either)
        other = "R" if case.ground_under == "left" else "L"
        for g in range(model.ngeom):
            if model.geom(g).name.startswith((f"skid_{other}", f"fwd_{other}", f"rear_{other}")):
                model.geom_contype[g] = model.geom_conaffinity[g] = 0
    if case.timestep is not None and case.timestep != generated.timestep:
        # keep the welds' time constant at WELD_TIMECONST_STEPS steps of the new step
        model.opt.timestep = case.timestep
        model.eq_solref[:, 0] = WELD_TIMECONST_STEPS * case.timestep
    return model


def run_drop(design, case: DropCase, generated: GeneratedModel) -> DropHistory:
    """Simulate a drop of ``design`` with the model ``generated`` (scene "drop"; the half
    model when ``generated.symmetric``).

    A run that diverges numerically (NumericalInstabilityError: the loop-closing welds pump
    energy in, MuJoCo's soft welds between the lightest segments being unstable at a time
    constant of two steps, MuJoCo reports non-finite accelerations, or the finished run's
    energy error is beyond ACCEPTED_ENERGY_ERROR) is run again at half and then a quarter of
    the step (WELD_RETRY_FACTORS): the history says which step ran.

    Raises
    ------
    SimulationError
        Non-finite state, MuJoCo instability warnings or an energy error beyond
        ENERGY_ERROR_LIMIT, with the time and what happened.
    """
    wall_start = time.perf_counter()
    step = case.timestep if case.timestep is not None else generated.timestep
    failure: NumericalInstabilityError | None = None
    impact_only: DropHistory | None = None  # the first sound impact whose unloading diverged
    for factor in WELD_RETRY_FACTORS:
        try:
            return _run_drop_once(design, replace(case, timestep=step * factor), generated, wall_start)
        except _UnloadingDiverged as error:  # a smaller step may unload it; if none does, the impact stands
            failure = error
            impact_only = impact_only or error.history
        except NumericalInstabilityError as error:
            failure = error
    if impact_only is not None:
        warnings.warn(f"drop: the unloading diverged at {', '.join(f'{f:g}' for f in WELD_RETRY_FACTORS)} times the "
                      f"step ({failure}); the impact's results are kept and the residual deflections are NaN.",
                      UnloadingFailedWarning, stacklevel=3)
        return impact_only
    raise SimulationError(f"{failure} It did so at {', '.join(f'{f:g}' for f in WELD_RETRY_FACTORS)} times the step "
                          f"of {step:.3g} s.") from failure


class _UnloadingDiverged(NumericalInstabilityError):
    """The impact ran sound (``history``, without residuals) and the unloading diverged."""

    def __init__(self, message: str, history: DropHistory) -> None:
        super().__init__(message)
        self.history = history


def _run_drop_once(design, case: DropCase, generated: GeneratedModel, wall_start: float) -> DropHistory:
    model = _compile(generated, case)
    data = mujoco.MjData(model)
    controller = start_drop(model, data, generated, design, case)
    weight = design.mass * STANDARD_GRAVITY
    run = DropRun(model, data, generated, controller, weight=weight)
    touchdown = data.qpos[run.sensors.fuselage_qpos].copy()
    settled = np.full(4, np.nan)
    _impact(run, case, weight)
    if run.recorder.n:
        run.check()  # the impact's last samples too: it may end between two checks
    impact_samples, impact_steps = run.recorder.n, run.step
    failed: Exception | None = None
    try:
        if case.unload and case.unloading == "dynamic":
            model_weight = float(model.body_mass[run.sensors.fuselage]) * STANDARD_GRAVITY
            settled = _unload_dynamic(run, case.lift_ratio * model_weight, model_weight)
            run.check()
        if case.unload and case.unloading == "static":
            settled = settled_corner_height(model, data, controller, run.sensors, touchdown)
    except (SimulationError, np.linalg.LinAlgError, FloatingPointError) as error:
        # the impact is a result of its own: keep it, without residual deflections
        failed = error
        run.recorder.n = impact_samples
        settled = np.full(4, np.nan)
    history = run.recorder.history(generated, model, weight=weight, case=case, settled=settled,
                                   n_steps=run.step if failed is None else impact_steps, wall_start=wall_start)
    error = energy_error(history)
    if not error <= ACCEPTED_ENERGY_ERROR:
        raise NumericalInstabilityError(
            f"drop at a step of {model.opt.timestep:.3g} s ran with an energy error of {error:.2%} of the input, "
            f"beyond the {ACCEPTED_ENERGY_ERROR:.1%} a sound run keeps: its result is numerically corrupted.")
    if isinstance(failed, NumericalInstabilityError):  # run_drop tries a smaller step, or keeps this impact
        raise _UnloadingDiverged(str(failed), history)
    if failed is not None:
        warnings.warn(f"drop: the unloading failed ({failed}); the impact's results are kept and the residual "
                      "deflections are NaN.", UnloadingFailedWarning, stacklevel=3)
    return history
