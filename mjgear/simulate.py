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

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import mujoco
import numpy as np
import numpy.typing as npt

from mjgear.hinge import HingeLaw, HingeState
from mjgear.mjcf import GeneratedModel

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

    def torsion_rotation(self, data: mujoco.MjData) -> FloatArray:
        """Current torsion rotations, shape (n_hinges,) [rad]."""
        return data.qpos[self.addresses.qpos[2]].copy()

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if not self.plastic:
            return
        qpos = data.qpos
        theta = self._theta
        np.take(qpos, self._qadr_in, out=theta[0])
        np.take(qpos, self._qadr_out, out=theta[1])
        self.law.update(theta, self.state)
        plastic = self.state.plastic_rotation
        qfrc = data.qfrc_applied
        qfrc[self._dof_in] = self._k * plastic[0]
        qfrc[self._dof_out] = self._k * plastic[1]

    def moments(self, data: mujoco.MjData) -> FloatArray:
        """Bending moment vectors M = k_e (θ − θ_p), shape (2, n_hinges) [N·m]."""
        return self._k * (self.bending_rotation(data) - self.state.plastic_rotation)

    def outer_strain(self, data: mujoco.MjData) -> FloatArray:
        """Outer-fibre bending strain of every hinge [-], shape (n_hinges,)."""
        return hinge_strain(self.law, self.flexibility, self.bending_rotation(data), self.state)


def hinge_strain(law: HingeLaw, flexibility: FloatArray, theta: FloatArray, state: HingeState) -> FloatArray:
    """Outer-fibre bending strain ε = |θ_m| d / l of hinges [-], shape (n_hinges,).

    θ_m is the material part of the hinge rotation ``theta`` (2, n) [rad]: in a bend
    with flexibility factor k the elastic rotation is k times the material one, so
    θ = θ_p + k (θ_m − θ_p), i.e. θ_m = θ/k + (1 − 1/k) θ_p (θ_m = θ for k = 1).
    """
    material = theta / flexibility + (1.0 - 1.0 / flexibility) * state.plastic_rotation
    return np.hypot(material[0], material[1]) / law.lengths * law.outer_radius
