"""A small Gaussian process for noisy DEM responses on the unit cube."""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from scipy.optimize import minimize

from calib.optimisers.base import SurrogateSettings


class GaussianProcess:
    """GP regression on the unit cube: linear mean + squared-exponential kernel with
    per-dimension length scales + white noise, hyperparameters by maximum marginal
    likelihood. X: (n, d) in [0, 1]; y: (n,)."""

    def __init__(
        self, X: np.ndarray, y: np.ndarray, seed: int = 0, settings: SurrogateSettings | None = None
    ):
        self.settings = settings or SurrogateSettings()
        self.X = np.asarray(X, float)
        self.y = np.asarray(y, float)
        n, d = self.X.shape
        A = np.c_[np.ones(n), self.X]
        # linear trend first: a calibration response is mostly monotone in each parameter
        self.beta = (
            np.linalg.lstsq(A, self.y, rcond=None)[0] if n > d + 1 else np.r_[self.y.mean(), np.zeros(d)]
        )
        r = self.y - A @ self.beta
        self.scale = float(r.std()) or float(self.y.std()) or 1.0
        self.r = r / self.scale
        self._fit(seed)

    def _K(self, A: np.ndarray, B: np.ndarray, ell: np.ndarray, sf2: float) -> np.ndarray:
        D = ((A[:, None, :] - B[None, :, :]) / ell) ** 2
        return sf2 * np.exp(-0.5 * D.sum(-1))

    def _nll(self, theta: np.ndarray) -> float:
        d = self.X.shape[1]
        ell, sf2, sn2 = np.exp(theta[:d]), np.exp(theta[d]), np.exp(theta[d + 1])
        K = self._K(self.X, self.X, ell, sf2) + (sn2 + 1e-8) * np.eye(len(self.X))
        try:
            c = cho_factor(K, lower=True)
        except np.linalg.LinAlgError:
            return 1e10
        a = cho_solve(c, self.r)
        return float(0.5 * self.r @ a + np.log(np.diag(c[0])).sum())

    def _fit(self, seed: int) -> None:
        d = self.X.shape[1]
        rng = np.random.default_rng(seed)
        s = self.settings
        bounds = [tuple(map(math.log, s.length_scale_bounds))] * d + [
            tuple(map(math.log, s.signal_variance_bounds)),
            tuple(map(math.log, s.noise_variance_bounds)),
        ]
        best = None
        starts = [np.r_[np.full(d, math.log(s.start_length_scale)), 0.0, math.log(s.start_noise_variance)]]
        starts += [np.array([rng.uniform(lo, hi) for lo, hi in bounds]) for _ in range(s.restarts)]
        for s in starts:
            res = minimize(self._nll, s, method="L-BFGS-B", bounds=bounds)
            if best is None or res.fun < best.fun:
                best = res
        th = best.x
        self.ell, self.sf2, self.sn2 = np.exp(th[:d]), float(np.exp(th[d])), float(np.exp(th[d + 1]))
        K = self._K(self.X, self.X, self.ell, self.sf2) + (self.sn2 + 1e-8) * np.eye(len(self.X))
        self._c = cho_factor(K, lower=True)
        self._a = cho_solve(self._c, self.r)

    @property
    def noise_sd(self) -> float:
        """Estimated run-to-run noise (sd of one simulation), in y units."""
        return math.sqrt(self.sn2) * self.scale

    def predict(self, Xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Posterior mean and sd of the *noise-free* response at Xs (m, d)."""
        Xs = np.atleast_2d(Xs)
        Ks = self._K(Xs, self.X, self.ell, self.sf2)
        mu = Ks @ self._a
        v = cho_solve(self._c, Ks.T)
        var = np.maximum(self.sf2 - np.einsum("ij,ji->i", Ks, v), 1e-12)
        trend = np.c_[np.ones(len(Xs)), Xs] @ self.beta
        return trend + mu * self.scale, np.sqrt(var) * self.scale

    @property
    def fitted_terms(self) -> int:
        """Trend coefficients plus hyperparameters: what the fit spends of its runs."""
        d = self.X.shape[1]
        return (d + 1) + d + 2

    @property
    def spare_runs(self) -> int:
        """Runs left over the fitted terms: the degrees of freedom of a test on the fit."""
        return len(self.y) - self.fitted_terms

    def mean_sd(self, Xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Posterior mean and sd of the noise-free response at Xs (m, d), the sd widened
        by the linear trend's own uncertainty (:meth:`predict` holds the trend fixed,
        which is fine for choosing points but too confident for a declaration). The
        trend's covariance is taken as ordinary least squares with the residual's whole
        variance (signal plus noise) as if independent: conservative near the data."""
        Xs = np.atleast_2d(Xs)
        mu, sd = self.predict(Xs)
        A = np.c_[np.ones(len(self.X)), self.X]
        As = np.c_[np.ones(len(Xs)), Xs]
        cov = np.linalg.pinv(A.T @ A) * (self.sf2 + self.sn2) * self.scale**2
        var_trend = np.einsum("ij,jk,ik->i", As, cov, As)
        return mu, np.sqrt(sd**2 + np.maximum(var_trend, 0.0))
