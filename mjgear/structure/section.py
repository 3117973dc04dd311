"""Circular tube sections and their moment–curvature curves.

Two methods (docs/design.md §3):

* ``"fiber"``: exact integration of σ(ε = κ y) over the annulus
  (Kirchhoff–Love: plane sections stay plane). In polar coordinates
  ``M(κ) = ∫_r^R ρ² F(κ ρ) dρ`` with the *ring function*
  ``F(e) = ∫_0^{2π} σ(e sin φ) sin φ dφ`` that depends on the material only, so
  it is tabulated once per material and every tube reuses it.
* ``"cozzone"``: Cozzone's fictitious trapezoidal stress (the paper's Eq. 2)
  ``M d/J = σ_max + (2 Q d / J − 1) σ0(ε_max)`` with σ0 calibrated on a
  rectangular section (the paper's Eq. 1):
  ``σ0 = 2 [(3/ε_m²) ∫_0^{ε_m} σ ε dε − σ(ε_m)]``.

Curves are sampled on a uniform curvature grid from 0 to the failure curvature
(outer fibre at the failure strain); the hinge law relies on that uniformity.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import numpy.typing as npt
from scipy.interpolate import CubicSpline

from mjgear._validation import check_choice, check_range
from mjgear.structure.materials import Material

FloatArray = npt.NDArray[np.float64]
Method = Literal["fiber", "cozzone"]
METHODS: tuple[str, ...] = ("fiber", "cozzone")

DEFAULT_N_POINTS = 801
"""Default number of curvature samples (uniform, 0 to failure): the strain step at
7075-T6's 11 % failure strain is 1.4e-4, ~1/65 of the yield strain."""

_RING_TABLE_POINTS = 4097  # samples of the ring function F(e) on [0, ε_f]
_RING_PHI_POINTS = 96  # Gauss–Legendre points in φ on [0, π/2]
_RADIAL_POINTS = 24  # Gauss–Legendre points across the wall
_COZZONE_POINTS = 64  # Gauss–Legendre points in ε for ∫ σ ε dε


@dataclass(frozen=True)
class TubeSection:
    """A circular tube, optionally with a bonded concentric sleeve of the same material.

    Parameters
    ----------
    outer_diameter : float
        Outer diameter of the tube D [m].
    inner_diameter : float
        Inner diameter d [m], 0 <= d < D (0: a solid bar).
    sleeve_thickness : float
        Wall thickness of an outer reinforcing sleeve [m] (0: none). The sleeve is
        taken as bonded (riveted) to the tube, so the section acts as one tube of
        outer diameter D + 2 t_s; where along a member it sits is the geometry's
        business.
    """

    outer_diameter: float
    inner_diameter: float
    sleeve_thickness: float = 0.0

    def __post_init__(self) -> None:
        check_range(outer_diameter=self.outer_diameter, low=0.0, low_inclusive=False, high=1.0, unit="m")
        check_range(
            inner_diameter=self.inner_diameter,
            low=0.0,
            high=self.outer_diameter,
            high_inclusive=False,
            unit="m",
        )
        check_range(sleeve_thickness=self.sleeve_thickness, low=0.0, high=0.1, unit="m")

    @classmethod
    def from_wall(cls, outer_diameter: float, wall_thickness: float, *, sleeve_thickness: float = 0.0) -> TubeSection:
        """Build from the outer diameter and the wall thickness [m]."""
        check_range(outer_diameter=outer_diameter, low=0.0, low_inclusive=False, high=1.0, unit="m")
        check_range(
            wall_thickness=wall_thickness,
            low=0.0,
            low_inclusive=False,
            high=outer_diameter / 2.0,
            unit="m",
        )
        return cls(outer_diameter, outer_diameter - 2.0 * wall_thickness, sleeve_thickness)

    def with_sleeve(self, sleeve_thickness: float) -> TubeSection:
        """The same tube with a reinforcing sleeve of the given thickness [m]."""
        return TubeSection(self.outer_diameter, self.inner_diameter, sleeve_thickness)

    # --------------------------------------------------------------- geometry
    @property
    def effective_outer_diameter(self) -> float:
        """Outer diameter of the load-carrying annulus, sleeve included [m]."""
        return self.outer_diameter + 2.0 * self.sleeve_thickness

    @property
    def outer_radius(self) -> float:
        """Distance of the outer fibre from the neutral axis, d = D_eff/2 [m]."""
        return 0.5 * self.effective_outer_diameter

    @property
    def inner_radius(self) -> float:
        """Inner radius [m]."""
        return 0.5 * self.inner_diameter

    @property
    def wall_thickness(self) -> float:
        """Wall thickness of the annulus, sleeve included [m]."""
        return self.outer_radius - self.inner_radius

    @property
    def area(self) -> float:
        """Cross-section area A = π/4 (D² − d²) [m²]."""
        return np.pi / 4.0 * (self.effective_outer_diameter**2 - self.inner_diameter**2)

    @property
    def second_moment(self) -> float:
        """Second moment of area about a diameter I = π/64 (D⁴ − d⁴) [m⁴]."""
        return np.pi / 64.0 * (self.effective_outer_diameter**4 - self.inner_diameter**4)

    @property
    def polar_moment(self) -> float:
        """Polar second moment J = 2 I [m⁴] (torsion constant of a round tube)."""
        return 2.0 * self.second_moment

    @property
    def first_moment_half(self) -> float:
        """First moment of the half section about the neutral axis Q = (D³ − d³)/12 [m³]."""
        return (self.effective_outer_diameter**3 - self.inner_diameter**3) / 12.0

    @property
    def elastic_section_modulus(self) -> float:
        """S = I / (D/2) [m³]."""
        return self.second_moment / self.outer_radius

    @property
    def plastic_section_modulus(self) -> float:
        """Z = 2 Q = (D³ − d³)/6 [m³]: the fully plastic moment is Z σ_y."""
        return 2.0 * self.first_moment_half

    @property
    def shape_factor(self) -> float:
        """Cozzone's k = 2 Q d / I = Z/S [-] (thin tube 4/π, solid bar 16/(3π))."""
        return self.plastic_section_modulus / self.elastic_section_modulus

    def mass_per_length(self, density: float) -> float:
        """Mass per unit length ρ A [kg/m] for a density [kg/m³]."""
        return density * self.area


@dataclass(frozen=True, eq=False)
class MomentCurvature:
    """A monotonic moment–curvature curve of one tube section.

    Attributes
    ----------
    method : {"fiber", "cozzone"}
        How the curve was computed.
    curvature : ndarray, shape (n_points,)
        Uniform grid from 0 to ``failure_curvature`` [1/m].
    moment : ndarray, shape (n_points,)
        Bending moment [N·m].
    bending_stiffness : float
        Initial slope E I [N·m²].
    yield_moment, yield_curvature : float
        Moment [N·m] and curvature [1/m] with the outer fibre at Fty.
    ultimate_moment, failure_curvature : float
        Moment [N·m] and curvature [1/m] with the outer fibre at the failure strain.
    outer_radius : float
        Outer fibre distance d [m]: the outer strain is κ d.
    flexibility_factor : float
        Bend flexibility factor k >= 1 the curve includes (1: a straight tube). With
        k > 1 the curvature axis is the *effective* curvature κ + (k − 1) M/EI: the
        elastic part is k times more flexible, the plastic part unchanged
        (see :meth:`with_flexibility`).
    """

    method: str
    curvature: FloatArray = field(repr=False)
    moment: FloatArray = field(repr=False)
    bending_stiffness: float
    yield_moment: float
    yield_curvature: float
    ultimate_moment: float
    failure_curvature: float
    outer_radius: float
    flexibility_factor: float = 1.0

    def moment_at(self, curvature: npt.ArrayLike) -> FloatArray:
        """M(κ) [N·m], linear between samples, odd in κ [1/m], flat at the ultimate
        moment beyond the failure curvature."""
        kappa = np.asarray(curvature, dtype=float)
        return np.copysign(np.interp(np.abs(kappa), self.curvature, self.moment), kappa)

    def outer_strain(self, curvature: npt.ArrayLike) -> FloatArray:
        """Outer-fibre strain [-] at a curvature of this curve's axis [1/m].

        For a curve with a flexibility factor k the axis is the effective curvature;
        the material curvature is κ − (k − 1) M/EI (EI of the straight tube, which is
        k times ``bending_stiffness``), and the strain is that times d.
        """
        kappa = np.asarray(curvature, dtype=float)
        if self.flexibility_factor != 1.0:
            extra = (self.flexibility_factor - 1.0) * self.moment_at(kappa) / (self.flexibility_factor * self.bending_stiffness)
            kappa = kappa - extra
        return kappa * self.outer_radius

    def with_flexibility(self, flexibility_factor: float) -> MomentCurvature:
        """The curve of a bend whose elastic bending flexibility is k times a straight tube's.

        Curved tubes ovalize under bending (von Kármán); pipe-stress practice
        (ASME B31.3) multiplies the elastic flexibility by k = 1.65/h. Here only the
        elastic part is scaled: κ_eff = κ + (k − 1) M/EI, the initial slope becomes
        EI/k, and the plastic part of the curve is unchanged (plastic ovalization
        is not modelled). The result is resampled on a uniform grid of κ_eff with
        the same number of points (as the hinge law requires).
        """
        k = check_range(flexibility_factor=flexibility_factor, low=1.0, high=100.0)
        if self.flexibility_factor != 1.0:
            raise ValueError("with_flexibility() applies to a straight-tube curve (flexibility_factor = 1).")
        if k == 1.0:
            return self
        ei = self.bending_stiffness
        effective = self.curvature + (k - 1.0) * self.moment / ei
        grid = np.linspace(0.0, effective[-1], self.curvature.size)
        moment = np.interp(grid, effective, self.moment)
        return MomentCurvature(
            method=self.method,
            curvature=grid,
            moment=moment,
            bending_stiffness=ei / k,
            yield_moment=self.yield_moment,
            yield_curvature=self.yield_curvature + (k - 1.0) * self.yield_moment / ei,
            ultimate_moment=float(moment[-1]),
            failure_curvature=float(grid[-1]),
            outer_radius=self.outer_radius,
            flexibility_factor=k,
        )



@functools.lru_cache(maxsize=32)
def _gauss_legendre(n: int) -> tuple[FloatArray, FloatArray]:
    nodes, weights = np.polynomial.legendre.leggauss(n)
    nodes.flags.writeable = False
    weights.flags.writeable = False
    return nodes, weights


def gauss_legendre(n: int) -> tuple[FloatArray, FloatArray]:
    """Gauss–Legendre nodes and weights on [−1, 1] (cached, read-only: computing them
    was 40 % of a gear model's generation)."""
    return _gauss_legendre(int(n))


def bend_flexibility_factor(section: TubeSection, bend_radius: float) -> float:
    """ASME B31.3 flexibility factor of a bend, k = 1.65/h ≥ 1 [-].

    h = t R_b / r_m², t the wall thickness, R_b the bend radius of the axis, r_m
    the mean radius of the tube (docs/design.md §3): 76.2 × 6.35 mm at R_b = 150 mm
    gives k ≈ 2.1.
    """
    radius = check_range(bend_radius=bend_radius, low=0.0, low_inclusive=False, high=1e3, unit="m")
    t = section.wall_thickness
    mean_radius = section.outer_radius - 0.5 * t
    h = t * radius / mean_radius**2
    return max(1.0, 1.65 / h)


# ------------------------------------------------------------------ material tables
@functools.lru_cache(maxsize=32)
def _ring_function(material: Material) -> CubicSpline:
    """Spline of F(e) = 4 ∫_0^{π/2} σ(e sin φ) sin φ dφ on [0, ε_f] [Pa]."""
    nodes, weights = gauss_legendre(_RING_PHI_POINTS)
    phi = 0.25 * np.pi * (nodes + 1.0)
    w = 0.25 * np.pi * weights
    e = np.linspace(0.0, material.failure_strain, _RING_TABLE_POINTS)
    stress = material.stress(np.outer(e, np.sin(phi)))
    ring = 4.0 * stress @ (w * np.sin(phi))
    return CubicSpline(e, ring)


def _strain_moment_integral(material: Material, outer_strain: FloatArray) -> FloatArray:
    """P(ε_m) = ∫_0^{ε_m} σ(ε) ε dε [Pa] (Gauss–Legendre, vectorized over ε_m)."""
    nodes, weights = gauss_legendre(_COZZONE_POINTS)
    half = 0.5 * outer_strain[:, None]
    eps = half * (nodes + 1.0)
    return (material.stress(eps) * eps) @ weights * half[:, 0]


def cozzone_stress(material: Material, outer_strain: npt.ArrayLike) -> FloatArray:
    """Cozzone's σ0(ε_max) from the rectangular-section equivalence (paper Eq. 1) [Pa].

    σ0 = 2 [(3/ε_m²) ∫_0^{ε_m} σ ε dε − σ(ε_m)]; σ0 = 0 in the elastic range.
    """
    eps_max = np.atleast_1d(np.asarray(outer_strain, dtype=float))
    sigma_max = material.stress(eps_max)
    sigma_0 = np.zeros_like(eps_max)
    positive = eps_max > 0.0
    p = _strain_moment_integral(material, eps_max[positive])
    sigma_0[positive] = 2.0 * (3.0 * p / eps_max[positive] ** 2 - sigma_max[positive])
    return sigma_0.reshape(np.shape(outer_strain))


def cozzone_moment(
    material: Material,
    outer_strain: npt.ArrayLike,
    *,
    second_moment: float,
    outer_radius: float,
    shape_factor: float,
) -> FloatArray:
    """Cozzone's bending moment, the paper's Eq. (2) [N·m].

    ``M d/J = σ_max + (2 Q d/J − 1) σ0(ε_max)`` with ``2 Q d/J = k`` the shape factor.
    """
    J, d, k = second_moment, outer_radius, shape_factor
    eps_max = np.asarray(outer_strain, dtype=float)
    sigma_max = material.stress(eps_max)
    return J / d * (sigma_max + (k - 1.0) * cozzone_stress(material, eps_max))


def fiber_moment(
    section: TubeSection,
    material: Material,
    curvature: npt.ArrayLike,
    *,
    n_radial: int = _RADIAL_POINTS,
) -> FloatArray:
    """Exact fibre-integrated moment M(κ) = ∫_A σ(κ y) y dA of the annulus [N·m].

    Integrates ρ² F(κ ρ) over the wall (Gauss–Legendre) with the tabulated ring
    function F of the material. Curvatures beyond the failure curvature are
    clipped to it (the curve ends there).
    """
    kappa = np.atleast_1d(np.asarray(curvature, dtype=float))
    magnitude = np.minimum(np.abs(kappa), material.failure_strain / section.outer_radius)
    nodes, weights = gauss_legendre(n_radial)
    r, big_r = section.inner_radius, section.outer_radius
    rho = 0.5 * (big_r - r) * (nodes + 1.0) + r
    w = 0.5 * (big_r - r) * weights
    ring = _ring_function(material)(np.outer(magnitude, rho))
    moment = ring @ (w * rho**2)
    return np.copysign(moment, kappa).reshape(np.shape(curvature))


def moment_curvature(
    section: TubeSection,
    material: Material,
    method: Method = "fiber",
    *,
    n_points: int = DEFAULT_N_POINTS,
) -> MomentCurvature:
    """The moment–curvature curve of ``section`` in ``material``.

    Parameters
    ----------
    section : TubeSection
        The tube.
    material : Material
        Its material.
    method : {"fiber", "cozzone"}
        Exact fibre integration or Cozzone's method (paper Eqs. 1–2).
    n_points : int
        Samples on the uniform curvature grid from 0 to the failure curvature.

    Returns
    -------
    MomentCurvature
    """
    check_choice(METHODS, method=method)
    n_points = int(check_range(n_points=n_points, low=3, high=100_000))
    d = section.outer_radius
    failure_curvature = material.failure_strain / d
    yield_curvature = material.yield_strain / d
    curvature = np.linspace(0.0, failure_curvature, n_points)
    if method == "fiber":
        moment = fiber_moment(section, material, curvature)
        yield_moment = fiber_moment(section, material, yield_curvature)
    else:
        props = dict(
            second_moment=section.second_moment,
            outer_radius=d,
            shape_factor=section.shape_factor,
        )
        moment = cozzone_moment(material, curvature * d, **props)
        yield_moment = cozzone_moment(material, material.yield_strain, **props)
    return MomentCurvature(
        method=method,
        curvature=curvature,
        moment=moment,
        bending_stiffness=material.youngs_modulus * section.second_moment,
        yield_moment=float(yield_moment),
        yield_curvature=float(yield_curvature),
        ultimate_moment=float(moment[-1]),  # the grid ends at the failure curvature
        failure_curvature=float(failure_curvature),
        outer_radius=d,
    )
