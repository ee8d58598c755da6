"""One cloud for a fleet (docs/design.md, "A fleet"): each vehicle's decision loop, among the others' predicted flights.

Every vehicle keeps its own :class:`~cloud_planner_node.planner.CloudPlanner` (its schedule, its events,
its plans). The assessments due at one time are made together: each flying vehicle's intended plan is
predicted once from its estimate at that time, and each due vehicle is judged with the others' predicted
samples as moving obstacles (cloud_planner_node.traffic). Right of way is the fleet's order: a vehicle
gives way to every vehicle listed before it. Above tau_fail against a vehicle it does not give way to, a
vehicle holds its course and the other is assessed at once (it yields); a vehicle that gives way
replans by DE around the plans the others fly. Its replan is judged against them before it is sent (the
pair's risk is symmetric, so that re-assesses both), and the plan it sends is what the vehicles after it
in the same round plan around: two replans never chase each other. A vehicle whose flight has ended
(landed, or down) stays an obstacle where its last estimate has it (``Predictor.at_rest``): every vehicle
still flying gives way to it. A fleet of one is a single vehicle: its round predicts it alone, and it is
judged among no traffic.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

from .planner import CloudPlanner, Decision
from .prediction import Belief, Prediction, WindBelief
from .risk import REPLAN_COLLISION
from .traffic import SafetyBound, Traffic


@dataclass(frozen=True)
class FleetDecision:
    vehicle: int
    decision: Decision


# a round's predictions: each planner's of the intended plan from its belief and forecast, in order
PredictRound = Callable[[list[CloudPlanner], list[tuple[Belief, WindBelief]]], list[Prediction]]


def predict_here(planners: list[CloudPlanner], requests: list[tuple[Belief, WindBelief]]) -> list[Prediction]:
    """A round's predictions, one after the other in this process."""
    return [planner.predict(belief, wind) for planner, (belief, wind) in zip(planners, requests)]


class FleetPlanner:
    """``predict_round`` makes each round's predictions (:func:`predict_here`, or on a Dask cluster:
    cloud_planner_node.distributed); they are seeded, so where they run changes no figure."""

    def __init__(self, names: tuple[str, ...], planners: list[CloudPlanner], radius: float, bound: SafetyBound,
                 predict_round: PredictRound = predict_here):
        if len(names) != len(planners):
            raise ValueError(f"{len(names)} names for {len(planners)} planners")
        self.names, self.planners, self.radius, self.bound = names, planners, radius, bound
        self.predict_round = predict_round
        self.resting: dict[int, Prediction] = {}  # the vehicles whose flights have ended, at rest where they are

    def decide(self, now: float, belief_at: Callable[[int, float], Belief | None], winds: list[WindBelief],
               flying: list[bool]) -> list[FleetDecision]:
        """Every assessment due by ``now``, in rounds of one due time each; ``belief_at(i, t)`` the newest
        estimate of vehicle i stamped at or before t (None: none yet), ``winds[i]`` its forecast (the
        Dryden airspeed is its own), ``flying[i]`` whether it still flies."""
        out: list[FleetDecision] = []
        while True:
            rounds: dict[float, list[int]] = {}
            for i, planner in enumerate(self.planners):
                if flying[i] and (due := planner.due(now)) is not None:
                    rounds.setdefault(due, []).append(i)
            if not rounds:
                return out
            for due in sorted(rounds):
                out += self._round(due, rounds[due], now, belief_at, winds, flying)

    def _round(self, due: float, vehicles: list[int], now: float, belief_at, winds: list[WindBelief],
               flying: list[bool]) -> list[FleetDecision]:
        beliefs = {i: b for i in range(len(self.planners)) if flying[i] and (b := belief_at(i, due)) is not None}
        # a vehicle whose newest estimate is stale (its link down), or on the pad not yet converged, is not
        # assessed (CloudPlanner.decide), so it is predicted only as the traffic of one that is: predictions
        # have no side effects, so none is lost (on the pad, one thrown away every PAD_RETRY until the filter
        # converged once took most of a campaign flight's compute)
        judged = [i for i in vehicles if i in beliefs and not self.planners[i].stale_at(beliefs[i], now)
                  and self.planners[i].unconverged_on_pad(beliefs[i]) is None]
        ids = sorted(i for i in beliefs if any(j != i for j in judged) or i in judged)
        t0 = time.perf_counter()
        predictions = dict(zip(ids, self.predict_round([self.planners[i] for i in ids],
                                                        [(beliefs[i], winds[i]) for i in ids])))
        predicted_in = time.perf_counter() - t0  # what every decision of the round waited for
        for i in range(len(self.planners)):  # a vehicle whose flight has ended stays where it is, an obstacle
            if not flying[i] and i not in self.resting and (b := belief_at(i, due)) is not None:
                self.resting[i] = self.planners[i].at_rest(b)
        predictions |= self.resting
        present = sorted(predictions)
        fleet = Traffic(tuple(self.names[j] for j in present), tuple(predictions[j] for j in present),
                        self.radius, self.bound)
        out = []
        for i in vehicles:
            if i not in beliefs:
                self.planners[i].no_estimates(due)
                continue
            others = [j for j in present if j != i]
            d = self.planners[i].decide(beliefs[i], winds[i], now, fleet.without(self.names[i]), predictions.get(i),
                                        tuple(j < i or j in self.resting for j in others), predicted_in)
            out.append(FleetDecision(i, d))
            a = d.assessment
            if d.replanned is not None:  # its new plan, for those after it
                fleet = fleet.replaced(self.names[i], self.planners[i].predict(beliefs[i], winds[i]))
            elif a is not None and a.decision == REPLAN_COLLISION and d.held:
                yielder = others[a.fc_max_vehicle]
                if yielder not in vehicles and yielder not in self.resting:
                    self.planners[yielder].due_now(due)  # assessed in the next round of this call
        return out
