"""How wide the cloud's prediction is against the flights it predicts: the navigation error's
spread, with the SPKF's variance of the moment held over the horizon and converging to a floor
(cloud_planner_node.prediction, ``navigation_floor``).

For each of K flight seeds of one mission: fly to ``t0`` with the onboard estimator, predict the rest
(M samples) by each law, and fly on past the last of ``times``. Per time:

- the SPKF's horizontal position sd, averaged over the seeds, against the spread (sd over the seeds) of its
  actual error: a filter consistent with its errors has the two equal;
- each law's predicted sd (the samples' sd, averaged over the seeds) against the spread of the true
  positions over the seeds: a prediction as wide as the flights has the two equal.

The sd of x and y are averaged (rms) into one horizontal figure.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cloud_planner_node.assessor import AssessorConfig, MissionAssessor
from uav_model.airframe import VehicleParams
from uav_model.scenario import Scenario

from uav_direct.flown import fly, flown_to


@dataclass(frozen=True)
class SpreadRow:
    t: float            # sim time [s]
    filter_sd: float    # the SPKF's horizontal position sd [m]
    error_sd: float     # the spread of its actual error over the seeds [m]
    held_sd: float      # the prediction's sd, the variance of the moment held [m]
    floor_sd: float     # the prediction's sd, converging to the floor [m]
    truth_sd: float     # the spread of the true positions over the seeds [m]
    flights: int        # seeds still flying at t


def horizontal(sd: np.ndarray) -> float:
    """One horizontal figure from the sd of x and y (their rms)."""
    return float(np.sqrt(np.mean(np.square(sd))))


def spread(scenario: Scenario, params: VehicleParams, seeds: list[int], t0: float, times: np.ndarray,
           samples: int, floor: float) -> list[SpreadRow]:
    """The table of the module docstring at ``times`` (after ``t0``), the floor law at ``floor`` [m]."""
    truth: list[np.ndarray] = []
    filter_sd: list[np.ndarray] = []
    error: list[np.ndarray] = []
    held: list[np.ndarray] = []
    floored: list[np.ndarray] = []
    converging = MissionAssessor(scenario.mission, params, AssessorConfig(navigation_floor=floor))
    for seed in seeds:
        flight, estimator, belief, wind, assessor, plan = flown_to(params, scenario, t0, seed=seed)
        preds = [a.predictor.predict(belief, wind, [plan], samples, seed) for a in (assessor, converging)]
        trace = fly(flight, estimator, until=float(times.max()) + 1.0)
        t, x = np.asarray(trace.nav_t), np.asarray(trace.truth_x)
        k = np.searchsorted(t, times - 1e-6)
        ended = k >= len(t)
        k = np.minimum(k, len(t) - 1)
        p = np.asarray(trace.nav_P)[k]
        truth.append(np.where(ended[:, None], np.nan, x[k, :2]))
        filter_sd.append(np.where(ended[:, None], np.nan, np.sqrt(p[:, [0, 1], [0, 1]])))
        error.append(np.where(ended[:, None], np.nan, np.asarray(trace.nav_x)[k, :2] - x[k, :2]))
        for pred, out in zip(preds, (held, floored)):
            r = np.clip(np.round((times - pred.t0) / pred.dt_record).astype(int), 0, pred.position.shape[1] - 1)
            flying = pred.end_index[:, None] >= r[None, :]
            pos = np.where(flying[..., None], pred.position[:, r, :2], np.nan)
            out.append(np.nanstd(pos, axis=0))
    truth_a, error_a = np.array(truth), np.array(error)
    rows = []
    for j, t in enumerate(times):
        flying = ~np.isnan(truth_a[:, j, 0])
        if flying.sum() < 3:
            continue
        rows.append(SpreadRow(float(t), horizontal(np.nanmean(np.array(filter_sd)[flying, j], axis=0)),
                              horizontal(np.std(error_a[flying, j], axis=0, ddof=1)),
                              horizontal(np.nanmean(np.array(held)[flying, j], axis=0)),
                              horizontal(np.nanmean(np.array(floored)[flying, j], axis=0)),
                              horizontal(np.std(truth_a[flying, j], axis=0, ddof=1)), int(flying.sum())))
    return rows


def table(rows: list[SpreadRow], floor: float) -> str:
    lines = [f"| t [s] | SPKF sd | its error's spread | predicted sd, held | predicted sd, floor {floor:g} m "
             "| the flights' spread | flights |", "|---:|---:|---:|---:|---:|---:|---:|"]
    lines += [f"| {r.t:.0f} | {r.filter_sd:.2f} | {r.error_sd:.2f} | {r.held_sd:.2f} | {r.floor_sd:.2f} | "
              f"{r.truth_sd:.2f} | {r.flights} |" for r in rows]
    return "\n".join(lines)
