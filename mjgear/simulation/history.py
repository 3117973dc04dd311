"""The time histories a drop records (:class:`DropHistory`) and what they hold."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

RESIDUAL_WINDOW = 0.03
RECORD_INTERVAL = 2.0e-4
"""Target sampling interval of the histories [s] (5 kHz, 50× the CFC 60 corner)."""
CORNERS = ("fwd_left", "fwd_right", "rear_left", "rear_right")
"""The gear's corners, the columns of ``DropHistory.corner_height``: each cross member's
attachment on that side (the rear member's one central pin serves both) over that side's
leg end, where the member meets the skid."""
DAMPER_SIGN_CONVENTION = ("damper force positive while it resists compression (F = -c v up to the cut-off); "
                          "stroke rate negative while the damper shortens")
"""The damper channels' signs, as the history, history.csv and dampers.png state them."""

ENERGY_TERMS = ("kinetic", "elastic", "plastic", "damper", "structural_damping", "contact", "constraint")
"""Where the input energy goes (``DropHistory.energy``): their sum balances ``input``."""
ENERGY_LABELS = {
    "kinetic": "kinetic (fuselage and tubes)",
    "elastic": "elastic (tubes, recoverable)",
    "plastic": "plastic work (tubes, permanent)",
    "damper": "dampers",
    "structural_damping": "structural damping",
    "contact": "ground contact (skid friction, contact damping)",
    "constraint": "loop welds (MuJoCo's soft constraints, numerical)",
}
"""Each energy term in words, as plots and reports name it."""


@dataclass(frozen=True, eq=False)
class DropHistory:
    """Time histories of a drop (SI), sampled every ``time[1] − time[0]`` seconds.

    Attributes
    ----------
    time : ndarray, shape (n,)
        [s]; the impact starts at 0. ``phase`` is 0 during the impact, 1 while
        unloading.
    ground_force : ndarray, shape (n,)
        Total vertical ground reaction F_z, raw (unfiltered) [N].
    ground_force_left, ground_force_right : ndarray, shape (n,)
        F_z on the left / right skid [N].
    cg_height, cg_velocity : ndarray, shape (n,)
        CG height above the ground [m] and vertical velocity [m/s].
    pitch, roll : ndarray, shape (n,)
        Fuselage attitude [rad].
    attachment_height : ndarray, shape (n, 3)
        Height above the ground of the forward-left, forward-right and rear attachments [m].
    attachment_above_skid : ndarray, shape (n, 3)
        The same attachments' height above their leg end (forward) or above the mean of
        both leg ends (rear) [m].
    corner_height : ndarray, shape (n, 4)
        Height of each corner's attachment above its leg end (CORNERS), measured along the
        fuselage's vertical axis [m]: the gear's own height at that corner, blind to the
        fuselage's rigid motion (sinking, pitch, roll). Its loss since touchdown is the
        gear's compression there (:func:`mjgear.simulation.metrics.corner_deflections`).
    belly_height : ndarray, shape (n, 4)
        Fuselage reference points [m].
    damper_force, damper_velocity : ndarray, shape (n, n_dampers)
        Damper force along its axis [N] and stroke rate [m/s], signed as
        :data:`DAMPER_SIGN_CONVENTION` says: the force positive while it resists the
        damper's compression (shortening, v < 0), F = −c v up to the cut-off.
    lift : ndarray, shape (n,)
        Lift force at the CG [N].
    strain : ndarray, shape (n, n_hinges)
        Outer-fibre bending strain of every hinge [-].
    moment : ndarray, shape (n, n_hinges)
        Bending moment magnitude of every hinge [N·m].
    penetration : ndarray, shape (n,)
        Deepest skid–ground interpenetration [m].
    momentum : ndarray, shape (n,)
        Vertical linear momentum of the whole model (fuselage and tubes) [N·s].
    qpos : ndarray, shape (n, nq)
        The model's generalized positions at every sample (replay for animations).
    energy : dict of str -> ndarray, shape (n,)
        ``input`` (½ m v0² + work of gravity and lift), and where it went
        (ENERGY_TERMS): ``kinetic``, ``elastic``, ``plastic``, ``damper``,
        ``structural_damping``, ``contact`` (work of the ground contacts, normal and
        friction) and ``constraint`` (work of the welds that close the loops; ideal
        welds do none, MuJoCo's soft ones a little) [J].
    hinge_member, hinge_arc_length, hinge_length : arrays, shape (n_hinges,)
        Which member, where along it [m] and the lumped length l [m].
    section_step_member, section_step_arc_length : arrays, shape (n_steps,)
        Where the section changes by a step (sleeve ends): member and arc length [m].
    load_point_member, load_point_arc_length : arrays, shape (n_loads,)
        Where point loads act on a member: its features (attachments, dampers, saddles,
        bend ends) and, for cross members, both ends (the centre joint or pin, the
        saddle) [m].
    backbone_moment, backbone_strain : ndarray, shape (n_hinges, n_points)
        Each hinge's monotonic moment–strain backbone: bending moment [N·m] and the
        outer-fibre material strain [-] it gives (for strains recovered from moments,
        :func:`mjgear.simulation.metrics.edge_strains`).
    edge_member, edge_arc_length : arrays, shape (n_edges,)
        The cross members' element edges whose own sections are tabulated [m] (empty in
        a history written before they were: its edges read their hinges' backbones).
    edge_backbone_moment, edge_backbone_strain : ndarray, shape (n_edges, 2, n_points)
        The backbones of the sections just below and above each edge
        (:class:`mjgear.gear.edge_sections.EdgeBackbones`) [N·m], [-].
    settled_corner_height : ndarray, shape (4,)
        ``corner_height`` of the unloaded gear, for the residual deflections [m] (NaN
        without unloading): the static solution of :mod:`mjgear.simulation.unloading`, or the mean
        over the last RESIDUAL_WINDOW of a dynamic unloading.
    weight : float
        W = drop mass × g [N] (the tubes' own mass is ``total_mass`` − drop mass).
    total_mass : float
        Mass of the whole model [kg].
    lift_ratio, sink_speed : float
    n_steps, timestep, wall_time
        MuJoCo steps taken, their length [s] and the run's wall time [s].
    half_model : bool
        Run on the half model by symmetry; the histories are of the whole gear (forces,
        energies, momentum and lift doubled, the right side equal to the left), the
        hinge arrays of the left half.
    """

    time: FloatArray = field(repr=False)
    phase: npt.NDArray[np.int8] = field(repr=False)
    ground_force: FloatArray = field(repr=False)
    ground_force_left: FloatArray = field(repr=False)
    ground_force_right: FloatArray = field(repr=False)
    cg_height: FloatArray = field(repr=False)
    cg_velocity: FloatArray = field(repr=False)
    pitch: FloatArray = field(repr=False)
    roll: FloatArray = field(repr=False)
    attachment_height: FloatArray = field(repr=False)
    attachment_above_skid: FloatArray = field(repr=False)
    corner_height: FloatArray = field(repr=False)
    belly_height: FloatArray = field(repr=False)
    damper_force: FloatArray = field(repr=False)
    damper_velocity: FloatArray = field(repr=False)
    lift: FloatArray = field(repr=False)
    strain: FloatArray = field(repr=False)
    moment: FloatArray = field(repr=False)
    penetration: FloatArray = field(repr=False)
    momentum: FloatArray = field(repr=False)
    qpos: FloatArray = field(repr=False)
    energy: dict[str, FloatArray] = field(repr=False)
    hinge_member: npt.NDArray[np.str_] = field(repr=False)
    hinge_arc_length: FloatArray = field(repr=False)
    hinge_length: FloatArray = field(repr=False)
    section_step_member: npt.NDArray[np.str_] = field(repr=False)
    section_step_arc_length: FloatArray = field(repr=False)
    load_point_member: npt.NDArray[np.str_] = field(repr=False)
    load_point_arc_length: FloatArray = field(repr=False)
    backbone_moment: FloatArray = field(repr=False)
    backbone_strain: FloatArray = field(repr=False)
    settled_corner_height: FloatArray = field(default_factory=lambda: np.full(4, np.nan), repr=False)
    edge_member: npt.NDArray[np.str_] = field(default_factory=lambda: np.zeros(0, dtype=str), repr=False)
    edge_arc_length: FloatArray = field(default_factory=lambda: np.zeros(0), repr=False)
    edge_backbone_moment: FloatArray = field(default_factory=lambda: np.zeros((0, 2, 2)), repr=False)
    edge_backbone_strain: FloatArray = field(default_factory=lambda: np.zeros((0, 2, 2)), repr=False)
    weight: float = 0.0
    total_mass: float = 0.0
    lift_ratio: float = 0.0
    sink_speed: float = 0.0
    n_steps: int = 0
    timestep: float = 0.0
    wall_time: float = 0.0
    half_model: bool = False

    def first_samples(self, n: int) -> DropHistory:
        """The history cut to its first ``n`` samples (every per-sample array and energy);
        the rest (hinge tables, settled shape, scalars) as it is."""
        size = self.time.size
        cut = {name: getattr(self, name)[:n] for name in self.__dataclass_fields__
               if isinstance(getattr(self, name), np.ndarray) and getattr(self, name).shape[:1] == (size,)}
        return replace(self, **cut, energy={k: v[:n] for k, v in self.energy.items()})

    def arrays(self) -> dict[str, np.ndarray]:
        """Every array by name (for ``.npz``)."""
        out = {}
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if isinstance(value, np.ndarray):
                out[name] = value
            elif isinstance(value, dict):
                out.update({f"energy_{k}": v for k, v in value.items()})
            else:
                out[name] = np.asarray(value)
        return out


def energy_error(history: DropHistory) -> float:
    """The largest mismatch over the run between the input energy and where it went
    (ENERGY_TERMS), relative to the largest input [-] (``DropMetrics.energy_error``)."""
    e = history.energy
    out = sum(e[name] for name in ENERGY_TERMS)
    return float(np.max(np.abs(e["input"] - out)) / energy_scale(float(np.max(e["input"])), history.weight))


ENERGY_FLOOR_HEIGHT = 1e-3
"""The energy error is relative to the largest input, but at least the weight's work over this
height [m] (26 J for 2700 kg): a touchdown at 1 µm/s under a lift of the whole weight brings
almost nothing in, and a mismatch of millijoules is not an error of the run."""


def energy_scale(largest_input: float, weight: float) -> float:
    """What an energy mismatch is measured against [J]: the largest input energy [J], at least
    ``weight`` [N] × ENERGY_FLOOR_HEIGHT."""
    return max(largest_input, weight * ENERGY_FLOOR_HEIGHT, 1e-12)


def unloading_window(time: FloatArray, phase: npt.NDArray[np.int8]) -> npt.NDArray[np.bool_]:
    """The samples of the last RESIDUAL_WINDOW of the unloading (phase 1), a mask."""
    unloading = phase == 1
    if not unloading.any():
        return unloading
    return unloading & (time >= time[unloading][-1] - RESIDUAL_WINDOW)


def unloading_window_mean(time: FloatArray, phase: npt.NDArray[np.int8], heights: FloatArray) -> FloatArray:
    """Mean of ``heights`` (n, k), e.g. ``corner_height``, over the last RESIDUAL_WINDOW
    of the unloading (phase 1) samples [m], shape (k,): the settled shape of a dynamic
    unloading (NaN without unloading samples)."""
    window = unloading_window(time, phase)
    if not window.any():
        return np.full(heights.shape[1], np.nan)
    return heights[window].mean(axis=0)
