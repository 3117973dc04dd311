"""Compiled kernels for the per-step hot path (numba).

numba is a dependency because the hinge law runs in MuJoCo's control callback at
every step: the vectorized numpy form costs ~15 µs per call for 60 hinges (≈25
small-array numpy calls), the compiled loop ~1 µs (benchmarks/bench_hinge.py).
The numpy form stays in :meth:`mjgear.hinge.HingeLaw.update_numpy` as the
reference the kernel is tested against.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def hinge_update(
    bending_rotation: np.ndarray,
    plastic_rotation: np.ndarray,
    accumulated_plastic_rotation: np.ndarray,
    equivalent_rotation: np.ndarray,
    inverse_rotation_step: np.ndarray,
    failure_rotation: np.ndarray,
    plastic_table: np.ndarray,
    bending_stiffness: np.ndarray,
    moment: np.ndarray,
) -> None:  # pragma: no cover - compiled
    """Radial-return update of every hinge, in place (see :mod:`mjgear.hinge`)."""
    n_hinges = bending_rotation.shape[1]
    last_node = plastic_table.shape[1] - 1.0
    last_segment = plastic_table.shape[1] - 2
    for i in range(n_hinges):
        d0 = bending_rotation[0, i] - plastic_rotation[0, i]
        d1 = bending_rotation[1, i] - plastic_rotation[1, i]
        r = math.sqrt(d0 * d0 + d1 * d1)
        theta_star = r + accumulated_plastic_rotation[i]
        if theta_star > equivalent_rotation[i]:
            excess = theta_star - failure_rotation[i]
            if excess < 0.0:
                excess = 0.0
            u = (theta_star - excess) * inverse_rotation_step[i]
            if u > last_node:
                u = last_node
            j = int(u)
            if j > last_segment:
                j = last_segment
            f = u - j
            alpha = plastic_table[i, j] + f * (plastic_table[i, j + 1] - plastic_table[i, j]) + excess
            scale = (alpha - accumulated_plastic_rotation[i]) / r
            plastic_rotation[0, i] += scale * d0
            plastic_rotation[1, i] += scale * d1
            accumulated_plastic_rotation[i] = alpha
            equivalent_rotation[i] = theta_star
        moment[0, i] = bending_stiffness[i] * (bending_rotation[0, i] - plastic_rotation[0, i])
        moment[1, i] = bending_stiffness[i] * (bending_rotation[1, i] - plastic_rotation[1, i])
