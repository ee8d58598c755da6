"""The sigma-point Kalman filter of paper 5.1.1 (unscented, Merwe et al. 2004), with vectorised models.

Sigma points (eq 10) are filterpy's scaled set chi = {x, x + gamma sqrt(P)_k, x - gamma sqrt(P)_k};
the process and measurement models receive all 2n+1 points at once as an array (2n+1, n), so one
numpy evaluation replaces 2n+1 Python calls. Angle states are averaged on the circle and their
residuals wrapped. Additive process and measurement noise, as in the paper's augmented form with the
noise blocks Q and R of the augmented covariance (eq 10).

Each update gates its innovation by the normalised innovation squared (NIS) against a chi-square
quantile: a measurement far outside what the filter believes is rejected, counted, and changes nothing.
A filter that is confidently wrong would reject every measurement from then on; so after
``max_rejections`` rejections in a row the covariance is inflated by NIS / dim (about what puts the
latest innovation at one sigma) and that measurement is applied: the filter reopens instead of locking
itself out.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from filterpy.kalman import MerweScaledSigmaPoints
from scipy.stats import chi2

Model = Callable[..., np.ndarray]


def wrap(angle: np.ndarray) -> np.ndarray:
    """Angles to [-pi, pi)."""
    return np.mod(angle + np.pi, 2.0 * np.pi) - np.pi


@dataclass(frozen=True)
class Innovation:
    """What one measurement update saw."""

    residual: np.ndarray    # z - h(x) before the update
    covariance: np.ndarray  # S
    nis: float              # residual^T S^-1 residual
    accepted: bool


class SigmaPointFilter:
    """Unscented Kalman filter on a state of size n, with the angle states listed in ``angles``."""

    def __init__(self, x0: np.ndarray, p0: np.ndarray, *, angles: tuple[int, ...] = (), alpha: float = 0.5,
                 beta: float = 2.0, kappa: float = 0.0, gate_probability: float = 1.0 - 1e-6,
                 max_rejections: int = 10):
        self.x = np.asarray(x0, dtype=float).copy()
        self.P = np.asarray(p0, dtype=float).copy()
        n = len(self.x)
        self.angles = np.array(angles, dtype=int)
        points = MerweScaledSigmaPoints(n, alpha, beta, kappa)
        self.wm, self.wc = points.Wm, points.Wc
        self.spread = alpha**2 * (n + kappa)  # gamma^2 = lambda + n
        self.gate_probability = gate_probability
        self.max_rejections = max_rejections
        self.rejections_in_a_row = 0
        self.reopened = 0
        self._gates: dict[int, float] = {}

    # -- unscented transform -----------------------------------------------------------------------
    def _residual(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        d = np.asarray(a, dtype=float) - b
        if self.angles.size:
            d[..., self.angles] = wrap(d[..., self.angles])
        return d

    def _mean(self, sigmas: np.ndarray) -> np.ndarray:
        m = self.wm @ sigmas
        if self.angles.size:
            a = sigmas[:, self.angles]
            m[self.angles] = np.arctan2(self.wm @ np.sin(a), self.wm @ np.cos(a))
        return m

    def sigma_points(self) -> np.ndarray:
        """The 2n+1 sigma points of eq 10 for the current (x, P), shape (2n+1, n), as filterpy builds them
        (rows of the upper Cholesky factor of gamma^2 P), in one array operation."""
        u = np.linalg.cholesky(self.spread * self.P).T
        sigmas = np.concatenate([self.x[None], self.x + u, self.x - u])
        if self.angles.size:
            sigmas[:, self.angles] = wrap(sigmas[:, self.angles])
        return sigmas

    # -- steps -------------------------------------------------------------------------------------
    def predict(self, fx: Model, q: np.ndarray, *args) -> None:
        """x, P <- unscented transform of ``fx(sigmas, *args)`` plus process noise ``q``."""
        prop = fx(self.sigma_points(), *args)
        self.x = self._mean(prop)
        d = self._residual(prop, self.x)
        self.P = (d.T * self.wc) @ d + q
        self.P = 0.5 * (self.P + self.P.T)

    def update(self, z: np.ndarray, hx: Model, r: np.ndarray, *args, gate: bool = True) -> Innovation:
        """Correct with measurement ``z`` of model ``hx(sigmas, *args)`` and noise covariance ``r``."""
        sigmas = self.sigma_points()
        zs = hx(sigmas, *args)
        z_mean = self.wm @ zs
        dz = zs - z_mean
        s = (dz.T * self.wc) @ dz + r
        dx = self._residual(sigmas, self.x)
        pxz = (dx.T * self.wc) @ dz
        residual = np.asarray(z, dtype=float) - z_mean
        s_inv_res = np.linalg.solve(s, residual)
        nis = float(residual @ s_inv_res)
        if gate and not nis <= self._gate(len(residual)):
            self.rejections_in_a_row += 1
            if self.rejections_in_a_row < self.max_rejections or not np.isfinite(nis):
                return Innovation(residual, s, nis, False)
            self.P = self.P * (nis / len(residual))
            self.reopened += 1
            self.rejections_in_a_row = 0
            return self.update(z, hx, r, *args, gate=False)
        self.rejections_in_a_row = 0
        gain = np.linalg.solve(s, pxz.T).T
        self.x = self.x + gain @ residual
        if self.angles.size:
            self.x[self.angles] = wrap(self.x[self.angles])
        self.P = self.P - gain @ s @ gain.T
        self.P = 0.5 * (self.P + self.P.T)
        return Innovation(residual, s, nis, True)

    def _gate(self, dim: int) -> float:
        if dim not in self._gates:
            self._gates[dim] = float(chi2.ppf(self.gate_probability, dim))
        return self._gates[dim]
