"""Smoothness of the drop in every task variable (issue #25): ``make bench-smoothness``.

Each of task 1's design variables (``data/problems/task1-2025kg-n_min.toml``) is swept over
±2 % of its range in 41 steps about a design (clipped to the range: a design on a bound is
swept to one side), all else fixed, at task 1's drop case. For each sweep the largest step
between neighbours of the load factor and of the max strain is reported, relative, and where
the governing point (member and arc length of the max strain) switches between two
neighbours the step is named as a switch: there the max strain is the upper envelope of two
smooth curves and its slope may jump, not its value. The largest second difference (relative
to the mean) tells a jump (one step unlike its neighbours) from a steep smooth response (steps
alike: on the 7075 plateau ε ∝ M^10–16, so a smooth 0.1 % change of a diameter can move ε_max
by more than 1 % a step). Designs: the prototype (at 2025 kg, the
task's mass) and ``tests/designs/attachment-at-bend-2025kg.toml``. Writes
``docs/smoothness.md`` (the table) and ``docs/smoothness.png`` (the worst sweeps). Bars: no
step above 0.5 % in the load factor or the max strain except at a switch.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

from _provenance import environment  # noqa: E402

import mjgear  # noqa: E402
from mjgear.io import atomic_open, resource_path  # noqa: E402
from mjgear.optimize.problem import load_problem  # noqa: E402

N_STEPS = 41
HALF_SPAN = 0.02  # of the variable's range
BAR = 0.005


def _drop(args):
    design, case, settings = args
    m = mjgear.drop(design, case, settings=settings).metrics
    return m.load_factor, m.max_strain, m.governing_member, round(m.max_strain_arc_length, 6)


def sweep(design, name: str, low: float, high: float, case, settings, pool) -> dict:
    value = float(getattr(design, name))
    span = HALF_SPAN * (high - low)
    a, b = max(low, value - span), min(high, value + span)
    if b - a < 2 * span * (1 - 1e-12):  # on or near a bound: the whole 4 % to one side
        a, b = (low, low + 2 * span) if a == low else (high - 2 * span, high)
    values = np.linspace(a, b, N_STEPS)
    jobs = [(dataclasses.replace(design, **{name: float(v)}), case, settings) for v in values]
    rows = list(pool.map(_drop, jobs))
    n = np.array([r[0] for r in rows])
    eps = np.array([r[1] for r in rows])
    where = [(r[2], r[3]) for r in rows]
    dn = np.abs(np.diff(n)) / n[:-1]
    de = np.abs(np.diff(eps)) / eps[:-1]
    switch = np.array([where[k] != where[k + 1] for k in range(N_STEPS - 1)])
    plain = ~switch
    # a jump shows as a step unlike its neighbours; a steep smooth response (a design on the
    # 7075 plateau, where ε ∝ M^10–16) as steps alike: the second difference tells them apart
    rough_n = float(np.abs(np.diff(n, 2)).max() / n.mean())
    both = plain[:-1] & plain[1:]
    rough_eps = float(np.abs(np.diff(eps, 2))[both].max() / eps.mean()) if both.any() else 0.0
    return {"name": name, "values": values, "n": n, "eps": eps, "where": where,
            "max_step_n": float(dn.max()), "max_step_eps": float(de[plain].max()) if plain.any() else 0.0,
            "max_step_eps_at_switch": float(de[switch].max()) if switch.any() else 0.0,
            "switches": int(switch.sum()), "rough_n": rough_n, "rough_eps": rough_eps,
            "switch_points": sorted({f"{where[k][0]} {1e3 * where[k][1]:.0f} mm → {where[k + 1][0]} "
                                     f"{1e3 * where[k + 1][1]:.0f} mm" for k in np.flatnonzero(switch)})}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--docs", default=str(ROOT / "docs"))
    args = parser.parse_args()
    problem = load_problem(resource_path("data", "problems", "task1-2025kg-n_min.toml"))
    case = problem.cases[0]
    designs = [("prototype at 2025 kg", dataclasses.replace(mjgear.GearDesign.reference(), mass=2025.0)),
               ("attachment-at-bend-2025kg",
                mjgear.GearDesign.from_toml(ROOT / "tests" / "designs" / "attachment-at-bend-2025kg.toml"))]
    lines = ["# Smoothness of the drop in the task variables (`make bench-smoothness`)", "",
             f"Each of task 1's {problem.dimension} variables swept over ±{100 * HALF_SPAN:g} % of its task range in "
             f"{N_STEPS} steps (one-sided on a bound), task 1's drop case. Largest step between neighbours, "
             f"relative; a *switch* is a step where the max strain's governing point changes. Bar: "
             f"{100 * BAR:g} % except at a switch (issue #25's); the second difference tells a jump from a "
             "steep slope.", "",
             "Environment: " + ", ".join(f"{k} {v}" for k, v in environment().items()), ""]
    worst = []
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        for title, design in designs:
            lines += [f"## {title}", "",
                      "| variable | swept [SI] | load factor: largest step | max strain: largest step | at a switch | "
                      "switches | second difference n / ε_max | step bar |",
                      "| --- | --- | --- | --- | --- | --- | --- | --- |"]
            for name, low, high in zip(problem.variables, problem.lower, problem.upper):
                result = sweep(design, name, float(low), float(high), case, problem.settings, pool)
                ok = result["max_step_n"] <= BAR and result["max_step_eps"] <= BAR
                lines.append(
                    f"| {name} | {result['values'][0]:.5g} – {result['values'][-1]:.5g} | "
                    f"{100 * result['max_step_n']:.3f} % | {100 * result['max_step_eps']:.3f} % | "
                    f"{100 * result['max_step_eps_at_switch']:.3f} % | {result['switches']}"
                    f"{' (' + '; '.join(result['switch_points']) + ')' if result['switches'] else ''} | "
                    f"{100 * result['rough_n']:.3f} / {100 * result['rough_eps']:.3f} % | "
                    f"{'yes' if ok else '**no**'} |")
                worst.append((max(result["max_step_n"], result["max_step_eps"]), title, result))
                print(f"{title}: {name} done", file=sys.stderr, flush=True)
            lines.append("")
    _plot(sorted(worst, key=lambda w: -w[0])[:6], Path(args.docs) / "smoothness.png")
    with atomic_open(Path(args.docs) / "smoothness.md", "w", encoding="utf-8") as handle:
        handle.write("\n".join(lines) + "\n")
    print(f"wrote {Path(args.docs) / 'smoothness.md'}", file=sys.stderr)
    return 0


def _plot(worst, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(2, 3, figsize=(12, 6.5), squeeze=False)
    for ax, (_, title, r) in zip(axes.flat, worst):
        ax.plot(r["values"], 1e6 * r["eps"], ".-", color="C0", lw=0.8)
        ax.set_ylabel("max strain [µε]", color="C0", fontsize=8)
        twin = ax.twinx()
        twin.plot(r["values"], r["n"], ".-", color="C1", lw=0.8)
        twin.set_ylabel("load factor [g]", color="C1", fontsize=8)
        ax.set_title(f"{title}\n{r['name']}", fontsize=8)
        ax.tick_params(labelsize=7)
        twin.tick_params(labelsize=7)
        ax.set_xlabel(f"{r['name']} [SI]", fontsize=8)
    figure.tight_layout()
    with atomic_open(path, "wb") as handle:
        figure.savefig(handle, format="png", dpi=110)
    plt.close(figure)


if __name__ == "__main__":
    raise SystemExit(main())
