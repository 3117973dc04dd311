"""Cost of a drop of the reference gear against the raw MuJoCo step loop.

Run: ``.venv/bin/python benchmarks/bench_drop.py`` (part of ``make bench``).

In one run, on the same compiled model and for the same number of steps:

* (a) ``mjgear.drop()`` of the reference prototype (2 m/s, L = 2/3, friction 0.35):
  model generation, the plastic-hinge and damper callback, recording, energy
  accounting, metrics;
* (b) the raw ``mj_step`` loop of the same model with its native elastic joints, no
  callback and no recording, from the same initial state.

From MuJoCo's own timers it also prints the constraint solver's share of (b) and the
Newton iterations per step: what is left of (b) without the solver is the floor of any
drop on this model and step.

Prints medians over repeats (machines here are shared and noisy), the ratio
(a)/(b), µs per step and wall time per drop. Targets (issue 4): ratio ≤ 1.5 and
≤ 0.5 s per drop on one core.
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

import mjgear
from mjgear.mjcf import gear_model
from mjgear.simulate import start_drop


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    design = mjgear.GearDesign.reference()
    case = mjgear.DropCase()
    drops, raws, steps = [], [], 0
    solver_share = []
    generated = gear_model(design, friction=case.friction)
    model = generated.compile()
    data = mujoco.MjData(model)
    for _ in range(args.repeats):
        start = time.perf_counter()
        result = mjgear.drop(design, case)
        drops.append(time.perf_counter() - start)
        steps = result.history.n_steps
        mujoco.mj_resetData(model, data)
        start_drop(model, data, generated, design, case)  # same touchdown state; controller unused
        step_timer = data.timer[int(mujoco.mjtTimer.mjTIMER_STEP)]
        solver_timer = data.timer[int(mujoco.mjtTimer.mjTIMER_CONSTRAINT)]
        step0, solver0 = step_timer.duration, solver_timer.duration
        start = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(model, data)
        raws.append(time.perf_counter() - start)
        solver_share.append((solver_timer.duration - solver0) / (step_timer.duration - step0))
    # Newton iterations per step, from an untimed run (counting them would load the raw loop)
    mujoco.mj_resetData(model, data)
    start_drop(model, data, generated, design, case)
    iterations = 0
    for _ in range(steps):
        mujoco.mj_step(model, data)
        iterations += int(data.solver_niter[0])
    newton_iterations = iterations / steps
    drop_time, raw_time = float(np.median(drops)), float(np.median(raws))
    print(f"reference drop: {model.nv} dofs, {generated.hinges.n_hinges} hinges, {steps} steps of "
          f"{model.opt.timestep * 1e6:.1f} µs ({steps * model.opt.timestep:.3f} s simulated)")
    print(f"  (a) mjgear.drop()            {drop_time:7.2f} s per drop   {drop_time / steps * 1e6:7.1f} µs/step")
    print(f"  (b) raw mj_step, same model  {raw_time:7.2f} s            {raw_time / steps * 1e6:7.1f} µs/step")
    print(f"  ratio (a)/(b)                {drop_time / raw_time:7.2f}   (target ≤ 1.5)")
    print(f"  wall time per drop           {drop_time:7.2f} s   (target ≤ 0.5 s)")
    share = float(np.median(solver_share))
    print(f"  in (b): constraint solver    {100 * share:7.1f} % of mj_step, {newton_iterations:.2f} Newton "
          f"iterations per step; the rest of mj_step {raw_time * (1 - share) / steps * 1e6:.1f} µs/step, "
          f"{raw_time * (1 - share):.2f} s per drop")


if __name__ == "__main__":
    main()
