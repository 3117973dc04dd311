"""The compiled step loop of a drop (mjgear.kernels.loop, mjgear.kernels.native) against MuJoCo's own.

The loop calls mj_step1, the controller's kernel and mj_step2 itself and reads MuJoCo's
contacts and constraint rows through struct offsets. Its reference is the plain way:
``mj_step`` with the same controller installed as MuJoCo's control callback and the
friction law's normal forces handed over after each step. Both are the same arithmetic,
so the states must agree bit for bit (tolerance 0), with the bristle friction and with
MuJoCo's.
"""

from __future__ import annotations

import ctypes
import math

import mujoco
import numpy as np
import pytest

import mjgear
from mjgear.kernels import loop as _loop
from mjgear.kernels import native as _native
from mjgear.simulation.controller import control_callback
from mjgear.errors import SimulationError
from mjgear.gear.geometry import ModelSettings
from mjgear.model.mjcf import gear_model
from mjgear.simulation.runner import DropRun, ImpactWatch, start_drop

STEPS = 600  # 44 ms of the reference drop: touchdown, the friction sticking and sliding, yield


def _touchdown(case: mjgear.DropCase, settings: ModelSettings | None = None):
    design = mjgear.GearDesign.reference()
    generated = gear_model(design, friction=case.friction, symmetric=case.half_model,
                           **({"settings": settings} if settings is not None else {}))
    model = generated.compile()
    data = mujoco.MjData(model)
    controller = start_drop(model, data, generated, design, case)
    return model, data, generated, controller


@pytest.mark.parametrize(("case", "settings"), [
    (mjgear.DropCase(), None),
    (mjgear.DropCase(roll=math.radians(5.0)), None),
    (mjgear.DropCase(pitch=math.radians(5.0)), ModelSettings(friction_model="mujoco")),
], ids=["level-half-bristle", "roll-full-bristle", "pitch-half-mujoco-friction"])
def test_the_compiled_loop_steps_as_mj_step_with_the_callback(case, settings):
    model, data, generated, controller = _touchdown(case, settings)
    run = DropRun(model, data, generated, controller)
    assert run.advance(0, STEPS) == _loop.STEPS_DONE and run.step == STEPS
    model_b, data_b, _, controller_b = _touchdown(case, settings)
    sampled, works = _reference_steps(model_b, data_b, controller_b, run)
    assert data.ncon > 0 and controller.state.accumulated_plastic_rotation.max() > 0.0  # on the ground, yielding
    np.testing.assert_array_equal(data.qpos, data_b.qpos)
    np.testing.assert_array_equal(data.qvel, data_b.qvel)
    np.testing.assert_array_equal(controller.state.plastic_rotation, controller_b.state.plastic_rotation)
    if controller.friction is not None:
        np.testing.assert_array_equal(controller.friction.anchor, controller_b.friction.anchor)
        np.testing.assert_array_equal(controller.friction.normal, controller_b.friction.normal)
    assert data.time == data_b.time
    # one sample every record_every steps, of the state each sampled step started from
    assert run.recorder.n == STEPS // run.record_every
    np.testing.assert_array_equal(run.recorder.arrays["qpos"][: run.recorder.n], sampled)
    # the ledger's works (damper, structural, contact, welds, lift) against numpy's, from
    # MuJoCo's dense constraint Jacobian: the same sums in another order (rtol 1e-9)
    scale = np.abs(works).max()
    np.testing.assert_allclose(run.ledger.works, works, rtol=1e-9, atol=1e-12 * scale)
    assert abs(works[2]) > 10.0 * abs(works[3]) > 0.0  # both there, the welds' the smaller
    np.testing.assert_allclose(run.recorder.column("time")[:3], np.arange(1, 4) * run.record_every * model.opt.timestep
                               - model.opt.timestep, rtol=1e-12)


def _reference_steps(model, data, controller, run):
    """STEPS of ``mj_step`` with ``controller`` as MuJoCo's callback; the positions at the
    start of every sampled step, and the works of the ledger, in numpy."""
    h = model.opt.timestep
    fuselage, vz_dof = run.sensors.fuselage, run.sensors.vz_dof
    works, sampled = np.zeros(5), []
    friction = controller.friction
    with control_callback(controller):
        for k in range(STEPS):
            if (k + 1) % run.record_every == 0:
                sampled.append(data.qpos.copy())
            v_before = data.qvel.copy()
            mujoco.mj_step(model, data)
            v_mid = 0.5 * (v_before + data.qvel)
            jacobian = np.zeros((data.nefc, model.nv))
            if mujoco.mj_isSparse(model):
                mujoco.mju_sparse2dense(jacobian, data.efc_J, data.efc_J_rownnz, data.efc_J_rowadr, data.efc_J_colind)
            else:
                jacobian = data.efc_J.reshape(data.nefc, model.nv)
            welds = data.efc_force[: data.ne] @ (jacobian[: data.ne] @ v_mid)
            friction_power = friction.qfrc @ v_mid if friction is not None else 0.0
            works += h * np.array([-data.qfrc_actuator @ v_mid, model.dof_damping * data.qvel @ v_mid,
                                   -(data.qfrc_constraint @ v_mid - welds + friction_power), -welds,
                                   data.xfrc_applied[fuselage, 2] * v_mid[vz_dof]])
            controller.after_step(model, data)
    return np.array(sampled), works


def test_the_struct_offsets_read_what_the_bindings_read():
    """Mid-impact, with contacts, welds and constraint rows: the compiled readers at the
    layout's offsets give the bindings' values."""
    model, data, generated, controller = _touchdown(mjgear.DropCase())
    DropRun(model, data, generated, controller).advance(0, 300)
    offsets, contact_offsets, contact_size = _native.layout()
    field = dict(zip(_native.DATA_FIELDS, offsets))
    base = data._address
    assert data.ncon > 0 and data.ne > 0
    assert _native.read_int(base + field["ncon"]) == data.ncon
    assert _native.read_int(base + field["ne"]) == data.ne
    assert _native.read_int(base + field["nefc"]) == data.nefc
    assert _native.read_double(base + field["time"]) == data.time
    force = _native.double_array(_native.read_address(base + field["efc_force"]), data.nefc)
    np.testing.assert_array_equal(force, data.efc_force)
    n = data.ncon
    buffers = (np.zeros((n, 2), dtype=np.int32), np.zeros((n, 3)), np.zeros((n, 9)), np.zeros(n), np.zeros(n, dtype=np.int32))
    assert _loop.gather_contacts(base, offsets, np.append(contact_offsets, contact_size), *buffers) == n
    contact = data.contact
    for buffer, expected in zip(buffers, (contact.geom, contact.pos, contact.frame, contact.dist, contact.efc_address)):
        np.testing.assert_array_equal(buffer, expected)
    small = tuple(b[: n - 1] for b in buffers)  # buffers that cannot hold them
    assert _loop.gather_contacts(base, offsets, np.append(contact_offsets, contact_size), *small) == -1


def test_a_mujoco_laid_out_otherwise_is_refused(monkeypatch):
    """If MuJoCo's structs were not laid out as computed (here: a field type taken as
    half its size), the layout check refuses to hand out offsets."""
    monkeypatch.setitem(_native._C_VALUES, "mjtSize", ctypes.c_uint32)
    _native._struct.cache_clear()
    try:
        with pytest.raises(RuntimeError, match="not laid out as mjgear computed"):
            _native.layout.__wrapped__()
    finally:
        monkeypatch.undo()
        _native._struct.cache_clear()
    assert _native.layout.__wrapped__()[2] == ctypes.sizeof(_native._struct("mjContact"))


def test_more_contacts_than_the_buffers_hold_stop_the_drop(monkeypatch):
    import mjgear.simulation.runner as simulate

    monkeypatch.setattr(simulate, "contact_capacity", lambda model: 2)
    with pytest.raises(SimulationError, match=r"contacts, more than the 2 the step loop holds"):
        mjgear.drop(mjgear.GearDesign.reference())


def _watch(samples, *, early=True, weight=1000.0):
    """Feed ``samples`` (t, vz, ground force, Σα) to a fresh watch; the index where it says over."""
    watch = ImpactWatch(weight, early=early)
    for i, sample in enumerate(samples):
        if watch.over(*sample):
            return i
    return None


DT = 0.7e-3  # sample spacing [s], chosen so that no threshold falls on a sample


def test_the_impact_is_over_at_the_rebound_apex():
    vz = [-2.0, -1.0, 0.0, 0.03, 0.06, 0.5, 0.2, -0.01]  # compression, rebound (> REBOUND_SPEED), apex
    assert _watch([(i * DT, v, 5000.0, 0.1) for i, v in enumerate(vz)], early=False) == 7
    # a rise never faster than REBOUND_SPEED is no rebound: its apex does not end the impact
    slow = [-2.0, 0.0, 0.04, 0.03, -0.01]
    assert _watch([(i * DT, v, 5000.0, 0.1) for i, v in enumerate(slow)], early=False) is None


def test_the_impact_is_over_once_the_skids_have_left_the_ground_long_enough():
    lifting = [(i * DT, -1.0 if i < 2 else 0.5, 5000.0 if i < 4 else 0.0, 0.1) for i in range(40)]
    # off the ground (< LIFTOFF_FORCE W) from sample 4; over LIFTOFF_TIME = 10 ms later: 15 samples
    assert _watch(lifting, early=False) == 4 + 15


def test_the_impact_ends_early_once_the_plastic_state_is_frozen_and_the_gear_unloads():
    samples = []
    for i in range(60):
        vz = -1.0 if i < 10 else 0.01  # the largest compression at sample 10, then nearly still
        plastic = min(i, 12) * 1e-3  # the hinges yield until sample 12
        force = 10_000.0 if i < 20 else 8_500.0  # below 90 % of the peak from sample 20
        samples.append((i * DT, vz, force, plastic))
    # static unloading: quiet for PLASTIC_QUIET_TIME = 10 ms after sample 12 (15 samples)
    assert _watch(samples, early=True) == 12 + 15
    # dynamic: only once settled, |vz| < SETTLED_SPEED for SETTLE_TIME = 30 ms after sample 10
    assert _watch(samples, early=False) == 10 + 43
    loaded = [(t, vz, 10_000.0, p) for t, vz, _, p in samples]
    assert _watch(loaded, early=True) == 10 + 43  # never unloading: only the settling ends it



def test_a_diverging_step_stops_the_loop_at_once_and_reads_nothing_stale():
    """A step far beyond the stability limit: MuJoCo finds non-finite accelerations. With
    its auto-reset it rebuilt the contacts and constraint rows inside mj_step2, and the
    loop went on reading the constraint forces at the addresses of the contacts it had
    gathered before (past the end of the new rows: a ground force of 2e-314 was recorded).
    Now the loop stops in that step, and the drop is run again at smaller steps."""
    from mjgear.simulation.runner import _compile

    case = mjgear.DropCase(timestep=1e-3)
    design = mjgear.GearDesign.reference()
    generated = gear_model(design, friction=case.friction, symmetric=True)
    model = _compile(generated, case)  # the model at that step, as run_drop compiles it
    data = mujoco.MjData(model)
    controller = start_drop(model, data, generated, design, case)
    run = DropRun(model, data, generated, controller)
    status = _loop.drop_steps(
        200, math.inf, 0.0, run._addresses, run._layout, run._contact_layout, run.counters, run._views, run._contacts,
        controller._hinge_arguments, controller._damper_arguments, controller.friction is not None,
        controller._friction_arguments, run._ledger, run.recorder.kernel_arguments(run.ledger, run.record_every),
        False, ImpactWatch.UNWATCHED)
    assert status == _loop.DIVERGED and run.step < 200
    run.recorder.n = int(run.counters[1])
    forces = run.recorder.column("fz_left")
    assert np.isfinite(forces).all() and (np.abs(forces[forces != 0.0]) > 1e-100).all()  # nothing read past the rows
    assert np.isfinite(run.ledger.works).all()  # the diverged step itself was not booked
    # it stopped in the step where the accelerations went bad, before another step found
    # the velocities bad too
    assert data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number == 1
    assert data.warning[mujoco.mjtWarning.mjWARN_BADQVEL].number == 0
    assert model.opt.disableflags & int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
    with pytest.raises(mjgear.errors.NumericalInstabilityError, match="non-finite"):
        run.check()


def test_a_callback_left_installed_is_not_run_by_the_loop():
    """mj_step1 calls MuJoCo's control callback when one is installed: the loop clears it
    for its steps, and puts it back."""
    model, data, generated, controller = _touchdown(mjgear.DropCase())
    calls = []

    def foreign(m, d):
        calls.append(d.time)
        d.qfrc_applied[:] += 1e3

    with control_callback(foreign):
        DropRun(model, data, generated, controller).advance(0, 30)
        assert mujoco.get_mjcb_control() is foreign
    assert not calls
    model_b, data_b, generated_b, controller_b = _touchdown(mjgear.DropCase())
    DropRun(model_b, data_b, generated_b, controller_b).advance(0, 30)
    np.testing.assert_array_equal(data.qpos, data_b.qpos)
