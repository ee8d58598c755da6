"""Replanning against the risk of running out of battery (paper 5.4.2, 6.2): land at the nearest spot.

For every landing spot, and for the mission's own destination (the landing the plan was going to make
anyway), the probabilistic roadmap (cloud_planner_node.prm) gives the shortest path from
the point where the new plan takes over; the path is shortcut where a straight line keeps the preferred
clearance (or, where the path runs closer, the clearance of what it replaces),
and flown as the vehicle flies every plan, a cubic B-spline at the cruise speed
(uav_model.trajectory), whose curve is checked to keep ``dsafe`` from every building. All candidates
are predicted in one batched run; the shortest one whose F_c^max stays under tau_fail and whose battery
lasts until touch-down (F_rul with the pack's cut-off as the constraint) is chosen.

Fallback, never silence: when no candidate is acceptable the one with the lowest f_mfail is flown (the
nearest reachable spot at the least risk); when no spot can be reached at all, the vehicle lands where
it is.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uav_model.plan import REASON_BATTERY_RISK, Plan
from uav_model.mission import LandingSpot
from uav_model.trajectory import bspline_path

from .assessor import MissionAssessor
from .prediction import Belief, PlanReference, WindBelief
from .prm import Roadmap, shortcut
from .risk import Assessment

GOAL = "mission goal"


@dataclass(frozen=True)
class BatteryReplan:
    plan: Plan
    reference: PlanReference
    assessment: Assessment
    spot: str
    length: float            # path length [m]
    candidates: int          # spots with a path
    fallback: str            # "" | "least risk" | "land in place"


def replan_battery(assessor: MissionAssessor, roadmap: Roadmap, belief: Belief, wind: WindBelief,
                   active: PlanReference, t_apply: float, plan_id: int, seed: int, samples: int = 200) -> BatteryReplan:
    sc, th = assessor.mission, assessor.thresholds
    p_apply, v_apply, _ = active.trajectory.sample(np.array([t_apply - active.t0]))
    start, speed = p_apply[0], float(np.linalg.norm(v_apply[0]))
    found = []
    goal = LandingSpot(GOAL, sc.waypoints[-1])
    for spot in (*sc.landing_spots, goal):
        path = roadmap.shortest_path(start[:2], spot.xy)
        if path is None:
            continue
        path = shortcut(sc.city, path, roadmap.config.preferred_clearance, roadmap.config.check_step)
        waypoints = np.vstack([start[None], np.column_stack([path[1:], np.full(len(path) - 1, sc.altitude)])])
        curve = bspline_path(waypoints, assessor.params.trajectory.corner_radius)
        if len(sc.city.rectangles) and sc.city.distance(curve[:, :2]).min() < th.radius + th.dsafe:
            continue
        length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
        found.append((length, spot.name, waypoints))
    found.sort(key=lambda item: item[0])
    if not found:
        plan = Plan(plan_id, REASON_BATTERY_RISK, "land-in-place", start[None], sc.cruise_speed, True)
        reference = assessor.reference(plan, t_apply, speed)
        result, _, _ = assessor.assess(belief, wind, reference, seed)
        return BatteryReplan(plan, reference, result, "", 0.0, 0, "land in place")
    plans = [Plan(plan_id, REASON_BATTERY_RISK, "prm", w, sc.cruise_speed, True) for _, _, w in found]
    refs = [assessor.reference(p, t_apply, speed) for p in plans]
    prediction = assessor.predictor.predict(belief, wind, refs, samples, seed)
    results = [assessor.judge(prediction, ref, i) for i, ref in enumerate(refs)]
    ok = [i for i, r in enumerate(results) if r.fc_max < th.tau_fail and r.frul_max < th.tau_fail]
    choice, fallback = (ok[0], "") if ok else (int(np.argmin([r.f_mfail for r in results])), "least risk")
    return BatteryReplan(plans[choice], refs[choice], results[choice], found[choice][1], found[choice][0], len(found),
                         fallback)
