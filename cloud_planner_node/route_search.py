"""Another street to the goal: alternative routes through the city's free space, scored as every plan is.

The DE (collision_replan) moves waypoints inside a box around the route, so it cannot leave a street with
a narrow pass; the probabilistic roadmap (prm, paper 5.4.2) knows every street. From the point where a new
plan takes over, the search asks the roadmap for up to ``alternatives`` distinct paths
(Roadmap.alternative_paths, the penalty method) to each target: the first waypoint of the route past the
nearest risky segment (Assessment.risky_segment), from which the rest of the route is flown as before, and the goal itself, a shortcut that skips the
waypoints between (against the battery, only the goal: the shorter way). Each path is shortcut and flown
as the battery replan's diversions are (:func:`flyable_route`): a cubic B-spline at the cruise speed
(paper 6.2), dropped when its curve comes closer than dsafe to a building or when the vehicle would
refuse it (its route rules). All are predicted in one batched run and judged by eq 16-24, each with its
cost (:class:`PlanCost`): length, predicted flight time and predicted charge at the end.

A route to the goal is a plan of reason ``route``: it still ends the mission at its goal, judged against
the SoC floor, where a battery diversion (reason ``battery_risk``) ends it at a landing spot.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uav_model.plan import REASON_ROUTE, Plan
from uav_model.trajectory import bspline_path

from .assessor import MissionAssessor
from .prediction import Belief, PlanReference, WindBelief
from .prm import Roadmap, shortcut
from .risk import REPLAN_BATTERY, Assessment
from .traffic import Traffic


@dataclass(frozen=True)
class RouteSearchConfig:
    alternatives: int = 3    # distinct roadmap paths to each target
    penalty: float = 2.0     # stretch of the edges near a found path for the next search (the penalty method)
    width: float = 4.0       # [m] how near: half a narrow street, so that the next way takes another one
    samples: int = 200       # per alternative, in the one batched prediction
    preferred_clearance: float = 6.0  # [m] the search's roadmap weights: an edge closer to a building than this
    clearance_weight: float = 4.0     # costs up to 1 + this times its length (prm), so that a way keeps to the
    #                                   middle of a street that has room, where a drifting vehicle has its margin


@dataclass(frozen=True)
class PlanCost:
    """What flying a plan costs, from the point where it takes over."""

    length: float            # [m] along its waypoints
    flight_time: float       # [s] predicted: the median of its samples' ends, less the take-over time
    final_soc: float         # predicted: the median charge at its samples' ends

    def entry(self) -> dict:
        """The summary's account of it."""
        return {"length_m": round(self.length, 1), "flight_time_s": round(self.flight_time, 1),
                "final_soc": round(self.final_soc, 4)}


def plan_cost(waypoints: np.ndarray, end_time: float, end_soc: float, t_apply: float) -> PlanCost:
    """The :class:`PlanCost` of a plan of ``waypoints`` (from the take-over point, at ``t_apply``) whose
    samples end, by their median, at ``end_time`` with ``end_soc``."""
    length = float(np.linalg.norm(np.diff(np.asarray(waypoints, float), axis=0), axis=1).sum())
    return PlanCost(length, end_time - t_apply, end_soc)


def assessed_cost(waypoints: np.ndarray, assessment: Assessment, t_apply: float) -> PlanCost:
    """The :func:`plan_cost` of a plan of ``waypoints`` so assessed."""
    if (end := assessment.end) is None:
        raise ValueError("an assessment without the predicted end of its samples (MissionAssessor.judge adds it)")
    return plan_cost(waypoints, end.time, end.soc, t_apply)


@dataclass(frozen=True)
class Route:
    """One alternative, as scored."""

    target: str              # "goal", or "waypoint i" of the route it rejoins
    skipped: int             # the route's waypoints past the risk that it does not fly (a shortcut to the goal)
    plan: Plan
    reference: PlanReference
    assessment: Assessment
    cost: PlanCost


def flyable_route(assessor: MissionAssessor, roadmap: Roadmap, route: np.ndarray, path: np.ndarray,
                  end: np.ndarray | None = None) -> np.ndarray | None:
    """The waypoints of flying ``route`` (the take-over point, then any waypoints kept), then the roadmap
    ``path`` (x-y, from ``route[-1]``) shortcut where a straight line keeps the preferred clearance, at the
    flight altitude, ending at ``end`` (3-D; None: the path's last point at altitude); None when the
    curve comes closer than dsafe to a building or the vehicle would refuse it (MissionAssessor.refusal)."""
    sc, th = assessor.mission, assessor.thresholds
    path = shortcut(sc.city, path, roadmap.config.preferred_clearance, roadmap.config.check_step)
    leg = np.vstack([route[-1:], np.column_stack([path[1:], np.full(len(path) - 1, sc.altitude)])])
    if end is not None:
        leg[-1] = end
    curve = bspline_path(leg, assessor.params.trajectory.corner_radius)
    if len(sc.city.rectangles) and sc.city.distance(curve[:, :2]).min() < th.radius + th.dsafe:
        return None
    waypoints = np.vstack([route[:-1], leg])
    return None if assessor.refusal(waypoints, sc.cruise_speed) else waypoints


def search_routes(assessor: MissionAssessor, roadmap: Roadmap, belief: Belief, wind: WindBelief,
                  active: PlanReference, plan: Plan, risky: Assessment, t_apply: float, plan_id: int, seed: int,
                  config: RouteSearchConfig = RouteSearchConfig(), traffic: Traffic | None = None) -> list[Route]:
    """The alternatives to the rest of ``plan`` (the active plan as sent; ``active`` as it is flown) from
    where a new plan takes over at ``t_apply``, each scored against ``traffic`` too in a fleet; [] when the
    roadmap has none the vehicle would fly."""
    p_apply, v_apply, _ = active.trajectory.sample(np.array([t_apply - active.t0]))
    start, speed = p_apply[0], float(np.linalg.norm(v_apply[0]))
    times = active.trajectory.waypoint_times
    waypoints = np.asarray(plan.waypoints, dtype=float)
    goal = len(waypoints) - 1
    ahead = np.flatnonzero(times > t_apply - active.t0)
    past_risk = ahead[times[ahead] >= risky.risky_segment(assessor.thresholds.tau_fail)[1] - active.t0]
    rejoin = goal if risky.decision == REPLAN_BATTERY or not past_risk.size else int(past_risk[0])
    found: list[tuple[str, int, np.ndarray]] = []
    roadmap = roadmap.preferring(config.preferred_clearance, config.clearance_weight)
    for j in sorted({rejoin, goal}):
        for path in roadmap.alternative_paths(start[:2], waypoints[j, :2], config.alternatives,
                                                 config.penalty, config.width):
            w = flyable_route(assessor, roadmap, start[None], path, end=waypoints[j])
            if w is None:
                continue
            w = np.vstack([w, waypoints[j + 1:]])
            if not any(f.shape == w.shape and np.allclose(f, w) for _, _, f in found):  # shortcuts may meet
                found.append(("goal" if j == goal else f"waypoint {j}", j - rejoin, w))
    if not found:
        return []
    plans = [Plan(plan_id, REASON_ROUTE, "route", w, plan.cruise_speed, plan.ends_with_landing) for *_, w in found]
    refs = [assessor.reference(p, t_apply, speed) for p in plans]
    prediction = assessor.predictor.predict(belief, wind, refs, config.samples, seed)
    routes = []
    for i, ((target, skipped, w), p, ref) in enumerate(zip(found, plans, refs)):
        a = assessor.judge(prediction, ref, i, traffic=traffic)
        routes.append(Route(target, skipped, p, ref, a, assessed_cost(w, a, t_apply)))
    return routes
