"""The sections at the element edges of a model and their moment–strain backbones.

A strain recovered from a moment at an element edge (:func:`mjgear.simulation.metrics.edge_strains`)
must be read on the section *at that edge*: on a taper the edge's section lies between its
neighbouring hinges', and on the 7075 plateau the strain is so steep in the moment
(d ln ε / d ln M of 10–16) that interpolating the neighbours' strains at one moment reads
the thinner neighbour's plateau (an edge whose own section gives 9,748 µε read 21,515 µε,
the mean of 7,231 and 35,800). At a member end the end's own section, not the nearest
hinge's. At a step of section (a sleeve end) each side has its own.

This module is pure physics: no MuJoCo, no files.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from collections.abc import Mapping

import numpy as np
import numpy.typing as npt

from mjgear.gear.geometry import MemberDiscretization
from mjgear.structure.section import TubeSection, moment_curvature

FloatArray = npt.NDArray[np.float64]

SIDE_OFFSET = 1.0e-9
"""How far either side of an edge its two sections are taken [m] (a sleeve end is a step:
the sleeve counts on its own side only)."""


@dataclass(frozen=True, eq=False)
class EdgeBackbones:
    """Straight-tube moment–strain backbones of both sides of every element edge of the
    cross members (ends included), for strains recovered from moments.

    Attributes
    ----------
    member : ndarray of str, shape (n_edges,)
    arc_length : ndarray, shape (n_edges,)
        Edge position along its member [m].
    moment : ndarray, shape (n_edges, 2, n_points)
        Bending moment of the section just below (0) and just above (1) the edge in arc
        length, on a uniform curvature grid up to the failure strain [N·m]; NaN beyond a
        member end.
    strain : ndarray, shape (n_edges, 2, n_points)
        The outer-fibre strain at those moments [-] (material strain: a bend's elastic
        ovalization flexibility is not in it, as in the hinges' own backbones).
    outer_radius : ndarray, shape (n_edges, 2)
        Outer fibre distance of those sections [m] (curvature = strain / outer radius);
        NaN beyond a member end.
    """

    member: npt.NDArray[np.str_] = field(repr=False)
    arc_length: FloatArray = field(repr=False)
    moment: FloatArray = field(repr=False)
    strain: FloatArray = field(repr=False)
    outer_radius: FloatArray = field(default=None, repr=False)

    @classmethod
    def empty(cls) -> EdgeBackbones:
        """No edges (a history that predates edge backbones reads its hinges' instead)."""
        return cls(np.zeros(0, dtype=str), np.zeros(0), np.zeros((0, 2, 2)), np.zeros((0, 2, 2)), np.zeros((0, 2)))

    def curves(self, member: str, arc_length: float) -> tuple | None:
        """((moment [N·m], curvature [1/m]) below, the same above) of the edge of ``member``
        at ``arc_length`` [m] (within 1e-9 m), None on a side beyond the member's end; None
        if there is no such edge."""
        hits = np.flatnonzero((self.member == member) & (np.abs(self.arc_length - arc_length) <= 1e-9))
        if hits.size == 0:
            return None
        k = int(hits[0])
        return tuple(None if not np.isfinite(self.outer_radius[k, side])
                     else (self.moment[k, side], self.strain[k, side] / self.outer_radius[k, side]) for side in (0, 1))


def steps_and_loads(discretizations: Mapping[str, MemberDiscretization]) -> tuple[list, list]:
    """(steps of section, point loads) of a model's members as (member, arc length [m]), each at
    the element edge that stands for it (hard points closer than MIN_EDGE_GAP share one). Cross
    members and member rigs are connected at both ends (a centre joint or pin, a saddle, a
    support, a drive or a ground shoe); the skids' ends are free. What
    :func:`mjgear.simulation.metrics.edge_strains` reads as ``section_step_*`` and ``load_point_*``."""
    steps, loads = [], []
    for name, disc in discretizations.items():
        steps += [(name, disc.edge_at(x)) for x in disc.member.section_steps]
        ends = [] if name.startswith("skid") else [0.0, disc.member.length]
        loads += [(name, disc.edge_at(x)) for x in ends + disc.member.inner_features]
    return steps, loads


def edge_backbones(discretizations: Mapping[str, MemberDiscretization], *, method: str, n_points: int,
                   cache: dict | None = None) -> EdgeBackbones:
    """:class:`EdgeBackbones` of every discretized member but the skids (their ends are
    free and their strains are not the gear's limits).

    ``cache`` maps (section, material) to a curve, shared between calls (sections repeat
    between edges of an untapered member and between the two sides of an edge).
    """
    cache = {} if cache is None else cache
    members, positions, moments, strains, radii = [], [], [], [], []
    for name, disc in discretizations.items():
        if name.startswith("skid"):
            continue
        member = disc.member
        length = member.length
        # the edge that stands for each step of section, and the step itself (a load within
        # MIN_EDGE_GAP may have taken the edge's place)
        steps = {disc.edge_at(x): x for x in member.section_steps}
        for s in disc.element_edges:
            rows_m, rows_e, rows_r = [], [], []
            step = steps.get(float(s))  # two sections only at a step, taken either side of the step itself
            for side, inside in ((-SIDE_OFFSET, s > 0.0), (SIDE_OFFSET, s < length)):
                if not inside:
                    rows_m.append(None)
                    rows_e.append(None)
                    rows_r.append(np.nan)
                    continue
                section = member.section_at(float(s) if step is None else min(max(step + side, 0.0), length))
                curve = _curve(section, member.material, method, n_points, cache)
                rows_m.append(curve.moment)
                rows_e.append(curve.curvature * curve.outer_radius)
                rows_r.append(curve.outer_radius)
            template = next(r for r in rows_m if r is not None)
            moments.append([np.full_like(template, np.nan) if r is None else r for r in rows_m])
            strains.append([np.full_like(template, np.nan) if r is None else r for r in rows_e])
            radii.append(rows_r)
            members.append(name)
            positions.append(float(s))
    if not members:
        return EdgeBackbones.empty()
    return EdgeBackbones(
        member=np.array(members, dtype=str),
        arc_length=np.array(positions, dtype=float),
        moment=np.array(moments, dtype=float),
        strain=np.array(strains, dtype=float),
        outer_radius=np.array(radii, dtype=float),
    )


def _curve(section: TubeSection, material, method: str, n_points: int, cache: dict):
    key = (section, material, method, n_points)
    if key not in cache:
        cache[key] = moment_curvature(section, material, method, n_points=n_points)
    return cache[key]
