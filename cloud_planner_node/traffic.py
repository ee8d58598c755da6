"""Other vehicles as moving obstacles: eq 17-20 with D the distance between two uncertain positions.

At each recorded time n, the hull distance between vehicles a and b is D_ab^n = |p_a - p_b| - r_a - r_b
(uav_model.fleet.hull_separation: the world's collision rule, D < 0). Both positions are uncertain, and
both uncertainties count: the mean and variance of D come from pairs of the two vehicles' predicted
samples, and since the vehicles' samples are drawn independently, sample s of a paired with sample
(s + k m / K) mod m of b, for K shifts, are draws from the joint law (K m pairs, each sample of either in K
of them). As for a building (cloud_planner_node.risk), D is taken normal, f_ab(n) = p(D_ab^n < dsafe) =
Phi((dsafe - mu) / sigma) (eq 19), weighted by the share of pairs in which either sample still flies: a
sample that has ended (landed, crashed) stays where it ended, an obstacle at rest, as a landed vehicle is
to the world. A vehicle's F_c is the maximum over buildings and the other vehicles (eq 20), the landed
ones among them (cloud_planner_node.fleet_planner keeps them as predictions at rest).

``dynamic`` widens dsafe to the dynamic operational safety bound of section 5.3.1 (after D'Souza et al.
2016, Zhu and Wei 2016: from the velocity, the wind and the communication time): dsafe + (v_close +
sigma_w) t_react, with v_close the pair's mean closing speed at n (from the mean paths), sigma_w the
forecast turbulence's standard deviation and t_react the time a new plan needs to take effect (the link
latency plus the plan delay): the distance the pair can close before either can act on a warning.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np
from scipy.special import ndtr

from uav_model.flight_rules import Outcome
from uav_model.mission import Mission
from uav_model.wind import low_altitude_scales

from .prediction import Prediction

PAIR_SHIFTS = 4  # K: each sample of either vehicle meets K samples of the other


@dataclass(frozen=True)
class SafetyBound:
    """dsafe between two vehicles: static (the mission's dsafe) or the dynamic bound above."""

    dsafe: float                 # static part [m]
    dynamic: bool = False
    reaction_time: float = 0.0   # t_react [s]
    gust_sigma: float = 0.0      # sigma_w [m/s]

    @classmethod
    def for_mission(cls, mission: Mission, dynamic: bool, reaction_time: float) -> SafetyBound:
        """The bound of ``mission`` (its dsafe; its forecast's horizontal gust intensity at its altitude)."""
        sigma = float(low_altitude_scales(mission.altitude, mission.turbulence_w20).sigma[0])
        return cls(mission.thresholds["dsafe"], dynamic, reaction_time, sigma)

    def at(self, closing_speed: np.ndarray) -> np.ndarray:
        """dsafe at each record, (R,) [m], for the pair's closing speed (R,) [m/s]."""
        if not self.dynamic:
            return np.full(closing_speed.shape, self.dsafe)
        return self.dsafe + (np.maximum(closing_speed, 0.0) + self.gust_sigma) * self.reaction_time


@dataclass(frozen=True)
class Traffic:
    """The other vehicles of a fleet, each as the prediction of the plan it flies (all of its samples).

    ``pairs`` holds the pair risks already found between whole predictions (one round of the fleet's
    assessments shares it): f_ab and f_ba are one quantity, found once, so the pair's risk is the same
    number for both vehicles.
    """

    names: tuple[str, ...]
    predictions: tuple[Prediction, ...]
    radius: float                # every vehicle's frame radius [m]
    bound: SafetyBound
    pairs: dict = field(default_factory=dict, compare=False, repr=False)  # (id a, id b) -> (a, b, f_ab on a's records)

    def __len__(self) -> int:
        return len(self.names)

    def without(self, name: str) -> Traffic:
        keep = [i for i, n in enumerate(self.names) if n != name]
        return Traffic(tuple(self.names[i] for i in keep), tuple(self.predictions[i] for i in keep), self.radius,
                       self.bound, self.pairs)

    def replaced(self, name: str, prediction: Prediction) -> Traffic:
        """The same traffic with vehicle ``name`` flying ``prediction`` (the plan it was just sent)."""
        i = self.names.index(name)
        return Traffic(self.names, self.predictions[:i] + (prediction,) + self.predictions[i + 1:], self.radius,
                       self.bound, self.pairs)

    def probability(self, prediction: Prediction, plan: int | None = None) -> np.ndarray:
        """f against each other vehicle at each record of ``prediction`` (its plan ``plan``'s samples), (R, V)."""
        records = prediction.position.shape[1]
        f = np.zeros((records, len(self)))
        for v, other in enumerate(self.predictions):
            if plan is not None:  # some samples of a batch (a replan's candidates): never shared
                f[:, v] = pair_probability(prediction, other, 2 * self.radius, self.bound, plan)
                continue
            b, a, f_ba = self.pairs.get((id(other), id(prediction)), (None, None, None))
            if b is other and a is prediction and abs(other.t0 - prediction.t0) < 1e-9 and len(f_ba) == records:
                f[:, v] = f_ba
            else:
                f[:, v] = pair_probability(prediction, other, 2 * self.radius, self.bound)
                self.pairs[id(prediction), id(other)] = (prediction, other, f[:, v])
        return f


def at_rest_by(prediction: Prediction, t: float) -> bool:
    """Whether most samples of ``prediction`` have ended (landed, or down) by sim time ``t``: the vehicle is
    then predicted at rest there, an obstacle that cannot give way."""
    ended = (prediction.status != Outcome.HORIZON) & (prediction.end_time <= t + 1e-9)
    return bool(ended.mean() > 0.5)


def pair_probability(a: Prediction, b: Prediction, radii: float, bound: SafetyBound,
                     plan: int | None = None) -> np.ndarray:
    """f_ab(n) of eq 19 for vehicle a (its plan ``plan``'s samples) against vehicle b (all of its samples),
    (R_a,), 0 before b's first record; ``radii`` r_a + r_b [m]. Predictions from different times are paired
    at the nearest record. A sample that has ended (landed, crashed) stays where it ended, and so does one
    past its prediction's last record: a vehicle at rest is an obstacle, and a pair counts while either of
    the two still flies (the world's rule, uav_sim_node.world). On the records of both predictions f_ab and
    f_ba are one quantity; f_ab ends with a's prediction, so a vehicle at rest whose prediction has ended
    does not see a later arrival, which sees it (and gives way, CloudPlanner.decide)."""
    if abs(a.dt_record - b.dt_record) > 1e-9:
        raise ValueError(f"predictions recorded every {a.dt_record} s and {b.dt_record} s cannot be paired")
    shift = int(round((a.t0 - b.t0) / a.dt_record))  # b's record r + shift is at a's record r (to half a record)
    first = max(-shift, 0)                           # a's first record that b reaches
    pos_a, end_a = a.position[:, first:], np.minimum(a.end_index, a.position.shape[1] - 1) - first
    pos_b = b.position[:, min(max(shift, 0), b.position.shape[1] - 1):]
    end_b = np.maximum(np.minimum(b.end_index, b.position.shape[1] - 1) - max(shift, 0), 0)  # past its end: held
    ka, kb = np.flatnonzero(a.kept(plan)), np.flatnonzero(b.kept())
    records = pos_a.shape[1]
    pos_a, pos_b = np.ascontiguousarray(pos_a), np.ascontiguousarray(pos_b)
    count, mean, var = pair_moments(pos_a, end_a, ka, pos_b, end_b, kb, records, float(radii), PAIR_SHIFTS)
    dsafe = bound.at(_closing_speed(a, pos_a, end_a, pos_b, end_b, kb, records, plan)) if bound.dynamic else bound.dsafe
    f = ndtr((dsafe - mean) / np.sqrt(np.maximum(var, 1e-12)))
    out = np.zeros(a.position.shape[1])
    out[first:] = np.where(count > 0, f * count / max(len(ka) * PAIR_SHIFTS, 1), 0.0)
    return out


def _closing_speed(a: Prediction, pos_a: np.ndarray, end_a: np.ndarray, pos_b: np.ndarray, end_b: np.ndarray,
                   kb: np.ndarray, records: int, plan: int | None) -> np.ndarray:
    """The rate at which the two mean paths' distance falls, (records,) [m/s], each sample held where it ended."""
    mean_a, mean_b = _held_mean(pos_a, end_a, np.flatnonzero(a.kept(plan)), records), _held_mean(pos_b, end_b, kb, records)
    distance = np.linalg.norm(mean_a - mean_b, axis=1)
    closing = np.zeros(records)
    closing[1:] = (distance[:-1] - distance[1:]) / a.dt_record
    if records > 1:
        closing[0] = closing[1]
    return closing


def _held_mean(position: np.ndarray, end: np.ndarray, keep: np.ndarray, records: int) -> np.ndarray:
    """The mean path of the samples ``keep``, each held at its end record past it, (records, 3)."""
    return position[keep[:, None], np.minimum(np.arange(records)[None, :], end[keep][:, None])].mean(axis=0)


@numba.njit(cache=True)
def pair_moments(pos_a, end_a, ka, pos_b, end_b, kb, records, radii, shifts):
    """Count, mean and sample variance of D_ab^n over the sample pairs in which either still flies, each
    (records,); a sample that has ended at its end record (at rest where it ended)."""
    count = np.zeros(records, dtype=np.int64)
    mean, var = np.zeros(records), np.zeros(records)
    ma, mb = ka.shape[0], kb.shape[0]
    for second in range(2):  # the mean first, then the squared deviations from it
        for i in range(ma):
            sa = ka[i]
            for k in range(shifts):
                sb = kb[(i + (k * mb) // shifts) % mb]
                for r in range(min(max(end_a[sa], end_b[sb]) + 1, records)):
                    ra, rb = min(r, end_a[sa]), min(r, end_b[sb])
                    dx = pos_a[sa, ra, 0] - pos_b[sb, rb, 0]
                    dy = pos_a[sa, ra, 1] - pos_b[sb, rb, 1]
                    dz = pos_a[sa, ra, 2] - pos_b[sb, rb, 2]
                    d = np.sqrt(dx * dx + dy * dy + dz * dz) - radii
                    if second:
                        var[r] += (d - mean[r]) ** 2
                    else:
                        count[r] += 1
                        mean[r] += d
        if not second:
            mean /= np.maximum(count, 1)
    var /= np.maximum(count - 1, 1)
    return count, mean, var

