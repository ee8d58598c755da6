"""Replanning against the risk of running out of battery (paper 5.4.2, 6.2): where to land, and how late.

A diversion is the probabilistic roadmap's (cloud_planner_node.prm) shortest path from where it leaves
to a landing spot, shortcut where a straight line keeps the preferred clearance (or, where the path runs
closer, the clearance of what it replaces), and flown as the vehicle flies every plan, a cubic B-spline
at the cruise speed (uav_model.trajectory), whose curve is checked to keep ``dsafe`` from every building.

Two policies (``PlannerConfig.battery_policy``):

* ``nearest``, the paper's: divert now, from the point where the new plan takes over, to every landing
  spot and to the mission's own destination (the landing the plan was going to make anyway); the
  shortest whose F_c^max stays under tau_fail and whose battery lasts until touch-down (F_rul with the
  pack's cut-off as the constraint) is chosen.
* ``route``: keep as much of the mission as the pack allows. Beside the diversions from the take-over
  point, the vehicle may fly on along its route to any of its remaining waypoints (the last, the goal
  itself, excepted) that lies beyond the route corridor (uav_model.route_progress, where the route counts
  as flown) from the take-over point, and divert from there to the landing spot nearest to it by the
  roadmap (a waypoint within the corridor, such as the top of the take-off climb, gains no route). Of these
  the one that leaves the route last is chosen among those whose F_c^max stays under tau_fail and whose
  F_rul^max against the mission's own SoC floor stays under tau_safe: the landing is then as likely to
  keep the floor as a safe plan is to keep dsafe. Without such a candidate it diverts now, as
  ``nearest`` does.

All candidates are predicted in one batched run. Fallback, never silence: when no candidate is
acceptable the one with the lowest f_mfail is flown (the nearest reachable spot at the least risk); when
no spot can be reached at all, the vehicle lands where it is.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uav_model.mission import LandingSpot
from uav_model.plan import REASON_BATTERY_RISK, Plan
from uav_model.route_progress import ROUTE_CORRIDOR

from .assessor import MissionAssessor
from .prediction import Belief, PlanReference, WindBelief
from .prm import Roadmap
from .risk import Assessment
from .route_search import flyable_route
from .traffic import Traffic

GOAL = "mission goal"
POLICIES = ("route", "nearest")


@dataclass(frozen=True)
class BatteryReplan:
    plan: Plan
    reference: PlanReference
    assessment: Assessment
    spot: str
    length: float            # length of the diversion [m]
    candidates: int          # diversions with a path
    fallback: str            # "" | "least risk" | "land in place"
    waypoints_kept: int = 0  # route waypoints flown before diverting (policy ``route``)
    floor_risk: float = float("nan")  # F_rul^max against the mission's SoC floor of a plan that flies on


@dataclass(frozen=True)
class _Diversion:
    length: float            # [m]
    spot: str
    waypoints: np.ndarray    # (W, 3) from the take-over point, the kept route waypoints included
    kept: int                # route waypoints flown before it leaves the route


def _diversion(assessor: MissionAssessor, roadmap: Roadmap, route: np.ndarray, spot: LandingSpot) -> _Diversion | None:
    """Fly ``route`` (the take-over point, then the waypoints kept) and then the roadmap to ``spot``; None
    when the roadmap has no way, or none that is flown clear of the buildings and that the vehicle would
    fly (route_search.flyable_route)."""
    path = roadmap.shortest_path(route[-1, :2], spot.xy)
    waypoints = None if path is None else flyable_route(assessor, roadmap, route, path)
    if waypoints is None:
        return None
    length = float(np.linalg.norm(np.diff(waypoints[len(route) - 1:, :2], axis=0), axis=1).sum())
    return _Diversion(length, spot.name, waypoints, len(route) - 1)


def replan_battery(assessor: MissionAssessor, roadmap: Roadmap, belief: Belief, wind: WindBelief,
                   active: PlanReference, t_apply: float, plan_id: int, seed: int, samples: int = 200, *,
                   policy: str, plan: Plan | None = None, traffic: Traffic | None = None) -> BatteryReplan:
    """The battery replan taking over from ``active`` at ``t_apply`` by ``policy`` (one of POLICIES);
    ``plan``: the active plan's waypoints (its route, for policy ``route``); ``traffic``: the other
    vehicles of a fleet, obstacles in every candidate's F_c."""
    if policy not in POLICIES:
        raise ValueError(f"battery policy must be one of {list(POLICIES)}, got {policy!r}")
    sc, th = assessor.mission, assessor.thresholds
    p_apply, v_apply, _ = active.trajectory.sample(np.array([t_apply - active.t0]))
    start, speed = p_apply[0], float(np.linalg.norm(v_apply[0]))
    now = [d for spot in (*sc.landing_spots, LandingSpot(GOAL, sc.waypoints[-1]))
           if (d := _diversion(assessor, roadmap, start[None], spot)) is not None]
    now.sort(key=lambda d: d.length)
    later: list[_Diversion] = []
    if policy == "route" and plan is not None and sc.landing_spots:
        remaining = np.asarray(plan.waypoints)[active.trajectory.waypoint_times > t_apply - active.t0][:-1]
        for kept in range(1, len(remaining) + 1):
            if np.linalg.norm(remaining[kept - 1, :2] - start[:2]) <= ROUTE_CORRIDOR:
                continue  # no route gained by flying there first
            route = np.vstack([start[None], remaining[:kept]])
            found = [d for spot in sc.landing_spots if (d := _diversion(assessor, roadmap, route, spot)) is not None]
            if found:
                later.append(min(found, key=lambda d: d.length))
    if not now and not later:
        landing = Plan(plan_id, REASON_BATTERY_RISK, "land-in-place", start[None], sc.cruise_speed, True)
        reference = assessor.reference(landing, t_apply, speed)
        result, _, _ = assessor.assess(belief, wind, reference, seed, traffic=traffic)
        return BatteryReplan(landing, reference, result, "", 0.0, 0, "land in place")
    found = now + later
    plans = [Plan(plan_id, REASON_BATTERY_RISK, "prm", d.waypoints, sc.cruise_speed, True) for d in found]
    refs = [assessor.reference(p, t_apply, speed) for p in plans]
    prediction = assessor.predictor.predict(belief, wind, refs, samples, seed)
    results = [assessor.judge(prediction, ref, i, traffic=traffic) for i, ref in enumerate(refs)]
    floor_risk = {i: assessor.judge(prediction, refs[i], i, th).frul_max for i in range(len(now), len(found))}
    keeps_floor = [i for i, risk in floor_risk.items() if results[i].fc_max < th.tau_fail and risk < th.tau_safe]
    ok = [i for i in range(len(now)) if results[i].fc_max < th.tau_fail and results[i].frul_max < th.tau_fail]
    if keeps_floor:
        choice, fallback = keeps_floor[-1], ""
    elif ok:
        choice, fallback = ok[0], ""
    else:
        choice, fallback = int(np.argmin([r.f_mfail for r in results])), "least risk"
    d = found[choice]
    return BatteryReplan(plans[choice], refs[choice], results[choice], d.spot, d.length, len(found), fallback, d.kept,
                         floor_risk.get(choice, float("nan")))
