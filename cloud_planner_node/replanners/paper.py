"""The paper's replanner (5.4, 6): Differential Evolution against a collision, the roadmap to a landing spot
against the battery; under a risk budget, the route search's other streets first.

The paper's profile (no budget): against a collision the DE moves the remaining waypoints inside a box
around the route (collision_replan, eq 25-28); a plan that predicts no better than the active one is not
sent. Against the battery, against a vehicle at rest on the way (a fleet), or against a collision where
the DE finds no plan the vehicle would fly (its route rules), the probabilistic roadmap with B-spline
smoothing lands at a spot (battery_replan, 6.2); one that predicts no better than an emergency landing
already under way is not sent either, so that equally doomed landings do not churn.

Under a risk budget (AssessorConfig.risk_budget) the choice is the operator's: the plan predicted at or
under the budget at the least cost: a plan that keeps the mission (it lands at the goal) comes before one
that gives it up, one that flies the route's remaining waypoints before a shortcut that skips some, and a
shorter predicted flight before a longer one. The candidates are scored cheapest first, and a dearer search
runs only while none keeps the budget: the route search's other ways to the goal and back to the route
(route_search, one batched prediction), then the DE against a collision, then the landing (not on the pad,
before take-off: there the answer is to stay). Where none keeps the budget, the one predicted safest is
sent, if it is better than the active plan, and the log says so.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

from uav_model.plan import REASON_BATTERY_RISK, emergency_landing

from ..battery_replan import replan_battery
from ..collision_replan import CollisionReplanConfig, replan_collision
from ..de import DEConfig
from ..risk import REPLAN_BATTERY, REPLAN_COLLISION
from ..route_search import PlanCost, assessed_cost, search_routes
from . import Kept, Replanned, ReplanRequest, register


def _de(r: ReplanRequest) -> tuple[Replanned | None, str]:
    """The DE's plan against a collision, or None when the vehicle would refuse it; and its log line."""
    result = r.assessment
    config = CollisionReplanConfig(de=DEConfig(target=r.target), at_risk_point=result.fc_max_vehicle >= 0)
    replan = replan_collision(r.assessor, r.belief, r.wind, r.plan, r.active, result, r.t_apply, r.plan_id,
                              r.seed, config, deterministic=r.deterministic, traffic=r.traffic)
    s, a = replan.search, replan.assessment
    summary = (f"DE replan {r.plan_id}: F_c^max {result.fc_max:.3f} -> {a.fc_max:.3f} (search {s.value:.3f}), "
               f"{s.generations} generations, {s.seconds:.2f} s, "
               f"{'reached' if s.reached_target else 'missed'} {r.target:g}")
    if replan.refusal is not None:
        return None, f"{summary}, but the vehicle would refuse it ({' '.join(replan.refusal)})"
    return Replanned(replan.plan, replan.reference, a, s.seconds, summary), summary


def _landing(r: ReplanRequest, before: str = "") -> Replanned:
    """The roadmap's landing (battery_replan), its log line led by ``before``."""
    t0 = time.perf_counter()
    result = r.assessment
    route = None if emergency_landing(r.active) else r.active  # an emergency landing has none
    landing = replan_battery(r.assessor, r.roadmap, r.belief, r.wind, r.plan, r.t_apply, r.plan_id, r.seed,
                             policy=r.battery_policy, plan=route, traffic=r.traffic)
    a = landing.assessment
    kept = (f"after {landing.waypoints_kept} more route waypoints (F_rul to the SoC floor "
            f"{landing.floor_risk:.3f}), " if landing.waypoints_kept else "")
    against = r.traffic.names[result.fc_max_vehicle] if r.traffic is not None and result.fc_max_vehicle >= 0 else ""
    clear = f"clear of {against}, at rest at {result.fc_max_time:.0f} s, " if r.blocked else ""
    summary = (f"{before}PRM replan {r.plan_id}: land at {landing.spot or 'the take-over point'} ({clear}{kept}"
               f"{landing.length:.0f} m, {landing.candidates} spots reachable"
               f"{', fallback: ' + landing.fallback if landing.fallback else ''}), F_c^max {a.fc_max:.3f}, "
               f"F_rul to cut-off {a.frul_max:.3f}")
    return Replanned(landing.plan, landing.reference, a, time.perf_counter() - t0, summary)


@register("paper")
def paper(r: ReplanRequest) -> Replanned | Kept:
    if r.assessor.budget:
        return _within_budget(r)
    result, plan = r.assessment, r.plan
    unanswered = ""  # why the DE's plan cannot be flown
    if result.decision == REPLAN_COLLISION and not r.blocked:
        de, summary = _de(r)
        if de is not None and de.assessment.f_mfail >= result.f_mfail:
            return Kept(f"{summary}; nothing better than plan {plan.plan_id}, kept")
        if de is not None:
            return de
        unanswered = f"{summary}; "
    if result.decision == REPLAN_BATTERY or r.blocked or unanswered:
        landing = _landing(r, unanswered)
        if (r.active.reason == REASON_BATTERY_RISK or unanswered) and landing.assessment.f_mfail >= result.f_mfail:
            under_way = "the emergency landing " if r.active.reason == REASON_BATTERY_RISK else "plan "
            return Kept(f"{landing.summary}; no better than {under_way}{plan.plan_id} under way, kept")
        return landing
    return Kept("")


@dataclass(frozen=True)
class _Option:
    replanned: Replanned
    cost: PlanCost          # from the take-over
    keeps_mission: bool     # it lands at the goal (a route, the DE's), not at a landing spot
    skipped: int = 0        # the route's waypoints past the risk it does not fly
    target: str = ""        # a route's: the goal, or the waypoint it rejoins

    @property
    def order(self) -> tuple:
        """The order of the options that keep the budget: the mission kept, its waypoints, a short flight."""
        return not self.keeps_mission, self.skipped, self.cost.flight_time

    def entry(self) -> dict:
        """The summary's account of it, among those ``scored``."""
        route = {"target": self.target, "skipped": self.skipped} if self.replanned.plan.planner == "route" else {}
        return {"planner": self.replanned.plan.planner, **route,
                "f_mfail": round(self.replanned.assessment.f_mfail, 4), **self.cost.entry()}


def _option(r: ReplanRequest, replanned: Replanned) -> _Option:
    cost = assessed_cost(replanned.plan.waypoints, replanned.assessment, r.t_apply)
    return _Option(replanned, cost, not emergency_landing(replanned.plan))


def _within_budget(r: ReplanRequest) -> Replanned | Kept:
    """The plan the risk budget chooses (module docstring)."""
    budget, result = r.assessor.budget, r.assessment
    t0 = time.perf_counter()
    routes = search_routes(r.assessor, r.roadmap, r.belief, r.wind, r.plan, r.active, result, r.t_apply, r.plan_id,
                           r.seed + 1, traffic=r.traffic)
    seconds = time.perf_counter() - t0
    lines = [f"route search: {len(routes)} alternatives scored in {seconds:.2f} s"]
    options = [_Option(Replanned(x.plan, x.reference, x.assessment, seconds, ""), x.cost, True, x.skipped, x.target)
               for x in routes]

    def keeps_budget(o: _Option) -> bool:
        return o.replanned.assessment.f_mfail <= budget

    if not any(map(keeps_budget, options)) and result.decision == REPLAN_COLLISION and not r.blocked:
        de, line = _de(r)
        lines.append(line)
        if de is not None:
            options.append(_option(r, de))
    if not any(map(keeps_budget, options)) and not r.on_pad:
        landing = _landing(r)
        lines.append(landing.summary)
        options.append(_option(r, landing))
    if not options:
        return Kept(f"{'; '.join(lines)}; nothing found")
    within = [o for o in options if keeps_budget(o)]
    best = (min(within, key=lambda o: o.order) if within
            else min(options, key=lambda o: o.replanned.assessment.f_mfail))
    chosen = best.replanned
    summary = (f"{'; '.join(lines)}; budget {budget:g}: {chosen.plan.planner} plan {r.plan_id}, f_mfail "
               f"{result.f_mfail:.3f} -> {chosen.assessment.f_mfail:.3f}"
               f"{'' if within else ', over the budget: the safest found'}")
    if chosen.assessment.f_mfail >= result.f_mfail:
        return Kept(f"{summary}; nothing better than plan {r.plan.plan_id}, kept")
    return Replanned(chosen.plan, chosen.reference, chosen.assessment, time.perf_counter() - t0, summary,
                     tuple(o.entry() for o in options))
