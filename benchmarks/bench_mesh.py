"""Mesh convergence of the figures a design is judged by (issue #25): ``make bench-mesh``.

Each design is dropped (2 m/s, L = 2/3, friction 0.35, level; its own mass) on the default
mesh and on meshes 2 and 4 times finer, and on the default mesh at half the step
(:func:`mjgear.convergence`). The table of each metric's values, observed order, converged
value and the default mesh's error against the issue's bars goes to
``docs/mesh-convergence.md``, a figure per design to ``docs/mesh-convergence-<name>.png``.

Designs: the prototype, ``tests/designs/attachment-at-bend-2025kg.toml`` (task 1's optimum
before issue #25), and any design or deck files given on the command line (e.g. the paper
tasks' ``out/optimize/<task>/best_design.toml`` after ``make paper-tasks``).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

from _provenance import environment  # noqa: E402

import mjgear  # noqa: E402
from mjgear.io import atomic_open  # noqa: E402
from mjgear.present.plots import plot_convergence  # noqa: E402

BARS = {
    # issue #25: the default mesh against the mesh-converged value
    "load_factor": ("rel", 0.005), "deflection_fwd": ("rel", 0.01), "deflection_rear": ("rel", 0.01),
    "clearance": ("abs", 1e-3), "max_strain": ("rel", 0.02), "strain_variation": ("rel", 0.03),
    "residual_deflection_fwd": ("rel", 0.02), "residual_deflection_rear": ("rel", 0.02),
}
SCALE = {"load_factor": (1.0, "g", ".4f"), "max_strain": (1e6, "µε", ",.0f"), "strain_variation": (1e6, "µε", ",.0f")}


def _load(path: str):
    from mjgear.cli import _load_design

    return _load_design(path)


def _rows(name: str, study) -> list[str]:
    lines = [f"### {name}", "",
             "| metric | default | h/2 | h/4 | order | converged | error at default | GCI | bar | within |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for metric, m in study.metrics.items():
        scale, unit, fmt = SCALE.get(metric, (1e3, "mm", ".2f"))
        values = [format(scale * v, fmt) for v in m.values]
        order = f"{m.observed_order:.2f}" if m.behaviour == "monotone" else m.behaviour
        kind, bar = BARS.get(metric, ("", float("nan")))
        if kind == "rel":
            error, shown_bar, ok = m.relative_coarse_error, f"{100 * bar:g} %", abs(m.relative_coarse_error) <= bar
            error_text = f"{100 * error:+.2f} %"
        elif kind == "abs":
            error, shown_bar, ok = m.coarse_error, f"{1e3 * bar:g} mm", abs(m.coarse_error) <= bar
            error_text = f"{1e3 * error:+.2f} mm"
        else:
            error_text, shown_bar, ok = f"{100 * m.relative_coarse_error:+.2f} %", "—", None
        lines.append(f"| {metric} [{unit}] | {' | '.join(values)} | {order} | {format(scale * m.extrapolated, fmt)} | "
                     f"{error_text} | {100 * m.relative_gci:.2f} % | {shown_bar} | "
                     f"{'—' if ok is None else ('yes' if ok else '**no**')} |")
    limits = (("clearance", ">=", 0.370, 1e3, "mm"), ("delta_deflection", "<=", 0.025, 1e3, "mm"),
              ("max_strain", "<=", 0.022, 1e6, "µε"))
    checks = []
    for metric, sense, limit, scale, unit in limits:
        values = study.metrics[metric].values
        held = [(v >= limit) if sense == ">=" else (v <= limit) for v in values]
        margin = [(v - limit if sense == ">=" else limit - v) * scale for v in values]
        checks.append(f"{metric} {sense} {scale * limit:g} {unit}: margin " +
                      " / ".join(f"{m:+.1f}" for m in margin) + f" {unit} ({'holds' if all(held) else '**broken**'})")
    lines += ["", "The paper's limits on the three meshes (default / h/2 / h/4): " + "; ".join(checks) + "."]
    times = " / ".join(f"{t:.1f}" for t in study.wall_times)
    lines += ["", f"Wall times (default, h/2, h/4, default at half the step): {times} s; steps "
              f"{' / '.join(f'{d.history.timestep * 1e6:.1f}' for d in study.drops)} µs; energy errors "
              f"{' / '.join(f'{100 * d.metrics.energy_error:.3f}' for d in study.drops)} %.", ""]
    return lines


def _cost(repeats: int) -> list[str]:
    """The reference drop's wall time on the default mesh and on meshes 2 and 4 times finer
    (issue #25's bars: ≤ 3× and ≤ 10× the default's, energy error ≤ 0.1 %), medians of
    ``repeats`` runs interleaved so that the machine's load falls on all alike."""
    import statistics

    from mjgear.gear.geometry import ModelSettings

    design = mjgear.GearDesign.reference()
    times: dict[int, list[float]] = {1: [], 2: [], 4: []}
    errors: dict[int, float] = {}
    for _ in range(repeats):
        for k in times:
            result = mjgear.drop(design, settings=ModelSettings(subdivision=k))
            times[k].append(result.history.wall_time)
            errors[k] = result.metrics.energy_error
    base = statistics.median(times[1])
    lines = ["## Cost of refinement", "",
             f"The reference drop (2700 kg, 2 m/s, L = 2/3), medians of {repeats} interleaved runs on this machine.", "",
             "| mesh | wall (median) | ratio to the default | bar | energy error |", "| --- | --- | --- | --- | --- |"]
    for k, bar in ((1, "—"), (2, "≤ 3×"), (4, "≤ 10×")):
        median = statistics.median(times[k])
        lines.append(f"| h/{k} ({120 / k:g} mm) | {median:.2f} s | {median / base:.2f} | {bar} | {100 * errors[k]:.3f} % |")
    return lines + [""]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("designs", nargs="*", help="more design or deck files")
    parser.add_argument("--docs", default=str(ROOT / "docs"))
    parser.add_argument("--repeats", type=int, default=5, help="runs of each mesh for the cost table (medians)")
    args = parser.parse_args()
    designs = [("prototype-2700kg", mjgear.GearDesign.reference()),
               ("attachment-at-bend-2025kg", _load(str(ROOT / "tests" / "designs" / "attachment-at-bend-2025kg.toml")))]
    designs += [(Path(p).parent.name + "-" + Path(p).stem if Path(p).stem == "best_design" else Path(p).stem, _load(p))
                for p in args.designs]
    docs = Path(args.docs)
    lines = ["# Mesh convergence (`make bench-mesh`)", "",
             "Each design dropped at 2 m/s, L = 2/3, friction 0.35, level, on the default mesh (0.12 m cross-member "
             "elements, 0.8 m skid elements), 2 and 4 times finer, and on the default mesh at half the step "
             "(`mjgear.convergence`; docs/model.md, *Mesh convergence*). *Converged*: Richardson's extrapolation where "
             "the three meshes converge monotonically with an order in [0.5, 6], else the finest mesh's value. "
             "*Bar*: issue #25's for the default mesh.", "",
             "Environment: " + ", ".join(f"{k} {v}" for k, v in environment().items()), ""]
    for name, design in designs:
        start = time.perf_counter()
        study = mjgear.convergence(design, mjgear.DropCase(sink_speed=2.0, lift_ratio=2.0 / 3.0, friction=0.35),
                                   progress=lambda done, total, what: print(f"{name}: {done}/{total} {what}",
                                                                            file=sys.stderr, flush=True))
        lines += _rows(name, study)
        plot_convergence(study, docs / f"mesh-convergence-{name}.png", title=f"mesh convergence: {name}")
        print(f"{name}: {time.perf_counter() - start:.0f} s", file=sys.stderr)
    lines += _cost(args.repeats)
    with atomic_open(docs / "mesh-convergence.md", "w", encoding="utf-8") as handle:
        handle.write("\n".join(lines) + "\n")
    print(f"wrote {docs / 'mesh-convergence.md'}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
