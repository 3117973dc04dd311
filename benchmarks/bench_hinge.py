"""Cost of one hinge-law call for a 60-hinge gear (the control callback's budget).

Run: ``make bench`` (or ``.venv/bin/python benchmarks/bench_hinge.py``).

Times, in one run and on the same loading path (elastic loading, yielding,
unloading and reversal of 60 hinges with different sections):

* ``HingeLaw.update``        the compiled kernel used by the simulation;
* ``HingeLaw.update_numpy``  the same algorithm in vectorized numpy;
* baseline                   one ``np.add`` of two 60-element arrays into a buffer,
                             the cheapest possible numpy call, to express the costs
                             as machine-independent ratios.

Prints medians over repeats (machines here are shared and noisy).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from mjgear.structure.hinge import HingeLaw
from mjgear.structure.library import get_material
from mjgear.structure.section import TubeSection, moment_curvature

N_HINGES = 60


def build_law() -> HingeLaw:
    material = get_material("Al7075-T6")
    curves = [moment_curvature(TubeSection(d, 0.0635), material) for d in np.linspace(0.068, 0.085, N_HINGES)]
    return HingeLaw.from_curves(curves, np.full(N_HINGES, 0.05))


def loading_path(n_steps: int) -> np.ndarray:
    t = np.linspace(0.0, 1.0, n_steps)
    scale = np.linspace(0.5, 1.5, N_HINGES)
    path = np.empty((n_steps, 2, N_HINGES))
    path[:, 0, :] = 0.03 * np.sin(3 * np.pi * t)[:, None] * scale
    path[:, 1, :] = 0.01 * np.sin(5 * np.pi * t)[:, None] * scale
    return path


def time_calls(function, path: np.ndarray, state_factory) -> float:
    """Median seconds per call over the path."""
    state = state_factory()
    times = np.empty(path.shape[0])
    clock = time.perf_counter
    for k in range(path.shape[0]):
        theta = path[k]
        start = clock()
        function(theta, state)
        times[k] = clock() - start
    return float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000, help="calls per repeat")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()

    law = build_law()
    path = loading_path(args.steps)
    law.update(path[0].copy(), law.initial_state())  # compile the kernel outside the timing
    a, b, out = np.ones(N_HINGES), np.ones(N_HINGES), np.empty(N_HINGES)

    def baseline(theta, state):
        np.add(a, b, out=out)

    results = {"kernel": [], "numpy": [], "baseline": []}
    for _ in range(args.repeats):
        results["baseline"].append(time_calls(baseline, path, lambda: None))
        results["kernel"].append(time_calls(law.update, path, law.initial_state))
        results["numpy"].append(time_calls(law.update_numpy, path, law.initial_state))
    median = {k: float(np.median(v)) * 1e6 for k, v in results.items()}
    print(f"hinge law, {N_HINGES} hinges, {args.steps} calls × {args.repeats} repeats (median µs per call)")
    print(f"  baseline np.add(60)        {median['baseline']:7.2f} µs")
    print(f"  HingeLaw.update (kernel)   {median['kernel']:7.2f} µs   = {median['kernel'] / median['baseline']:5.1f} × baseline")
    print(f"  HingeLaw.update_numpy      {median['numpy']:7.2f} µs   = {median['numpy'] / median['baseline']:5.1f} × baseline")
    print(f"  numpy / kernel             {median['numpy'] / median['kernel']:7.1f} ×")
    budget = 10.0
    print(f"  callback budget ≈ {budget:.0f} µs per step: kernel uses {100 * median['kernel'] / budget:.0f} %")


if __name__ == "__main__":
    main()
