"""estimator_node: the onboard filters on the ROS 2 graph (thin: conversion, buffering, publication).

Subscribes to the vehicle's sensor topics, publishes ``estimate/odometry`` (50 Hz, pose and twist with
covariance; odom -> base_link on /tf with each, under the identity map -> odom on /tf_static: REP-105),
``estimate/battery`` (at the battery sensor's 10 Hz), ``estimate/health`` (1 Hz and at once when a motor
fault is raised) and ``/diagnostics`` (1 Hz: accepted and rejected readings per stream and reason). Readings are buffered and processed in stamp order ``processing_delay`` behind the latest
/clock, so the filters see the same sequence whatever order DDS delivered the topics in. That needs the
clock to tick as often as the fastest sensor (the simulator's 100 Hz, the IMU's rate): rclpy's executor
takes one message per subscription per wait, so with a slower clock the IMU's queue falls ever further
behind it and its readings arrive after the tick that should have covered them (measured: at a 50 Hz
clock the estimates came out different from one run to the next). The node acks
that time on ``sync/ack`` as a lock-step peer, once the IMU has a publisher (a restarted node loses no
step to discovery). The health record is loaded at start-up and written when the vehicle lands or
crashes, and at shutdown. With ``checkpoint`` set, the whole estimator is saved every
``checkpoint_period`` of sim time, and a node that starts and finds that file resumes from it (a warm
start after a crash: estimator_node/checkpoint.py).
"""
from __future__ import annotations

import dataclasses
import heapq
import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistWithCovarianceStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import BatteryState, Imu, MagneticField, NavSatFix, NavSatStatus
from std_msgs.msg import Header
from tf2_msgs.msg import TFMessage
from uav_msgs.msg import (BatteryEstimate, EscTelemetry, HealthEstimate, MissionPlan, MissionStatus, SealedOdometry,
                          SyncAck, SyncTick)

from uav_interfaces.contract import (ACTIVE_PLAN, BASE_FRAME, BATTERY, DIAGNOSTICS, SYNC_TICK, DIAGNOSTICS_RATE, ESC,
                                     ESTIMATE_BATTERY, ESTIMATE_HEALTH, ESTIMATE_ODOMETRY, ESTIMATE_SEALED_ODOMETRY,
                                     ESTIMATOR_NODE, GPS_FIX, GPS_VEL, IMU, MAG,
                                     MAP_FRAME, ODOM_FRAME, STATUS, SYNC_ACK, TF, TF_STATIC, Topic, vehicle_frame,
                                     vehicle_id)
from uav_interfaces.odometry import POSE_STATES
from uav_interfaces.plan_auth import announced_by, load_key
from uav_interfaces.ros import (END_EVENTS, CountingPublisher, declare_config, diagnostics, identity_transform,
                                odometry_transform, published_counts, publisher, qos, quaternion_from_euler, seconds,
                                stamp, subscription, sync_ack, topic_qos)
from uav_interfaces.seals import Sealer, SealCheck
from uav_interfaces.work import WorkTimes
from uav_model.geo import geodetic_to_enu
from uav_model.parameters import parameter, plan_key_parameter, vehicle_params_parameter
from uav_model.airframe import DEFAULT_PARAMS, load_params
from uav_model.readings import BatteryReading, EscReading, GpsReading, ImuReading, MagReading, Reading
from uav_model.vehicle import rotation_matrix

from . import checkpoint
from .estimator import BatteryEstimateOut, Estimator, EstimatorConfig, HealthEstimateOut, NavigationEstimate, Output
from .health_record import HealthRecord
from .battery_change import BatteryChangeConfig
from .motor_health import MotorHealthConfig

# Same-stamp readings are processed IMU first (the prediction to t), then the corrections.
STREAM_ORDER = {ImuReading: 0, MagReading: 1, GpsReading: 2, BatteryReading: 3, EscReading: 4}


@dataclass(frozen=True)
class EstimatorNodeConfig:
    """The estimator node's parameters beside the filters' own (EstimatorConfig; config/estimator.yaml)."""

    vehicle_params: str = vehicle_params_parameter()
    health_record: str = parameter("", "the vehicle's health record, read at start and written back at the end "
                                       "(JSON); empty: a new vehicle, nothing written")
    map_origin: tuple[float, ...] = parameter((0.0, 0.0, 0.0), "latitude, longitude [deg] and altitude [m] of "
                                                              "the map origin (ENU 0, 0, 0)")
    map_bounds: tuple[float, ...] = parameter((0.0, 0.0, 0.0, 0.0), "x_min, x_max, y_min, y_max of the map [m]: a "
                                                                   "fix outside is refused; all 0: no bounds")
    processing_delay: float = parameter(0.02, "the filters' latency: an estimate is published this long after "
                                              "its stamp", "s", low=0.0, high=1.0)
    diagnostics_rate: float = parameter(DIAGNOSTICS_RATE, "rate of the diagnostics report", "Hz", low=0.01, high=100.0)
    checkpoint: str = parameter("", "file the estimator checkpoints to and warm-starts from (JSON); empty: none")
    checkpoint_period: float = parameter(0.1, "sim time between checkpoints", "s", low=0.001, high=3600.0)
    frame_prefix: str = parameter("", "prefix of this vehicle's frames but map (a fleet's vehicle: its name and "
                                      "a slash, 'uav2/')")
    plan_key_file: str = plan_key_parameter()


PARAMETER_GROUPS = (("", EstimatorNodeConfig), ("", EstimatorConfig), ("motor_health_", MotorHealthConfig),
                    ("battery_change_", BatteryChangeConfig))


class EstimatorNode(Node):
    def __init__(self, **kwargs):
        super().__init__(ESTIMATOR_NODE, **kwargs)
        p = declare_config(self, EstimatorNodeConfig)
        self.params = load_params(p.vehicle_params or DEFAULT_PARAMS)
        self.origin = tuple(float(v) for v in p.map_origin)
        bounds = tuple(float(v) for v in p.map_bounds)
        if len(self.origin) != 3 or len(bounds) != 4:
            raise ValueError(f"parameter 'map_origin' needs 3 values and 'map_bounds' 4, got {list(self.origin)} "
                             f"and {list(bounds)}")
        config = dataclasses.replace(declare_config(self, EstimatorConfig),
                                     map_bounds=bounds if bounds[1] > bounds[0] else None,
                                     motor_health=declare_config(self, MotorHealthConfig, "motor_health_"),
                                     battery_change=declare_config(self, BatteryChangeConfig, "battery_change_"))
        self.record_path = Path(p.health_record) if p.health_record else None
        record = (HealthRecord.load(self.record_path, self.params) if self.record_path
                  else HealthRecord.new_vehicle(self.params))
        self.estimator = Estimator(self.params, record, config)
        self.delay = p.processing_delay
        self.diagnostics_period = 1.0 / p.diagnostics_rate
        self.checkpoint_path = Path(p.checkpoint) if p.checkpoint else None
        self.vehicle_id = vehicle_id(self.get_namespace())
        # the estimates are sealed to the flight the vehicle announces (uav_interfaces.seals): until it is known,
        # nothing is estimated and the clock is not acknowledged
        key = load_key(self.vehicle_id, p.plan_key_file or None)
        self.seal = Sealer(key, self.vehicle_id)
        self.check = SealCheck(key, self.vehicle_id, self.get_logger().warning)  # the clock it steps on
        self.frame_prefix = p.frame_prefix
        self.checkpoint_period = p.checkpoint_period
        if self.checkpoint_period <= 0:
            raise ValueError(f"checkpoint_period must be > 0 s, got {self.checkpoint_period}")
        self._next_checkpoint = -np.inf
        self.warm_start: float | None = None  # sim time of the checkpoint this node resumed from
        self._finished = False
        self._buffer: list[tuple[float, int, int, Reading]] = []
        self._seq = itertools.count()
        self._gps_fix: NavSatFix | None = None
        self._gps_vel: TwistWithCovarianceStamped | None = None
        self._last_gyro = np.zeros(3)
        self._next_diagnostics = 0.0
        self._logged: dict[tuple[str, str], int] = {}
        self.processed_until = -np.inf
        self.work = WorkTimes()  # "estimate": the filters
        self.checkpoints_refused = 0  # a checkpoint found at start and not resumed from
        if self.checkpoint_path is not None and self.checkpoint_path.exists():
            try:
                self._resume(checkpoint.load(self.checkpoint_path, self.params, self.vehicle_id))
            except checkpoint.CheckpointError as exc:  # a cold start loses the warm state, not the flight
                self.checkpoints_refused += 1
                self.get_logger().error(f"{exc}: not resumed from, starting cold")

        def counting(msg_type, topic: Topic) -> CountingPublisher:
            return CountingPublisher(publisher(self, msg_type, topic.name, topic_qos(topic)))
        self.pub_odom = counting(Odometry, ESTIMATE_ODOMETRY)
        self.pub_sealed_odom = counting(SealedOdometry, ESTIMATE_SEALED_ODOMETRY)
        self.pub_battery = counting(BatteryEstimate, ESTIMATE_BATTERY)
        self.pub_health = counting(HealthEstimate, ESTIMATE_HEALTH)
        self.pub_diag = counting(DiagnosticArray, DIAGNOSTICS)
        self.pub_tf = counting(TFMessage, TF)
        self.pub_tf_static = counting(TFMessage, TF_STATIC)
        self.pub_tf_static.publish(TFMessage(transforms=[identity_transform(0.0, MAP_FRAME, self.frame(ODOM_FRAME))]))
        self.pub_ack = publisher(self, SyncAck, SYNC_ACK.name, qos(SYNC_ACK.qos))
        sensors = ((Imu, IMU, self._on_imu), (MagneticField, MAG, self._on_mag),
                   (NavSatFix, GPS_FIX, self._on_fix), (TwistWithCovarianceStamped, GPS_VEL, self._on_vel),
                   (BatteryState, BATTERY, self._on_battery), (EscTelemetry, ESC, self._on_esc))
        for kind, topic, callback in sensors:
            subscription(self, kind, topic.name, callback, topic_qos(topic, 1000))
        subscription(self, MissionStatus, STATUS.name, self._on_status, topic_qos(STATUS))
        subscription(self, MissionPlan, ACTIVE_PLAN.name, self._on_active_plan, topic_qos(ACTIVE_PLAN, 100))
        subscription(self, SyncTick, SYNC_TICK.name, self.check.taking(SYNC_TICK.name, self._on_clock),
                     topic_qos(SYNC_TICK, 1000))
        self._sensor_topics = [self.resolve_topic_name(topic.name) for _, topic, _ in sensors]
        self._sensors_found = False
        if self.warm_start is None:
            self.get_logger().info(f"health record {self.record_path or '(none: new vehicle)'}, "
                                   f"{record.missions} missions before this one")

    def frame(self, name: str) -> str:
        """This vehicle's frame ``name`` (contract.vehicle_frame)."""
        return vehicle_frame(self.frame_prefix, name)

    def _resume(self, saved: checkpoint.Checkpoint) -> None:
        """Warm start: continue from the estimator a crashed predecessor checkpointed."""
        self.estimator = saved.estimator
        self.processed_until = saved.time
        self._next_checkpoint = saved.time + self.checkpoint_period
        self._next_diagnostics = saved.time
        self.warm_start = saved.time
        self.get_logger().warning(f"warm start from the checkpoint at t={saved.time:.2f} s "
                                  f"({self.checkpoint_path}); readings since then are bridged as a gap")

    # -- message -> reading ----------------------------------------------------------------------------
    def _push(self, reading: Reading) -> None:
        heapq.heappush(self._buffer, (reading.t, STREAM_ORDER[type(reading)], next(self._seq), reading))

    def _on_imu(self, m: Imu) -> None:
        a, w = m.linear_acceleration, m.angular_velocity
        self._push(ImuReading(seconds(m.header.stamp), np.array([a.x, a.y, a.z]), np.array([w.x, w.y, w.z])))

    def _on_mag(self, m: MagneticField) -> None:
        b = m.magnetic_field
        self._push(MagReading(seconds(m.header.stamp), np.array([b.x, b.y, b.z])))

    def _on_fix(self, m: NavSatFix) -> None:
        if m.status.status < NavSatStatus.STATUS_FIX:
            self._reject("gps", "no fix")
            return
        self._gps_fix = m
        self._pair_gps()

    def _on_vel(self, m: TwistWithCovarianceStamped) -> None:
        self._gps_vel = m
        self._pair_gps()

    def _pair_gps(self) -> None:
        """A GPS reading is a fix and a velocity with the same stamp."""
        fix, vel = self._gps_fix, self._gps_vel
        if fix is None or vel is None or fix.header.stamp != vel.header.stamp:
            return
        position = geodetic_to_enu(np.array([fix.latitude, fix.longitude, fix.altitude]), self.origin)
        v = vel.twist.twist.linear
        self._push(GpsReading(seconds(fix.header.stamp), position, np.array([v.x, v.y, v.z])))
        self._gps_fix = self._gps_vel = None

    def _on_battery(self, m: BatteryState) -> None:
        # sensor_msgs/BatteryState: current is negative while discharging
        self._push(BatteryReading(seconds(m.header.stamp), float(m.voltage), -float(m.current), float(m.percentage)))

    def _on_esc(self, m: EscTelemetry) -> None:
        self._push(EscReading(seconds(m.header.stamp), np.array(m.voltage_command), np.array(m.current),
                              np.array(m.speed)))

    def _on_active_plan(self, m: MissionPlan) -> None:
        """The flight's nonce, from the vehicle's own signed announcement (the first: it is the flight's)."""
        if not self.seal.nonce and announced_by(m, self.seal.key, self.vehicle_id):
            self.seal.nonce = bytes(m.flight_nonce)
            self.check.know(self.seal.nonce)

    def _on_status(self, m: MissionStatus) -> None:
        if m.event in END_EVENTS:
            self.finish()

    # -- processing --------------------------------------------------------------------------------------
    def _on_clock(self, m: SyncTick) -> None:
        until = seconds(m.clock) - self.delay
        self.process_until(until)
        # acknowledged only once every sensor is discovered (and then for good): the clock must not run past
        # readings that cannot arrive yet (a sensor matched a tick later loses what it sent before)
        self._sensors_found = self._sensors_found or all(self.count_publishers(t) > 0 for t in self._sensor_topics)
        if self._sensors_found:
            self.pub_ack.publish(self.seal(SYNC_ACK.name, sync_ack(self, max(until, 0.0), seconds(m.clock))))

    def process_until(self, until: float) -> None:
        """Run the filters over every buffered reading stamped up to ``until`` and publish the results."""
        while self._buffer and self._buffer[0][0] <= until + 1e-9:
            reading = heapq.heappop(self._buffer)[3]
            before = sum(self.estimator.rejected.values())
            with self.work.timed("estimate"):
                outputs = self.estimator.ingest(reading)
            for out in outputs:
                self._publish(out)
            if isinstance(reading, ImuReading) and np.all(np.isfinite(reading.gyro)):
                self._last_gyro = reading.gyro
            if sum(self.estimator.rejected.values()) > before:
                self._log_rejections()
        self.processed_until = max(self.processed_until, until)
        if until >= self._next_diagnostics:
            self._next_diagnostics = until + self.diagnostics_period
            self._publish_diagnostics(until)
        if self.checkpoint_path is not None and until >= self._next_checkpoint:
            self._next_checkpoint = until + self.checkpoint_period
            checkpoint.save(self.checkpoint_path, checkpoint.Checkpoint(self.processed_until, self.estimator),
                            self.vehicle_id)

    def _reject(self, stream: str, reason: str) -> None:
        self.estimator.rejected[(stream, reason)] += 1
        self._log_rejections()

    def _log_rejections(self) -> None:
        """Log the first rejection of each kind, then every hundredth."""
        for key, count in self.estimator.rejected.items():
            if count != self._logged.get(key, 0) and (key not in self._logged or count % 100 == 0):
                self.get_logger().warning(f"rejected {key[0]} reading: {key[1]} ({count} so far)")
            self._logged[key] = count

    # -- publication -------------------------------------------------------------------------------------
    def _publish(self, out: Output) -> None:
        if isinstance(out, NavigationEstimate):
            odometry = self._odometry(out)
            self.pub_odom.publish(odometry)
            self.pub_sealed_odom.publish(self.seal(ESTIMATE_SEALED_ODOMETRY.name, SealedOdometry(
                header=odometry.header, child_frame_id=odometry.child_frame_id, pose=odometry.pose,
                twist=odometry.twist)))
            self.pub_tf.publish(TFMessage(transforms=[odometry_transform(odometry, self.frame(ODOM_FRAME))]))
        elif isinstance(out, BatteryEstimateOut):
            self.pub_battery.publish(self.seal(ESTIMATE_BATTERY.name, BatteryEstimate(
                header=Header(stamp=stamp(out.t), frame_id=self.frame(BASE_FRAME)), soc=out.soc, soc_variance=out.soc_variance,
                diffusion_current=out.diffusion_current, diffusion_current_variance=out.diffusion_current_variance,
                voltage=out.voltage, current=out.current, onboard_soc=out.onboard_soc)))
        elif isinstance(out, HealthEstimateOut):
            self.pub_health.publish(self.seal(ESTIMATE_HEALTH.name, HealthEstimate(
                header=Header(stamp=stamp(out.t), frame_id=self.frame(BASE_FRAME)),
                motor_resistance=out.motor_resistance.tolist(), motor_resistance_std=out.motor_resistance_std.tolist(),
                motor_friction=out.motor_friction.tolist(), motor_friction_std=out.motor_friction_std.tolist(),
                motor_fault=[bool(f) for f in out.motor_fault], battery_capacity=out.capacity,
                battery_capacity_std=out.capacity_std, battery_r0=out.r0, battery_r0_std=out.r0_std,
                battery_r0_rate=out.r0_rate, battery_r0_rate_std=out.r0_rate_std)))
            if out.motor_fault.any():
                self.get_logger().warning(f"motor fault: motors {[int(i) + 1 for i in np.flatnonzero(out.motor_fault)]}"
                                          f", R_eq {np.round(out.motor_resistance, 3).tolist()} ohm", once=True)
            battery = self.estimator.battery
            if battery is not None and battery.record_set_aside is not None:
                self.get_logger().warning(f"the pack contradicts the health record's capacity by "
                                          f"{battery.record_set_aside:+.1f} sds: the record is set aside, and the "
                                          f"capacity ({out.capacity:.0f} +- {out.capacity_std:.0f} A s) is this "
                                          "flight's", once=True)

    def _odometry(self, out: NavigationEstimate) -> Odometry:
        """Pose in map with the covariance of (x, y, z, roll, pitch, yaw); twist in base_link (REP-105)."""
        x, p = out.x, out.P
        msg = Odometry(header=Header(stamp=stamp(out.t), frame_id=MAP_FRAME), child_frame_id=self.frame(BASE_FRAME))
        pose = msg.pose.pose
        pose.position.x, pose.position.y, pose.position.z = map(float, x[:3])
        q = pose.orientation
        q.x, q.y, q.z, q.w = map(float, quaternion_from_euler(*x[6:9]))
        msg.pose.covariance = p[np.ix_(POSE_STATES, POSE_STATES)].ravel().tolist()
        rot = rotation_matrix(x[None, 6:9])[0]
        v_body = rot.T @ x[3:6]
        msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z = map(float, v_body)
        w = self._last_gyro
        msg.twist.twist.angular.x, msg.twist.twist.angular.y, msg.twist.twist.angular.z = map(float, w)
        cov = np.zeros((6, 6))
        cov[:3, :3] = rot.T @ p[3:6, 3:6] @ rot
        cov[3:, 3:] = np.eye(3) * self.params.sensors.gyro_noise**2
        msg.twist.covariance = cov.ravel().tolist()
        return msg

    def _publish_diagnostics(self, t: float) -> None:
        e = self.estimator
        values = {f"accepted/{k}": v for k, v in sorted(e.accepted.items())}
        values |= {f"rejected/{s}/{r}": v for (s, r), v in sorted(e.rejected.items())}
        values["imu_gaps"] = e.gaps
        values["checkpoints_refused"] = self.checkpoints_refused
        rejected = sum(e.rejected.values())
        self.pub_diag.publish(diagnostics(t, self.get_fully_qualified_name(), self.vehicle_id,
                                          f"{rejected} readings rejected", values, warn=rejected > 0))

    # -- end ---------------------------------------------------------------------------------------------
    def published(self) -> dict[str, int]:
        """Messages published per topic."""
        return published_counts([self.pub_odom, self.pub_sealed_odom, self.pub_battery, self.pub_health, self.pub_diag, self.pub_tf,
                                 self.pub_tf_static])

    def finish(self) -> None:
        """Fold the mission into the health record and save it (once)."""
        if self._finished:
            return
        self._finished = True
        record = self.estimator.finish()
        if self.record_path is not None:
            record.save(self.record_path)
            self.get_logger().info(f"health record {self.record_path} updated: mission {record.missions}")

    def destroy_node(self) -> None:
        self.finish()
        super().destroy_node()
