"""Compiled kernels for the per-step hot path (numba).

numba is a dependency because the hinge law runs in MuJoCo's control callback at
every step: the vectorized numpy form costs ~15 µs per call for 60 hinges (≈25
small-array numpy calls), the compiled loop ~1 µs (benchmarks/bench_hinge.py).
The numpy form stays in :meth:`mjgear.structure.hinge.HingeLaw.update_numpy` as the
reference the kernel is tested against.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from mjgear.kernels.friction import friction_kernel


SMALL_MOMENT = 1e-6
"""Below this hinge moment [N·m] the element's moment gradient is taken as 0 (mjgear.structure.hinge's too)."""


@numba.njit(cache=True, nogil=True)
def _table_alpha(table, i, g, w, theta, inverse_step, theta_fail, last_node, last_segment, n_gradients):  # pragma: no cover - compiled
    """α of hinge i's table at rotation θ* and gradient node g + w (linear in both; beyond
    the failure rotation one-for-one)."""
    excess = theta - theta_fail
    if excess < 0.0:
        excess = 0.0
    u = (theta - excess) * inverse_step
    if u > last_node:
        u = last_node
    j = int(u)
    if j > last_segment:
        j = last_segment
    f = u - j
    alpha = table[i, g, j] + f * (table[i, g, j + 1] - table[i, g, j])
    if n_gradients > 1:
        upper = table[i, g + 1, j] + f * (table[i, g + 1, j + 1] - table[i, g + 1, j])
        alpha += w * (upper - alpha)
    return alpha + excess


@numba.njit(cache=True, nogil=True)
def hinge_update(
    bending_rotation: np.ndarray,
    plastic_rotation: np.ndarray,
    accumulated_plastic_rotation: np.ndarray,
    equivalent_rotation: np.ndarray,
    moment_gradient: np.ndarray,
    plastic_work: np.ndarray,
    inverse_rotation_step: np.ndarray,
    failure_rotation: np.ndarray,
    gradient_table: np.ndarray,
    gradient_pairs: np.ndarray,
    gradient_scale: np.ndarray,
    gradient_mapping: np.ndarray,
    bending_stiffness: np.ndarray,
    moment: np.ndarray,
) -> None:  # pragma: no cover - compiled
    """Radial-return update of every hinge, in place (see :mod:`mjgear.structure.hinge`): with one
    gradient node α is the table at θ*; with several, α grows by the table's increment from
    the last θ* to this one at the element's moment gradient r of the last update
    (:mod:`mjgear.structure.plastic_zone`); the plastic work is added (trapezoid in the yield moment),
    then r is read from the new moments."""
    n_hinges = bending_rotation.shape[1]
    n_gradients = gradient_table.shape[1]
    last_node = gradient_table.shape[2] - 1.0
    last_segment = gradient_table.shape[2] - 2
    for i in range(n_hinges):
        d0 = bending_rotation[0, i] - plastic_rotation[0, i]
        d1 = bending_rotation[1, i] - plastic_rotation[1, i]
        r = math.sqrt(d0 * d0 + d1 * d1)
        theta_star = r + accumulated_plastic_rotation[i]
        if theta_star > equivalent_rotation[i]:
            g = 0
            w = 0.0
            if n_gradients > 1:
                # the table's node coordinate u = asinh(r / r₀) / asinh(1 / r₀): mapping = (1/r₀, 1/asinh(1/r₀))
                v = (math.asinh(moment_gradient[i] * gradient_mapping[0]) * gradient_mapping[1] + 1.0) * 0.5 * (n_gradients - 1)
                if not v > 0.0:  # also a NaN gradient
                    v = 0.0
                g = int(v)
                if g > n_gradients - 2:
                    g = n_gradients - 2
                w = v - g
            old = accumulated_plastic_rotation[i]
            alpha = _table_alpha(gradient_table, i, g, w, theta_star, inverse_rotation_step[i], failure_rotation[i],
                                 last_node, last_segment, n_gradients)
            if n_gradients > 1:
                # the table's increment at this gradient from the last θ* to this one (the
                # midpoint law reads α at θ* itself): α cannot climb to the envelope of the
                # gradients a vibrating moment visits
                alpha = old + alpha - _table_alpha(gradient_table, i, g, w, equivalent_rotation[i],
                                                   inverse_rotation_step[i], failure_rotation[i], last_node,
                                                   last_segment, n_gradients)
            if alpha > old:
                k = bending_stiffness[i]
                plastic_work[i] += 0.5 * (k * (equivalent_rotation[i] - old) + k * (theta_star - alpha)) * (alpha - old)
                scale = (alpha - old) / r
                plastic_rotation[0, i] += scale * d0
                plastic_rotation[1, i] += scale * d1
                accumulated_plastic_rotation[i] = alpha
            equivalent_rotation[i] = theta_star
        moment[0, i] = bending_stiffness[i] * (bending_rotation[0, i] - plastic_rotation[0, i])
        moment[1, i] = bending_stiffness[i] * (bending_rotation[1, i] - plastic_rotation[1, i])
    if n_gradients > 1:
        for i in range(n_hinges):
            a = gradient_pairs[i, 0]
            b = gradient_pairs[i, 1]
            m_i = math.sqrt(moment[0, i] * moment[0, i] + moment[1, i] * moment[1, i])
            if a < 0 or not m_i > SMALL_MOMENT:
                moment_gradient[i] = 0.0
                continue
            m_a = math.sqrt(moment[0, a] * moment[0, a] + moment[1, a] * moment[1, a])
            m_b = math.sqrt(moment[0, b] * moment[0, b] + moment[1, b] * moment[1, b])
            value = gradient_scale[i] * (m_b - m_a) / m_i
            if not (value == value):  # NaN (a non-finite neighbour): no gradient
                value = 0.0
            if value > 1.0:
                value = 1.0
            elif value < -1.0:
                value = -1.0
            moment_gradient[i] = value


@numba.njit(cache=True, nogil=True)
def plastic_hinge_step(
    qpos: np.ndarray,
    qfrc_applied: np.ndarray,
    qadr_in: np.ndarray,
    qadr_out: np.ndarray,
    dof_in: np.ndarray,
    dof_out: np.ndarray,
    bending_rotation: np.ndarray,
    plastic_rotation: np.ndarray,
    accumulated_plastic_rotation: np.ndarray,
    equivalent_rotation: np.ndarray,
    moment_gradient: np.ndarray,
    plastic_work: np.ndarray,
    inverse_rotation_step: np.ndarray,
    failure_rotation: np.ndarray,
    gradient_table: np.ndarray,
    gradient_pairs: np.ndarray,
    gradient_scale: np.ndarray,
    gradient_mapping: np.ndarray,
    bending_stiffness: np.ndarray,
    moment: np.ndarray,
) -> None:  # pragma: no cover - compiled
    """The control callback's work in one call: gather the bending rotations θ from
    ``qpos``, update the hinge law (:func:`hinge_update`), and write the plastic torques
    k_e θ_p into ``qfrc_applied`` (see :mod:`mjgear.simulation.controller`)."""
    n_hinges = qadr_in.shape[0]
    for i in range(n_hinges):
        bending_rotation[0, i] = qpos[qadr_in[i]]
        bending_rotation[1, i] = qpos[qadr_out[i]]
    hinge_update(bending_rotation, plastic_rotation, accumulated_plastic_rotation, equivalent_rotation, moment_gradient,
                 plastic_work, inverse_rotation_step, failure_rotation, gradient_table, gradient_pairs, gradient_scale,
                 gradient_mapping, bending_stiffness, moment)
    for i in range(n_hinges):
        qfrc_applied[dof_in[i]] = bending_stiffness[i] * plastic_rotation[0, i]
        qfrc_applied[dof_out[i]] = bending_stiffness[i] * plastic_rotation[1, i]


@numba.njit(cache=True, nogil=True)
def damper_step(ten_velocity: np.ndarray, tendons: np.ndarray, rate: float, cutoff: float, force: np.ndarray,
                ctrl: np.ndarray, actuators: np.ndarray) -> None:  # pragma: no cover - compiled
    """Damper forces F = −sign(v) min(c |v|, F_cut) = −clip(c v, −F_cut, F_cut) along the
    damper tendons, into ``force`` and the motors' ``ctrl``."""
    for i in range(tendons.shape[0]):
        f = -rate * ten_velocity[tendons[i]]
        if f > cutoff:
            f = cutoff
        elif f < -cutoff:
            f = -cutoff
        force[i] = f
        ctrl[actuators[i]] = f


@numba.njit(cache=True, nogil=True)
def step_work(qvel_before: np.ndarray, qvel: np.ndarray, damping: np.ndarray, qfrc_constraint: np.ndarray,
              qfrc_actuator: np.ndarray, qfrc_friction: np.ndarray, v_mid: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover - compiled
    """The step's mean velocity v_mid = ½(v_n + v_{n+1}) and, per unit step length, the
    powers booked by :class:`mjgear.simulation.runner.EnergyLedger`: out = (D v_{n+1}·v_mid,
    qfrc_constraint·v_mid, qfrc_actuator·v_mid, qfrc_friction·v_mid)."""
    structural = constraint = actuator = friction = 0.0
    for d in range(qvel.shape[0]):
        v = 0.5 * (qvel_before[d] + qvel[d])
        v_mid[d] = v
        structural += damping[d] * qvel[d] * v
        constraint += qfrc_constraint[d] * v
        actuator += qfrc_actuator[d] * v
        friction += qfrc_friction[d] * v
    out[0] = structural
    out[1] = constraint
    out[2] = actuator
    out[3] = friction


@numba.njit(cache=True, nogil=True)
def drop_callback(qpos, qvel, qfrc_applied, ten_velocity, ctrl, geom_xpos, geom_xmat, cdof, subtree_com,
                  plastic, qadr_in, qadr_out, dof_in, dof_out, bending_rotation, plastic_rotation,
                  accumulated_plastic_rotation, equivalent_rotation, moment_gradient, plastic_work,
                  inverse_rotation_step, failure_rotation, gradient_table, gradient_pairs, gradient_scale,
                  gradient_mapping, bending_stiffness, moment,
                  damper_tendons, rate, cutoff, damper_force, damper_actuators,
                  with_friction, geom_pairs, contact_pos, ground, geom_body, application_height, body_root,
                  dof_pointer, dof_index, stiffness, damping, mu, anchor, active, normal, force, sliding, slots,
                  qfrc_friction) -> None:  # pragma: no cover - compiled
    """The drop's control callback in one compiled call: plastic torques
    (:func:`plastic_hinge_step`), ground friction (:func:`mjgear.kernels.friction.friction_kernel`)
    and dampers (:func:`damper_step`); see :class:`mjgear.simulation.controller.DropController`."""
    if with_friction:
        qfrc_applied[:] = 0.0  # rebuilt every step: plastic torques, then friction
    if plastic:
        plastic_hinge_step(qpos, qfrc_applied, qadr_in, qadr_out, dof_in, dof_out, bending_rotation, plastic_rotation,
                           accumulated_plastic_rotation, equivalent_rotation, moment_gradient, plastic_work,
                           inverse_rotation_step, failure_rotation, gradient_table, gradient_pairs, gradient_scale,
                           gradient_mapping, bending_stiffness, moment)
    if with_friction:
        friction_kernel(geom_pairs, contact_pos, ground, geom_xpos, geom_xmat, geom_body, application_height, cdof,
                        subtree_com, body_root,
                        qvel, dof_pointer, dof_index, stiffness, damping, mu, anchor, active, normal, force, sliding,
                        slots, qfrc_friction, qfrc_applied)
    damper_step(ten_velocity, damper_tendons, rate, cutoff, damper_force, ctrl, damper_actuators)


@numba.njit(cache=True, nogil=True)
def after_drop_step(qvel_before, qvel, damping, qfrc_constraint, qfrc_actuator, qfrc_friction, v_mid, works, h,
                    xfrc_applied, fuselage, vz_dof, n_welds, efc_force, efc_j, efc_j_rownnz, efc_j_rowadr, efc_j_colind,
                    sparse, nv, with_friction, n_contacts, efc_address, slots, normal) -> None:  # pragma: no cover - compiled
    """After a drop's step, in one call: v_mid; the work of the step's forces added to
    ``works`` (damper, structural damping, contact, constraint, lift); for the friction law,
    the normal force of every contact of the step, by slot.

    Constraint work: all rows f·(J v_mid) = qfrc_constraint·v_mid; the welds' rows (the
    equality rows, MuJoCo's first ``n_welds``, their Jacobian read from ``efc_j``, sparse or
    dense) apart: ideally none, a soft weld stores and loses a little; the rest is the
    ground contacts' (normal), to which the callback's friction adds its own."""
    power = np.empty(4)
    step_work(qvel_before, qvel, damping, qfrc_constraint, qfrc_actuator, qfrc_friction, v_mid, power)
    welds = 0.0
    for r in range(n_welds):
        row_velocity = 0.0
        if sparse:
            start = efc_j_rowadr[r]
            for k in range(efc_j_rownnz[r]):
                row_velocity += efc_j[start + k] * v_mid[efc_j_colind[start + k]]
        else:
            for d in range(nv):
                row_velocity += efc_j[r * nv + d] * v_mid[d]
        welds += efc_force[r] * row_velocity
    works[0] -= h * power[2]
    works[1] += h * power[0]
    works[2] -= h * (power[1] - welds + power[3])
    works[3] -= h * welds
    works[4] += h * xfrc_applied[fuselage, 2] * v_mid[vz_dof]
    if with_friction:
        normal[:] = 0.0
        for i in range(n_contacts):
            a = efc_address[i]
            if 0 <= a < efc_force.shape[0]:  # a contact without a constraint row carries no force
                normal[slots[i]] = efc_force[a]


@numba.njit(cache=True, nogil=True)
def record_sample(row, scalars, sites, dampers, qpos_out, plastic_out, equivalent_out, work_out, time, phase, left, right,
                  penetration, fuselage, vz_dof, qpos, qvel, xipos, xquat, xfrc_applied, roots, root_mass,
                  subtree_linvel, body_mass, gravity, kinetic0, potential0, kinetic, ledger, site_ids, site_xpos,
                  damper_force, damper_tendons, ten_velocity, plastic_rotation, equivalent_rotation,
                  plastic_work):  # pragma: no cover - compiled
    """One sample of :class:`mjgear.simulation.runner.Recorder` into row ``row`` of its arrays
    (columns: Recorder.SCALARS; ``ledger`` = damper, structural, contact, constraint, lift
    work so far)."""
    potential = 0.0
    for b in range(body_mass.shape[0]):
        potential += body_mass[b] * xipos[b, 2]
    potential *= gravity
    momentum = 0.0
    for k in range(roots.shape[0]):
        momentum += root_mass[k] * subtree_linvel[roots[k], 2]
    s = scalars[row]
    s[0] = time
    s[1] = phase
    s[2] = left
    s[3] = right
    s[4] = penetration
    s[5] = xipos[fuselage, 2]
    s[6] = qvel[vz_dof]
    for a in range(4):
        s[7 + a] = xquat[fuselage, a]
    s[11] = xfrc_applied[fuselage, 2]
    s[12] = momentum
    s[13] = kinetic0 + (potential0 - potential) + ledger[4]  # the input: ½ m v0² + gravity's and lift's work
    s[14] = kinetic
    for a in range(4):
        s[15 + a] = ledger[a]
    for k in range(site_ids.shape[0]):
        sites[row, k] = site_xpos[site_ids[k], 2]
    for k in range(damper_tendons.shape[0]):
        dampers[row, 0, k] = damper_force[k]
        dampers[row, 1, k] = ten_velocity[damper_tendons[k]]
    qpos_out[row] = qpos
    plastic_out[row] = plastic_rotation
    equivalent_out[row] = equivalent_rotation
    work_out[row] = plastic_work
