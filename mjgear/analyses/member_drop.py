"""A lumped mass dropped on one member: the single-member drop engineers compare with their
own finite-element drop models (docs/model.md, "Member drop").

The member hangs from the mass at ``mass_arc_length`` on its own supports
(:mod:`mjgear.gear.supports`), its far end just touching the ground. At t = 0 mass and member
move down at the sink speed; gravity acts on both, the rotor lift (``lift_ratio`` × the
mass's weight, constant) on the mass only. The impact ends when the mass, on its way back up
after its deepest point, leaves the ground (lift-off) or turns down again; then its load is
taken off slowly (the lift ramped to the mass's weight, with extra damping) and the
member's residual deflection is read once it has settled.

Energy is booked step by step as in the gear drop (:class:`mjgear.simulation.runner.EnergyLedger`):
the work of the structural damping, of the contact and constraint forces and of the ground
friction on the mid-step velocity; the hinges' elastic energy and plastic work from the
hinge law. Their sum with the kinetic energy balances the input (initial kinetic energy,
gravity work, lift work); ``energy_error`` is the largest mismatch over the run relative
to the largest input.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np
import numpy.typing as npt

from mjgear._validation import check_range
from mjgear.simulation.cases import MAX_LIFT_RATIO, MAX_SINK_SPEED
from mjgear.simulation.controller import PlasticHingeController, control_callback
from mjgear.errors import SimulationError, mujoco_diverged
from mjgear.gear.geometry import ModelSettings, TubeMember
from mjgear.simulation.history import RECORD_INTERVAL
from mjgear.simulation.metrics import cfc_filter
from mjgear.model.mjcf import member_support_model
from mjgear.analyses.strain_reading import hinge_moments, strain_reader
from mjgear.gear.supports import Support
from mjgear.units import STANDARD_GRAVITY

FloatArray = npt.NDArray[np.float64]

MEMBER_DROP_DAMPING_RATIO = 0.01
"""Structural damping of the member drop on the member's first mode [-] (the gear drop's default)."""
MAX_DURATION = 2.0
"""Longest impact simulated [s]; a mass that has not come back up by then raises an error."""
UNLOAD_TIME = 0.05
"""The mass's load is ramped off over this time [s]; then it is held until the member has
settled: its deflection moves by less than SETTLED_SPREAD over SETTLE_WINDOW."""
UNLOAD_MAX_HOLD = 3.0
"""Longest hold after the ramp [s]; a member still moving then is reported as not settled."""
SETTLE_WINDOW = 0.03
"""[s], see UNLOAD_TIME."""
SETTLED_SPREAD = 2.0e-5
"""[m], see UNLOAD_TIME (the gear drop's)."""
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
    settled : bool
        Whether the member settled within UNLOAD_MAX_HOLD (else the residual is the last
        deflection, still moving).
    max_strain : float
        Largest strain over the impact, of every hinge and element edge (edges recovered from
        the moment, each read on its own section, as in a drop) [-].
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
    settled: bool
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
        each must leave ``z`` free; ``x`` and ``rot`` held are held against the world. One
        of them (or the mass's point) must hold ``rot``: else the member turns freely.
    mass_arc_length : float
        Where the mass hangs [m along the axis, 0 ≤ s < L]; its ``x`` and rotation are free
        unless a support there holds them.
    friction : float
        Ground friction at the far end [-].
    plastic : bool
        False keeps the hinges elastic.

    Raises
    ------
    ValueError
        Out-of-range input, a support that holds z, or no support holding rot.
    SimulationError
        The run diverged, or the mass had not come back up after MAX_DURATION.
    """
    mass = check_range(mass=mass, low=0.0, low_inclusive=False, high=1.0e5, unit="kg")
    sink_speed = check_range(sink_speed=sink_speed, low=0.0, low_inclusive=False, high=MAX_SINK_SPEED, unit="m/s")
    lift_ratio = check_range(lift_ratio=lift_ratio, low=0.0, high=MAX_LIFT_RATIO, high_inclusive=False,
                             why="At a lift of the whole weight the mass would never stop on the member.")
    friction = check_range(friction=friction, low=0.0, high=2.0)
    check_range(mass_arc_length=mass_arc_length, low=0.0, high=member.length, high_inclusive=False, unit="m",
                why="The far end (s = L) stands on the ground.")
    for support in supports:
        if "z" in support.dofs and support.stiffness_of("z") is None:
            raise ValueError(f"the support at arc length {support.arc_length:g} m holds z: in a member drop the supports "
                             "move with the member and the mass; hold x or rot there, or make z elastic.")
    if not any("rot" in support.dofs for support in supports):
        raise ValueError("no support holds rot: the member would turn freely about the mass under the ground's "
                         "reaction; give a support with 'rot' in fixed (a symmetry plane, a clamped attachment).")
    generated = member_support_model(
        member, supports, mass_arc_length, settings=settings, friction=friction, damping_ratio=damping_ratio,
        driver_mass=mass, servo=False,
    )
    run = _MemberDropRun(generated, mass, sink_speed, lift_ratio, plastic)
    start = time.perf_counter()
    with control_callback(run.controller):
        run.impact()
        # the edges too (a clamp, the mass's point), each on its own section, at the impact's peak
        edges = strain_reader(generated, run.controller).edges(np.array(run.moments))
        run.max_strain = max(run.max_strain, float(edges.strain.max()) if edges.strain.size else 0.0)
        try:
            residual, settled = run.unload()
        except SimulationError as error:  # the impact is a result of its own: keep it
            warnings.warn(f"member drop: the unloading failed ({error}); the impact's results are kept and the "
                          "residual deflection is NaN.", RuntimeWarning, stacklevel=2)
            residual, settled = float("nan"), False
    if not settled and residual == residual:  # (NaN: the unloading failed, said above)
        warnings.warn(f"member drop: the member had not settled {UNLOAD_MAX_HOLD:g} s after its load came off; its "
                      "residual deflection is the last one, still moving (result.settled is False).", stacklevel=2)
    wall = time.perf_counter() - start
    table = np.array(run.rows)
    t, d, f = table[:, 0], table[:, 1], table[:, 2]
    filtered = cfc_filter(f, run.record_every * run.dt)
    energy = {"input": table[:, 3], "kinetic": table[:, 4], "elastic": table[:, 5], "plastic": table[:, 6],
              "damping": table[:, 7], "contact": table[:, 8]}
    out = energy["kinetic"] + energy["elastic"] + energy["plastic"] + energy["damping"] + energy["contact"]
    error = float(np.max(np.abs(energy["input"] - out)) / max(float(np.max(np.abs(energy["input"]))), 1e-12))
    peak = int(np.argmax(f))
    return MemberDropResult(
        time=t, deflection=d, ground_force=f, ground_force_filtered=filtered, energy=energy,
        peak_ground_force=float(f[peak]), peak_ground_force_filtered=float(filtered.max()), time_of_peak=float(t[peak]),
        max_deflection=float(d.max()), residual_deflection=residual, settled=settled, max_strain=run.max_strain,
        energy_error=error, wall_time=wall, n_steps=run.n_steps,
    )


class _MemberDropRun:
    """The state of one member drop: the model, its step with the energy ledger, the records."""

    def __init__(self, generated, mass: float, sink_speed: float, lift_ratio: float, plastic: bool) -> None:
        model = self.model = generated.compile()
        model.opt.gravity[:] = (0.0, 0.0, -STANDARD_GRAVITY)
        data = self.data = mujoco.MjData(model)
        self.controller = PlasticHingeController(model, generated, plastic=plastic)
        drive = model.joint("drive").id
        self.drive_dof = int(model.jnt_dofadr[drive])
        self.drive_qpos = int(model.jnt_qposadr[drive])
        self.driver = model.body("driver").id
        # everything moves down at the sink speed: the drive slide (axis −z) and every free z slide
        data.qvel[self.drive_dof] = sink_speed
        for j in range(model.njnt):
            name = model.joint(j).name
            if name.startswith("support_") and name.endswith("_z"):
                data.qvel[model.jnt_dofadr[j]] = -sink_speed
        self.weight = mass * STANDARD_GRAVITY
        data.xfrc_applied[self.driver, 2] = lift_ratio * self.weight
        mujoco.mj_forward(model, data)
        self.shoe = model.geom("shoe").id
        self.end_site = model.site("end").id
        self.end_z0 = float(data.site_xpos[self.end_site, 2])
        self.dt = float(model.opt.timestep)
        self.record_every = max(1, int(round(RECORD_INTERVAL / self.dt)))
        c = self.controller
        bending_qpos = set(c.addresses.qpos[:2].ravel().tolist())
        springs = np.flatnonzero((model.jnt_stiffness > 0.0)
                                 & np.isin(model.jnt_type, (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)))
        self.other_springs = np.array([j for j in springs if model.jnt_qposadr[j] not in bending_qpos], dtype=int)
        self.kinetic0 = float(data.energy[1])
        self.potential0 = self.potential()
        self.works = {"damping": 0.0, "contact": 0.0, "lift": 0.0}
        self.rows: list[tuple[float, ...]] = []
        self.max_strain = 0.0  # the hinges'; with the edges' once the run is over (impact_max_strain)
        self.moments: list[FloatArray] = []
        self.n_steps = 0
        self._v_before = np.empty(model.nv)
        self._frame_force = np.zeros(6)

    # ------------------------------------------------------------ measures
    def potential(self) -> float:
        return float(STANDARD_GRAVITY * self.model.body_mass @ self.data.xipos[:, 2])

    def ground_force(self) -> float:
        """Normal force of the ground on the far end's shoe [N]."""
        total = 0.0
        for i in range(self.data.ncon):
            contact = self.data.contact[i]
            if self.shoe in (contact.geom1, contact.geom2):
                mujoco.mj_contactForce(self.model, self.data, i, self._frame_force)
                total += self._frame_force[0]
        return total

    def deflection(self) -> float:
        """The mass's travel down less the far end's sinking into the ground [m]."""
        return float(self.data.qpos[self.drive_qpos]) - (self.end_z0 - float(self.data.site_xpos[self.end_site, 2]))

    def energies(self) -> tuple[float, float, float, float]:
        """(input, kinetic, elastic, plastic) now [J]."""
        model, data, c = self.model, self.data, self.controller
        theta = c.bending_rotation(data)
        elastic = 0.5 * float(np.sum(c.law.bending_stiffness * np.sum((theta - c.state.plastic_rotation) ** 2, axis=0)))
        if self.other_springs.size:
            q = data.qpos[model.jnt_qposadr[self.other_springs]]
            elastic += 0.5 * float(model.jnt_stiffness[self.other_springs] @ (q * q))
        plastic_work = float(np.sum(c.state.plastic_work))
        energy_in = self.kinetic0 + self.potential0 - self.potential() + self.works["lift"]
        return energy_in, float(data.energy[1]), elastic, plastic_work

    # ------------------------------------------------------------ stepping
    def step(self) -> None:
        model, data, works, dt = self.model, self.data, self.works, self.dt
        self._v_before[:] = data.qvel
        z_before = float(data.xipos[self.driver, 2])
        mujoco.mj_step(model, data)
        self.controller.after_step(model, data)
        self.n_steps += 1
        if mujoco_diverged(data) or not np.isfinite(data.qpos).all():
            raise SimulationError(f"member drop diverged at t = {data.time:.6g} s: MuJoCo reports non-finite or huge "
                                  "values (and resets the state).")
        v_mid = 0.5 * (self._v_before + data.qvel)
        works["damping"] += dt * float((model.dof_damping * data.qvel) @ v_mid)  # implicit: −D v_{n+1}
        constraint = float(data.qfrc_constraint @ v_mid)
        if self.controller.friction is not None:
            constraint += float(self.controller.friction.qfrc @ v_mid)
        works["contact"] -= dt * constraint
        works["lift"] += float(data.xfrc_applied[self.driver, 2]) * (float(data.xipos[self.driver, 2]) - z_before)

    def record(self) -> None:
        e_in, e_kin, e_el, e_pl = self.energies()
        self.max_strain = max(self.max_strain, float(self.controller.outer_strain(self.data).max()))
        self.moments.append(hinge_moments(self.controller, self.data))
        self.rows.append((float(self.data.time), self.deflection(), self.ground_force(), e_in, e_kin, e_el, e_pl,
                          self.works["damping"], self.works["contact"]))

    def impact(self) -> None:
        """Run until the mass, back up after its deepest point, lifts off or turns down again."""
        self.record()
        rising = False
        while True:
            for _ in range(self.record_every):
                self.step()
            self.record()
            speed_down, force = float(self.data.qvel[self.drive_dof]), self.rows[-1][2]
            if rising and (force <= 0.0 or speed_down >= 0.0):
                return
            rising |= speed_down < 0.0 and force > 0.0
            if self.data.time > MAX_DURATION:
                raise SimulationError(f"member drop: the mass had not come back up after {MAX_DURATION:g} s.")

    def unload(self) -> tuple[float, bool]:
        """Ramp the lift to the mass's weight (more damping), hold until settled; (residual [m], settled)."""
        model, data = self.model, self.data
        model.dof_damping[:] *= UNLOAD_DAMPING_FACTOR
        lift0 = float(data.xfrc_applied[self.driver, 2])
        t0 = float(data.time)
        window = max(2, int(round(SETTLE_WINDOW / (self.record_every * self.dt))))
        recent: list[float] = []
        while data.time - t0 < UNLOAD_TIME + UNLOAD_MAX_HOLD:
            w = min(1.0, (data.time - t0) / UNLOAD_TIME)
            data.xfrc_applied[self.driver, 2] = lift0 + w * w * (3.0 - 2.0 * w) * (self.weight - lift0)
            for _ in range(self.record_every):
                self.step()
            recent = (recent + [self.deflection()])[-window:]
            if w >= 1.0 and len(recent) == window and max(recent) - min(recent) < SETTLED_SPREAD:
                return recent[-1], True
        return self.deflection(), False
