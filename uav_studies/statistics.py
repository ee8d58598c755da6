"""Intervals of the campaign's tables: a rate's Wilson score interval and a mean's t interval."""
from __future__ import annotations

import numpy as np
from scipy import stats


def wilson(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval of a proportion."""
    if n == 0:
        return (np.nan, np.nan)
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(centre - half, 0.0), min(centre + half, 1.0))


def mean_interval(values: np.ndarray) -> tuple[float, float, float]:
    """Mean and its two-sided 95 % t interval."""
    values = np.asarray(values, dtype=float)
    if len(values) < 2:
        m = float(values.mean()) if len(values) else np.nan
        return (m, np.nan, np.nan)
    m, se = values.mean(), values.std(ddof=1) / np.sqrt(len(values))
    h = stats.t.ppf(0.975, len(values) - 1) * se
    return (float(m), float(m - h), float(m + h))
