"""Synthetic drop histories for the metrics tests (no simulation).

:func:`synthetic_history`: a whole gear at rest on the recording grid of
:mod:`mjgear.simulation.runner` (an impact phase of 0.1 s, an unloading phase to 0.22 s), whose
fields the tests replace by profiles with known metrics. :func:`one_member_history`: one
member with hinges at element midpoints and a moment field M(s)·a(t), for the strains
recovered at element edges.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from mjgear.structure.hinge import HingeLaw
from mjgear.structure.section import TubeSection, moment_curvature
from mjgear.simulation.history import DropHistory, ENERGY_TERMS, RECORD_INTERVAL
from mjgear.units import STANDARD_GRAVITY

DT = RECORD_INTERVAL  # [s]
N_IMPACT = 501  # samples 0 … 500: t = 0 … 0.1 s
N_SAMPLES = 1101  # unloading t = 0.1002 … 0.22 s; t_end − RESIDUAL_WINDOW falls on a sample
T_IMPACT_END = (N_IMPACT - 1) * DT
MASS = 2700.0  # [kg]
WEIGHT = MASS * STANDARD_GRAVITY  # [N]
LIFT_RATIO = 2.0 / 3.0
CG_HEIGHT = 1.2  # [m]
ATTACHMENT_HEIGHT = np.array([0.90, 0.92, 0.85])  # fwd-left, fwd-right, rear at touchdown [m]
ATTACHMENT_ABOVE_SKID = np.array([0.55, 0.56, 0.50])  # [m]
CORNER_HEIGHT = np.array([0.55, 0.56, 0.50, 0.51])  # fwd-left, fwd-right, rear-left, rear-right (CORNERS) [m]
BELLY_HEIGHT = np.array([0.40, 0.38, 0.45, 0.42])  # [m]
# (member, lengths [m]): unequal lengths within and between members, and skids, which the
# strain statistics leave out
HINGES = (
    ("fwd_L", (0.10, 0.30)),
    ("fwd_R", (0.10, 0.30)),
    ("rear_L", (0.25, 0.15)),
    ("rear_R", (0.25, 0.15)),
    ("skid_L", (0.50, 0.50)),
    ("skid_R", (0.50, 0.50)),
)
EDGES = np.array([0.0, 0.2, 0.3, 0.35, 0.4, 0.45, 0.6, 1.0])  # [m], as tests/test_metrics.py
STEP = 0.35  # a sleeve ends here [m]
BARE = TubeSection(0.0762, 0.0635)
SLEEVED = BARE.with_sleeve(0.003)


def _time() -> np.ndarray:
    return np.arange(N_SAMPLES) * DT


def _knots(knots: dict[float, float | tuple[float, ...]]) -> np.ndarray:
    """Piecewise-linear profile through ``{time [s]: value(s)}`` on the sample grid,
    shape (N_SAMPLES,) or (N_SAMPLES, n_values)."""
    t = np.array(list(knots), dtype=float)
    v = np.array(list(knots.values()), dtype=float).reshape(t.size, -1)
    out = np.column_stack([np.interp(_time(), t, v[:, j]) for j in range(v.shape[1])])
    return out[:, 0] if out.shape[1] == 1 else out


def synthetic_history(**fields: Any) -> DropHistory:
    """A complete :class:`~mjgear.simulation.history.DropHistory` with every array of its documented
    shape: a gear at rest (constant heights, no force, no strain) unless ``fields`` give
    other histories.

    Parameters
    ----------
    **fields
        :class:`DropHistory` fields that replace the defaults (``energy`` may give only
        some terms: the others stay at their default share of the input).

    Returns
    -------
    DropHistory
        ``N_SAMPLES`` samples every ``RECORD_INTERVAL``, phase 0 (impact) for the first
        ``N_IMPACT``; hinges as in ``HINGES``, two dampers, four belly points.
    """
    time = _time()
    n = time.size
    members = [name for name, lengths in HINGES for _ in lengths]
    lengths = np.array([x for _, ls in HINGES for x in ls])
    arc_length = np.concatenate([np.cumsum(ls) - 0.5 * np.array(ls) for _, ls in HINGES])
    n_hinges = lengths.size
    e_input = np.full(n, 0.5 * MASS * 2.0**2)  # ½ m v0², v0 = 2 m/s [J]
    energy = {"input": e_input}
    # balanced: every term carries a share (shares sum to 1), so none can be left out unseen
    shares = np.arange(1, len(ENERGY_TERMS) + 1, dtype=float)
    energy.update({name: e_input * share / shares.sum() for name, share in zip(ENERGY_TERMS, shares)})
    energy.update(fields.pop("energy", {}))
    history = DropHistory(
        time=time,
        phase=(np.arange(n) >= N_IMPACT).astype(np.int8),
        ground_force=np.zeros(n),
        ground_force_left=np.zeros(n),
        ground_force_right=np.zeros(n),
        cg_height=np.full(n, CG_HEIGHT),
        cg_velocity=np.zeros(n),
        pitch=np.zeros(n),
        roll=np.zeros(n),
        attachment_height=np.tile(ATTACHMENT_HEIGHT, (n, 1)),
        attachment_above_skid=np.tile(ATTACHMENT_ABOVE_SKID, (n, 1)),
        corner_height=np.tile(CORNER_HEIGHT, (n, 1)),
        belly_height=np.tile(BELLY_HEIGHT, (n, 1)),
        damper_force=np.zeros((n, 2)),
        damper_velocity=np.zeros((n, 2)),
        lift=np.full(n, LIFT_RATIO * WEIGHT),
        strain=np.zeros((n, n_hinges)),
        moment=np.zeros((n, n_hinges)),
        penetration=np.zeros(n),
        momentum=np.zeros(n),
        qpos=np.zeros((n, 7)),
        energy=energy,
        hinge_member=np.array(members),
        hinge_arc_length=arc_length,
        hinge_length=lengths,
        section_step_member=np.array([], dtype=str),
        section_step_arc_length=np.array([], dtype=float),
        load_point_member=np.array([], dtype=str),
        load_point_arc_length=np.array([], dtype=float),
        # a linear backbone, 0–2 % strain up to 2 kN·m (no moment here: edge strains are 0)
        backbone_moment=np.tile(np.linspace(0.0, 2.0e3, 5), (n_hinges, 1)),
        backbone_strain=np.tile(np.linspace(0.0, 0.02, 5), (n_hinges, 1)),
        settled_corner_height=CORNER_HEIGHT.copy(),
        weight=WEIGHT,
        total_mass=MASS + 60.0,
        lift_ratio=LIFT_RATIO,
        sink_speed=2.0,
        n_steps=n,
        timestep=DT,
    )
    return dataclasses.replace(history, **fields)


def one_member_history(al7075, field, *, edges=EDGES, loads=(0.0, 1.0), steps=(), sections=None, amplitudes=(1.0,),
            unloading=(), permutation=None, name="fwd_L") -> tuple[DropHistory, HingeLaw, np.ndarray]:
    """A one-member history: hinges at the element midpoints, moment M(s)·a(t) with ``a``
    the impact's ``amplitudes`` then the unloading's, hinge strain on the hinge's own
    backbone. ``sections(s)`` gives each hinge's section (default: sleeved below STEP);
    ``permutation`` stores the hinges out of order (stored hinge k is the one at position
    permutation[k]). Returns the history, the law (hinges by position) and the positions."""
    edges = np.asarray(edges, dtype=float)
    s = 0.5 * (edges[:-1] + edges[1:])
    lengths = np.diff(edges)
    sections = sections or (lambda x: SLEEVED if x < STEP else BARE)
    law = HingeLaw.from_curves([moment_curvature(sections(x), al7075) for x in s], lengths)
    amplitude = np.concatenate([amplitudes, unloading])
    moment = np.outer(amplitude, field(s))
    backbone = np.maximum.accumulate(law.moment_table, axis=1)
    table = law.backbone_outer_strain()
    strain = np.column_stack([np.interp(moment[:, j], backbone[j], table[j]) for j in range(s.size)])
    p = np.arange(s.size) if permutation is None else np.asarray(permutation)
    n_t, n_h = moment.shape
    zeros = np.zeros(n_t)
    phase = (np.arange(n_t) >= len(amplitudes)).astype(np.int8)
    history = DropHistory(
        time=np.arange(n_t) * DT, phase=phase, ground_force=zeros, ground_force_left=zeros,
        ground_force_right=zeros, cg_height=zeros, cg_velocity=zeros, pitch=zeros, roll=zeros,
        attachment_height=np.zeros((n_t, 3)), attachment_above_skid=np.zeros((n_t, 3)), corner_height=np.zeros((n_t, 4)),
        belly_height=np.ones((n_t, 4)),  # no fuselage: its belly well above the ground
        damper_force=np.zeros((n_t, 0)), damper_velocity=np.zeros((n_t, 0)), lift=zeros, strain=strain[:, p],
        moment=moment[:, p], penetration=zeros, momentum=zeros, qpos=np.zeros((n_t, 1)),
        energy={"input": np.ones(n_t), **{k: np.full(n_t, 1.0 / len(ENERGY_TERMS)) for k in ENERGY_TERMS}},
        hinge_member=np.array([name] * n_h), hinge_arc_length=s[p], hinge_length=lengths[p],
        section_step_member=np.array([name] * len(steps)), section_step_arc_length=np.array(steps, dtype=float),
        load_point_member=np.array([name] * len(loads)), load_point_arc_length=np.array(loads, dtype=float),
        backbone_moment=law.moment_table[p], backbone_strain=table[p],
        weight=WEIGHT, total_mass=MASS, lift_ratio=LIFT_RATIO, sink_speed=2.0, n_steps=n_t, timestep=DT,
    )
    return history, law, s
