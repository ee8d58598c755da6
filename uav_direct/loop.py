"""The node graph's cores wired together directly, without DDS: one flight, for campaigns of hundreds.

Each node's core runs in the order the lock-step graph gives it: the simulator steps
(uav_sim_node.flight.Flight); its readings go to the estimator (estimator_node.estimator.Estimator) and
the navigation estimates back to the flight controller; the cloud (cloud_planner_node.planner.CloudPlanner)
assesses on its schedule from the newest estimates stamped at or before each due time, and a plan it
sends takes over ``plan_delay`` later. ``cloud=False`` flies the vehicle alone (the plan is never
changed). What crosses between onboard and cloud (estimates and plan reports up, plans down) goes through
a :class:`uav_model.link.Link` each way: perfect by default, or with latency, loss and an outage.
Nothing crosses a transport, so the estimate the cloud sees is the estimator's state itself rather than
its Odometry rounding (a quaternion), and a flight agrees with the graph's in law, not bit for bit; the
graph (uav_graph.runner) stays the reference implementation, with bags and signed plans.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from cloud_planner_node.assessor import AssessorConfig
from cloud_planner_node.cloud import assemble, over_link
from cloud_planner_node.fleet_planner import PredictRound, predict_here
from cloud_planner_node.planner import Clearance, CloudPlanner, Decision, PlannerConfig, StampedHistory
from cloud_planner_node.prediction import Belief
from cloud_planner_node.risk import CONTINUE, Assessment
from cloud_planner_node.prm import Roadmap, RoadmapConfig
from cloud_planner_node.report import assessment_entry, predicted_end_entry, reassessed, replan_budget
from cloud_planner_node.route_search import assessed_cost
from estimator_node.estimator import BatteryEstimateOut, EstimatorConfig, HealthEstimateOut, NavigationEstimate
from uav_interfaces.contract import ANNOUNCE_RATE, CLEARANCE_TIMEOUT
from uav_interfaces.work import WorkTimes
from uav_model.events import EventKind
from uav_model.fleet import DEFAULT_NAME, Fleet
from uav_model.link import Link, LinkConfig
from uav_model.airframe import VehicleParams
from uav_model.plan import REASON_NAMES, Plan
from uav_model.scenario import Scenario
from uav_sim_node.flight import Flight
from uav_sim_node.world import World

from uav_direct.flown import forecast_wind, new_estimator


@dataclass(frozen=True)
class DirectConfig:
    cloud: bool = True
    assessor: AssessorConfig = AssessorConfig()  # the cloud node's own configs (config/cloud_planner.yaml)
    planner: PlannerConfig = PlannerConfig()     # its seed is the flight's
    link: LinkConfig = LinkConfig()
    estimator: EstimatorConfig = EstimatorConfig()  # the estimator node's (config/estimator.yaml)
    dynamic_bound: bool = False                  # between vehicles: the dynamic safety bound (traffic.SafetyBound)


def belief_from_estimates(nav: NavigationEstimate, battery: BatteryEstimateOut, health: HealthEstimateOut) -> Belief:
    x, p = nav.x, nav.P
    return Belief(nav.t, x[:3], p[:3, :3], x[3:6], p[3:6, 3:6], x[6:9], p[6:9, 6:9], battery.soc,
                  battery.soc_variance, battery.diffusion_current, battery.diffusion_current_variance,
                  health.motor_resistance, health.motor_resistance_std, health.motor_friction,
                  health.motor_friction_std, health.capacity, health.capacity_std, health.r0, health.r0_std,
                  battery.onboard_soc, np.asarray(health.motor_fault, dtype=bool), health.r0_rate, health.r0_rate_std)


class Vehicle:
    """One vehicle of the direct loop: its flight in the world, its onboard estimator, its two links and
    what its cloud planner has of it (the estimates by stamp, the plans it sent, the risks it found)."""

    def __init__(self, flight: Flight, seed: int, params: VehicleParams, link: LinkConfig,
                 estimator: EstimatorConfig = EstimatorConfig()):
        self.flight, self.seed = flight, seed
        self.estimator = new_estimator(params, flight.scenario, estimator)
        self.nav, self.battery, self.health = StampedHistory(), StampedHistory(), StampedHistory()
        self.up, self.down = Link(link, "up"), Link(link, "down")
        self.pending: list[tuple[float, Plan]] = []
        self.replans: list[dict] = []
        self.risks: list[tuple[dict, int, bool]] = []
        self.ends: list[dict] = []
        self.announcement = ("active", flight.plan, flight.plan_start, 0.0)  # the cloud is given plan 0 at the start
        self.work = WorkTimes()
        self.clearance: dict | None = None  # the cloud's answer on the pad (PlannerConfig.check_before_takeoff)

    def report_plan(self, repeat: bool = False) -> None:
        """Tell the cloud about a plan the vehicle took over (the cloud's, or its failsafe's); with ``repeat``,
        on a step due at ANNOUNCE_RATE, tell it again, as the node does (uav_sim_node.node)."""
        flown = (self.flight.plan, self.flight.plan_start)  # a plan cleared on the pad late starts later
        if self.flight.awaiting_clearance:  # its start is the answer's: the cloud assesses it from arming on
            return
        _, plan, start, _ = self.announcement  # the plan last reported
        if flown[0] is not plan or flown[1] != start:
            self.announcement = ("active", *flown, self.flight.time)
        elif not (repeat and self.flight.due(ANNOUNCE_RATE)):
            return
        self.up.send(self.flight.time, self.announcement, "active")

    def step(self) -> None:
        """Take over the plans due, step the flight and feed its readings to the estimator and the link."""
        flight = self.flight
        for message in self.down.deliver(flight.time):
            if isinstance(message, Clearance):  # the answer on the pad
                flight.clear() if message.cleared else flight.hold(message.reason)
            else:  # a plan takes over at its start time, or on arrival if later
                self.pending.append((max(message.start_time, flight.time), message))
        while self.pending and self.pending[0][0] <= flight.time + 1e-9:
            _, plan = self.pending.pop(0)
            event = flight.accept(plan)
            replan = next(r for r in self.replans if r["plan_id"] == plan.plan_id)
            replan["accepted"] = event.kind == EventKind.PLAN_ACCEPTED
            if event.kind == EventKind.PLAN_ACCEPTED:
                replan["taken_over_at"] = round(event.time, 3)
                self.report_plan()
            else:
                replan["rejected"] = f"{event.reason}: {event.detail}"
                self.up.send(flight.time, ("rejected", plan.plan_id), "rejected")
        with self.work.timed("step"):
            flight.step()
            readings = flight.readings()
        self.report_plan(repeat=True)
        for reading in readings:
            with self.work.timed("estimate"):
                outputs = self.estimator.ingest(reading)
            for out in outputs:
                if isinstance(out, NavigationEstimate):
                    flight.navigation.push(out.t, out.x[:3], out.x[3:6])
                elif isinstance(out, HealthEstimateOut):  # the vehicle's own fault report
                    flight.report_health(out.motor_resistance, out.motor_fault)
                self.up.send(out.t, out, type(out).__name__)

    def receive(self, planner: CloudPlanner, now: float) -> None:
        """What reached the cloud by ``now``: estimates into their histories, plan reports to the planner."""
        for message in self.up.deliver(now):
            if isinstance(message, NavigationEstimate):
                self.nav.add(message.t, message)
            elif isinstance(message, BatteryEstimateOut):
                self.battery.add(message.t, message)
            elif isinstance(message, HealthEstimateOut):
                self.health.add(message.t, message)
                planner.health_reported(message.t, message.motor_fault)
            elif message[0] == "active":
                planner.activate(*message[1:])
            else:
                planner.rejected(message[1])

    def belief(self, due: float) -> Belief | None:
        """The belief from the newest estimates stamped at or before ``due``, or None before all three exist."""
        estimates = self.nav.at(due), self.battery.at(due), self.health.at(due)
        return None if any(e is None for e in estimates) else belief_from_estimates(*estimates)

    def record(self, d: Decision, a: Assessment, plan_id: int, planner: CloudPlanner, now: float) -> None:
        """Keep the cloud's decision ``d`` and its assessment ``a`` of the active plan ``plan_id``, and send its
        new plan down the link."""
        self.risks.append((assessment_entry(d.belief_time, a.f_mfail, a.fc_max, a.frul_max), plan_id,
                           a.decision != CONTINUE))
        if (e := a.end) is not None:
            self.ends.append(predicted_end_entry(d.belief_time, plan_id, e.outcome.name, e.share, e.tier, e.spot,
                                                 e.spot_share, e.time, e.soc))
        if d.clearance is not None:
            self.down.send(now, d.clearance, "clearance")
            self.clearance = {"time": round(now, 3), "cleared": d.clearance.cleared,
                              "f_mfail": round(d.clearance.f_mfail, 4), "reason": d.clearance.reason or None}
        if d.replanned is None:
            return
        p = d.replanned.plan
        plan = Plan(p.plan_id, p.reason, p.planner, p.waypoints, p.cruise_speed, p.ends_with_landing,
                    now + planner.config.plan_delay, "cloud")
        self.down.send(now, plan, "plan")
        self.replans.append({"time": round(now, 3), "plan_id": plan.plan_id, "reason": REASON_NAMES[plan.reason],
                             "planner": plan.planner, "compute_s": round(d.replanned.seconds, 3),
                             "risk_before": round(a.f_mfail, 4),
                             "risk_after": round(d.replanned.assessment.f_mfail, 4), "accepted": False,
                             "taken_over_at": None, "rejected": None,
                             "from_plan": plan_id, **replan_budget(d.replanned.seconds, a.t_avail),
                             "cost": assessed_cost(p.waypoints, d.replanned.assessment, plan.start_time).entry(),
                             "scored": list(d.replanned.scored)})

    def summary(self, config: DirectConfig, planner: CloudPlanner | None, wall_s: float, cloud: WorkTimes) -> dict:
        """The vehicle's summary; ``cloud``: the cloud's work, for the whole fleet."""
        scenario, o = self.flight.scenario, self.flight.ended()
        worst = max((entry for entry, _, _ in self.risks), key=lambda e: e["f_mfail"], default=None)
        for r in self.replans:
            r |= reassessed([entry["f_mfail"] for entry, plan_id, _ in self.risks if plan_id == r["plan_id"]])
        up, down = self.up, self.down
        return {
            "scenario": scenario.name, "scenario_file": scenario.source, "seed": self.seed,
            "framework": "on" if config.cloud else "off",
            "outcome": o.outcome, "collided": bool(o.collided),
            "min_obstacle_distance_m": round(float(o.min_obstacle_distance), 6),
            "final_soc": round(float(o.final_soc), 6), "route_progress": round(float(o.route_progress), 4),
            "sim_time_s": round(float(o.sim_time), 6),
            "landing_spot": o.landing_spot or None,
            "max_risk": None if worst is None else {"f_mfail": worst["f_mfail"], "time": worst["time"]},
            "first_assessment": self.risks[0][0] if self.risks else None, "risk_assessments": len(self.risks),
            "alarms": sum(alarm for _, _, alarm in self.risks), "clearance": self.clearance, "replans": self.replans,
            "predicted_ends": self.ends,
            "unflyable_replans": planner.unflyable if planner else 0,
            "link": {"sent": up.sent + down.sent, "lost": up.lost + down.lost, "plans_lost": down.lost,
                     "plans_presumed_lost": planner.lost_plans if planner else 0},
            "wall_time_s": round(wall_s, 3),
            "work_s": {"direct": {kind: round(s, 3) for kind, s in (self.work.seconds | cloud.seconds).items()}},
        }


def fly_direct(scenario: Scenario, params: VehicleParams, seed: int, config: DirectConfig = DirectConfig(),
               roadmap: Roadmap | None = None) -> dict:
    """Fly ``scenario`` with the onboard estimator and (``config.cloud``) the cloud; the run's summary."""
    fleet = Fleet(scenario.name, scenario.description, (DEFAULT_NAME,), (scenario,), scenario.source)
    return fly_fleet(fleet, params, (seed,), config, roadmap)["vehicles"][DEFAULT_NAME]


def fly_fleet(fleet: Fleet, params: VehicleParams, seeds: tuple[int, ...], config: DirectConfig = DirectConfig(),
              roadmap: Roadmap | None = None, progress: Callable[[float, World], None] | None = None,
              predict_round: PredictRound = predict_here) -> dict:
    """Fly every vehicle of ``fleet`` in one world (uav_sim_node.world), each with its onboard estimator and
    (``config.cloud``) one cloud for all (cloud_planner_node.fleet_planner); the fleet's summary, with each
    vehicle's summary (as :func:`fly_direct` writes it) under ``vehicles``. ``progress(t, world)`` is called
    once per second of sim time; ``predict_round`` makes the cloud's predictions of each round
    (cloud_planner_node.fleet_planner)."""
    wall0 = time.perf_counter()
    world = World(fleet, params, seeds)
    vehicles = [Vehicle(flight, seed, params, config.link, config.estimator) for flight, seed in zip(world.flights, seeds)]
    first = fleet.scenarios[0]
    fleet_planner = None
    if config.cloud:
        roadmap = roadmap or Roadmap.build(first.city, RoadmapConfig(clearance=first.thresholds["min_clearance"]))
        assessor, planner_config = over_link(config.assessor, config.planner, config.link.latency)
        fleet_planner = assemble(fleet.names, [s.mission for s in fleet.scenarios], params, assessor, planner_config,
                                 roadmap, seeds, config.dynamic_bound, predict_round)
        for p, flight in zip(fleet_planner.planners, world.flights):
            p.activate(flight.plan, flight.plan_start, 0.0)
            if p.on_pad:  # the cloud checks the mission before take-off: the vehicle waits for its answer
                flight.await_clearance(CLEARANCE_TIMEOUT)
    winds = [forecast_wind(s, f) for s, f in zip(fleet.scenarios, world.flights)]
    cloud_work = WorkTimes()
    second = 0
    while not world.done:
        for vehicle in vehicles:
            if not vehicle.flight.done:
                vehicle.step()
        world.separate()
        if progress is not None and (t := max(v.flight.time for v in vehicles)) >= second + 1:
            second = int(t)
            progress(t, world)
        if fleet_planner is None:
            continue
        flying = [not v.flight.done for v in vehicles]
        if not any(flying):
            break
        now = max(v.flight.time for v in vehicles)
        for vehicle, planner, fly in zip(vehicles, fleet_planner.planners, flying):
            if fly:
                vehicle.receive(planner, now)
        active = [p.active_plan.plan_id if p.active_plan else -1 for p in fleet_planner.planners]
        with cloud_work.timed("assess"):
            decisions = fleet_planner.decide(now, lambda i, t: vehicles[i].belief(t), winds, flying)
        for fd in decisions:
            if (a := fd.decision.assessment) is not None:
                k = fd.vehicle
                vehicles[k].record(fd.decision, a, active[k], fleet_planner.planners[k], now)
    wall = time.perf_counter() - wall0
    judged: list[CloudPlanner | None] = [*fleet_planner.planners] if fleet_planner else [None] * len(vehicles)
    per_vehicle = {name: v.summary(config, p, wall, cloud_work) for name, v, p in zip(fleet.names, vehicles, judged)}
    return {"fleet": fleet.name, "scenario_file": fleet.source, "framework": "on" if config.cloud else "off",
            "vehicles": per_vehicle, **separation_summary(fleet.names, world.min_separation),
            "wall_time_s": round(wall, 3)}


def separation_summary(names: tuple[str, ...], min_separation: np.ndarray) -> dict:
    """The closest each pair of vehicles came (hull to hull) and which pairs collided."""
    pairs = [(names[i], names[j], float(min_separation[i, j])) for i in range(len(names))
             for j in range(i + 1, len(names))]
    return {"pairs": [{"a": a, "b": b, "min_separation_m": round(d, 4)} for a, b, d in pairs],
            "vehicle_collisions": sum(d < 0.0 for _, _, d in pairs),
            "min_separation_m": round(min((d for _, _, d in pairs), default=float("inf")), 4)}
