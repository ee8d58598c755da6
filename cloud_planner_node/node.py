"""cloud_planner_node: prediction and mission-failure assessment on the ROS 2 graph (thin).

Keeps the latest estimates (``estimate/odometry``, ``estimate/battery``, ``estimate/health``), the wind
forecast and the active plan, and assesses the plan every ``period`` seconds of sim time and as soon as
the plan, the motor faults or the wind change; each assessment is published on ``risk``
(uav_msgs/RiskAssessment with the per-step profile). An assessment due at sim time D uses the newest
estimates stamped at or before D and runs once /clock has passed D + ``input_delay`` (so that they have
arrived whatever the transport did): with the node a lock-step peer, the outcome depends on the scenario
and the seed only. ``replan`` false (run_mission.py --no-replan) assesses without ever acting.

Above tau_fail the node replans: with the collision as the cause by Differential Evolution
(cloud_planner_node.collision_replan), with the battery by the probabilistic roadmap to the nearest
landing spot (cloud_planner_node.battery_replan, roadmap cached on disk); it publishes the new
MissionPlan on ``plan`` stamped with the current sim time (the vehicle takes it over ``plan_delay`` later, its lock-step window) and a
RiskAssessment of the new plan (its compute_time is the replanning time), and assesses again once the
vehicle reports the plan active.
"""
from __future__ import annotations

import bisect
import time as wallclock

import numpy as np
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Header
from uav_msgs.msg import (BatteryEstimate, HealthEstimate, MissionPlan, MissionStatus, RiskAssessment, SyncAck,
                          WindForecast)

from estimator_node.odometry import state_from_odometry
from uav_graph.contract import CLOCK, SYNC_ACK, TOPICS
from uav_graph.plan_auth import load_key, sign
from uav_graph.ros import qos, seconds, stamp, topic_qos
from uav_sim_node.node import plan_from_msg, plan_to_msg
from uav_sim_node.params import DEFAULT_PARAMS, load_params
from uav_sim_node.scenario import load_scenario

from .assessor import AssessorConfig, MissionAssessor
from .battery_replan import replan_battery
from .collision_replan import replan_collision
from .prm import DEFAULT_CACHE, Roadmap, RoadmapConfig
from .prediction import Belief, PlanReference, WindBelief
from .risk import REPLAN_BATTERY, REPLAN_COLLISION, Assessment

END_EVENTS = (MissionStatus.LANDED, MissionStatus.CRASHED, MissionStatus.COLLIDED, MissionStatus.TIMEOUT)
HISTORY = 400  # estimates kept per stream (8 s of odometry at 50 Hz)


def belief_from_messages(odom: Odometry, battery: BatteryEstimate, health: HealthEstimate) -> Belief:
    """The cloud's Belief from the estimator's messages (twist rotated from base_link to map)."""
    x, p = state_from_odometry(odom)
    return Belief(seconds(odom.header.stamp), x[:3], p[:3, :3], x[3:6], p[3:6, 3:6], x[6:9], p[6:9, 6:9],
                  battery.soc, battery.soc_variance, battery.diffusion_current, battery.diffusion_current_variance,
                  np.array(health.motor_resistance), np.array(health.motor_resistance_std),
                  np.array(health.motor_friction), np.array(health.motor_friction_std),
                  health.battery_capacity, health.battery_capacity_std, health.battery_r0, health.battery_r0_std)


def _risk_message(t: float, plan_id: int, result: Assessment, compute_time: float) -> RiskAssessment:
    return RiskAssessment(header=Header(stamp=stamp(t), frame_id="map"), plan_id=plan_id, samples=result.samples,
                          f_mfail=result.f_mfail, fc_max=result.fc_max, fc_max_time=result.fc_max_time,
                          fc_max_building=result.fc_max_building, frul_max=result.frul_max,
                          t_avail=float(min(result.t_avail, 1e9)), profile_time=result.times.tolist(),
                          profile_fc=result.fc.tolist(), profile_frul=result.frul.tolist(), decision=result.decision,
                          compute_time=compute_time)


class _Stream:
    """The last messages of one topic, searchable by stamp."""

    def __init__(self):
        self.stamps: list[float] = []
        self.messages: list = []

    def add(self, msg) -> None:
        t = seconds(msg.header.stamp)
        if self.stamps and t <= self.stamps[-1]:
            return
        self.stamps.append(t)
        self.messages.append(msg)
        if len(self.stamps) > HISTORY:
            del self.stamps[0], self.messages[0]

    def at(self, t: float):
        """The newest message stamped at or before ``t``, or None."""
        i = bisect.bisect_right(self.stamps, t + 1e-9)
        return self.messages[i - 1] if i else None


class CloudPlannerNode(Node):
    def __init__(self, **kwargs):
        super().__init__("cloud_planner", **kwargs)
        p = {name: self.declare_parameter(name, default).value for name, default in [
            ("scenario", "nominal"), ("vehicle_params", str(DEFAULT_PARAMS)), ("samples", 500), ("dt", 0.05),
            ("record_every", 0.2), ("period", 5.0), ("input_delay", 0.5), ("link_latency", 0.5),
            ("vertex_distance", False), ("seed", 0), ("replan", True), ("plan_delay", 0.05),
            ("deterministic_budget", True), ("prm_nodes", 1000), ("prm_neighbours", 10),
            ("prm_cache", str(DEFAULT_CACHE)), ("plan_key_file", "")]}
        self.scenario = load_scenario(p["scenario"])
        self.assessor = MissionAssessor(self.scenario, load_params(p["vehicle_params"]), AssessorConfig(
            int(p["samples"]), float(p["dt"]), float(p["record_every"]), float(p["link_latency"]),
            bool(p["vertex_distance"])))
        self.period, self.input_delay = float(p["period"]), float(p["input_delay"])
        self.seed, self.replan = int(p["seed"]), bool(p["replan"])
        self.plan_delay, self.deterministic_budget = float(p["plan_delay"]), bool(p["deterministic_budget"])
        self.pending_plan: int | None = None  # id of a plan sent and not yet reported active
        self.plan_key = load_key(p["plan_key_file"] or None)
        self.roadmap = Roadmap.cached(self.scenario.city, RoadmapConfig(
            int(p["prm_nodes"]), int(p["prm_neighbours"]), self.scenario.thresholds["min_clearance"]), p["prm_cache"])
        self.active_plan = None  # the active uav_sim_node.flight.Plan
        self.odometry, self.battery, self.health = _Stream(), _Stream(), _Stream()
        self.wind: WindBelief | None = None
        self.plan: PlanReference | None = None
        self.next_due = 0.0
        self.assessments = 0
        self.failures = 0
        self.finished = False
        self._faults: tuple[bool, ...] = ()
        self.pub_risk = self.create_publisher(RiskAssessment, "risk", topic_qos(TOPICS["risk"]))
        self.pub_plan = self.create_publisher(MissionPlan, "plan", topic_qos(TOPICS["plan"]))
        self.pub_ack = self.create_publisher(SyncAck, SYNC_ACK.name, qos(SYNC_ACK.qos))
        self.create_subscription(Odometry, "estimate/odometry", self.odometry.add,
                                 topic_qos(TOPICS["estimate/odometry"], 1000))
        self.create_subscription(BatteryEstimate, "estimate/battery", self.battery.add,
                                 topic_qos(TOPICS["estimate/battery"], 1000))
        self.create_subscription(HealthEstimate, "estimate/health", self._on_health,
                                 topic_qos(TOPICS["estimate/health"], 100))
        self.create_subscription(WindForecast, "weather/wind", self._on_wind, topic_qos(TOPICS["weather/wind"]))
        self.create_subscription(MissionPlan, "mission/active_plan", self._on_plan,
                                 topic_qos(TOPICS["mission/active_plan"]))
        self.create_subscription(MissionStatus, "mission/status", self._on_status, topic_qos(TOPICS["mission/status"]))
        self.create_subscription(Clock, CLOCK.name, self._on_clock, topic_qos(CLOCK, 1000))
        self.get_logger().info(f"scenario '{self.scenario.name}', {self.assessor.config.samples} samples, "
                               f"every {self.period:g} s, replanning {'on' if self.replan else 'off'}")

    # -- inputs ------------------------------------------------------------------------------------------
    def _on_health(self, msg: HealthEstimate) -> None:
        self.health.add(msg)
        faults = tuple(msg.motor_fault)
        if faults != self._faults and any(faults):
            self._due_now(seconds(msg.header.stamp), "motor fault reported")
        self._faults = faults

    def _on_wind(self, msg: WindForecast) -> None:
        wind = WindBelief(np.array([msg.nominal.x, msg.nominal.y, msg.nominal.z]), msg.w20, msg.reference_airspeed)
        if self.wind is not None and (not np.allclose(wind.nominal, self.wind.nominal) or wind.w20 != self.wind.w20):
            self._due_now(seconds(msg.header.stamp), "wind forecast changed")
        self.wind = wind

    def _on_plan(self, msg: MissionPlan) -> None:
        """A plan became active: rebuild its reference as the vehicle did (from the old one's speed)."""
        start = seconds(msg.start_time)
        v_start = 0.0
        if self.plan is not None:
            v_start = float(np.linalg.norm(self.plan.trajectory.sample(np.array([start - self.plan.t0]))[1][0]))
        self.active_plan = plan_from_msg(msg)
        self.plan = self.assessor.reference(self.active_plan, start, v_start)
        if self.pending_plan is not None and msg.plan_id >= self.pending_plan:
            self.pending_plan = None
        self._due_now(seconds(msg.header.stamp), f"plan {msg.plan_id} active")

    def _on_status(self, msg: MissionStatus) -> None:
        self.finished |= msg.event in END_EVENTS
        if msg.event == MissionStatus.PLAN_REJECTED and msg.plan_id == self.pending_plan:
            self.get_logger().error(f"plan {msg.plan_id} rejected by the vehicle: {msg.detail}")
            self.pending_plan = None

    def _due_now(self, t: float, why: str) -> None:
        if t < self.next_due:
            self.next_due = t
            self.get_logger().info(f"assessment at t={t:.2f} s: {why}")

    # -- assessment ----------------------------------------------------------------------------------------
    def _on_clock(self, msg: Clock) -> None:
        now = seconds(msg.clock)
        while not self.finished and now >= self.next_due + self.input_delay and self.pending_plan is None:
            due = self.next_due
            self.next_due = due + self.period
            self._assess(due, now)
        self.pub_ack.publish(SyncAck(node=self.get_fully_qualified_name(), stamp=stamp(now)))

    def _assess(self, due: float, now: float) -> None:
        odom, battery, health = self.odometry.at(due), self.battery.at(due), self.health.at(due)
        if odom is None or battery is None or health is None or self.wind is None or self.plan is None:
            return
        belief = belief_from_messages(odom, battery, health)
        try:
            result, _, seconds_taken = self.assessor.assess(belief, self.wind, self.plan, self.seed + self.assessments)
        except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:  # a bad belief must not stop the cloud
            self.failures += 1
            self.get_logger().error(f"assessment at t={belief.t:.2f} s failed ({self.failures} so far): {exc!r}")
            return
        self.assessments += 1
        self.pub_risk.publish(_risk_message(belief.t, self.plan.plan_id, result, seconds_taken))
        text = (f"t={belief.t:.2f} s plan {self.plan.plan_id}: f_mfail {result.f_mfail:.3f} (F_c {result.fc_max:.3f} "
                f"at {result.fc_max_time:.1f} s, F_rul {result.frul_max:.3f}), T_avail {result.t_avail:.1f} s, "
                f"{seconds_taken:.2f} s")
        if not result.decision:
            self.get_logger().info(text)
            return
        self.get_logger().warning(text + (" -> replan" if self.replan else " (replanning off)"))
        if self.replan and result.decision == REPLAN_COLLISION:
            self._replan_collision(belief, result, now)
        elif self.replan and result.decision == REPLAN_BATTERY:
            self._replan_battery(belief, result, now)

    def _replan_collision(self, belief: Belief, risky: Assessment, now: float) -> None:
        plan_id = self.plan.plan_id + 1
        replan = replan_collision(self.assessor, belief, self.wind, self.plan, self.active_plan, risky,
                                  now + self.plan_delay, plan_id, self.seed + 1000 * plan_id,
                                  deterministic=self.deterministic_budget)
        s, a = replan.search, replan.assessment
        self.get_logger().warning(
            f"DE replan {plan_id}: F_c^max {risky.fc_max:.3f} -> {a.fc_max:.3f} (search {s.value:.3f}), "
            f"{s.generations} generations, {s.seconds:.2f} s, {'reached' if s.reached_target else 'missed'} tau_safe")
        if a.f_mfail >= risky.f_mfail:
            self.get_logger().error(f"DE found nothing better than the active plan; keeping plan {self.plan.plan_id}")
            return
        self._send(replan.plan, now, belief.t, a, s.seconds)

    def _replan_battery(self, belief: Belief, risky: Assessment, now: float) -> None:
        plan_id = self.plan.plan_id + 1
        t0 = wallclock.perf_counter()
        replan = replan_battery(self.assessor, self.roadmap, belief, self.wind, self.plan, now + self.plan_delay,
                                plan_id, self.seed + 1000 * plan_id)
        seconds_taken = wallclock.perf_counter() - t0
        a = replan.assessment
        self.get_logger().warning(
            f"PRM replan {plan_id}: land at {replan.spot or 'the take-over point'} ({replan.length:.0f} m, "
            f"{replan.candidates} spots reachable{', fallback: ' + replan.fallback if replan.fallback else ''}), "
            f"F_c^max {a.fc_max:.3f}, F_rul to cut-off {a.frul_max:.3f}, {seconds_taken:.2f} s")
        self._send(replan.plan, now, belief.t, a, seconds_taken)

    def _send(self, plan, now: float, t_belief: float, assessment: Assessment, seconds_taken: float) -> None:
        msg = plan_to_msg(plan, now, now + self.plan_delay)  # start_time: the take-over the replan assumed
        msg.issuer = self.get_fully_qualified_name()
        self.pub_plan.publish(sign(msg, self.plan_key))
        self.pub_risk.publish(_risk_message(t_belief, plan.plan_id, assessment, seconds_taken))
        self.pending_plan = plan.plan_id
