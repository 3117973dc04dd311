"""Drop metrics (docs/design.md §5): DropHistory → DropMetrics. Pure functions, no MuJoCo.

Ground loads are filtered with the SAE J211-1 channel frequency class CFC 60
(4-pole phaseless Butterworth, −3 dB at 100 Hz) before peaks are taken, as in
crash-test practice for structural loads; the raw histories stay in the history.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.signal import filtfilt

from mjgear._registry import Registry
from mjgear.simulation.history import CORNERS, DropHistory
from mjgear.simulation.history import energy_error as history_energy_error

FloatArray = npt.NDArray[np.float64]

METRICS_VERSION = 12
"""Version of the metric definitions, part of an optimization archive's keys so that drops
archived under another definition are not reused. It goes up whenever a metric's definition,
or the drop that produces it, changes (CHANGELOG.md says what each version changed)."""
GROUND_LOAD_CFC = 60.0
"""SAE J211 channel frequency class of the ground-load filter [Hz]."""


def cfc_filter(signal: npt.ArrayLike, sample_interval: float, cfc: float = GROUND_LOAD_CFC) -> FloatArray:
    """SAE J211-1 (Appendix C) CFC filter: a 2-pole Butterworth run forward and backward.

    Parameters
    ----------
    signal : array_like
        Uniformly sampled signal.
    sample_interval : float
        Sampling interval T [s].
    cfc : float
        Channel frequency class (CFC 60: −3 dB at 100 Hz).
    """
    x = np.asarray(signal, dtype=float)
    wd = 2.0 * math.pi * cfc * 2.0775
    wa = math.sin(wd * sample_interval / 2.0) / math.cos(wd * sample_interval / 2.0)
    denominator = 1.0 + math.sqrt(2.0) * wa + wa**2
    a0 = wa**2 / denominator
    b1 = -2.0 * (wa**2 - 1.0) / denominator
    b2 = (-1.0 + math.sqrt(2.0) * wa - wa**2) / denominator
    if x.size < 10:
        return x.copy()
    return filtfilt([a0, 2.0 * a0, a0], [1.0, -b1, -b2], x, padtype="odd", padlen=min(x.size - 1, 3 * 20))


@dataclass(frozen=True, eq=False)
class DropMetrics:
    """The numbers a landing-gear engineer signs off on (SI; names are docs/design.md §5).

    Attributes
    ----------
    ground_load_factor : float
        max F_z / W, F_z filtered CFC 60 [-].
    load_factor : float
        n_LG = ground_load_factor + L (FAR 27.725(d) with lift as a force) [-].
    deflection_fwd, deflection_rear : float
        Largest compression of each cross member over the impact [m]: the larger of its
        two corners (below).
    deflection_fwd_left, deflection_fwd_right, deflection_rear_left, deflection_rear_right : float
        Largest compression of each corner of the gear over the impact [m]: the loss of
        the attachment's height above its leg end, measured along the fuselage's vertical
        axis (``DropHistory.corner_height``), so that the fuselage's rigid sinking, pitch
        and roll are not counted. The rear member's one central pin is each rear corner's
        attachment.
    delta_deflection : float
        Δδ = max over the sides of max_t |δ_fwd,side(t) − δ_rear,side(t)| [m]: how far the
        gear's compression pitches the fuselage on either side. In a level drop both sides
        agree and this is the paper's max_t |δ_fwd(t) − δ_rear(t)|.
    clearance : float
        Smallest height above the ground of the four belly reference points (the corners
        of the belly) over the whole history [m], whatever the attitude.
    residual_deflection_fwd, residual_deflection_rear : float
        Permanent set once unloaded, the larger corner of each member [m] (nan without
        unloading).
    residual_deflection_fwd_left, ..., residual_deflection_rear_right : float
        Each corner's height at touchdown less its height once unloaded [m].
    strain_fwd, strain_rear : ndarray
        Max over time of the outer-fibre bending strain along the governing half of each
        cross member (the side whose peak is larger; the left one in a symmetric drop),
        centre to skid [-], at each hinge and at each element edge (recovered from the
        moment, :func:`edge_strains`), sorted by ``strain_fwd_arc_length`` /
        ``strain_rear_arc_length`` [m].
    strain_distributions : dict of str -> (ndarray, ndarray)
        The same distribution (arc length [m], strain [-]) of each of the four half
        members, keyed ``fwd_L``, ``fwd_R``, ``rear_L``, ``rear_R`` (the half model's right
        halves are its left halves).
    max_strain : float
        Largest strain of all hinges and element edges of every member and side [-] (in
        practice at an edge: a sleeve end, an attachment or the rear pin).
    governing_member : str
        The half member that holds ``max_strain`` (``fwd_L``, ``rear_R``, ``skid_L``, ...).
    max_strain_arc_length : float
        Where along it [m].
    strain_average : float
        ε_AVE = (∫_FWD ε dl + ∫_REAR ε dl) / (L_FWD + L_REAR) over both full members [-].
    strain_variation : float
        f_Δε = √[(∫_FWD (ε − ε_AVE)² dl + ∫_REAR (ε − ε_AVE)² dl) / (L_FWD + L_REAR)] [-].
    efficiency : float
        η = ∫F_z dz_cg / (max F_z · max Δz_cg) over the compression stroke [-].
    margin_of_safety : float
        δ_U/δ0 − 1 with δ_U from a static pushover (nan unless computed).
    energy_error : float
        Largest |E_in − (E_kin + E_el + E_pl + E_damper + E_struct + E_contact + E_constraint)|
        over the history, relative to the largest input E_in [-] (not to the input at that
        instant: a slow touchdown brings in a few mJ in its first steps, against which the
        soft welds' settling of 1 mJ read as 15 %).
    peak_ground_force, peak_penetration, max_damper_force, max_roll, max_pitch, time_of_peak : float
        [N], [m], [N], [rad], [rad], [s].
    failure : str
        Why the landing failed, where and when ('' if it did not, see
        :func:`landing_failure`): the fuselage reaches the ground, or a tube passes its
        material's failure strain (the end of its table: a strain there is a failure, never a
        reading). The other metrics of a failed landing are those up to the failure (see
        :func:`compute_metrics`).
    failure_time : float
        When it failed [s] (nan if it did not).
    derived : dict of str -> float
        The metrics registered with :func:`register_metric`, by name (SI; empty unless one
        is registered).
    """

    ground_load_factor: float
    load_factor: float
    deflection_fwd: float
    deflection_rear: float
    deflection_fwd_left: float
    deflection_fwd_right: float
    deflection_rear_left: float
    deflection_rear_right: float
    delta_deflection: float
    clearance: float
    residual_deflection_fwd: float
    residual_deflection_rear: float
    residual_deflection_fwd_left: float
    residual_deflection_fwd_right: float
    residual_deflection_rear_left: float
    residual_deflection_rear_right: float
    strain_fwd: FloatArray = field(repr=False)
    strain_rear: FloatArray = field(repr=False)
    strain_fwd_arc_length: FloatArray = field(repr=False)
    strain_rear_arc_length: FloatArray = field(repr=False)
    max_strain: float
    governing_member: str
    max_strain_arc_length: float
    strain_average: float
    strain_variation: float
    efficiency: float
    margin_of_safety: float
    energy_error: float
    peak_ground_force: float
    peak_penetration: float
    max_damper_force: float
    max_roll: float
    max_pitch: float
    time_of_peak: float
    strain_distributions: dict[str, tuple[FloatArray, FloatArray]] = field(repr=False)
    failure: str = ""
    failure_time: float = math.nan
    derived: dict[str, float] = field(default_factory=dict, repr=False)

    SCALARS = (
        "ground_load_factor", "load_factor", "deflection_fwd", "deflection_rear",
        *(f"deflection_{c}" for c in CORNERS), "delta_deflection", "clearance",
        "residual_deflection_fwd", "residual_deflection_rear", *(f"residual_deflection_{c}" for c in CORNERS),
        "max_strain", "max_strain_arc_length", "strain_average", "strain_variation",
        "efficiency", "margin_of_safety", "energy_error", "peak_ground_force", "peak_penetration",
        "max_damper_force", "max_roll", "max_pitch", "time_of_peak",
    )

    def to_dict(self) -> dict[str, Any]:
        """Plain data (SI): scalars, and the strain distributions as lists."""
        # 2: failure, failure_time; 3: corners, governing member, the four half members' strains
        data: dict[str, Any] = {"schema_version": 3}
        for name in self.SCALARS:
            value = float(getattr(self, name))
            data[name] = value if math.isfinite(value) else None
        for name in ("strain_fwd", "strain_rear", "strain_fwd_arc_length", "strain_rear_arc_length"):
            data[name] = [float(v) for v in getattr(self, name)]
        data["governing_member"] = self.governing_member
        data["strain_distributions"] = {member: {"arc_length": [float(v) for v in s], "strain": [float(v) for v in e]}
                                        for member, (s, e) in self.strain_distributions.items()}
        data["failure"] = self.failure
        data["failure_time"] = self.failure_time if math.isfinite(self.failure_time) else None
        if self.derived:
            data["derived"] = {k: (float(v) if math.isfinite(v) else None) for k, v in self.derived.items()}
        return data

    @property
    def failed_at_failure_strain(self) -> bool:
        """Whether the landing failed by a tube reaching its failure strain (the end of its
        table: ``max_strain`` is then that strain, a failure, not a reading)."""
        return self.failed and "failure strain" in self.failure

    @property
    def failed(self) -> bool:
        """Whether the landing failed (``failure``)."""
        return bool(self.failure)

    def value(self, name: str) -> float:
        """A scalar metric by name: one of :attr:`SCALARS` or a registered one (:func:`register_metric`)."""
        if name in self.SCALARS:
            return float(getattr(self, name))
        if name in self.derived:
            return float(self.derived[name])
        raise KeyError(f"no metric {name!r} in these metrics; valid metrics are {', '.join(metric_names())}.")

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> DropMetrics:
        """Inverse of :meth:`to_dict`; unknown keys are an error."""
        known = set(cls.SCALARS) | {"strain_fwd", "strain_rear", "strain_fwd_arc_length", "strain_rear_arc_length",
                                    "schema_version", "failure", "failure_time", "governing_member",
                                    "strain_distributions", "derived"}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown metric keys {unknown}; valid keys are {sorted(known)}.")
        missing = sorted(known - {"schema_version", "failure", "failure_time", "derived"} - set(data))
        if missing:
            raise ValueError(f"metric keys {missing} are missing (metrics written before schema 3 lack them).")
        values = {k: (math.nan if data[k] is None else float(data[k])) for k in cls.SCALARS}
        arrays = {k: np.array(data[k], dtype=float) for k in ("strain_fwd", "strain_rear", "strain_fwd_arc_length", "strain_rear_arc_length")}
        distributions = {str(member): (np.array(d["arc_length"], dtype=float), np.array(d["strain"], dtype=float))
                         for member, d in data["strain_distributions"].items()}
        failure_time = data.get("failure_time")
        derived = {str(k): (math.nan if v is None else float(v)) for k, v in (data.get("derived") or {}).items()}
        return cls(**values, **arrays, governing_member=str(data["governing_member"]),
                   strain_distributions=distributions, failure=str(data.get("failure", "")),
                   failure_time=math.nan if failure_time is None else float(failure_time), derived=derived)


# --------------------------------------------------------------------------- the extension point
@dataclass(frozen=True)
class MetricDefinition:
    """A metric of a drop beyond :class:`DropMetrics`' own: a function of the drop's history
    and its built-in metrics.

    Attributes
    ----------
    name : str
        Its name, as problems and the CLI use it (a Python identifier, not one of
        ``DropMetrics.SCALARS``).
    compute : callable (DropHistory, DropMetrics) -> float
        Its value [SI]. A module-level function, so that worker processes can run it (it
        travels with each evaluation, pickled by reference).
    unit : str
        Its SI unit ("-" for none), for the tables and plots.
    description : str
        What it is, in a line.
    """

    name: str
    compute: Callable[[DropHistory, DropMetrics], float]
    unit: str = "-"
    description: str = ""

    def __post_init__(self) -> None:
        if not self.name.isidentifier():
            raise ValueError(f"name must be a Python identifier; got {self.name!r}.")
        if self.name in DropMetrics.SCALARS:
            raise ValueError(f"name {self.name!r} is a built-in metric; choose another.")
        if not callable(self.compute):
            raise ValueError(f"compute of metric {self.name!r} must be callable; got {self.compute!r}.")


_REGISTERED: Registry[MetricDefinition] = Registry("metric", MetricDefinition)


def register_metric(definition: MetricDefinition) -> MetricDefinition:
    """Add a metric to every drop from now on: :func:`compute_metrics` evaluates it into
    ``DropMetrics.derived``, problems may minimize or constrain it by name, the archive keys
    name it (so drops archived without it are run again), and the CLI's tables show it.
    Registering the same definition twice is a no-op; another under a taken name is an error."""
    return _REGISTERED.register(definition)


def unregister_metric(name: str) -> None:
    """Remove a registered metric (no-op if there is none of that name)."""
    _REGISTERED.unregister(name)


def registered_metrics() -> tuple[MetricDefinition, ...]:
    """The registered metrics, in the order of registration."""
    return _REGISTERED.entries()


@contextmanager
def metrics_registered(definitions: tuple[MetricDefinition, ...]) -> Iterator[None]:
    """``definitions`` registered for the block (a worker process running an evaluation
    of a process that registered them), the registry put back after."""
    before = _REGISTERED.snapshot()
    try:
        for d in definitions:
            register_metric(d)
        yield
    finally:
        _REGISTERED.restore(before)


def metric_names() -> tuple[str, ...]:
    """Every scalar metric a problem may use: ``DropMetrics.SCALARS`` and the registered ones."""
    return DropMetrics.SCALARS + _REGISTERED.names()


def _with_registered(history: DropHistory, metrics: DropMetrics) -> DropMetrics:
    """``metrics`` with every registered metric evaluated (a metric that raises is nan, and
    the error's text is its warning)."""
    if not _REGISTERED:
        return metrics
    import warnings

    derived = {}
    for d in _REGISTERED.entries():
        try:
            derived[d.name] = float(d.compute(history, metrics))
        except Exception as error:  # a user's function: its failure is its metric's, not the drop's
            warnings.warn(f"metric {d.name!r} could not be computed ({type(error).__name__}: {error}); it is nan.",
                          RuntimeWarning, stacklevel=3)
            derived[d.name] = math.nan
    return replace(metrics, derived=derived)


def _member_mask(history: DropHistory, prefix: str) -> npt.NDArray[np.bool_]:
    return np.char.startswith(history.hinge_member.astype(str), prefix)


def filtered_ground_force(history: DropHistory) -> FloatArray:
    """CFC 60 filtered F_z [N]."""
    return cfc_filter(history.ground_force, float(history.time[1] - history.time[0]))


def corner_deflections(history: DropHistory) -> FloatArray:
    """Compression of each corner (CORNERS) since touchdown [m], shape (n, 4): the loss of
    ``corner_height``, the attachment's height above its leg end along the fuselage's
    vertical axis."""
    return history.corner_height[0] - history.corner_height


@dataclass(frozen=True, eq=False)
class EdgeStrains:
    """Peak strains recovered at the element edges of every member (connected member ends
    included, free ends left out).

    Attributes
    ----------
    member : ndarray of str, shape (n_edges,)
    arc_length : ndarray, shape (n_edges,)
        Edge position along its member [m].
    hinges : ndarray of int, shape (n_edges, 2)
        The hinges on either side (lower, higher arc length; −1 at a member end).
    peak_moment : ndarray, shape (n_edges,)
        Max over the rows given of the bending moment at the edge [N·m].
    side_strain : ndarray, shape (n_edges, 2)
        Outer-fibre strain that moment gives on the section on either side of the edge
        (nan where there is no hinge) [-]: equal but at a step of section (a sleeve end).
    strain : ndarray, shape (n_edges,)
        The larger of the two (the weaker section) [-].
    """

    member: npt.NDArray[np.str_] = field(repr=False)
    arc_length: FloatArray = field(repr=False)
    hinges: npt.NDArray[np.intp] = field(repr=False)
    peak_moment: FloatArray = field(repr=False)
    side_strain: FloatArray = field(repr=False)
    strain: FloatArray = field(repr=False)


def _on(points: set[tuple[str, float]], member: str, arc_length: float) -> bool:
    return any(m == member and abs(x - arc_length) < 1e-9 for m, x in points)


def _member_edge_moments(moment: FloatArray, s: FloatArray, edge: FloatArray, load: list[bool],
                         connected_ends: bool) -> list[FloatArray | None]:
    """Moment histories at the N + 1 edges of one member (hinges at s, sorted) [N·m];
    None at a free end.

    Between load points the moment is linear along a straight member. A line through two
    hinges is used only where no load point lies between them.
    """
    n = s.size

    def line(a: int, b: int, at: float) -> FloatArray:
        w = (at - s[a]) / (s[b] - s[a])
        return (1.0 - w) * moment[:, a] + w * moment[:, b]

    out: list[FloatArray | None] = [None] * (n + 1)
    for i in range(1, n):
        inner = line(i - 1, i, edge[i])
        if not load[i]:
            out[i] = inner  # no load at the edge: the moment is linear across it
            continue
        sides = []
        if i >= 2 and not load[i - 1]:
            sides.append(line(i - 2, i - 1, edge[i]))  # from below
        if i + 1 < n and not load[i + 1]:
            sides.append(line(i, i + 1, edge[i]))  # from above
        # a kink under the load: each side's line meets the peak there
        out[i] = np.maximum(inner, np.minimum.reduce(sides)) if sides else inner
    if connected_ends:
        for end, near, next_edge in ((0, 0, 1), (n, n - 1, n - 1)):
            if n == 1:
                out[end] = moment[:, 0].copy()
            elif not load[next_edge]:
                other = 1 if end == 0 else n - 2
                out[end] = line(near, other, edge[end])
            else:  # a load one element from the end: through the hinge and that edge's moment
                w = (edge[end] - s[near]) / (edge[next_edge] - s[near])
                out[end] = (1.0 - w) * moment[:, near] + w * out[next_edge]
    return out


def edge_strains(history: DropHistory, rows: npt.NDArray[np.bool_] | None = None) -> EdgeStrains:
    """Peak strains at element edges, recovered from the moment (pure post-processing).

    A hinge's strain is its element's mean curvature. Where the moment varies along
    an element the curvature peaks at the element's ends, most of all where an
    element ends at a step of section (a sleeve end) or under a point load (an
    attachment, a damper, a saddle, the rear pin): there the lumped strain falls
    short of the beam's by the moment gradient over half an element, on the steep
    plastic branch, and converges only to first order with the element length.

    The moment converges fast: it follows from equilibrium, and along a straight
    member between point loads it is linear. Point loads sit on element edges
    (``history.load_point_*``; the ends of cross members are connections). At an
    edge without a load the moment is the interpolation between the two hinges
    beside it. At a load it peaks (a kink): the moment is the larger of that
    interpolation and the smaller of the extrapolations from the two hinges on
    either side, each used only if no other load lies between its hinges. A
    connected member end takes the extrapolation from its two nearest hinges (or,
    with a load one element in, the line through the end hinge and that edge's
    moment); free ends (the skids') carry none and are left out. Exact for straight,
    point-loaded members; distributed loads (tube inertia) and bends make it an
    estimate, second order in the element length.

    The max over time of each edge's moment is turned into the outer-fibre strain by
    the monotonic backbone of the edge's own section on either side
    (``history.edge_backbone_*``, :mod:`mjgear.gear.edge_sections`): on a taper both sides
    are one section, at a step of section (a sleeve end) each side keeps its own and the
    larger (the weaker section) governs. (A history without edge tables reads each
    adjacent hinge's backbone, interpolated to the edge on tapers.) This is
    the Bernoulli beam's nominal strain at that section (no stress concentration),
    exact for loading that is monotonic up to the peak (the drop is one loading
    cycle; isotropic hardening gives the same peak for a reversal). Moments are
    magnitudes of the bending vector, so lines through a zero of one component read
    high near it: only where the moment is small.

    Parameters
    ----------
    history : DropHistory
    rows : ndarray of bool, optional
        Samples to take the max over (default: the impact phase).

    Raises
    ------
    ValueError
        If ``rows`` selects no sample or the moments are not finite.
    """
    rows = history.phase == 0 if rows is None else rows
    moment = history.moment[rows]
    if moment.shape[0] == 0:
        raise ValueError("rows selects no sample of the history; edge strains need at least one.")
    if not np.isfinite(moment).all():
        raise ValueError("the history's hinge moments are not finite: no edge strains can be recovered.")
    steps = set(zip(history.section_step_member.astype(str), history.section_step_arc_length.astype(float)))
    loads = set(zip(history.load_point_member.astype(str), history.load_point_arc_length.astype(float)))
    names = history.hinge_member.astype(str)
    backbone = np.maximum.accumulate(history.backbone_moment, axis=1)  # for np.interp
    edge_backbone = np.maximum.accumulate(np.nan_to_num(history.edge_backbone_moment, nan=0.0), axis=2)
    tables = {(str(m), round(float(x), 9)): k
              for k, (m, x) in enumerate(zip(history.edge_member, history.edge_arc_length))}
    members, positions, sides, peaks, side_strains = [], [], [], [], []
    for name in dict.fromkeys(names):
        index = np.flatnonzero(names == name)
        order = index[np.argsort(history.hinge_arc_length[index])]
        s, length = history.hinge_arc_length[order], history.hinge_length[order]
        edge = np.concatenate([s - 0.5 * length, [s[-1] + 0.5 * length[-1]]])  # contiguous elements
        load = [_on(loads, name, float(x)) for x in edge]
        connected = _on(loads, name, float(edge[0])) and _on(loads, name, float(edge[-1]))
        for i, m_edge in enumerate(_member_edge_moments(moment[:, order], s, edge, load, connected)):
            if m_edge is None:
                continue
            below = int(order[i - 1]) if i >= 1 else -1
            above = int(order[i]) if i < order.size else -1
            peak = max(0.0, float(m_edge.max()))
            strain = [np.nan, np.nan]
            own = tables.get((name, round(float(edge[i]), 9)))
            for k, h in enumerate((below, above)):
                if h < 0:
                    continue
                # beyond the table's last moment the section has failed: its last strain
                if own is not None:  # the edge's own section on that side
                    strain[k] = float(np.interp(peak, edge_backbone[own, k], history.edge_backbone_strain[own, k]))
                else:  # a history without edge tables: the hinge's
                    strain[k] = float(np.interp(peak, backbone[h], history.backbone_strain[h]))
            if own is None and below >= 0 and above >= 0 and not _on(steps, name, float(edge[i])):
                # a continuous change (taper): between the neighbours' strains
                w = (edge[i] - s[i - 1]) / (s[i] - s[i - 1])
                strain = [(1.0 - w) * strain[0] + w * strain[1]] * 2
            members.append(name)
            positions.append(float(edge[i]))
            sides.append((below, above))
            peaks.append(peak)
            side_strains.append(strain)
    side_strain = np.array(side_strains, dtype=float).reshape(-1, 2)
    return EdgeStrains(
        member=np.array(members, dtype=str),
        arc_length=np.array(positions, dtype=float),
        hinges=np.array(sides, dtype=np.intp).reshape(-1, 2),
        peak_moment=np.array(peaks, dtype=float),
        side_strain=side_strain,
        strain=np.nanmax(side_strain, axis=1) if side_strain.size else np.zeros(0),
    )


def element_strain_variance(peak_strain: FloatArray, edges: EdgeStrains) -> FloatArray:
    """Each hinge's element: the variance along it [-²] of its max-over-time strain.

    A hinge's strain is its element's mean (the mean curvature); the strain along the element
    is taken as the quadratic in the arc length whose mean is the hinge's and whose ends are the
    strains recovered at its two edges on the element's own section (:func:`edge_strains`). With
    c₁ = (ε_b − ε_a)/2 and c₂ = 3/2 ((ε_a + ε_b)/2 − ε̄), the variance over x ∈ [−1, 1] is
    c₁²/3 + 4 c₂²/45. An element with an edge not recovered (a skid's free end) is taken
    uniform (0).

    Parameters
    ----------
    peak_strain : ndarray, shape (n_hinges,)
        Each hinge's max-over-time strain [-].
    edges : EdgeStrains
        The edges' strains over the same samples.
    """
    ends = np.full((peak_strain.size, 2), np.nan)
    below, above = edges.hinges[:, 0], edges.hinges[:, 1]
    ends[below[below >= 0], 1] = edges.side_strain[below >= 0, 0]  # the upper end of the element below
    ends[above[above >= 0], 0] = edges.side_strain[above >= 0, 1]  # the lower end of the element above
    slope = 0.5 * (ends[:, 1] - ends[:, 0])
    curvature = 1.5 * (0.5 * (ends[:, 0] + ends[:, 1]) - peak_strain)
    variance = slope**2 / 3.0 + 4.0 * curvature**2 / 45.0
    return np.where(np.isfinite(variance), variance, 0.0)


def strain_statistics(history: DropHistory, peak_strain: FloatArray,
                      edges: EdgeStrains | None = None) -> tuple[float, float]:
    """(ε_AVE, f_Δε) of docs/design.md §5 from each hinge's max-over-time strain [-].

    ε_AVE is the length-weighted mean of the hinges' strains (each its element's mean). f_Δε
    adds to the spread between elements the spread within each (:func:`element_strain_variance`)
    where ``edges`` are given; without them each element is taken uniform (the midpoint rule,
    which under-reads a steep strain field: −5 % on a thin tapered centre at 0.12 m elements)."""
    lengths = history.hinge_length
    members = [_member_mask(history, p) for p in ("fwd_", "rear_")]
    total = sum(float(lengths[m].sum()) for m in members)
    average = sum(float(peak_strain[m] @ lengths[m]) for m in members) / total
    within = element_strain_variance(peak_strain, edges) if edges is not None else np.zeros_like(peak_strain)
    variance = sum(float(((peak_strain[m] - average) ** 2 + within[m]) @ lengths[m]) for m in members) / total
    return average, math.sqrt(variance)


MEMBER_TITLES = {"fwd": "forward cross member", "rear": "rear cross member", "skid": "skid"}
SIDE_TITLES = {"L": "left", "R": "right"}


def member_title(member: str) -> str:
    """What a model's member name means: ``fwd_L`` → "left forward cross member"."""
    kind, _, side = member.partition("_")
    title = MEMBER_TITLES.get(kind, kind)
    return f"{SIDE_TITLES[side]} {title}" if side in SIDE_TITLES else title


def failure_strain_ratio(history: DropHistory, rows: npt.NDArray[np.bool_] | None = None) -> float:
    """The largest strain over the rows given (default: the impact), each against its own
    material's failure strain (the end of its hinge's table), of every hinge and element
    edge of every member [-]: 1 or more where a tube has reached its failure strain (edge
    strains stop at the table's end, so an edge that reached it reads exactly 1)."""
    rows = history.phase == 0 if rows is None else rows
    failure = history.backbone_strain[:, -1]
    ratio = float((history.strain[rows].max(axis=0) / failure).max())
    return max(ratio, _edge_ratio(history, failure, rows)[0])


def landing_failure(history: DropHistory, *, belly_ground: bool = True) -> tuple[str, float]:
    """Why the landing failed, where and when ('' and nan if it did not), and when [s].

    Two events end a landing as a failure, whichever comes first: the fuselage reaches the
    ground (a belly reference point at or below it), or a tube passes its material's
    failure strain (the end of its hinge's table: beyond it the hinge law holds the last
    moment, and its strain is an extrapolation, not a result). ``belly_ground`` False
    leaves the first out (a one-skid landing, with no ground under the other side).
    """
    time = history.time
    events: list[tuple[float, str]] = []
    struck = np.flatnonzero((history.belly_height <= 0.0).any(axis=1)) if belly_ground else np.zeros(0, dtype=int)
    if struck.size:
        i = int(struck[0])
        point = int(np.argmin(history.belly_height[i]))
        events.append((float(time[i]), f"the fuselage reaches the ground (belly point {point}) at t = {time[i]:.4f} s"))
    failure_strain = history.backbone_strain[:, -1]
    beyond = np.flatnonzero((history.strain >= failure_strain * (1.0 - 1e-12)).any(axis=1))
    if beyond.size:
        i = int(beyond[0])
        j = int(np.argmax(history.strain[i] / failure_strain))
        events.append((float(time[i]), (
            f"the {member_title(str(history.hinge_member[j]))} passes its failure strain {failure_strain[j]:.4g} "
            f"at arc length {history.hinge_arc_length[j]:.3f} m (strain {history.strain[i, j]:.4g}) at t = {time[i]:.4f} s")))
    edge_event = _edge_failure(history, failure_strain)
    if edge_event is not None:
        events.append(edge_event)
    if not events:
        return "", math.nan
    when, why = min(events)
    return why, when


def _edge_limit_ratios(edges: EdgeStrains, limit: FloatArray) -> FloatArray:
    """Each edge's strain over the limit [-] of the hinge on its side (``limit`` per hinge),
    the larger of its two sides (a side with no hinge beside it is not read)."""
    ratio = np.full(edges.member.size, -np.inf)
    for k in range(2):
        side = edges.hinges[:, k]
        known = (side >= 0) & np.isfinite(edges.side_strain[:, k])
        ratio[known] = np.maximum(ratio[known], edges.side_strain[known, k] / limit[side[known]])
    return ratio


def _edge_ratio(history: DropHistory, failure_strain: FloatArray,
                rows: npt.NDArray[np.bool_]) -> tuple[float, int, EdgeStrains]:
    """The largest edge strain over its side's failure strain on ``rows`` (−inf without
    edges), its edge's index (the first of equal ones) and the edge strains."""
    edges = edge_strains(history, rows)
    ratio = _edge_limit_ratios(edges, failure_strain)
    if ratio.size == 0:
        return -math.inf, -1, edges
    j = int(np.argmax(ratio))
    return float(ratio[j]), j, edges


def _edge_failure(history: DropHistory, failure_strain: FloatArray) -> tuple[float, str] | None:
    """(time, why) of the first element edge whose moment reaches its section's table end (its
    failure strain; edge strains stop there), or None. With the plastic zone under the moment
    gradient an element's edge can fail while its hinge's mean strain is still below the
    material's failure strain. Every sample counts (the unloading too, as for hinges); the
    first is found by bisection. Of edges that fail at the same sample, the first in
    :func:`edge_strains`' order (by member, then arc length) is named."""
    n = history.time.size
    if n == 0:
        return None
    ratio, j, edges = _edge_ratio(history, failure_strain, np.ones(n, dtype=bool))
    if not ratio >= 1.0 - 1e-12:
        return None
    low, high = 0, n  # the first k with the ratio at 1 over samples [0, k)
    while high - low > 1:
        mid = (low + high) // 2
        ratio, where, found = _edge_ratio(history, failure_strain, np.arange(n) < mid)
        if ratio >= 1.0 - 1e-12:
            high, j, edges = mid, where, found
        else:
            low = mid
    i = high - 1
    return (float(history.time[i]), f"the {member_title(str(edges.member[j]))} passes its failure strain at the "
                                     f"element edge at arc length {edges.arc_length[j]:.3f} m at t = {history.time[i]:.4f} s")


def _peak(strain: FloatArray) -> float:
    return float(strain.max()) if strain.size else -math.inf


def _larger(a: float, b: float) -> float:
    """The larger of two values, nan if either is (no unloading)."""
    return math.nan if math.isnan(a) or math.isnan(b) else max(a, b)


def _strain_distribution(history: DropHistory, edges: EdgeStrains, peak_strain: FloatArray,
                         member: str) -> tuple[FloatArray, FloatArray]:
    """(arc length [m], max-over-time strain [-]) along one half member, at its hinges and
    element edges, sorted by arc length. An edge at a step of section contributes both
    sides' strains, the lower side first: the distribution jumps where the section does.
    A member the model lacks (the half model's right side) takes its mirror's."""
    names = history.hinge_member.astype(str)
    if not (names == member).any() and member.endswith("_R"):
        member = member[:-1] + "L"
    hinge = names == member
    edge = edges.member.astype(str) == member
    sides = edges.side_strain[edge]
    two = np.isfinite(sides).all(axis=1) & ~np.isclose(sides[:, 0], sides[:, 1], rtol=1e-9, atol=0.0)
    s_edge = np.concatenate([edges.arc_length[edge], edges.arc_length[edge][two]])
    e_edge = np.concatenate([np.where(two, sides[:, 0], np.nanmax(sides, axis=1)), sides[two, 1]]) \
        if sides.size else np.zeros(0)
    rank = np.concatenate([np.zeros(edge.sum()), np.ones(two.sum())])  # below side, then above side
    s = np.concatenate([history.hinge_arc_length[hinge], s_edge])
    e = np.concatenate([peak_strain[hinge], e_edge])
    order = np.lexsort((np.concatenate([np.zeros(hinge.sum()), rank]), s))
    return s[order], e[order]


def _largest_strain(history: DropHistory, edges: EdgeStrains, peak_strain: FloatArray) -> tuple[float, str, float]:
    """The largest strain of every hinge and element edge [-], the half member that holds
    it and where along it [m] (a hinge and an edge of equal strain: the hinge)."""
    candidates = [(float(peak_strain[j]), str(history.hinge_member[j]), float(history.hinge_arc_length[j]))
                  for j in [int(np.argmax(peak_strain))]]
    if edges.strain.size:
        k = int(np.argmax(edges.strain))
        candidates.append((float(edges.strain[k]), str(edges.member[k]), float(edges.arc_length[k])))
    return max(candidates, key=lambda c: c[0])


def failure_headline(metrics: DropMetrics) -> str:
    """A failed landing in one line for tables and plots ("LANDING FAILED at t = 86.0 ms: the
    left rear cross member passes its failure strain …; values up to the failure"), or ""."""
    if not metrics.failed:
        return ""
    what = metrics.failure.split(" at t = ")[0]
    return f"LANDING FAILED at t = {metrics.failure_time * 1e3:.1f} ms: {what}; values up to the failure"


def compute_metrics(history: DropHistory, *, failure_deflection: float = math.nan,
                    belly_ground: bool = True) -> DropMetrics:
    """All drop metrics of a history, the registered ones (:func:`register_metric`) in
    ``derived``; ``failure_deflection`` δ_U [m] (from a pushover) gives MS; ``belly_ground``
    as :func:`landing_failure`.

    A failed landing's metrics are what happened up to its failure (``failure_time``): the
    maxima over the impact until then, no residual set (NaN); past it the record is a tube
    beyond its failure strain or a fuselage in the ground, not a result."""
    failure, failure_time = landing_failure(history, belly_ground=belly_ground)
    impact = history.phase == 0
    until = history.time <= failure_time if failure else np.ones(history.time.size, dtype=bool)
    impact &= until
    force = filtered_ground_force(history)
    peak_index = int(np.argmax(np.where(impact, force, -np.inf)))
    peak_force = float(force[peak_index])
    ground_load_factor = peak_force / history.weight
    deflection = corner_deflections(history)[impact]  # (n_impact, 4), CORNERS
    peak_deflection = deflection.max(axis=0)
    peak_strain = history.strain[impact].max(axis=0)
    edges = edge_strains(history, impact)
    average, variation = strain_statistics(history, peak_strain, edges)
    distributions = {member: _strain_distribution(history, edges, peak_strain, member)
                     for member in ("fwd_L", "fwd_R", "rear_L", "rear_R")}
    governing_side = {}
    for p in ("fwd", "rear"):
        left, right = distributions[f"{p}_L"], distributions[f"{p}_R"]
        governing_side[p] = right if _peak(right[1]) > _peak(left[1]) else left  # equal: the left
    max_strain, governing_member, max_strain_arc_length = _largest_strain(history, edges, peak_strain)
    # the unloaded gear's corner heights against touchdown (NaN without unloading)
    residual = history.corner_height[0] - history.settled_corner_height + (math.nan if failure else 0.0)
    # efficiency over the compression stroke: until the CG's lowest point
    stroke = history.cg_height[0] - history.cg_height
    bottom = int(np.argmax(np.where(impact, stroke, -np.inf)))
    work = float(np.trapezoid(force[: bottom + 1], stroke[: bottom + 1]))
    efficiency = work / (float(force[: bottom + 1].max()) * float(stroke[bottom])) if stroke[bottom] > 0 else math.nan
    energy_error = history_energy_error(history)
    max_deflection = float(peak_deflection.max())
    corner = dict(zip(CORNERS, peak_deflection.tolist()))
    set_ = dict(zip(CORNERS, residual.tolist()))
    metrics = DropMetrics(
        ground_load_factor=ground_load_factor,
        load_factor=ground_load_factor + history.lift_ratio,
        deflection_fwd=max(corner["fwd_left"], corner["fwd_right"]),
        deflection_rear=max(corner["rear_left"], corner["rear_right"]),
        **{f"deflection_{c}": corner[c] for c in CORNERS},
        # per side: the forward corner against the rear corner of the same side
        delta_deflection=float(np.abs(deflection[:, [0, 1]] - deflection[:, [2, 3]]).max()),
        clearance=float(history.belly_height[until].min()),
        residual_deflection_fwd=_larger(set_["fwd_left"], set_["fwd_right"]),
        residual_deflection_rear=_larger(set_["rear_left"], set_["rear_right"]),
        **{f"residual_deflection_{c}": set_[c] for c in CORNERS},
        strain_fwd=governing_side["fwd"][1],
        strain_rear=governing_side["rear"][1],
        strain_fwd_arc_length=governing_side["fwd"][0],
        strain_rear_arc_length=governing_side["rear"][0],
        strain_distributions=distributions,
        max_strain=max_strain,
        governing_member=governing_member,
        max_strain_arc_length=max_strain_arc_length,
        strain_average=average,
        strain_variation=variation,
        efficiency=efficiency,
        margin_of_safety=failure_deflection / max_deflection - 1.0 if math.isfinite(failure_deflection) else math.nan,
        energy_error=energy_error,
        peak_ground_force=peak_force,
        peak_penetration=float(history.penetration[impact].max()),
        max_damper_force=float(np.abs(history.damper_force[impact]).max()) if history.damper_force.size else 0.0,
        max_roll=float(np.abs(history.roll[until]).max()),
        max_pitch=float(np.abs(history.pitch[until]).max()),
        time_of_peak=float(history.time[peak_index]),
        failure=failure,
        failure_time=failure_time,
    )
    return _with_registered(history, metrics)


@dataclass(frozen=True, eq=False)
class _Snapshot:
    """What :func:`edge_strains` reads of a history, for one state of a model (a pushover's
    record, a member drop's step)."""

    moment: FloatArray
    phase: npt.NDArray[np.int8]
    hinge_member: npt.NDArray[np.str_]
    hinge_arc_length: FloatArray
    hinge_length: FloatArray
    section_step_member: npt.NDArray[np.str_]
    section_step_arc_length: FloatArray
    load_point_member: npt.NDArray[np.str_]
    load_point_arc_length: FloatArray
    backbone_moment: FloatArray
    backbone_strain: FloatArray
    edge_member: npt.NDArray[np.str_]
    edge_arc_length: FloatArray
    edge_backbone_moment: FloatArray
    edge_backbone_strain: FloatArray


class StrainReader:
    """The largest strain of a model's state, every hinge and every element edge, each edge
    read on its own section as in a drop (:func:`edge_strains`): what pushovers, member drops
    and ``stop_strain`` judge, so that a clamp or a load point is not under-read by the mean
    curvature of the element beside it.

    Parameters
    ----------
    hinge_member, hinge_arc_length, hinge_length : arrays, shape (n_hinges,)
    steps, loads : sequence of (member, arc length [m])
        Steps of section and point loads (connected member ends included).
    backbone_moment, backbone_strain : ndarray, shape (n_hinges, n_points)
        The hinges' backbones (as ``DropHistory``'s).
    edges : EdgeBackbones
        The edges' own sections.
    yield_strain, failure_strain : ndarray, shape (n_hinges,)
        Each hinge's material limits [-]; an edge takes its member's (the hinge beside it).
    """

    def __init__(self, *, hinge_member, hinge_arc_length, hinge_length, steps, loads, backbone_moment, backbone_strain,
                 edges, yield_strain, failure_strain) -> None:
        steps, loads = list(steps), list(loads)
        self._snapshot = dict(  # the phase is each call's (edges)
            hinge_member=np.asarray(hinge_member, dtype=str),
            hinge_arc_length=np.asarray(hinge_arc_length, dtype=float), hinge_length=np.asarray(hinge_length, dtype=float),
            section_step_member=np.array([m for m, _ in steps], dtype=str),
            section_step_arc_length=np.array([x for _, x in steps], dtype=float),
            load_point_member=np.array([m for m, _ in loads], dtype=str),
            load_point_arc_length=np.array([x for _, x in loads], dtype=float),
            backbone_moment=backbone_moment, backbone_strain=backbone_strain, edge_member=edges.member,
            edge_arc_length=edges.arc_length, edge_backbone_moment=edges.moment, edge_backbone_strain=edges.strain)
        self.yield_strain = np.asarray(yield_strain, dtype=float)
        self.failure_strain = np.asarray(failure_strain, dtype=float)

    def edges(self, moment: FloatArray) -> EdgeStrains:
        """The edge strains of states whose hinges carry ``moment`` [N·m] (magnitudes), shape
        (n_hinges,) for one state or (n, n_hinges) for the peak over n states."""
        moment = np.atleast_2d(np.asarray(moment, dtype=float))
        snapshot = dict(self._snapshot, phase=np.zeros(moment.shape[0], dtype=np.int8))
        return edge_strains(_Snapshot(moment=moment, **snapshot))

    def read(self, moment: FloatArray, hinge_strain: FloatArray) -> tuple[float, float, float]:
        """(largest strain [-], its ratio to the yield strain, to the failure strain) over the
        hinges (``hinge_strain``) and the edges."""
        hinge_strain = np.asarray(hinge_strain, dtype=float)
        largest = float(hinge_strain.max())
        to_yield = float((hinge_strain / self.yield_strain).max())
        to_failure = float((hinge_strain / self.failure_strain).max())
        edges = self.edges(moment)
        if edges.member.size:
            largest = max(largest, float(np.nanmax(edges.side_strain)))
            to_yield = max(to_yield, float(_edge_limit_ratios(edges, self.yield_strain).max()))
            to_failure = max(to_failure, float(_edge_limit_ratios(edges, self.failure_strain).max()))
        return largest, to_yield, to_failure
