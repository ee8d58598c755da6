"""A conflict between a filter's prior on one state and the data: the estimate with the prior divided out.

The health record is the battery filter's prior on the pack's capacity (health_record.py). A pack that is
not what its record says, a worn pack on a new vehicle's record or another vehicle's pack, lies many of the
record's standard deviations from it, and a filter that weighs the record against the data holds its
estimate between the two for as long as the data weigh little against the record: on a pack at 55 % of its
rating, a new vehicle's record (the rating, sd 10 %) still held the capacity 6-9 % over it 70 s into the
flight, with an sd of 4.5 % (the battery fault study). That is a conflict between the prior and the data
(Evans and Moshonov 2006), and the data alone are the estimate to go on with.

For a posterior N(x, P) that holds an independent Gaussian prior N(m, s2) on state k, the data's
information is the posterior's less the prior's,

    Lambda_d = inv(P) - e_k e_k^T / s2,    P_d = inv(Lambda_d),    x_d = P_d (inv(P) x - e_k m / s2),

exact for a linear Gaussian filter in which state k is a constant (the capacity walks at 1e-5 per sqrt(s),
so the record's factor stays nearly what it was at the start). The conflict's measure is the data's
distance from the prior in the sds of both, z = (x_d[k] - m) / sqrt(s2 + P_d[k, k]).
"""
from __future__ import annotations

import numpy as np


def without_prior(x: np.ndarray, p: np.ndarray, k: int, mean: float,
                  variance: float) -> tuple[np.ndarray, np.ndarray] | None:
    """The estimate (x_d, P_d) of the data alone: the posterior ``(x, p)`` with the prior N(``mean``,
    ``variance``) on state ``k`` divided out (module docstring); None if the information left is not positive
    definite (the data say nothing of state ``k`` yet)."""
    try:
        info = np.linalg.inv(p)
    except np.linalg.LinAlgError:
        return None
    data = info.copy()
    data[k, k] -= 1.0 / variance
    try:
        np.linalg.cholesky(data)
    except np.linalg.LinAlgError:
        return None
    p_data = np.linalg.inv(data)
    p_data = 0.5 * (p_data + p_data.T)
    prior = np.zeros(len(x))
    prior[k] = mean / variance
    return p_data @ (info @ x - prior), p_data


def conflict(x_data: np.ndarray, p_data: np.ndarray, k: int, mean: float, variance: float) -> float:
    """z: how many sds of the prior and the data together the data's estimate of state ``k`` lies from the
    prior's ``mean``."""
    return float((x_data[k] - mean) / np.sqrt(variance + p_data[k, k]))
