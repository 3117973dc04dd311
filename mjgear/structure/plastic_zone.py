"""The plastic zone inside an element: the moment gradient and Simpson's rule.

A hinge lumps its element's rotation θ = ∫ κ ds. Taking the curvature at the element's
midpoint alone (θ = l κ(M_mid)) is exact while the element is elastic and its section
uniform, but where it yields it misses the plastic zone at the element's stronger-loaded
end: on the 7075 plateau κ is so convex in M that the mean curvature of an element whose
moment falls by 10 % along it is several times the midpoint's. The lumped model then
yields late where the moment peaks (a clamp, an attachment, a taper knot that is the
weakest section for its moment), carries too much moment there, and the strain read
from that moment is high: at a clamp +2.2 / +5.1 % at 1.4 / 2.7 % strain with 0.12 m
elements, +4.5 / +10.8 % with 0.24 m; at task 4's taper knot +28 %.

Here the element's *plastic* rotation is integrated with Simpson's rule over its two end
sections and its midpoint, under a moment linear along the element:

    α(M, r) = l/6 [κ_p,a(M (1 − r)) + 4 κ_p,m(M) + κ_p,b(M (1 + r))],

with κ_p = κ − M/EI the plastic curvature of each section (its own fibre backbone, the
element edges' sections of :mod:`mjgear.gear.edge_sections`) and r the moment's relative
change from the midpoint to the element's end b (the higher arc length). The elastic
rotation stays M/k_e (the joint's stiffness), so nothing changes while the element is
elastic. r is the element's moment gradient, read from the previous step's hinge
moments (:func:`gradient_stencil`): the central difference of the two neighbouring
hinges, one-sided next to a point load or a member end (where the moment has a kink).
The law's tables are α on each hinge's uniform rotation grid for GRADIENT_NODES values of
r in [−1, 1] (:func:`simpson_plastic_tables`); the hinge kernel interpolates in θ* and r
(:mod:`mjgear.kernels.callback`).

This module is pure physics: no MuJoCo, no files.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

GRADIENT_NODES = 41
"""Values of the relative moment gradient r tabulated on [−1, 1] (r = 0 included), uniform in
u = asinh(r / GRADIENT_SCALE) / asinh(1 / GRADIENT_SCALE) (:func:`gradient_nodes`)."""
GRADIENT_SCALE = 0.2
"""The nodes are dense within about this |r| of 0: there α at a fixed rotation changes
fastest with r (on the plateau a gradient of a few % moves the element's moment by as
much). Uniform nodes 0.05 apart read the clamp element's α 4 % high at r = −0.018."""


def gradient_nodes(n_nodes: int | None = None) -> FloatArray:
    """The tabulated values of r [-] (an odd number of them: r = 0 is the middle one)."""
    n = GRADIENT_NODES if n_nodes is None else n_nodes
    if n < 3 or n % 2 == 0:
        raise ValueError(f"n_nodes must be odd and at least 3 (r = 0 is the middle node); got {n}.")
    u = np.linspace(-1.0, 1.0, n)
    nodes = GRADIENT_SCALE * np.sinh(u * np.arcsinh(1.0 / GRADIENT_SCALE))
    nodes[[0, -1]] = (-1.0, 1.0)
    nodes[u.size // 2] = 0.0
    return nodes


def gradient_mapping() -> FloatArray:
    """(1 / r₀, 1 / asinh(1 / r₀)) with r₀ = GRADIENT_SCALE: what the compiled hinge kernel
    needs for :func:`gradient_coordinate`."""
    return np.array([1.0 / GRADIENT_SCALE, 1.0 / np.arcsinh(1.0 / GRADIENT_SCALE)])


def gradient_coordinate(r):
    """The table coordinate u in [−1, 1] of a gradient r (the inverse of :func:`gradient_nodes`)."""
    return np.arcsinh(np.asarray(r) / GRADIENT_SCALE) / np.arcsinh(1.0 / GRADIENT_SCALE)

PLASTIC_ZONE_RULES = ("gradient", "midpoint")
"""``ModelSettings.plastic_zone``: the element's plastic rotation under its moment gradient
over its end and midpoint sections (default), or its midpoint section's alone (the lumping
before; kept for comparison)."""


def section_plastic_curvature(moment: FloatArray, curvature: FloatArray):
    """(moments [N·m], plastic curvatures κ − M/EI [1/m]) of a monotonic backbone sampled
    from zero (EI from its first segment); non-negative and non-decreasing."""
    moment = np.asarray(moment, dtype=float)
    curvature = np.asarray(curvature, dtype=float)
    stiffness = moment[1] / curvature[1]
    plastic = np.maximum.accumulate(np.maximum(curvature - moment / stiffness, 0.0))
    return moment, plastic


def _mean_plastic_curvature(moment_a: FloatArray, moment_b: FloatArray, curve_moment: FloatArray,
                            plastic: FloatArray, integral: FloatArray, point_rows: npt.NDArray[np.bool_]) -> FloatArray:
    """Mean plastic curvature over moment ranges [m_a, m_b] (rows of samples) varying linearly
    along a piece of uniform section: (K(m_b) − K(m_a)) / (m_b − m_a) with K = ∫ κ_p dm, exact
    for the piecewise-linear backbone; κ_p at the mean on ``point_rows`` (no gradient) and where
    a range is (nearly) a point."""
    span = moment_b - moment_a
    wide = np.abs(span) > 1e-9 * np.maximum(np.abs(moment_b), 1.0)
    mean = (np.interp(moment_b, curve_moment, integral) - np.interp(moment_a, curve_moment, integral)) / np.where(wide, span, 1.0)
    narrow = ~wide
    narrow[point_rows] = True
    if narrow.any():
        mean[narrow] = np.interp(0.5 * (moment_a[narrow] + moment_b[narrow]), curve_moment, plastic)
    return mean


MOMENT_STRIDE = 2
"""Every MOMENT_STRIDE-th sample of the midpoint's backbone is where α(M, r) is computed
before it is read onto the rotation grid (half the table's cost; on the plateau the
samples are dense either way)."""

SUB_INTERVALS = ((-1.0, -2.0 / 3.0), (-2.0 / 3.0, 2.0 / 3.0), (2.0 / 3.0, 1.0))
"""The element's three pieces in x = (s − s_mid) / (l/2), one per section (lower end,
midpoint, higher end): Simpson's weights 1/6, 4/6, 1/6."""


def plastic_zone_tables(
    rotation_step: FloatArray,
    n_points: int,
    lengths: FloatArray,
    bending_stiffness: FloatArray,
    mid: Sequence[tuple[FloatArray, FloatArray]],
    ends: Sequence[tuple[tuple[FloatArray, FloatArray], tuple[FloatArray, FloatArray]]],
    n_nodes: int | None = None,
) -> FloatArray:
    """Plastic rotation tables α(θ*, r) [rad], shape (n_hinges, n_nodes, n_points).

    The element's plastic rotation under a moment M (1 + r x) along it (x from −1 at its
    lower end to +1 at its higher end): each of its three pieces (SUB_INTERVALS) takes one
    section (lower end, midpoint, higher end) and integrates that section's plastic
    curvature exactly over the piece's moment range. Exact for a uniform section under a
    linear moment; for a taper, the section is Simpson's three-point one.

    Parameters
    ----------
    rotation_step : ndarray, shape (n_hinges,)
        Each hinge's uniform grid θ_j = j Δθ [rad] (its midpoint backbone's).
    n_points : int
        Grid samples.
    lengths, bending_stiffness : ndarray, shape (n_hinges,)
        Element length l [m] and the joint's elastic stiffness k_e [N·m/rad].
    mid : sequence of (moment, plastic curvature)
        The midpoint section's backbone (:func:`section_plastic_curvature`).
    ends : sequence of ((moment, plastic curvature), (moment, plastic curvature))
        The sections at the element's lower and higher arc-length ends.
    n_nodes : int
        Values of r, uniform on [−1, 1].

    Beyond the moment at which a section reaches its failure curvature the element's
    moment stays there and α grows one-for-one with θ* (as the midpoint law does beyond
    failure).
    """
    n_hinges = len(mid)
    n_nodes = GRADIENT_NODES if n_nodes is None else n_nodes
    nodes = gradient_nodes(n_nodes)
    tables = np.empty((n_hinges, n_nodes, n_points))
    grid_index = np.arange(n_points, dtype=float)
    done: dict[tuple, int] = {}  # elements of one section and length repeat along a member
    for i in range(n_hinges):
        sections = (ends[i][0], mid[i], ends[i][1])
        key = (float(lengths[i]), float(bending_stiffness[i]), float(rotation_step[i]),
               *(float(v) for m, p in sections for v in (m[-1], p[-1], m[m.size // 2], p[p.size // 2])))
        if key in done:
            tables[i] = tables[done[key]]
            continue
        done[key] = i
        tables[i] = _element_table(nodes, grid_index * rotation_step[i], float(lengths[i]), float(bending_stiffness[i]),
                                   sections)
    return tables


def _element_table(nodes: FloatArray, theta: FloatArray, length: float, stiffness: float, sections) -> FloatArray:
    """α(θ, r) of one element on the grid ``theta`` for every r in ``nodes`` (vectorized over r)."""
    integrals = [np.concatenate([[0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(m))]) for m, p in sections]
    ultimate = _quadratic(np.array([sec[0][-1] for sec in sections]))  # M_u(x) through the three sections
    m_mid = sections[1][0]
    fraction = m_mid[::MOMENT_STRIDE] / m_mid[-1]  # the midpoint's samples: dense where the plateau is
    if fraction[-1] != 1.0:
        fraction = np.append(fraction, 1.0)
    r = nodes[:, None]
    point_rows = nodes == 0.0
    # the largest element moment M at which no point's moment passes its section's last
    m_end = np.min([ultimate(x) / np.maximum(1.0 + r * x, 1e-12) for x in (-1.0, -2.0 / 3.0, 0.0, 2.0 / 3.0, 1.0)],
                   axis=0)
    moment = fraction[None, :] * m_end
    alpha = np.zeros_like(moment)
    for (m_curve, p_curve), integral, (x0, x1) in zip(sections, integrals, SUB_INTERVALS):
        # the piece's section read at the moment scaled by the local strength:
        # κ_p(M(x); x) ≈ κ_p,X(M(x) M_u,X / M_u(x)), linear in x over the piece
        low = moment * (1.0 + r * x0) * (m_curve[-1] / ultimate(x0))
        high = moment * (1.0 + r * x1) * (m_curve[-1] / ultimate(x1))
        alpha += 0.5 * length * (x1 - x0) * _mean_plastic_curvature(low, high, m_curve, p_curve, integral, point_rows)
    alpha = np.maximum.accumulate(alpha, axis=1)
    rotation = moment / stiffness + alpha
    # every row's α(θ) at once: rows offset along one increasing axis
    offset = 2.0 * max(float(rotation.max()), float(theta[-1])) * np.arange(nodes.size)[:, None]
    table = np.interp((theta[None, :] + offset).ravel(), (rotation + offset).ravel(),
                      alpha.ravel()).reshape(nodes.size, theta.size)
    beyond = theta[None, :] > rotation[:, -1:]
    table = np.where(beyond, theta[None, :] - m_end / stiffness, table)
    return np.maximum.accumulate(np.maximum(table, 0.0), axis=1)


def _quadratic(values: FloatArray):
    """x ↦ the quadratic through (−1, v₀), (0, v₁), (1, v₂)."""
    a, b, c = (float(v) for v in values)
    return lambda x: b + 0.5 * (c - a) * x + 0.5 * (a - 2.0 * b + c) * x * x


def gradient_stencil(member: Sequence[str], arc_length: FloatArray, lengths: FloatArray,
                     kinks: set[tuple[str, float]]) -> tuple[npt.NDArray[np.intp], FloatArray]:
    """Which hinge moments give each element's relative moment gradient r, and the scale.

    Hinges are in member and arc-length order (as in :class:`mjgear.model.mjcf.HingeTable`). For
    hinge i with neighbours i − 1 and i + 1 on its member: (a, b) = (i − 1, i + 1), or
    (i, i + 1) when the element's lower edge is a kink (a point load or a member end:
    ``kinks``, as (member, edge arc length) rounded to 1e-9 m), (i − 1, i) when its higher
    edge is; none (−1, −1) when both are or the member has one hinge. The kernel takes
    r = scale (|M_b| − |M_a|) / |M_i| with scale = (l_i / 2) / (s_b − s_a), clipped to [−1, 1].

    Returns
    -------
    pairs : ndarray of int, shape (n_hinges, 2)
    scale : ndarray, shape (n_hinges,)
    """
    names = np.asarray(member, dtype=str)
    s = np.asarray(arc_length, dtype=float)
    lengths = np.asarray(lengths, dtype=float)
    n = names.size
    pairs = np.full((n, 2), -1, dtype=np.intp)
    scale = np.zeros(n)
    for i in range(n):
        lower = (str(names[i]), round(float(s[i] - 0.5 * lengths[i]), 9))
        higher = (str(names[i]), round(float(s[i] + 0.5 * lengths[i]), 9))
        has_lower = i > 0 and names[i - 1] == names[i]
        has_higher = i + 1 < n and names[i + 1] == names[i]
        kink_lower = not has_lower or _near(kinks, lower)
        kink_higher = not has_higher or _near(kinks, higher)
        if kink_lower and kink_higher:
            continue
        a = i if kink_lower else i - 1
        b = i if kink_higher else i + 1
        pairs[i] = (a, b)
        scale[i] = 0.5 * lengths[i] / (s[b] - s[a])
    return pairs, scale


def _near(points: set[tuple[str, float]], point: tuple[str, float], tolerance: float = 1e-6) -> bool:
    return any(m == point[0] and abs(x - point[1]) <= tolerance for m, x in points)
