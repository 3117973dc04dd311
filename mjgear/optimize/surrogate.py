"""Gaussian-process surrogates of drop metrics over the unit box of the design variables.

One scikit-learn ``GaussianProcessRegressor`` per output (the objective and each metric
constraint): constant × anisotropic Matérn 5/2 + white noise, inputs already scaled to
[0, 1]^d, outputs standardized here (:attr:`Surrogate.output_mean`, :attr:`Surrogate.output_scale`:
the GP is fitted to (y − mean)/scale, as scikit-learn's ``normalize_y`` would). Accuracy is the exact leave-one-out
(LOO) residual of the fitted GP (Rasmussen & Williams 2006, §5.4.2: r_i = [K⁻¹y]_i /
[K⁻¹]_ii), reported as R² and RMSE per output.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.linalg import solve_triangular
from scipy.spatial.distance import cdist
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import ConstantKernel, Kernel, Matern, Product, Sum, WhiteKernel

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Accuracy:
    """Leave-one-out accuracy of one surrogate output.

    Attributes
    ----------
    r2 : float
        1 − Σ r_i² / Σ (y_i − ȳ)² [-].
    rmse : float
        √(mean r_i²), in the output's unit.
    n : int
        Training points.
    """

    r2: float
    rmse: float
    n: int


SQRT5 = float(np.sqrt(5.0))


def _matern_terms(kernel: Kernel, train: FloatArray) -> tuple[float, FloatArray, FloatArray, float] | None:
    """(c, length scales, training inputs over them, prior variance c + noise) of a fitted
    c × Matérn 5/2 (anisotropic) + white-noise kernel, the one :class:`Surrogate` builds; None
    for any other. Its cross-covariance is c (1 + r + r²/3) e^(−r), r = √5 |(x − x')/ℓ| (the
    white noise adds nothing between distinct points), as scikit-learn's ``Matern(nu=2.5)``."""
    if not (isinstance(kernel, Sum) and isinstance(kernel.k1, Product) and isinstance(kernel.k2, WhiteKernel)
            and isinstance(kernel.k1.k1, ConstantKernel) and isinstance(kernel.k1.k2, Matern)
            and kernel.k1.k2.nu == 2.5):
        return None
    constant = float(kernel.k1.k1.constant_value)
    length_scale = np.broadcast_to(np.asarray(kernel.k1.k2.length_scale, float), (train.shape[1],)).copy()
    return constant, length_scale, train / length_scale, constant + float(kernel.k2.noise_level)


class Surrogate:
    """A GP for one output over the unit box.

    Parameters
    ----------
    dimension : int
    seed : int
        Random state of the hyperparameter restarts (fits are reproducible).
    restarts : int
        Extra starts of the hyperparameter optimization.
    kernel : sklearn kernel, optional
        A fitted kernel (``gp.kernel_`` of an earlier fit) to hold: the GP is conditioned on
        the new data with these hyperparameters, not re-optimized (milliseconds, not seconds).
    """

    def __init__(self, dimension: int, *, seed: int = 0, restarts: int = 2, kernel: Kernel | None = None) -> None:
        if kernel is None:
            kernel = (
                ConstantKernel(1.0, (1e-3, 1e3))
                * Matern(length_scale=np.full(dimension, 0.5), length_scale_bounds=(1e-2, 1e2), nu=2.5)
                + WhiteKernel(1e-4, (1e-10, 1e-1))
            )
            self.gp = GaussianProcessRegressor(kernel=kernel, normalize_y=False, n_restarts_optimizer=restarts,
                                               random_state=seed)
        else:
            self.gp = GaussianProcessRegressor(kernel=kernel, normalize_y=False, optimizer=None)
        self.dimension = dimension
        self.output_mean = 0.0
        """Mean of the training outputs (the standardization's shift), in the output's unit."""
        self.output_scale = 1.0
        """Standard deviation of the training outputs (1 where they are all equal), in the output's unit."""
        self._matern: tuple[float, FloatArray, FloatArray, float] | None = None

    def fit(self, u: FloatArray, y: FloatArray) -> Surrogate:
        u = np.atleast_2d(np.asarray(u, float))
        y = np.asarray(y, float)
        keep = np.isfinite(y)
        if keep.sum() < 2:
            raise ValueError(f"a surrogate needs at least 2 finite training values; got {int(keep.sum())}.")
        self.output_mean = float(np.mean(y[keep]))
        scale = float(np.std(y[keep]))
        self.output_scale = scale if scale >= 10 * np.finfo(float).eps else 1.0  # all equal: unscaled
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            self.gp.fit(u[keep], (y[keep] - self.output_mean) / self.output_scale)
        self._u, self._y = u[keep], y[keep]
        self._matern = _matern_terms(self.gp.kernel_, self.gp.X_train_)
        return self

    def predict(self, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Mean and standard deviation at unit-box points ``u`` (n, d).

        The posterior of scikit-learn's ``GaussianProcessRegressor.predict`` from its
        fitted factors (``L_``, ``alpha_``) and this surrogate's standardization, without its
        input checks and, for this module's kernel, with the cross-covariance written out
        (:func:`_matern_terms`): an optimizer's subproblem calls this ten thousand times
        (tests/test_optimize.py: equal to ``GaussianProcessRegressor.predict`` to 1e-10)."""
        gp = self.gp
        u = np.atleast_2d(np.asarray(u, float))
        if self._matern is not None:
            constant, length_scale, scaled_train, prior_variance = self._matern
            r = SQRT5 * cdist(u / length_scale, scaled_train)
            k_trans = constant * (1.0 + r + r * r / 3.0) * np.exp(-r)
            prior = np.full(u.shape[0], prior_variance)
        else:
            k_trans = gp.kernel_(u, gp.X_train_)
            prior = gp.kernel_.diag(u)
        mean = k_trans @ gp.alpha_
        v = solve_triangular(gp.L_, k_trans.T, lower=True, check_finite=False)
        variance = np.maximum(prior - np.sum(v * v, axis=0), 0.0)
        return self.output_mean + self.output_scale * mean, np.sqrt(variance) * self.output_scale

    def loo(self) -> Accuracy:
        """Exact leave-one-out residuals of the fitted GP (fixed hyperparameters)."""
        kernel = self.gp.kernel_
        k = kernel(self._u)
        scale = float(np.std(self._y)) or 1.0
        y = (self._y - np.mean(self._y)) / scale
        inverse = np.linalg.inv(k + 1e-10 * np.eye(len(y)))
        residual = (inverse @ y) / np.diag(inverse) * scale
        total = float(np.sum((self._y - np.mean(self._y)) ** 2))
        r2 = 1.0 - float(np.sum(residual**2)) / total if total > 0 else float("nan")
        return Accuracy(r2=r2, rmse=float(np.sqrt(np.mean(residual**2))), n=len(y))
