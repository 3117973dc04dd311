"""The landing conditions FAR/CS 27 asks of a skid gear, run as drops and judged case by case.

Each case names its rule (:data:`RULES`); docs/certification.md says how each is modelled:

- **FAR 27.725 limit drop** from the declared height (13 in unless a height of at least 8 in
  is declared) with the limit lift (2/3 W, 27.473), at a small sweep of attitudes
  (level, nose up 5° and 10°, nose down 5°, roll 5°, roll 5° with nose up 5°); the run
  finds the most critical one (largest strain, then load factor).
- **FAR 27.727 reserve energy**: 1.5 × the height, lift 1.5 × the limit lift but at most
  W, level and at the limit drop's critical attitude. The gear must not collapse; its margin
  of safety δ_U/δ0 − 1 is reported.
- **FAR 27.501(b)** level landing: the level limit drop (its vertical reactions).
- **FAR 27.501(c)** drag: a level landing with the skids sliding forward throughout the
  impact (10 m/s) on friction 0.5, so that the drag reaction at the ground is 50 % of the
  vertical reaction at every instant and point of contact.
- **FAR 27.501(d)** side loads: a level landing drifting sideways (3 m/s, sliding
  throughout) on friction 0.25: a side load of 25 % of the vertical reaction, equal between
  the skids, the unbalanced moment resisted by the fuselage's inertia. Drifting to the left
  the ground pushes both skids to the right: inward on the left skid, outward on the right
  one; drifting to the right the reverse. Both are run.
- **FAR 27.501(e)** one-skid landing: the level limit drop with ground under the left skid
  only; the unbalanced moment is resisted by the fuselage's roll inertia. Meeting one skid,
  the rolling fuselage brings less than half its mass to it, so its mass and inertias are
  scaled until that skid's peak vertical reaction (CFC 60) equals its share in the level
  landing (b) (within 2 %). Its record, and every metric, ends at that peak: the rule's
  load condition.

Every case runs at the minimum and the maximum weight (and at each CG position given).
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field, replace
from typing import Any, Callable

import numpy as np

from mjgear._registry import Registry
from mjgear._validation import check_range
from mjgear.errors import TruncatedImpactWarning
from mjgear.simulation.cases import ATTITUDE_LIMIT, LIMIT_DROP_HEIGHTS, DropCase
from mjgear.gear.design import GearDesign
from mjgear.simulation.history import DropHistory
from mjgear.simulation.drop import DropResult, drop
from mjgear.simulation.metrics import DropMetrics, cfc_filter, compute_metrics
from mjgear.units import INCH, STANDARD_GRAVITY

RULES = {
    "27.725": "FAR 27.725 Limit drop test: drop height 13 in, or a lesser height of at least 8 in, in the "
              "attitude most critical for energy absorption; lift not above 2/3 W (27.473).",
    "27.727": "FAR 27.727 Reserve energy absorption drop test: 1.5 × the limit drop height, lift not above 1.5 × "
              "the limit drop's; the landing gear may not collapse.",
    "27.501(b)": "FAR 27.501(b) Vertical reactions in the level landing attitude, both skids on the ground.",
    "27.501(c)": "FAR 27.501(c) Drag reactions in the level landing attitude: the vertical reactions combined with "
                 "horizontal drag reactions of 50 % of the vertical reaction, applied at the ground; the resultant "
                 "ground loads equal the vertical load of (b).",
    "27.501(d)": "FAR 27.501(d) Sideloads in the level landing attitude: the vertical reaction of (b) divided "
                 "equally among the skids, with a side load of 25 % of it, equal between the skids, inward and "
                 "outward; unbalanced moments resisted by angular inertia.",
    "27.501(e)": "FAR 27.501(e) One-skid landing in the level attitude: the vertical load on the contact side "
                 "that of the level landing (b); unbalanced moments resisted by angular inertia.",
}
"""The paragraphs the built-in cases are traced to, as the report quotes them (paraphrased);
a registered :class:`LandingCondition` adds its own (:func:`all_rules`)."""

LIMIT_ATTITUDES = tuple((math.radians(pitch), math.radians(roll))
                        for pitch, roll in ((0.0, 0.0), (5.0, 0.0), (10.0, 0.0), (-5.0, 0.0), (0.0, 5.0), (5.0, 5.0)))
"""The FAR 27.725 attitude sweep: (pitch, roll) [rad] (level; nose up 5° and 10°; nose down
5°; roll 5°; roll 5° with nose up 5°). A roll to one side is the mirror image of the other
(the gear is mirror-symmetric), so one side is run."""


def attitude_name(pitch: float, roll: float) -> str:
    """(pitch, roll) [rad] in words: "level", "nose up 5°", "roll 5°, nose down 3°"."""
    words = []
    if roll:
        words.append(f"roll {math.degrees(roll):g}°")
    if pitch:
        words.append(f"nose {'up' if pitch > 0 else 'down'} {abs(math.degrees(pitch)):g}°")
    return ", ".join(words) if words else "level"


DRAG_RATIO = 0.5
"""FAR 27.501(c): drag reaction / vertical reaction [-]."""
SIDE_RATIO = 0.25
"""FAR 27.501(d): side load / vertical reaction [-]."""
DRAG_FORWARD_SPEED = 10.0
"""Forward speed of the drag case [m/s]: friction takes μ n̄ g t off it, at most
0.5 × 2.5 × 9.81 m/s² × 0.3 s = 3.7 m/s for a mean load factor n̄ of 2.5 (half a peak
of 5) over 0.3 s, so the skids slide throughout (the prototype: 10 → 7.5 m/s)."""
SIDE_SPEED = 3.0
"""Drift speed of the side-load cases [m/s]: at friction 0.25 friction takes at most
1.8 m/s off it the same way (the prototype: 3 → 1.8 m/s)."""
ONE_SKID_TOLERANCE = 0.02
"""The one-skid case's peak reaction matches the level landing's share within this [-]."""
ONE_SKID_ITERATIONS = 6
"""Most drops of the one-skid case's sink-speed search."""
ONE_SKID_MAX_FACTOR = 4.0
"""Largest mass factor of the one-skid search [-]."""
ONE_SKID_DURATION = 0.4
"""Longest one-skid drop [s] (each starts at twice the level landing's time of peak, doubled
while the skid's peak falls at the record's end); its record is then cut at the peak."""
ONE_SKID_PAD = 50
"""Samples kept after the one-skid peak (10 ms at 5 kHz, several time constants of the CFC 60
filter) so that filtering the cut record does not move its peak; they are marked as
unloading (phase 1), so the metrics' maxima end at the peak."""
ULTIMATE_FACTOR = 1.5
"""FAR 27.303: the factor of safety from limit to ultimate load [-]."""
MIN_WEIGHT_FRACTION = 0.75
"""The minimum weight when none is given: this fraction of the design mass (the paper's
light case, 2025 of 2700 kg)."""


CASE_LIMIT_METRICS = ("residual_deflection",)
"""Case limits beyond the drop's scalar metrics (``residual_deflection``: the larger member's)."""


def _case_limits(limits: Any) -> tuple[tuple[str, str, float], ...]:
    """``case_limits`` checked and as a tuple of (rule, metric, upper [SI])."""
    from mjgear.simulation.metrics import metric_names

    if isinstance(limits, (str, bytes)) or not hasattr(limits, "__iter__"):
        raise ValueError(f"case_limits must be a sequence of (rule, metric, upper limit); got {limits!r}.")
    out = []
    for item in limits:
        if isinstance(item, (str, bytes)) or not hasattr(item, "__len__") or len(item) != 3:
            raise ValueError(f"case_limits: each limit is (rule, metric, upper limit); got {item!r}.")
        rule, metric, upper = item
        rules = all_rules()
        if rule not in rules:
            raise ValueError(f"case_limits: rule must be one of {', '.join(rules)}; got {rule!r}.")
        known = CASE_LIMIT_METRICS + metric_names()
        if metric not in known:
            raise ValueError(f"case_limits: metric must be one of {', '.join(known)}; got {metric!r}.")
        if isinstance(upper, bool) or not isinstance(upper, (int, float)):
            raise ValueError(f"case_limits: the upper limit of {rule} {metric} must be a number [SI]; got {upper!r}.")
        check_range(**{f"case_limits[{rule} {metric}]": float(upper)}, low=0.0, low_inclusive=False)
        out.append((str(rule), str(metric), float(upper)))
    return tuple(out)


def _limit_unit(metric: str) -> str:
    return "m" if "deflection" in metric or metric in ("clearance", "peak_penetration") else "-"


@dataclass(frozen=True)
class CertificationSettings:
    """What a certification run covers.

    Parameters
    ----------
    weights : (float, float)
        Minimum and maximum drop mass [kg] (design weight / g); equal: one weight.
    cg_positions : tuple of float
        CG positions ``cg_x`` to run every case at [m] (empty: the design's).
    limit_drop_height : float
        FAR 27.725 drop height [m] (8–13 in; default 13 in).
    limit_lift_ratio : float
        Limit-drop lift L/W [-] (at most 2/3, 27.473).
    friction : float
        Skid–ground friction of the vertical cases [-].
    limit_load_factor : float or None
        The declared limit landing load factor n (27.473) that the limit cases must not
        exceed [-]; None reports the load factors without judging them.
    attitudes : tuple of (float, float)
        The FAR 27.725 sweep, (pitch, roll) [rad] each (nose up, left side down
        positive); the level attitude is always run first (27.501(b) and (e) build on it).
    paper_limits : bool
        Also judge the level limit drop against the paper's design limits (clearance
        ≥ 370 mm, Δδ ≤ 25 mm, strain ≤ 22,000 µε): design goals of its 8 in (2 m/s) level
        drop, not rules; they apply to that case only.
    case_limits : tuple of (rule, metric, upper limit)
        Limits of your own, each judged on every case of that rule: a permanent set
        (``"residual_deflection"``, the larger member's [m]) or any scalar drop metric
        (``"max_strain"`` [-], ``"deflection_fwd"`` [m], a registered one) at most the limit
        [SI], e.g. ``(("27.725", "residual_deflection", 0.05),)``: a serviceability limit
        that the rules themselves do not set.
    """

    weights: tuple[float, float]
    cg_positions: tuple[float, ...] = ()
    limit_drop_height: float = 13.0 * INCH
    limit_lift_ratio: float = 2.0 / 3.0
    friction: float = 0.35
    limit_load_factor: float | None = None
    paper_limits: bool = False
    attitudes: tuple[tuple[float, float], ...] = LIMIT_ATTITUDES
    case_limits: tuple[tuple[str, str, float], ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "case_limits", _case_limits(self.case_limits))
        attitudes = [(0.0, 0.0)]
        for pitch, roll in self.attitudes:
            check_range(pitch=pitch, low=-ATTITUDE_LIMIT, high=ATTITUDE_LIMIT, unit="rad")
            check_range(roll=roll, low=-ATTITUDE_LIMIT, high=ATTITUDE_LIMIT, unit="rad")
            if (float(pitch), float(roll)) not in attitudes:
                attitudes.append((float(pitch), float(roll)))
        object.__setattr__(self, "attitudes", tuple(attitudes))
        if len(self.weights) != 2:
            raise ValueError(f"weights must be (minimum, maximum) [kg]; got {self.weights!r}.")
        low, high = (float(w) for w in self.weights)
        check_range(minimum_weight=low, low=1.0, high=1e5, unit="kg")
        check_range(maximum_weight=high, low=low, high=1e5, unit="kg")
        object.__setattr__(self, "weights", (low, high))
        for cg in self.cg_positions:
            check_range(cg_x=cg, low=-1.0, high=1.0, unit="m")
        h_low, h_high = LIMIT_DROP_HEIGHTS
        check_range(limit_drop_height=self.limit_drop_height, low=h_low, high=h_high, unit="m",
                    why="FAR 27.725: 13 in, or a lesser height of at least 8 in.")
        check_range(limit_lift_ratio=self.limit_lift_ratio, low=0.0, high=2.0 / 3.0,
                    why="FAR 27.473: the lift may not exceed 2/3 of the weight.")
        check_range(friction=self.friction, low=0.0, high=2.0)
        if self.limit_load_factor is not None:
            check_range(limit_load_factor=self.limit_load_factor, low=1.0, high=20.0)

    @classmethod
    def for_design(cls, design: GearDesign, **kwargs: Any) -> CertificationSettings:
        """Settings with the design's mass as the maximum weight and MIN_WEIGHT_FRACTION of
        it as the minimum, unless ``weights`` is given."""
        kwargs.setdefault("weights", (MIN_WEIGHT_FRACTION * design.mass, design.mass))
        return cls(**kwargs)

    def to_dict(self) -> dict[str, Any]:
        return {"schema_version": 1, **{k: getattr(self, k) for k in self.__dataclass_fields__}}


@dataclass(frozen=True)
class CaseSpec:
    """One landing condition: which rule, what drop.

    Attributes
    ----------
    key : str
        Unique id, e.g. ``725-level-2700kg``.
    title : str
        What it is, e.g. "limit drop, nose up 5°".
    rule : str
        The paragraph (a key of RULES).
    mass, cg_x : float
        Drop mass [kg] and CG position [m].
    weight : {"minimum", "maximum"}
    case : DropCase
    how : str
        How the rule's load is produced in the drop.
    """

    key: str
    title: str
    rule: str
    mass: float
    cg_x: float
    weight: str
    case: DropCase
    how: str


@dataclass(frozen=True)
class Check:
    """One limit applied to one case."""

    name: str
    value: float
    sense: str  # "<=", "<", ">=" or ">"
    limit: float
    unit: str  # SI unit of value and limit
    source: str  # where the limit comes from

    @property
    def passed(self) -> bool:
        if not math.isfinite(self.value):
            return False
        return {"<=": self.value <= self.limit, "<": self.value < self.limit, ">=": self.value >= self.limit,
                ">": self.value > self.limit}[self.sense]

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "value": _finite(self.value), "sense": self.sense, "limit": self.limit,
                "unit": self.unit, "source": self.source, "passed": self.passed}


@dataclass(frozen=True, eq=False)
class CaseOutcome:
    """A case run: its metrics and its checks.

    Attributes
    ----------
    spec : CaseSpec
    case : DropCase
        The drop that ran.
    metrics : DropMetrics
    checks : tuple of Check
    notes : tuple of str
    result : DropResult or None
        The drop (its histories, for plots), unless the run dropped it.
    """

    spec: CaseSpec
    case: DropCase
    metrics: DropMetrics
    checks: tuple[Check, ...]
    notes: tuple[str, ...] = ()
    result: DropResult | None = field(default=None, repr=False)

    @property
    def passed(self) -> bool:
        return not self.metrics.failed and all(c.passed for c in self.checks)

    def to_dict(self, rules: dict[str, str] | None = None) -> dict[str, Any]:
        """As a dictionary; ``rules`` quotes the paragraphs (default: :func:`all_rules` now)."""
        m = self.metrics
        paragraph = (rules or all_rules()).get(self.spec.rule, "")
        return {
            "key": self.spec.key, "title": self.spec.title, "rule": self.spec.rule, "paragraph": paragraph,
            "how": self.spec.how, "weight": self.spec.weight, "mass": self.spec.mass, "cg_x": self.spec.cg_x,
            "case": self.case.to_dict(), "passed": self.passed, "failure": m.failure,
            "load_factor": m.load_factor, "max_strain": m.max_strain, "governing_member": m.governing_member,
            "max_strain_arc_length": m.max_strain_arc_length, "clearance": m.clearance,
            "deflection_fwd": m.deflection_fwd, "deflection_rear": m.deflection_rear,
            "delta_deflection": m.delta_deflection,
            "residual_deflection": _finite(residual_deflection(m)), "margin_of_safety": _finite(m.margin_of_safety),
            "checks": [c.to_dict() for c in self.checks], "notes": list(self.notes), "metrics": m.to_dict(),
        }


@dataclass(frozen=True, eq=False)
class Certification:
    """Every case of a certification run.

    Attributes
    ----------
    design : GearDesign
    settings : CertificationSettings
    outcomes : tuple of CaseOutcome
    failure_deflection : float
        δ_U of the gear from its pushover to failure [m] (nan if not reached).
    critical_attitudes : dict of str -> str
        Per weight and CG (``"2700kg, cg 0.000 m"``), the FAR 27.725 attitude found most
        critical.
    wall_time : float
        [s]
    rules : dict of str -> str
        The paragraphs the run could cite (:func:`all_rules` when it ran: the registered
        landing conditions' included).
    failure_load : float
        F_U: the largest vertical load of the gear's pushover to failure [N] (its ultimate
        load capacity, for :meth:`load_margin`).
    """

    design: GearDesign
    settings: CertificationSettings
    outcomes: tuple[CaseOutcome, ...]
    failure_deflection: float
    critical_attitudes: dict[str, str]
    wall_time: float
    rules: dict[str, str] = field(default_factory=lambda: all_rules())
    failure_load: float = math.nan

    def load_margin(self, outcome: CaseOutcome) -> float:
        """The load-based margin of safety F_U / (1.5 F_limit) − 1 of a vertical landing (the
        rules of MARGIN_RULES, symmetric): the gear's ultimate capacity F_U against the
        ultimate load, 1.5 × the case's peak ground reaction F_limit (FAR 27.303's factor of
        safety) [-]; NaN for the other cases. Reported, not judged: a skid gear absorbs its
        energy by yielding, and 27.725/727 judge that (the deflection margin δ_U/δ − 1)."""
        if outcome.spec.rule not in MARGIN_RULES or not outcome.case.symmetric or not math.isfinite(self.failure_load) \
                or not outcome.metrics.peak_ground_force > 0.0:
            return math.nan
        return self.failure_load / (ULTIMATE_FACTOR * outcome.metrics.peak_ground_force) - 1.0

    @property
    def passed(self) -> bool:
        return all(o.passed for o in self.outcomes)

    def governing(self) -> dict[str, CaseOutcome]:
        """The case that governs each limit: among the cases judged on it, the one with the
        smallest margin to it (limit − value for an upper limit, value − limit for a lower
        one, in the limit's own unit), keyed by the check's name (a paper limit by
        ``paper_<name>``)."""
        worst: dict[str, tuple[float, CaseOutcome]] = {}
        for o in self.outcomes:
            for check in o.checks:
                key = f"paper_{check.name}" if check.source.startswith("paper") else check.name
                margin = check.limit - check.value if check.sense in ("<=", "<") else check.value - check.limit
                if not math.isfinite(margin):
                    margin = -math.inf  # a missing value governs
                if key not in worst or margin < worst[key][0]:
                    worst[key] = (margin, o)
        return {key: o for key, (_, o) in worst.items()}

    def to_dict(self) -> dict[str, Any]:
        from mjgear import __version__

        return {
            "schema_version": 1, "mjgear_version": __version__, "design": self.design.to_dict(),
            "settings": self.settings.to_dict(), "failure_deflection": _finite(self.failure_deflection),
            "critical_attitudes": dict(self.critical_attitudes), "passed": self.passed,
            "governing": {k: o.spec.key for k, o in self.governing().items()},
            "failure_load": _finite(self.failure_load),
            "cases": [{**o.to_dict(self.rules), "load_margin_of_safety": _finite(self.load_margin(o))}
                      for o in self.outcomes], "wall_time": self.wall_time,
            "rules": dict(self.rules),
        }


def _finite(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def residual_deflection(m: DropMetrics) -> float:
    """The larger member's residual deflection [m] (nan without unloading)."""
    values = [m.residual_deflection_fwd, m.residual_deflection_rear]
    return max(values) if all(math.isfinite(v) for v in values) else math.nan


# ============================================================================ the cases


def _sink_speed(height: float) -> float:
    return math.sqrt(2.0 * STANDARD_GRAVITY * height)


def limit_cases(settings: CertificationSettings, mass: float, cg_x: float, weight: str) -> list[CaseSpec]:
    """FAR 27.725's attitude sweep at one weight (the level one is also 27.501(b))."""
    v = _sink_speed(settings.limit_drop_height)
    out = []
    for pitch, roll in settings.attitudes:
        name = attitude_name(pitch, roll)
        case = DropCase(sink_speed=v, lift_ratio=settings.limit_lift_ratio, friction=settings.friction,
                        pitch=pitch, roll=roll)
        how = (f"drop from {settings.limit_drop_height / INCH:.1f} in ({v:.3f} m/s), lift "
               f"{settings.limit_lift_ratio:.3f} W, {name}")
        out.append(CaseSpec(key=f"725-{_slug(name)}-{_mass_key(mass, cg_x)}", title=f"limit drop, {name}",
                            rule="27.725", mass=mass, cg_x=cg_x, weight=weight, case=case, how=how))
    return out


def reserve_cases(settings: CertificationSettings, mass: float, cg_x: float, weight: str,
                  critical: tuple[float, float]) -> list[CaseSpec]:
    """FAR 27.727 at one weight: level, and at the limit drop's critical attitude (pitch,
    roll) [rad]."""
    height = 1.5 * settings.limit_drop_height
    lift = 1.5 * settings.limit_lift_ratio  # at most 1.5 × 2/3 = W, as 27.727 caps it (27.473 caps the limit lift)
    attitudes = [(0.0, 0.0)] + ([critical] if critical != (0.0, 0.0) else [])
    out = []
    for pitch, roll in attitudes:
        name = attitude_name(pitch, roll)
        case = DropCase(sink_speed=_sink_speed(height), lift_ratio=lift, friction=settings.friction,
                        pitch=pitch, roll=roll)
        how = (f"drop from 1.5 × {settings.limit_drop_height / INCH:.1f} in = {height / INCH:.1f} in "
               f"({case.sink_speed:.3f} m/s), lift {lift:.3f} W (1.5 × the limit lift, at most W), {name}")
        out.append(CaseSpec(key=f"727-{_slug(name)}-{_mass_key(mass, cg_x)}", title=f"reserve energy, {name}",
                            rule="27.727", mass=mass, cg_x=cg_x, weight=weight, case=case, how=how))
    return out


def ground_load_cases(settings: CertificationSettings, mass: float, cg_x: float, weight: str) -> list[CaseSpec]:
    """FAR 27.501(c) and (d) at one weight, as drops with sliding friction (the one-skid
    case (e) needs the level landing's reaction first: :func:`one_skid_case`)."""
    v = _sink_speed(settings.limit_drop_height)
    common = dict(sink_speed=v, lift_ratio=settings.limit_lift_ratio)
    key = _mass_key(mass, cg_x)
    return [
        CaseSpec(key=f"501c-drag-{key}", title="level landing with drag", rule="27.501(c)", mass=mass, cg_x=cg_x,
                 weight=weight, case=DropCase(**common, friction=DRAG_RATIO, forward_speed=DRAG_FORWARD_SPEED),
                 how=f"limit drop sliding forward at {DRAG_FORWARD_SPEED:g} m/s on friction {DRAG_RATIO:g}: drag "
                     f"= {DRAG_RATIO:.0%} of the vertical reaction throughout"),
        CaseSpec(key=f"501d-inward-left-{key}", title="side load, inward on the left skid", rule="27.501(d)",
                 mass=mass, cg_x=cg_x, weight=weight,
                 case=DropCase(**common, friction=SIDE_RATIO, side_speed=SIDE_SPEED),
                 how=f"limit drop drifting left at {SIDE_SPEED:g} m/s on friction {SIDE_RATIO:g}: "
                     f"{SIDE_RATIO:.0%} of the vertical reaction to the right on both skids (inward on the left, "
                     "outward on the right)"),
        CaseSpec(key=f"501d-inward-right-{key}", title="side load, inward on the right skid", rule="27.501(d)",
                 mass=mass, cg_x=cg_x, weight=weight,
                 case=DropCase(**common, friction=SIDE_RATIO, side_speed=-SIDE_SPEED),
                 how=f"limit drop drifting right at {SIDE_SPEED:g} m/s on friction {SIDE_RATIO:g}: "
                     f"{SIDE_RATIO:.0%} of the vertical reaction to the left on both skids (inward on the right, "
                     "outward on the left)"),
    ]


def _slug(name: str) -> str:
    return "".join(c if c.isalnum() else "-" for c in name.replace("°", "deg")).strip("-").replace("--", "-")


def _mass_key(mass: float, cg_x: float) -> str:
    return f"{mass:.0f}kg" + (f"-cg{cg_x * 1e3:+.0f}mm" if cg_x else "")


# ============================================================================ more landing conditions


CaseBuilder = Callable[["CertificationSettings", float, float, str], "list[CaseSpec]"]
CheckBuilder = Callable[["CaseSpec", DropMetrics, "CertificationSettings"], "list[Check]"]


@dataclass(frozen=True)
class LandingCondition:
    """A landing condition added to every certification run (:func:`register_landing_condition`).

    Attributes
    ----------
    rule : str
        Its paragraph's key (e.g. ``"CS 27.725(x)"``), not one of :data:`RULES`.
    paragraph : str
        The paragraph as the report quotes it.
    cases : callable
        ``cases(settings, mass, cg_x, weight) -> list[CaseSpec]``: its drops at one weight
        (mass [kg], CG [m], ``weight`` as :func:`weight_points` names it), each spec's ``rule``
        this condition's. A module-level function.
    checks : callable, optional
        ``checks(spec, metrics, settings) -> list[Check]``: limits of its own, judged besides
        the failure strain and, with both skids on the ground, the clearance.
    planned_drops : int
        Drops per weight point (the progress bar's plan).
    """

    rule: str
    paragraph: str
    cases: CaseBuilder
    checks: CheckBuilder | None = None
    planned_drops: int = 1

    def __post_init__(self) -> None:
        if not isinstance(self.rule, str) or not self.rule.strip():
            raise ValueError(f"rule must be a non-empty string, got {self.rule!r}")
        if self.rule in RULES:
            raise ValueError(f"rule {self.rule!r} is built in (one of {', '.join(RULES)}); name a new paragraph")
        if not callable(self.cases) or (self.checks is not None and not callable(self.checks)):
            raise TypeError(f"landing condition {self.rule!r}: cases (and checks, if given) must be callables")
        check_range(planned_drops=self.planned_drops, low=0)


_REGISTERED: Registry[LandingCondition] = Registry("landing condition", LandingCondition, key="rule")


def register_landing_condition(condition: LandingCondition) -> LandingCondition:
    """Add ``condition`` to every later :func:`certify` run (its cases after the built-in
    ones at each weight), to the report's rules and to the progress plan (the same condition
    twice is a no-op; another of a taken rule is an error)."""
    return _REGISTERED.register(condition)


def unregister_landing_condition(rule: str) -> None:
    """Remove the registered landing condition of paragraph ``rule`` (no-op if there is none)."""
    _REGISTERED.unregister(rule)


def registered_landing_conditions() -> tuple[LandingCondition, ...]:
    """The registered landing conditions, in registration order."""
    return _REGISTERED.entries()


def all_rules() -> dict[str, str]:
    """Every paragraph a run may cite: :data:`RULES`, then the registered conditions'."""
    return {**RULES, **{c.rule: c.paragraph for c in _REGISTERED.entries()}}


def rule_paragraph(rule: str) -> str:
    """The quoted paragraph of ``rule`` (built in or registered)."""
    rules = all_rules()
    if rule not in rules:
        raise KeyError(f"no paragraph {rule!r}; known: {', '.join(rules)}")
    return rules[rule]


def rule_label(rule: str) -> str:
    """How tables name a paragraph: a built-in one as "FAR 27.725", a registered one by its key."""
    return f"FAR {rule}" if rule in RULES else rule


def _registered_cases(settings: CertificationSettings, mass: float, cg_x: float, weight: str) -> list[CaseSpec]:
    out = []
    for condition in _REGISTERED.entries():
        for spec in condition.cases(settings, mass, cg_x, weight):
            if not isinstance(spec, CaseSpec) or spec.rule != condition.rule:
                raise ValueError(f"landing condition {condition.rule!r}: its cases must be CaseSpecs of rule "
                                 f"{condition.rule!r}, got {spec!r}")
            out.append(spec)
    return out


# ============================================================================ running


MARGIN_RULES = ("27.725", "27.501(b)", "27.727")
"""Cases whose margin of safety is judged: the vertical landings, which load the gear as
its pushover to failure (δ_U) does. The others report it without a verdict."""


def _checks(spec: CaseSpec, metrics: DropMetrics, settings: CertificationSettings,
            history: DropHistory) -> tuple[Check, ...]:
    """The limits that apply to one case."""
    from mjgear.simulation.metrics import failure_strain_ratio

    checks = [Check("failure_strain_ratio", failure_strain_ratio(history), "<", 1.0, "-",
                    "no tube at its material's failure strain (every hinge and element edge, each against its "
                    "own material's)")]
    if spec.case.ground_under == "both":
        checks.append(Check("clearance", metrics.clearance, ">", 0.0, "m", "the fuselage must not reach the ground"))
    if spec.rule in MARGIN_RULES and math.isfinite(metrics.margin_of_safety) and spec.case.side_speed == 0.0:
        checks.append(Check("margin_of_safety", metrics.margin_of_safety, ">=", 0.0, "-",
                            "27.727: no collapse (compression below the pushover's δ_U)" if spec.rule == "27.727"
                            else "compression below the pushover's δ_U"))
    if settings.limit_load_factor is not None and spec.rule in ("27.725", "27.501(b)"):
        checks.append(Check("load_factor", metrics.load_factor, "<=", settings.limit_load_factor, "-",
                            "27.473: the declared limit landing load factor"))
    if settings.paper_limits and spec.rule == "27.725" and spec.title == "limit drop, level":
        checks += [Check("clearance", metrics.clearance, ">=", 0.370, "m", "paper: level limit drop"),
                   Check("delta_deflection", metrics.delta_deflection, "<=", 0.025, "m", "paper: level limit drop"),
                   Check("max_strain", metrics.max_strain, "<=", 0.022, "-", "paper: level limit drop")]
    for rule, metric, upper in settings.case_limits:
        if rule == spec.rule:
            value = residual_deflection(metrics) if metric == "residual_deflection" else metrics.value(metric)
            checks.append(Check(metric, value, "<=", upper, _limit_unit(metric), f"settings: {rule} limit"))
    condition = _REGISTERED.get(spec.rule)
    if condition is not None and condition.checks is not None:
        checks += list(condition.checks(spec, metrics, settings))
    return tuple(checks)


def _run(design: GearDesign, spec: CaseSpec, failure_deflection: float, keep: bool,
         settings: CertificationSettings) -> CaseOutcome:
    """Drop one case and judge it (``keep``: hold on to its DropResult)."""
    result = drop(replace(design, mass=spec.mass, cg_x=spec.cg_x), spec.case, failure_deflection=failure_deflection)
    return CaseOutcome(spec=spec, case=spec.case, metrics=result.metrics,
                       checks=_checks(spec, result.metrics, settings, result.history),
                       result=result if keep else None)


def _critical(outcomes: list[CaseOutcome]) -> tuple[float, float]:
    """The attitude (pitch, roll) [rad] of the limit drops most critical for the gear: a
    failed landing first, then the largest strain (the energy absorbed in the tubes), ties
    broken by the load factor."""
    worst = max(outcomes, key=lambda o: (o.metrics.failed, o.metrics.max_strain, o.metrics.load_factor))
    return worst.case.pitch, worst.case.roll


def _first_failure(history: DropHistory) -> int:
    """The first sample by which a tube has reached its failure strain, at a hinge or an
    element edge (:func:`mjgear.simulation.metrics.failure_strain_ratio`); the record's length if none
    does. A bisection: the ratio over the first n samples grows with n."""
    from mjgear.simulation.metrics import failure_strain_ratio

    size = history.time.size

    def failed_by(n: int) -> bool:
        return failure_strain_ratio(history, np.arange(size) < n) >= 1.0

    if not failed_by(size):
        return size
    low, high = 1, size  # failed_by(high); the first sample alone has not failed
    while high - low > 1:
        middle = (low + high) // 2
        low, high = (low, middle) if failed_by(middle) else (middle, high)
    return high - 1


def _reaction_record(history: DropHistory) -> tuple[DropHistory, float, bool]:
    """A one-skid drop's record up to the left skid's peak CFC 60 reaction before any tube
    reaches its failure strain: the rule's load condition, or the most the gear carried on
    one skid. Beyond the peak the fuselage rolls on towards the other side, where the
    rule's hypothetical ground would meet the other skid. Returns the record (ONE_SKID_PAD
    samples after the peak, marked as unloading, so that the metrics' maxima end at the
    peak and the filter's end effects fall past it), that peak [N], and whether a tube
    failed later in the run (the peak is then the gear's one-skid capacity)."""
    dt = float(history.time[1] - history.time[0])
    force = cfc_filter(history.ground_force_left, dt)
    size = history.time.size
    intact = _first_failure(history)
    peak = int(np.argmax(force[: max(intact, 1)]))
    n = min(max(peak + 1 + ONE_SKID_PAD, 16), intact, size) if intact > peak + 1 else min(max(peak + 1, 16), size)
    history = replace(history.first_samples(n), phase=(np.arange(n) > peak).astype(np.int8),
                      settled_corner_height=np.full(4, np.nan))
    return history, float(force[peak]), intact < size


def one_skid_mass_factor(design: GearDesign) -> float:
    """The factor k on the fuselage's mass and inertias that makes its effective mass at
    one skid, 1/(1/(k m) + y²/(k I_xx)) with y = tread/2 the skid's offset from the CG,
    equal to m/2, each skid's share in a level landing: k = ½ (1 + m y²/I_xx) [-]."""
    y = 0.5 * design.tread
    return 0.5 * (1.0 + design.mass * y**2 / design.inertia_xx)


def search_mass_factor(reaction: Callable[[float], tuple[float, bool, Any]], k: float,
                       target: float) -> tuple[list[tuple[float, float, bool, Any]], str]:
    """Find the mass factor k whose peak reaction is ``target`` within ONE_SKID_TOLERANCE.

    ``reaction(k)`` runs a drop and returns (peak reaction [N], whether a tube failed in the
    run, anything to keep). The search starts at ``k``. Once a target is bracketed it is a
    secant between the closest runs on either side. Before that it follows the local slope
    of peak against k, or √k scaling where there is none. Each step is kept within half and
    twice the last k, and at most ONE_SKID_MAX_FACTOR; at most ONE_SKID_ITERATIONS runs.

    Returns every run (k, peak, failed, kept), in order, and why the search stopped:
    ``reached``, ``capacity`` (a larger k no longer raises the reaction, and it is still
    short of the target), ``largest factor`` or ``iterations``.
    """
    runs: list[tuple[float, float, bool, Any]] = []
    for _ in range(ONE_SKID_ITERATIONS):
        peak, failed, kept = reaction(k)
        runs.append((k, peak, failed, kept))
        if abs(peak / target - 1.0) <= ONE_SKID_TOLERANCE:
            return runs, "reached"
        below = [r for r in runs if r[1] < target]
        above = [r for r in runs if r[1] > target]
        if below and above:  # bracketed: secant between the closest on either side
            (k0, p0), (k1, p1) = max(below, key=lambda r: r[1])[:2], min(above, key=lambda r: r[1])[:2]
            k = k0 + (target - p0) * (k1 - k0) / (p1 - p0)
        elif len(runs) >= 2:
            (k0, p0), (k1, p1) = sorted((r[:2] for r in runs[-2:]), key=lambda r: r[0])
            slope = (p1 - p0) / (k1 - k0) if k1 != k0 else 0.0
            if slope * k1 > ONE_SKID_TOLERANCE * p1:  # the reaction still grows with the mass
                k = runs[-1][0] + (target - runs[-1][1]) / slope
            elif not above:
                return runs, "capacity"  # a heavier fuselage no longer loads the skid more
            else:
                k = runs[-1][0] * (target / runs[-1][1]) ** 2
        else:
            k = k * (target / max(peak, 1.0)) ** 2  # the reaction grows about as √k below yield
        k = float(np.clip(k, 0.5 * runs[-1][0], min(2.0 * runs[-1][0], ONE_SKID_MAX_FACTOR)))
        if k == runs[-1][0]:
            return runs, "largest factor"
    return runs, "iterations"


def one_skid_case(design: GearDesign, settings: CertificationSettings, level: CaseOutcome,
                  failure_deflection: float, keep: bool) -> CaseOutcome:
    """FAR 27.501(e) at the level landing's weight and sink speed: the left skid alone on
    the ground. Landing on one skid, the fuselage rolls and meets that skid with less than
    half its mass; the rule asks for the level landing's reaction on that side, so the
    fuselage's mass and inertias are scaled by k (:func:`one_skid_mass_factor`, then a
    secant search on k, at most ONE_SKID_ITERATIONS drops) until the skid's peak CFC 60
    vertical reaction before any tube fails is the level landing's left-skid peak within
    ONE_SKID_TOLERANCE. The record, and every metric, ends at that peak: the rule's load
    condition (beyond it the fuselage rolls on towards the other side, where the rule's
    hypothetical ground would meet the other skid). If the tubes fail first the case fails:
    the gear cannot carry the rule's load on one skid."""
    if level.result is None:
        raise ValueError("the one-skid case needs the level landing's history (run with keep=True).")
    level_history = level.result.history
    dt = float(level_history.time[1] - level_history.time[0])
    target = float(cfc_filter(level_history.ground_force_left, dt).max())
    gear = replace(design, mass=level.spec.mass, cg_x=level.spec.cg_x)
    spec = CaseSpec(key=f"501e-one-skid-{_mass_key(level.spec.mass, level.spec.cg_x)}",
                    title="one-skid landing (left)", rule="27.501(e)", mass=level.spec.mass, cg_x=level.spec.cg_x,
                    weight=level.spec.weight, case=replace(level.case, ground_under="left", unload=False,
                                                           duration=ONE_SKID_DURATION),
                    how="the level limit drop with ground under the left skid only, the fuselage's mass and "
                        "inertias scaled until that skid's peak vertical reaction is the level landing's "
                        f"({target / 1e3:.1f} kN)")

    # the record needs to pass the skid's peak only: twice the level landing's time of peak
    # to start with, doubled while the peak falls at the record's end
    level_force = cfc_filter(level_history.ground_force_left, dt)
    first_duration = min(ONE_SKID_DURATION, 2.0 * float(level_history.time[int(np.argmax(level_force))]) + 0.02)

    def reaction(k: float) -> tuple[float, bool, tuple[DropResult, DropMetrics]]:
        scaled = replace(gear, mass=k * gear.mass, inertia_xx=k * gear.inertia_xx, inertia_yy=k * gear.inertia_yy,
                         inertia_zz=k * gear.inertia_zz)
        duration = first_duration
        while True:
            with warnings.catch_warnings():  # the search cuts its drops on purpose (at the peak it seeks)
                warnings.simplefilter("ignore", TruncatedImpactWarning)
                result = drop(scaled, replace(spec.case, duration=duration), failure_deflection=failure_deflection)
            force = cfc_filter(result.history.ground_force_left, dt)
            if int(np.argmax(force)) < force.size - ONE_SKID_PAD or duration >= ONE_SKID_DURATION:
                break
            duration = min(2.0 * duration, ONE_SKID_DURATION)
        history, peak, failed = _reaction_record(result.history)
        metrics = compute_metrics(history, failure_deflection=failure_deflection, belly_ground=False)
        return peak, failed, (replace(result, metrics=metrics, history=history), metrics)

    found, stop = search_mass_factor(reaction, one_skid_mass_factor(gear), target)
    runs = [(k, peak, failed, *extra) for k, peak, failed, extra in found]
    k, peak, failed, result, metrics = min(runs, key=lambda r: abs(r[1] / target - 1.0))
    ratio = peak / target
    notes = [f"fuselage mass and inertias × {k:.3f}: the left skid's peak reaction {peak / 1e3:.1f} kN is {ratio:.3f} × "
             f"the level landing's {target / 1e3:.1f} kN ({len(runs)} drops); the load factor is of the scaled weight",
             "the record ends at the left skid's peak reaction (the rule's load); no residual deflection and no "
             "clearance verdict (there is no ground under the right side)"]
    if ratio < 1.0 - ONE_SKID_TOLERANCE:
        capacity = max(r[1] for r in runs)
        why = {"capacity": "however heavy the fuselage: the one-skid mechanism's collapse load",
               "largest factor": f"up to the largest mass factor, {ONE_SKID_MAX_FACTOR:g}",
               "iterations": f"in {len(runs)} drops"}.get(stop, stop)
        if any(r[2] for r in runs):
            why += " (a tube reached its failure strain later in the drop)"
        notes.append(f"the gear carried at most {capacity / 1e3:.1f} kN on one skid, {capacity / target:.2f} × the "
                     f"rule's load, {why}")
    elif ratio > 1.0 + ONE_SKID_TOLERANCE:
        notes.append(f"the search ended above the rule's load ({stop}); the case is judged at {ratio:.3f} × it")
    checks = _checks(spec, metrics, settings, result.history) + (
        Check("reaction_ratio", ratio, ">=", 1.0 - ONE_SKID_TOLERANCE, "-",
              "27.501(e)(1): the level landing's vertical load on the contact side"),)
    return CaseOutcome(spec=spec, case=result.case, metrics=metrics, checks=checks, notes=tuple(notes),
                       result=result if keep else None)


Progress = Callable[[str, int, int], None]


def weight_points(settings: CertificationSettings) -> list[tuple[str, float]]:
    """(which, mass [kg]) the cases run at: the minimum and the maximum, or one if equal."""
    low, high = settings.weights
    return [("minimum", low), ("maximum", high)] if low != high else [("minimum and maximum", low)]


def planned_drops(settings: CertificationSettings) -> int:
    """The drops a run takes, the one-skid searches counted at three each and the registered
    landing conditions at their plan (progress total)."""
    per_point = len(settings.attitudes) + 2 + 3 + 3 + sum(c.planned_drops for c in _REGISTERED.entries())
    return per_point * len(weight_points(settings)) * max(1, len(settings.cg_positions))


def certify(design: GearDesign, settings: CertificationSettings | None = None, *,
            progress: Progress | None = None, keep_results: bool = True) -> Certification:
    """Run every landing condition of the module docstring and judge each.

    Parameters
    ----------
    design : GearDesign
    settings : CertificationSettings, optional
        Default: :meth:`CertificationSettings.for_design`.
    progress : callable, optional
        ``progress(case_title, done, total)`` after each case.
    keep_results : bool
        Keep each case's DropResult (histories, for the report's plots).
    """
    from mjgear.analyses.pushover import gear_failure_point

    start = time.perf_counter()
    from mjgear.gear.deck import GearDeck

    if not isinstance(design, (GearDesign, GearDeck)):
        raise TypeError(f"design must be a GearDesign or a GearDeck; got {type(design).__name__} {design!r:.60}.")
    if settings is not None and not isinstance(settings, CertificationSettings):
        raise TypeError(f"settings must be a CertificationSettings (CertificationSettings.for_design(design, ...)); got "
                        f"{type(settings).__name__} {settings!r:.60}.")
    settings = settings or CertificationSettings.for_design(design)
    total = planned_drops(settings)
    done = 0

    def tick(title: str, drops: int = 1) -> None:
        nonlocal done
        done += drops
        if progress is not None:
            progress(title, min(done, total), total)

    if progress is not None:
        progress("pushover of the gear to failure (δ_U)", 0, total)
    failure_deflection, failure_load = gear_failure_point(design, friction=settings.friction)
    outcomes: list[CaseOutcome] = []
    critical_attitudes: dict[str, str] = {}
    cgs = settings.cg_positions or (design.cg_x,)
    for cg_x in cgs:
        for weight, mass in weight_points(settings):
            limits = []
            for spec in limit_cases(settings, mass, cg_x, weight):
                limits.append(_run(design, spec, failure_deflection, True, settings))
                tick(f"{spec.title}, {mass:.0f} kg")
            critical = _critical(limits)
            critical_attitudes[f"{mass:.0f}kg, cg {cg_x:.3f} m"] = attitude_name(*critical)
            level = limits[0]
            level_b = replace(level, spec=replace(level.spec, key=level.spec.key.replace("725-", "501b-"),
                                                  title="level landing", rule="27.501(b)",
                                                  how=level.spec.how + " (the level limit drop's reactions)"))
            level_b = replace(level_b, checks=_checks(level_b.spec, level.metrics, settings, level.result.history))
            outcomes += [replace(o, result=o.result if keep_results else None) for o in limits]
            outcomes.append(replace(level_b, result=None))
            for spec in reserve_cases(settings, mass, cg_x, weight, critical):
                outcomes.append(_run(design, spec, failure_deflection, keep_results, settings))
                tick(f"{spec.title}, {mass:.0f} kg")
            for spec in ground_load_cases(settings, mass, cg_x, weight):
                outcomes.append(_run(design, spec, failure_deflection, keep_results, settings))
                tick(f"{spec.title}, {mass:.0f} kg")
            outcomes.append(one_skid_case(design, settings, level, failure_deflection, keep_results))
            tick(f"one-skid landing, {mass:.0f} kg", 3)  # counted as planned: 1 to ONE_SKID_ITERATIONS drops
            for spec in _registered_cases(settings, mass, cg_x, weight):
                outcomes.append(_run(design, spec, failure_deflection, keep_results, settings))
                tick(f"{spec.title}, {mass:.0f} kg")
    if progress is not None and done < total:
        progress("done", total, total)  # fewer drops than planned (a level critical attitude, a short search)
    return Certification(design=design, settings=settings, outcomes=tuple(outcomes),
                         failure_deflection=failure_deflection, critical_attitudes=critical_attitudes,
                         wall_time=time.perf_counter() - start, failure_load=failure_load)

