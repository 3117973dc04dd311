"""The control callbacks: the plastic hinge law and the drop's dampers.

The hinge joints of a generated model carry the elastic stiffness k_e natively
(MuJoCo integrates it with the structural damping). The plastic part is applied
by :class:`PlasticHingeController` from MuJoCo's control callback at every step:
with the law's permanent rotation θ_p, the joint torque must be
−k_e (θ − θ_p) = −k_e θ + k_e θ_p, so the callback adds k_e θ_p to
``qfrc_applied`` on the two bending joints of every hinge.

A drop installs no callback: its compiled step loop (:mod:`mjgear.kernels.loop`) runs
``mj_step1``, the :class:`DropController`'s kernel and ``mj_step2``. The pushovers
(:mod:`mjgear.analyses.pushover`) and the replays (:mod:`mjgear.present.render`) call the controllers
from MuJoCo's control callback; ``mujoco.set_mjcb_control`` is process-global, so
:func:`control_callback` installs one only for the duration of a run and restores
the previous one.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import mujoco
import numpy as np
import numpy.typing as npt

from mjgear.kernels import callback as _kernels
from mjgear.gear.edge_sections import steps_and_loads
from mjgear.simulation.friction import NO_FRICTION_KERNEL_STATE, NO_PAIRS, NO_POSITIONS, GroundFriction
from mjgear.structure.hinge import HingeLaw, HingeState, material_rotation
from mjgear.model.mjcf import GeneratedModel
from mjgear.structure.plastic_zone import gradient_stencil

FloatArray = npt.NDArray[np.float64]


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
        False leaves the gear elastic (no plastic torques).

    Attributes
    ----------
    law : HingeLaw
    state : HingeState
        Updated in place at every step; reset with :meth:`reset`.
    friction : GroundFriction or None
        The ground friction law, where the model's friction is the callback's
        (``generated.friction_model == "bristle"``); a step loop that runs the controller
        as MuJoCo's callback calls :meth:`after_step` after every ``mj_step`` to hand it
        the normal forces (the drop's compiled loop does so itself).
    """

    def __init__(self, model: mujoco.MjModel, generated: GeneratedModel, *, plastic: bool = True) -> None:
        table = generated.hinges
        self.addresses = HingeAddresses.resolve(model, generated)
        self.law = hinge_law(generated)
        native = model.jnt_stiffness[[model.joint(t[0]).id for t in table.joint_names]]
        if not np.allclose(native, self.law.bending_stiffness, rtol=1e-6):
            raise ValueError("the model's joint stiffness differs from the hinge law's EI/(k l): regenerate the model.")
        self.state: HingeState = self.law.initial_state()
        self.plastic = plastic
        self._theta = np.zeros((2, table.n_hinges))
        self._moment = np.zeros((2, table.n_hinges))  # M = k_e (θ − θ_p), written by the kernel
        self._qadr_in = self.addresses.qpos[0].copy()
        self._qadr_out = self.addresses.qpos[1].copy()
        self._dof_in = self.addresses.dof[0].copy()
        self._dof_out = self.addresses.dof[1].copy()
        self._k = self.law.bending_stiffness
        self.flexibility = np.array([c.flexibility_factor for c in table.curves])
        self._tables = self.law.kernel_tables()
        bristles = generated.friction_model == "bristle" and generated.ground_friction > 0.0
        self.friction = GroundFriction(model, generated.ground_friction,
                                       at_axis=generated.friction_point == "axis") if bristles else None

    def reset(self) -> None:
        """Virgin plastic state (and friction state)."""
        self.state.reset()
        if self.friction is not None:
            self.friction.reset()

    def after_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Call after every ``mj_step``: the friction law takes the step's normal forces."""
        if self.friction is not None:
            self.friction.after_step(model, data)

    def bending_moment(self, data: mujoco.MjData) -> FloatArray:
        """In-plane bending moment of every hinge [N·m], shape (n_hinges,): k_e (θ − θ_p),
        signed (about the in-plane bending axis)."""
        theta = data.qpos[self._qadr_in]
        return self._k * (theta - self.state.plastic_rotation[0])

    def bending_rotation(self, data: mujoco.MjData) -> FloatArray:
        """Current bending rotations, shape (2, n_hinges) [rad] (a copy)."""
        return np.vstack([data.qpos[self._qadr_in], data.qpos[self._qadr_out]])

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if self.friction is not None:
            data.qfrc_applied[:] = 0.0  # rebuilt every step: plastic torques, then friction
        if self.plastic:
            # gather θ, update the law, write k_e θ_p: one compiled call (~1 µs for 60 hinges)
            state = self.state
            _kernels.plastic_hinge_step(
                data.qpos, data.qfrc_applied, self._qadr_in, self._qadr_out, self._dof_in, self._dof_out,
                self._theta, state.plastic_rotation, state.accumulated_plastic_rotation, state.equivalent_rotation,
                state.moment_gradient, state.plastic_work, *self._tables, self._k, self._moment,
            )
        if self.friction is not None:
            self.friction.apply(model, data)

    def outer_strain(self, data: mujoco.MjData) -> FloatArray:
        """Outer-fibre bending strain of every hinge [-], shape (n_hinges,)."""
        return hinge_strain(self.law, self.flexibility, self.bending_rotation(data), self.state.plastic_rotation)


def hinge_law(generated: GeneratedModel) -> HingeLaw:
    """The hinge laws of a generated model: each element's plastic rotation by Simpson's rule
    over its end and midpoint sections under its moment gradient (``plastic_zone ==
    "gradient"``, :mod:`mjgear.structure.plastic_zone`), or by its midpoint section alone.

    The end sections are the element edges' own (``generated.edge_backbones``); a member
    without them (the skids) takes its hinge's section at both ends. The gradient stencil
    is one-sided next to point loads and member ends (where the moment has a kink).
    """
    table = generated.hinges
    kwargs: dict = {}
    if table.plastic_zone == "gradient":
        edges = generated.edge_backbones
        ends = []
        for name, s, length, curve in zip(table.member, table.arc_length, table.element_length, table.curves):
            own = (curve.moment, curve.curvature - (curve.flexibility_factor - 1.0) * curve.moment
                   / (curve.flexibility_factor * curve.bending_stiffness))  # the straight tube's curvature
            lower = edges.curves(name, round(float(s - 0.5 * length), 9))
            higher = edges.curves(name, round(float(s + 0.5 * length), 9))
            ends.append(((lower[1] if lower and lower[1] is not None else own),
                         (higher[0] if higher and higher[0] is not None else own)))
        _, loads = steps_and_loads(generated.discretizations)
        kinks = {(m, round(float(x), 9)) for m, x in loads}
        for name, disc in generated.discretizations.items():  # free ends too: the moment stops there
            kinks |= {(name, 0.0), (name, round(float(disc.member.length), 9))}
        pairs, scale = gradient_stencil(table.member, table.arc_length, table.element_length, kinks)
        kwargs = dict(end_curves=ends, gradient_pairs=pairs, gradient_scale=scale)
    return HingeLaw.from_curves(table.curves, table.element_length, torsional_rigidity=table.torsional_rigidity,
                                **kwargs)


def hinge_strain(law: HingeLaw, flexibility: FloatArray, theta: FloatArray, plastic_rotation: FloatArray) -> FloatArray:
    """Outer-fibre bending strain ε = |θ_m| d / l of hinges [-], shape (..., n_hinges).

    θ_m is the material part (:func:`mjgear.structure.hinge.material_rotation`) of the hinge
    rotation ``theta`` [rad] with permanent rotation ``plastic_rotation`` [rad], both of
    shape (2, ..., n_hinges) (the two bending axes first; one state or a history).
    """
    material = material_rotation(theta, plastic_rotation, flexibility)
    return np.hypot(material[0], material[1]) / law.lengths * law.outer_radius


class DropController(PlasticHingeController):
    """The drop's control callback: plastic hinges plus the viscous dampers with cut-off.

    Damper force along its tendon (docs/design.md §4): F = −sign(v) min(c |v|, F_cut).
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
        self._bind_kernel_arguments()

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        # hinges, friction and dampers in one compiled call, with the arguments the drop's
        # compiled step loop (mjgear.kernels.loop) passes it too
        friction = self.friction
        if friction is not None:
            pairs, positions = friction.contacts(data)
        else:
            pairs, positions = NO_PAIRS, NO_POSITIONS
        _kernels.drop_callback(
            data.qpos, data.qvel, data.qfrc_applied, data.ten_velocity, data.ctrl, data.geom_xpos, data.geom_xmat,
            data.cdof, data.subtree_com, *self._hinge_arguments, *self._damper_arguments, friction is not None,
            pairs, positions, *self._friction_arguments,
        )

    def _bind_kernel_arguments(self) -> None:
        state = self.state
        self._hinge_arguments = (
            self.plastic, self._qadr_in, self._qadr_out, self._dof_in, self._dof_out, self._theta,
            state.plastic_rotation, state.accumulated_plastic_rotation, state.equivalent_rotation,
            state.moment_gradient, state.plastic_work, *self._tables, self._k, self._moment,
        )
        self._damper_arguments = (self.damper_tendons, float(self.rate), float(self.cutoff), self.damper_force,
                                  self.damper_actuators)
        friction = self.friction
        self._friction_arguments = friction.kernel_state() if friction is not None else NO_FRICTION_KERNEL_STATE


def _has(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> bool:
    return mujoco.mj_name2id(model, kind, name) >= 0
