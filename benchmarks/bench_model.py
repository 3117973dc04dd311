"""Model generation, compile and one pushover of the reference gear.

Run: ``.venv/bin/python benchmarks/bench_model.py`` (part of ``make bench``).

Times in one run (medians of repeats; machines here are shared and noisy):

* ``gear_model()`` of the reference prototype (geometry, sections, moment–curvature
  of every hinge, MJCF text) and ``mujoco.MjModel.from_xml_string`` of the result
  (the baseline: MuJoCo's own compile of the same file);
* a pushover of the forward member to 0.15 m and back with the plastic callback,
  against the raw ``mj_step`` loop of the same compiled model for the same number
  of steps (no callback, no recording).
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

from mjgear.gear.design import GearDesign
from mjgear.model.mjcf import gear_model
from mjgear.analyses.pushover import PUSHOVER_DAMPING_RATIO, PUSHOVER_MAX_TIMESTEP, pushover


def median_time(function, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    design = GearDesign.reference()
    generated = gear_model(design)
    t_generate = median_time(lambda: gear_model(design), args.repeats)
    t_compile = median_time(lambda: mujoco.MjModel.from_xml_string(generated.xml), args.repeats)
    model = generated.compile()
    print(f"reference gear: {model.nbody} bodies, {model.nv} dofs, {generated.hinges.n_hinges} hinges")
    print(f"  gear_model() (geometry + sections + MJCF)  {t_generate * 1e3:8.1f} ms")
    print(f"  MjModel.from_xml_string (baseline)         {t_compile * 1e3:8.1f} ms   ratio {t_generate / t_compile:.1f}")

    curves = []
    t_pushover = median_time(lambda: curves.append(pushover(design, 0.15, member="forward")), max(1, args.repeats // 2))
    curve = curves[-1]
    # the same pushover model, stepped raw (no callback, no recording) for the same steps
    push = gear_model(design, scene="pushover", members=("fwd",), skids=False, dampers=False,
                      damping_ratio=PUSHOVER_DAMPING_RATIO, max_timestep=PUSHOVER_MAX_TIMESTEP)
    pm = push.compile()
    pd = mujoco.MjData(pm)
    speed = 0.15 / (curve.n_steps * pm.opt.timestep)

    def raw() -> None:
        mujoco.mj_resetData(pm, pd)
        for i in range(curve.n_steps):
            pd.ctrl[0] = min(0.15, i * pm.opt.timestep * speed)
            mujoco.mj_step(pm, pd)

    t_raw = median_time(raw, max(1, args.repeats // 2))
    print(f"  pushover, forward member to 0.15 m and back {t_pushover:7.2f} s  ({curve.n_steps} steps)")
    print(f"  raw mj_step loop, same model and steps      {t_raw:7.2f} s   ratio {t_pushover / t_raw:.2f}")


if __name__ == "__main__":
    main()
