"""The dimensioned drawing of an undeformed gear (``mjgear geometry``): a front view (the
cross members in their planes, looking aft) and a side view (looking from the left), with
the design parameters' names on the dimensions. README.md defines the parameters with it.

For a :class:`~mjgear.gear.design.GearDesign` the dimensions carry the parameter names
(``tread``, ``fwd_center_half_length``, ``fwd_diameter_2`` at s/S = 1/3, ...); for a
:class:`~mjgear.gear.deck.GearDeck` they carry the deck's keys (``fwd.attachment.at``, the
diameter knots, ...). Lengths are drawn in mm.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from mjgear.gear.deck import GearDeck  # noqa: E402
from mjgear.gear.design import GearDesign  # noqa: E402
from mjgear.gear.geometry import gear_geometry  # noqa: E402
from mjgear.io import atomic_open  # noqa: E402
from mjgear.units import MM_PER_M  # noqa: E402

_COLOURS = {"fwd": "#1f5fa8", "rear": "#b5461f", "skid": "#404040"}
_DIM = dict(color="#333333", lw=0.7)


def _dimension(axis, a, b, offset, text: str, *, fontsize: float = 7.0) -> None:
    """A dimension line between points a and b [mm], offset across by ``offset`` [mm],
    with extension lines and ``text`` at its middle."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    along = b - a
    length = float(np.hypot(*along))
    if length == 0.0:
        return
    normal = np.array([-along[1], along[0]]) / length
    p, q = a + offset * normal, b + offset * normal
    for start, end in ((a, p), (b, q)):
        axis.plot(*np.column_stack([start + 0.1 * (end - start), end + 0.05 * (end - start)]), **_DIM)
    axis.annotate("", xy=q, xytext=p, arrowprops=dict(arrowstyle="<->", shrinkA=0, shrinkB=0, **_DIM))
    angle = math.degrees(math.atan2(along[1], along[0]))
    if angle > 90.0 or angle < -90.0:
        angle -= 180.0 * math.copysign(1.0, angle)
    middle = 0.5 * (p + q) + 0.02 * abs(offset) * normal * np.sign(offset)
    axis.text(*middle, text, rotation=angle, ha="center", va="center", fontsize=fontsize,
              bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.85))


def _label(axis, point, text: str, *, dx: float = 30.0, dy: float = 30.0, fontsize: float = 6.5, color="#333333") -> None:
    axis.annotate(text, xy=point, xytext=(point[0] + dx, point[1] + dy), fontsize=fontsize, color=color,
                  arrowprops=dict(arrowstyle="-", color=color, lw=0.5), ha="left" if dx >= 0 else "right",
                  bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.85))  # lines pass behind


LABEL_GAP = 2.0
"""Clearance kept between two labels, and between a label and its view's frame [px]."""


def _text_boxes(axis, renderer) -> list:
    """The view's texts (labels, dimensions, notes) with their boxes on the canvas [px]."""
    from matplotlib.text import Text

    texts = [t for t in axis.texts if t.get_visible() and t.get_text()]
    return [(t, Text.get_window_extent(t, renderer)) for t in texts]  # the words, not an annotation's line


def _move(text, axis, dx_px: float, dy_px: float) -> None:
    """Shift a text (an annotation's text position) by (dx, dy) [px] on the canvas."""
    inverse = axis.transData.inverted()
    x0, y0 = axis.transData.transform(text.xyann if hasattr(text, "xyann") else text.get_position())
    x1, y1 = inverse.transform((x0 + dx_px, y0 + dy_px))
    if hasattr(text, "xyann"):
        text.xyann = (x1, y1)
    else:
        text.set_position((x1, y1))


def _overlap(a, b, gap: float = 0.0) -> bool:
    return a.x0 < b.x1 + gap and b.x0 < a.x1 + gap and a.y0 < b.y1 + gap and b.y0 < a.y1 + gap


def _step(box, obstacles, frame) -> tuple[float, float]:
    """How far a text's ``box`` must move [px]: back into the ``frame``, else off the first
    obstacle it overlaps (up or down, whichever is shorter and fits), else not at all."""
    dx = max(0.0, frame.x0 + LABEL_GAP - box.x0) - max(0.0, box.x1 - frame.x1 + LABEL_GAP)
    dy = max(0.0, frame.y0 + LABEL_GAP - box.y0) - max(0.0, box.y1 - frame.y1 + LABEL_GAP)
    if dx or dy:  # a pixel more, as below
        return dx + math.copysign(1.0, dx) if dx else 0.0, dy + math.copysign(1.0, dy) if dy else 0.0
    for other in obstacles:
        if _overlap(box, other, LABEL_GAP):
            up = other.y1 + LABEL_GAP - box.y0 + 1.0  # a pixel more: no creeping by round-off
            down = box.y1 - other.y0 + LABEL_GAP + 1.0
            return 0.0, up if up <= down and up < frame.y1 - box.y1 else -down
    return 0.0, 0.0


def _fixed_boxes(axis, renderer) -> list:
    legend = axis.get_legend()
    return [legend.get_window_extent(renderer)] if legend is not None else []


def declutter(figure, axes, *, iterations: int = 60) -> int:
    """Move each view's texts until none overlaps another or the legend (LABEL_GAP apart) and
    each lies in its view's frame: a text beyond the frame steps back in, one that overlaps the
    legend or an earlier text steps up or down by the overlap. Returns what is left
    (:func:`overlapping_texts`, 0 when it succeeded)."""
    renderer = figure.canvas.get_renderer()
    left = 0
    for axis in axes:
        frame = axis.get_window_extent(renderer)
        fixed = _fixed_boxes(axis, renderer)
        for _ in range(iterations):
            boxes = _text_boxes(axis, renderer)
            moves = ((text, _step(box, fixed + [b for _, b in boxes[:k]], frame)) for k, (text, box) in enumerate(boxes))
            text, (dx, dy) = next(((t, d) for t, d in moves if d != (0.0, 0.0)), (None, (0.0, 0.0)))
            if text is None:
                break
            _move(text, axis, dx, dy)
        left += overlapping_texts(axis, renderer)
    return left


def overlapping_texts(axis, renderer) -> int:
    """Pairs of a view's texts that overlap (or overlap its legend), and texts outside its
    frame (a count)."""
    boxes = [b for _, b in _text_boxes(axis, renderer)]
    frame = axis.get_window_extent(renderer)
    fixed = _fixed_boxes(axis, renderer)
    count = sum(not (frame.x0 <= b.x0 and b.x1 <= frame.x1 and frame.y0 <= b.y0 and b.y1 <= frame.y1) for b in boxes)
    for k, box in enumerate(boxes):
        count += sum(_overlap(box, other) for other in fixed + boxes[:k])
    return count


_LABELS: dict[str, tuple[str, str]] = {
    # dimension: (a design's parameter, a deck's key)
    "tread": ("tread", "tread (members' ends)"),
    "height": ("height", "fwd.axis centre height"),
    "fwd_span": ("fwd_attachment_half_span", "fwd.attachment.at"),
    "damper_span": ("damper_half_span", "dampers.at"),
    "damper_length": ("damper_length", "dampers.length"),
    "belly": ("belly_offset", "fuselage.belly.offset"),
    "skid_length": ("skid_length", "skids.length"),
    "skid_x": ("skid_x", "skids.x"),
    "fwd_x": ("fwd_x", "fwd.x"),
    "rear_x": ("rear_x", "rear.x"),
    "cg_x": ("cg_x", "fuselage.cg_x"),
    "cg_height": ("cg_height", "fuselage.cg_height"),
    "belly_half_length": ("belly_half_length", "fuselage.belly.half_length"),
    "skid_diameter": ("skid_outer_diameter × skid_inner_diameter", "skids.outer_diameter × inner_diameter"),
    "sleeve": ("rear_sleeve_length / 2, rear_sleeve_thickness", "sleeves"),
    "fwd_incl": ("fwd_inclination", "fwd.inclination"),
    "rear_incl": ("rear_inclination", "rear.inclination"),
}


def _names(gear: GearDesign | GearDeck) -> dict[str, str]:
    """The label of each dimension: the parameter names of a design, the deck keys of a deck."""
    column = 0 if isinstance(gear, GearDesign) else 1
    return {key: labels[column] for key, labels in _LABELS.items()}


def _front_view(axis, gear, geometry, names: dict[str, str]) -> None:
    design_like = isinstance(gear, GearDesign)
    mm = MM_PER_M
    for role in ("rear", "fwd"):  # the forward member in front
        for side in ("L", "R"):
            member = geometry.members[f"{role}_{side}"]
            yz = member.points[:, 1:] * mm
            axis.plot(yz[:, 0], yz[:, 1], color=_COLOURS[role], lw=2.4 if role == "fwd" else 1.6,
                      alpha=1.0 if role == "fwd" else 0.6, solid_capstyle="round",
                      label=f"{role} member" if side == "L" else None)
        member = geometry.members[f"{role}_L"]
        # the bends: their radii
        for k, (a, b, radius) in enumerate(member.bends):
            mid = member.point_at(0.5 * (a + b))[1:] * mm
            name = (f"{role}_bend_radius" if k == 0 else f"{role}_lower_bend_radius") if design_like else \
                f"{role} bend R"
            _label(axis, mid, f"{name} {radius * mm:.0f}", dx=60.0 if role == "fwd" else -60.0,
                   dy=40.0 if k == 0 else -60.0, color=_COLOURS[role])
        # the diameter knots along the half member (s/S = 0, 1/3, 2/3, 1 for a design)
        if role == "fwd":
            for k, (s, d) in enumerate(zip(member.diameter_arc_length, member.diameter_values)):
                point = member.point_at(s)[1:] * mm * np.array([-1.0, 1.0])  # drawn on the right half
                fraction = ("0", "1/3", "2/3", "1")[k] if k < 4 else "?"
                text = f"{role}_diameter_{k + 1} (s/S = {fraction}) Ø{d * mm:.1f}" if design_like else \
                    f"Ø{d * mm:.1f} at s = {s * mm:.0f}"
                axis.plot(*point, "o", ms=3, color=_COLOURS[role])
                _label(axis, point, text, dx=-50.0 - 15.0 * k, dy=-70.0 - 32.0 * k, color=_COLOURS[role])
    fwd = geometry.members["fwd_L"]
    rear = geometry.members["rear_L"]
    z_skid = float(geometry.members["skid_L"].points[0, 2]) * mm
    y_end = float(fwd.points[-1, 1]) * mm
    z_att = float(fwd.points[0, 2]) * mm
    radius = 0.5 * float(geometry.members["skid_L"].outer_diameter_at(0.0)) * mm
    for sign in (1.0, -1.0):
        axis.add_patch(plt.Circle((sign * y_end, z_skid), radius, fill=False, color=_COLOURS["skid"], lw=1.2))
    axis.axhline(0.0, color="#777777", lw=0.8)
    _dimension(axis, (-y_end, z_skid), (y_end, z_skid), -radius - 80.0, f"{names['tread']} {2 * y_end:.0f}")
    _dimension(axis, (y_end, z_skid), (y_end, z_att), 120.0, f"{names['height']} {z_att - z_skid:.0f}")
    if fwd.bends:
        straight = fwd.bends[0][0] * mm
        label = "fwd_center_half_length" if isinstance(gear, GearDesign) else "fwd centre straight"
        _dimension(axis, (0.0, z_att), (straight, z_att), 150.0, f"{label} {straight:.0f}")
    inner = fwd.inner_diameter * mm
    skid = geometry.members["skid_L"]
    axis.text(0.0, -150.0, (f"{'inner_diameter' if isinstance(gear, GearDesign) else 'inner diameters'} "
                            f"Ø{inner:.1f} (rear Ø{rear.inner_diameter * mm:.1f});  skid Ø{2 * radius:.1f} × "
                            f"Ø{skid.inner_diameter * mm:.1f} ({names['skid_diameter']});  "
                            + ("rear member: the same names with rear_" if isinstance(gear, GearDesign) else "")),
              ha="center", fontsize=7)
    span = geometry.fwd_attachment_arc_length * mm
    _dimension(axis, (0.0, z_att), (span, z_att), 70.0, f"{names['fwd_span']} {span:.0f}")
    axis.plot([span, -span], [z_att, z_att], "^", ms=7, color=_COLOURS["fwd"], label="fwd attachments")
    axis.plot([0.0], [float(rear.points[0, 2]) * mm], "s", ms=6, color=_COLOURS["rear"], label="rear pin")
    if geometry.damper_top:
        damper = rear.point_at(geometry.damper_arc_length)[1:] * mm
        top = geometry.damper_top["L"][1:] * mm
        axis.plot([damper[0], top[0]], [damper[1], top[1]], color="#c08020", lw=2.0, label="damper")
        _dimension(axis, (0.0, damper[1]), damper, -50.0, f"{names['damper_span']} {damper[0]:.0f}")
        _dimension(axis, damper, top, -40.0, f"{names['damper_length']} {top[1] - damper[1]:.0f}")
    for role, member in (("fwd", fwd), ("rear", rear)):
        for k, (a, b, t) in enumerate(member.sleeves):
            s = np.linspace(a, b, 20)
            yz = member.point_at(s)[:, 1:] * mm
            for sign in (1.0, -1.0):
                axis.plot(sign * yz[:, 0], yz[:, 1], color=_COLOURS[role], lw=6.0, alpha=0.3,
                          label=f"{role} sleeve {t * mm:.1f} mm" if sign > 0 and k == 0 else None)
            text = f"{names['sleeve']}: {b * mm:.0f}, {t * mm:.1f}" if isinstance(gear, GearDesign) else \
                f"{role} sleeve s = {a * mm:.0f}–{b * mm:.0f}, {t * mm:.1f} thick"
            _label(axis, (-yz[-1, 0], yz[-1, 1]), text, dx=-40.0, dy=120.0 + 35.0 * (role == "fwd"),
                   color=_COLOURS[role])
    belly = float(geometry.belly_points[0, 2]) * mm
    axis.axhline(belly, color="#888888", lw=0.8, ls=":")
    axis.text(y_end, belly + 12.0, f"belly ({names['belly']})", fontsize=6.5, color="#666666", ha="right")
    axis.set_ylim(-200.0, None)
    axis.set_title("front view (looking aft), mm", fontsize=9)
    axis.set_aspect("equal")
    axis.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=6.5, frameon=False)  # beside the view


def _side_view(axis, geometry, names: dict[str, str]) -> None:
    mm = MM_PER_M
    skid = geometry.members["skid_L"]
    xz = skid.points[:, [0, 2]] * mm
    radius = 0.5 * float(skid.outer_diameter_at(0.0)) * mm
    axis.plot(xz[:, 0], xz[:, 1], color=_COLOURS["skid"], lw=4.0, solid_capstyle="round", label="skid")
    z_skid = float(xz[0, 1])
    for role in ("fwd", "rear"):
        member = geometry.members[f"{role}_L"]
        xz_m = member.points[:, [0, 2]] * mm
        axis.plot(xz_m[:, 0], xz_m[:, 1], color=_COLOURS[role], lw=2.0, label=f"{role} member")
        top = xz_m[0]
        _dimension(axis, (0.0, top[1]), top, 60.0 + (30.0 if role == "rear" else 0.0),
                   f"{names[role + '_x']} {top[0]:.0f}")
        incl = math.degrees(math.atan2(xz_m[0, 0] - xz_m[-1, 0], xz_m[0, 1] - xz_m[-1, 1]))
        if abs(incl) > 0.05:
            _label(axis, xz_m[len(xz_m) // 2], f"{names[role + '_incl']} {incl:.1f}°", dx=40.0, dy=0.0,
                   color=_COLOURS[role])
    tail, nose = xz[0, 0], xz[-1, 0]
    _dimension(axis, (tail, z_skid), (nose, z_skid), -radius - 70.0, f"{names['skid_length']} {nose - tail:.0f}")
    centre = 0.5 * (tail + nose)
    axis.plot([centre], [z_skid], "+", color=_COLOURS["skid"], ms=8)
    _dimension(axis, (0.0, z_skid), (centre, z_skid), -radius - 150.0, f"{names['skid_x']} {centre:.0f}")
    cg = geometry.cg[[0, 2]] * mm
    z_att = float(geometry.members["fwd_L"].points[0, 2]) * mm
    axis.plot(*cg, marker="o", ms=9, mfc="white", mec="k")
    axis.plot(*cg, marker="+", ms=9, color="k")
    _dimension(axis, (cg[0], z_att), cg, 60.0, f"{names['cg_height']} {cg[1] - z_att:.0f}")
    belly = geometry.belly_points[:, [0, 2]] * mm
    axis.plot([belly[:, 0].min(), belly[:, 0].max()], [belly[0, 1]] * 2, color="#888888", ls=":", lw=1.0,
              label="belly reference points")
    _dimension(axis, (cg[0], belly[0, 1]), (belly[:, 0].max(), belly[0, 1]), -45.0,
               f"{names['belly_half_length']} {belly[:, 0].max() - cg[0]:.0f}")
    axis.axhline(0.0, color="#777777", lw=0.8)
    axis.axvline(0.0, color="#bbbbbb", lw=0.6, ls="--")
    axis.text(0.0, cg[1] + 80.0, f"x = 0 ({names['cg_x']} = {cg[0]:.0f})", fontsize=6.5, ha="center")
    axis.set_title("side view (from the left, nose to the right), mm", fontsize=9)
    axis.set_aspect("equal")
    axis.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=6.5, frameon=False)  # beside the view


def plot_geometry(gear: GearDesign | GearDeck, path: str | os.PathLike[str]) -> Path:
    """Draw ``gear`` undeformed, dimensioned (module docstring); written atomically to ``path``."""
    geometry = gear_geometry(gear)
    names = _names(gear)
    figure, (front, side) = plt.subplots(2, 1, figsize=(11.0, 11.0), gridspec_kw={"height_ratios": [1.0, 1.0]})
    _front_view(front, gear, geometry, names)
    _side_view(side, geometry, names)
    mass = gear.mass
    figure.suptitle(f"{gear.name}: {mass:.0f} kg, tubes {geometry.member_mass():.1f} kg "
                    f"({'GearDesign' if isinstance(gear, GearDesign) else 'gear deck'})", fontsize=11)
    figure.tight_layout()
    figure.canvas.draw()
    declutter(figure, (front, side))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    suffix = path.suffix.lstrip(".") or "png"
    with atomic_open(path, "wb") as handle:
        figure.savefig(handle, format=suffix, dpi=130)
    plt.close(figure)
    return path
