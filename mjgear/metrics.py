"""Drop metrics (docs/design.md §5): DropHistory → DropMetrics. Pure functions, no MuJoCo.

Ground loads are filtered with the SAE J211-1 channel frequency class CFC 60
(4-pole phaseless Butterworth, −3 dB at 100 Hz) before peaks are taken, as in
crash-test practice for structural loads; the raw histories stay in the history.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.signal import filtfilt

from mjgear.history import DropHistory, ENERGY_TERMS

FloatArray = npt.NDArray[np.float64]

METRICS_VERSION = 6
"""Version of the metric definitions, part of an optimization archive's keys so that drops
archived under an older definition are not reused (2: max_strain and the strain
distributions include the strains recovered at element edges; 3: lines through
two hinges never cross a point load, free ends left out; 4: the energy balance takes each
force's work with the step's mean velocity and counts the welds' work on its own; 5: the
drop of issue #12; 6: the energy error relative to the largest input, and the landing's
failure: a design whose landing fails is infeasible)."""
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
        Largest drop of each member's fuselage attachment(s) during the impact [m].
    delta_deflection : float
        max_t |δ_fwd(t) − δ_rear(t)| [m].
    clearance : float
        Smallest height of the belly reference points above the ground [m].
    residual_deflection_fwd, residual_deflection_rear : float
        Attachment deflection relative to the skids once unloaded [m] (nan without unloading).
    strain_fwd, strain_rear : ndarray
        Max over time of the outer-fibre bending strain along the left half, centre to
        skid [-], at each hinge and at each element edge (recovered from the moment,
        :func:`edge_strains`), sorted by ``strain_fwd_arc_length`` /
        ``strain_rear_arc_length`` [m].
    max_strain : float
        Largest strain of all hinges and element edges [-] (in practice at an edge: a
        sleeve end, an attachment or the rear pin).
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
        material's failure strain. The other metrics of a failed landing are numbers
        past that point (a tube beyond its failure strain, a fuselage below the ground).
    failure_time : float
        When it failed [s] (nan if it did not).
    """

    ground_load_factor: float
    load_factor: float
    deflection_fwd: float
    deflection_rear: float
    delta_deflection: float
    clearance: float
    residual_deflection_fwd: float
    residual_deflection_rear: float
    strain_fwd: FloatArray = field(repr=False)
    strain_rear: FloatArray = field(repr=False)
    strain_fwd_arc_length: FloatArray = field(repr=False)
    strain_rear_arc_length: FloatArray = field(repr=False)
    max_strain: float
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
    failure: str = ""
    failure_time: float = math.nan

    SCALARS = (
        "ground_load_factor", "load_factor", "deflection_fwd", "deflection_rear", "delta_deflection", "clearance",
        "residual_deflection_fwd", "residual_deflection_rear", "max_strain", "strain_average", "strain_variation",
        "efficiency", "margin_of_safety", "energy_error", "peak_ground_force", "peak_penetration",
        "max_damper_force", "max_roll", "max_pitch", "time_of_peak",
    )

    def to_dict(self) -> dict[str, Any]:
        """Plain data (SI): scalars, and the strain distributions as lists."""
        data: dict[str, Any] = {"schema_version": 2}  # 2: failure, failure_time
        for name in self.SCALARS:
            value = float(getattr(self, name))
            data[name] = value if math.isfinite(value) else None
        for name in ("strain_fwd", "strain_rear", "strain_fwd_arc_length", "strain_rear_arc_length"):
            data[name] = [float(v) for v in getattr(self, name)]
        data["failure"] = self.failure
        data["failure_time"] = self.failure_time if math.isfinite(self.failure_time) else None
        return data

    @property
    def failed(self) -> bool:
        """Whether the landing failed (``failure``)."""
        return bool(self.failure)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> DropMetrics:
        """Inverse of :meth:`to_dict`; unknown keys are an error."""
        known = set(cls.SCALARS) | {"strain_fwd", "strain_rear", "strain_fwd_arc_length", "strain_rear_arc_length",
                                    "schema_version", "failure", "failure_time"}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown metric keys {unknown}; valid keys are {sorted(known)}.")
        values = {k: (math.nan if data[k] is None else float(data[k])) for k in cls.SCALARS}
        arrays = {k: np.array(data[k], dtype=float) for k in ("strain_fwd", "strain_rear", "strain_fwd_arc_length", "strain_rear_arc_length")}
        failure_time = data.get("failure_time")
        return cls(**values, **arrays, failure=str(data.get("failure", "")),
                   failure_time=math.nan if failure_time is None else float(failure_time))


def _member_mask(history: DropHistory, prefix: str) -> npt.NDArray[np.bool_]:
    return np.char.startswith(history.hinge_member.astype(str), prefix)


def filtered_ground_force(history: DropHistory) -> FloatArray:
    """CFC 60 filtered F_z [N]."""
    return cfc_filter(history.ground_force, float(history.time[1] - history.time[0]))


def deflections(history: DropHistory) -> tuple[FloatArray, FloatArray]:
    """δ_fwd(t) (mean of both forward attachments) and δ_rear(t): height lost since contact [m]."""
    drop = history.attachment_height[0] - history.attachment_height
    return 0.5 * (drop[:, 0] + drop[:, 1]), drop[:, 2]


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
        Outer-fibre strain that moment gives on either side of the edge (nan where there
        is no hinge) [-]. At a step of section (``history.section_step_*``) each side's
        backbone gives its own; elsewhere the section changes continuously (tapers) and
        both are the interpolation between the two hinges' backbone strains.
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
    each adjacent hinge's monotonic backbone. At a step of section
    (``history.section_step_*``) each side keeps its own and the larger (the weaker
    section) governs; elsewhere (tapers) the two are interpolated to the edge. This is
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
            for k, h in enumerate((below, above)):
                if h >= 0:  # beyond the table's last moment the section has failed: its last strain
                    strain[k] = float(np.interp(peak, backbone[h], history.backbone_strain[h]))
            if below >= 0 and above >= 0 and not _on(steps, name, float(edge[i])):
                # a continuous change (taper): the section at the edge lies between its neighbours'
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


def strain_statistics(history: DropHistory, peak_strain: FloatArray) -> tuple[float, float]:
    """(ε_AVE, f_Δε) of docs/design.md §5 from each hinge's max-over-time strain [-]."""
    lengths = history.hinge_length
    members = [_member_mask(history, p) for p in ("fwd_", "rear_")]
    total = sum(float(lengths[m].sum()) for m in members)
    average = sum(float(peak_strain[m] @ lengths[m]) for m in members) / total
    variance = sum(float(((peak_strain[m] - average) ** 2) @ lengths[m]) for m in members) / total
    return average, math.sqrt(variance)


MEMBER_TITLES = {"fwd": "forward cross member", "rear": "rear cross member", "skid": "skid"}
SIDE_TITLES = {"L": "left", "R": "right"}


def member_title(member: str) -> str:
    """What a model's member name means: ``fwd_L`` → "left forward cross member"."""
    kind, _, side = member.partition("_")
    title = MEMBER_TITLES.get(kind, kind)
    return f"{SIDE_TITLES[side]} {title}" if side in SIDE_TITLES else title


def landing_failure(history: DropHistory) -> tuple[str, float]:
    """Why the landing failed, where and when ('' and nan if it did not), and when [s].

    Two events end a landing as a failure, whichever comes first: the fuselage reaches the
    ground (a belly reference point at or below it), or a tube passes its material's
    failure strain (the end of its hinge's table: beyond it the hinge law holds the last
    moment, and its strain is an extrapolation, not a result).
    """
    time = history.time
    events: list[tuple[float, str]] = []
    struck = np.flatnonzero((history.belly_height <= 0.0).any(axis=1))
    if struck.size:
        i = int(struck[0])
        point = int(np.argmin(history.belly_height[i]))
        events.append((float(time[i]), f"the fuselage reaches the ground (belly point {point}) at t = {time[i]:.4f} s"))
    failure_strain = history.backbone_strain[:, -1]
    beyond = np.flatnonzero((history.strain > failure_strain).any(axis=1))
    if beyond.size:
        i = int(beyond[0])
        j = int(np.argmax(history.strain[i] / failure_strain))
        events.append((float(time[i]), (
            f"the {member_title(str(history.hinge_member[j]))} passes its failure strain {failure_strain[j]:.4g} "
            f"at arc length {history.hinge_arc_length[j]:.3f} m (strain {history.strain[i, j]:.4g}) at t = {time[i]:.4f} s")))
    if not events:
        return "", math.nan
    when, why = min(events)
    return why, when


def compute_metrics(history: DropHistory, *, failure_deflection: float = math.nan) -> DropMetrics:
    """All drop metrics of a history; ``failure_deflection`` δ_U [m] (from a pushover) gives MS."""
    impact = history.phase == 0
    force = filtered_ground_force(history)
    peak_index = int(np.argmax(np.where(impact, force, -np.inf)))
    peak_force = float(force[peak_index])
    ground_load_factor = peak_force / history.weight
    d_fwd, d_rear = deflections(history)
    peak_strain = history.strain[impact].max(axis=0)
    average, variation = strain_statistics(history, peak_strain)
    edges = edge_strains(history, impact)
    distribution = {}
    for p in ("fwd", "rear"):
        hinge = _member_mask(history, f"{p}_L")
        edge = np.char.startswith(edges.member.astype(str), f"{p}_L")
        # an edge contributes each side's strain (two points at a step of section, the
        # lower side first): the distribution then jumps where the section does
        sides = edges.side_strain[edge]
        two = np.isfinite(sides).all(axis=1) & ~np.isclose(sides[:, 0], sides[:, 1], rtol=1e-9, atol=0.0)
        s_edge = np.concatenate([edges.arc_length[edge], edges.arc_length[edge][two]])
        e_edge = np.concatenate([np.where(two, sides[:, 0], np.nanmax(sides, axis=1)), sides[two, 1]])
        rank = np.concatenate([np.zeros(edge.sum()), np.ones(two.sum())])  # below side, then above side
        s = np.concatenate([history.hinge_arc_length[hinge], s_edge])
        e = np.concatenate([peak_strain[hinge], e_edge])
        order = np.lexsort((np.concatenate([np.zeros(hinge.sum()), rank]), s))
        distribution[p] = (s[order], e[order])
    max_strain = max(float(peak_strain.max()), float(edges.strain.max()) if edges.strain.size else 0.0)
    # the unloaded gear's attachment heights above the skids (NaN without unloading)
    settled = history.attachment_above_skid[0] - history.settled_attachment_above_skid
    residual_fwd, residual_rear = float(0.5 * (settled[0] + settled[1])), float(settled[2])
    # efficiency over the compression stroke: until the CG's lowest point
    stroke = history.cg_height[0] - history.cg_height
    bottom = int(np.argmax(np.where(impact, stroke, -np.inf)))
    work = float(np.trapezoid(force[: bottom + 1], stroke[: bottom + 1]))
    efficiency = work / (float(force[: bottom + 1].max()) * float(stroke[bottom])) if stroke[bottom] > 0 else math.nan
    e = history.energy
    out = sum(e[name] for name in ENERGY_TERMS)
    energy_error = float(np.max(np.abs(e["input"] - out)) / max(float(np.max(e["input"])), 1e-12))
    max_deflection = max(float(d_fwd[impact].max()), float(d_rear[impact].max()))
    failure, failure_time = landing_failure(history)
    return DropMetrics(
        ground_load_factor=ground_load_factor,
        load_factor=ground_load_factor + history.lift_ratio,
        deflection_fwd=float(d_fwd[impact].max()),
        deflection_rear=float(d_rear[impact].max()),
        delta_deflection=float(np.abs(d_fwd - d_rear)[impact].max()),
        clearance=float(history.belly_height.min()),
        residual_deflection_fwd=residual_fwd,
        residual_deflection_rear=residual_rear,
        strain_fwd=distribution["fwd"][1],
        strain_rear=distribution["rear"][1],
        strain_fwd_arc_length=distribution["fwd"][0],
        strain_rear_arc_length=distribution["rear"][0],
        max_strain=max_strain,
        strain_average=average,
        strain_variation=variation,
        efficiency=efficiency,
        margin_of_safety=failure_deflection / max_deflection - 1.0 if math.isfinite(failure_deflection) else math.nan,
        energy_error=energy_error,
        peak_ground_force=peak_force,
        peak_penetration=float(history.penetration[impact].max()),
        max_damper_force=float(np.abs(history.damper_force[impact]).max()) if history.damper_force.size else 0.0,
        max_roll=float(np.abs(history.roll).max()),
        max_pitch=float(np.abs(history.pitch).max()),
        time_of_peak=float(history.time[peak_index]),
        failure=failure,
        failure_time=failure_time,
    )
