"""Wind of eq 4: v_w = v_w,nom + v_w,rand, the random part from the Dryden turbulence model.

The Dryden spectra and the low-altitude scale lengths and intensities are those of MIL-F-8785C
(below 1000 ft):  L_w = h,  L_u = L_v = h / (0.177 + 0.000823 h)^1.2  (h in ft),
sigma_w = 0.1 W20,  sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4,
with W20 the wind speed at 20 ft (light 15 kt, moderate 30 kt, severe 45 kt). The forming filters are

    H_u(s) = sigma_u sqrt(2 L_u / (pi V)) / (1 + L_u/V s)
    H_v(s) = sigma_v sqrt(L_v / (pi V)) (1 + sqrt(3) L_v/V s) / (1 + L_v/V s)^2     (w likewise)

driven by white noise of intensity pi (the spectra are one-sided in rad/s), so that u has variance
sigma_u^2 and autocorrelation exp(-V tau / L_u).
They are discretised exactly (zero-order hold on the state, Van Loan for the noise), which keeps the
stated variance at any step. u runs along the nominal wind (body x when calm), v across it, w up.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from scipy.linalg import expm, solve_discrete_lyapunov

from .noise import draw_seed, normal_pair

FT = 0.3048
KNOT = 0.514444
W20_PRESETS = {"none": 0.0, "light": 15 * KNOT, "moderate": 30 * KNOT, "severe": 45 * KNOT}


@dataclass(frozen=True)
class DrydenScales:
    """Scale lengths [m] and intensities [m/s] of the three gust components."""

    length: np.ndarray  # (3,) L_u, L_v, L_w
    sigma: np.ndarray   # (3,) sigma_u, sigma_v, sigma_w


def low_altitude_scales(altitude: float, w20: float) -> DrydenScales:
    """MIL-F-8785C low-altitude scale lengths and intensities at ``altitude`` [m] for ``w20`` [m/s]."""
    h = max(altitude, 10 * FT) / FT  # the model is stated from 10 ft up
    k = 0.177 + 0.000823 * h
    l_uv = h / k**1.2 * FT
    sigma_w = 0.1 * w20
    sigma_uv = sigma_w / k**0.4
    return DrydenScales(np.array([l_uv, l_uv, h * FT]), np.array([sigma_uv, sigma_uv, sigma_w]))


def _state_space(scales: DrydenScales, airspeed: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Continuous (A, B, C) of the three forming filters stacked: states [u, v1, v2, w1, w2]."""
    a = np.zeros((5, 5))
    b = np.zeros((5, 3))
    c = np.zeros((3, 5))
    lu, lv, lw = scales.length
    su, sv, sw = scales.sigma
    tu = lu / airspeed
    a[0, 0] = -1.0 / tu
    b[0, 0] = su * np.sqrt(2.0 * lu / (np.pi * airspeed)) / tu
    c[0, 0] = 1.0
    for row, (length, sigma), out in ((1, (lv, sv), 1), (3, (lw, sw), 2)):
        tau = length / airspeed
        gain = sigma * np.sqrt(length / (np.pi * airspeed))
        # gain (1 + sqrt3 tau s) / (1 + tau s)^2 in controllable canonical form
        a[row:row + 2, row:row + 2] = [[0.0, 1.0], [-1.0 / tau**2, -2.0 / tau]]
        b[row + 1, out] = 1.0
        c[out, row] = gain / tau**2
        c[out, row + 1] = gain * np.sqrt(3.0) * tau / tau**2
    return a, b, c


@numba.njit(cache=True, inline="always")
def gust_one(n, gust, ad, noise, to_enu, nominal, seed, sample, step, wind, z, x_next):
    """One exact step of the forming filters of vehicle ``n`` (row n of ``gust`` (N, 5)), in place.

    The white noise of row n at ``step`` is :func:`uav_model.noise.normal_pair` of (seed, sample[n],
    step * 6 + j); ``wind[n]`` gets the nominal wind plus the gusts in ENU. ``z`` (6,) and ``x_next``
    (5,) are scratch.
    """
    n_gust = gust.shape[1]
    width = z.shape[0]
    for j in range(0, width, 2):
        z[j], z[j + 1] = normal_pair(seed, sample[n], step * width + j)
    for i in range(n_gust):
        acc = 0.0
        for j in range(n_gust):
            acc += ad[i, j] * gust[n, j] + noise[i, j] * z[j]
        x_next[i] = acc
    for c in range(3):
        acc = nominal[c]
        for j in range(n_gust):
            acc += to_enu[c, j] * x_next[j]
        wind[n, c] = acc
    gust[n, :] = x_next


@numba.njit(cache=True)
def gust_step(gust, ad, noise, to_enu, nominal, seed, sample, step, wind):
    """:func:`gust_one` for every row of ``gust``."""
    z, x_next = np.empty(gust.shape[1] + gust.shape[1] % 2), np.empty(gust.shape[1])
    for n in range(gust.shape[0]):
        gust_one(n, gust, ad, noise, to_enu, nominal, seed, sample, step, wind, z, x_next)


class DrydenTurbulence:
    """Batched Dryden gusts for ``n`` vehicles, advanced by a fixed step with exact discretisation.

    ``rng`` draws the stationary initial state and the seed of the step noise (:func:`gust_step`).
    """

    def __init__(self, scales: DrydenScales, airspeed: float, step: float, n: int,
                 rng: np.random.Generator, heading: float = 0.0):
        self.airspeed = max(airspeed, 0.5)
        self.step = step
        a, b, c = _state_space(scales, self.airspeed)
        self.ad = expm(a * step)
        # Van Loan: discrete covariance of the integrated white noise of intensity pi
        m = np.zeros((10, 10))
        m[:5, :5] = -a
        m[:5, 5:] = np.pi * b @ b.T
        m[5:, 5:] = a.T
        e = expm(m * step)
        qd = e[5:, 5:].T @ e[:5, 5:]
        qd = 0.5 * (qd + qd.T)
        self.noise = np.linalg.cholesky(qd + 1e-15 * np.eye(5))
        self.c = c
        ch, sh = np.cos(heading), np.sin(heading)
        self.to_enu = np.array([[ch, -sh, 0.0], [sh, ch, 0.0], [0.0, 0.0, 1.0]]) @ c  # (3, 5)
        # start in the stationary distribution so there is no transient
        self._p_stationary = solve_discrete_lyapunov(self.ad, qd)
        self.state = rng.standard_normal((n, 5)) @ np.linalg.cholesky(self._p_stationary + 1e-15 * np.eye(5)).T
        self.seed = draw_seed(rng)
        self.steps = 0

    @classmethod
    def of_wind(cls, altitude: float, w20: float, nominal: np.ndarray, airspeed: float, step: float, n: int,
                rng: np.random.Generator) -> DrydenTurbulence:
        """The low-altitude gusts at ``altitude`` [m] of a wind of mean ``nominal`` (ENU [m/s]) and ``w20``
        [m/s] at 20 ft, their longitudinal axis along the mean wind: the gusts the simulator flies and the
        cloud's samples predict."""
        return cls(low_altitude_scales(altitude, w20), airspeed, step, n, rng, float(np.arctan2(nominal[1], nominal[0])))

    def advance(self) -> np.ndarray:
        """Advance one step and return the gust velocities in ENU, shape (n, 3) [m/s]."""
        gusts = np.empty((len(self.state), 3))
        gust_step(self.state, self.ad, self.noise, self.to_enu, np.zeros(3), self.seed,
                  np.arange(len(self.state)), self.steps, gusts)
        self.steps += 1
        return gusts

    @property
    def stationary_variance(self) -> np.ndarray:
        """Variance of the u, v, w outputs in steady state [m^2/s^2]."""
        return np.diag(self.c @ self._p_stationary @ self.c.T)
