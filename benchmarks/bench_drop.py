"""Cost of a drop against the raw MuJoCo step loop, its step breakdown, and the levers.

Run: ``.venv/bin/python benchmarks/bench_drop.py`` (part of ``make bench``; about a minute),
``--levers`` adds the speed levers of issue #12 one change at a time (two minutes more).

For the reference drop (2700 kg, 2 m/s, L = 2/3, friction 0.35; level: the half model),
a pitch 5° drop (half model) and a roll 5° drop (full model), in one run:

* (a) ``mjgear.drop()``: model generation, the plastic-hinge, damper and friction
  callback, recording, energy accounting, the static unloading, metrics;
* (b) the raw ``mj_step`` loop of the same compiled model for the same number of steps,
  from the same touchdown state, with no callback and no recording;
* the breakdown of (a)'s steps from MuJoCo's timers: smooth dynamics (``mj_step1`` and
  ``mj_step2`` but the constraint solver), constraint solver, and the rest of the
  compiled step loop (:mod:`mjgear.kernels.loop`: the hinge law, dampers and friction between
  the two halves of the step, the ledger, the recorder, and the Python between its
  calls); the Newton iterations per step and ``solver_nnz`` (non-zeros of the
  constraint Hessian: a dense triangle of nv = 110 has 6,105).

Prints medians over repeats (machines here are shared and noisy). Targets (issue #12):
reference ≤ 0.5 s, pitch or roll ≤ 1.5 s, (a)/(b) ≤ 1.3.
"""

from __future__ import annotations

import argparse
import math
import time

import mujoco
import numpy as np

import mjgear
from mjgear.gear.geometry import ModelSettings
from mjgear.model.mjcf import gear_model
from mjgear.simulation.runner import DropRun, _impact, start_drop
from mjgear.units import STANDARD_GRAVITY

CASES = {
    "reference (level)": mjgear.DropCase(),
    "pitch 5°": mjgear.DropCase(pitch=math.radians(5.0)),
    "roll 5°": mjgear.DropCase(roll=math.radians(5.0)),
}
LEVERS = (
    ("before #12: full model, elliptic, MuJoCo friction, dynamic unloading",
     dict(symmetry="full", unloading="dynamic"), ModelSettings(friction_model="mujoco", cone="elliptic")),
    ("+ pyramidal cone", dict(symmetry="full", unloading="dynamic"), ModelSettings(friction_model="mujoco")),
    ("+ static unloading (the run ends with the plastic work)", dict(symmetry="full"), ModelSettings(friction_model="mujoco")),
    ("+ half model by symmetry", dict(), ModelSettings(friction_model="mujoco")),
    ("+ bristle friction from the callback (the default)", dict(), ModelSettings()),
)


def breakdown(design: mjgear.GearDesign, case: mjgear.DropCase) -> dict[str, float]:
    """The impact phase of the drop loop, timed part by part (µs per step)."""

    def fresh() -> DropRun:
        generated = gear_model(design, friction=case.friction, symmetric=case.half_model)
        model = generated.compile()
        data = mujoco.MjData(model)
        return DropRun(model, data, generated, start_drop(model, data, generated, design, case))

    run = fresh()
    start = time.perf_counter()
    _impact(run, case, design.mass * STANDARD_GRAVITY)  # as drop() runs it
    wall = time.perf_counter() - start
    steps, data = run.step, run.data
    total = data.timer[int(mujoco.mjtTimer.mjTIMER_STEP)].duration  # mj_step1 + mj_step2
    solver = data.timer[int(mujoco.mjtTimer.mjTIMER_CONSTRAINT)].duration
    # Newton iterations and the Hessian's fill, step by step (one compiled call a step)
    run, iterations, nnz = fresh(), [], []
    while run.step < steps:
        run.advance(0)
        iterations.append(int(run.data.solver_niter[0]))
        nnz.append(int(np.ravel(run.data.solver_nnz)[0]))
    return {
        "steps": steps, "nv": run.model.nv, "wall_per_step": wall / steps * 1e6,
        "smooth": (total - solver) / steps * 1e6, "solver": solver / steps * 1e6,
        "mjgear": (wall - total) / steps * 1e6, "newton": float(np.mean(iterations)), "nnz": float(np.median(nnz)),
    }


def raw_loop(design: mjgear.GearDesign, case: mjgear.DropCase, steps: int) -> float:
    generated = gear_model(design, friction=case.friction, symmetric=case.half_model)
    model = generated.compile()
    data = mujoco.MjData(model)
    start_drop(model, data, generated, design, case)  # the same touchdown state; controller unused
    start = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(model, data)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--levers", action="store_true", help="also run the levers of issue #12 one at a time")
    args = parser.parse_args()
    design = mjgear.GearDesign.reference()
    mjgear.drop(design)  # compile the kernels (numba caches them on disk)
    for name, case in CASES.items():
        drops, raws, steps = [], [], 0
        for _ in range(args.repeats):
            start = time.perf_counter()
            result = mjgear.drop(design, case)
            drops.append(time.perf_counter() - start)
            steps = result.history.n_steps
            raws.append(raw_loop(design, case, steps))
        parts = breakdown(design, case)
        drop_time, raw_time = float(np.median(drops)), float(np.median(raws))
        target = 0.5 if name.startswith("reference") else 1.5
        print(f"{name}: {'half' if case.half_model else 'full'} model, nv {parts['nv']}, {steps} steps of "
              f"{result.history.timestep * 1e6:.1f} µs ({steps * result.history.timestep:.3f} s simulated)")
        print(f"  (a) mjgear.drop()           {drop_time:6.3f} s   (target ≤ {target} s; min {min(drops):.3f}, "
              f"max {max(drops):.3f} of {args.repeats})")
        print(f"  (b) raw mj_step, same model {raw_time:6.3f} s")
        print(f"  ratio (a)/(b)               {drop_time / raw_time:6.2f}   (target ≤ 1.3)")
        print(f"  per step: smooth dynamics {parts['smooth']:.0f} µs, constraint solver {parts['solver']:.0f} µs, "
              f"mjgear's compiled loop {parts['mjgear']:.0f} µs (callback, ledger, recorder); "
              f"{parts['newton']:.2f} Newton iterations, solver_nnz {parts['nnz']:.0f}")
    if args.levers:
        print("\nlevers, one change at a time (reference drop; medians of "
              f"{max(3, args.repeats // 2)}; metrics of the last run):")
        for label, case_options, settings in LEVERS:
            case = mjgear.DropCase(**case_options)
            times = []
            for _ in range(max(3, args.repeats // 2)):
                start = time.perf_counter()
                result = mjgear.drop(design, case, settings=settings)
                times.append(time.perf_counter() - start)
            m = result.metrics
            print(f"  {label:70s} {np.median(times):6.3f} s  {result.history.n_steps:5d} steps  n {m.load_factor:.4f}  "
                  f"δ {m.deflection_fwd * 1e3:.1f}/{m.deflection_rear * 1e3:.1f} mm  ε {m.max_strain * 1e6:.0f} µε  "
                  f"residual {m.residual_deflection_fwd * 1e3:.2f} mm  energy error {m.energy_error:.2%}")


if __name__ == "__main__":
    main()
