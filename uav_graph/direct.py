"""The node graph's cores wired together directly, without DDS: one flight, for campaigns of hundreds.

Each node's core runs in the order the lock-step graph gives it: the simulator steps
(uav_sim_node.flight.Flight); its readings go to the estimator (estimator_node.estimator.Estimator) and
the navigation estimates back to the flight controller; the cloud (cloud_planner_node.planner.CloudPlanner)
assesses on its schedule from the newest estimates stamped at or before each due time, and a plan it
sends takes over ``plan_delay`` later. ``cloud=False`` flies the vehicle alone (the plan is never
changed). What crosses between onboard and cloud (estimates and plan reports up, plans down) goes through
a :class:`uav_graph.link.Link` each way: perfect by default, or with latency, loss and an outage.
Nothing crosses a transport, so the estimate the cloud sees is the estimator's state itself rather than
its Odometry rounding (a quaternion), and a flight agrees with the graph's in law, not bit for bit; the
graph (uav_graph.mission) stays the reference implementation, with bags and signed plans.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from cloud_planner_node.assessor import AssessorConfig, MissionAssessor
from cloud_planner_node.planner import CloudPlanner, PlannerConfig, StampedHistory
from cloud_planner_node.prediction import Belief, WindBelief
from cloud_planner_node.risk import CONTINUE
from cloud_planner_node.prm import Roadmap, RoadmapConfig
from estimator_node.estimator import (BatteryEstimateOut, Estimator, EstimatorConfig, HealthEstimateOut,
                                      NavigationEstimate)
from estimator_node.health_record import HealthRecord
from uav_interfaces.work import WorkTimes
from uav_model.params import VehicleParams
from uav_model.plan import REASON_NAMES, Plan
from uav_model.scenario import Scenario
from uav_sim_node.flight import Flight

from .link import Link, LinkConfig
from .summary import assessment_entry, predicted_end_entry, reassessed, replan_budget

@dataclass(frozen=True)
class DirectConfig:
    cloud: bool = True
    assessor: AssessorConfig = AssessorConfig()  # the cloud node's own configs (config/cloud_planner.yaml)
    planner: PlannerConfig = PlannerConfig()     # its seed is the flight's
    link: LinkConfig = LinkConfig()


def belief_from_estimates(nav: NavigationEstimate, battery: BatteryEstimateOut, health: HealthEstimateOut) -> Belief:
    x, p = nav.x, nav.P
    return Belief(nav.t, x[:3], p[:3, :3], x[3:6], p[3:6, 3:6], x[6:9], p[6:9, 6:9], battery.soc,
                  battery.soc_variance, battery.diffusion_current, battery.diffusion_current_variance,
                  health.motor_resistance, health.motor_resistance_std, health.motor_friction,
                  health.motor_friction_std, health.capacity, health.capacity_std, health.r0, health.r0_std,
                  battery.onboard_soc)


def fly_direct(scenario: Scenario, params: VehicleParams, seed: int, config: DirectConfig = DirectConfig(),
               roadmap: Roadmap | None = None) -> dict:
    """Fly ``scenario`` with the onboard estimator and (``config.cloud``) the cloud; the run's summary."""
    wall0 = time.perf_counter()
    flight = Flight(scenario, params, seed)
    estimator = Estimator(params, HealthRecord.new_vehicle(params), EstimatorConfig(map_bounds=tuple(scenario.city.bounds)))
    planner = None
    if config.cloud:
        assessor = MissionAssessor(scenario.mission, params, config.assessor)
        roadmap = roadmap or Roadmap.build(scenario.city, RoadmapConfig(clearance=scenario.thresholds["min_clearance"]))
        planner = CloudPlanner(assessor, roadmap, replace(config.planner, seed=seed))
        planner.activate(flight.plan, flight.plan_start, 0.0)
    wind = WindBelief(np.asarray(scenario.wind_nominal, dtype=float), scenario.turbulence_w20, flight.reference_airspeed)
    nav, battery, health = StampedHistory(), StampedHistory(), StampedHistory()
    up, down = Link(config.link, "up"), Link(config.link, "down")
    pending: list[tuple[float, Plan]] = []
    replans, risks, ends = [], [], []
    reported = flight.plan
    work = WorkTimes()

    def report_plan() -> None:
        """Tell the cloud about a plan the vehicle took over (the cloud's, or its failsafe's)."""
        nonlocal reported
        if flight.plan is not reported:
            reported = flight.plan
            up.send(flight.time, ("active", reported, flight.plan_start, flight.time))

    while not flight.done:
        for plan in down.deliver(flight.time):  # takes over at its start time, or on arrival if later
            pending.append((max(plan.start_time, flight.time), plan))
        while pending and pending[0][0] <= flight.time + 1e-9:
            _, plan = pending.pop(0)
            event = flight.accept(plan)
            next(r for r in replans if r["plan_id"] == plan.plan_id)["accepted"] = event.kind == "plan_accepted"
            if event.kind == "plan_accepted":
                report_plan()
            else:
                up.send(flight.time, ("rejected", plan.plan_id))
        with work.timed("step"):
            flight.step()
            readings = flight.readings()
        report_plan()
        for reading in readings:
            with work.timed("estimate"):
                outputs = estimator.ingest(reading)
            for out in outputs:
                if isinstance(out, NavigationEstimate):
                    flight.navigation.push(out.t, out.x[:3], out.x[3:6])
                up.send(out.t, out)
        if planner is None or flight.done:
            continue
        now = flight.time
        for message in up.deliver(now):
            if isinstance(message, NavigationEstimate):
                nav.add(message.t, message)
            elif isinstance(message, BatteryEstimateOut):
                battery.add(message.t, message)
            elif isinstance(message, HealthEstimateOut):
                health.add(message.t, message)
                planner.health_reported(message.t, message.motor_fault)
            elif message[0] == "active":
                planner.activate(*message[1:])
            else:
                planner.rejected(message[1])
        while (due := planner.due(now)) is not None:
            estimates = nav.at(due), battery.at(due), health.at(due)
            if any(e is None for e in estimates):
                continue
            plan_id = planner.plan.plan_id
            with work.timed("assess"):
                d = planner.decide(belief_from_estimates(*estimates), wind, now)
            if d.assessment is None:
                continue
            a = d.assessment
            risks.append((assessment_entry(d.belief_time, a.f_mfail, a.fc_max, a.frul_max), plan_id,
                          a.decision != CONTINUE))
            e = d.assessment.end
            ends.append(predicted_end_entry(d.belief_time, plan_id, e.outcome.name, e.share, e.tier, e.spot,
                                            e.spot_share, e.time))
            if d.replanned is not None:
                p = d.replanned.plan
                plan = Plan(p.plan_id, p.reason, p.planner, p.waypoints, p.cruise_speed, p.ends_with_landing,
                            now + planner.config.plan_delay, "cloud")
                down.send(now, plan)
                replans.append({"time": round(now, 3), "plan_id": plan.plan_id, "reason": REASON_NAMES[plan.reason],
                                "planner": plan.planner, "compute_s": round(d.replanned.seconds, 3),
                                "risk_before": round(d.assessment.f_mfail, 4),
                                "risk_after": round(d.replanned.assessment.f_mfail, 4), "accepted": False,
                                "from_plan": plan_id, **replan_budget(d.replanned.seconds, d.assessment.t_avail)})
    o = flight.outcome
    worst = max((entry for entry, _, _ in risks), key=lambda e: e["f_mfail"], default=None)
    for r in replans:
        r |= reassessed([entry["f_mfail"] for entry, plan_id, _ in risks if plan_id == r["plan_id"]])
    return {
        "scenario": scenario.name, "scenario_file": scenario.source, "seed": seed,
        "framework": "on" if config.cloud else "off",
        "outcome": o.outcome, "collided": bool(o.collided),
        "min_obstacle_distance_m": round(float(o.min_obstacle_distance), 6),
        "final_soc": round(float(o.final_soc), 6), "route_progress": round(float(o.route_progress), 4),
        "sim_time_s": round(float(o.sim_time), 6),
        "landing_spot": o.landing_spot or None,
        "max_risk": None if worst is None else {"f_mfail": worst["f_mfail"], "time": worst["time"]},
        "first_assessment": risks[0][0] if risks else None, "risk_assessments": len(risks),
        "alarms": sum(alarm for _, _, alarm in risks), "replans": replans, "predicted_ends": ends,
        "link": {"sent": up.sent + down.sent, "lost": up.lost + down.lost, "plans_lost": down.lost,
                 "plans_presumed_lost": planner.lost_plans if planner else 0},
        "wall_time_s": round(time.perf_counter() - wall0, 3),
        "work_s": {"direct": {kind: round(s, 3) for kind, s in work.seconds.items()}},
    }
