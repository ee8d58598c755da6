"""The sigma-point Kalman filter of paper 5.1.1 (unscented, Merwe et al. 2004), with vectorised models.

Sigma points (eq 10) are filterpy's scaled set chi = {x, x + gamma sqrt(P)_k, x - gamma sqrt(P)_k};
the process and measurement models receive all 2n+1 points at once as an array (2n+1, n), so one
evaluation replaces 2n+1 Python calls. The sigma points and the transform's moments are compiled
(:func:`sigma_points`, :func:`predicted_moments`, :func:`measurement_moments`): at the IMU's 100 Hz and
the magnetometer's 50 Hz they are most of the filter's time. Angle states are averaged on the circle and their
residuals wrapped. Additive process and measurement noise, as in the paper's augmented form with the
noise blocks Q and R of the augmented covariance (eq 10).

Each update gates its innovation by the normalised innovation squared (NIS) against a chi-square
quantile: a measurement far outside what the filter believes is rejected, counted, and changes nothing.
A filter that is confidently wrong would reject every measurement from then on; so after
``max_rejections`` rejections in a row the covariance is reopened and that measurement is applied: the
filter reopens instead of locking itself out. By default the whole covariance is inflated by NIS / dim
(about what puts the latest innovation at one sigma, :func:`scaled_by_nis`); a filter that knows which of
its states has changed reopens only those (``update``'s ``reopen``: the battery's R0 after a change).

The unscented transform's covariance is a weighted sum with a negative centre weight, so under a strong
nonlinearity (a vehicle tumbling in a gale) rounding can leave it with a negative eigenvalue, which no
Cholesky factor has. The filter then repairs it to the nearest positive definite matrix (its eigenvalues
raised to a floor, :func:`nearest_positive_definite`), counts it, and goes on: an onboard filter must not
stop.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numba
import numpy as np
from filterpy.kalman import MerweScaledSigmaPoints
from scipy.stats import chi2

from uav_model.vehicle import FAST, wrap_angle

Model = Callable[..., np.ndarray]
Reopen = Callable[..., np.ndarray]  # (P, residual, S, *the measurement model's args) -> the reopened P


def scaled_by_nis(p: np.ndarray, residual: np.ndarray, s: np.ndarray, *args) -> np.ndarray:
    """P inflated by NIS / dim: the latest innovation at about one sigma, every state alike."""
    return p * (float(residual @ np.linalg.solve(s, residual)) / len(residual))


def nearest_positive_definite(p: np.ndarray, floor: float = 1e-9) -> np.ndarray:
    """The symmetric ``p`` with its eigenvalues raised to ``floor`` times the largest (and at least 1e-12)."""
    values, vectors = np.linalg.eigh(0.5 * (p + p.T))
    lowest = max(floor * float(np.abs(values).max(initial=0.0)), 1e-12)
    return (vectors * np.maximum(values, lowest)) @ vectors.T


def wrap(angle: np.ndarray) -> np.ndarray:
    """Angles to [-pi, pi) (the model's :func:`~uav_model.vehicle.wrap_angle`, on arrays)."""
    return wrap_angle(np.asarray(angle, dtype=float))


@numba.njit(cache=True, fastmath=FAST)
def _wrap_columns(a: np.ndarray, angles: np.ndarray) -> None:
    """The ``angles`` columns of ``a`` (rows of states or residuals) wrapped in place."""
    for c in angles:
        for j in range(a.shape[0]):
            a[j, c] = wrap_angle(a[j, c])


@numba.njit(cache=True, fastmath=FAST)
def _weighted_mean(points: np.ndarray, wm: np.ndarray) -> np.ndarray:
    """sum_j wm[j] points[j], the rows of ``points`` (S, k) weighted by ``wm`` (S,)."""
    mean = np.zeros(points.shape[1])
    for j in range(points.shape[0]):
        for i in range(points.shape[1]):
            mean[i] += wm[j] * points[j, i]
    return mean


@numba.njit(cache=True, fastmath=FAST)
def sigma_points(x: np.ndarray, p: np.ndarray, spread: float, angles: np.ndarray) -> np.ndarray:
    """The 2n+1 sigma points of eq 10, shape (2n+1, n), as filterpy builds them: x, then x plus and minus
    each row of the upper Cholesky factor of gamma^2 P (the columns of the lower one), angles wrapped."""
    n = x.shape[0]
    lower = np.linalg.cholesky(spread * p)
    sigmas = np.empty((2 * n + 1, n))
    sigmas[0, :] = x
    for k in range(n):
        for i in range(n):
            sigmas[1 + k, i] = x[i] + lower[i, k]
            sigmas[1 + n + k, i] = x[i] - lower[i, k]
    _wrap_columns(sigmas, angles)
    return sigmas


@numba.njit(cache=True, fastmath=FAST)
def predicted_moments(propagated: np.ndarray, wm: np.ndarray, wc: np.ndarray, angles: np.ndarray,
                      q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The unscented transform's mean and covariance of the propagated sigma points plus the process
    noise ``q``: angles averaged on the circle and their residuals wrapped; the covariance symmetric."""
    s, n = propagated.shape
    mean = _weighted_mean(propagated, wm)
    for a in angles:
        c = sn = 0.0
        for j in range(s):
            c += wm[j] * np.cos(propagated[j, a])
            sn += wm[j] * np.sin(propagated[j, a])
        mean[a] = np.arctan2(sn, c)
    d = propagated - mean
    _wrap_columns(d, angles)
    cov = q.copy()
    for j in range(s):
        for r in range(n):
            w = wc[j] * d[j, r]
            for c2 in range(r, n):
                cov[r, c2] += w * d[j, c2]
    for r in range(n):
        for c2 in range(r + 1, n):
            cov[c2, r] = cov[r, c2]
    return mean, cov


@numba.njit(cache=True, fastmath=FAST)
def measurement_moments(sigmas: np.ndarray, zs: np.ndarray, x: np.ndarray, wm: np.ndarray, wc: np.ndarray,
                        angles: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The predicted measurement's mean, its covariance plus the noise ``r`` (S), and the state-measurement
    cross-covariance (Pxz) of the sigma points ``sigmas`` and their measurements ``zs``; the state's
    residuals from ``x`` with their angles wrapped."""
    s, m = zs.shape
    n = x.shape[0]
    z_mean = _weighted_mean(zs, wm)
    dz = zs - z_mean
    dx = sigmas - x
    _wrap_columns(dx, angles)
    cov = r.copy()
    pxz = np.zeros((n, m))
    for j in range(s):
        for i in range(m):
            w = wc[j] * dz[j, i]
            for k in range(m):
                cov[i, k] += w * dz[j, k]
            for k in range(n):
                pxz[k, i] += w * dx[j, k]
    return z_mean, cov, pxz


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
        self.angles = np.array(angles, dtype=np.int64)
        points = MerweScaledSigmaPoints(n, alpha, beta, kappa)
        self.wm, self.wc = points.Wm, points.Wc
        self.spread = alpha**2 * (n + kappa)  # gamma^2 = lambda + n
        self.gate_probability = gate_probability
        self.max_rejections = max_rejections
        self.rejections_in_a_row = 0
        self.reopened = 0
        self.repaired = 0   # covariances that had lost positive definiteness (module docstring)
        self._gates: dict[int, float] = {}

    # -- unscented transform -----------------------------------------------------------------------
    def sigma_points(self) -> np.ndarray:
        """The 2n+1 sigma points of eq 10 for the current (x, P), shape (2n+1, n); a P that is no longer
        positive definite is repaired first."""
        try:
            return sigma_points(self.x, self.P, self.spread, self.angles)
        except np.linalg.LinAlgError:
            self.P = nearest_positive_definite(self.P)
            self.repaired += 1
            return sigma_points(self.x, self.P, self.spread, self.angles)

    # -- steps -------------------------------------------------------------------------------------
    def predict(self, fx: Model, q: np.ndarray, *args) -> None:
        """x, P <- unscented transform of ``fx(sigmas, *args)`` plus process noise ``q``."""
        self.x, self.P = predicted_moments(np.ascontiguousarray(fx(self.sigma_points(), *args), dtype=float),
                                           self.wm, self.wc, self.angles, np.ascontiguousarray(q, dtype=float))

    def update(self, z: np.ndarray, hx: Model, r: np.ndarray, *args, gate: bool = True,
               reopen: Reopen = scaled_by_nis) -> Innovation:
        """Correct with measurement ``z`` of model ``hx(sigmas, *args)`` and noise covariance ``r``; after
        ``max_rejections`` in a row, ``reopen(P, residual, S, *args)`` reopens the covariance."""
        sigmas = self.sigma_points()
        z_mean, s, pxz = measurement_moments(sigmas, np.ascontiguousarray(hx(sigmas, *args), dtype=float), self.x,
                                             self.wm, self.wc, self.angles, np.ascontiguousarray(r, dtype=float))
        residual = np.asarray(z, dtype=float) - z_mean
        s_inv_res = np.linalg.solve(s, residual)
        nis = float(residual @ s_inv_res)
        if gate and not nis <= self._gate(len(residual)):
            self.rejections_in_a_row += 1
            if self.rejections_in_a_row < self.max_rejections or not np.isfinite(nis):
                return Innovation(residual, s, nis, False)
            self.P = reopen(self.P, residual, s, *args)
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
