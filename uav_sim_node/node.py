"""uav_sim_node: the vehicle (or a fleet's vehicles) and its sensors on the ROS 2 graph, and the graph's clock.

For each vehicle it publishes the contract's sensor, truth, wind-forecast and status topics, the true
pose as map -> base_link_truth on /tf and the sensors' frames under base_link on /tf_static; it flies the
plans the vehicle receives on ``plan``, on the onboard estimate it receives on ``estimate/odometry``
(``navigation_source`` "estimate", uav_sim_node.navigation_solution; "truth" flies on the true state).
A fleet's vehicles step together in one world (uav_sim_node.world). In lock-step mode
(``realtime_factor`` 0) sim time only advances as fast as the peers named in ``lockstep_peers``
acknowledge it; with ``realtime_factor`` > 0 it runs free at that multiple of wall time, once every peer
has acknowledged the first tick, and the peers' compute time becomes latency. From arming on, a lock-step
step also waits until the estimate each vehicle flies on (``control.navigation_delay`` old) has arrived.
"""
from __future__ import annotations

import time as wallclock
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from geometry_msgs.msg import TwistWithCovarianceStamped, Vector3
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import BatteryState, Imu, MagneticField, NavSatFix, NavSatStatus
from std_msgs.msg import Header, String
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray
from uav_msgs.msg import (Clearance, EscTelemetry, HealthEstimate, MissionOutcome, MissionPlan, MissionStatus,
                          SealedOdometry, SyncAck, SyncTick, TruthState, WindForecast)

from uav_interfaces import viz
from uav_interfaces.contract import (ACTIVE_PLAN, ANNOUNCE_RATE, BASE_FRAME, BATTERY, CLEARANCE, CLOCK, DIAGNOSTICS, SYNC_TICK,
                                     DIAGNOSTICS_RATE, ESC,
                                     ESTIMATE_HEALTH, ESTIMATE_SEALED_ODOMETRY, GPS_FIX, GPS_FRAME, GPS_VEL, IMU,
                                     IMU_FRAME, MAG, MAG_FRAME,
                                     MAP_FRAME, OUTCOME, PLAN, SCENARIO, SIM_NODE, SIM_PUBLISHED, STATUS, SYNC_ACK, TF,
                                     TF_STATIC, TRUTH_FRAME, TRUTH_ODOMETRY, TRUTH_STATE, VIZ_CITY, VIZ_FLOWN_PATH,
                                     VIZ_PLAN, WIND, qualified, vehicle_frame, vehicle_id, vehicle_places)
from uav_interfaces.lockstep import LockstepBarrier
from uav_interfaces.odometry import state_from_odometry
from uav_interfaces.plan_auth import authenticate, load_key, new_nonce, sign, stale, verify
from uav_interfaces.plan_codec import plan_from_msg, plan_to_msg
from uav_interfaces.seals import Sealer, SealCheck
from uav_interfaces.ros import (STATUS_CODES, CountingPublisher, declare_config, diagnostics, identity_transform,
                                message_class, odometry_transform, published_counts, publisher, qos,
                                quaternion_from_euler, seconds, stamp, subscription, topic_qos)
from uav_interfaces.work import WorkTimes
from uav_model.events import WARNINGS, EventKind
from uav_model.geo import enu_to_geodetic
from uav_model.parameters import parameter, plan_key_parameter, vehicle_params_parameter
from uav_model.airframe import DEFAULT_PARAMS, load_params
from uav_model.plan import Plan
from uav_model.readings import BatteryReading, EscReading, GpsReading, ImuReading, MagReading
from uav_model.route_rules import MAX_WAYPOINTS
from uav_model.fleet import load_fleet
from uav_model.vehicle import rotation_matrix

from .flight import Event, Flight
from .world import World, fleet_seeds
from .plan_intake import PlanIntake

CLOCK_RATE = 100.0      # /clock publication [Hz]: one tick per IMU reading (estimator_node/node.py)
TRUTH_RATE = 50.0       # truth/odometry [Hz]
TRUTH_STATE_RATE = 10.0
WIND_RATE = 1.0
FLOWN_PATH_RATE = 1.0   # viz/flown_path, which grows by a point at every publication [Hz]


@dataclass(frozen=True)
class SimNodeConfig:
    """The simulator node's parameters (config/uav_sim.yaml)."""

    scenario: str = parameter("nominal", "the scenario: a shipped name or a file")
    seed: int = parameter(-1, "seed of the world's noise; below 0: the scenario's own", low=-1, high=2**31 - 1)
    vehicle_params: str = vehicle_params_parameter()
    lockstep_peers: tuple[str, ...] = parameter((), "nodes whose sync acks hold the clock back (lock-step); "
                                                    "none: the clock runs free")
    lockstep_window: float = parameter(0.05, "sim time the clock may run ahead of a peer, and the latency of "
                                             "its outputs (a plan takes over this long after its stamp)", "s",
                                       low=0.001, high=10.0)
    lockstep_windows: tuple[float, ...] = parameter((), "each peer's own window, in the order of lockstep_peers; "
                                                        "empty: lockstep_window for every peer", "s")
    realtime_factor: float = parameter(0.0, "sim seconds per wall second; 0: as fast as the peers allow",
                                       low=0.0, high=1000.0)
    plan_key_file: str = plan_key_parameter()
    plan_max_age: float = parameter(10.0, "a plan stamped longer ago than this is stale and refused", "s",
                                    low=0.1, high=3600.0)
    navigation_source: str = parameter("estimate", "what the flight controller's position loops close on",
                                       choices=("estimate", "truth"))
    clearance_timeout: float = parameter(0.0, "wait on the pad, at most this long after arming, for the cloud's "
                                              "check before take-off (mission/clearance, or a safer plan); 0: no "
                                              "check, take off after arming", "s", low=0.0, high=600.0)
    plan_report_rate: float = parameter(10.0, "plan rejections reported one by one per second of sim time "
                                              "(burst: twice as many)", "1/s", low=0.0, high=1000.0)


PARAMETER_GROUPS = (("", SimNodeConfig),)


class UavSimNode(Node):
    """The world of one vehicle, or of a fleet (uav_sim_node.world), on the graph; the graph's clock.

    A single-vehicle scenario's vehicle lives in the node's own namespace (``/uav1``, with the contract's
    frames); a fleet file's vehicles each in theirs under the node's (``/uav1`` ... ``/uavN`` for a node
    in ``/``), with their frames prefixed by their name (``uav2/base_link``), and the node steps them all.
    """

    def __init__(self, **kwargs):
        super().__init__(SIM_NODE, **kwargs)
        cfg = declare_config(self, SimNodeConfig)
        fleet = load_fleet(cfg.scenario)
        self.params = load_params(cfg.vehicle_params or DEFAULT_PARAMS)
        self.world = World(fleet, self.params, fleet_seeds(fleet, None if cfg.seed < 0 else cfg.seed))
        if not fleet.single and cfg.plan_key_file:
            raise ValueError(f"plan_key_file {cfg.plan_key_file!r}: a fleet's vehicles each keep their own key "
                             f"(uav_interfaces/plan_auth.key_path); leave it empty")
        self.window = cfg.lockstep_window
        self.realtime_factor = cfg.realtime_factor
        self.barrier = LockstepBarrier(_peer_windows(cfg))
        self.flies_on_estimate = cfg.navigation_source == "estimate"
        self.work = WorkTimes()  # "step": the vehicles and their sensors; "barrier": waiting for the peers
        self.clock_time = self.world.time  # of the last /clock tick
        self._wall_start: float | None = None  # real time: the wall time of sim time 0
        own = self.get_namespace()
        scenario_text = Path(fleet.source).read_text()
        self.vehicles = [VehiclePort(self, flight, namespace, prefix, cfg, scenario_text)
                         for flight, (namespace, prefix) in zip(self.world.flights, vehicle_places(own, fleet.names))]
        self.clock_pub = publisher(self, Clock, CLOCK.name, topic_qos(CLOCK))
        self.pub_city = CountingPublisher(publisher(self, MarkerArray, VIZ_CITY.name, topic_qos(VIZ_CITY)))
        self.pub_tf_static = CountingPublisher(publisher(self, TFMessage, TF_STATIC.name, topic_qos(TF_STATIC)))
        # each peer acknowledges in its namespace, sealed with that vehicle's key (a node serving a fleet, in the
        # node's own: the first vehicle's)
        checks = {v.namespace: v.check for v in self.vehicles}
        seals = {v.namespace: v.seal for v in self.vehicles}
        self.tick_pubs = [(publisher(self, SyncTick, qualified(ns, SYNC_TICK.name), topic_qos(SYNC_TICK)),
                           seals.get(ns, self.vehicles[0].seal)) for ns in sorted({own, *seals})]
        for namespace in {own, *checks}:
            subscription(self, SyncAck, qualified(namespace, SYNC_ACK.name),
                         self._on_ack(checks.get(namespace, self.vehicles[0].check)), qos(SYNC_ACK.qos))
        first = fleet.scenarios[0]
        self.pub_city.publish(viz.city_markers(first.city, first.landing_spots))
        self.pub_tf_static.publish(TFMessage(transforms=[
            identity_transform(self.world.time, v.frame(BASE_FRAME), v.frame(frame))
            for v in self.vehicles for frame in (IMU_FRAME, MAG_FRAME, GPS_FRAME)]))
        self.get_logger().info(f"scenario '{fleet.name}', {len(fleet)} vehicle(s) "
                               f"{[v.namespace for v in self.vehicles]}, seeds {list(self.world.seeds)}, "
                               f"lock-step peers {self.barrier.windows}")

    @property
    def done(self) -> bool:
        return self.world.done

    def _on_ack(self, check: SealCheck):
        def take(msg: SyncAck) -> None:
            if check.admits(SYNC_ACK.name, msg, msg.node):
                self.barrier.ack(msg.node, seconds(msg.stamp), seconds(msg.clock))
        return take

    def take_over_at(self, issued: float, issuer: str, now: float) -> float:
        """When a plan stamped ``issued`` by ``issuer`` takes over: at once in real time, else after the
        issuer's lock-step window (a time the clock cannot have passed)."""
        if self.realtime_factor > 0:
            return now
        return max(issued + self.barrier.windows.get(issuer, self.window), now)

    # -- stepping ------------------------------------------------------------------------------------
    def ready(self) -> bool:
        """Whether the next step may run now (lock-step barrier, or the real-time schedule)."""
        flight = next(f for f in self.world.flights if not f.done)
        next_time = flight.time + flight.dt
        if self.realtime_factor > 0:
            if self._wall_start is None:  # the start gate: every peer has heard the clock (and found its topics)
                if not self.barrier.may_advance_to(next_time):
                    return False
                self._wall_start = wallclock.monotonic() - flight.time / self.realtime_factor
            return wallclock.monotonic() - self._wall_start >= next_time / self.realtime_factor
        armed = next_time >= self.params.trajectory.arming_delay
        needs_estimate = self.flies_on_estimate and armed and self.barrier.acked
        return self.barrier.may_advance_to(next_time) and not (needs_estimate and not all(
            f.navigation.current_for(next_time) for f in self.world.flights if not f.done))

    def advance(self) -> None:
        """Run one physics step of the world and publish what is due."""
        for v in self.vehicles:
            v.take_over_plans()
        flown = [f.plan for f in self.world.flights]
        stepping = [not f.done for f in self.world.flights]
        with self.work.timed("step"):
            events = self.world.step()
            readings = [f.readings() if go else [] for f, go in zip(self.world.flights, stepping)]
        lead = max(self.world.flights, key=lambda f: f.time)
        t = lead.time
        if lead.due(CLOCK_RATE):
            self.clock_time = t
            self.publish_clock()
        for v, go, was, found, raised in zip(self.vehicles, stepping, flown, readings, events):
            if go:
                v.publish_step(was, found, raised)

    def published(self) -> dict[str, int]:
        """Messages published per topic (/clock aside: its re-announcements are not recorded)."""
        return published_counts([self.pub_city, self.pub_tf_static, *(p for v in self.vehicles for p in v.pub.values())])

    def publish_clock(self) -> None:
        """Announce the clock tick on /clock and, sealed, on each namespace's sync/tick; again while waiting for
        peers, so that they can acknowledge it: the same time again, never a new one, so the ticks a peer sees
        do not depend on how long it took."""
        self.clock_pub.publish(Clock(clock=stamp(self.clock_time)))
        for pub, seal in self.tick_pubs:
            pub.publish(seal(SYNC_TICK.name, SyncTick(clock=stamp(self.clock_time))))

    def publish_outcome(self) -> None:
        """Announce how each flight ended on its truth/outcome (latched): the runner stops the graph on them."""
        for i, v in enumerate(self.vehicles):
            others = [w.vehicle_id for w in self.vehicles if w is not v]
            v.publish_outcome(others, self.world.separations(i).tolist())


class VehiclePort:
    """One vehicle of the simulator node: its topics in its namespace, its frames, its plan key and flight
    nonce, the plans it receives and the estimates it flies on."""

    def __init__(self, node: UavSimNode, flight: Flight, namespace: str, frame_prefix: str, cfg: SimNodeConfig,
                 scenario_text: str):
        self.node, self.flight, self.namespace, self.frame_prefix = node, flight, namespace, frame_prefix
        self.vehicle_id = vehicle_id(namespace)
        self.tag = f"{self.vehicle_id}: " if frame_prefix else ""  # a fleet's log lines name the vehicle
        self.plan_key = load_key(self.vehicle_id, cfg.plan_key_file or None)
        self.nonce = new_nonce()
        self.seal = Sealer(self.plan_key, self.vehicle_id, self.nonce)  # its status and outcome (uav_interfaces.seals)
        self.check = SealCheck(self.plan_key, self.vehicle_id, lambda text: self.log(text, warn=True), self.nonce)
        self.plans = PlanIntake(cfg.plan_report_rate)
        self.plan_max_age = cfg.plan_max_age
        self.rejected_estimates = 0
        self.pub = {t: CountingPublisher(publisher(node, message_class(t.type), qualified(namespace, t.name), topic_qos(t)))
                    for t in SIM_PUBLISHED}
        subscription(node, MissionPlan, qualified(namespace, PLAN.name), self._on_plan,
                     topic_qos(PLAN, keep_all=True))
        if node.flies_on_estimate:
            topic = ESTIMATE_SEALED_ODOMETRY
            subscription(node, SealedOdometry, qualified(namespace, topic.name),
                         self.check.taking(topic.name, self._on_estimate), topic_qos(topic, 1000))
        topic = ESTIMATE_HEALTH  # the vehicle's own fault report: its allocation takes it (Flight.report_health)
        subscription(node, HealthEstimate, qualified(namespace, topic.name),
                     self.check.taking(topic.name, self._on_health), topic_qos(topic, 100))
        self.rejected_health = 0
        self._pending: list[tuple[float, Plan]] = []
        self._unreported_logged = 0
        self._publish_events(flight.events)
        # the scenario file itself, so that a bag alone is enough to draw the map (scripts/plot_mission.py)
        self.pub[SCENARIO].publish(String(data=scenario_text))
        self._flown = viz.path(flight.time, np.zeros((0, 3)))  # grows by the true position each publication
        self._announce(flight.plan, 0.0)  # from arming on: the cloud assesses it so, on the pad too
        if cfg.clearance_timeout > 0:
            flight.await_clearance(cfg.clearance_timeout)
            subscription(node, Clearance, qualified(namespace, CLEARANCE.name), self._on_clearance,
                         topic_qos(CLEARANCE))
        self.forged_clearances = 0
        self._publish_wind()

    def frame(self, name: str) -> str:
        """This vehicle's frame ``name`` (REP-105 names; a fleet's prefixed by the vehicle, ``uav2/base_link``)."""
        return vehicle_frame(self.frame_prefix, name)

    def log(self, text: str, warn: bool = False) -> None:
        logger = self.node.get_logger()
        if warn:  # rclpy: one severity per call site
            logger.warning(self.tag + text)
        else:
            logger.info(self.tag + text)

    # -- inputs --------------------------------------------------------------------------------------
    def _on_estimate(self, msg: SealedOdometry) -> None:
        x, _ = state_from_odometry(msg)
        reason = self.flight.navigation.push(seconds(msg.header.stamp), x[:3], x[3:6])
        if reason:
            self.rejected_estimates += 1
            if self.rejected_estimates % 100 == 1:
                self.log(f"estimate/odometry rejected: {reason} ({self.rejected_estimates} so far)", warn=True)

    def _on_health(self, msg: HealthEstimate) -> None:
        """The onboard estimator's health estimate, sealed for this flight: the allocation takes the motors it
        reports faulty at once (Flight.report_health); one whose arrays do not describe this vehicle's motors
        with positive finite resistances is rejected, logged and counted."""
        count = self.node.params.motors.count
        resistance, fault = np.asarray(msg.motor_resistance, dtype=float), np.asarray(msg.motor_fault, dtype=bool)
        if len(resistance) != count or len(fault) != count or not np.all(np.isfinite(resistance) & (resistance > 0)):
            self.rejected_health += 1
            self.log(f"estimate/health rejected: motor_resistance {resistance.round(4).tolist()} and motor_fault "
                     f"{fault.tolist()} are not {count} positive resistances and flags ({self.rejected_health} so far)",
                     warn=True)
            return
        if (event := self.flight.report_health(resistance, fault)) is not None:
            self._publish_events([event])

    def _on_plan(self, msg: MissionPlan) -> None:
        """Count every plan (the subscription keeps all: a flood waits, it pushes no plan out unseen); queue an
        authentic one (plan_auth.authenticate: this vehicle's key, id and flight nonce, fresh), reject anything
        else at once (Flight validates the rest when it takes the plan over)."""
        self.plans.receive()
        now = self.flight.time
        refused = (authenticate(msg, self.plan_key, self.vehicle_id, self.nonce, MAX_WAYPOINTS)
                   or stale(msg, now, self.plan_max_age, self.node.window))
        if refused:
            self._reject(Event(now, EventKind.PLAN_REJECTED, int(msg.plan_id), detail=refused.detail, reason=refused.reason))
            return
        self._pending.append((self.node.take_over_at(seconds(msg.header.stamp), msg.issuer, now), plan_from_msg(msg)))
        self._pending.sort(key=lambda item: (item[0], item[1].plan_id))

    def _on_clearance(self, msg: Clearance) -> None:
        """The cloud's answer on the pad, if it is this flight's (its key, vehicle and nonce): take off, or stay."""
        if not (verify(msg, self.plan_key) and msg.vehicle_id == self.vehicle_id and bytes(msg.flight_nonce) == self.nonce):
            self.forged_clearances += 1
            self.log(f"mission/clearance refused: not signed for this flight ({self.forged_clearances} so far)", warn=True)
            return
        f = self.flight
        if msg.cleared:
            f.clear()
            self.log(f"cleared on the pad (f_mfail {msg.f_mfail:.3f})")
        elif (event := f.hold(msg.reason)) is not None:
            self._publish_events([event])
            self.log(f"held on the pad: {msg.reason}", warn=True)

    def _reject(self, event: Event) -> None:
        """Count a rejected plan; report it on mission/status unless a flood has used up the report rate."""
        if self.plans.reject(event.reason, event.time):
            self._publish_events([event])
        elif self.plans.unreported >= 2 * max(self._unreported_logged, 50):  # logged in aggregate, ever rarer
            self._unreported_logged = self.plans.unreported
            self.log(f"plan flood: {self.plans.unreported} rejections counted but not reported one by one "
                     f"(at most {self.plans.report_rate:g}/s); {self.plans.counts()}", warn=True)

    def _announce(self, plan: Plan, t: float) -> None:
        """Publish the plan being flown on mission/active_plan, with this flight's nonce, signed; publish_step
        repeats it at ANNOUNCE_RATE."""
        msg = plan_to_msg(plan, t, self.flight.plan_start)
        self._announced_start = self.flight.plan_start
        msg.vehicle_id, msg.flight_nonce = self.vehicle_id, list(self.nonce)
        self._announcement = sign(msg, self.plan_key)
        self.pub[ACTIVE_PLAN].publish(self._announcement)
        self.pub[VIZ_PLAN].publish(viz.path(t, plan.waypoints))

    # -- stepping ------------------------------------------------------------------------------------
    def take_over_plans(self) -> None:
        """Before a step: take over the plans due (the flight validates each)."""
        f = self.flight
        while self._pending and self._pending[0][0] <= f.time + 1e-9:
            _, plan = self._pending.pop(0)
            event = f.accept(plan)
            if event.kind == EventKind.PLAN_ACCEPTED:
                self.plans.fly()
                self._publish_events([event])
                self._announce(plan, f.time)
            else:
                self._reject(event)

    def publish_step(self, flown: Plan, readings: list, events: list[Event]) -> None:
        """After a step: the plan the onboard failsafe took over, the readings, the events, the reports due."""
        f = self.flight
        late = f.plan_start != self._announced_start and not f.awaiting_clearance  # cleared after arming
        if f.plan is not flown or late:  # the onboard failsafe took over, or the plan starts later
            self._announce(f.plan, f.time)
        elif f.due(ANNOUNCE_RATE):  # the same message again: the cloud takes a repeat as no news
            self.pub[ACTIVE_PLAN].publish(self._announcement)
        self._publish_sensors(f.time, readings)
        self._publish_events(events)
        if f.due(DIAGNOSTICS_RATE) or f.done:
            self._publish_diagnostics(f.time)

    # -- outputs -------------------------------------------------------------------------------------
    def _header(self, t: float, frame: str) -> Header:
        return Header(stamp=stamp(t), frame_id=frame)

    def _publish_sensors(self, t: float, readings: list) -> None:
        f, sp = self.flight, self.node.params.sensors
        s = f.state
        for r in readings:
            if isinstance(r, ImuReading):
                msg = Imu(header=self._header(t, self.frame(IMU_FRAME)))
                msg.orientation_covariance[0] = -1.0  # orientation not provided
                msg.angular_velocity = Vector3(x=r.gyro[0], y=r.gyro[1], z=r.gyro[2])
                msg.linear_acceleration = Vector3(x=r.accel[0], y=r.accel[1], z=r.accel[2])
                msg.angular_velocity_covariance = _diag3(sp.gyro_noise**2)
                msg.linear_acceleration_covariance = _diag3(sp.accel_noise**2)
                self.pub[IMU].publish(msg)
            elif isinstance(r, MagReading):
                b = r.field
                self.pub[MAG].publish(MagneticField(header=self._header(t, self.frame(MAG_FRAME)),
                                                      magnetic_field=Vector3(x=b[0], y=b[1], z=b[2]),
                                                      magnetic_field_covariance=_diag3(sp.mag_noise**2)))
            elif isinstance(r, GpsReading):
                self._publish_gps(t, r)
            elif isinstance(r, BatteryReading):
                b = self.node.params.battery
                self.pub[BATTERY].publish(BatteryState(
                    header=self._header(t, self.frame(BASE_FRAME)), voltage=r.voltage, current=-r.current,
                    temperature=float("nan"), charge=float("nan"), capacity=float("nan"),
                    design_capacity=b.capacity_ah,
                    percentage=r.onboard_soc, present=True,
                    power_supply_status=BatteryState.POWER_SUPPLY_STATUS_DISCHARGING,
                    power_supply_technology=BatteryState.POWER_SUPPLY_TECHNOLOGY_LIPO))
            elif isinstance(r, EscReading):
                self.pub[ESC].publish(EscTelemetry(header=self._header(t, self.frame(BASE_FRAME)),
                                                     voltage_command=r.voltage.tolist(), current=r.current.tolist(),
                                                     speed=r.speed.tolist()))
        if f.due(TRUTH_RATE):
            truth = self._truth_odometry(t)
            self.pub[TRUTH_ODOMETRY].publish(truth)
            self.pub[TF].publish(TFMessage(transforms=[odometry_transform(truth, MAP_FRAME)]))
        if f.due(TRUTH_STATE_RATE):
            d = f.degradation
            self.pub[TRUTH_STATE].publish(TruthState(
                header=self._header(t, MAP_FRAME), soc=float(s.soc[0]), diffusion_current=float(s.diffusion_current[0]),
                battery_capacity=float(d.capacity[0]), battery_r0=float(d.r0[0]),
                motor_resistance=d.motor_resistance[0].tolist(), motor_friction=d.motor_viscous[0].tolist(),
                motor_static_friction=d.motor_static[0].tolist(),
                wind=Vector3(x=f.wind[0, 0], y=f.wind[0, 1], z=f.wind[0, 2]), charge_drawn=float(s.charge_drawn[0])))
        if f.due(WIND_RATE):
            self._publish_wind()
        if f.due(FLOWN_PATH_RATE) or f.done:
            self._flown.poses.append(viz.pose_at(t, s.position[0]))
            self._flown.header.stamp = stamp(t)
            self.pub[VIZ_FLOWN_PATH].publish(self._flown)

    def _publish_gps(self, t: float, r: GpsReading) -> None:
        sp = self.node.params.sensors
        lla = enu_to_geodetic(r.position, self.flight.scenario.origin)
        fix = NavSatFix(header=self._header(t, self.frame(GPS_FRAME)), latitude=lla[0], longitude=lla[1], altitude=lla[2],
                        position_covariance=_diag3(sp.gps_position_noise**2),
                        position_covariance_type=NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN)
        fix.status.status, fix.status.service = NavSatStatus.STATUS_FIX, NavSatStatus.SERVICE_GPS
        self.pub[GPS_FIX].publish(fix)
        tw = TwistWithCovarianceStamped(header=self._header(t, self.frame(GPS_FRAME)))  # ENU axes, as NMEA drivers give it
        tw.twist.twist.linear = Vector3(x=r.velocity[0], y=r.velocity[1], z=r.velocity[2])
        cov = np.zeros(36)
        cov[[0, 7, 14]] = sp.gps_velocity_noise**2
        cov[[21, 28, 35]] = -1.0  # angular part unknown
        tw.twist.covariance = cov.tolist()
        self.pub[GPS_VEL].publish(tw)

    def _truth_odometry(self, t: float) -> Odometry:
        s = self.flight.state
        msg = Odometry(header=self._header(t, MAP_FRAME), child_frame_id=self.frame(TRUTH_FRAME))
        p, e = s.position[0], s.euler[0]
        msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z = map(float, p)
        q = msg.pose.pose.orientation
        q.x, q.y, q.z, q.w = map(float, quaternion_from_euler(*e))
        v_body = rotation_matrix(s.euler)[0].T @ s.velocity[0]
        msg.twist.twist.linear = Vector3(x=v_body[0], y=v_body[1], z=v_body[2])
        msg.twist.twist.angular = Vector3(x=s.rates[0, 0], y=s.rates[0, 1], z=s.rates[0, 2])
        return msg

    def _publish_wind(self) -> None:
        f = self.flight
        w = f.wind_nominal
        self.pub[WIND].publish(WindForecast(
            header=self._header(f.time, MAP_FRAME), nominal=Vector3(x=w[0], y=w[1], z=w[2]),
            w20=f.scenario.turbulence_w20, reference_airspeed=f.reference_airspeed))

    def _publish_events(self, events: list[Event]) -> None:
        for e in events:
            text = f"t={e.time:.2f} s {e.kind} plan {e.plan_id} {e.detail}".rstrip()
            self.log(text, warn=e.kind in WARNINGS)
            self.pub[STATUS].publish(self.seal(STATUS.name, MissionStatus(
                header=self._header(e.time, MAP_FRAME), event=STATUS_CODES[e.kind], plan_id=e.plan_id,
                waypoint_index=e.waypoint_index, detail=e.detail)))

    def _publish_diagnostics(self, t: float) -> None:
        p = self.plans
        self.pub[DIAGNOSTICS].publish(self.seal.diagnostics(diagnostics(
            t, f"{qualified(self.namespace, self.node.get_name())}: plans", self.vehicle_id,
            f"plans received {p.received}, flown {p.flown}, rejected {p.rejected_total}",
            p.counts() | {"estimates_rejected": self.rejected_estimates, "health_rejected": self.rejected_health,
                          "clearances_refused": self.forged_clearances}
            | self.check.counts(), warn=p.rejected_total > 0 or self.forged_clearances > 0 or bool(self.check.refused))))

    def publish_outcome(self, others: list[str], separations: list[float]) -> None:
        """Announce how the flight ended on truth/outcome (latched), with the closest the hull came to each
        of the ``others`` of a fleet."""
        o = self.flight.ended()
        self.pub[OUTCOME].publish(self.seal(OUTCOME.name, MissionOutcome(
            header=self._header(o.sim_time, MAP_FRAME), outcome=o.outcome, collided=o.collided,
            min_obstacle_distance=o.min_obstacle_distance, final_soc=o.final_soc, sim_time=o.sim_time,
            landing_spot=o.landing_spot, route_progress=o.route_progress, vehicles=others,
            vehicle_separation=separations)))
        self.log(f"outcome {o.outcome} at t={o.sim_time:.2f} s")


def _peer_windows(cfg: SimNodeConfig) -> dict[str, float]:
    """The lock-step window of each named peer (``lockstep_windows``, else ``lockstep_window`` for all)."""
    peers = [p for p in cfg.lockstep_peers if p]
    windows = cfg.lockstep_windows or (cfg.lockstep_window,) * len(peers)
    if len(windows) != len(peers):
        raise ValueError(f"lockstep_windows has {len(windows)} values {list(windows)}, but lockstep_peers names "
                         f"{len(peers)} peers {peers}")
    return dict(zip(peers, windows))


def _diag3(value: float) -> list[float]:
    return [value, 0.0, 0.0, 0.0, value, 0.0, 0.0, 0.0, value]


def drive(executor, sim: UavSimNode, poll: float = 0.002, announce: float = 0.1, catch_up: float = 0.1,
          stop=lambda: False) -> None:
    """Step the simulator while servicing every node of ``executor`` (uav_interfaces.executor) until the
    flight ends (or ``stop()``).

    After each step it runs every callback that is ready (for at most ``catch_up`` seconds), so that a
    backlog on one topic cannot hold back what arrives behind it: a flood of hostile plans ahead of the
    cloud's genuine one would otherwise delay it by one step per queued message, past its take-over.

    While it waits longer than ``announce`` seconds for its peers, it tells them the time again: a peer
    that joins late, or is restarted mid-mission, has missed the last /clock and would otherwise never
    acknowledge it. When the flight has ended, it waits in lock-step for every peer to have handled the
    last tick, and then publishes the outcome.
    """
    last = wallclock.monotonic()

    def wait() -> None:
        nonlocal last
        now = wallclock.monotonic()
        if now - last > announce:
            sim.publish_clock()
            last = now
        executor.spin_once(timeout_sec=poll)
        sim.work.add("barrier", wallclock.monotonic() - now)

    while sim.context.ok() and not sim.done and not stop():
        if sim.ready():
            sim.advance()
            executor.spin_all(catch_up)
            last = wallclock.monotonic()
        else:
            wait()
    if not sim.done:
        return
    while sim.realtime_factor == 0 and sim.context.ok() and not stop() and not sim.barrier.heard(sim.clock_time):
        wait()
    if sim.context.ok():
        sim.publish_outcome()
