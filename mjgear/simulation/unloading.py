"""Residual deflections: the unloaded gear's shape, solved statically.

After the impact the gear springs back elastically; lifted off at L = W it ends
airborne, its tubes in their permanently bent shape (the reference drop's dynamic
unloading measures it with the skids off the ground). That shape is the static
equilibrium of the gear hanging from the fuselage under its own weight, with the hinges'
permanent rotations θ_p and no ground contact:

    minimize  Π(q) = ½ Σ k (q − θ_p)² + V_gravity(q)   subject to   r(q) = 0,

with q the gear's joint coordinates (the fuselage held at its touchdown pose), k the
joints' elastic stiffness and r the loop-closing welds' violation. Newton's method on
the KKT system [[K, Jᵀ], [J, 0]] [Δq, λ] = [−∇Π, −r] (K the joints' stiffness, the
welds exact, their Jacobian J and r from MuJoCo) converges in a few iterations. The
hinge law is then evaluated at the solution: if the springback yields a hinge in
reverse, θ_p is updated and the solve repeated until the plastic state is unchanged.

The dynamic path it replaces (``DropCase(unloading="dynamic")``) agrees within 0.5 mm
(tests/test_unloading.py).
"""

from __future__ import annotations

import mujoco
import numpy as np
import numpy.typing as npt

from mjgear.errors import UnloadingError

FloatArray = npt.NDArray[np.float64]

NEWTON_TOLERANCE = 1.0e-9
"""Largest joint update [rad or m] and weld violation at convergence."""
ACCEPT_TOLERANCE = 1.0e-6
"""If the updates stall above NEWTON_TOLERANCE (round-off of the welds' violation: a task-1
design stalled at 1e-8), a solution whose last update is below this is accepted [rad or m]."""
MAX_NEWTON_ITERATIONS = 40
GAUSS_NEWTON_ITERATIONS = 12
"""Steps with the joints' stiffness alone before the full tangent is used."""
TANGENT_PERTURBATION = 1.0e-7
"""Forward-difference step of the full tangent [rad or m]."""
MAX_PLASTIC_PASSES = 10
"""Re-solves when the springback yields a hinge in reverse."""
PLASTIC_TOLERANCE = 1.0e-12
"""Change of θ_p [rad] below which the plastic state counts as unchanged."""


def dof_stiffness(model: mujoco.MjModel) -> FloatArray:
    """Elastic stiffness of every degree of freedom [N·m/rad or N/m] (0 for free joints and pins)."""
    stiffness = np.zeros(model.nv)
    one_dof = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
    for j in range(model.njnt):
        if int(model.jnt_type[j]) in one_dof:
            stiffness[model.jnt_dofadr[j]] = model.jnt_stiffness[j]
    return stiffness


def solve_unloaded(model: mujoco.MjModel, data: mujoco.MjData, controller, fixed_dofs: npt.NDArray[np.intp]) -> int:
    """Bring ``data`` (its ``qpos``) to the unloaded equilibrium of the gear, in place.

    ``controller`` is the run's :class:`~mjgear.simulation.controller.PlasticHingeController`; its
    plastic state is advanced if the springback yields a hinge. ``fixed_dofs`` (the
    fuselage's) are held. Returns the Newton iterations taken.

    Raises
    ------
    UnloadingError
        If Newton's method does not converge.
    """
    flags, jacobian = model.opt.disableflags, model.opt.jacobian
    model.opt.disableflags = flags | mujoco.mjtDisableBit.mjDSBL_CONTACT | mujoco.mjtDisableBit.mjDSBL_ACTUATION
    model.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
    try:
        data.qvel[:] = 0.0
        data.qfrc_applied[:] = 0.0
        data.xfrc_applied[:] = 0.0
        free = np.setdiff1d(np.arange(model.nv), fixed_dofs)
        stiffness = dof_stiffness(model)[free]
        regularization = 1e-9 * float(stiffness.max())
        state = controller.state
        law = controller.law
        dof_in, dof_out = controller.addresses.dof[:2]
        iterations = 0
        for _ in range(MAX_PLASTIC_PASSES):
            torque = np.zeros(model.nv)
            torque[dof_in] = law.bending_stiffness * state.plastic_rotation[0]
            torque[dof_out] = law.bending_stiffness * state.plastic_rotation[1]
            iterations += _newton(model, data, free, stiffness + regularization, torque)
            if not controller.plastic:
                return iterations  # an elastic run stays elastic
            before = state.plastic_rotation.copy()
            law.update(controller.bending_rotation(data), state)
            if np.abs(state.plastic_rotation - before).max(initial=0.0) <= PLASTIC_TOLERANCE:
                return iterations
        raise UnloadingError(f"the unloaded gear kept yielding after {MAX_PLASTIC_PASSES} static solves.")
    finally:
        model.opt.disableflags, model.opt.jacobian = flags, jacobian


def _equilibrium(model: mujoco.MjModel, data: mujoco.MjData, free: npt.NDArray[np.intp], torque: FloatArray):
    """−∇Π on the free dofs, the welds' Jacobian and violation at ``data.qpos``."""
    mujoco.mj_forward(model, data)
    ne = data.ne
    force = (data.qfrc_passive + torque - data.qfrc_bias)[free]  # −∇Π (qvel = 0: bias = gravity)
    jac = data.efc_J.reshape(data.nefc, model.nv)[:ne][:, free].copy()
    return force, jac, data.efc_pos[:ne].copy()


def _tangent(model: mujoco.MjModel, data: mujoco.MjData, free: npt.NDArray[np.intp], torque: FloatArray,
             multipliers: FloatArray) -> FloatArray:
    """T = −∂(−∇Π − Jᵀλ)/∂q at fixed λ by forward differences: the springs' stiffness with the
    geometric terms of gravity and of the welds' forces (which the Gauss–Newton steps leave
    out: with a self-stressed loop they slowed them to a crawl)."""
    base = data.qpos.copy()
    force, jac, _ = _equilibrium(model, data, free, torque)
    g0 = force - jac.T @ multipliers
    tangent = np.empty((free.size, free.size))
    step = np.zeros(model.nv)
    for k, dof in enumerate(free):
        step[:] = 0.0
        step[dof] = TANGENT_PERTURBATION
        data.qpos[:] = base
        mujoco.mj_integratePos(model, data.qpos, step, 1.0)
        force, jac, _ = _equilibrium(model, data, free, torque)
        tangent[:, k] = -(force - jac.T @ multipliers - g0) / TANGENT_PERTURBATION
    data.qpos[:] = base
    return 0.5 * (tangent + tangent.T)


def _newton(model: mujoco.MjModel, data: mujoco.MjData, free: npt.NDArray[np.intp], stiffness: FloatArray,
            torque: FloatArray) -> int:
    """Newton iterations on the KKT system of the module docstring, in place; their count.
    The first GAUSS_NEWTON_ITERATIONS take the joints' stiffness K for the Hessian; if they
    have not converged, the rest take the full tangent (:func:`_tangent`)."""
    step = np.zeros(model.nv)
    multipliers = None
    for iteration in range(1, MAX_NEWTON_ITERATIONS + 1):
        if iteration > GAUSS_NEWTON_ITERATIONS and multipliers is not None:
            hessian = _tangent(model, data, free, torque, multipliers)
        else:
            hessian = stiffness  # diagonal
        force, jac, violation = _equilibrium(model, data, free, torque)
        update, multipliers = _kkt_solve(hessian, jac, force, violation)
        step[:] = 0.0
        step[free] = update
        mujoco.mj_integratePos(model, data.qpos, step, 1.0)
        if np.abs(step).max() < NEWTON_TOLERANCE and np.abs(violation).max(initial=0.0) < NEWTON_TOLERANCE:
            mujoco.mj_forward(model, data)
            return iteration
    if np.abs(step).max() < ACCEPT_TOLERANCE and np.abs(violation).max(initial=0.0) < ACCEPT_TOLERANCE:
        mujoco.mj_forward(model, data)
        return MAX_NEWTON_ITERATIONS
    raise UnloadingError(f"the static solve of the unloaded gear did not converge in {MAX_NEWTON_ITERATIONS} "
                         f"Newton iterations (last update {np.abs(step).max():.3g}).")


def _kkt_solve(hessian: FloatArray, jac: FloatArray, force: FloatArray,
               violation: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(x, λ) of [H Jᵀ; J 0] [x; λ] = [f; −v]. A diagonal H (given as its diagonal, a 1-d
    array) is solved through the Schur complement S = J H⁻¹ Jᵀ of the few weld rows
    (O(n ne²); the dense system is O(n³): 45 ms a solve at 464 dofs); a full H densely."""
    if hessian.ndim == 1:
        scaled = jac / hessian  # J H⁻¹
        try:
            multipliers = np.linalg.solve(scaled @ jac.T, scaled @ force + violation)
        except np.linalg.LinAlgError:
            hessian = np.diag(hessian)
        else:
            return (force - jac.T @ multipliers) / hessian, multipliers
    n, ne = force.size, violation.size
    kkt = np.zeros((n + ne, n + ne))
    kkt[:n, :n] = hessian
    kkt[:n, n:] = jac.T
    kkt[n:, :n] = jac
    solution = np.linalg.solve(kkt, np.concatenate([force, -violation]))
    return solution[:n], solution[n:]


def settled_corner_height(model: mujoco.MjModel, data: mujoco.MjData, controller, sensors,
                          touchdown_fuselage_qpos: FloatArray) -> FloatArray:
    """Corner heights (``DropHistory.corner_height``) of the unloaded gear [m], shape (4,).

    Solved on a copy of ``data`` with the fuselage put back to its touchdown pose
    (``touchdown_fuselage_qpos`` at ``sensors.fuselage_qpos``), so that the residual
    deflection is measured in the frame the deflections are (the controller's plastic
    state is advanced by any reverse yielding).
    """
    scratch = mujoco.MjData(model)
    scratch.qpos[:] = data.qpos
    scratch.qpos[sensors.fuselage_qpos] = touchdown_fuselage_qpos
    solve_unloaded(model, scratch, controller, sensors.fuselage_dof)
    return sensors.corner_heights(scratch)
