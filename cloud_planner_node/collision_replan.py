"""Replanning against the risk of collision (paper 5.4.1, 6.1): move waypoints away from obstacles by DE.

Segments are replanned in order, nearest first: the risky segment is where the F_c profile first exceeds
tau_fail (where it peaks, if it never does). Between the point where the new plan takes over and the next
safe waypoint (the first one after that segment) lie the waypoints that lead into the risk; they are the C intermediate waypoints whose x-y
positions are the decision variables (a leg without one gets a midpoint), each bounded to a box of
half-width ``half_width`` around where it is now (the free space around the route; the map bounds clip
it), and the current plan is one member of the first population. A candidate plan is: the take-over
point, the C points, the safe waypoint and the rest, at the flight altitude, ending as before. Its cost is
its F_c^max from the batched predictor (all candidates x ``samples`` in one run), plus one when it would
push F_rul^max over tau_fail (a new plan must not trade one failure for another), plus one when its
predicted mean path passes a building closer than the scenario's ``min_clearance`` (the paper keeps the
trajectory that "does not violate the minimum separation distance", 5.3.1; 2 m, its introduction). The
mean path, not the reference: it holds the drift of a degraded vehicle. The vehicle's own route rules
(uav_model.route_rules) are a constraint of the search: a candidate the vehicle would refuse, such as one
whose straight leg cuts a building's corner that the smoothed curve clears, costs ``REFUSED`` plus how far
it comes inside the vehicle's radius (route_rules.clearance_shortfall), more than any candidate the vehicle
flies, so that the search climbs out of the rules' way; when every candidate breaks them the replan says
why (``Replan.refusal``) and is not sent. In a fleet the other vehicles'
predicted flights count as obstacles in F_c (cloud_planner_node.traffic), so a vehicle that yields plans
around the plans the others fly; and since two vehicles may meet anywhere along a leg, not only near a
waypoint, a replan against a vehicle (``at_risk_point``) adds the reference's point at the risky time to
the decision variables: the closest approach itself moves aside.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uav_model.plan import REASON_COLLISION_RISK, Plan
from uav_model.route_progress import ROUTE_CORRIDOR
from uav_model.route_rules import clearance_shortfall

from .assessor import MissionAssessor
from .de import DEConfig, DEResult, differential_evolution
from .prediction import Belief, PlanReference, WindBelief
from .risk import Assessment
from .traffic import Traffic


REFUSED = 3.0  # the cost of a candidate the vehicle would refuse, above the 0-3 of any it flies


@dataclass(frozen=True)
class CollisionReplanConfig:
    half_width: float = ROUTE_CORRIDOR  # [m]
    samples: int = 40             # per candidate during the search
    budget_fraction: float = 0.5  # of T_avail
    de: DEConfig = DEConfig()
    at_risk_point: bool = False   # the reference's point at the risky time joins the decision variables


@dataclass(frozen=True)
class Replan:
    plan: Plan
    reference: PlanReference
    assessment: Assessment        # of the chosen plan with the full sample count
    search: DEResult
    refusal: tuple[str, str] | None = None  # why the vehicle would refuse the plan (route_rules), or None


def candidate_waypoints(start: np.ndarray, points: np.ndarray, rest: np.ndarray) -> np.ndarray:
    return np.vstack([start[None], points, rest])


def replan_collision(assessor: MissionAssessor, belief: Belief, wind: WindBelief, active: PlanReference,
                     plan: Plan, risky: Assessment, t_apply: float, plan_id: int, seed: int,
                     config: CollisionReplanConfig = CollisionReplanConfig(), deterministic: bool = True,
                     traffic: Traffic | None = None) -> Replan:
    """The DE replan of the leg where ``risky`` peaks, taking over from the active plan at ``t_apply``; in a
    fleet, the other vehicles' plans (``traffic``) are moving obstacles for every candidate."""
    rng = np.random.default_rng(seed)
    tr = active.trajectory
    p_apply, v_apply, _ = tr.sample(np.array([t_apply - active.t0]))
    start, speed = p_apply[0], float(np.linalg.norm(v_apply[0]))
    passed = tr.waypoint_times <= t_apply - active.t0
    remaining = np.asarray(plan.waypoints)[~passed]
    times = tr.waypoint_times[~passed]
    t_risky, _ = risky.risky_segment(assessor.thresholds.tau_fail)  # the nearest risky segment first
    safe = min(int(np.searchsorted(times, t_risky - active.t0)), len(remaining) - 1)
    rest = remaining[safe:]
    place = remaining[:safe, :2] if safe else 0.5 * (start[None, :2] + rest[:1, :2])  # (C, 2)
    if config.at_risk_point:  # where the risk is, on the leg into the safe waypoint, after the points before it
        at_risk = tr.sample(np.array([max(t_risky, t_apply) - active.t0]))[0][0, :2]
        place = np.vstack([remaining[:safe, :2], at_risk[None]])
    c = len(place)
    box = assessor.mission.city.bounds
    low, high = np.tile([box[0], box[2]], c), np.tile([box[1], box[3]], c)
    bounds = np.column_stack([np.maximum(place.ravel() - config.half_width, low),
                              np.minimum(place.ravel() + config.half_width, high)])
    altitude = assessor.mission.altitude

    def plans_of(x: np.ndarray) -> list[Plan]:
        return [Plan(plan_id, REASON_COLLISION_RISK, "de",
                     candidate_waypoints(start, np.column_stack([row.reshape(c, 2), np.full(c, altitude)]), rest),
                     plan.cruise_speed, plan.ends_with_landing) for row in np.atleast_2d(x)]

    city, min_clearance = assessor.mission.city, assessor.mission.thresholds["min_clearance"]
    radius = assessor.params.frame.radius

    def objective(x: np.ndarray) -> np.ndarray:
        candidates = plans_of(x)
        refs = [assessor.reference(p, t_apply, speed) for p in candidates]
        pred = assessor.predictor.predict(belief, wind, refs, config.samples, int(rng.integers(2**31)))
        th = assessor.thresholds
        cost = np.empty(len(refs))
        for i, (p, ref) in enumerate(zip(candidates, refs)):
            if assessor.refusal(p.waypoints, p.cruise_speed):
                cost[i] = REFUSED + clearance_shortfall(p.waypoints, city, radius)
                continue
            r = assessor.judge(pred, ref, i, traffic=traffic)
            mean_path = pred.position[pred.plan_index == i].mean(axis=0)
            cost[i] = r.fc_max + (r.frul_max > th.tau_fail) + (city.clearance(mean_path).min() < min_clearance)
        return cost

    budget = np.inf if deterministic else config.budget_fraction * max(risky.t_avail, 0.0)
    # the chosen plan's assessment below predicts fewer samples than a generation (M against P x samples)
    search = differential_evolution(objective, bounds, config.de, rng, budget, x0=place.ravel(), reserve=1)
    (chosen,) = plans_of(search.x)
    reference = assessor.reference(chosen, t_apply, speed)
    final, _, _ = assessor.assess(belief, wind, reference, seed + 1, traffic=traffic)
    return Replan(chosen, reference, final, search, assessor.refusal(chosen.waypoints, chosen.cruise_speed))
