"""Running generated models in MuJoCo with the plastic hinge law.

The hinge joints of a generated model carry the elastic stiffness k_e natively
(MuJoCo integrates it with the structural damping). The plastic part is applied
by :class:`PlasticHingeController` from MuJoCo's control callback at every step:
with the law's permanent rotation θ_p, the joint torque must be
−k_e (θ − θ_p) = −k_e θ + k_e θ_p, so the callback adds k_e θ_p to
``qfrc_applied`` on the two bending joints of every hinge.

``mujoco.set_mjcb_control`` is process-global: :func:`control_callback`
installs a callback only for the duration of a run and restores the previous one.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

import mujoco
import numpy as np
import numpy.typing as npt

from mjgear._validation import check_range
from mjgear.hinge import HingeLaw, HingeState, material_rotation
from mjgear.mjcf import GeneratedModel
from mjgear.units import INCH, STANDARD_GRAVITY

FloatArray = npt.NDArray[np.float64]


class SimulationError(RuntimeError):
    """A run that diverged or lost its accuracy; the message says when and what."""


@contextmanager
def control_callback(callback: Callable[[mujoco.MjModel, mujoco.MjData], None] | None) -> Iterator[None]:
    """Install ``callback`` as MuJoCo's (process-global) control callback for a block."""
    previous = mujoco.get_mjcb_control()
    mujoco.set_mjcb_control(callback)
    try:
        yield
    finally:
        mujoco.set_mjcb_control(previous)


@dataclass(frozen=True, eq=False)
class HingeAddresses:
    """Where each hinge's joints live in ``qpos`` and ``qvel``/``qfrc``."""

    qpos: npt.NDArray[np.intp]  # shape (3, n_hinges): in-plane, out-of-plane, torsion
    dof: npt.NDArray[np.intp]

    @classmethod
    def resolve(cls, model: mujoco.MjModel, generated: GeneratedModel) -> HingeAddresses:
        names = generated.hinges.joint_names
        ids = np.array([[model.joint(n).id for n in triple] for triple in names], dtype=np.intp).T
        return cls(qpos=model.jnt_qposadr[ids].astype(np.intp), dof=model.jnt_dofadr[ids].astype(np.intp))


class PlasticHingeController:
    """Applies the elastic–plastic hinge law to every hinge of a generated model.

    Parameters
    ----------
    model : mujoco.MjModel
        The compiled model of ``generated``.
    generated : GeneratedModel
        Its hinge table.
    plastic : bool
        False leaves the gear elastic (the callback then does nothing).

    Attributes
    ----------
    law : HingeLaw
    state : HingeState
        Updated in place at every step; reset with :meth:`reset`.
    """

    def __init__(self, model: mujoco.MjModel, generated: GeneratedModel, *, plastic: bool = True) -> None:
        table = generated.hinges
        self.addresses = HingeAddresses.resolve(model, generated)
        self.law = HingeLaw.from_curves(table.curves, table.element_length, torsional_rigidity=table.torsional_rigidity)
        native = model.jnt_stiffness[[model.joint(t[0]).id for t in table.joint_names]]
        if not np.allclose(native, self.law.bending_stiffness, rtol=1e-6):
            raise ValueError("the model's joint stiffness differs from the hinge law's EI/(k l): regenerate the model.")
        self.state: HingeState = self.law.initial_state()
        self.plastic = plastic
        self._theta = np.zeros((2, table.n_hinges))
        self._torque = np.zeros((2, table.n_hinges))
        self._qadr_in = self.addresses.qpos[0].copy()
        self._qadr_out = self.addresses.qpos[1].copy()
        self._dof_in = self.addresses.dof[0].copy()
        self._dof_out = self.addresses.dof[1].copy()
        self._k = self.law.bending_stiffness
        self.flexibility = np.array([c.flexibility_factor for c in table.curves])

    def reset(self) -> None:
        """Virgin plastic state."""
        self.state.reset()

    def bending_rotation(self, data: mujoco.MjData) -> FloatArray:
        """Current bending rotations, shape (2, n_hinges) [rad] (a copy)."""
        return np.vstack([data.qpos[self._qadr_in], data.qpos[self._qadr_out]])

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if not self.plastic:
            return
        qpos = data.qpos
        theta = self._theta
        np.take(qpos, self._qadr_in, out=theta[0])
        np.take(qpos, self._qadr_out, out=theta[1])
        self.law.update(theta, self.state)
        plastic = self.state.plastic_rotation
        torque = self._torque
        np.multiply(self._k, plastic, out=torque)
        qfrc = data.qfrc_applied
        qfrc[self._dof_in] = torque[0]
        qfrc[self._dof_out] = torque[1]

    def outer_strain(self, data: mujoco.MjData) -> FloatArray:
        """Outer-fibre bending strain of every hinge [-], shape (n_hinges,)."""
        return hinge_strain(self.law, self.flexibility, self.bending_rotation(data), self.state)


def hinge_strain(law: HingeLaw, flexibility: FloatArray, theta: FloatArray, state: HingeState) -> FloatArray:
    """Outer-fibre bending strain ε = |θ_m| d / l of hinges [-], shape (n_hinges,).

    θ_m is the material part (:func:`mjgear.hinge.material_rotation`) of the hinge
    rotation ``theta`` (2, n) [rad].
    """
    material = material_rotation(theta, state.plastic_rotation, flexibility)
    return np.hypot(material[0], material[1]) / law.lengths * law.outer_radius


# =========================================================================== drops

LIMIT_DROP_HEIGHTS = (8.0 * INCH, 13.0 * INCH)
"""FAR 27.725 limit drop height range [m] (8–13 in)."""
MAX_IMPACT_DURATION = 1.0
"""Longest impact phase before unloading [s]."""
UNLOAD_RAMP = 0.05
"""Time over which the lift is ramped from L·W to W for the residual deflections [s]."""
UNLOAD_HOLD = 0.07
"""Settling time after the ramp; residuals are averaged over its last RESIDUAL_WINDOW [s]."""
UNLOAD_DAMPING_FACTOR = 10.0
"""Structural damping is raised this many times while unloading: the residual deflection is
a static quantity (the unloading is elastic), so the ringing is damped out quickly."""
RESIDUAL_WINDOW = 0.03
RECORD_INTERVAL = 2.0e-4
"""Target sampling interval of the histories [s] (5 kHz, 50× the CFC 60 corner)."""
LIFTOFF_FORCE = 0.01
"""Ground force below this fraction of W counts as the skids off the ground [-]."""
LIFTOFF_TIME = 0.01
"""The impact is over once the skids have been off the ground this long after the rebound [s]."""
ENERGY_ERROR_LIMIT = 0.10
"""An energy error beyond this fraction of the input stops the run as diverged."""
ENERGY_TERMS = ("kinetic", "elastic", "plastic", "damper", "structural_damping", "contact", "constraint")
"""Where the input energy goes (``DropHistory.energy``): their sum balances ``input``."""


@dataclass(frozen=True)
class DropCase:
    """A landing: how the gear meets the ground.

    Parameters
    ----------
    sink_speed : float
        Vertical speed at contact [m/s] (2 m/s ≈ the 8 in FAR 27.725 drop).
    lift_ratio : float
        Rotor lift L as a fraction of the weight W, applied at the CG [-]
        (FAR 27.473: at most 2/3 for a limit drop).
    friction : float
        Skid–ground friction coefficient [-].
    pitch, roll : float
        Attitude at contact [rad] (pitch nose-up positive, roll left-wing-down positive).
    forward_speed : float
        Horizontal speed along x at contact [m/s].
    duration : float or None
        Impact phase length [s]; None: until the rebound has passed or the gear has
        settled (at most MAX_IMPACT_DURATION).
    timestep : float or None
        Integration step [s]; None: chosen from the model.
    unload : bool
        After the impact, ramp the lift to W and settle, for the residual deflections.
    plastic : bool
        False keeps the hinges elastic (for checks).
    """

    sink_speed: float = 2.0
    lift_ratio: float = 2.0 / 3.0
    friction: float = 0.35
    pitch: float = 0.0
    roll: float = 0.0
    forward_speed: float = 0.0
    duration: float | None = None
    timestep: float | None = None
    unload: bool = True
    plastic: bool = True

    def __post_init__(self) -> None:
        check_range(sink_speed=self.sink_speed, low=0.0, low_inclusive=False, high=15.0, unit="m/s")
        check_range(lift_ratio=self.lift_ratio, low=0.0, high=1.5)
        check_range(friction=self.friction, low=0.0, high=2.0)
        check_range(pitch=self.pitch, low=-0.5, high=0.5, unit="rad")
        check_range(roll=self.roll, low=-0.5, high=0.5, unit="rad")
        check_range(forward_speed=self.forward_speed, low=0.0, high=40.0, unit="m/s")
        if self.duration is not None:
            check_range(duration=self.duration, low=0.0, low_inclusive=False, high=10.0, unit="s")
        if self.timestep is not None:
            check_range(timestep=self.timestep, low=1e-7, high=1e-3, unit="s")

    @classmethod
    def limit_drop(cls, drop_height: float = 8.0 * INCH, *, lift_ratio: float = 2.0 / 3.0, **kwargs) -> DropCase:
        """FAR 27.725 limit drop from ``drop_height`` (8–13 in) [m]: v = √(2 g h)."""
        low, high = LIMIT_DROP_HEIGHTS
        check_range(drop_height=drop_height, low=low, high=high, unit="m")
        check_range(lift_ratio=lift_ratio, low=0.0, high=2.0 / 3.0)
        return cls(sink_speed=math.sqrt(2.0 * STANDARD_GRAVITY * drop_height), lift_ratio=lift_ratio, **kwargs)

    @classmethod
    def reserve_energy(
        cls, limit_drop_height: float = 8.0 * INCH, *, limit_lift_ratio: float = 2.0 / 3.0, **kwargs
    ) -> DropCase:
        """FAR 27.727 reserve-energy drop: 1.5 × the limit drop height, lift 1.5 × the
        limit-drop lift but at most W (the gear must not collapse)."""
        low, high = LIMIT_DROP_HEIGHTS
        check_range(limit_drop_height=limit_drop_height, low=low, high=high, unit="m")
        check_range(limit_lift_ratio=limit_lift_ratio, low=0.0, high=2.0 / 3.0)
        height = 1.5 * limit_drop_height
        return cls(
            sink_speed=math.sqrt(2.0 * STANDARD_GRAVITY * height),
            lift_ratio=min(1.5 * limit_lift_ratio, 1.0),
            **kwargs,
        )

    def to_dict(self) -> dict:
        """Plain data (SI)."""
        return {"schema_version": 1, **{k: getattr(self, k) for k in self.__dataclass_fields__}}

    @classmethod
    def from_dict(cls, data: dict) -> DropCase:
        """Inverse of :meth:`to_dict`; unknown keys are an error."""
        known = set(cls.__dataclass_fields__) | {"schema_version"}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown drop-case keys {unknown}; valid keys are {sorted(known)}.")
        return cls(**{k: v for k, v in data.items() if k != "schema_version"})


class DropController(PlasticHingeController):
    """The drop's control callback: plastic hinges plus the viscous dampers with cut-off.

    Damper force along its tendon (DESIGN.md §4): F = −sign(v) min(c |v|, F_cut).
    """

    def __init__(self, model: mujoco.MjModel, generated: GeneratedModel, *, rate: float, cutoff: float,
                 plastic: bool = True) -> None:
        super().__init__(model, generated, plastic=plastic)
        names = [n for n in ("damper_L", "damper_R") if _has(model, mujoco.mjtObj.mjOBJ_TENDON, n)]
        self.damper_tendons = np.array([model.tendon(n).id for n in names], dtype=np.intp)
        self.damper_actuators = np.array([model.actuator(n).id for n in names], dtype=np.intp)
        self.rate = rate
        self.cutoff = cutoff
        self.damper_force = np.zeros(len(names))
        self._has_dampers = bool(len(names))

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        super().__call__(model, data)
        if self._has_dampers:
            # −sign(v) min(c|v|, F_cut) = −clip(c v, −F_cut, F_cut)
            np.multiply(data.ten_velocity[self.damper_tendons], -self.rate, out=self.damper_force)
            np.clip(self.damper_force, -self.cutoff, self.cutoff, out=self.damper_force)
            data.ctrl[self.damper_actuators] = self.damper_force


def _has(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> bool:
    return mujoco.mj_name2id(model, kind, name) >= 0


@dataclass(frozen=True, eq=False)
class DropHistory:
    """Time histories of a drop (SI), sampled every ``time[1] − time[0]`` seconds.

    Attributes
    ----------
    time : ndarray, shape (n,)
        [s]; the impact starts at 0. ``phase`` is 0 during the impact, 1 while
        unloading.
    ground_force : ndarray, shape (n,)
        Total vertical ground reaction F_z, raw (unfiltered) [N].
    ground_force_left, ground_force_right : ndarray, shape (n,)
        F_z on the left / right skid [N].
    cg_height, cg_velocity : ndarray, shape (n,)
        CG height above the ground [m] and vertical velocity [m/s].
    pitch, roll : ndarray, shape (n,)
        Fuselage attitude [rad].
    attachment_height : ndarray, shape (n, 3)
        Height above the ground of the forward-left, forward-right and rear attachments [m].
    attachment_above_skid : ndarray, shape (n, 3)
        The same attachments' height above their leg end (forward) or above the mean of
        both leg ends (rear) [m].
    belly_height : ndarray, shape (n, 4)
        Fuselage reference points [m].
    damper_force, damper_velocity : ndarray, shape (n, n_dampers)
        Damper force along its axis [N] (negative: resisting compression) and stroke rate [m/s].
    lift : ndarray, shape (n,)
        Lift force at the CG [N].
    strain : ndarray, shape (n, n_hinges)
        Outer-fibre bending strain of every hinge [-].
    moment : ndarray, shape (n, n_hinges)
        Bending moment magnitude of every hinge [N·m].
    penetration : ndarray, shape (n,)
        Deepest skid–ground interpenetration [m].
    momentum : ndarray, shape (n,)
        Vertical linear momentum of the whole model (fuselage and tubes) [N·s].
    qpos : ndarray, shape (n, nq)
        The model's generalized positions at every sample (replay for animations).
    energy : dict of str -> ndarray, shape (n,)
        ``input`` (½ m v0² + work of gravity and lift), and where it went
        (ENERGY_TERMS): ``kinetic``, ``elastic``, ``plastic``, ``damper``,
        ``structural_damping``, ``contact`` (work of the ground contacts, normal and
        friction) and ``constraint`` (work of the welds that close the loops; ideal
        welds do none, MuJoCo's soft ones a little) [J].
    hinge_member, hinge_arc_length, hinge_length : arrays, shape (n_hinges,)
        Which member, where along it [m] and the lumped length l [m].
    section_step_member, section_step_arc_length : arrays, shape (n_steps,)
        Where the section changes by a step (sleeve ends): member and arc length [m].
    load_point_member, load_point_arc_length : arrays, shape (n_loads,)
        Where point loads act on a member: its features (attachments, dampers, saddles,
        bend ends) and, for cross members, both ends (the centre joint or pin, the
        saddle) [m].
    backbone_moment, backbone_strain : ndarray, shape (n_hinges, n_points)
        Each hinge's monotonic moment–strain backbone: bending moment [N·m] and the
        outer-fibre material strain [-] it gives (for strains recovered from moments,
        :func:`mjgear.metrics.edge_strains`).
    weight : float
        W = drop mass × g [N] (the tubes' own mass is ``total_mass`` − drop mass).
    total_mass : float
        Mass of the whole model [kg].
    lift_ratio, sink_speed : float
    """

    time: FloatArray = field(repr=False)
    phase: npt.NDArray[np.int8] = field(repr=False)
    ground_force: FloatArray = field(repr=False)
    ground_force_left: FloatArray = field(repr=False)
    ground_force_right: FloatArray = field(repr=False)
    cg_height: FloatArray = field(repr=False)
    cg_velocity: FloatArray = field(repr=False)
    pitch: FloatArray = field(repr=False)
    roll: FloatArray = field(repr=False)
    attachment_height: FloatArray = field(repr=False)
    attachment_above_skid: FloatArray = field(repr=False)
    belly_height: FloatArray = field(repr=False)
    damper_force: FloatArray = field(repr=False)
    damper_velocity: FloatArray = field(repr=False)
    lift: FloatArray = field(repr=False)
    strain: FloatArray = field(repr=False)
    moment: FloatArray = field(repr=False)
    penetration: FloatArray = field(repr=False)
    momentum: FloatArray = field(repr=False)
    qpos: FloatArray = field(repr=False)
    energy: dict[str, FloatArray] = field(repr=False)
    hinge_member: npt.NDArray[np.str_] = field(repr=False)
    hinge_arc_length: FloatArray = field(repr=False)
    hinge_length: FloatArray = field(repr=False)
    section_step_member: npt.NDArray[np.str_] = field(repr=False)
    section_step_arc_length: FloatArray = field(repr=False)
    load_point_member: npt.NDArray[np.str_] = field(repr=False)
    load_point_arc_length: FloatArray = field(repr=False)
    backbone_moment: FloatArray = field(repr=False)
    backbone_strain: FloatArray = field(repr=False)
    weight: float = 0.0
    total_mass: float = 0.0
    lift_ratio: float = 0.0
    sink_speed: float = 0.0
    n_steps: int = 0
    timestep: float = 0.0
    wall_time: float = 0.0

    def arrays(self) -> dict[str, np.ndarray]:
        """Every array by name (for ``.npz``)."""
        out = {}
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if isinstance(value, np.ndarray):
                out[name] = value
            elif isinstance(value, dict):
                out.update({f"energy_{k}": v for k, v in value.items()})
            else:
                out[name] = np.asarray(value)
        return out


def initial_pose(model: mujoco.MjModel, data: mujoco.MjData, *, pitch: float, roll: float) -> None:
    """Set the fuselage attitude about the CG and put the lowest skid point on the ground."""
    free = model.joint("fuselage")
    adr = int(free.qposadr[0])
    quat = np.zeros(4)
    # x forward, y left, z up: nose-up pitch is a rotation of −pitch about y, and
    # left-side-down roll a rotation of −roll about x
    q_pitch = np.array([math.cos(-pitch / 2), 0.0, math.sin(-pitch / 2), 0.0])
    q_roll = np.array([math.cos(-roll / 2), math.sin(-roll / 2), 0.0, 0.0])
    mujoco.mju_mulQuat(quat, q_pitch, q_roll)
    data.qpos[adr + 3 : adr + 7] = quat
    mujoco.mj_kinematics(model, data)
    lowest = math.inf
    for g in range(model.ngeom):
        if model.geom_contype[g] and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE:
            axis = data.geom_xmat[g].reshape(3, 3)[:, 2] * model.geom_size[g, 1]
            centre = data.geom_xpos[g]
            lowest = min(lowest, centre[2] - abs(axis[2]) - model.geom_size[g, 0])
    data.qpos[adr + 2] -= lowest
    mujoco.mj_forward(model, data)


def _contact_forces(model: mujoco.MjModel, data: mujoco.MjData, side_of_geom: np.ndarray, buffer: np.ndarray) -> tuple[float, float, float]:
    """World-z ground force on the left and right skids, and the deepest penetration."""
    left = right = 0.0
    deepest = 0.0
    for i in range(data.ncon):
        contact = data.contact[i]
        mujoco.mj_contactForce(model, data, i, buffer)
        normal = contact.frame[:3]
        fz = buffer[0] * normal[2] + buffer[1] * contact.frame[5] + buffer[2] * contact.frame[8]
        geom = contact.geom2 if side_of_geom[contact.geom1] == 0 else contact.geom1
        if side_of_geom[geom] > 0:
            left += abs(fz)
        else:
            right += abs(fz)
        deepest = min(deepest, contact.dist)
    return left, right, -deepest


def run_drop(design, case: DropCase, generated: GeneratedModel) -> DropHistory:
    """Simulate a drop of ``design`` with the model ``generated`` (scene "drop").

    Raises
    ------
    SimulationError
        Non-finite state, MuJoCo instability warnings or an energy error beyond
        ENERGY_ERROR_LIMIT, with the time and what happened.
    """
    import time as _time

    start_wall = _time.perf_counter()
    model = generated.compile()
    if case.timestep is not None and case.timestep != generated.timestep:
        # keep the welds' time constant at WELD_TIMECONST_STEPS steps of the new step
        from mjgear.mjcf import WELD_TIMECONST_STEPS

        model.opt.timestep = case.timestep
        model.eq_solref[:, 0] = WELD_TIMECONST_STEPS * case.timestep
    dt = float(model.opt.timestep)
    data = mujoco.MjData(model)
    controller = start_drop(model, data, generated, design, case)
    free_dof = int(model.joint("fuselage").dofadr[0])
    fuselage = model.body("fuselage").id
    weight = design.mass * STANDARD_GRAVITY
    gravity = STANDARD_GRAVITY
    body_mass = model.body_mass.copy()
    site = {name: model.site(name).id for name in (
        "fwd_L_attach", "fwd_R_attach", "rear_attach", "fwd_L_end", "fwd_R_end", "rear_L_end", "rear_R_end",
        "belly_0", "belly_1", "belly_2", "belly_3")}
    attach_ids = np.array([site["fwd_L_attach"], site["fwd_R_attach"], site["rear_attach"]])
    # each forward attachment above its own leg end; the rear (one central pin) above the
    # mean of both rear leg ends
    end_a = np.array([site["fwd_L_end"], site["fwd_R_end"], site["rear_L_end"]])
    end_b = np.array([site["fwd_L_end"], site["fwd_R_end"], site["rear_R_end"]])
    belly_ids = np.array([site[f"belly_{i}"] for i in range(4)])
    side_of_geom = np.zeros(model.ngeom, dtype=int)
    for g in range(model.ngeom):
        name = model.geom(g).name
        if name.startswith(("skid_L", "fwd_L", "rear_L")):
            side_of_geom[g] = 1
        elif name.startswith(("skid_R", "fwd_R", "rear_R")):
            side_of_geom[g] = -1
    law = controller.law
    qadr_twist = controller.addresses.qpos[2]
    # other native springs (the forward span's axial compliance): elastic energy ½ k q²
    hinge_joints = set(int(model.joint(n).id) for triple in generated.hinges.joint_names for n in triple)
    other = [j for j in range(model.njnt) if model.jnt_stiffness[j] > 0 and j not in hinge_joints]
    other_qadr = model.jnt_qposadr[other].astype(np.intp)
    other_stiffness = model.jnt_stiffness[other].copy()
    damping = model.dof_damping.copy()
    if model.tendon_damping.any() or model.actuator_gainprm[:, 2].any() or model.actuator_biasprm[:, 2].any():
        # the structural-damping work below assumes −D v_{n+1} is the step's only implicit force
        raise ValueError("the drop model has tendon damping or velocity-dependent actuators: its energy "
                         "balance would not close; the dampers are forces from the control callback.")
    record_every = max(1, int(round(RECORD_INTERVAL / dt)))
    force_buffer = np.zeros(6)
    qpos_pre = np.empty(model.nq)
    qvel_pre = np.empty(model.nv)
    v_mid = np.empty(model.nv)

    rows: dict[str, list] = {k: [] for k in (
        "time", "phase", "fz_left", "fz_right", "cg_z", "cg_vz", "pitch", "roll", "attach", "attach_skid", "belly",
        "damper_force", "damper_velocity", "lift", "strain", "moment", "penetration", "momentum", "qpos",
        "e_input", *(f"e_{term}" for term in ENERGY_TERMS))}
    kinetic0 = float(data.energy[1])
    potential0 = float(gravity * body_mass @ data.xipos[:, 2])
    accumulated = {"damper": 0.0, "struct": 0.0, "contact": 0.0, "constraint": 0.0, "lift": 0.0}
    lift_force = case.lift_ratio * weight

    def record(phase: int) -> None:
        # all quantities at the start of the step just taken (state q_n, v_n)
        t = data.time - model.opt.timestep
        fl, fr, pen = _contact_forces(model, data, side_of_geom, force_buffer)
        theta = np.vstack([qpos_pre[controller._qadr_in], qpos_pre[controller._qadr_out]])
        elastic_rotation = theta - controller.state.plastic_rotation
        moment = law.bending_stiffness * np.hypot(elastic_rotation[0], elastic_rotation[1])
        hinge_energy = law.energy(controller.state, theta, qpos_pre[qadr_twist])
        elastic = hinge_energy.elastic + 0.5 * float(other_stiffness @ qpos_pre[other_qadr] ** 2)
        plastic = hinge_energy.plastic
        potential = float(gravity * body_mass @ data.xipos[:, 2])
        quat = data.xquat[fuselage]
        attach_z = data.site_xpos[attach_ids, 2]
        skid_z = 0.5 * (data.site_xpos[end_a, 2] + data.site_xpos[end_b, 2])
        rows["time"].append(t)
        rows["phase"].append(phase)
        rows["fz_left"].append(fl)
        rows["fz_right"].append(fr)
        rows["cg_z"].append(float(data.xipos[fuselage, 2]))
        rows["cg_vz"].append(float(qvel_pre[free_dof + 2]))
        # the case's conventions (nose up, left side down positive): minus the rotations about y, x
        rows["pitch"].append(-math.asin(max(-1.0, min(1.0, 2.0 * (quat[0] * quat[2] - quat[1] * quat[3])))))
        rows["roll"].append(-math.atan2(2.0 * (quat[0] * quat[1] + quat[2] * quat[3]), 1.0 - 2.0 * (quat[1] ** 2 + quat[2] ** 2)))
        rows["attach"].append(attach_z.copy())
        rows["attach_skid"].append(attach_z - skid_z)
        rows["belly"].append(data.site_xpos[belly_ids, 2].copy())
        rows["damper_force"].append(controller.damper_force.copy())
        rows["damper_velocity"].append(data.ten_velocity[controller.damper_tendons].copy() if controller.damper_tendons.size else np.zeros(0))
        rows["lift"].append(float(data.xfrc_applied[fuselage, 2]))
        rows["strain"].append(hinge_strain(law, controller.flexibility, theta, controller.state))
        rows["moment"].append(moment)
        rows["penetration"].append(pen)
        rows["qpos"].append(qpos_pre.copy())
        mujoco.mj_subtreeVel(model, data)  # from cvel, which is still that of state n
        rows["momentum"].append(float(model.body_subtreemass[fuselage] * data.subtree_linvel[fuselage, 2]))
        rows["e_input"].append(kinetic0 + (potential0 - potential) + accumulated["lift"])
        rows["e_kinetic"].append(float(data.energy[1]))
        rows["e_elastic"].append(elastic)
        rows["e_plastic"].append(plastic)
        rows["e_damper"].append(accumulated["damper"])
        rows["e_structural_damping"].append(accumulated["struct"])
        rows["e_contact"].append(accumulated["contact"])
        rows["e_constraint"].append(accumulated["constraint"])

    def check(step: int) -> None:
        if not (np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()):
            raise SimulationError(f"drop diverged at t = {data.time:.6g} s (step {step}): non-finite state.")
        bad = data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number
        if bad:
            raise SimulationError(f"drop diverged at t = {data.time:.6g} s (step {step}): MuJoCo reports unstable accelerations.")
        e_in = rows["e_input"][-1]
        e_out = sum(rows[f"e_{term}"][-1] for term in ENERGY_TERMS)
        if e_in > 0 and abs(e_in - e_out) > ENERGY_ERROR_LIMIT * e_in:
            raise SimulationError(
                f"drop lost its energy balance at t = {data.time:.6g} s (step {step}): error "
                f"{abs(e_in - e_out) / e_in:.1%} of the input, beyond {ENERGY_ERROR_LIMIT:.0%}: reduce the time step."
            )

    def advance(step: int, phase: int) -> None:
        recording = step % record_every == 0
        np.copyto(qvel_pre, data.qvel)
        if recording:
            np.copyto(qpos_pre, data.qpos)
        mujoco.mj_step(model, data)
        if recording:
            # the state energies are those of q_n, v_n: record before adding step n's work
            record(phase)
            check(step)
        # Energy flows over the step. The kinetic energy of MuJoCo's implicitfast step changes
        # by h f·(v_n + v_{n+1})/2 for each force f of the step (exactly for a constant mass
        # matrix; its change and Coriolis are 0.03 J over the reference drop), so that is the
        # work each force does on the discrete system. With f·v_{n+1} instead, the stiff
        # contact forces, whose impulse changes the light skids' velocity a lot in one step,
        # were under-counted by ≈ h² fᵀM⁻¹f/2 a step: 2 % of the friction work, first order
        # in h (0.6 % of the reference drop's input, 0.5 % with 10 m/s forward speed). The
        # structural damping is implicit: its force is −D v_{n+1} (D = dof_damping, the only
        # velocity derivative of these models: checked at the start of the run).
        np.add(qvel_pre, data.qvel, out=v_mid)
        np.multiply(v_mid, 0.5, out=v_mid)
        h = model.opt.timestep
        accumulated["struct"] += h * float(damping @ (data.qvel * v_mid))
        # constraint work: all rows f·(J v_mid) = qfrc_constraint·v_mid; the welds' rows (the
        # equality rows, MuJoCo's first data.ne) apart: ideally none, a soft weld stores and
        # loses a little; the rest is the ground contacts' (normal and friction)
        total = float(data.qfrc_constraint @ v_mid)
        welds = 0.0
        if data.ne:
            row_velocity = np.empty(data.nefc)
            mujoco.mj_mulJacVec(model, data, row_velocity, v_mid)
            welds = float(data.efc_force[: data.ne] @ row_velocity[: data.ne])
        accumulated["contact"] -= h * (total - welds)
        accumulated["constraint"] -= h * welds
        accumulated["damper"] -= h * float(data.qfrc_actuator @ v_mid)
        accumulated["lift"] += h * float(data.xfrc_applied[fuselage, 2]) * float(v_mid[free_dof + 2])

    step = 0
    t_end = case.duration if case.duration is not None else MAX_IMPACT_DURATION
    compressed = rebounding = False
    settle_since = None
    airborne_since = None
    with control_callback(controller):
        while data.time < t_end:
            step += 1
            advance(step, 0)
            if case.duration is None and step % record_every == 0:
                vz = rows["cg_vz"][-1]
                if not compressed and vz >= 0.0:
                    compressed = True  # maximum compression passed
                if compressed and not rebounding and vz > 0.05:
                    rebounding = True
                if rows["fz_left"][-1] + rows["fz_right"][-1] < LIFTOFF_FORCE * weight:
                    airborne_since = data.time if airborne_since is None else airborne_since
                else:
                    airborne_since = None
                if rebounding and (vz <= 0.0 or (airborne_since is not None and data.time - airborne_since > LIFTOFF_TIME)):
                    break  # the rebound has passed: apex reached, or the skids have left the ground
                if compressed and abs(vz) < 0.02:
                    settle_since = settle_since if settle_since is not None else data.time
                    if data.time - settle_since > 0.03:
                        break  # no rebound: the gear has settled
                else:
                    settle_since = None
        if case.unload:
            model.dof_damping[:] *= UNLOAD_DAMPING_FACTOR
            damping *= UNLOAD_DAMPING_FACTOR
            t0 = data.time
            while data.time < t0 + UNLOAD_RAMP + UNLOAD_HOLD:
                w = min(1.0, (data.time - t0) / UNLOAD_RAMP)
                blend = 0.5 - 0.5 * math.cos(math.pi * w)
                data.xfrc_applied[fuselage, 2] = lift_force + blend * (weight - lift_force)
                step += 1
                advance(step, 1)

    members = generated.discretizations.items()
    steps = [(name, x) for name, disc in members for x in disc.member.section_steps]
    # features are element edges by construction; cross members are connected at both
    # ends (centre joint or pin, saddle), the skids' ends are free
    loads = [(name, x) for name, disc in members
             for x in ([] if name.startswith("skid") else [0.0, disc.member.length]) + disc.member.inner_features]
    fz_left = np.array(rows["fz_left"])
    fz_right = np.array(rows["fz_right"])
    energy = {name: np.array(rows[f"e_{name}"]) for name in ("input", *ENERGY_TERMS)}
    return DropHistory(
        time=np.array(rows["time"]),
        phase=np.array(rows["phase"], dtype=np.int8),
        ground_force=fz_left + fz_right,
        ground_force_left=fz_left,
        ground_force_right=fz_right,
        cg_height=np.array(rows["cg_z"]),
        cg_velocity=np.array(rows["cg_vz"]),
        pitch=np.array(rows["pitch"]),
        roll=np.array(rows["roll"]),
        attachment_height=np.array(rows["attach"]),
        attachment_above_skid=np.array(rows["attach_skid"]),
        belly_height=np.array(rows["belly"]),
        damper_force=np.array(rows["damper_force"]),
        damper_velocity=np.array(rows["damper_velocity"]),
        lift=np.array(rows["lift"]),
        strain=np.array(rows["strain"]),
        moment=np.array(rows["moment"]),
        penetration=np.array(rows["penetration"]),
        momentum=np.array(rows["momentum"]),
        qpos=np.array(rows["qpos"]),
        energy=energy,
        hinge_member=np.array(generated.hinges.member),
        hinge_arc_length=generated.hinges.arc_length.copy(),
        hinge_length=generated.hinges.element_length.copy(),
        section_step_member=np.array([m for m, _ in steps], dtype=str),
        section_step_arc_length=np.array([x for _, x in steps], dtype=float),
        load_point_member=np.array([m for m, _ in loads], dtype=str),
        load_point_arc_length=np.array([x for _, x in loads], dtype=float),
        backbone_moment=law.moment_table.copy(),
        backbone_strain=law.backbone_outer_strain(controller.flexibility),
        weight=weight,
        total_mass=float(model.body_subtreemass[fuselage]),
        lift_ratio=case.lift_ratio,
        sink_speed=case.sink_speed,
        n_steps=step,
        timestep=dt,
        wall_time=_time.perf_counter() - start_wall,
    )


# =========================================================================== replay, render, view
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


def render_offscreen(
    xml: str,
    qpos: FloatArray,
    geom_rgba: FloatArray,
    *,
    width: int = 640,
    height: int = 400,
) -> list[tuple[npt.NDArray[np.uint8], npt.NDArray[np.uint8]]]:
    """Front and side views rendered by MuJoCo's own off-screen renderer.

    Parameters
    ----------
    qpos : ndarray, shape (n_frames, nq)
    geom_rgba : ndarray, shape (n_frames, ngeom, 4)
        Colour of every geom in every frame (strain colours).

    Raises
    ------
    RuntimeError
        When no OpenGL backend is available (``MUJOCO_GL`` = egl or osmesa).
    """
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    try:
        renderer = mujoco.Renderer(model, height=height, width=width)
    except Exception as error:  # noqa: BLE001 - any GL failure means: no renderer here
        raise RuntimeError(f"MuJoCo's off-screen renderer is unavailable ({error}); set MUJOCO_GL=egl or osmesa.") from error
    images = []
    try:
        fuselage = model.body("fuselage").id
        for row, rgba in zip(qpos, geom_rgba):
            data.qpos[:] = row
            mujoco.mj_forward(model, data)
            model.geom_rgba[:] = rgba
            views = []
            for azimuth in (0.0, 90.0):  # front (looking aft along −x), side (looking along +y)
                camera = mujoco.MjvCamera()
                camera.lookat[:] = [data.xpos[fuselage][0], 0.0, 0.35]
                camera.distance = 4.2
                camera.azimuth = 180.0 + azimuth
                camera.elevation = -8.0
                renderer.update_scene(data, camera=camera)
                views.append(renderer.render().copy())
            images.append((views[0], views[1]))
    finally:
        renderer.close()
    return images


def start_drop(model: mujoco.MjModel, data: mujoco.MjData, generated: GeneratedModel, design, case: DropCase) -> DropController:
    """Put a drop model at touchdown (attitude, sink and forward speed, lift at the CG) and
    return its controller (not yet installed)."""
    controller = DropController(model, generated, rate=design.damper_rate, cutoff=design.damper_cutoff_force,
                                plastic=case.plastic)
    initial_pose(model, data, pitch=case.pitch, roll=case.roll)
    free_dof = int(model.joint("fuselage").dofadr[0])
    data.qvel[free_dof] = case.forward_speed
    data.qvel[free_dof + 2] = -case.sink_speed
    data.xfrc_applied[model.body("fuselage").id, 2] = case.lift_ratio * design.mass * STANDARD_GRAVITY
    mujoco.mj_forward(model, data)
    return controller


def view_drop(design, case: DropCase, generated: GeneratedModel) -> None:
    """Run the drop in MuJoCo's interactive viewer with the plastic hinge callback active."""
    import mujoco.viewer

    model = generated.compile()
    data = mujoco.MjData(model)
    controller = start_drop(model, data, generated, design, case)
    with control_callback(controller):
        mujoco.viewer.launch(model, data)


def hinge_frequencies(generated: GeneratedModel, count: int = 1) -> FloatArray:
    """Lowest natural frequencies of the hinge degrees of freedom [rad/s].

    K φ = ω² M φ with K the joints' elastic stiffness and M MuJoCo's own mass matrix
    (segment masses, inertias and armature) at the reference configuration, all other
    degrees of freedom held.
    """
    from scipy.linalg import eigh

    model = generated.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    joints = [model.joint(name) for triple in generated.hinges.joint_names for name in triple]
    dofs = [int(j.dofadr[0]) for j in joints]
    stiffness = np.diag([float(model.jnt_stiffness[j.id]) for j in joints])
    eigenvalues = eigh(stiffness, full[np.ix_(dofs, dofs)], eigvals_only=True, subset_by_index=[0, count - 1])
    return np.sqrt(eigenvalues)


def geom_names(xml: str) -> tuple[list[str], FloatArray]:
    """Names and default RGBA of the geoms of a model, in MuJoCo's order."""
    model = mujoco.MjModel.from_xml_string(xml)
    return [model.geom(g).name for g in range(model.ngeom)], model.geom_rgba.copy()
