"""Reference solution: a large-deflection elastic–plastic cantilever under a tip dead load.

An independent check of the hinge-chain model (no MuJoCo, no hinges): a
Kirchhoff rod clamped at s = 0 along +x, loaded at the tip s = L by a force P
along +y of fixed direction (a dead load; the tip is free to move along x and to
rotate), with the nonlinear moment–curvature backbone of a
:class:`~mjgear.structure.section.MomentCurvature`, then unloaded to P = 0.

Formulation
-----------
The bending moment is ``M(s) = P (x_tip − x(s))`` and the kinematics are
``ψ' = κ(M)``, ``x' = cos ψ``, ``y' = sin ψ`` with ψ(0) = x(0) = y(0) = 0. Since
``dM/ds = −P cos ψ``, ``d(sin ψ)/ds = κ cos ψ = −κ(M) M'/P``, which integrates
exactly (a first integral, the dual of the elastica's energy integral)::

    sin ψ = [G(M0) − G(M)] / P,    G(M) = ∫_0^M κ(m) dm,

with M0 = P x_tip the root moment and G the complementary energy per unit
length of the backbone. M falls monotonically from M0 at the clamp to 0 at the
tip (for ψ < 90°), so M serves as the integration variable and the problem
reduces to two quadratures over [0, M0] (``dx = −dM/P``)::

    L = ∫_0^{M0} dM / (P cos ψ),       y_tip = ∫_0^{M0} tan ψ dM / P,

two equations for the two unknowns (P, M0): for a given P the length equation
fixes M0 (monotone in M0, solved with ``brentq``), and an outer ``brentq`` on P
meets the requested tip deflection. κ(M) is the piecewise-linear inverse of
the sampled backbone, so G is piecewise quadratic and evaluated exactly; the
quadratures are trapezoidal on ``n_nodes`` uniform moments (error O(n⁻²),
below 1e-6 relative at the default 2001 nodes).

Loading is proportional, so each section's curvature grows monotonically and
the backbone applies. On unloading to P = 0 every section unloads elastically
with slope EI: ``κ_res = κ_max − M_max/EI``. The residual shape follows from the
same kinematics with κ_res, integrated along uniform arc-length nodes
(trapezoid). Moments beyond the curve's ultimate moment are not reachable: the
section fails there, and a deflection that needs more raises ``ValueError``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy.integrate import cumulative_trapezoid
from scipy.optimize import brentq

from mjgear._validation import check_array, check_range
from mjgear.structure.section import MomentCurvature

FloatArray = npt.NDArray[np.float64]

DEFAULT_N_NODES = 2001
"""Default number of quadrature moments and of output arc-length nodes."""

_RTOL = 4.0 * np.finfo(float).eps  # brentq relative tolerance (its minimum)
_XTOL = 1e-14  # brentq absolute tolerance, relative to each bracket's scale


@dataclass(frozen=True, eq=False)
class ElasticaSolution:
    """The loaded and unloaded state of an elastic–plastic cantilever under a tip dead load.

    Attributes
    ----------
    load : float
        Tip load P that gives the requested tip deflection [N].
    tip_deflection : float
        Tip displacement along the load, as requested [m].
    tip_axial_displacement : float
        Tip displacement along the original axis, x_tip − L [m] (negative: shortening).
    residual_tip_deflection : float
        Permanent tip displacement along the load after unloading to P = 0 [m].
    arc_length : ndarray, shape (n_nodes,)
        Uniform arc-length nodes s from 0 (clamp) to L (tip) [m].
    curvature_max : ndarray, shape (n_nodes,)
        Curvature at peak load at the nodes [1/m].
    residual_curvature : ndarray, shape (n_nodes,)
        Curvature after elastic unloading to P = 0, κ_max − M_max/EI [1/m].
    root_moment : float
        Bending moment at the clamp at peak load, P x_tip [N·m].
    """

    load: float
    tip_deflection: float
    tip_axial_displacement: float
    residual_tip_deflection: float
    arc_length: FloatArray = field(repr=False)
    curvature_max: FloatArray = field(repr=False)
    residual_curvature: FloatArray = field(repr=False)
    root_moment: float


class _InverseBackbone:
    """κ(M), the piecewise-linear inverse of a sampled backbone, and its integral G(M)."""

    def __init__(self, curve: MomentCurvature) -> None:
        moment = np.asarray(curve.moment, dtype=float)
        curvature = np.asarray(curve.curvature, dtype=float)
        if moment.ndim != 1 or moment.shape != curvature.shape or moment.size < 2:
            raise ValueError(
                f"curve.moment and curve.curvature must be 1-D arrays of equal size >= 2; "
                f"got shapes {moment.shape} and {curvature.shape}."
            )
        if not (np.all(np.diff(moment) > 0.0) and np.all(np.diff(curvature) > 0.0)):
            raise ValueError("curve.moment and curve.curvature must be strictly increasing.")
        if moment[0] != 0.0 or curvature[0] != 0.0:
            raise ValueError(f"the curve must start at (0, 0); got ({curvature[0]:.6g}, {moment[0]:.6g}).")
        self.moment = moment
        self.curvature = curvature
        self.slope = np.diff(curvature) / np.diff(moment)  # dκ/dM on each segment [1/(N·m²)]
        self.energy_nodes = np.concatenate(([0.0], cumulative_trapezoid(curvature, moment)))  # G at the nodes
        self.ultimate_moment = float(moment[-1])
        self.ultimate_energy = float(self.energy_nodes[-1])

    def _segment(self, moment: FloatArray) -> FloatArray:
        return np.clip(np.searchsorted(self.moment, moment, side="right") - 1, 0, self.slope.size - 1)

    def kappa(self, moment: npt.ArrayLike) -> FloatArray:
        """κ(M) [1/m] for 0 <= M <= M_ult."""
        return np.interp(moment, self.moment, self.curvature)

    def energy(self, moment: npt.ArrayLike) -> FloatArray:
        """G(M) = ∫_0^M κ dm [N] (exact for the piecewise-linear κ(M))."""
        m = np.asarray(moment, dtype=float)
        i = self._segment(m)
        d = m - self.moment[i]
        return self.energy_nodes[i] + d * (self.curvature[i] + 0.5 * self.slope[i] * d)

    def energy_inverse(self, energy: float) -> float:
        """The moment M with G(M) = energy, for 0 <= energy <= G(M_ult) [N·m]."""
        i = int(np.clip(np.searchsorted(self.energy_nodes, energy, side="right") - 1, 0, self.slope.size - 1))
        g = max(energy - self.energy_nodes[i], 0.0)
        k = self.curvature[i]
        # Root of ½ c d² + k d − g = 0 in the cancellation-free form (k = 0 on the first segment).
        d = 2.0 * g / (k + math.sqrt(k * k + 2.0 * self.slope[i] * g))
        return float(min(self.moment[i] + d, self.ultimate_moment))


class _Cantilever:
    """Quadratures of one cantilever (backbone, length, resolution); caches the failure state."""

    def __init__(self, curve: MomentCurvature, length: float, n_nodes: int) -> None:
        self.curve = curve
        self.backbone = _InverseBackbone(curve)
        self.length = length
        self.n_nodes = n_nodes
        self.t = np.linspace(0.0, 1.0, n_nodes)  # M = M0 t: t = 0 at the tip, 1 at the clamp
        self.weights = np.full(n_nodes, 1.0 / (n_nodes - 1))  # trapezoid weights on t
        self.weights[[0, -1]] *= 0.5
        self._failure: tuple[float, float] | None = None

    # -- quadratures ------------------------------------------------------------------
    def _cos_psi(self, load: float, root_moment: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        moment = root_moment * self.t
        sin_psi = (self.backbone.energy(root_moment) - self.backbone.energy(moment)) / load
        with np.errstate(invalid="ignore"):
            cos_psi = np.sqrt(np.clip(1.0 - sin_psi**2, 0.0, None))
        return moment, sin_psi, cos_psi

    def arc_length(self, load: float, root_moment: float) -> float:
        """L(P, M0) = ∫ dM / (P cos ψ) [m]; a large finite number where ψ reaches 90°."""
        _, _, cos_psi = self._cos_psi(load, root_moment)
        with np.errstate(divide="ignore"):
            value = root_moment / load * float(self.weights @ (1.0 / cos_psi))
        return value if math.isfinite(value) else 1e6 * self.length

    def tip_deflection(self, load: float, root_moment: float) -> float:
        """y_tip(P, M0) = ∫ tan ψ dM / P [m]."""
        _, sin_psi, cos_psi = self._cos_psi(load, root_moment)
        return root_moment / load * float(self.weights @ (sin_psi / cos_psi))

    # -- root finding -----------------------------------------------------------------
    def root_moment(self, load: float) -> float:
        """The root moment M0 that makes the arc length L at tip load P [N·m] (clamped at M_ult)."""
        backbone = self.backbone
        if backbone.ultimate_energy <= load:
            high = backbone.ultimate_moment
        else:  # the tip would turn past 90° before the section reaches its ultimate moment
            high = backbone.energy_inverse(load)
        if self.arc_length(load, high) <= self.length:
            return high
        return brentq(
            lambda m0: self.arc_length(load, m0) - self.length, 0.0, high, xtol=_XTOL * high, rtol=_RTOL
        )

    def failure(self) -> tuple[float, float]:
        """(P, y_tip) with the clamp at the ultimate moment: the largest reachable state."""
        if self._failure is None:
            m_ult = self.backbone.ultimate_moment
            g_ult = self.backbone.ultimate_energy
            # L(P) at fixed M0 falls with P: unbounded as sin ψ_tip = G/P → 1; below L at the top.
            low = g_ult * (1.0 + 1e-12)
            high = max(2.0 * g_ult, 2.0 * m_ult / self.length)
            load = brentq(
                lambda p: self.arc_length(p, m_ult) - self.length, low, high, xtol=_XTOL * high, rtol=_RTOL
            )
            self._failure = (load, self.tip_deflection(load, m_ult))
        return self._failure

    def load_for(self, tip_deflection: float) -> tuple[float, float]:
        """(P, M0) that give the tip deflection; ValueError past the ultimate moment."""
        failure_load, failure_deflection = self.failure()
        if tip_deflection > failure_deflection:
            raise ValueError(
                f"tip_deflection {tip_deflection:.6g} m needs a root moment beyond the ultimate moment "
                f"{self.backbone.ultimate_moment:.6g} N·m: the section fails at a tip deflection of "
                f"{failure_deflection:.6g} m (tip load {failure_load:.6g} N)."
            )

        def mismatch(load: float) -> float:
            if load <= 0.0:
                return -tip_deflection
            return self.tip_deflection(load, self.root_moment(load)) - tip_deflection

        load = brentq(mismatch, 0.0, failure_load, xtol=_XTOL * failure_load, rtol=_RTOL)
        return load, self.root_moment(load)

    # -- the solution -------------------------------------------------------------------
    def solve(self, tip_deflection: float) -> ElasticaSolution:
        load, root_moment = self.load_for(tip_deflection)
        moment, _, cos_psi = self._cos_psi(load, root_moment)
        # s(M) from the clamp (M = M0, s = 0) to the tip (M = 0, s = L), on the quadrature moments.
        ds_dm = 1.0 / (load * cos_psi)
        s_from_tip = cumulative_trapezoid(ds_dm, moment, initial=0.0)
        s_of_moment = s_from_tip[-1] - s_from_tip  # increasing towards the clamp → flip for interp
        arc_length = np.linspace(0.0, self.length, self.n_nodes)
        scale = s_of_moment[0] / self.length  # = 1 up to the root-finding tolerance
        moment_at_s = np.interp(arc_length * scale, s_of_moment[::-1], moment[::-1])
        moment_at_s[0], moment_at_s[-1] = root_moment, 0.0
        curvature_max = self.backbone.kappa(moment_at_s)
        residual_curvature = curvature_max - moment_at_s / self.curve.bending_stiffness
        residual_angle = cumulative_trapezoid(residual_curvature, arc_length, initial=0.0)
        residual_tip_deflection = float(np.trapezoid(np.sin(residual_angle), arc_length))
        x_tip = root_moment / load
        return ElasticaSolution(
            load=float(load),
            tip_deflection=float(tip_deflection),
            tip_axial_displacement=float(x_tip - self.length),
            residual_tip_deflection=residual_tip_deflection,
            arc_length=arc_length,
            curvature_max=curvature_max,
            residual_curvature=residual_curvature,
            root_moment=float(root_moment),
        )


def _cantilever(curve: MomentCurvature, length: float, n_nodes: int) -> _Cantilever:
    length = check_range(length=length, low=0.0, low_inclusive=False, unit="m")
    n_nodes = int(check_range(n_nodes=n_nodes, low=3, high=1_000_001))
    return _Cantilever(curve, length, n_nodes)


def cantilever_tip_load(
    curve: MomentCurvature,
    length: float,
    tip_deflection: float,
    *,
    n_nodes: int = DEFAULT_N_NODES,
) -> ElasticaSolution:
    """Tip dead load, peak shape and residual shape of a cantilever at a given tip deflection.

    Parameters
    ----------
    curve : MomentCurvature
        Moment–curvature backbone of the (uniform) section; M(κ) strictly increasing.
    length : float
        Cantilever length L [m].
    tip_deflection : float
        Tip displacement along the load [m], in (0, L).
    n_nodes : int
        Quadrature moments and output arc-length nodes (error O(n⁻²)).

    Returns
    -------
    ElasticaSolution

    Raises
    ------
    ValueError
        For out-of-range input, and when the deflection needs a root moment beyond
        the curve's ultimate moment (the section fails first).
    """
    cantilever = _cantilever(curve, length, n_nodes)
    tip_deflection = check_range(
        tip_deflection=tip_deflection,
        low=0.0,
        high=cantilever.length,
        low_inclusive=False,
        high_inclusive=False,
        unit="m",
    )
    return cantilever.solve(tip_deflection)


def cantilever_load_deflection(
    curve: MomentCurvature,
    length: float,
    tip_deflections: npt.ArrayLike,
    *,
    n_nodes: int = DEFAULT_N_NODES,
) -> FloatArray:
    """Tip loads for a list of tip deflections on monotonic loading [N].

    Each load is that of :func:`cantilever_tip_load` (loading is proportional, so
    the loading curve does not depend on the path between the listed points).

    Parameters
    ----------
    curve : MomentCurvature
        Moment–curvature backbone of the section.
    length : float
        Cantilever length L [m].
    tip_deflections : array_like, shape (n,)
        Tip displacements along the load [m], each in (0, L).
    n_nodes : int
        Quadrature moments (error O(n⁻²)).

    Returns
    -------
    ndarray, shape (n,)
        Tip load P for each deflection [N].
    """
    cantilever = _cantilever(curve, length, n_nodes)
    deflections = check_array(
        tip_deflections=tip_deflections,
        low=0.0,
        high=cantilever.length,
        low_inclusive=False,
        high_inclusive=False,
        unit="m",
        ndim=1,
    )
    return np.array([cantilever.load_for(float(d))[0] for d in deflections])
