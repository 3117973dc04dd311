"""Quasi-static pushover curves (the paper's Fig. 8) from the same MuJoCo machinery as the drops.

A driver body (a slide under a stiff position servo) moves the load point (or
the support, when the member stands on the ground) at a slow constant speed with
a smooth start, the plastic hinge callback active; then it backs off until the
load is zero. The servo force is the load, the driver travel the deflection.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from collections.abc import Sequence
from typing import Any

import mujoco
import numpy as np
import numpy.typing as npt

from mjgear._validation import check_range
from mjgear.gear.deck import GearDeck, as_deck
from mjgear.gear.design import GearDesign
from mjgear.gear.geometry import ModelSettings, TubeMember
from mjgear.model.mjcf import (
    GeneratedModel, PushoverDrive, first_mode_frequency, gear_model, member_pushover_model, member_support_model,
)
from mjgear.gear.supports import Support
from mjgear.simulation.controller import PlasticHingeController, control_callback
from mjgear.errors import SimulationError, mujoco_diverged
from mjgear.analyses.strain_reading import hinge_moments, strain_reader

FloatArray = npt.NDArray[np.float64]

MEMBERS = ("forward", "rear", "gear")
_MEMBER_PREFIX = {"forward": ("fwd",), "rear": ("rear",), "gear": ("fwd", "rear")}
PERIODS_PER_STROKE = 30.0
"""Default loading time in periods of the member's first mode: slow enough that
inertia changes the load by < 0.5 % (tested by halving the speed)."""
PUSHOVER_DAMPING_RATIO = 0.05
"""Structural damping of pushover models [-]. The damping moment relative to the elastic
one is β/T_load ~ 1e-4, so the curve does not change, but the step may grow to β/2."""
PUSHOVER_MAX_TIMESTEP = 1.0e-4
"""Upper bound of the pushover time step [s]."""


@dataclass(frozen=True, eq=False)
class StaticCurve:
    """A load–deflection curve, loading then unloading.

    Attributes
    ----------
    displacement : ndarray, shape (n,)
        Deflection along the load (support travel for a member on the ground) [m].
    force : ndarray, shape (n,)
        Load R_V [N].
    horizontal_displacement : ndarray, shape (n,)
        Outward travel of the skid end (across the load for a dead load) [m].
    max_strain : ndarray, shape (n,)
        Largest outer-fibre strain of every hinge and element edge [-] (edges recovered from
        the moment and read on their own sections, :class:`mjgear.simulation.metrics.StrainReader`).
    loading : ndarray of bool, shape (n,)
        True on the loading branch.
    yield_deflection : float
        δ_Y: first hinge or edge at the yield strain [m] (nan if never).
    failure_deflection : float
        δ_U: first hinge or edge at the failure strain [m] (nan if not reached).
    residual_deflection : float
        δ_res: deflection left at zero load [m].
    max_force : float
        Largest load of the loading branch [N] (not the servo's overshoot at the reversal).
    efficiency : float
        η = ∫F dδ / (F_max δ_max) on the loading branch (paper Eq. 3) [-].
    wall_time : float
        Wall-clock time of the run [s].
    n_steps : int
        MuJoCo steps taken.
    horizontal_reaction : ndarray, shape (n,)
        Horizontal ground reaction at the far end along the member plane's x [N] (a member
        on the ground, on its own supports or not; zeros for a dead load).
    drive_horizontal_displacement : ndarray, shape (n,)
        The driven point's travel along x [m] (a member on supports; zeros otherwise).
    end_rotation : ndarray, shape (n,)
        In-plane rotation of the far end about the plane's normal [rad] (a member on
        supports; zeros otherwise).
    moment : ndarray, shape (n, n_hinges)
        In-plane bending moment of every hinge at each record [N·m] (a member on supports;
        empty otherwise), at ``hinge_arc_length`` [m]; signed, one sense along the whole
        member (a beam sagging under the drive reads one sign throughout).
    """

    displacement: FloatArray = field(repr=False)
    force: FloatArray = field(repr=False)
    horizontal_displacement: FloatArray = field(repr=False)
    max_strain: FloatArray = field(repr=False)
    loading: npt.NDArray[np.bool_] = field(repr=False)
    yield_deflection: float
    failure_deflection: float
    residual_deflection: float
    max_force: float
    efficiency: float
    wall_time: float = 0.0
    n_steps: int = 0
    horizontal_reaction: FloatArray = field(default_factory=lambda: np.zeros(0), repr=False)
    drive_horizontal_displacement: FloatArray = field(default_factory=lambda: np.zeros(0), repr=False)
    end_rotation: FloatArray = field(default_factory=lambda: np.zeros(0), repr=False)
    moment: FloatArray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)
    hinge_arc_length: FloatArray = field(default_factory=lambda: np.zeros(0), repr=False)

    @property
    def initial_stiffness(self) -> float:
        """Tangent stiffness at zero load [N/m] (:func:`initial_stiffness`)."""
        return initial_stiffness(self.displacement[self.loading], self.force[self.loading],
                                 elastic_limit=self.yield_deflection)

    def margin_of_safety(self, deflection: float) -> float:
        """MS = δ_U/δ0 − 1 for a landing deflection δ0 [m] (docs/design.md §5; nan without δ_U)."""
        return self.failure_deflection / deflection - 1.0

    def bilinear(self) -> tuple[float, float, float, float]:
        """Equal-energy bilinear idealization of the loading branch.

        Returns (initial stiffness [N/m], knee deflection [m], knee force [N],
        end deflection [m]): the line from the origin with the initial slope to
        the knee, then straight to the end point, with the same area as the curve.
        """
        d = self.displacement[self.loading]
        f = self.force[self.loading]
        k0 = initial_stiffness(d, f)
        d_m, f_m = float(d[-1]), float(f[-1])
        area = float(np.trapezoid(f, d))
        # ½ k0 x² + ½ (k0 x + f_m)(d_m − x) = area  →  ½ k0 d_m x − ½ f_m x + ½ f_m d_m − area = 0
        x = (area - 0.5 * f_m * d_m) / (0.5 * (k0 * d_m - f_m))
        x = float(np.clip(x, 0.0, d_m))
        return k0, x, k0 * x, d_m

    def to_dict(self) -> dict[str, Any]:
        """Scalars and arrays as plain data (SI)."""
        return {
            "schema_version": 1,
            "yield_deflection": self.yield_deflection,
            "failure_deflection": self.failure_deflection,
            "residual_deflection": self.residual_deflection,
            "max_force": self.max_force,
            "efficiency": self.efficiency,
            "displacement": self.displacement.tolist(),
            "force": self.force.tolist(),
            "horizontal_displacement": self.horizontal_displacement.tolist(),
            "max_strain": self.max_strain.tolist(),
            "loading": self.loading.tolist(),
        }


RAMP_FRACTION = 0.1
"""The share of the stroke a pushover spends getting up to speed (its quadratic start):
the damping and the driver's inertia change the load there, so the tangent is fitted
beyond it."""


ELASTIC_FIT_FRACTION = 0.75
"""The tangent fit of :func:`initial_stiffness` stops at this fraction of the first-yield
deflection: "yield" is the 0.2 % offset point, and a Ramberg–Osgood tube (n ≈ 30) already
bends away from its elastic line below it (at 0.9 Fty its plastic strain is 1.3 % of the
elastic one, at 0.75 Fty 0.02 %). On the exact elastic–plastic elastica of the clamped
7075-T6 cantilever pushed to 0.12 m the fit to the yield point read the tangent 4.4 % high;
to 0.75 of it, within 0.1 %."""


def initial_stiffness(displacement: FloatArray, force: FloatArray, *, elastic_limit: float | None = None) -> float:
    """Tangent stiffness at zero load [N/m] of a pushover's loading branch: the slope at the
    origin of a least-squares quadratic F = F0 + k δ + c δ², fitted beyond the start-up
    (RAMP_FRACTION of the stroke, 1.2 ×) and up to ELASTIC_FIT_FRACTION of ``elastic_limit``
    [m] (the first yield) or half the stroke. The quadratic takes a softening curve's curvature out (a
    secant over the first quarter of the load read 3.4 % below the tangent on an arch;
    exact for a quadratic curve), and F0 the damping force of the loading speed, which a
    line through the origin reads as stiffness."""
    displacement = np.asarray(displacement, dtype=float)
    force = np.asarray(force, dtype=float)
    stroke = float(displacement.max())
    top = 0.5 * stroke if elastic_limit is None or not math.isfinite(elastic_limit) else \
        min(0.5 * stroke, ELASTIC_FIT_FRACTION * float(elastic_limit))
    keep = (displacement >= 1.2 * RAMP_FRACTION * stroke) & (displacement <= top)
    if keep.sum() < 5:
        keep = (displacement > 0) & (displacement <= max(top, 0.3 * stroke))
    d, f = displacement[keep], force[keep]
    basis = np.column_stack([np.ones_like(d), d, d * d])
    (_, k, _), *_ = np.linalg.lstsq(basis, f, rcond=None)
    return float(k)


def _first_crossing(x: FloatArray, y: FloatArray, level: float) -> float:
    above = np.flatnonzero(y >= level)
    if above.size == 0:
        return math.nan
    i = int(above[0])
    if i == 0:
        return float(x[0])
    w = (level - y[i - 1]) / (y[i] - y[i - 1])
    return float(x[i - 1] + w * (x[i] - x[i - 1]))


def pushover(
    target: TubeMember | GearDesign,
    max_displacement: float,
    *,
    member: str = "gear",
    friction: float | None = None,
    support: str = "clamped",
    direction: npt.ArrayLike | None = None,
    settings: ModelSettings | None = None,
    speed: float | None = None,
    unload: bool = True,
    plastic: bool = True,
    n_records: int = 400,
    load_arc_length: float | None = None,
    stop_at_failure: bool = False,
    supports: Sequence[Support] | None = None,
    drive_arc_length: float | None = None,
    stop_strain: float | None = None,
) -> StaticCurve:
    """Quasi-static, displacement-controlled pushover with the plastic hinge law.

    Parameters
    ----------
    target : TubeMember or GearDesign
        A standalone member, or a gear design.
    max_displacement : float
        Deflection at the end of loading [m].
    member : {"forward", "rear", "gear"}
        For a design: one cross member (its attachments driven down, leg ends on
        the ground through short shoes) or the whole gear with skids.
    friction : float or None
        Ground friction coefficient [-] (0: frictionless sliding). For a design the
        default is 0.35. For a standalone member None means a dead load at its
        end (clamped start, end pushed across the axis, free to move along the
        axis and to rotate); a number stands the end on the ground with that
        friction and drives the start down.
    support : {"clamped", "pinned"}
        Start support of a standalone member.
    direction : array_like, optional
        Dead-load direction (standalone member); default in plane, perpendicular
        to the axis at the end, downward.
    speed : float, optional
        Loading speed [m/s]; default: the stroke in PERIODS_PER_STROKE periods of
        the first mode.
    unload : bool
        Back off to zero load after loading.
    plastic : bool
        False keeps the hinges elastic.
    n_records : int
        Samples of the loading branch.
    load_arc_length : float, optional
        Standalone member under a dead load: load this point [m along the axis]
        instead of the end.
    stop_at_failure : bool
        End the loading once a hinge or an edge reaches its material's failure strain (δ_U found),
        checked at every record; ``max_displacement`` then bounds the stroke.
    supports : sequence of Support, optional
        A standalone member on supports of its own (:mod:`mjgear.gear.supports`): each holds
        its point in the in-plane dofs it names (out-of-plane ones held), rigidly or
        elastically. The member is driven down at ``drive_arc_length`` (displacement
        controlled; its x and rotation free unless a support there holds them) and its far
        end stands on the ground with ``friction`` (default 0.35). ``support`` and
        ``load_arc_length`` do not apply.
    drive_arc_length : float, optional
        With ``supports``: the driven point [m along the axis] (required).
    stop_strain : float, optional
        End the loading when the largest strain (hinges and element edges, ``max_strain``)
        reaches it [-], checked at every record; ``max_displacement`` then bounds the stroke.
    """
    import time

    check_range(max_displacement=max_displacement, low=0.0, low_inclusive=False, high=2.0, unit="m")
    if stop_strain is not None:
        check_range(stop_strain=stop_strain, low=0.0, low_inclusive=False, high=1.0)
    if supports is not None:
        if not isinstance(target, TubeMember):
            raise TypeError(f"supports apply to a standalone TubeMember; got {type(target).__name__}.")
        if drive_arc_length is None:
            raise ValueError("supports need drive_arc_length: the arc length of the point driven down [m].")
        generated = member_support_model(
            target, supports, drive_arc_length, settings=settings, friction=0.35 if friction is None else friction,
            damping_ratio=PUSHOVER_DAMPING_RATIO, max_timestep=PUSHOVER_MAX_TIMESTEP,
        )
        first_mode = first_mode_frequency(next(iter(generated.discretizations.values())))
    elif drive_arc_length is not None:
        raise ValueError("drive_arc_length applies with supports only (a member on its own supports).")
    elif isinstance(target, TubeMember):
        load = "dead" if friction is None else "ground"
        generated = member_pushover_model(
            target, settings=settings, support=support, load=load, direction=direction,
            friction=0.0 if friction is None else friction,
            damping_ratio=PUSHOVER_DAMPING_RATIO, max_timestep=PUSHOVER_MAX_TIMESTEP, load_arc_length=load_arc_length,
        )
        first_mode = first_mode_frequency(next(iter(generated.discretizations.values())))
    elif isinstance(target, (GearDesign, GearDeck)):
        if member not in MEMBERS:
            raise ValueError(f"member must be one of {', '.join(repr(m) for m in MEMBERS)}; got {member!r}.")
        prefixes = _MEMBER_PREFIX[member]
        generated = gear_model(
            as_deck(target), scene="pushover", settings=settings, friction=0.35 if friction is None else friction,
            members=prefixes, skids=(member == "gear"), dampers=False,
            damping_ratio=PUSHOVER_DAMPING_RATIO, max_timestep=PUSHOVER_MAX_TIMESTEP,
        )
        first_mode = first_mode_frequency(generated.discretizations[f"{prefixes[0]}_L"])
    else:
        raise TypeError(f"target must be a TubeMember, a GearDesign or a GearDeck; got {type(target).__name__}.")
    if friction is not None:
        check_range(friction=friction, low=0.0, high=2.0)
    period = 2.0 * math.pi / first_mode
    if speed is None:
        speed = max_displacement / (PERIODS_PER_STROKE * period)
    check_range(speed=speed, low=0.0, low_inclusive=False, high=100.0, unit="m/s")
    start = time.perf_counter()
    curve = _run_pushover(generated, max_displacement, speed, unload=unload, plastic=plastic, n_records=n_records,
                          stop_at_failure=stop_at_failure, stop_strain=stop_strain)
    return _with_wall_time(curve, time.perf_counter() - start)


def _has_geom(model: mujoco.MjModel, name: str) -> bool:
    return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name) >= 0


def _with_wall_time(curve: StaticCurve, wall: float) -> StaticCurve:
    import dataclasses

    return dataclasses.replace(curve, wall_time=wall)


class _PushoverRig:
    """A compiled pushover model at its unloaded state, with the probes one record reads.

    On construction the servo is set at rest, ``mj_forward`` run, and the reference
    positions [m] of the ground points, the far end and the driven point taken there.
    ``rows`` and ``extras`` collect the records (:meth:`record`).
    """

    def __init__(self, generated: GeneratedModel, drive: PushoverDrive, *, plastic: bool) -> None:
        self.generated = generated
        self.drive = drive
        self.model = model = generated.compile()
        self.data = data = mujoco.MjData(model)
        self.controller = PlasticHingeController(model, generated, plastic=plastic)
        self.actuator = model.actuator(drive.actuator).id
        self.transmission = int(model.actuator_trnid[self.actuator, 0])
        self.qadr = int(model.jnt_qposadr[self.transmission]) if drive.kind == "joint" else -1
        self.ground = np.array([model.site(name).id for name in drive.ground_sites], dtype=int)
        self.lateral_site = model.site(drive.lateral_site).id
        self.dt = model.opt.timestep
        if drive.kind == "tendon":
            data.ctrl[self.actuator] = drive.rest_length  # the servo starts at the unloaded length
        mujoco.mj_forward(model, data)
        self.ground_z0 = data.site_xpos[self.ground, 2].copy() if self.ground.size else np.zeros(0)
        self.lateral0 = data.site_xpos[self.lateral_site].copy()
        self.sign = 1.0 if drive.kind == "joint" else -1.0  # a pulling tendon servo has negative force
        self.rows: list[tuple[float, float, float, float, float, float, bool]] = []
        # every hinge and element edge, each against its own material's limits (skids may be of
        # another material): the strain at a clamp or a load point is the edge's, not the mean of
        # the element beside it
        self.reader = strain_reader(generated, self.controller)
        self.supported = bool(drive.drive_site)
        self.drive_site = model.site(drive.drive_site).id if self.supported else -1
        self.drive0 = data.site_xpos[self.drive_site].copy() if self.supported else np.zeros(3)
        self.end_body = int(model.site_bodyid[self.lateral_site])
        self.end_quat0 = data.xquat[self.end_body].copy()
        self.shoe = model.geom("shoe").id if _has_geom(model, "shoe") else -1  # a member rig's far end on the ground
        self.extras: list[tuple[float, float, float, FloatArray]] = []

    def deflection(self) -> float:
        """The structure's deflection along the load [m]: the driver's travel, less the
        ground points' sinking into the soft contact."""
        data = self.data
        if self.drive.kind == "joint":
            travel = float(data.qpos[self.qadr])
            if self.ground.size:  # the soft contact lets the ground points sink a little: not structure
                travel -= float(np.mean(self.ground_z0 - data.site_xpos[self.ground, 2]))
            return travel
        return self.drive.rest_length - float(data.ten_length[self.transmission])

    def load(self) -> float:
        """The servo's force on the structure, positive pushing [N]."""
        return self.sign * float(self.data.actuator_force[self.actuator])

    def set_servo(self, delta: float) -> None:
        """Set the servo to a driver travel ``delta`` [m]."""
        self.data.ctrl[self.actuator] = delta if self.drive.kind == "joint" else self.drive.rest_length - delta

    def horizontal_reaction(self) -> float:
        """The ground's horizontal force on the shoe along ``lateral_direction`` [N]."""
        shoe, model, data = self.shoe, self.model, self.data
        if shoe < 0:
            return 0.0
        friction_law = self.controller.friction
        if friction_law is not None:  # the callback's bristle law: its forces on the shoe's slots
            return float(friction_law.force[2 * shoe: 2 * shoe + 2].sum(axis=0) @ self.drive.lateral_direction[:2])
        total = np.zeros(3)
        frame_force = np.zeros(6)
        for i in range(data.ncon):
            contact = data.contact[i]
            if shoe in (contact.geom1, contact.geom2):
                mujoco.mj_contactForce(model, data, i, frame_force)
                world = contact.frame.reshape(3, 3).T @ frame_force[:3]
                total += world if contact.geom2 == shoe else -world
        return float(total @ self.drive.lateral_direction)

    def end_rotation(self) -> float:
        """In-plane rotation of the far end since the start, about the plane's normal [rad]."""
        relative = np.zeros(4)
        inverse = np.zeros(4)
        mujoco.mju_negQuat(inverse, self.end_quat0)
        mujoco.mju_mulQuat(relative, self.data.xquat[self.end_body], inverse)
        velocity = np.zeros(3)
        mujoco.mju_quat2Vel(velocity, relative, 1.0)
        return float(velocity @ self.drive.plane_normal)

    def record(self, loading: bool) -> None:
        """Append one record: deflection [m], load [N], lateral travel [m], the strain
        readings, and (on supports) reaction [N], drive travel [m], end rotation [rad], moments [N·m]."""
        data, controller, drive = self.data, self.controller, self.drive
        largest, to_yield, to_failure = self.reader.read(hinge_moments(controller, data), controller.outer_strain(data))
        lateral = float((data.site_xpos[self.lateral_site] - self.lateral0) @ drive.lateral_direction)
        self.rows.append((self.deflection(), self.load(), lateral, largest, to_yield, to_failure, loading))
        if self.supported:
            travel = float((data.site_xpos[self.drive_site] - self.drive0) @ drive.lateral_direction)
            self.extras.append((self.horizontal_reaction(), travel, self.end_rotation(),
                                drive.moment_sign * controller.bending_moment(data)))
        else:
            self.extras.append((self.horizontal_reaction(), 0.0, 0.0, np.zeros(0)))

    def step(self) -> None:
        """One MuJoCo step and the hinge update; raises SimulationError on divergence."""
        model, data, dt = self.model, self.data, self.dt
        mujoco.mj_step(model, data)
        self.controller.after_step(model, data)
        if not np.isfinite(data.qacc).all():
            raise SimulationError(
                f"pushover diverged at t = {data.time:.6g} s (step {int(round(data.time / dt))}): non-finite accelerations."
            )
        if mujoco_diverged(data):  # MuJoCo has reset the state: what follows would be garbage
            raise SimulationError(
                f"pushover diverged at t = {data.time:.6g} s (step {int(round(data.time / dt))}): MuJoCo reports "
                "non-finite or huge values and reset the state; run it at a smaller time step."
            )


@dataclass(frozen=True)
class _LoadingSchedule:
    """The driver's motion: constant ``speed`` [m/s] after a quadratic start over ``ramp`` [s];
    ``n_load`` steps to reach the stroke, a record every ``record_every`` steps."""

    speed: float
    ramp: float
    n_load: int
    record_every: int

    @classmethod
    def of(cls, dt: float, max_displacement: float, speed: float, n_records: int) -> _LoadingSchedule:
        """The schedule of a stroke ``max_displacement`` [m] at ``speed`` [m/s], time step ``dt`` [s]."""
        ramp = 10.0 * max(dt, max_displacement / speed / 50.0)  # smooth start over ~20 % of the stroke
        n_load = int(math.ceil((max_displacement / speed + 0.5 * ramp) / dt))
        return cls(speed=speed, ramp=ramp, n_load=n_load, record_every=max(1, n_load // n_records))

    def target_at(self, t: float) -> float:
        """The driver travel at time ``t`` [s] of the loading [m]: constant speed with a
        quadratic blend at the start (no velocity jump)."""
        if t < self.ramp:
            return 0.5 * self.speed * t * t / self.ramp
        return self.speed * (t - 0.5 * self.ramp)


def _load_branch(rig: _PushoverRig, schedule: _LoadingSchedule, max_displacement: float, *,
                 stop_at_failure: bool, stop_strain: float | None) -> int:
    """Drive the load until the structure itself (not the servo target, which leads it by
    force/stiffness) reaches ``max_displacement`` [m], or a stop criterion; returns the steps taken."""
    dt = rig.dt
    rig.record(True)
    i = 0
    while rig.deflection() < max_displacement and i < 4 * schedule.n_load:
        i += 1
        rig.set_servo(schedule.target_at(i * dt))
        rig.step()
        if i % schedule.record_every == 0:
            rig.record(True)
            latest = rig.rows[-1]
            if (stop_at_failure and latest[5] >= 1.0) or (stop_strain is not None and latest[3] >= stop_strain):
                break
    rig.record(True)
    return i


def _unload_branch(rig: _PushoverRig, schedule: _LoadingSchedule, max_displacement: float, peak: float) -> None:
    """Back the driver off from travel ``peak`` [m] at the loading speed until the load has vanished."""
    data, speed = rig.data, schedule.speed
    t0 = data.time
    limit = int(math.ceil(2.0 * max_displacement / speed / rig.dt)) + 10
    for k in range(1, limit + 1):
        rig.set_servo(peak - speed * (data.time - t0))
        rig.step()
        if k % schedule.record_every == 0:
            rig.record(False)
        if rig.load() <= 0.0:
            rig.record(False)
            break


def _residual_deflection(displacement: FloatArray, force: FloatArray, loading: npt.NDArray[np.bool_]) -> float:
    """δ_res: the deflection [m] where the unloading branch's force [N] first reaches zero
    (linear between records; nan if it never does)."""
    if not (~loading).any():
        return math.nan
    d_un, f_un = displacement[~loading], force[~loading]
    below = np.flatnonzero(f_un <= 0.0)
    if not below.size:
        return math.nan
    i = int(below[0])
    if i == 0:
        return float(d_un[0])
    w = f_un[i - 1] / (f_un[i - 1] - f_un[i])
    return float(d_un[i - 1] + w * (d_un[i] - d_un[i - 1]))


def _static_curve(rig: _PushoverRig, *, unload: bool) -> StaticCurve:
    """The :class:`StaticCurve` of a rig's records: δ_Y, δ_U, δ_res [m], F_max [N] and η."""
    rows, extras, supported = rig.rows, rig.extras, rig.supported
    array = np.array([r[:6] for r in rows])
    loading = np.array([r[6] for r in rows])
    displacement, force, horizontal, strain, yield_ratio, failure_ratio = array.T
    d_load = displacement[loading]
    f_load = force[loading]
    residual = _residual_deflection(displacement, force, loading) if unload else math.nan
    energy = float(np.trapezoid(f_load, d_load))
    # the loading branch's: at the reversal the servo's force overshoots for a moment (+1.2 to
    # +2.4 % on a member on friction), which the structure never carried quasi-statically
    f_max = float(f_load.max())
    efficiency = energy / (f_max * float(d_load.max())) if f_max > 0 else math.nan
    horizontal_reactions = np.array([e[0] for e in extras])
    moments = np.array([e[3] for e in extras]) if supported else np.zeros((0, 0))
    return StaticCurve(
        horizontal_reaction=horizontal_reactions,
        drive_horizontal_displacement=np.array([e[1] for e in extras]) if supported else np.zeros(displacement.size),
        end_rotation=np.array([e[2] for e in extras]) if supported else np.zeros(displacement.size),
        moment=moments,
        hinge_arc_length=rig.generated.hinges.arc_length.copy() if supported else np.zeros(0),
        displacement=displacement,
        force=force,
        horizontal_displacement=horizontal,
        max_strain=strain,
        loading=loading,
        yield_deflection=_first_crossing(d_load, yield_ratio[loading], 1.0),
        failure_deflection=_first_crossing(d_load, failure_ratio[loading], 1.0),
        residual_deflection=residual,
        max_force=f_max,
        efficiency=efficiency,
        n_steps=int(round(rig.data.time / rig.dt)),
    )


def _run_pushover(
    generated: GeneratedModel,
    max_displacement: float,
    speed: float,
    *,
    unload: bool,
    plastic: bool,
    n_records: int,
    stop_at_failure: bool = False,
    stop_strain: float | None = None,
) -> StaticCurve:
    """Load a pushover model to ``max_displacement`` [m] at ``speed`` [m/s], then (``unload``)
    back off to zero load; the curve of ``n_records`` samples of the loading branch."""
    drive = generated.drive
    if drive is None:
        raise ValueError("the model has no pushover drive: generate it with scene='pushover'.")
    rig = _PushoverRig(generated, drive, plastic=plastic)
    schedule = _LoadingSchedule.of(rig.dt, max_displacement, speed, n_records)
    with control_callback(rig.controller):
        steps = _load_branch(rig, schedule, max_displacement, stop_at_failure=stop_at_failure, stop_strain=stop_strain)
        if unload:
            _unload_branch(rig, schedule, max_displacement, schedule.target_at(steps * rig.dt))
    return _static_curve(rig, unload=unload)


def gear_failure_deflection(design: GearDesign, *, friction: float = 0.35,
                            settings: ModelSettings | None = None) -> float:
    """δ_U of a gear: its compression when a tube first reaches its material's failure
    strain, from a static pushover of the whole gear on the ground [m] (nan if no tube
    fails before the attachments have come down by the gear's ``height``: the fuselage
    would meet the skids first). The margin of safety of a landing is δ_U/δ0 − 1
    (:class:`mjgear.simulation.metrics.DropMetrics`). About 4 s on the reference gear.
    """
    return gear_failure_point(design, friction=friction, settings=settings)[0]


def gear_failure_point(design: GearDesign, *, friction: float = 0.35,
                       settings: ModelSettings | None = None) -> tuple[float, float]:
    """(δ_U [m], F_U [N]) of a gear from its static pushover to failure: the compression when
    a tube first reaches its failure strain (nan if none does before the attachments have
    come down by the gear's ``height``) and the largest vertical load the gear carried up to
    then (its ultimate load capacity; up to the height's end if no tube fails)."""
    curve = pushover(design, design.height, member="gear", friction=friction, unload=False,
                     stop_at_failure=True, settings=settings)
    return curve.failure_deflection, curve.max_force


# the single-member drop lives in mjgear.analyses.member_drop; re-exported for the flat package's old
# path mjgear.static (mjgear._moved), for one release
from mjgear.analyses.member_drop import MemberDropResult, member_drop  # noqa: E402,F401
