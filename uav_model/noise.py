"""Counter-based draws: the draw of (seed, sample, counter) is a pure function of the three.

The simulator and the cloud's predictor take their turbulence and navigation-error noise from here, so a
predicted sample and a simulated flight started from the same state with the same seed meet the same
gusts, and a sample's draws do not depend on how many others are flown beside it. The link's losses take
their uniforms from here too (uav_model.link), so which message is lost does not depend on the order in
which messages of different topics happen to reach it.
"""
from __future__ import annotations

import numba
import numpy as np

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)


@numba.njit(cache=True)
def _mix(z):
    """splitmix64's finaliser: a bijective scramble of a 64-bit counter."""
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@numba.njit(cache=True)
def _key(seed, sample, counter):
    """64 scrambled bits of (seed, sample, counter)."""
    return _mix(np.uint64(seed) ^ _mix(np.uint64(sample) * _GOLDEN + np.uint64(counter)))


@numba.njit(cache=True)
def uniform(seed, sample, counter):
    """A uniform on [0, 1) for (seed, sample, counter): 53 of its bits."""
    return (_key(seed, sample, counter) >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@numba.njit(cache=True)
def normal_pair(seed, sample, counter):
    """Two independent standard normals for (seed, sample, counter), by Box-Muller."""
    base = _key(seed, sample, counter)
    u1 = ((base >> np.uint64(11)) + np.uint64(1)) * (1.0 / 9007199254740993.0)
    u2 = (_mix(base) >> np.uint64(11)) * (1.0 / 9007199254740992.0)
    r = np.sqrt(-2.0 * np.log(u1))
    return r * np.cos(2.0 * np.pi * u2), r * np.sin(2.0 * np.pi * u2)


def draw_seed(rng: np.random.Generator) -> int:
    """A seed for :func:`normal_pair`, drawn from ``rng``."""
    return int(rng.integers(2**62))
