"""A template for a replanner of your own: copy this file to ``cloud_planner_node/replanners/<name>.py``, give
it its name in ``register``, and choose it with the cloud's parameter ``replanner: <name>`` (a
``--params-file`` for the graph, ``PlannerConfig(replanner=...)`` for the direct loop).

The cloud calls it when an assessment of the active plan exceeds tau_fail, with a
:class:`~cloud_planner_node.replanners.ReplanRequest`; it returns a
:class:`~cloud_planner_node.replanners.Replanned` plan to send, or :class:`~cloud_planner_node.replanners.Kept`
with the reason it sends nothing. ``straight_to_spot.py`` is a whole one in forty lines.
"""
from __future__ import annotations

import numpy as np

from uav_model.plan import REASON_COLLISION_RISK, Plan

from . import Kept, Replanned, ReplanRequest, register


@register("my_planner")  # the name the parameter chooses it by
def my_planner(r: ReplanRequest) -> Replanned | Kept:
    mission = r.assessor.mission
    p, v, _ = r.plan.trajectory.sample(np.array([r.t_apply - r.plan.t0]))  # where the new plan takes over
    waypoints = np.array([p[0], *np.asarray(r.active.waypoints)[-1:]])    # your route, (W, 3), at the altitude
    plan = Plan(r.plan_id, REASON_COLLISION_RISK, "my_planner", waypoints, mission.cruise_speed, False)
    if r.assessor.refusal(plan.waypoints, plan.cruise_speed):
        return Kept("my_planner: the route breaks the vehicle's rules")  # it would refuse the plan
    reference = r.assessor.reference(plan, r.t_apply, float(np.linalg.norm(v[0])))
    assessment, _, seconds = r.assessor.assess(r.belief, r.wind, reference, r.seed, traffic=r.traffic)
    if assessment.f_mfail >= r.assessment.f_mfail:
        return Kept("my_planner: nothing better than the active plan")
    return Replanned(plan, reference, assessment, seconds, f"my_planner replan {r.plan_id}")
