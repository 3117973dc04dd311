"""A certification's mesh check: its governing cases on three meshes, each limit's verdict on each.

A certification verdict is only a result if it holds under refinement. For every case that
governs a limit (:meth:`mjgear.certify.certification.Certification.governing`), the drop is run again
on meshes 2 and 4 times finer and at half the step (:func:`mjgear.convergence`), and every
limit of that case is judged again on each mesh's metrics, as the certification judged the
default mesh. The one-skid case is left out: its limit is the reaction of a mass search, not
of one drop (its strains are judged in its own drops). δ_U (the margin of safety's pushover)
is the certification's, on the default mesh.

``mjgear certify --check-mesh`` prints the verdicts and writes ``mesh_study.json`` and a
``convergence-<case>.png`` per case (:func:`mjgear.present.plots.plot_convergence`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

from mjgear.certify.certification import CaseOutcome, Certification, _checks, _finite


@dataclass(frozen=True, eq=False)
class CaseMeshCheck:
    """One governing case on three meshes.

    Attributes
    ----------
    outcome : CaseOutcome
        The case as the certification ran it.
    governs : tuple of str
        The limits it governs (check names; ``paper_…`` for the paper's).
    study : ConvergenceResult
    verdicts : dict of str -> tuple of bool
        Per check (:func:`check_key`), whether it holds on each mesh (coarse to fine).
    values : dict of str -> tuple of float
        Per check, its value on each mesh (SI, as the check's unit).
    """

    outcome: CaseOutcome
    governs: tuple[str, ...]
    study: Any = field(repr=False)
    verdicts: dict[str, tuple[bool, ...]] = field(repr=False)
    values: dict[str, tuple[float, ...]] = field(repr=False)

    @property
    def holds(self) -> bool:
        """Every limit of the case holds on every mesh."""
        return all(all(v) for v in self.verdicts.values())

    def to_dict(self) -> dict[str, Any]:
        spec = self.outcome.spec
        return {
            "key": spec.key, "title": spec.title, "rule": spec.rule, "mass": spec.mass, "governs": list(self.governs),
            "holds_on_all_meshes": self.holds,
            "checks": [{"name": check_key(c), "sense": c.sense, "limit": c.limit, "unit": c.unit, "source": c.source,
                        "values": [_finite(v) for v in self.values[check_key(c)]],
                        "passed": list(self.verdicts[check_key(c)])}
                       for c in self.outcome.checks],
            "study": self.study.to_dict(),
        }


def check_key(check) -> str:
    """A check's name, ``paper_<name>`` for the paper's limits (as
    :meth:`~mjgear.certify.certification.Certification.governing` keys them)."""
    return f"paper_{check.name}" if check.source.startswith("paper") else check.name


def governing_cases(certification: Certification) -> dict[str, tuple[CaseOutcome, tuple[str, ...]]]:
    """The cases that govern a limit, by case key, with the limits each governs (the one-skid
    case left out)."""
    cases: dict[str, tuple[CaseOutcome, list[str]]] = {}
    for limit, outcome in certification.governing().items():
        if outcome.spec.rule == "27.501(e)":
            continue
        cases.setdefault(outcome.spec.key, (outcome, []))[1].append(limit)
    return {key: (outcome, tuple(limits)) for key, (outcome, limits) in cases.items()}


def certification_mesh_check(certification: Certification, *,
                             progress: Callable[[str], None] | None = None) -> list[CaseMeshCheck]:
    """Every governing case (:func:`governing_cases`) on three meshes, its limits judged on each."""
    from mjgear.simulation.convergence import convergence

    checks = []
    for key, (outcome, governs) in governing_cases(certification).items():
        spec = outcome.spec
        design = replace(certification.design, mass=spec.mass, cg_x=spec.cg_x)
        study = convergence(design, spec.case, failure_deflection=certification.failure_deflection,
                            coarse=outcome.result,
                            progress=None if progress is None else
                            (lambda done, total, what, title=spec.title: progress(f"{title}: {done}/{total} {what}")))
        per_mesh = [{check_key(c): c for c in _checks(spec, d.metrics, certification.settings, d.history)}
                    for d in study.drops[:3]]
        names = [check_key(c) for c in outcome.checks]
        # a limit a refined mesh cannot judge (a margin of safety that is not finite there) does not hold
        verdicts = {n: tuple(bool(mesh[n].passed) if n in mesh else False for mesh in per_mesh) for n in names}
        values = {n: tuple(float(mesh[n].value) if n in mesh else float("nan") for mesh in per_mesh) for n in names}
        checks.append(CaseMeshCheck(outcome=outcome, governs=governs, study=study, verdicts=verdicts, values=values))
    return checks


__all__ = ["CaseMeshCheck", "certification_mesh_check", "governing_cases"]
