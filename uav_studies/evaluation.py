"""Estimator accuracy against truth: the must-show metrics of a flight with the estimator in the loop.

A :class:`uav_direct.flown.Trace` comes from a flight (uav_direct.flown.fly) or from a bag (:func:`trace_from_bag`).
Consistency is the normalised estimation error squared, NEES = e^T P^-1 e with e = truth - estimate over
the 9 navigation states, which for a consistent filter is chi-square with 9 degrees of freedom.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2

from estimator_node.spkf import wrap
from uav_interfaces.contract import (BATTERY, ESTIMATE_BATTERY, ESTIMATE_HEALTH, ESTIMATE_ODOMETRY, NAMESPACE,
                                     TRUTH_ODOMETRY, TRUTH_STATE, qualified)
from uav_interfaces.odometry import state_from_odometry
from uav_direct.flown import Trace


@dataclass(frozen=True)
class NavigationMetrics:
    position_rms: float   # [m], 3-D
    velocity_rms: float   # [m/s], 3-D
    attitude_rms: np.ndarray  # (3,) roll, pitch, yaw [rad]
    nees_in_band: float   # fraction of samples with NEES inside the two-sided 95 % chi-square band
    samples: int


def _t(header) -> float:
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def trace_from_bag(path, namespace: str = NAMESPACE) -> Trace:
    """The estimates of a recorded run against its recorded truth (stamps matched exactly)."""
    from uav_bags.bag import read_messages

    names = {t: qualified(namespace, t.name) for t in (ESTIMATE_ODOMETRY, TRUTH_ODOMETRY, ESTIMATE_BATTERY, TRUTH_STATE,
                                                        BATTERY, ESTIMATE_HEALTH)}
    msgs = read_messages(path, list(names.values()))
    truth = {_t(m.header): state_from_odometry(m)[0] for m in msgs[names[TRUTH_ODOMETRY]]}
    trace = Trace()
    for m in msgs[names[ESTIMATE_ODOMETRY]]:
        t = _t(m.header)
        if t not in truth:
            continue
        x, p = state_from_odometry(m)
        trace.nav_t.append(t)
        trace.nav_x.append(x)
        trace.nav_P.append(p)
        trace.truth_x.append(truth[t])
    state = {_t(m.header): m for m in msgs[names[TRUTH_STATE]]}
    measured = {_t(m.header): m.voltage for m in msgs[names[BATTERY]]}
    for m in msgs[names[ESTIMATE_BATTERY]]:
        t = _t(m.header)
        if t in state:
            trace.battery_t.append(t)
            trace.soc.append(m.soc)
            trace.soc_var.append(m.soc_variance)
            trace.soc_true.append(state[t].soc)
            trace.voltage_est.append(m.voltage)
            trace.voltage_true.append(measured.get(t, np.nan))
    trace.sim_time = max(trace.nav_t, default=0.0)
    return trace


def navigation_errors(trace: Trace) -> np.ndarray:
    e = np.asarray(trace.truth_x) - np.asarray(trace.nav_x)
    e[:, 6:] = wrap(e[:, 6:])
    return e


def navigation_metrics(trace: Trace, after: float = 10.0) -> NavigationMetrics:
    t = np.asarray(trace.nav_t)
    keep = t > after
    e = navigation_errors(trace)[keep]
    p = np.asarray(trace.nav_P)[keep]
    nees = np.einsum("ni,ni->n", e, np.linalg.solve(p, e[..., None])[..., 0])
    lo, hi = chi2.ppf([0.025, 0.975], e.shape[1])
    return NavigationMetrics(float(np.sqrt((e[:, :3] ** 2).sum(1).mean())), float(np.sqrt((e[:, 3:6] ** 2).sum(1).mean())),
                             np.sqrt((e[:, 6:] ** 2).mean(0)), float(((nees > lo) & (nees < hi)).mean()), int(keep.sum()))
