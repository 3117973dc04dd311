"""Ground friction: an elastic–plastic (bristle) Coulomb law applied from the control callback.

MuJoCo's own friction is a constraint solved with the contact's normal force at every
step. On the skids it made the drop rough in the design: the stick–slip transitions of
the skid segments fall on one step or the next, and a design change of 0.2 % of the
optimization box moved the load factor by 0.1–0.4 % about a smooth trend (friction 0:
0.000 %). Here the ground contacts are frictionless in MuJoCo (``condim`` 1: the normal
force stays MuJoCo's, implicit and unilateral) and friction is a force of the control
callback that is a continuous function of the state:

    every contact point i (a skid segment's end on the ground) carries a tangential
    "bristle" from an anchor a_i on the ground to the material point p_i:
        F_trial = −k_i (p_i − a_i) − c_i v_i           (x–y components)
        |F_trial| ≤ μ N_i:  F = F_trial                 (sticking)
        otherwise:          F = μ N_i F_trial/|F_trial| (sliding), and the anchor is
                            dragged so that the bristle alone carries F: a_i = p_i + F/k_i

with N_i the contact's normal force of the previous step. Sticking is real: below μN
the point stays within |F|/k of its anchor, the bristle's elastic slip. The stiffness is
a numerical one, k_i = STICK_STIFFNESS_FACTOR · m_i / h² (m_i half the segment's mass:
each of its two ends has a bristle; h the step), so that the explicit force stays stable,
and it grows as the step shrinks: the law converges to rigid Coulomb sticking.
c_i = 2 ζ √(k_i m_i) with ζ = STICK_DAMPING_RATIO.
On the reference drop the elastic slip at μN is below 0.1 mm, against 10–30 mm of sliding;
bristles half as stiff move its metrics by ≤ 0.03 % (tests/test_friction.py).

The force enters the generalized forces as Jᵀ F at the contact point, with MuJoCo's own
motion axes (``cdof``), in one compiled call (:func:`mjgear.kernels.friction.friction_kernel`); its work over a
step, h (Jᵀ F)·v_mid, is booked with the contacts' (:class:`mjgear.simulation.runner.EnergyLedger`).
The ground is the plane z = 0 (the tangential directions are x and y).
"""

from __future__ import annotations

import mujoco
import numpy as np
import numpy.typing as npt

from mjgear.errors import SimulationError
from mjgear.kernels.friction import friction_kernel

FloatArray = npt.NDArray[np.float64]

STICK_STIFFNESS_FACTOR = 0.5
"""k h²/m of a segment's bristles [-] (both ends on the ground): the explicit force is
stable below ≈ 1 (with damping); at 0.5 the bristles' frequency is 0.71/h. The elastic
arch's unloading (sticking, then sliding back) follows the frame solution within 3.6 % of
the stroke (1.7 % at twice the stiffness); the reference drop moves by ≤ 0.03 % at half of
it, 0.15 % at a tenth."""
NO_PAIRS = np.zeros((0, 2), dtype=np.int32)
"""No contacts: geom pairs and positions of an empty contact list, and empty index and
float arrays (the compiled kernels' arguments where a drop has no friction law)."""
NO_POSITIONS = np.zeros((0, 3))
NO_INDEX = np.zeros(0, dtype=np.intp)
NO_FLOATS = np.zeros(0)
STICK_DAMPING_RATIO = 0.7
"""Damping ratio of a bristle on its segment's mass [-] (c h/m = 2 ζ √0.5 = 0.99: the
explicit damping is stable below 2)."""


def contact_capacity(model: mujoco.MjModel) -> int:
    """Most contacts a drop model can have at once: MuJoCo's collision of a geom with the
    ground plane gives at most 4 (a capsule 2), other geom pairs are excluded."""
    return 4 * model.ngeom


class GroundFriction:
    """The bristle friction law of the module docstring for one model.

    Parameters
    ----------
    model : mujoco.MjModel
        A model whose ground contacts are frictionless (``condim`` 1) and whose ground
        geom is named ``ground``.
    friction : float
        Coulomb coefficient μ [-].
    at_axis : bool
        Apply each contact's friction force at the tube's axis (one radius above the contact
        point, as simple beam models do) instead of where the tube touches the ground.

    Attributes
    ----------
    qfrc : ndarray, shape (nv,)
        Generalized friction force of the current step [N or N·m] (added to
        ``qfrc_applied`` by :meth:`apply`).
    """

    def __init__(self, model: mujoco.MjModel, friction: float, *, at_axis: bool = False) -> None:
        self.friction = float(friction)
        self.ground = model.geom("ground").id
        # how far above the contact point the force acts: the round geom's radius at the axis
        round_geoms = np.isin(model.geom_type, [int(mujoco.mjtGeom.mjGEOM_CAPSULE), int(mujoco.mjtGeom.mjGEOM_SPHERE),
                                                int(mujoco.mjtGeom.mjGEOM_CYLINDER)])
        self.application_height = np.where(round_geoms, model.geom_size[:, 0], 0.0) if at_axis else np.zeros(model.ngeom)
        n_slots = 2 * model.ngeom  # two ends per capsule
        body = np.repeat(model.geom_bodyid, 2)
        # each of a segment's two ends carries half its mass: with both on the ground the
        # segment's bristles add up to k h²/m = STICK_STIFFNESS_FACTOR (stability is per body)
        mass = 0.5 * model.body_mass[body]
        h = float(model.opt.timestep)
        self.stiffness = STICK_STIFFNESS_FACTOR * mass / h**2
        self.damping = 2.0 * STICK_DAMPING_RATIO * np.sqrt(self.stiffness * mass)
        self.anchor = np.zeros((n_slots, 2))
        self.active = np.zeros(n_slots, dtype=np.bool_)
        self.normal = np.zeros(n_slots)
        self.force = np.zeros((n_slots, 2))
        self.sliding = np.zeros(n_slots, dtype=np.bool_)
        self.qfrc = np.zeros(model.nv)
        # the dofs that move each body (its ancestors' and its own), as CSR lists; MuJoCo
        # orders bodies parents first
        own = [[] for _ in range(model.nbody)]
        for d in range(model.nv):
            own[int(model.dof_bodyid[d])].append(d)
        dofs: list[list[int]] = [[]]
        for b in range(1, model.nbody):
            dofs.append(dofs[int(model.body_parentid[b])] + own[b])
        self.dof_pointer = np.concatenate([[0], np.cumsum([len(x) for x in dofs])]).astype(np.intp)
        self.dof_index = np.array([d for x in dofs for d in x], dtype=np.intp)
        self.body_root = model.body_rootid.astype(np.intp)
        self.geom_body = model.geom_bodyid.astype(np.intp)
        self.slots = np.zeros(contact_capacity(model), dtype=np.intp)
        """Each current contact's bristle slot (2 × geom + end), as the kernel last wrote them; the
        array is fixed (compiled code holds it): read it, don't rebind it."""
        self._n = 0

    def apply(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Compute this step's friction forces and add their Jᵀ F to ``data.qfrc_applied``."""
        n = self._count(data)
        if n:
            contact = data.contact
            geom, pos = contact.geom, contact.pos
        else:
            geom, pos = np.zeros((0, 2), dtype=np.int32), np.zeros((0, 3))
        friction_kernel(
            geom, pos, self.ground, data.geom_xpos, data.geom_xmat, self.geom_body, self.application_height, data.cdof,
            data.subtree_com,
            self.body_root, data.qvel, self.dof_pointer, self.dof_index, self.stiffness, self.damping, self.friction,
            self.anchor, self.active, self.normal, self.force, self.sliding, self.slots, self.qfrc, data.qfrc_applied,
        )

    def contacts(self, data: mujoco.MjData) -> tuple[npt.NDArray[np.int32], FloatArray]:
        """The current contacts' geom pairs and positions (empty arrays without contacts);
        ``apply`` also sizes the slot buffer for them."""
        if self._count(data):
            contact = data.contact
            return contact.geom, contact.pos
        return NO_PAIRS, NO_POSITIONS

    def _count(self, data: mujoco.MjData) -> int:
        n = self._n = data.ncon
        if n > self.slots.size:
            raise SimulationError(f"{n} contacts at t = {data.time:.6g} s, more than the friction law's "
                                  f"{self.slots.size} slots.")
        return n

    def kernel_state(self) -> tuple:
        """The arguments of :func:`friction_kernel` after the contacts and the MuJoCo arrays
        (for the fused drop callback of :mod:`mjgear.kernels.callback`)."""
        return (self.ground, self.geom_body, self.application_height, self.body_root, self.dof_pointer, self.dof_index, self.stiffness,
                self.damping, self.friction, self.anchor, self.active, self.normal, self.force, self.sliding,
                self.slots, self.qfrc)



    def after_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Keep the normal force of every contact of the step just solved for the next one
        (the contacts found at the step's start, as :meth:`apply` saw them)."""
        self.normal[:] = 0.0
        if self._n:
            # as the drop's kernel: a contact without a constraint row (efc_address −1,
            # which numpy would take as the last row) carries no force
            address = data.contact.efc_address
            rows = (address >= 0) & (address < data.nefc)
            self.normal[self.slots[: self._n][rows]] = data.efc_force[address[rows]]

    def reset(self) -> None:
        self.anchor[:] = 0.0
        self.active[:] = False
        self.normal[:] = 0.0
        self.force[:] = 0.0
        self.sliding[:] = False


NO_FRICTION_KERNEL_STATE = (-1, NO_INDEX, NO_FLOATS, NO_INDEX, NO_INDEX, NO_INDEX, NO_FLOATS, NO_FLOATS, 0.0, np.zeros((0, 2)),
                            np.zeros(0, dtype=np.bool_), NO_FLOATS, np.zeros((0, 2)), np.zeros(0, dtype=np.bool_),
                            NO_INDEX, NO_FLOATS)
"""GroundFriction.kernel_state of a drop without the friction law (the kernel skips it)."""
