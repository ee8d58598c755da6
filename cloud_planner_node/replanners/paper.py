"""The paper's replanner (5.4, 6): Differential Evolution against a collision, the roadmap to a landing spot
against the battery.

Against a collision the DE moves the remaining waypoints inside a box around the route (collision_replan,
eq 25-28); a plan that predicts no better than the active one is not sent. Against the battery, against a
vehicle at rest on the way (a fleet), or against a collision where the DE finds no plan the vehicle would fly
(its route rules), the probabilistic roadmap with B-spline smoothing lands at a spot
(battery_replan, 6.2); one that predicts no better than an emergency landing already under way is not sent
either, so that equally doomed landings do not churn.
"""
from __future__ import annotations

import time

from uav_model.plan import REASON_BATTERY_RISK, emergency_landing

from ..battery_replan import replan_battery
from ..collision_replan import CollisionReplanConfig, replan_collision
from ..de import DEConfig
from ..risk import REPLAN_BATTERY, REPLAN_COLLISION
from . import Kept, Replanned, ReplanRequest, register


@register("paper")
def paper(r: ReplanRequest) -> Replanned | Kept:
    result, plan = r.assessment, r.plan
    unanswered = ""  # why the DE's plan cannot be flown
    if result.decision == REPLAN_COLLISION and not r.blocked:
        config = CollisionReplanConfig(de=DEConfig(target=r.target), at_risk_point=result.fc_max_vehicle >= 0)
        replan = replan_collision(r.assessor, r.belief, r.wind, plan, r.active, result, r.t_apply, r.plan_id,
                                  r.seed, config, deterministic=r.deterministic, traffic=r.traffic)
        s, a = replan.search, replan.assessment
        summary = (f"DE replan {r.plan_id}: F_c^max {result.fc_max:.3f} -> {a.fc_max:.3f} (search {s.value:.3f}), "
                   f"{s.generations} generations, {s.seconds:.2f} s, "
                   f"{'reached' if s.reached_target else 'missed'} {r.target:g}")
        if replan.refusal is None and a.f_mfail >= result.f_mfail:
            return Kept(f"{summary}; nothing better than plan {plan.plan_id}, kept")
        if replan.refusal is None:
            return Replanned(replan.plan, replan.reference, a, s.seconds, summary)
        unanswered = f"{summary}, but the vehicle would refuse it ({' '.join(replan.refusal)}); "
    if result.decision == REPLAN_BATTERY or r.blocked or unanswered:
        t0 = time.perf_counter()
        route = None if emergency_landing(r.active) else r.active  # an emergency landing has none
        landing = replan_battery(r.assessor, r.roadmap, r.belief, r.wind, plan, r.t_apply, r.plan_id, r.seed,
                                 policy=r.battery_policy, plan=route, traffic=r.traffic)
        a = landing.assessment
        kept = (f"after {landing.waypoints_kept} more route waypoints (F_rul to the SoC floor "
                f"{landing.floor_risk:.3f}), " if landing.waypoints_kept else "")
        against = r.traffic.names[result.fc_max_vehicle] if r.traffic is not None and result.fc_max_vehicle >= 0 else ""
        clear = f"clear of {against}, at rest at {result.fc_max_time:.0f} s, " if r.blocked else ""
        summary = (f"{unanswered}PRM replan {r.plan_id}: land at {landing.spot or 'the take-over point'} ({clear}{kept}"
                   f"{landing.length:.0f} m, {landing.candidates} spots reachable"
                   f"{', fallback: ' + landing.fallback if landing.fallback else ''}), F_c^max {a.fc_max:.3f}, "
                   f"F_rul to cut-off {a.frul_max:.3f}")
        if (r.active.reason == REASON_BATTERY_RISK or unanswered) and a.f_mfail >= result.f_mfail:
            under_way = "the emergency landing " if r.active.reason == REASON_BATTERY_RISK else "plan "
            return Kept(f"{summary}; no better than {under_way}{plan.plan_id} under way, kept")
        return Replanned(landing.plan, landing.reference, a, time.perf_counter() - t0, summary)
    return Kept("")
