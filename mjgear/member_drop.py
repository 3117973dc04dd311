"""A lumped mass dropped on one member: the single-member drop engineers compare with their
own finite-element drop models (docs/model.md, "Member drop").

The member hangs from the mass at ``mass_arc_length`` on its own supports
(:mod:`mjgear.supports`), its far end just touching the ground. At t = 0 mass and member
move down at the sink speed; gravity acts on both, the rotor lift (``lift_ratio`` × the
mass's weight, constant) on the mass only. The impact ends when the mass, on its way back up
after its deepest point, leaves the ground (lift-off) or turns down again; then its load is
taken off slowly (the lift ramped to the mass's weight, with extra damping) and the
member's residual deflection is read once it has settled.

Energy is booked step by step as in the gear drop (:class:`mjgear.simulate.EnergyLedger`):
the work of the structural damping, of the contact and constraint forces and of the ground
friction on the mid-step velocity; the hinges' elastic energy and plastic work from the
hinge law. Their sum with the kinetic energy balances the input (initial kinetic energy,
gravity work, lift work); ``energy_error`` is the largest mismatch over the run relative
to the largest input.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np
import numpy.typing as npt

from mjgear._validation import check_range
from mjgear.cases import MAX_LIFT_RATIO, MAX_SINK_SPEED
from mjgear.controller import PlasticHingeController, control_callback
from mjgear.errors import SimulationError
from mjgear.geometry import ModelSettings, TubeMember
from mjgear.history import RECORD_INTERVAL
from mjgear.metrics import cfc_filter
from mjgear.mjcf import member_support_model
from mjgear.supports import Support
from mjgear.units import STANDARD_GRAVITY

FloatArray = npt.NDArray[np.float64]

MEMBER_DROP_DAMPING_RATIO = 0.01
"""Structural damping of the member drop on the member's first mode [-] (the gear drop's default)."""
MAX_DURATION = 2.0
"""Longest impact simulated [s]; a mass that has not come back up by then raises an error."""
UNLOAD_TIME = 0.05
"""The mass's load is ramped off over this time [s], then held for as long again."""
UNLOAD_DAMPING_FACTOR = 10.0
"""The structural damping is raised by this factor while unloading (the residual is static)."""


@dataclass(frozen=True, eq=False)
class MemberDropResult:
    """What a member drop gives (SI).

    Attributes
    ----------
    time : ndarray
        Sample times of the impact [s] (every ≈ RECORD_INTERVAL).
    deflection : ndarray
        The mass's travel down since touchdown, less the far end's sinking into the soft
        ground [m].
    ground_force : ndarray
        Vertical ground reaction on the far end, raw [N].
    ground_force_filtered : ndarray
        The same through the CFC 60 filter [N].
    energy : dict of str -> ndarray
        ``input`` and where it went: ``kinetic``, ``elastic``, ``plastic``, ``damping``,
        ``contact`` (ground and constraint forces, with friction) [J].
    peak_ground_force, peak_ground_force_filtered : float
        [N].
    time_of_peak : float
        Time of the raw peak [s].
    max_deflection, residual_deflection : float
        [m]; the residual once the mass's load is off and the member has settled.
    max_strain : float
        Largest hinge strain over the impact [-].
    energy_error : float
        Largest |input − sum| over the largest input [-].
    wall_time : float
        [s].
    n_steps : int
    """

    time: FloatArray = field(repr=False)
    deflection: FloatArray = field(repr=False)
    ground_force: FloatArray = field(repr=False)
    ground_force_filtered: FloatArray = field(repr=False)
    energy: dict[str, FloatArray] = field(repr=False)
    peak_ground_force: float
    peak_ground_force_filtered: float
    time_of_peak: float
    max_deflection: float
    residual_deflection: float
    max_strain: float
    energy_error: float
    wall_time: float
    n_steps: int


def member_drop(
    member: TubeMember,
    mass: float,
    sink_speed: float,
    lift_ratio: float = 2.0 / 3.0,
    *,
    supports: Sequence[Support] = (),
    mass_arc_length: float = 0.0,
    friction: float = 0.35,
    settings: ModelSettings | None = None,
    plastic: bool = True,
    damping_ratio: float = MEMBER_DROP_DAMPING_RATIO,
) -> MemberDropResult:
    """Drop a lumped mass [kg] on one member at ``sink_speed`` [m/s] (module docstring).

    Parameters
    ----------
    member : TubeMember
        The member; its far end (s = L) stands on the ground.
    mass : float
        The lumped mass at ``mass_arc_length`` [kg] (a share of the fuselage).
    sink_speed : float
        Vertical speed at touchdown [m/s].
    lift_ratio : float
        Rotor lift over the mass's weight [-], constant.
    supports : sequence of Support
        Supports of the member (a symmetry plane, an attachment): they move with it, so
        each must leave ``z`` free; ``x`` and ``rot`` held are held against the world.
    mass_arc_length : float
        Where the mass hangs [m along the axis]; its ``x`` and rotation are free unless a
        support there holds them.
    friction : float
        Ground friction at the far end [-].
    plastic : bool
        False keeps the hinges elastic.

    Raises
    ------
    ValueError
        Out-of-range input, or a support that holds z.
    SimulationError
        The run diverged, or the mass was still moving after MAX_DURATION.
    """
    mass = check_range(mass=mass, low=0.0, low_inclusive=False, high=1.0e5, unit="kg")
    sink_speed = check_range(sink_speed=sink_speed, low=0.0, low_inclusive=False, high=MAX_SINK_SPEED, unit="m/s")
    lift_ratio = check_range(lift_ratio=lift_ratio, low=0.0, high=MAX_LIFT_RATIO, high_inclusive=False,
                             why="at a lift of the whole weight the mass would never stop on the member.")
    friction = check_range(friction=friction, low=0.0, high=2.0)
    for support in supports:
        if "z" in support.dofs and support.stiffness_of("z") is None:
            raise ValueError(f"the support at arc length {support.arc_length:g} m holds z: in a member drop the supports "
                             "move with the member and the mass; hold x or rot there, or make z elastic.")
    generated = member_support_model(
        member, supports, mass_arc_length, settings=settings, friction=friction, damping_ratio=damping_ratio,
        driver_mass=mass, servo=False,
    )
    model = generated.compile()
    model.opt.gravity[:] = (0.0, 0.0, -STANDARD_GRAVITY)
    data = mujoco.MjData(model)
    controller = PlasticHingeController(model, generated, plastic=plastic)
    drive_dof = int(model.jnt_dofadr[model.joint("drive").id])
    drive_qpos = int(model.jnt_qposadr[model.joint("drive").id])
    driver = model.body("driver").id
    # everything moves down at the sink speed: the drive slide (axis −z) and every free z slide
    data.qvel[drive_dof] = sink_speed
    for j in range(model.njnt):
        name = model.joint(j).name
        if name.startswith("support_") and name.endswith("_z"):
            data.qvel[model.jnt_dofadr[j]] = -sink_speed
    weight = mass * STANDARD_GRAVITY
    data.xfrc_applied[driver, 2] = lift_ratio * weight
    mujoco.mj_forward(model, data)
    shoe = model.geom("shoe").id
    end_site = model.site("end").id
    end_z0 = float(data.site_xpos[end_site, 2])
    dt = float(model.opt.timestep)
    record_every = max(1, int(round(RECORD_INTERVAL / dt)))
    stiffness = model.jnt_stiffness.copy()
    joint_qpos = model.jnt_qposadr.copy()
    spring_joints = np.flatnonzero((stiffness > 0.0) & np.isin(model.jnt_type, (mujoco.mjtJoint.mjJNT_HINGE,
                                                                                 mujoco.mjtJoint.mjJNT_SLIDE)))
    bending_qpos = np.concatenate([controller._qadr_in, controller._qadr_out])
    other_springs = np.array([j for j in spring_joints if joint_qpos[j] not in set(bending_qpos.tolist())], dtype=int)
    body_mass = model.body_mass.copy()
    kinetic0 = float(data.energy[1])
    potential0 = float(STANDARD_GRAVITY * body_mass @ data.xipos[:, 2])
    drive_z0 = float(data.xipos[driver, 2])
    works = {"damping": 0.0, "contact": 0.0, "lift": 0.0}
    v_before = np.empty(model.nv)
    frame_force = np.zeros(6)

    def ground_force() -> float:
        total = 0.0
        for i in range(data.ncon):
            contact = data.contact[i]
            if shoe in (contact.geom1, contact.geom2):
                mujoco.mj_contactForce(model, data, i, frame_force)
                total += frame_force[0]
        return total

    def deflection() -> float:
        return float(data.qpos[drive_qpos]) - (end_z0 - float(data.site_xpos[end_site, 2]))

    def energies() -> tuple[float, float, float, float]:
        """(input, kinetic, elastic, plastic) now [J]."""
        potential = float(STANDARD_GRAVITY * body_mass @ data.xipos[:, 2])
        theta = np.vstack([data.qpos[controller._qadr_in], data.qpos[controller._qadr_out]])
        elastic = 0.5 * float(np.sum(controller._k * np.sum((theta - controller.state.plastic_rotation) ** 2, axis=0)))
        if other_springs.size:
            q = data.qpos[joint_qpos[other_springs]]
            elastic += 0.5 * float(stiffness[other_springs] @ (q * q))
        plastic_work = float(np.sum(controller.law.plastic_work(controller.state.equivalent_rotation)))
        return kinetic0 + potential0 - potential + works["lift"], float(data.energy[1]), elastic, plastic_work

    rows: list[tuple[float, ...]] = []
    strains_max = 0.0
    start = time.perf_counter()
    n_steps = 0
    rising = False

    def step() -> None:
        nonlocal n_steps
        v_before[:] = data.qvel
        z_before = float(data.xipos[driver, 2])
        mujoco.mj_step(model, data)
        controller.after_step(model, data)
        n_steps += 1
        if not np.isfinite(data.qacc).all() or not np.isfinite(data.qpos).all():
            raise SimulationError(f"member drop diverged at t = {data.time:.6g} s (non-finite state).")
        v_mid = 0.5 * (v_before + data.qvel)
        works["damping"] += dt * float((model.dof_damping * data.qvel) @ v_mid)  # implicit: −D v_{n+1}
        constraint = float(data.qfrc_constraint @ v_mid)
        if controller.friction is not None:
            constraint += float(controller.friction.qfrc @ v_mid)
        works["contact"] -= dt * constraint
        works["lift"] += float(data.xfrc_applied[driver, 2]) * (float(data.xipos[driver, 2]) - z_before)

    def record() -> None:
        nonlocal strains_max
        e_in, e_kin, e_el, e_pl = energies()
        strains_max = max(strains_max, float(controller.outer_strain(data).max()))
        rows.append((float(data.time), deflection(), ground_force(), e_in, e_kin, e_el, e_pl, works["damping"],
                     works["contact"]))

    with control_callback(controller):
        record()
        while True:
            for _ in range(record_every):
                step()
            record()
            speed_down = float(data.qvel[drive_dof])
            if rising and (rows[-1][2] <= 0.0 or speed_down >= 0.0):
                break  # back up after the deepest point: off the ground, or turning down again
            rising |= speed_down < 0.0 and rows[-1][2] > 0.0
            if data.time > MAX_DURATION:
                raise SimulationError(f"member drop: the mass had not come back up after {MAX_DURATION:g} s.")
        impact_samples = len(rows)
        # unloading: the lift ramped to the mass's weight, more damping, then held
        model.dof_damping[:] *= UNLOAD_DAMPING_FACTOR
        lift0 = float(data.xfrc_applied[driver, 2])
        t0 = float(data.time)
        while data.time - t0 < 2.0 * UNLOAD_TIME:
            w = min(1.0, (data.time - t0) / UNLOAD_TIME)
            data.xfrc_applied[driver, 2] = lift0 + w * w * (3.0 - 2.0 * w) * (weight - lift0)
            step()
        residual = deflection()
    wall = time.perf_counter() - start
    table = np.array(rows[:impact_samples])
    t, d, f = table[:, 0], table[:, 1], table[:, 2]
    sample_interval = record_every * dt
    filtered = cfc_filter(f, sample_interval)
    energy = {"input": table[:, 3], "kinetic": table[:, 4], "elastic": table[:, 5], "plastic": table[:, 6],
              "damping": table[:, 7], "contact": table[:, 8]}
    out = energy["kinetic"] + energy["elastic"] + energy["plastic"] + energy["damping"] + energy["contact"]
    error = float(np.max(np.abs(energy["input"] - out)) / max(float(np.max(np.abs(energy["input"]))), 1e-12))
    peak = int(np.argmax(f))
    return MemberDropResult(
        time=t, deflection=d, ground_force=f, ground_force_filtered=filtered, energy=energy,
        peak_ground_force=float(f[peak]), peak_ground_force_filtered=float(filtered.max()), time_of_peak=float(t[peak]),
        max_deflection=float(d.max()), residual_deflection=float(residual), max_strain=strains_max,
        energy_error=error, wall_time=wall, n_steps=n_steps,
    )
