"""cloud_planner_node: prediction and mission-failure assessment on the ROS 2 graph (thin).

Keeps the latest estimates (``estimate/odometry``, ``estimate/battery``, ``estimate/health``), the wind
forecast and the active plan, and runs the decision loop of cloud_planner_node.planner on /clock: every
``period`` seconds of sim time and as soon as the plan, the motor faults or the wind change, with the
newest estimates stamped at or before the due time, ``input_delay`` later (with the node a lock-step
peer, the outcome depends on the scenario and the seed only). Each assessment is published on ``risk``
(uav_msgs/RiskAssessment with the per-step profile). ``replan`` false (run_mission.py --no-replan)
assesses without ever acting.

A replan (DE against the collision, the roadmap to a landing spot against the battery; roadmap cached
on disk) goes out signed on ``plan``, stamped with the current sim time (the vehicle takes it over
``plan_delay`` later, its lock-step window), with a RiskAssessment of the new plan (its compute_time is
the replanning time); the next assessment waits until the vehicle reports the plan active.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Path
from rclpy.node import Node
from std_msgs.msg import Header
from visualization_msgs.msg import MarkerArray
from uav_msgs.msg import (BatteryEstimate, Clearance, HealthEstimate, MissionPlan, MissionStatus, RiskAssessment,
                          SealedOdometry, SyncAck, SyncTick, WindForecast)

from uav_interfaces import viz
from uav_interfaces.contract import (ACTIVE_PLAN, CLEARANCE, CLOUD_NODE, SYNC_TICK, DIAGNOSTICS, DIAGNOSTICS_RATE, ESTIMATE_BATTERY,
                                     ESTIMATE_HEALTH, ESTIMATE_SEALED_ODOMETRY, PLAN, RISK, STATUS, SYNC_ACK, VIZ_PREDICTED_PATH,
                                     VIZ_PREDICTION_BAND, WIND, Topic, qualified, vehicle_id, vehicle_places)
from uav_interfaces.lockstep import AckSchedule
from uav_interfaces.odometry import state_from_odometry
from uav_interfaces.plan_auth import announced_by, load_key
from uav_interfaces.plan_codec import plan_from_msg, plan_to_msg
from uav_interfaces.seals import Sealer, SealCheck
from uav_interfaces.ros import (END_EVENTS, CountingPublisher, declare_config, diagnostics, published_counts, publisher,
                                qos, seconds, stamp, subscription, sync_ack, topic_qos)
from uav_interfaces.work import WorkTimes
from uav_model.mission import load_fleet_missions
from uav_model.parameters import parameter, plan_key_parameter, vehicle_params_parameter
from uav_model.airframe import DEFAULT_PARAMS, load_params

from .assessor import AssessorConfig
from .cloud import assemble
from .distributed import ClusterUnavailable, DaskPredictions
from .fleet_planner import predict_here
from .planner import CloudPlanner, Decision, PlannerConfig, StampedHistory
from .prediction import Belief, WindBelief
from .prm import DEFAULT_CACHE, Roadmap, RoadmapConfig
from .risk import Assessment



def belief_from_messages(odom: SealedOdometry, battery: BatteryEstimate, health: HealthEstimate) -> Belief:
    """The cloud's Belief from the estimator's messages (twist rotated from base_link to map)."""
    x, p = state_from_odometry(odom)
    return Belief(seconds(odom.header.stamp), x[:3], p[:3, :3], x[3:6], p[3:6, 3:6], x[6:9], p[6:9, 6:9],
                  battery.soc, battery.soc_variance, battery.diffusion_current, battery.diffusion_current_variance,
                  np.array(health.motor_resistance), np.array(health.motor_resistance_std),
                  np.array(health.motor_friction), np.array(health.motor_friction_std),
                  health.battery_capacity, health.battery_capacity_std, health.battery_r0, health.battery_r0_std,
                  battery.onboard_soc, np.array(health.motor_fault, dtype=bool), health.battery_r0_rate,
                  health.battery_r0_rate_std)


def _risk_message(t: float, plan_id: int, result: Assessment, compute_time: float) -> RiskAssessment:
    e = result.end
    if e is None:
        raise ValueError("an assessment without the predicted end of its samples (MissionAssessor.judge adds it)")
    return RiskAssessment(header=Header(stamp=stamp(t), frame_id="map"), plan_id=plan_id, samples=result.samples,
                          f_mfail=result.f_mfail, fc_max=result.fc_max, fc_max_time=result.fc_max_time,
                          fc_max_building=result.fc_max_building, frul_max=result.frul_max,
                          t_avail=float(min(result.t_avail, 1e9)), profile_time=result.times.tolist(),
                          profile_fc=result.fc.tolist(), profile_frul=result.frul.tolist(), decision=result.decision,
                          compute_time=compute_time, end_outcome=e.outcome.name, end_outcome_share=e.share,
                          end_failsafe_tier=e.tier, end_landing_spot=e.spot, end_landing_share=e.spot_share,
                          end_time=e.time, end_soc=e.soc)


def _keep(history: StampedHistory, msg) -> float:
    """Add ``msg`` to ``history`` by its header stamp; returns the stamp."""
    t = seconds(msg.header.stamp)
    history.add(t, msg)
    return t


@dataclass(frozen=True)
class CloudNodeConfig:
    """The cloud node's parameters beside its assessor's, planner's and roadmap's (config/cloud_planner.yaml)."""

    scenario: str = parameter("nominal", "the scenario or fleet, of which the cloud reads the missions only: a "
                                         "shipped name or a file")
    vehicle_params: str = vehicle_params_parameter()
    prm_cache: str = parameter("", "folder of built roadmaps; empty: ~/.cache/uav_risk/prm")
    plan_key_file: str = plan_key_parameter()
    ack_period: float = parameter(0.1, "sim time between lock-step acknowledgements (at once after an "
                                       "assessment); well inside the vehicle's window of the cloud", "s",
                                  low=0.001, high=10.0)
    dynamic_bound: bool = parameter(False, "a fleet: dsafe between vehicles grows with their closing speed, the "
                                           "gusts and the reaction time (cloud_planner_node/traffic.SafetyBound)")
    prediction_scheduler: str = parameter("", "a fleet: the Dask scheduler (tcp://HOST:8786) whose workers predict "
                                              "each round's flights (cloud_planner_node/distributed.py); empty: "
                                              "this process")


PARAMETER_GROUPS = (("", CloudNodeConfig), ("", AssessorConfig), ("", PlannerConfig), ("prm_", RoadmapConfig))


class CloudPlannerNode(Node):
    """One cloud for one vehicle or a fleet (cloud_planner_node.fleet_planner).

    A single-vehicle scenario's vehicle is the one of the node's namespace (``/uav1``); a fleet file's
    vehicles are in theirs under the node's (``/uav1`` ... ``/uavN`` for a node in ``/``), each with its
    own key, its own decision loop and its own topics, all assessed in the rounds of one fleet planner.
    Vehicle k's planner seed is ``seed`` + k.
    """

    def __init__(self, **kwargs):
        super().__init__(CLOUD_NODE, **kwargs)
        p = declare_config(self, CloudNodeConfig)
        names, missions = load_fleet_missions(p.scenario)
        if len(names) > 1 and p.plan_key_file:
            raise ValueError(f"plan_key_file {p.plan_key_file!r}: a fleet's vehicles each keep their own key "
                             f"(uav_interfaces/plan_auth.key_path); leave it empty")
        self.mission = missions[0]
        params = load_params(p.vehicle_params or DEFAULT_PARAMS)
        assessor_config, planner_config = declare_config(self, AssessorConfig), declare_config(self, PlannerConfig)
        roadmap_config = dataclasses.replace(declare_config(self, RoadmapConfig, "prm_"),
                                             clearance=self.mission.thresholds["min_clearance"])
        roadmap = Roadmap.cached(self.mission.city, roadmap_config, p.prm_cache or DEFAULT_CACHE)
        own = self.get_namespace()
        places = [namespace for namespace, _ in vehicle_places(own, names)]
        self.cluster = None
        if p.prediction_scheduler and len(names) > 1:
            try:
                self.cluster = DaskPredictions(p.prediction_scheduler)
            except ClusterUnavailable as exc:
                raise ValueError(f"parameter 'prediction_scheduler': {exc}") from None
        self.fleet = assemble(names, missions, params, assessor_config, planner_config, roadmap,
                              [planner_config.seed + k for k in range(len(names))], p.dynamic_bound,
                              self.cluster or predict_here)
        self.vehicles = [CloudVehicle(self, namespace, planner, p.plan_key_file, tag=len(names) > 1)
                         for namespace, planner in zip(places, self.fleet.planners)]
        self.clocked = False
        self._heard = False  # every vehicle's estimator discovered (_hears_estimators)
        self.work = WorkTimes()  # "assess": the decision loop's compute, replans included
        self.pub_diag = CountingPublisher(publisher(self, DiagnosticArray, DIAGNOSTICS.name, topic_qos(DIAGNOSTICS)))
        self._next_diagnostics = math.inf  # from the first /clock tick on
        self.pub_ack = publisher(self, SyncAck, SYNC_ACK.name, qos(SYNC_ACK.qos))
        self.acks = AckSchedule(p.ack_period)
        self._take_tick = self.vehicles[0].check.taking(SYNC_TICK.name, self._on_clock)
        subscription(self, SyncTick, SYNC_TICK.name, self._on_tick, topic_qos(SYNC_TICK, 1000))
        self.get_logger().info(f"scenario '{p.scenario}', vehicles {places}, {assessor_config.samples} samples, "
                               f"every {planner_config.period:g} s, "
                               f"replanning {'on' if planner_config.replan else 'off'}")

    def published(self) -> dict[str, int]:
        """Messages published per topic."""
        return published_counts([self.pub_diag, *(pub for v in self.vehicles for pub in v.publishers)])

    def destroy_node(self) -> None:
        if self.cluster is not None:
            self.cluster.close()
        super().destroy_node()

    # -- assessment ----------------------------------------------------------------------------------------
    def _on_tick(self, msg: SyncTick) -> None:
        """The clock's tick, sealed by the first vehicle's simulator, whose key seals the acknowledgements: its
        flight is known from the first tick (behind a link the active plan comes a latency later)."""
        lead = self.vehicles[0]
        if not lead.seal.nonce and lead.check.vouches(msg):
            lead.flight(bytes(msg.flight_nonce))
        self._take_tick(msg)

    def _hears_estimators(self) -> bool:
        """Whether every vehicle's estimates have a publisher: an acknowledgement before the estimator is
        discovered would let the clock run past estimates that cannot arrive yet (the lock-step waits instead,
        re-announcing its tick). Once true, it stays: a restarted estimator is caught up by the histories."""
        self._heard = self._heard or all(v.hears_estimator() for v in self.vehicles)
        return self._heard

    def _on_clock(self, msg: SyncTick) -> None:
        now = seconds(msg.clock)
        if not self.clocked:  # started (or restarted) mid-mission: the schedule begins now
            self.clocked = True
            for v in self.vehicles:
                v.planner.start_at(now)
            self._next_diagnostics = now + 1.0 / DIAGNOSTICS_RATE  # the first report a period in, as the vehicle's
        flying = [now <= v.end_time for v in self.vehicles]
        active = [v.planner.plan.plan_id if v.planner.plan is not None else -1 for v in self.vehicles]
        with self.work.timed("assess"):
            decisions = self.fleet.decide(now, lambda i, t: self.vehicles[i].belief(t),
                                          [v.wind for v in self.vehicles], flying)
        for fd in decisions:
            self.vehicles[fd.vehicle].decided(fd.decision, active[fd.vehicle], now)
        if now >= self._next_diagnostics:  # on the clock alone: the same reports in every run
            self._next_diagnostics = now + 1.0 / DIAGNOSTICS_RATE
            for v in self.vehicles:
                self.pub_diag.publish(v.diagnostics(now))
        if self._hears_estimators() and self.acks.due(now, bool(decisions)):
            self.pub_ack.publish(self.vehicles[0].seal(SYNC_ACK.name, sync_ack(self, now, now)))  # a fleet: the first's key


class CloudVehicle:
    """One vehicle as the cloud knows it: its estimates by stamp, its forecast, its active plan and flight
    nonce (from its signed mission/active_plan), its planner, and its topics (risk, plan, the pictures)."""

    def __init__(self, node: CloudPlannerNode, namespace: str, planner: CloudPlanner, key_file: str, tag: bool):
        self.node, self.namespace, self.planner = node, namespace, planner
        self.vehicle_id = vehicle_id(namespace)
        self.tag = f"{self.vehicle_id}: " if tag else ""  # a fleet's log lines name the vehicle
        self.plan_key = load_key(self.vehicle_id, key_file or None)
        # the plans, the clearance and the assessments it sends, sealed to the flight nonce of the vehicle's signed
        # active plan; and what it takes from the vehicle's side, only as sealed so (uav_interfaces.seals)
        self.seal = Sealer(self.plan_key, self.vehicle_id)
        self.check = SealCheck(self.plan_key, self.vehicle_id, lambda text: self.log(text, "warning"))
        self.forged_active_plans = 0
        self.odometry, self.battery, self.health = StampedHistory(), StampedHistory(), StampedHistory()
        self.wind: WindBelief | None = None
        self.end_time = math.inf  # of the flight: no tick after it is assessed

        def pub(kind, topic: Topic) -> CountingPublisher:
            return CountingPublisher(publisher(node, kind, qualified(namespace, topic.name), topic_qos(topic)))

        self.pub_risk, self.pub_plan = pub(RiskAssessment, RISK), pub(MissionPlan, PLAN)
        self.pub_path, self.pub_band = pub(Path, VIZ_PREDICTED_PATH), pub(MarkerArray, VIZ_PREDICTION_BAND)
        self.pub_clearance = pub(Clearance, CLEARANCE)
        self.publishers = [self.pub_risk, self.pub_plan, self.pub_path, self.pub_band, self.pub_clearance]

        def sub(kind, topic: Topic, callback, depth: int | None = None) -> None:
            subscription(node, kind, qualified(namespace, topic.name), callback, topic_qos(topic, depth))

        def sealed(kind, topic: Topic, callback, depth: int | None = None) -> None:
            sub(kind, topic, self.check.taking(topic.name, callback), depth)

        self.estimates = [qualified(namespace, t.name) for t in (ESTIMATE_SEALED_ODOMETRY, ESTIMATE_BATTERY,
                                                                   ESTIMATE_HEALTH)]
        sealed(SealedOdometry, ESTIMATE_SEALED_ODOMETRY, lambda m: _keep(self.odometry, m), 1000)
        sealed(BatteryEstimate, ESTIMATE_BATTERY, lambda m: _keep(self.battery, m), 1000)
        sealed(HealthEstimate, ESTIMATE_HEALTH, self._on_health, 100)
        sealed(MissionStatus, STATUS, self._on_status)
        sub(WindForecast, WIND, self._on_wind)
        sub(MissionPlan, ACTIVE_PLAN, self._on_plan, 100)

    def hears_estimator(self) -> bool:
        """Whether each of the estimates the cloud decides on has a publisher on the graph."""
        return all(self.node.count_publishers(topic) > 0 for topic in self.estimates)

    def log(self, text: str, level: str = "info") -> None:
        logger = self.node.get_logger()
        if level == "error":  # rclpy: one severity per call site
            logger.error(self.tag + text)
        elif level == "warning":
            logger.warning(self.tag + text)
        else:
            logger.info(self.tag + text)

    # -- inputs ------------------------------------------------------------------------------------------
    def _on_health(self, msg: HealthEstimate) -> None:
        t = _keep(self.health, msg)
        if self.planner.health_reported(t, msg.motor_fault):
            self.log(f"assessment at t={t:.2f} s: motor fault reported")

    def _on_wind(self, msg: WindForecast) -> None:
        wind = WindBelief(np.array([msg.nominal.x, msg.nominal.y, msg.nominal.z]), msg.w20, msg.reference_airspeed)
        if self.wind is not None and (not np.allclose(wind.nominal, self.wind.nominal) or wind.w20 != self.wind.w20):
            t = seconds(msg.header.stamp)
            if self.planner.due_now(t):
                self.log(f"assessment at t={t:.2f} s: wind forecast changed")
        self.wind = wind

    def _on_plan(self, msg: MissionPlan) -> None:
        """The vehicle's active plan, signed with its key: the plan to assess and the flight nonce to sign with."""
        if not announced_by(msg, self.plan_key, self.vehicle_id):
            self.forged_active_plans += 1
            if self.forged_active_plans % 100 == 1:
                self.log(f"mission/active_plan {msg.plan_id} ignored: not signed by vehicle {self.vehicle_id} "
                         f"({self.forged_active_plans} so far)", "warning")
            return
        self.flight(bytes(msg.flight_nonce))
        t = seconds(msg.header.stamp)
        if self.planner.activate(plan_from_msg(msg), seconds(msg.start_time), t):
            self.log(f"assessment at t={t:.2f} s: plan {msg.plan_id} active")

    def flight(self, nonce: bytes) -> None:
        """The vehicle's flight: what the cloud seals with, and takes only if sealed with."""
        self.seal.nonce = nonce
        self.check.know(nonce)

    def _on_status(self, msg: MissionStatus) -> None:
        if msg.event in END_EVENTS:
            self.end_time = min(self.end_time, seconds(msg.header.stamp))
        if msg.event == MissionStatus.PLAN_REJECTED and self.planner.rejected(msg.plan_id):
            self.log(f"plan {msg.plan_id} rejected by the vehicle: {msg.detail}", "error")

    def belief(self, due: float) -> Belief | None:
        """The belief from the newest estimates stamped at or before ``due``; None until the estimates, the
        forecast and the active plan are all in."""
        odom, battery, health = self.odometry.at(due), self.battery.at(due), self.health.at(due)
        if odom is None or battery is None or health is None or self.wind is None or self.planner.plan is None:
            return None
        return belief_from_messages(odom, battery, health)

    # -- outputs -----------------------------------------------------------------------------------------
    def decided(self, d: Decision, plan_id: int, now: float) -> None:
        """Publish the decision on the active plan ``plan_id``, and send its replan."""
        if d.error:
            self.log(f"assessment at t={d.belief_time:.2f} s failed ({self.planner.failures} so far): {d.error}",
                     "error")
            return
        if d.assessment is None:
            if self.planner.stale % 10 == 1:
                self.log(d.note, "warning")
            return
        r = d.assessment
        self._publish_assessment(d.belief_time, plan_id, r, d.seconds)
        if (c := d.clearance) is not None:
            self.pub_clearance.publish(self.seal(CLEARANCE.name, Clearance(
                header=Header(stamp=stamp(now), frame_id="map"), plan_id=plan_id, cleared=c.cleared,
                f_mfail=c.f_mfail, reason=c.reason)))
            self.log(f"on the pad: {'cleared' if c.cleared else 'held, ' + c.reason}", "info" if c.cleared else "warning")
        text = (f"t={d.belief_time:.2f} s plan {plan_id}: f_mfail {r.f_mfail:.3f} (F_c {r.fc_max:.3f} "
                f"at {r.fc_max_time:.1f} s, F_rul {r.frul_max:.3f}), T_avail {r.t_avail:.1f} s, {d.seconds:.2f} s")
        if not r.decision:
            self.log(text)
            return
        self.log(text + (" -> replan" if self.planner.config.replan else " (replanning off)"), "warning")
        if d.note:
            self.log(d.note, "error")
        if d.replanned is not None:
            self.log(d.replanned.summary, "warning")
            self._send(d.replanned.plan, now, d.belief_time, d.replanned.assessment, d.replanned.seconds)

    def _send(self, plan, now: float, t_belief: float, assessment: Assessment, seconds_taken: float) -> None:
        msg = plan_to_msg(plan, now, now + self.planner.config.plan_delay)  # start_time: the assumed take-over
        msg.issuer = self.node.get_fully_qualified_name()
        self.pub_plan.publish(self.seal(PLAN.name, msg))
        self._publish_assessment(t_belief, plan.plan_id, assessment, seconds_taken)

    def _publish_assessment(self, t: float, plan_id: int, result: Assessment, seconds_taken: float) -> None:
        """The assessment on ``risk``, and its predicted mean path and 95 % band for the viewers."""
        self.pub_risk.publish(self.seal(RISK.name, _risk_message(t, plan_id, result, seconds_taken)))
        flying = np.isfinite(result.path_mean[:, 0])
        self.pub_path.publish(viz.path(t, result.path_mean[flying], result.times[flying]))
        self.pub_band.publish(viz.band_markers(t, result.path_mean[flying], result.path_band[flying]))

    def diagnostics(self, t: float) -> DiagnosticArray:
        """Assessments published, plans sent, and what was not assessed or was refused (1 Hz of sim time)."""
        p = self.planner
        values = {"assessments": self.pub_risk.count, "plans_sent": self.pub_plan.count, "failures": p.failures,
                  "stale_estimates": p.stale, "unflyable_replans": p.unflyable,
                  "forged_active_plans": self.forged_active_plans, **self.check.counts()}
        name = self.node.get_fully_qualified_name()
        return diagnostics(t, name if not self.tag else f"{name}: {self.vehicle_id}", self.vehicle_id,
                           f"{self.pub_risk.count} assessments, {self.pub_plan.count} plans sent",
                           values, warn=bool(p.failures or p.unflyable or self.forged_active_plans or self.check.refused))
