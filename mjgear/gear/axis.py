"""Planar member axes: straights and arcs (:func:`planar_path`), and the parametric cross
member's half axis (:func:`cross_member_axis`). Pure geometry, shared by
:mod:`mjgear.gear.geometry` and :mod:`mjgear.gear.deck`."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy.optimize import brentq

FloatArray = npt.NDArray[np.float64]

_ARC_SAMPLE_ANGLE = math.radians(2.0)  # polyline resolution of arcs


@dataclass(frozen=True)
class PlanarPath:
    """A planar curve of straights and arcs, sampled as a polyline.

    Attributes
    ----------
    points : ndarray, shape (n, 2)
        (u, v) coordinates in the member plane [m].
    arc_length : ndarray, shape (n,)
        Arc length at each point [m].
    bends : tuple of (s_start, s_end, radius)
        Arcs [m].
    corners : tuple of float
        Arc lengths where straights and arcs meet [m].
    """

    points: FloatArray = field(repr=False)
    arc_length: FloatArray = field(repr=False)
    bends: tuple[tuple[float, float, float], ...] = ()
    corners: tuple[float, ...] = ()
    pieces: tuple[tuple[str, float, float], ...] = ()


def planar_path(start: Sequence[float], heading: float, pieces: Sequence[tuple[str, float, float]]) -> PlanarPath:
    """Build a path from ``("straight", length, 0)`` and ``("arc", radius, turn)`` pieces.

    Parameters
    ----------
    start : (u, v)
        Start point [m].
    heading : float
        Start direction, angle from +u [rad].
    pieces : sequence
        ``("straight", length [m], 0)`` or ``("arc", radius [m], turn [rad])``; a
        positive turn is counter-clockwise.
    """
    u, v = float(start[0]), float(start[1])
    psi = float(heading)
    points = [(u, v)]
    lengths = [0.0]
    bends = []
    corners = []
    s = 0.0
    for kind, a, b in pieces:
        if kind == "straight":
            if a <= 0.0:
                continue
            u, v = u + a * math.cos(psi), v + a * math.sin(psi)
            s += a
            points.append((u, v))
            lengths.append(s)
        elif kind == "arc":
            radius, turn = a, b
            if radius <= 0.0 or turn == 0.0:
                continue
            n = max(2, int(math.ceil(abs(turn) / _ARC_SAMPLE_ANGLE)))
            sign = math.copysign(1.0, turn)
            # centre of curvature, left of the heading for a counter-clockwise turn
            cu = u - sign * radius * math.sin(psi)
            cv = v + sign * radius * math.cos(psi)
            s0 = s
            for k in range(1, n + 1):
                angle = psi + turn * k / n
                points.append((cu + sign * radius * math.sin(angle), cv - sign * radius * math.cos(angle)))
                lengths.append(s0 + radius * abs(turn) * k / n)
            psi += turn
            s = s0 + radius * abs(turn)
            u, v = points[-1]
            bends.append((s0, s, radius))
        else:
            raise ValueError(f"path piece kind must be 'straight' or 'arc'; got {kind!r}.")
        corners.append(s)
    return PlanarPath(np.array(points), np.array(lengths), tuple(bends), tuple(corners[:-1]),
                      tuple((str(k), float(a), float(b)) for k, a, b in pieces))


def cross_member_axis(
    *,
    prefix: str,
    center_half_length: float,
    bend_radius: float,
    lower_bend_radius: float,
    tread: float,
    height: float,
) -> tuple[PlanarPath, float]:
    """Half axis of a cross member in its plane, centre (0, height) to skid (tread/2, 0).

    Central straight, upper bend, straight leg splayed by φ from vertical, lower
    bend ending vertical on the skid axis. φ closes the geometry: it is solved
    here, and combinations that cannot close raise ValueError naming the
    parameters (``prefix`` is "fwd" or "rear").

    Returns
    -------
    path : PlanarPath
        (u, v) = (outboard distance from the centre plane, height above the skid axis).
    leg_angle : float
        φ [rad].
    """
    a, r1, r2 = center_half_length, bend_radius, lower_bend_radius
    half_tread = 0.5 * tread
    names = f"{prefix}_center_half_length, {prefix}_bend_radius, {prefix}_lower_bend_radius, tread, height"

    def leg_length(phi: float) -> float:
        return (height - r1 * (1.0 - math.sin(phi)) - r2 * math.sin(phi)) / math.cos(phi)

    def reach(phi: float) -> float:
        return a + r1 * math.cos(phi) + leg_length(phi) * math.sin(phi) + r2 * (1.0 - math.cos(phi)) - half_tread

    if a + r1 >= half_tread:
        raise ValueError(
            f"{prefix}_center_half_length + {prefix}_bend_radius = {a + r1:.4g} m reach beyond tread/2 = "
            f"{half_tread:.4g} m: the leg cannot come back to the skid ({names})."
        )
    if height <= r1:
        raise ValueError(
            f"height = {height:.4g} m must exceed {prefix}_bend_radius = {r1:.4g} m for the upper bend to fit ({names})."
        )
    max_leg_angle = math.radians(80.0)
    # the leg must keep a non-negative length: find where it vanishes, if before 80°
    phi_high = max_leg_angle
    if leg_length(phi_high) < 0.0:
        phi_high = brentq(leg_length, 0.0, phi_high, xtol=1e-12)
    if reach(phi_high) < 0.0:
        raise ValueError(
            f"the bends are too large for tread and height: with {prefix}_bend_radius = {r1:.4g} m and "
            f"{prefix}_lower_bend_radius = {r2:.4g} m the leg cannot splay enough to reach tread/2 = "
            f"{half_tread:.4g} m within height = {height:.4g} m ({names})."
        )
    phi = brentq(reach, 0.0, phi_high, xtol=1e-13)
    pieces = [
        ("straight", a, 0.0),
        ("arc", r1, -(0.5 * math.pi - phi)),
        ("straight", leg_length(phi), 0.0),
        ("arc", r2, -phi),
    ]
    path = planar_path((0.0, height), 0.0, pieces)
    return path, phi
