"""The drop's step loop, compiled: MuJoCo's step, the callback, the ledger and the recorder.

:func:`drop_steps` takes up to a given number of steps in one compiled call. Each step is
what :class:`mjgear.simulation.runner.DropRun` describes: ``mj_step1`` (positions, contacts,
velocities), the control kernel (:func:`mjgear.kernels.callback.drop_callback`: plastic hinges,
bristle friction, dampers, exactly what MuJoCo's control callback would run at that
point of ``mj_step``), ``mj_step2`` (forces, constraint solver, integration), then a
sample of the state the step started from when one is due
(:func:`mjgear.kernels.callback.record_sample`), the work of the step's forces
(:func:`mjgear.kernels.callback.after_drop_step`) and, at a sample, the impact watch
(:func:`impact_over`). ``mj_step1`` + ``mj_step2`` is ``mj_step`` bit for bit for the
models' implicitfast integrator (tests/test_loop.py).

MuJoCo's contacts and constraint rows move with every step; they are read through the
offsets of :func:`mjgear.kernels.native.layout` (see :mod:`mjgear.kernels.native`).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from mjgear.kernels.callback import after_drop_step, drop_callback, record_sample
from mjgear.kernels.native import (call_contact_force, call_model_data, double_array, int_array, read_address, read_double,
                            read_int)

# statuses of drop_steps
STEPS_DONE = 0
"""The steps asked for were taken."""
IMPACT_OVER = 1
"""The impact watch says the impact is over (after the step of the last sample)."""
TIME_UP = 2
"""The simulated time reached the end asked for."""
TOO_MANY_CONTACTS = 3
"""A step found more contacts than the buffers hold (no step was completed)."""
DIVERGED = 4
"""MuJoCo counted a non-finite position, velocity or acceleration in the step (which was
not booked: the state is garbage; the drop model's auto-reset is off, so its contacts and
constraint rows were not rebuilt under the loop mid-step)."""

# the watch's state, a float array (NaN: not yet)
WATCH_COMPRESSED, WATCH_REBOUNDING, WATCH_SETTLE_SINCE, WATCH_AIRBORNE_SINCE, WATCH_PEAK_FORCE, WATCH_PLASTIC_SUM, \
    WATCH_YIELDED_AT = range(7)
WATCH_STATE_SIZE = 7


def initial_watch_state() -> np.ndarray:
    """The state of an impact watch at touchdown."""
    state = np.zeros(WATCH_STATE_SIZE)
    state[WATCH_SETTLE_SINCE] = state[WATCH_AIRBORNE_SINCE] = math.nan
    return state


@numba.njit(cache=True, nogil=True)
def impact_over(state, t, vz, ground_force, plastic_sum, weight, early, limits):  # pragma: no cover - compiled
    """Whether the impact phase is over, from one sample (see
    :class:`mjgear.simulation.runner.ImpactWatch`, which owns ``state`` and ``limits``).

    ``t`` [s], fuselage sink velocity ``vz`` [m/s], ``ground_force`` [N], summed
    accumulated plastic rotation ``plastic_sum`` [rad], ``weight`` [N]; ``limits`` =
    (LIFTOFF_FORCE, LIFTOFF_TIME, PLASTIC_QUIET_ROTATION, PLASTIC_QUIET_TIME,
    UNLOADED_FORCE_FRACTION, REBOUND_SPEED, SETTLED_SPEED, SETTLE_TIME).
    """
    liftoff_force, liftoff_time, quiet_rotation, quiet_time, unloaded_fraction, rebound_speed, settled_speed, \
        settle_time = limits[0], limits[1], limits[2], limits[3], limits[4], limits[5], limits[6], limits[7]
    if state[WATCH_COMPRESSED] == 0.0 and vz >= 0.0:
        state[WATCH_COMPRESSED] = 1.0  # maximum compression passed
    compressed = state[WATCH_COMPRESSED] != 0.0
    if compressed and state[WATCH_REBOUNDING] == 0.0 and vz > rebound_speed:
        state[WATCH_REBOUNDING] = 1.0
    if ground_force > state[WATCH_PEAK_FORCE]:
        state[WATCH_PEAK_FORCE] = ground_force
    if plastic_sum > state[WATCH_PLASTIC_SUM] + quiet_rotation:
        state[WATCH_PLASTIC_SUM] = plastic_sum
        state[WATCH_YIELDED_AT] = t
    if ground_force < liftoff_force * weight:
        if math.isnan(state[WATCH_AIRBORNE_SINCE]):
            state[WATCH_AIRBORNE_SINCE] = t
    else:
        state[WATCH_AIRBORNE_SINCE] = math.nan
    airborne = state[WATCH_AIRBORNE_SINCE]
    if state[WATCH_REBOUNDING] != 0.0 and (vz <= 0.0 or (not math.isnan(airborne) and t - airborne > liftoff_time)):
        return True  # the rebound has passed: apex reached, or the skids have left the ground
    if early and compressed and t - state[WATCH_YIELDED_AT] > quiet_time \
            and ground_force < unloaded_fraction * state[WATCH_PEAK_FORCE]:
        return True  # plastic state frozen and the gear unloading
    if compressed and abs(vz) < settled_speed:
        if math.isnan(state[WATCH_SETTLE_SINCE]):
            state[WATCH_SETTLE_SINCE] = t
        return t - state[WATCH_SETTLE_SINCE] > settle_time  # no rebound: the gear has settled
    state[WATCH_SETTLE_SINCE] = math.nan
    return False


@numba.njit(cache=True, nogil=True)
def _divergence_count(data, layout):  # pragma: no cover - compiled
    """MuJoCo's counts of non-finite positions, velocities and accelerations, summed."""
    return read_int(data + layout[11]) + read_int(data + layout[12]) + read_int(data + layout[13])


@numba.njit(cache=True, nogil=True)
def gather_contacts(data, layout, contact_layout, pairs, positions, frames, dist, efc_address):  # pragma: no cover - compiled
    """Copy the current contacts' geoms, positions, frames, distances and constraint
    addresses into the buffers; the number of contacts, or −1 if they do not fit."""
    n = read_int(data + layout[0])
    if n > pairs.shape[0]:
        return -1
    base = read_address(data + layout[5])
    size = contact_layout[5]
    for i in range(n):
        c = base + i * size
        dist[i] = read_double(c + contact_layout[0])
        for k in range(3):
            positions[i, k] = read_double(c + contact_layout[1] + 8 * k)
        for k in range(9):
            frames[i, k] = read_double(c + contact_layout[2] + 8 * k)
        pairs[i, 0] = read_int(c + contact_layout[3])
        pairs[i, 1] = read_int(c + contact_layout[3] + 4)
        efc_address[i] = read_int(c + contact_layout[4])
    return n


@numba.njit(cache=True, nogil=True)
def ground_forces(addresses, n, pairs, frames, dist, efc_address, efc_force, side_of_geom, half, frictionless,
                  force):  # pragma: no cover - compiled
    """World-z ground force on the left and right skids [N] and the deepest penetration
    [m] of the step's ``n`` contacts. Frictionless (condim 1) contacts: each one's normal
    force times its normal's z component; with MuJoCo's friction, ``mj_contactForce``
    (``force``: a 6-double scratch buffer)."""
    left = right = 0.0
    deepest = 0.0
    for i in range(n):
        a = efc_address[i]
        if a < 0 or a >= efc_force.shape[0]:
            continue  # a contact without a constraint row carries no force
        if frictionless:
            fz = abs(efc_force[a] * frames[i, 2])
        else:
            call_contact_force(addresses[5], addresses[0], addresses[1], np.int64(i), force.ctypes.data)
            fz = abs(force[0] * frames[i, 2] + force[1] * frames[i, 5] + force[2] * frames[i, 8])
        g = pairs[i, 1] if side_of_geom[pairs[i, 0]] == 0 else pairs[i, 0]
        if side_of_geom[g] > 0:
            left += fz
        else:
            right += fz
        if dist[i] < deepest:
            deepest = dist[i]
    if half:
        right = left
    return left, right, -deepest


@numba.njit(cache=True, nogil=True)
def drop_steps(max_steps, t_end, phase, addresses, layout, contact_layout, counters, views, contacts, hinges,
               dampers, with_friction, friction, ledger, recorder, watching, watch):  # pragma: no cover - compiled
    """Take up to ``max_steps`` steps of a drop (module docstring) before ``t_end`` [s];
    the status (STEPS_DONE, IMPACT_OVER, TIME_UP, TOO_MANY_CONTACTS).

    ``addresses``: mjModel, mjData, then :data:`mjgear.kernels.native.FUNCTIONS`; ``layout``,
    ``contact_layout``: :func:`mjgear.kernels.native.layout` (the contact size last);
    ``counters``: steps taken, samples taken (updated); the tuples ``views`` (MjData's
    fixed arrays), ``contacts`` (buffers), ``hinges``, ``dampers``, ``friction``,
    ``ledger``, ``recorder`` and ``watch`` as :class:`mjgear.simulation.runner.DropRun` binds them.
    """
    model, data = addresses[0], addresses[1]
    qpos, qvel, qfrc_applied, ten_velocity, ctrl, geom_xpos, geom_xmat, cdof, subtree_com, qfrc_constraint, \
        qfrc_actuator, xfrc_applied, xipos, xquat, subtree_linvel, site_xpos, energy = views
    pairs, positions, frames, dist, efc_address, force = contacts
    qvel_before, qpos_before, damping, v_mid, works, h, fuselage, vz_dof, sparse, nv, qfrc_friction, slots, \
        normal = ledger
    record_every, scalars, sites, damper_out, qpos_out, plastic_out, equivalent_out, work_out, side_of_geom, half, \
        frictionless, roots, root_mass, body_mass, gravity, kinetic0, potential0, site_ids, mirror = recorder
    watch_state, weight, early, limits = watch
    plastic_rotation, equivalent_rotation, accumulated, plastic_work = hinges[6], hinges[8], hinges[7], hinges[10]
    damper_force, damper_tendons = dampers[3], dampers[0]
    for _ in range(max_steps):
        if read_double(data + layout[4]) >= t_end:
            return TIME_UP
        warnings = _divergence_count(data, layout)
        recording = (counters[0] + 1) % record_every == 0
        qvel_before[:] = qvel
        if recording:
            qpos_before[:] = qpos
        call_model_data(addresses[2], model, data)  # mj_step1
        if _divergence_count(data, layout) != warnings:
            return DIVERGED
        n = gather_contacts(data, layout, contact_layout, pairs, positions, frames, dist, efc_address)
        if n < 0:
            return TOO_MANY_CONTACTS
        drop_callback(qpos, qvel, qfrc_applied, ten_velocity, ctrl, geom_xpos, geom_xmat, cdof, subtree_com,
                      hinges[0], hinges[1], hinges[2], hinges[3], hinges[4], hinges[5], hinges[6], hinges[7],
                      hinges[8], hinges[9], hinges[10], hinges[11], hinges[12], hinges[13], hinges[14], hinges[15],
                      hinges[16], hinges[17], hinges[18],
                      dampers[0], dampers[1], dampers[2], dampers[3], dampers[4],
                      with_friction, pairs[:n], positions[:n], friction[0], friction[1], friction[2], friction[3],
                      friction[4], friction[5], friction[6], friction[7], friction[8], friction[9], friction[10],
                      friction[11], friction[12], friction[13], friction[14], friction[15])
        call_model_data(addresses[3], model, data)  # mj_step2
        counters[0] += 1
        if _divergence_count(data, layout) != warnings:
            return DIVERGED
        nefc, n_jacobian = read_int(data + layout[2]), read_int(data + layout[3])
        efc_force = double_array(read_address(data + layout[6]), nefc)
        if not sparse:
            n_jacobian = nefc * nv
        if recording:
            # the state energies are those of q_n, v_n: record before adding step n's work
            left, right, penetration = ground_forces(addresses, n, pairs, frames, dist, efc_address, efc_force,
                                                     side_of_geom, half, frictionless, force)
            call_model_data(addresses[4], model, data)  # mj_subtreeVel: from cvel, still that of state n
            record_sample(counters[1], scalars, sites, damper_out, qpos_out, plastic_out, equivalent_out, work_out,
                          read_double(data + layout[4]) - h, phase, left, right, penetration, fuselage, vz_dof,
                          qpos_before, qvel_before, xipos, xquat, xfrc_applied, roots, root_mass, subtree_linvel,
                          body_mass, gravity, kinetic0, potential0, energy[1], works, site_ids, site_xpos,
                          damper_force, damper_tendons, ten_velocity, plastic_rotation, equivalent_rotation,
                          plastic_work)
            counters[1] += 1
        after_drop_step(qvel_before, qvel, damping, qfrc_constraint, qfrc_actuator, qfrc_friction, v_mid, works, h,
                        xfrc_applied, fuselage, vz_dof, read_int(data + layout[1]), efc_force,
                        double_array(read_address(data + layout[7]), n_jacobian),
                        int_array(read_address(data + layout[8]), nefc),
                        int_array(read_address(data + layout[9]), nefc),
                        int_array(read_address(data + layout[10]), n_jacobian), sparse, nv, with_friction, n,
                        efc_address[:n], slots, normal)
        if recording and watching:
            row = scalars[counters[1] - 1]
            if impact_over(watch_state, read_double(data + layout[4]), row[6], (row[2] + row[3]) * mirror,
                           accumulated.sum(), weight, early, limits):
                return IMPACT_OVER
    return STEPS_DONE
