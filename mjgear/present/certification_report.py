"""A certification run's report on disk: ``certification.json``, ``certification.csv``, a
Markdown and a self-contained HTML report (plots embedded), and the plots.

``mjgear certify DESIGN -o DIR`` writes it; from Python::

    from mjgear.certify.certification import certify
    from mjgear.present.certification_report import write_certification
    write_certification(certify(design), "out/certify/my-gear")
"""

from __future__ import annotations

import base64
import html
import math
from pathlib import Path

from mjgear.certify.certification import CaseOutcome, Certification, Check, residual_deflection, rule_label
from mjgear.simulation.metrics import member_title
from mjgear.units import INCH, MICROSTRAIN_PER_STRAIN, MM_PER_M

COLUMNS = ("case", "rule", "weight", "load factor", "worst strain [µε]", "where", "clearance [mm]",
           "residual [mm]", "MS deflection δ_U/δ−1", "MS load F_U/(1.5F)−1", "verdict")
"""The compliance table's columns."""

GOVERNING_TITLES = {
    "failure_strain_ratio": "failure strain (worst strain / failure strain < 1)",
    "clearance": "fuselage above the ground (clearance > 0)", "margin_of_safety": "margin of safety ≥ 0",
    "load_factor": "declared limit load factor", "reaction_ratio": "27.501(e): the one-skid reaction",
    "paper_clearance": "paper: clearance ≥ 370 mm", "paper_delta_deflection": "paper: Δδ ≤ 25 mm",
    "paper_max_strain": "paper: strain ≤ 22,000 µε",
}


def governing_title(key: str) -> str:
    """A governing limit in words (a limit of the settings' ``case_limits`` by its metric)."""
    return GOVERNING_TITLES.get(key, f"{key.replace('_', ' ')} (a limit of the settings)")


def _number(value: float, scale: float = 1.0, digits: int = 1, thousands: bool = False) -> str:
    if not math.isfinite(value):
        return "n/a"
    return f"{value * scale:,.{digits}f}" if thousands else f"{value * scale:.{digits}f}"


NEGATED = {"<=": ">", "<": "≥", ">=": "<", ">": "≤"}
"""The relation a failed check's value is in."""

SHOWN_SENSE = {"<=": "≤", "<": "<", ">=": "≥", ">": ">"}

VERDICT_WORDS = {
    "failure_strain_ratio": "a tube at its failure strain",
    "reaction_ratio": "one-skid load not reached (the search fell short; not a structural failure)",
    "margin_of_safety": "margin of safety below 0",
    "load_factor": "above the declared limit load factor",
    "clearance": "the fuselage reaches the ground",
    "residual_deflection": "permanent set above its limit",
}
"""What a failed check means, as the verdict says it."""


def _check_text(check: Check) -> str:
    """``name value relation limit unit (source)``: a failed check shows the relation its value
    is in and the one it must be in (so that no rounding reads "1.000 < 1.000")."""
    scale, unit = {"m": (MM_PER_M, " mm"), "-": (1.0, "")}.get(check.unit, (1.0, f" {check.unit}"))
    if check.name == "max_strain":
        scale, unit = MICROSTRAIN_PER_STRAIN, " µε"
    digits = 3 if check.name.endswith("_ratio") else 0 if unit == " µε" else 2 if not unit else 1
    value = _number(check.value, scale, digits, thousands=True)
    limit = _number(check.limit, scale, digits, thousands=True)
    name = check.name.replace("_", " ")
    if check.passed:
        return f"{name} {value} {SHOWN_SENSE[check.sense]} {limit}{unit} ({check.source})"
    relation = NEGATED[check.sense] if math.isfinite(check.value) else "is"
    return (f"{name} {value} {relation} {limit}{unit}, must be {SHOWN_SENSE[check.sense]} {limit}{unit} "
            f"({check.source})")


def verdict(outcome: CaseOutcome) -> str:
    """PASS, or FAIL with what failed."""
    if outcome.passed:
        return "PASS"
    failed = [VERDICT_WORDS.get(c.name, f"{c.name.replace('_', ' ')} above its limit") for c in outcome.checks
              if not c.passed]
    if outcome.metrics.failed and VERDICT_WORDS["failure_strain_ratio"] not in failed:
        failed.insert(0, "landing failed")
    return "FAIL: " + "; ".join(failed)


def table_rows(certification: Certification) -> list[tuple[str, ...]]:
    """The compliance table (display units), a row per case."""
    rows = []
    for o in certification.outcomes:
        m = o.metrics
        residual = residual_deflection(m)
        rows.append((
            o.spec.title, rule_label(o.spec.rule), f"{o.spec.mass:.0f} kg ({o.spec.weight})"
            + (f", cg {o.spec.cg_x * MM_PER_M:+.0f} mm" if o.spec.cg_x else ""),
            f"{m.load_factor:.2f}", ("≥ " if m.failed_at_failure_strain else "")
            + _number(m.max_strain, MICROSTRAIN_PER_STRAIN, 0, thousands=True),
            f"{member_title(m.governing_member)}, {m.max_strain_arc_length * MM_PER_M:.0f} mm",
            _number(m.clearance, MM_PER_M, 0) if o.spec.case.ground_under == "both" else "n/a (one skid)",
            _number(residual, MM_PER_M, 1), _number(m.margin_of_safety, 1.0, 2),
            _number(certification.load_margin(o), 1.0, 2), verdict(o),
        ))
    return rows


def _limit_text(metric: str, upper: float) -> str:
    if "strain" in metric:
        return f"{upper * MICROSTRAIN_PER_STRAIN:,.0f} µε"
    return f"{upper * MM_PER_M:.1f} mm" if "deflection" in metric or metric == "clearance" else f"{upper:g}"


def _markdown_table(header: tuple[str, ...], rows: list[tuple[str, ...]]) -> list[str]:
    escape = lambda text: str(text).replace("|", "\\|")  # noqa: E731
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)] + \
        ["| " + " | ".join(escape(c) for c in row) + " |" for row in rows]


def _sections(certification: Certification) -> dict[str, list]:
    """The report's content, shared by the Markdown and the HTML."""
    c, s = certification, certification.settings
    failing = [o for o in c.outcomes if not o.passed]
    summary = (f"**{'COMPLIANT' if c.passed else 'NOT COMPLIANT'}**: {len(c.outcomes) - len(failing)} of "
               f"{len(c.outcomes)} cases pass" + ("" if c.passed else
                                                 f"; failing: {', '.join(f'{o.spec.title} ({o.spec.mass:.0f} kg)' for o in failing)}") + ".")
    setup = [
        f"weights {s.weights[0]:.0f} kg (minimum) and {s.weights[1]:.0f} kg (maximum)"
        + (f"; CG at {', '.join(f'{x * MM_PER_M:+.0f} mm' for x in s.cg_positions)}" if s.cg_positions else
           f"; CG at the design's {c.design.cg_x * MM_PER_M:+.0f} mm"),
        f"limit drop height {s.limit_drop_height / INCH:.1f} in ({s.limit_drop_height * MM_PER_M:.0f} mm), limit lift "
        f"{s.limit_lift_ratio:.3f} W, friction {s.friction:g}",
        f"δ_U = {_number(c.failure_deflection, MM_PER_M, 0)} mm and F_U = {_number(c.failure_load, 1e-3, 1)} kN from "
        "a pushover of the gear to its failure strain. Two margins of safety: by deflection δ_U/δ0 − 1 (δ0 the "
        "case's largest corner compression; judged on the vertical landings, 27.725/727/501(b)) and by load "
        "F_U/(1.5 F) − 1 (F the case's peak ground reaction, 1.5 the ultimate factor of 27.303; reported, not judged: "
        "the gear absorbs its energy by yielding)",
        "a failed landing's figures are those up to its failure (past it the record is not a result)",
        "limits applied to every case: no tube at its failure strain, the fuselage above the ground, margin of "
        "safety ≥ 0" + ("" if s.limit_load_factor is None else
                        f"; limit cases: load factor ≤ {s.limit_load_factor:g} (declared, 27.473)")
        + ("; the level limit drop also against the paper's design limits" if s.paper_limits else "")
        + "".join(f"; {rule} cases: {metric.replace('_', ' ')} ≤ {_limit_text(metric, upper)} (settings)"
                  for rule, metric, upper in s.case_limits),
        f"{len(c.outcomes)} cases in {c.wall_time:.0f} s",
    ]
    governing = []
    for key, o in c.governing().items():
        check = next(ch for ch in o.checks
                     if (f"paper_{ch.name}" if ch.source.startswith("paper") else ch.name) == key)
        governing.append((governing_title(key), f"{o.spec.title}, {o.spec.mass:.0f} kg", rule_label(o.spec.rule),
                          _check_text(check)))
    critical = [(key, name) for key, name in c.critical_attitudes.items()]
    cases = [(o.spec.title, f"{o.spec.mass:.0f} kg", rule_label(o.spec.rule), o.spec.how,
              "; ".join([*o.notes, *(_check_text(ch) for ch in o.checks)])) for o in c.outcomes]
    known = c.rules
    order = list(known)
    rules = sorted({o.spec.rule for o in c.outcomes}, key=lambda r: order.index(r) if r in order else len(order))
    return {"summary": summary, "setup": setup, "governing": governing, "critical": critical, "cases": cases,
            "rules": [(rule_label(r), known.get(r, "(not registered in this session)")) for r in rules]}


PLOTS = (("certification_cases.png", "Every case: load factor and worst strain (green passes, red fails)"),
         ("certification_attitudes.png", "FAR 27.725: the attitude sweep at each weight"),
         ("certification_strain.png", "The strains along the four half members in the case nearest its failure strain"))


def markdown(certification: Certification) -> str:
    """The Markdown report (plots linked as the PNGs beside it)."""
    sec = _sections(certification)
    lines = [f"# Landing-gear certification: {certification.design.name}", "", sec["summary"], ""]
    lines += [f"- {item}" for item in sec["setup"]] + ["", "## Compliance", ""]
    lines += _markdown_table(COLUMNS, table_rows(certification))
    lines += ["", "## Governing cases", ""] + _markdown_table(("limit", "case", "rule", "check"), sec["governing"])
    lines += ["", "## Critical FAR 27.725 attitude (largest strain)", ""]
    lines += _markdown_table(("weight, CG", "attitude"), sec["critical"])
    lines += ["", "## Plots", ""] + [f"![{title}]({name})" for name, title in PLOTS] + ["", "## How each case is run", ""]
    lines += _markdown_table(("case", "weight", "rule", "how", "notes and checks"), sec["cases"])
    lines += ["", "## Rules", ""] + [f"- **{rule}**: {text}" for rule, text in sec["rules"]] + [""]
    return "\n".join(lines)


def html_report(certification: Certification, directory: Path) -> str:
    """The same report as one self-contained HTML page (plots embedded as base64 PNG)."""
    sec = _sections(certification)
    e = html.escape

    def table(header, rows, verdicts: bool = False) -> str:
        head = "".join(f"<th>{e(h)}</th>" for h in header)
        body = []
        for row in rows:
            cells = []
            for k, cell in enumerate(row):
                style = ""
                if verdicts and k == len(row) - 1:
                    style = ' class="pass"' if cell == "PASS" else ' class="fail"'
                cells.append(f"<td{style}>{e(str(cell))}</td>")
            body.append("<tr>" + "".join(cells) + "</tr>")
        return f"<table><tr>{head}</tr>{''.join(body)}</table>"

    images = []
    for name, title in PLOTS:
        path = directory / name
        if path.exists():
            data = base64.b64encode(path.read_bytes()).decode("ascii")
            images.append(f'<figure><img alt="{e(title)}" src="data:image/png;base64,{data}">'
                          f"<figcaption>{e(title)}</figcaption></figure>")
    summary = e(sec["summary"]).replace("**", "")
    parts = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        f"<title>Certification: {e(certification.design.name)}</title>",
        "<style>body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em}"
        "table{border-collapse:collapse;margin:1em 0;font-size:90%}td,th{border:1px solid #bbb;padding:3px 6px;"
        "text-align:left;vertical-align:top}th{background:#eee}.pass{background:#d9f2d9}.fail{background:#f7d4d4}"
        "img{max-width:100%}</style></head><body>",
        f"<h1>Landing-gear certification: {e(certification.design.name)}</h1>",
        f"<p><strong>{summary}</strong></p>",
        "<ul>" + "".join(f"<li>{e(item)}</li>" for item in sec["setup"]) + "</ul>",
        "<h2>Compliance</h2>", table(COLUMNS, table_rows(certification), verdicts=True),
        "<h2>Governing cases</h2>", table(("limit", "case", "rule", "check"), sec["governing"]),
        "<h2>Critical FAR 27.725 attitude (largest strain)</h2>", table(("weight, CG", "attitude"), sec["critical"]),
        "<h2>Plots</h2>", *images,
        "<h2>How each case is run</h2>", table(("case", "weight", "rule", "how", "notes and checks"), sec["cases"]),
        "<h2>Rules</h2><ul>" + "".join(f"<li><strong>{e(r)}</strong>: {e(t)}</li>" for r, t in sec["rules"]) + "</ul>",
        "</body></html>",
    ]
    return "\n".join(parts)


CSV_COLUMNS = ("key", "case", "rule", "weight", "mass_kg", "cg_x_m", "sink_speed_m_s", "lift_ratio", "friction",
               "pitch_rad", "roll_rad", "forward_speed_m_s", "side_speed_m_s", "ground_under", "load_factor",
               "max_strain", "governing_member", "max_strain_arc_length_m", "clearance_m", "deflection_fwd_m",
               "deflection_rear_m", "delta_deflection_m", "residual_deflection_m", "margin_of_safety",
               "load_margin_of_safety", "passed",
               "failed_checks", "failure")
"""``certification.csv``: a row per case, SI units in the column names."""


def csv_rows(certification: Certification) -> list[tuple]:
    rows = []
    for o in certification.outcomes:
        m, c = o.metrics, o.case
        residual = residual_deflection(m)
        rows.append((o.spec.key, o.spec.title, o.spec.rule, o.spec.weight, o.spec.mass, o.spec.cg_x, c.sink_speed,
                     c.lift_ratio, c.friction, c.pitch, c.roll, c.forward_speed, c.side_speed, c.ground_under,
                     m.load_factor, m.max_strain, m.governing_member, m.max_strain_arc_length, m.clearance,
                     m.deflection_fwd, m.deflection_rear, m.delta_deflection, residual, m.margin_of_safety,
                     certification.load_margin(o), int(o.passed), ";".join(ch.name for ch in o.checks if not ch.passed), m.failure))
    return rows


def write_certification(certification: Certification, directory: str | Path, *, plots: bool = True) -> list[Path]:
    """Write the report to ``directory`` (created if needed), each file atomically; returns the paths."""
    from mjgear import __version__, io

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = [io.write_json(directory / "certification.json", certification.to_dict())]
    written.append(io.write_csv(directory / "certification.csv", CSV_COLUMNS, csv_rows(certification), comments=(
        f"mjgear {__version__} certification of {certification.design.name}", "SI units (in the column names)")))
    if plots:
        from mjgear.present.plots import plot_certification

        written += plot_certification(certification, directory)
    with io.atomic_open(directory / "certification.md", "w", encoding="utf-8") as handle:
        handle.write(markdown(certification))
    with io.atomic_open(directory / "certification.html", "w", encoding="utf-8") as handle:
        handle.write(html_report(certification, directory))
    written += [directory / "certification.md", directory / "certification.html"]
    return written
