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
from nav_msgs.msg import Odometry, Path
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Header
from visualization_msgs.msg import MarkerArray
from uav_msgs.msg import (BatteryEstimate, HealthEstimate, MissionPlan, MissionStatus, RiskAssessment, SyncAck,
                          WindForecast)

from uav_interfaces import viz
from uav_interfaces.contract import CLOCK, DIAGNOSTICS_RATE, SYNC_ACK, TOPICS, vehicle_id
from uav_interfaces.lockstep import AckSchedule
from uav_interfaces.odometry import state_from_odometry
from uav_interfaces.plan_auth import announced_by, load_key, sign
from uav_interfaces.plan_codec import plan_from_msg, plan_to_msg
from uav_interfaces.ros import (END_EVENTS, CountingPublisher, declare_config, diagnostics, published_counts, publisher,
                                qos, seconds, stamp, subscription, sync_ack, topic_qos)
from uav_interfaces.work import WorkTimes
from uav_model.mission import load_mission
from uav_model.parameters import parameter, plan_key_parameter, vehicle_params_parameter
from uav_model.params import DEFAULT_PARAMS, load_params

from .assessor import AssessorConfig, MissionAssessor
from .planner import CloudPlanner, PlannerConfig, StampedHistory
from .prediction import Belief, WindBelief
from .prm import DEFAULT_CACHE, Roadmap, RoadmapConfig
from .risk import Assessment



def belief_from_messages(odom: Odometry, battery: BatteryEstimate, health: HealthEstimate) -> Belief:
    """The cloud's Belief from the estimator's messages (twist rotated from base_link to map)."""
    x, p = state_from_odometry(odom)
    return Belief(seconds(odom.header.stamp), x[:3], p[:3, :3], x[3:6], p[3:6, 3:6], x[6:9], p[6:9, 6:9],
                  battery.soc, battery.soc_variance, battery.diffusion_current, battery.diffusion_current_variance,
                  np.array(health.motor_resistance), np.array(health.motor_resistance_std),
                  np.array(health.motor_friction), np.array(health.motor_friction_std),
                  health.battery_capacity, health.battery_capacity_std, health.battery_r0, health.battery_r0_std,
                  battery.onboard_soc)


def _risk_message(t: float, plan_id: int, result: Assessment, compute_time: float) -> RiskAssessment:
    e = result.end
    return RiskAssessment(header=Header(stamp=stamp(t), frame_id="map"), plan_id=plan_id, samples=result.samples,
                          f_mfail=result.f_mfail, fc_max=result.fc_max, fc_max_time=result.fc_max_time,
                          fc_max_building=result.fc_max_building, frul_max=result.frul_max,
                          t_avail=float(min(result.t_avail, 1e9)), profile_time=result.times.tolist(),
                          profile_fc=result.fc.tolist(), profile_frul=result.frul.tolist(), decision=result.decision,
                          compute_time=compute_time, end_outcome=e.outcome.name, end_outcome_share=e.share,
                          end_failsafe_tier=e.tier, end_landing_spot=e.spot, end_landing_share=e.spot_share,
                          end_time=e.time)


def _keep(history: StampedHistory, msg) -> float:
    """Add ``msg`` to ``history`` by its header stamp; returns the stamp."""
    t = seconds(msg.header.stamp)
    history.add(t, msg)
    return t


@dataclass(frozen=True)
class CloudNodeConfig:
    """The cloud node's parameters beside its assessor's, planner's and roadmap's (config/cloud_planner.yaml)."""

    scenario: str = parameter("nominal", "the scenario, of which the cloud reads the mission only: a shipped "
                                         "name or a file")
    vehicle_params: str = vehicle_params_parameter()
    prm_cache: str = parameter("", "folder of built roadmaps; empty: ~/.cache/uav_risk/prm")
    plan_key_file: str = plan_key_parameter()
    ack_period: float = parameter(0.1, "sim time between lock-step acknowledgements (at once after an "
                                       "assessment); well inside the vehicle's window of the cloud", "s",
                                  low=0.001, high=10.0)


PARAMETER_GROUPS = (("", CloudNodeConfig), ("", AssessorConfig), ("", PlannerConfig), ("prm_", RoadmapConfig))


class CloudPlannerNode(Node):
    def __init__(self, **kwargs):
        super().__init__("cloud_planner", **kwargs)
        p = declare_config(self, CloudNodeConfig)
        self.mission = load_mission(p.scenario)
        assessor = MissionAssessor(self.mission, load_params(p.vehicle_params or DEFAULT_PARAMS),
                                   declare_config(self, AssessorConfig))
        roadmap_config = dataclasses.replace(declare_config(self, RoadmapConfig, "prm_"),
                                             clearance=self.mission.thresholds["min_clearance"])
        roadmap = Roadmap.cached(self.mission.city, roadmap_config, p.prm_cache or DEFAULT_CACHE)
        self.planner = CloudPlanner(assessor, roadmap, declare_config(self, PlannerConfig))
        self.vehicle_id = vehicle_id(self.get_namespace())
        self.plan_key = load_key(self.vehicle_id, p.plan_key_file or None)
        self.flight_nonce: list[int] = []  # from the vehicle's signed active plan (uav_interfaces/plan_auth.py)
        self.forged_active_plans = 0
        self.odometry, self.battery, self.health = StampedHistory(), StampedHistory(), StampedHistory()
        self.wind: WindBelief | None = None
        self.end_time = math.inf  # of the flight: no tick after it is assessed
        self.clocked = False
        self.work = WorkTimes()  # "assess": the decision loop's compute, replans included
        self.pub_risk = CountingPublisher(publisher(self, RiskAssessment, "risk", topic_qos(TOPICS["risk"])))
        self.pub_plan = CountingPublisher(publisher(self, MissionPlan, "plan", topic_qos(TOPICS["plan"])))
        self.pub_path = CountingPublisher(publisher(self, Path, "viz/predicted_path",
                                                    topic_qos(TOPICS["viz/predicted_path"])))
        self.pub_band = CountingPublisher(publisher(self, MarkerArray, "viz/prediction_band",
                                                    topic_qos(TOPICS["viz/prediction_band"])))
        self.pub_diag = CountingPublisher(publisher(self, DiagnosticArray, "/diagnostics",
                                                    topic_qos(TOPICS["/diagnostics"])))
        self._next_diagnostics = math.inf  # from the first /clock tick on
        self.pub_ack = publisher(self, SyncAck, SYNC_ACK.name, qos(SYNC_ACK.qos))
        self.acks = AckSchedule(p.ack_period)
        subscription(self, Odometry, "estimate/odometry", lambda m: _keep(self.odometry, m),
                     topic_qos(TOPICS["estimate/odometry"], 1000))
        subscription(self, BatteryEstimate, "estimate/battery", lambda m: _keep(self.battery, m),
                     topic_qos(TOPICS["estimate/battery"], 1000))
        subscription(self, HealthEstimate, "estimate/health", self._on_health,
                     topic_qos(TOPICS["estimate/health"], 100))
        subscription(self, WindForecast, "weather/wind", self._on_wind, topic_qos(TOPICS["weather/wind"]))
        subscription(self, MissionPlan, "mission/active_plan", self._on_plan,
                     topic_qos(TOPICS["mission/active_plan"], 100))
        subscription(self, MissionStatus, "mission/status", self._on_status, topic_qos(TOPICS["mission/status"]))
        subscription(self, Clock, CLOCK.name, self._on_clock, topic_qos(CLOCK, 1000))
        self.get_logger().info(f"scenario '{self.mission.name}', {assessor.config.samples} samples, "
                               f"every {self.planner.config.period:g} s, "
                               f"replanning {'on' if self.planner.config.replan else 'off'}")

    def published(self) -> dict[str, int]:
        """Messages published per topic."""
        return published_counts([self.pub_risk, self.pub_plan, self.pub_path, self.pub_band, self.pub_diag])

    # -- inputs ------------------------------------------------------------------------------------------
    def _on_health(self, msg: HealthEstimate) -> None:
        t = _keep(self.health, msg)
        if self.planner.health_reported(t, msg.motor_fault):
            self.get_logger().info(f"assessment at t={t:.2f} s: motor fault reported")

    def _on_wind(self, msg: WindForecast) -> None:
        wind = WindBelief(np.array([msg.nominal.x, msg.nominal.y, msg.nominal.z]), msg.w20, msg.reference_airspeed)
        if self.wind is not None and (not np.allclose(wind.nominal, self.wind.nominal) or wind.w20 != self.wind.w20):
            self._due_now(seconds(msg.header.stamp), "wind forecast changed")
        self.wind = wind

    def _on_plan(self, msg: MissionPlan) -> None:
        """The vehicle's active plan, signed with its key: the plan to assess and the flight nonce to sign with."""
        if not announced_by(msg, self.plan_key, self.vehicle_id):
            self.forged_active_plans += 1
            if self.forged_active_plans % 100 == 1:
                self.get_logger().warning(f"mission/active_plan {msg.plan_id} ignored: not signed by vehicle "
                                          f"{self.vehicle_id} ({self.forged_active_plans} so far)")
            return
        self.flight_nonce = list(msg.flight_nonce)
        t = seconds(msg.header.stamp)
        if self.planner.activate(plan_from_msg(msg), seconds(msg.start_time), t):
            self.get_logger().info(f"assessment at t={t:.2f} s: plan {msg.plan_id} active")

    def _on_status(self, msg: MissionStatus) -> None:
        if msg.event in END_EVENTS:
            self.end_time = min(self.end_time, seconds(msg.header.stamp))
        if msg.event == MissionStatus.PLAN_REJECTED and self.planner.rejected(msg.plan_id):
            self.get_logger().error(f"plan {msg.plan_id} rejected by the vehicle: {msg.detail}")

    def _due_now(self, t: float, why: str) -> None:
        if self.planner.due_now(t):
            self.get_logger().info(f"assessment at t={t:.2f} s: {why}")

    # -- assessment ----------------------------------------------------------------------------------------
    def _on_clock(self, msg: Clock) -> None:
        now = seconds(msg.clock)
        if not self.clocked:  # started (or restarted) mid-mission: the schedule begins now
            self.clocked = True
            self.planner.start_at(now)
            self._next_diagnostics = now + 1.0 / DIAGNOSTICS_RATE  # the first report a period in, as the vehicle's
        assessed = False
        while now <= self.end_time and (due := self.planner.due(now)) is not None:
            self._assess(due, now)
            assessed = True
        if now >= self._next_diagnostics:  # on the clock alone: the same reports in every run
            self._next_diagnostics = now + 1.0 / DIAGNOSTICS_RATE
            self._publish_diagnostics(now)
        if self.acks.due(now, assessed):
            self.pub_ack.publish(sync_ack(self, now, now))

    def _publish_diagnostics(self, t: float) -> None:
        """Assessments published, plans sent, and what was not assessed or was refused (1 Hz of sim time)."""
        p = self.planner
        values = {"assessments": self.pub_risk.count, "plans_sent": self.pub_plan.count, "failures": p.failures,
                  "stale_estimates": p.stale, "forged_active_plans": self.forged_active_plans}
        self.pub_diag.publish(diagnostics(
            t, self.get_fully_qualified_name(), self.vehicle_id,
            f"{self.pub_risk.count} assessments, {self.pub_plan.count} plans sent",
            values, warn=bool(p.failures or self.forged_active_plans)))

    def _assess(self, due: float, now: float) -> None:
        odom, battery, health = self.odometry.at(due), self.battery.at(due), self.health.at(due)
        if odom is None or battery is None or health is None or self.wind is None or self.planner.plan is None:
            return
        belief = belief_from_messages(odom, battery, health)
        plan_id = self.planner.plan.plan_id
        with self.work.timed("assess"):
            d = self.planner.decide(belief, self.wind, now)
        if d.error:
            self.get_logger().error(f"assessment at t={belief.t:.2f} s failed ({self.planner.failures} so far): "
                                    f"{d.error}")
            return
        if d.assessment is None:
            if self.planner.stale % 10 == 1:
                self.get_logger().warning(d.note)
            return
        r = d.assessment
        self._publish_assessment(belief.t, plan_id, r, d.seconds)
        text = (f"t={belief.t:.2f} s plan {plan_id}: f_mfail {r.f_mfail:.3f} (F_c {r.fc_max:.3f} "
                f"at {r.fc_max_time:.1f} s, F_rul {r.frul_max:.3f}), T_avail {r.t_avail:.1f} s, {d.seconds:.2f} s")
        if not r.decision:
            self.get_logger().info(text)
            return
        self.get_logger().warning(text + (" -> replan" if self.planner.config.replan else " (replanning off)"))
        if d.note:
            self.get_logger().error(d.note)
        if d.replanned is not None:
            self.get_logger().warning(d.replanned.summary)
            self._send(d.replanned.plan, now, belief.t, d.replanned.assessment, d.replanned.seconds)

    def _send(self, plan, now: float, t_belief: float, assessment: Assessment, seconds_taken: float) -> None:
        msg = plan_to_msg(plan, now, now + self.planner.config.plan_delay)  # start_time: the assumed take-over
        msg.issuer, msg.vehicle_id, msg.flight_nonce = self.get_fully_qualified_name(), self.vehicle_id, self.flight_nonce
        self.pub_plan.publish(sign(msg, self.plan_key))
        self._publish_assessment(t_belief, plan.plan_id, assessment, seconds_taken)

    def _publish_assessment(self, t: float, plan_id: int, result: Assessment, seconds_taken: float) -> None:
        """The assessment on ``risk``, and its predicted mean path and 95 % band for the viewers."""
        self.pub_risk.publish(_risk_message(t, plan_id, result, seconds_taken))
        flying = np.isfinite(result.path_mean[:, 0])
        self.pub_path.publish(viz.path(t, result.path_mean[flying], result.times[flying]))
        self.pub_band.publish(viz.band_markers(t, result.path_mean[flying], result.path_band[flying]))
