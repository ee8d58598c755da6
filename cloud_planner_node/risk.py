"""Mission-failure assessment of paper 5.3 (eq 16-24) and the time available to act on it (eq 28).

Collision (5.3.1). At each recorded step n and for each building k, the distance D_k^n from the vehicle's
hull to the building (the centre of mass's true point-to-rectangle distance less the vehicle's radius, so
that D < 0 is a collision and dsafe is air between hull and wall; ``Thresholds.radius`` 0 measures from
the centre, as the paper writes; the paper's closest-vertex distance with ``vertex=True``) is normal (the paper's assumption); its mean and variance are those of the predicted
samples still flying. The samples carry the SPKF's position uncertainty along the horizon (the standard
deviation "inferred from the position variance estimated through the SPKF", 5.3.1): each flies with a
navigation error drawn from it (cloud_planner_node.prediction). Then f(n, k) = p(D_k^n < dsafe) = Phi((dsafe - mu) / sigma) (eq 19), Risk_tot is their
mean over steps and buildings (eq 18) and F_c^max = Risk_max their maximum (eq 20). Buildings that do not
reach the flight altitude of the sample are not obstacles. In a fleet the other vehicles are objects too
(cloud_planner_node.traffic): F_c at step n is the maximum over buildings and vehicles.

The worst step's probability is not the probability of the event: a flight that passes a wall for many
steps at a few per cent each comes within dsafe of it far more often than any one step says. With
``Thresholds.path`` the profile is also the path's: F_path(n), the share of the samples whose path has come
within dsafe of a building by step n (the Monte Carlo estimate of p(min_{m <= n} D^m < dsafe), which eq
19's per-step normal does not give), and F_c(n) = max(f(n), F_path(n)), so that F_c^max is at least the
share of the samples that come within dsafe anywhere.

The flight rules lose a vehicle in two more ways than a building: a hard landing (a gust or a weak motor
sinks it into the ground) and lost control (its tilt beyond the rules' limit; uav_model.flight_rules).
Eq 16-24 name neither, so a vehicle blown to the ground in a wind beyond its limit is predicted at the
risk of the buildings it never reaches. With ``Thresholds.rule_losses`` the profile counts them too:
F_rules(n), the share of the samples the rules have ended so by step n, and F_c(n) = max(f(n), F_rules(n)).

Battery (5.3.2). A sample reaches its end of life EOL at the first step where the performance constraint
fails (eq 22-23: SoC below ``soc_floor``, or the pack's cut-off); RUL_n = (EOL - n) dt (eq 21). The mission
fails on the battery when the EOL comes before the sample's end of mission, RUL_0 < t_end (eq 24); the
profile F_rul(n) = p(EOL <= n and it fails) rises along the horizon to F_rul^max = p(RUL_0 < t_end).

Decision (eq 16): f_mfail = max(F_c^max, F_rul^max); above tau_fail the cause is whichever term is larger.
T_avail (eq 28) is the time from the estimate to the first step whose risk exceeds tau_fail, net of the
link latency: the budget a replanner has before the risky segment.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np
from scipy.special import ndtr

from uav_model.city import City, rectangle_distance2, vertex_distance2
from uav_model.flight_rules import Outcome
from uav_model.mission import THRESHOLD_DEFAULTS

from .prediction import PredictedEnd, Prediction

CONTINUE, REPLAN_COLLISION, REPLAN_BATTERY = 0, 1, 2  # as uav_msgs/RiskAssessment DECISION_*


@dataclass(frozen=True)
class Thresholds:
    """The paper's thresholds, a mission's own where its scenario sets them (uav_model.mission)."""

    dsafe: float = THRESHOLD_DEFAULTS["dsafe"]
    tau_fail: float = THRESHOLD_DEFAULTS["tau_fail"]
    tau_safe: float = THRESHOLD_DEFAULTS["tau_safe"]
    soc_floor: float = THRESHOLD_DEFAULTS["soc_floor"]
    link_latency: float = 0.5  # [s], subtracted from T_avail
    radius: float = 0.0        # [m] D is measured from the hull, this far from the centre (0: from the centre)
    path: bool = False         # F_c is also the share of samples whose path comes within dsafe (F_path)
    rule_losses: bool = False  # F_c is also the share of samples lost to a hard landing or lost control (F_rules)


@dataclass(frozen=True)
class Assessment:
    times: np.ndarray        # (R,) sim time of each record [s]
    fc: np.ndarray           # (R,) max over buildings of f (eq 19)
    fc_building: np.ndarray  # (R,) the building of that maximum, -1 where none is near or a vehicle is it
    frul: np.ndarray         # (R,) F_rul profile
    risk_tot: float          # eq 18
    fc_max: float            # eq 20
    fc_max_time: float
    fc_max_building: int
    frul_max: float          # eq 24
    f_mfail: float           # eq 16
    decision: int
    t_avail: float           # eq 28 [s]; inf when no step exceeds tau_fail
    samples: int
    end: PredictedEnd | None = None  # how the samples end (prediction.predicted_end)
    path_mean: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))  # (R, 3) mean position [m]
    path_band: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))  # (R, 3) 95 % half-width [m]
    fc_vehicle: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))  # (R,) the other vehicle of
    #                        fc where one is its maximum (cloud_planner_node.traffic), -1 where a building is
    fc_max_vehicle: int = -1  # the other vehicle of fc_max, -1: a building (or nothing)

    def risky_segment(self, tau: float) -> tuple[float, float]:
        """[s] the nearest risky segment: from the first record whose F_c exceeds ``tau`` to the last of that
        run of records over it; where none does, the time of F_c^max."""
        over = self.fc > tau
        if not over.any():
            return self.fc_max_time, self.fc_max_time
        first = int(np.argmax(over))
        last = first + (int(np.argmin(over[first:])) if not over[first:].all() else len(over) - first) - 1
        return float(self.times[first]), float(self.times[last])


@dataclass(frozen=True)
class CollisionProbability:
    """What the predicted distances to the buildings say (eq 17-19), for one plan's samples."""

    f: np.ndarray         # (R, K) f(n, k) of eq 19
    breach: np.ndarray    # (S,) of the kept samples, the first record within dsafe of a building, -1 if none
    building: np.ndarray  # (S,) the building of that record, -1 if none

    def path(self, records: int) -> np.ndarray:
        """F_path(n), (R,): the share of the samples whose path has come within dsafe by record n."""
        first = self.breach[self.breach >= 0]
        return np.cumsum(np.bincount(first, minlength=records)[:records]) / max(len(self.breach), 1)


def collision_probability(prediction: Prediction, city: City, dsafe: float, vertex: bool = False,
                          plan: int | None = None, radius: float = 0.0) -> CollisionProbability:
    """f(n, k) of eq 19 for each record n and building k, (R, K), with D measured ``radius`` out from the
    centre (the hull), and where each sample first came within dsafe; ``plan`` selects one plan's samples."""
    keep = prediction.kept(plan)
    count, mean, var, breach, building = distance_moments(prediction.position, prediction.end_index, keep,
                                                          city.rectangles, city.heights, vertex, float(radius),
                                                          float(dsafe))
    f = ndtr((dsafe - mean) / np.sqrt(np.maximum(var, 1e-12)))
    # unconditional: weighted by the share of samples still flying below the building's roof at step n
    return CollisionProbability(np.where(count > 0, f * count / max(int(keep.sum()), 1), 0.0), breach[keep],
                                building[keep])


@numba.njit(cache=True)
def distance_moments(position, end_index, keep, rectangles, heights, vertex, radius, dsafe):
    """Count, mean and sample variance of D_k^n (eq 17) over the kept samples still flying below building
    k's roof at record n, each (R, K), the mean 0 and the variance 0 where none is; and per sample (S,) the
    first record where its D to some building fell under ``dsafe`` and that building, -1 where none did."""
    records, buildings = position.shape[1], heights.shape[0]
    count = np.zeros((records, buildings), dtype=np.int64)
    mean, var = np.zeros((records, buildings)), np.zeros((records, buildings))
    breach, building = np.full(position.shape[0], -1), np.full(position.shape[0], -1)
    for second in range(2):  # the mean first, then the squared deviations from it
        for s in range(position.shape[0]):
            if not keep[s]:
                continue
            for r in range(min(end_index[s] + 1, records)):
                x, y, z = position[s, r, 0], position[s, r, 1], position[s, r, 2]
                for k in range(buildings):
                    if z >= heights[k]:
                        continue  # the building does not reach the sample
                    d2 = vertex_distance2(x, y, rectangles, k) if vertex else rectangle_distance2(x, y, rectangles, k)
                    d = np.sqrt(d2) - radius
                    if second:
                        var[r, k] += (d - mean[r, k]) ** 2
                    else:
                        count[r, k] += 1
                        mean[r, k] += d
                        if d < dsafe and breach[s] < 0:
                            breach[s], building[s] = r, k
        if not second:
            mean /= np.maximum(count, 1)
    var /= np.maximum(count - 1, 1)
    return count, mean, var, breach, building


BAND_SIGMAS = 1.959964  # the two-sided 95 % quantile of the normal


def predicted_path(prediction: Prediction, plan: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The mean position of the samples still flying at each record, (R, 3), and the half-width of its
    95 % band per axis (``BAND_SIGMAS`` standard deviations), (R, 3); NaN where none flies. What the
    live view and RViz draw of a prediction."""
    count, mean, var = position_moments(prediction.position, prediction.end_index, prediction.kept(plan))
    flying = count[:, None] > 0
    return np.where(flying, mean, np.nan), np.where(flying, BAND_SIGMAS * np.sqrt(var), np.nan)


@numba.njit(cache=True)
def position_moments(position, end_index, keep):
    """Count (R,), mean and sample variance (R, 3) of the positions of the kept samples still flying."""
    records = position.shape[1]
    count, mean, var = np.zeros(records, dtype=np.int64), np.zeros((records, 3)), np.zeros((records, 3))
    for second in range(2):  # the mean first, then the squared deviations from it
        for s in range(position.shape[0]):
            if not keep[s]:
                continue
            for r in range(min(end_index[s] + 1, records)):
                if not second:
                    count[r] += 1
                for c in range(3):
                    if second:
                        var[r, c] += (position[s, r, c] - mean[r, c]) ** 2
                    else:
                        mean[r, c] += position[s, r, c]
        if not second:
            for r in range(records):
                mean[r, :] /= max(count[r], 1)
    for r in range(records):
        var[r, :] /= max(count[r] - 1, 1)
    return count, mean, var


def end_of_life(prediction: Prediction, soc_floor: float, cutoff_voltage: float) -> np.ndarray:
    """EOL record index of each sample (eq 22-23), or a value past the horizon if it never fails."""
    fails = (prediction.soc < soc_floor) | (prediction.voltage < cutoff_voltage)
    fails &= prediction.active()
    never = prediction.soc.shape[1]
    return np.where(fails.any(axis=1), fails.argmax(axis=1), never)


def rule_losses(prediction: Prediction, plan: int | None = None) -> np.ndarray:
    """The F_rules profile (R,): the share of the samples that a hard landing or lost control (the flight
    rules' losses besides a collision) has ended by each record (module docstring)."""
    keep = prediction.kept(plan)
    lost = np.isin(prediction.status[keep], (Outcome.HARD_LANDING, Outcome.LOST_CONTROL))
    records = np.arange(prediction.soc.shape[1])
    return (lost[:, None] & (prediction.end_index[keep][:, None] <= records[None, :])).mean(axis=0)


def battery_risk(prediction: Prediction, soc_floor: float, cutoff_voltage: float,
                 plan: int | None = None) -> np.ndarray:
    """The F_rul profile (R,) of eq 24."""
    eol = end_of_life(prediction, soc_floor, cutoff_voltage)[prediction.kept(plan)]
    records = np.arange(prediction.soc.shape[1])
    return (eol[:, None] <= records[None, :]).mean(axis=0)


def assess(prediction: Prediction, city: City, thresholds: Thresholds, cutoff_voltage: float,
           vertex: bool = False, plan: int | None = None, traffic: np.ndarray | None = None) -> Assessment:
    """Eq 16-24 and 28 for the predicted flights of one plan (``plan``) or all of them; ``traffic`` (R, V)
    the probabilities f against V other vehicles (cloud_planner_node.traffic), objects beside the buildings."""
    collision = collision_probability(prediction, city, thresholds.dsafe, vertex, plan, thresholds.radius)
    f, times = collision.f, prediction.times
    if f.shape[1]:
        fc, building = f.max(axis=1), np.where(f.max(axis=1) > 0, f.argmax(axis=1), -1)
    else:
        fc, building = np.zeros(len(times)), np.full(len(times), -1)
    by_path, n_path = np.zeros(len(times), dtype=bool), -1
    if thresholds.path:
        fc, building, by_path, n_path = _with_path(fc, building, collision)
    if thresholds.rule_losses:
        lost = rule_losses(prediction, plan)
        fc, building = np.maximum(fc, lost), np.where(lost > fc, -1, building)
    vehicle = np.full(len(times), -1)
    if traffic is not None and traffic.shape[1]:
        ft = traffic.max(axis=1)
        vehicle = np.where((ft > fc) & (ft > 0), traffic.argmax(axis=1), -1)
        fc, building = np.maximum(fc, ft), np.where(vehicle >= 0, -1, building)
    frul = battery_risk(prediction, thresholds.soc_floor, cutoff_voltage, plan)
    n_max = int(fc.argmax())
    if by_path[n_max] and vehicle[n_max] < 0:  # the path's risk sets F_c^max: it stands at the median breach
        n_max = n_path
    return judged(prediction, thresholds, fc, building, frul, float(f.mean()) if f.size else 0.0, n_max, vehicle,
                  plan)


def judged(prediction: Prediction, thresholds: Thresholds, fc: np.ndarray, building: np.ndarray, frul: np.ndarray,
           risk_tot: float, n_max: int, vehicle: np.ndarray, plan: int | None = None) -> Assessment:
    """The assessment of profiles F_c(n) (its building per record, -1 none) and F_rul(n): F_c^max (eq 20),
    placed (its time, building and vehicle) at record ``n_max``, f_mfail (eq 16), the decision against tau_fail
    and T_avail (eq 28); ``vehicle`` (R,) the other vehicle of F_c where one sets it, -1 elsewhere. A risk
    metric of its own (risk_metrics) ends here."""
    times = prediction.times
    fc_max, frul_max = float(fc.max()), float(frul[-1])
    f_mfail = max(fc_max, frul_max)
    decision = CONTINUE
    if f_mfail > thresholds.tau_fail:
        decision = REPLAN_COLLISION if fc_max >= frul_max else REPLAN_BATTERY
    over = np.flatnonzero(np.maximum(fc, frul) > thresholds.tau_fail)
    t_avail = float(times[over[0]] - prediction.t0 - thresholds.link_latency) if over.size else np.inf
    samples = int(prediction.kept(plan).sum())
    mean, band = predicted_path(prediction, plan)
    return Assessment(times, fc, building, frul, risk_tot, fc_max, float(times[n_max]), int(building[n_max]),
                      frul_max, f_mfail, decision, t_avail, samples, path_mean=mean, path_band=band,
                      fc_vehicle=vehicle, fc_max_vehicle=int(vehicle[n_max]))


def _with_path(fc: np.ndarray, building: np.ndarray, collision: CollisionProbability):
    """F_c(n) = max(f(n), F_path(n)); its building, where the path's risk sets it the one most samples first
    come within dsafe of; where the path's risk sets it, (R,); and the record that stands for the path's
    risk, its samples' median first breach (-1: none breaches)."""
    breached = collision.breach >= 0
    if not breached.any():
        return fc, building, np.zeros(len(fc), dtype=bool), -1
    path = collision.path(len(fc))
    worst = int(np.bincount(collision.building[breached]).argmax())
    by_path = path > fc
    return (np.where(by_path, path, fc), np.where(by_path, worst, building), by_path,
            int(np.median(collision.breach[breached]).round()))
