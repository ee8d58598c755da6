"""The tutorial's replanner: a straight line from the take-over point to the nearest landing spot it can reach.

A toy beside the paper's (``paper.py``), to show what a replanner does: it builds its candidates, keeps only
those the vehicle would accept (the route rules the vehicle validates a plan by, ``uav_model.route_rules``),
scores them with the cloud's own Monte Carlo assessment, and sends the best, unless it predicts no better than
the active plan. It gives the mission up at the first risk: every replan is a landing.
"""
from __future__ import annotations

import time

import numpy as np

from uav_model.plan import REASON_BATTERY_RISK, REASON_COLLISION_RISK, Plan

from ..risk import REPLAN_COLLISION
from . import Kept, Replanned, ReplanRequest, register


@register("straight_to_spot")
def straight_to_spot(r: ReplanRequest) -> Replanned | Kept:
    t0 = time.perf_counter()
    mission = r.assessor.mission
    p, v, _ = r.plan.trajectory.sample(np.array([r.t_apply - r.plan.t0]))  # where the vehicle takes it over
    start, speed = p[0], float(np.linalg.norm(v[0]))
    reason = REASON_COLLISION_RISK if r.assessment.decision == REPLAN_COLLISION else REASON_BATTERY_RISK
    plans = []
    for spot in sorted(mission.landing_spots, key=lambda s: float(np.linalg.norm(s.xy - start[:2]))):
        waypoints = np.array([start, [*spot.xy, mission.altitude]])
        if r.assessor.refusal(waypoints, mission.cruise_speed) is None:  # the vehicle's own rules
            plans.append((spot.name, Plan(r.plan_id, reason, "straight_to_spot", waypoints, mission.cruise_speed,
                                          True)))
    if not plans:
        return Kept(f"straight_to_spot: no landing spot in a straight line from ({start[0]:.1f}, {start[1]:.1f})")
    name, plan = plans[0]  # the nearest one the vehicle accepts
    reference = r.assessor.reference(plan, r.t_apply, speed)
    assessment, _, _ = r.assessor.assess(r.belief, r.wind, reference, r.seed, traffic=r.traffic)
    summary = (f"straight_to_spot replan {r.plan_id}: land at {name}, "
               f"{float(np.linalg.norm(plan.waypoints[1, :2] - start[:2])):.0f} m, f_mfail "
               f"{r.assessment.f_mfail:.3f} -> {assessment.f_mfail:.3f}")
    if assessment.f_mfail >= r.assessment.f_mfail:
        return Kept(f"{summary}; nothing better than plan {r.plan.plan_id}, kept")
    return Replanned(plan, reference, assessment, time.perf_counter() - t0, summary)
