"""Elastic–plastic hinge law for lumped tube segments, vectorized over hinges.

A segment of length l carries a hinge whose rotation θ is the segment's unit
rotation times l (θ = κ l). For every hinge (docs/design.md §3):

* the bending rotation is a 2-vector (two bending axes of a round tube);
  yielding acts on its magnitude (radial return), torsion is elastic GJ/l;
* monotonic loading follows the backbone B(θ) = M(θ/l) of the section's
  moment–curvature curve exactly (the curve's own piecewise-linear table);
* unloading and reloading are elastic with slope k_e = EI/l; the permanent
  rotation θ_p stays;
* reverse loading yields again by **isotropic hardening on the accumulated
  plastic rotation** α = ∫|dθ_p|: the yield moment is H(α), the backbone moment
  at which monotonic loading reaches plastic rotation α. After loading to
  +M_max the hinge stays elastic for M in [−M_max, +M_max] and yields again at
  −M_max (no Bauschinger effect).

Return mapping. With θ_p, α the state and d = θ − θ_p, the equivalent monotonic
rotation is θ* = |d| + α. Plastic flow from α to α' satisfies
H(α') + k_e α' = k_e θ*, and since the backbone table gives, at each sample j,
α_j = θ_j − B_j/k_e, hence H_j + k_e α_j = k_e θ_j: the new state is the
backbone sample at rotation θ* itself, read from the table with one
interpolation. No iteration, exact for any step size under proportional
loading. Dissipation is ∫ H dα, exact on the table.

Cost matters: this runs in MuJoCo's control callback at every step. The
per-hinge tables share a uniform grid index (each curve spans 0 to its failure
curvature in the same number of samples), so the lookup is a multiply, a floor
and two gathers. :meth:`HingeLaw.update` runs a compiled loop
(:mod:`mjgear.kernels.callback`, ~1 µs for 60 hinges); :meth:`HingeLaw.update_numpy`
is the same algorithm in vectorized numpy (~15 µs), kept as the reference.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from mjgear.kernels import callback as _kernels
from mjgear._validation import check_array
from mjgear.structure.plastic_zone import gradient_coordinate, gradient_mapping, plastic_zone_tables, section_plastic_curvature
from mjgear.structure.section import MomentCurvature

FloatArray = npt.NDArray[np.float64]

_TINY_ROTATION = 1e-300
_SMALL_MOMENT = _kernels.SMALL_MOMENT
"""Below this hinge moment [N·m] the element's moment gradient is taken as 0."""


def moment_gradient(moment: FloatArray, pairs: npt.NDArray[np.intp], scale: FloatArray) -> FloatArray:
    """Each element's relative moment gradient r = scale (|M_b| − |M_a|) / |M_i| from hinge
    moments ``moment`` (shape (2, n_hinges)) [N·m], clipped to [−1, 1]; 0 where the stencil
    has no pair or the hinge carries no moment (:func:`mjgear.structure.plastic_zone.gradient_stencil`)."""
    magnitude = np.hypot(moment[0], moment[1])
    a, b = pairs[:, 0], pairs[:, 1]
    valid = (a >= 0) & (magnitude > _SMALL_MOMENT)
    r = np.zeros(magnitude.size)
    r[valid] = scale[valid] * (magnitude[b[valid]] - magnitude[a[valid]]) / magnitude[valid]
    return np.clip(np.nan_to_num(r, nan=0.0), -1.0, 1.0)  # a non-finite neighbour: no gradient


def material_rotation(rotation: FloatArray, plastic_rotation: FloatArray, flexibility: npt.ArrayLike) -> FloatArray:
    """Material part θ_m of a hinge rotation θ [rad]: in a bend with flexibility factor k
    the elastic rotation is k times the material one, so θ = θ_p + k (θ_m − θ_p), i.e.
    θ_m = θ/k + (1 − 1/k) θ_p (θ_m = θ for k = 1). Arrays broadcast."""
    k = np.asarray(flexibility, dtype=float)
    return rotation / k + (1.0 - 1.0 / k) * plastic_rotation


@dataclass
class HingeState:
    """Mutable plastic state of all hinges (updated in place by :meth:`HingeLaw.update`).

    Attributes
    ----------
    plastic_rotation : ndarray, shape (2, n_hinges)
        Permanent bending rotation θ_p [rad].
    accumulated_plastic_rotation : ndarray, shape (n_hinges,)
        α = ∫ |dθ_p| [rad], the hardening variable.
    equivalent_rotation : ndarray, shape (n_hinges,)
        Largest θ* = |θ − θ_p| + α reached [rad]; the backbone rotation at which
        monotonic loading would have produced α.
    moment_gradient : ndarray, shape (n_hinges,)
        The element's relative moment gradient r in [−1, 1] at the last update (read from
        the hinge moments then; :mod:`mjgear.structure.plastic_zone`) [-].
    plastic_work : ndarray, shape (n_hinges,)
        Plastic work dissipated so far, ∫ H dα [J].
    """

    plastic_rotation: FloatArray
    accumulated_plastic_rotation: FloatArray
    equivalent_rotation: FloatArray
    moment_gradient: FloatArray
    plastic_work: FloatArray

    @classmethod
    def zeros(cls, n_hinges: int) -> HingeState:
        """The virgin state of ``n_hinges`` hinges."""
        return cls(np.zeros((2, n_hinges)), np.zeros(n_hinges), np.zeros(n_hinges), np.zeros(n_hinges),
                   np.zeros(n_hinges))

    def copy(self) -> HingeState:
        """An independent copy."""
        return HingeState(
            self.plastic_rotation.copy(),
            self.accumulated_plastic_rotation.copy(),
            self.equivalent_rotation.copy(),
            self.moment_gradient.copy(),
            self.plastic_work.copy(),
        )

    def reset(self) -> None:
        """Back to the virgin state, in place."""
        self.plastic_rotation.fill(0.0)
        self.accumulated_plastic_rotation.fill(0.0)
        self.equivalent_rotation.fill(0.0)
        self.moment_gradient.fill(0.0)
        self.plastic_work.fill(0.0)


@dataclass(frozen=True, eq=False)
class HingeEnergy:
    """Energy split of all hinges [J].

    Attributes
    ----------
    elastic : float
        Stored elastic energy, bending and torsion [J].
    plastic : float
        Plastic work dissipated so far [J] (never negative).
    plastic_per_hinge : ndarray, shape (n_hinges,)
        Dissipated work per hinge [J].
    """

    elastic: float
    plastic: float
    plastic_per_hinge: FloatArray = field(repr=False)


@dataclass(frozen=True, eq=False)
class HingeLaw:
    """Elastic–plastic laws of ``n_hinges`` hinges, evaluated together.

    Build with :meth:`from_curves`. Attributes are per hinge (shape
    ``(n_hinges,)``) or per hinge and table sample (``(n_hinges, n_points)``).

    Attributes
    ----------
    lengths : ndarray
        Segment length l [m] that each hinge lumps.
    bending_stiffness : ndarray
        Elastic rotational stiffness k_e = EI/l [N·m/rad].
    torsional_stiffness : ndarray
        GJ/l [N·m/rad]; 0 where torsion is carried elsewhere.
    rotation_step : ndarray
        Uniform spacing of each hinge's backbone table [rad].
    moment_table, plastic_table, work_table : ndarray, shape (n_hinges, n_points)
        Backbone moment B_j [N·m], plastic rotation α_j = θ_j − B_j/k_e [rad] and
        dissipated work W_j = ∫_0^{α_j} H dα [J] at rotations θ_j = j·rotation_step.
    outer_radius : ndarray
        Outer fibre distance [m] (for strains ε = κ d).
    gradient_table : ndarray, shape (n_hinges, n_gradients, n_points)
        The plastic rotation the kernel reads, α(θ_j, r_g) at r_g uniform on [−1, 1]
        (Simpson's rule, :mod:`mjgear.structure.plastic_zone`); one r (the midpoint section's
        ``plastic_table``) with ``n_gradients == 1``.
    gradient_pairs : ndarray of int, shape (n_hinges, 2)
        The hinges whose moments give each element's gradient (−1: none;
        :func:`mjgear.structure.plastic_zone.gradient_stencil`).
    gradient_scale : ndarray, shape (n_hinges,)
        (l/2) / (s_b − s_a) of that stencil [-].
    """

    lengths: FloatArray = field(repr=False)
    bending_stiffness: FloatArray = field(repr=False)
    torsional_stiffness: FloatArray = field(repr=False)
    rotation_step: FloatArray = field(repr=False)
    moment_table: FloatArray = field(repr=False)
    plastic_table: FloatArray = field(repr=False)
    work_table: FloatArray = field(repr=False)
    outer_radius: FloatArray = field(repr=False)
    gradient_table: FloatArray = field(default=None, repr=False)
    gradient_pairs: npt.NDArray[np.intp] = field(default=None, repr=False)
    gradient_scale: FloatArray = field(default=None, repr=False)
    _scratch: dict[str, np.ndarray] = field(default_factory=dict, repr=False, compare=False)

    # ------------------------------------------------------------------ build
    @classmethod
    def from_curves(
        cls,
        curves: Sequence[MomentCurvature],
        lengths: npt.ArrayLike,
        *,
        torsional_rigidity: npt.ArrayLike | None = None,
        end_curves: Sequence[tuple[tuple[FloatArray, FloatArray], tuple[FloatArray, FloatArray]]] | None = None,
        gradient_pairs: npt.ArrayLike | None = None,
        gradient_scale: npt.ArrayLike | None = None,
    ) -> HingeLaw:
        """Hinge laws from one moment–curvature curve per hinge.

        Parameters
        ----------
        curves : sequence of MomentCurvature
            One per hinge, all with the same number of samples (as made by
            :func:`mjgear.structure.section.moment_curvature` with the same ``n_points``).
        lengths : array_like, shape (n_hinges,)
            Segment length l of each hinge [m].
        torsional_rigidity : array_like, shape (n_hinges,), optional
            GJ of each hinge's section [N·m²]; default 0 (no torsion law).
        end_curves : sequence of ((moment, curvature), (moment, curvature)), optional
            The straight-tube backbones (moment [N·m], material curvature [1/m], from zero)
            of the sections at each element's lower and higher arc-length ends: with them
            the plastic rotation is Simpson's rule over the element under its moment
            gradient (:mod:`mjgear.structure.plastic_zone`); without, the midpoint section's alone.
        gradient_pairs, gradient_scale : array_like, optional
            The gradient stencil (:func:`mjgear.structure.plastic_zone.gradient_stencil`), with
            ``end_curves``.
        """
        n_hinges = len(curves)
        if n_hinges == 0:
            raise ValueError("curves must hold at least one MomentCurvature; got none.")
        lengths_array = check_array(lengths=lengths, low=0.0, low_inclusive=False, high=100.0, unit="m", ndim=1)
        if lengths_array.size != n_hinges:
            raise ValueError(f"lengths must have one entry per curve ({n_hinges}); got {lengths_array.size}.")
        n_points = curves[0].curvature.size
        for i, curve in enumerate(curves):
            if curve.curvature.size != n_points:
                raise ValueError(
                    f"curves[{i}] has {curve.curvature.size} samples; all curves must have {n_points} "
                    "(build them with the same n_points)."
                )
            step = np.diff(curve.curvature)
            # the tables are read by index, θ_j = j Δθ: the grid must start at 0 and be uniform
            if curve.curvature[0] != 0.0 or not np.allclose(step, step[0], rtol=1e-9, atol=0.0):
                raise ValueError(
                    f"curves[{i}] is not on a uniform curvature grid from 0 (use moment_curvature())."
                )
        if torsional_rigidity is None:
            gj = np.zeros(n_hinges)
        else:
            gj = check_array(torsional_rigidity=torsional_rigidity, low=0.0, high=1e12, unit="N·m²", ndim=1)
            if gj.size != n_hinges:
                raise ValueError(f"torsional_rigidity must have {n_hinges} entries; got {gj.size}.")

        moment = np.array([c.moment for c in curves])
        ei = np.array([c.bending_stiffness for c in curves])
        k_e = ei / lengths_array
        rotation = np.array([c.curvature for c in curves]) * lengths_array[:, None]
        plastic = rotation - moment / k_e[:, None]
        # The exact backbone never stiffens beyond EI, so α is non-decreasing; clip the
        # round-off (~1e-16 rad) that would otherwise give negative dissipation.
        plastic = np.maximum.accumulate(np.maximum(plastic, 0.0), axis=1)
        work = np.zeros_like(moment)
        work[:, 1:] = np.cumsum(0.5 * (moment[:, 1:] + moment[:, :-1]) * np.diff(plastic, axis=1), axis=1)
        rotation_step = rotation[:, 1] - rotation[:, 0]
        if end_curves is None:
            gradient_table = plastic[:, None, :].copy()
            pairs, scale = np.full((n_hinges, 2), -1, dtype=np.intp), np.zeros(n_hinges)
        else:
            if len(end_curves) != n_hinges or gradient_pairs is None or gradient_scale is None:
                raise ValueError(f"end_curves needs one pair per curve ({n_hinges}) and the gradient stencil.")
            mid = [section_plastic_curvature(c.moment, c.curvature) for c in curves]
            ends = [tuple(section_plastic_curvature(m, k) for m, k in pair) for pair in end_curves]
            gradient_table = plastic_zone_tables(rotation_step, n_points, lengths_array, k_e, mid, ends)
            pairs = np.ascontiguousarray(gradient_pairs, dtype=np.intp).reshape(n_hinges, 2)
            scale = np.asarray(gradient_scale, dtype=float).reshape(n_hinges)
        return cls(
            lengths=lengths_array,
            bending_stiffness=k_e,
            torsional_stiffness=gj / lengths_array,
            rotation_step=rotation_step,
            moment_table=moment,
            plastic_table=plastic,
            work_table=work,
            outer_radius=np.array([c.outer_radius for c in curves]),
            gradient_table=np.ascontiguousarray(gradient_table),
            gradient_pairs=pairs,
            gradient_scale=scale,
        )

    # ------------------------------------------------------------------ sizes
    @property
    def n_hinges(self) -> int:
        """Number of hinges."""
        return int(self.lengths.size)

    @property
    def n_points(self) -> int:
        """Samples per backbone table."""
        return int(self.moment_table.shape[1])

    @property
    def failure_rotation(self) -> FloatArray:
        """Rotation at the failure curvature, θ_f = κ_f l [rad]."""
        return self.rotation_step * (self.n_points - 1)

    def backbone_outer_strain(self, flexibility: npt.ArrayLike | None = None) -> FloatArray:
        """Outer-fibre material strain at each backbone sample [-], shape (n_hinges, n_points).

        The strain of a hinge loaded monotonically from the virgin state to the table's
        moment ``moment_table[:, j]``. With a bend flexibility factor k the material
        rotation is :func:`material_rotation`.
        """
        k = np.ones(self.n_hinges) if flexibility is None else np.asarray(flexibility, dtype=float)
        rotation = np.arange(self.n_points)[None, :] * self.rotation_step[:, None]
        material = material_rotation(rotation, self.plastic_table, k[:, None])
        return material / self.lengths[:, None] * self.outer_radius[:, None]

    def initial_state(self) -> HingeState:
        """A virgin state for these hinges."""
        return HingeState.zeros(self.n_hinges)

    # ------------------------------------------------------------------ hot path
    def _buffers(self) -> dict[str, np.ndarray]:
        if not self._scratch:
            s = self._scratch
            s["moment"] = np.empty((2, self.n_hinges))
            s["inv_step"] = 1.0 / self.rotation_step
            s["theta_fail"] = self.failure_rotation.copy()
            s["gradient_mapping"] = gradient_mapping()
        return self._scratch

    def kernel_tables(self) -> tuple[FloatArray, FloatArray, FloatArray, npt.NDArray[np.intp], FloatArray, FloatArray]:
        """1/Δθ of every hinge's table [1/rad], its failure rotation [rad], the C-contiguous
        plastic table α(θ, r) [rad], the gradient stencil (pairs, scale) and the gradient nodes'
        mapping (:func:`mjgear.structure.plastic_zone.gradient_mapping`): what the compiled update
        (:mod:`mjgear.kernels.callback`) reads (arguments, not compiled-in constants, so that numba's
        cache cannot keep an old node layout)."""
        s = self._scratch or self._buffers()
        return (s["inv_step"], s["theta_fail"], self.gradient_table, self.gradient_pairs, self.gradient_scale,
                s["gradient_mapping"])

    def update(self, bending_rotation: FloatArray, state: HingeState) -> FloatArray:
        """Bending moments for the current rotations; advances ``state`` in place.

        Parameters
        ----------
        bending_rotation : ndarray, shape (2, n_hinges)
            Total bending rotation θ of every hinge about its two bending axes [rad],
            C-contiguous float64.
        state : HingeState
            Plastic state, updated in place.

        Returns
        -------
        ndarray, shape (2, n_hinges)
            Bending moments M = k_e (θ − θ_p) [N·m]. The array is a buffer owned by
            the law and overwritten by the next call: copy it to keep it.
        """
        s = self._scratch or self._buffers()
        moment = s["moment"]
        _kernels.hinge_update(
            bending_rotation,
            state.plastic_rotation,
            state.accumulated_plastic_rotation,
            state.equivalent_rotation,
            state.moment_gradient,
            state.plastic_work,
            *self.kernel_tables(),
            self.bending_stiffness,
            moment,
        )
        return moment

    def update_numpy(self, bending_rotation: FloatArray, state: HingeState) -> FloatArray:
        """The same update as :meth:`update` in vectorized numpy (the reference).

        Parameters
        ----------
        bending_rotation : ndarray, shape (2, n_hinges)
            Total bending rotation θ of every hinge about its two bending axes [rad].
        state : HingeState
            Plastic state, updated in place.

        Returns
        -------
        ndarray, shape (2, n_hinges)
            Bending moments M = k_e (θ − θ_p) [N·m]. The array is a buffer owned by
            the law and overwritten by the next call: copy it to keep it.
        """
        theta_p = state.plastic_rotation
        k_e = self.bending_stiffness
        d = bending_rotation - theta_p
        r = np.hypot(d[0], d[1])
        theta = np.maximum(r + state.accumulated_plastic_rotation, state.equivalent_rotation)  # θ* never decreases
        loading = theta > state.equivalent_rotation
        table = self.gradient_table
        n_gradients = table.shape[1]
        if n_gradients > 1:  # and linear in the element's moment gradient r
            v = (gradient_coordinate(np.nan_to_num(state.moment_gradient)) + 1.0) * 0.5 * (n_gradients - 1)
            v = np.maximum(v, 0.0)
            g = np.minimum(np.floor(v), n_gradients - 2.0).astype(np.intp)
            w = v - g
        else:
            g, w = np.zeros(self.n_hinges, dtype=np.intp), np.zeros(self.n_hinges)
        alpha = self._table_alpha(theta, g, w)
        if n_gradients > 1:  # the table's increment at this gradient (the kernel's rule)
            alpha = state.accumulated_plastic_rotation + alpha - self._table_alpha(state.equivalent_rotation, g, w)
        flowing = loading & (alpha > state.accumulated_plastic_rotation)
        old_alpha = state.accumulated_plastic_rotation
        yield_before = k_e * (state.equivalent_rotation - old_alpha)
        yield_after = k_e * (theta - alpha)
        state.plastic_work[:] += np.where(flowing, 0.5 * (yield_before + yield_after) * (alpha - old_alpha), 0.0)
        # Δα along the current direction d/|d| (radial return); Δα = 0 where elastic.
        scale = np.where(flowing, (alpha - old_alpha) / np.maximum(r, _TINY_ROTATION), 0.0)
        theta_p += d * scale
        state.accumulated_plastic_rotation[:] = np.where(flowing, alpha, old_alpha)
        state.equivalent_rotation[:] = theta
        moment = (self._scratch or self._buffers())["moment"]
        np.subtract(bending_rotation, theta_p, out=moment)
        moment *= k_e
        state.moment_gradient[:] = moment_gradient(moment, self.gradient_pairs, self.gradient_scale)
        return moment

    def _table_alpha(self, theta: FloatArray, g: npt.NDArray[np.intp], w: FloatArray) -> FloatArray:
        """α of every hinge's table at rotations θ* and gradient nodes g + w (numpy)."""
        table = self.gradient_table
        excess = np.maximum(theta - self.failure_rotation, 0.0)
        u = np.minimum((theta - excess) / self.rotation_step, self.n_points - 1.0)
        j = np.minimum(np.floor(u), self.n_points - 2.0).astype(np.intp)
        f = u - j
        rows = np.arange(self.n_hinges)
        low = table[rows, g, j] + f * (table[rows, g, j + 1] - table[rows, g, j])
        gh = np.minimum(g + 1, table.shape[1] - 1)
        high = table[rows, gh, j] + f * (table[rows, gh, j + 1] - table[rows, gh, j])
        return low + w * (high - low) + excess

    def torsion_moment(self, torsion_rotation: FloatArray) -> FloatArray:
        """Elastic torsion moments GJ/l · φ [N·m] for rotations φ [rad], shape (n_hinges,)."""
        return self.torsional_stiffness * torsion_rotation

    # ------------------------------------------------------------------ post-processing
    def backbone_moment(self, rotation: npt.ArrayLike) -> FloatArray:
        """Backbone moment B(θ) [N·m] of every hinge at rotation magnitude θ [rad], shape (n_hinges,)."""
        theta = np.broadcast_to(np.abs(np.asarray(rotation, dtype=float)), (self.n_hinges,))
        u = np.minimum(theta / self.rotation_step, self.n_points - 1.0)
        j = np.minimum(np.floor(u).astype(np.intp), self.n_points - 2)
        f = u - j
        rows = np.arange(self.n_hinges)
        m0 = self.moment_table[rows, j]
        return m0 + f * (self.moment_table[rows, j + 1] - m0)

    def energy(self, state: HingeState, bending_rotation: FloatArray, torsion_rotation: FloatArray | None = None) -> HingeEnergy:
        """Stored elastic and dissipated plastic energy of all hinges [J]
        (the plastic work: :meth:`plastic_work`)."""
        elastic_rotation = np.asarray(bending_rotation, dtype=float) - state.plastic_rotation
        elastic = 0.5 * np.sum(self.bending_stiffness * np.sum(elastic_rotation**2, axis=0))
        if torsion_rotation is not None:
            elastic += 0.5 * np.sum(self.torsional_stiffness * np.asarray(torsion_rotation) ** 2)
        plastic = self.plastic_work(state.equivalent_rotation)
        return HingeEnergy(elastic=float(elastic), plastic=float(plastic.sum()), plastic_per_hinge=plastic)

    def plastic_work(self, equivalent_rotation: npt.ArrayLike) -> FloatArray:
        """Plastic work W(θ*) of every hinge [J] for equivalent rotations θ* [rad] of
        shape (..., n_hinges) (one state, or a history of them).

        W(θ*) = ∫_0^α H dα read exactly from the piecewise-linear table (trapezoid in α
        within a segment), plus M_u times any plastic rotation beyond failure.
        """
        theta = np.asarray(equivalent_rotation, dtype=float)
        theta_fail = self.failure_rotation
        u = np.minimum(theta, theta_fail) / self.rotation_step
        j = np.minimum(np.floor(u).astype(np.intp), self.n_points - 2)
        rows = np.arange(self.n_hinges)
        f = u - j
        alpha_j = self.plastic_table[rows, j]
        alpha = alpha_j + f * (self.plastic_table[rows, j + 1] - alpha_j)
        m_j = self.moment_table[rows, j]
        m = m_j + f * (self.moment_table[rows, j + 1] - m_j)
        plastic = self.work_table[rows, j] + 0.5 * (alpha - alpha_j) * (m_j + m)
        return plastic + self.moment_table[:, -1] * np.maximum(theta - theta_fail, 0.0)
