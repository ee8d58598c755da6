"""One simulated flight, free of ROS: vehicle, wind, faults, sensors, the active plan and its events.

:class:`Flight` owns the only ground truth of the graph. The node (``node.py``) steps it, turns its
measurements into messages and feeds it the plans it receives.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uav_model.batch_flight import BatchFlight, NavigationError
from uav_model.events import EventKind, FlightResult
from uav_model.failsafe import BatteryMonitor, failsafe_action, failsafe_refusal
from uav_model.flight_rules import EVENT_POWER_CUT, EVENT_TAKEOFF, EVENT_TIER, LANDED_SPOT_RADIUS, FlightRules, Outcome
from uav_model.airframe import VehicleParams
from uav_model.plan import REASON_FAILSAFE, REASON_INITIAL, Plan, emergency_landing
from uav_model.readings import BatteryReading, EscReading, GpsReading, ImuReading, MagReading, Reading
from uav_model.route_progress import RATE as PROGRESS_RATE
from uav_model.route_progress import RouteProgress
from uav_model.route_rules import MAX_ALTITUDE, route_error
from uav_model.scenario import Fault, Scenario, ScenarioError
from uav_model.trajectory import ReferenceBank, Trajectory, plan_trajectory
from uav_model.vehicle import Degradation, VehicleState
from uav_model.wind import DrydenTurbulence

from .navigation_solution import NavigationSolution
from .sensors import SensorSuite


@dataclass(frozen=True)
class Event:
    time: float
    kind: EventKind
    plan_id: int
    waypoint_index: int = -1
    detail: str = ""
    reason: str = ""   # plan_rejected: plan_id (not newer), failsafe (latched) or content (route_rules)


@dataclass(frozen=True)
class FlightOutcome:
    outcome: FlightResult
    collided: bool
    min_obstacle_distance: float
    final_soc: float
    sim_time: float
    landing_spot: str
    route_progress: float  # the share of the mission's route flown (uav_model.route_progress)


class Flight:
    """The simulated vehicle flying a scenario, one physics step at a time.

The vehicle, its controller, gusts and flight rules are one :class:`~uav_model.batch_flight.BatchFlight`
of N = 1, the cloud's prediction flies the same with N = M; this class adds what only the world has:
the faults, the sensors, the estimates the navigation solution takes and the plans it receives.
"""

    def __init__(self, scenario: Scenario, params: VehicleParams, seed: int):
        self.scenario = scenario
        self.params = params
        self.dt = params.step
        self.rng = np.random.default_rng(seed)
        start = np.array([[*scenario.start, 0.0]])
        self.state = VehicleState.at_rest(params, start, scenario.start_yaw, scenario.initial_soc)
        self.degradation = _initial_degradation(scenario, params)
        self.wind_nominal = scenario.wind_nominal
        self.reference_airspeed = scenario.cruise_speed + float(np.linalg.norm(scenario.wind_nominal[:2]))
        turbulence = DrydenTurbulence.of_wind(scenario.altitude, scenario.turbulence_w20, scenario.wind_nominal,
                                              self.reference_airspeed, self.dt, 1, self.rng)
        self.batch = BatchFlight(params, FlightRules.of(params, scenario.city, self.dt), self.state,
                                 self.degradation, turbulence, scenario.wind_nominal,
                                 NavigationError(np.zeros((1, 4))), np.zeros(1), np.full(1, np.nan),
                                 np.zeros(1, dtype=bool), scenario.timeout)
        self.sensors = SensorSuite(params.sensors, 1, self.rng)
        self.steps = 0
        self.navigation = NavigationSolution(self.dt, params.control.navigation_delay)
        self.navigation.record(0, self.state.position[0], self.state.velocity[0])
        self._pending_faults = sorted(scenario.faults, key=lambda f: f.time)
        self._active_faults: list[tuple[Fault, float]] = []
        self.battery_monitor = BatteryMonitor(params.battery)
        self.outcome: FlightOutcome | None = None
        self.collided = False
        self._plan: Plan | None = None  # the plan flown (:attr:`plan`), None only until the first is accepted
        self._trajectory: Trajectory | None = None
        self._plan_t0 = 0.0
        self._next_waypoint = 0
        self.initial_plan = Plan(0, REASON_INITIAL, "scenario", scenario.mission_waypoints(),
                                 scenario.cruise_speed, True)
        self.events: list[Event] = []
        self.progress = RouteProgress(self.initial_plan.waypoints)
        self.awaiting_clearance = False
        first = self.accept(self.initial_plan)
        if first.kind == EventKind.PLAN_REJECTED:  # a vehicle larger than the one scenario.py checked the route for
            raise ScenarioError(f"{scenario.source}: the mission cannot be flown by this vehicle: {first.detail}")
        # The vehicle sits armed on the pad first: the pack at rest shows its open-circuit voltage.
        self._start_reference(params.trajectory.arming_delay)

    @property
    def time(self) -> float:
        return self.steps * self.dt

    def ended(self) -> FlightOutcome:
        """How the flight ended (its ``outcome``, once ``done``)."""
        if self.outcome is None:
            raise RuntimeError("the flight has not ended")
        return self.outcome

    @property
    def plan(self) -> Plan:
        """The plan the vehicle flies: the scenario's from construction on, then each one it accepts."""
        if self._plan is None:
            raise RuntimeError("no plan accepted yet")
        return self._plan

    @property
    def trajectory(self) -> Trajectory:
        """The reference trajectory of :attr:`plan`."""
        if self._trajectory is None:
            raise RuntimeError("no plan accepted yet")
        return self._trajectory

    @property
    def done(self) -> bool:
        return self.outcome is not None

    @property
    def last_output(self):
        """What the sensors see of the last step (uav_model.vehicle.StepOutput)."""
        return self.batch.output

    @property
    def wind(self) -> np.ndarray:
        """The wind of the last step, nominal plus gusts, (1, 3) ENU [m/s]."""
        return self.batch.wind

    @property
    def onboard_soc(self) -> float:
        """The autopilot's own charge (failsafe.py), what its battery failsafe acts on."""
        return float(self.batch.onboard_soc[0])

    @property
    def min_obstacle_distance(self) -> float:
        return float(self.batch.min_clearance[0])

    @property
    def failsafe_tier(self) -> int:
        return int(self.batch.tier[0])

    @property
    def _airborne(self) -> bool:
        return bool(self.batch.airborne[0])

    def due(self, rate_hz: float) -> bool:
        """True on the steps where a sensor of ``rate_hz`` samples."""
        period = max(int(round(1.0 / (rate_hz * self.dt))), 1)
        return self.steps % period == 0

    def readings(self) -> list[Reading]:
        """The measurements due at this step, in a fixed order (the noise draws follow it)."""
        sp, s, out, t = self.params.sensors, self.state, self.last_output, self.time
        found: list[Reading] = []
        if self.due(sp.imu_rate):
            imu = self.sensors.imu()
            found.append(ImuReading(t, imu.accel[0], imu.gyro[0]))
        if self.due(sp.mag_rate):
            found.append(MagReading(t, self.sensors.magnetometer(s)[0]))
        if self.due(sp.gps_rate):
            pos, vel = self.sensors.gps(s)
            found.append(GpsReading(t, pos[0], vel[0]))
        if self.due(sp.battery_rate):
            v, i = self.sensors.battery(s)
            if t < self._plan_t0:
                self.batch.onboard_soc[0] = self.battery_monitor.rest_reading(float(v[0]))
            found.append(BatteryReading(t, float(v[0]), float(i[0]), self.onboard_soc))
        if self.due(sp.esc_rate):
            v, i, w = self.sensors.esc(s, out)
            found.append(EscReading(t, v[0], i[0], w[0]))
        return found

    # -- plans ---------------------------------------------------------------------------------------
    def validate(self, plan: Plan) -> tuple[str, str]:
        """Why ``plan`` cannot be flown, as (reason, the field and the value), or ("", "").

        Onboard checks, whoever sent the plan: a newer id; once the battery failsafe has latched
        (failsafe.failsafe_refusal), only an emergency landing plan replaces its return, and nothing its landing; and
        the route rules every plan keeps, the scenario's own included (route_rules.py).
        """
        current = -1 if self._plan is None else self._plan.plan_id
        if plan.plan_id <= current:
            return "plan_id", f"plan_id {plan.plan_id} is not newer than the active plan {current}"
        refused = failsafe_refusal(self.failsafe_tier, plan)
        if refused:
            return refused
        broken = route_error(plan.waypoints, plan.cruise_speed, self.scenario.city, self.params.frame.radius)
        if broken:
            return "content", f"{broken[0]} {broken[1]}"
        return "", ""

    def accept(self, plan: Plan) -> Event:
        """Fly ``plan`` if it is valid; returns the plan_accepted or plan_rejected event.

        The new reference starts at the plan's ``start_time`` when that has passed (a plan computed for a
        take-over point that latency has carried the vehicle beyond: it joins the new curve where it would
        be by now, instead of turning back), else on acceptance.
        """
        reason, detail = self.validate(plan)
        if reason:
            return self._event(EventKind.PLAN_REJECTED, plan.plan_id, detail=detail, reason=reason)
        return self._fly(plan)

    def await_clearance(self, timeout: float) -> None:
        """Wait on the pad for the cloud's check before take-off (:meth:`clear`, :meth:`hold`, or a plan it
        accepts), at most ``timeout`` after arming: then it flies as it would alone. Called before the first step."""
        self.awaiting_clearance = True
        self._start_reference(self.params.trajectory.arming_delay + timeout)

    def clear(self) -> None:
        """The cloud cleared the plan on the pad: take off on it, once armed."""
        if self.awaiting_clearance:
            self.awaiting_clearance = False
            self._start_reference(max(self.time, self.params.trajectory.arming_delay))

    def hold(self, reason: str) -> Event | None:
        """The cloud refused the flight on the pad: it ends here, not flown (``reason``: why); the event, or
        None when the vehicle no longer waits for the answer."""
        if not self.awaiting_clearance or self.done:
            return None
        self.awaiting_clearance = False
        event = self._event(EventKind.HELD_ON_PAD, self.plan.plan_id, detail=reason)
        self._finish(FlightResult.NOT_FLOWN, "")
        return event

    def _fly(self, plan: Plan) -> Event:
        t0 = plan.start_time if 0.0 < plan.start_time <= self.time else self.time
        if self.awaiting_clearance:  # a safer route, the cloud's answer on the pad: take off on it once armed
            self.awaiting_clearance = False
            t0 = max(t0, self.params.trajectory.arming_delay)
        takeoff = None if self._airborne else np.array([*self.state.position[0, :2], 0.0])
        v_start = 0.0
        if self._trajectory is not None:
            v_start = float(np.linalg.norm(self._trajectory.sample(np.array([t0 - self._plan_t0]))[1][0]))
        self._trajectory = plan_trajectory(plan.waypoints, plan.cruise_speed, self.params.trajectory,
                                           takeoff_from=takeoff, land=plan.ends_with_landing, v_start=v_start)
        self._plan = plan
        self._start_reference(t0)
        self._next_waypoint = 0
        return self._event(EventKind.PLAN_ACCEPTED, plan.plan_id, detail=f"{plan.planner}: {len(plan.waypoints)} waypoints")

    def _start_reference(self, t0: float) -> None:
        self._plan_t0 = t0
        self.batch.fly_references(ReferenceBank([self.trajectory]), np.zeros(1), np.full(1, -t0),
                                  np.full(1, self.plan.ends_with_landing), np.full(1, self.scenario.start_yaw))

    @property
    def next_waypoint(self) -> int:
        """The index of the active plan's next waypoint: the ones before it have been reached."""
        return self._next_waypoint

    @property
    def plan_start(self) -> float:
        """Sim time at which the active plan's reference trajectory starts [s]."""
        return self._plan_t0

    def reference(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        p, v, a = self.trajectory.sample(np.array([self.time - self._plan_t0]))
        return p[0], v[0], a[0]

    def report_health(self, resistance: np.ndarray, fault: np.ndarray) -> Event | None:
        """The onboard estimator's health estimate (estimate/health): the winding resistances (8,) [ohm] and
        the motors it reports faulty (8,). The allocation takes the reported motors' estimates at once
        (uav_model.control.CascadedController.reconfigured), over no link; the ``reconfigured`` event when
        that changes which motors it takes, else None."""
        if self.done:
            return None
        before = self.batch.feedforward[0].copy()
        after = self.batch.controller.reconfigured(resistance, fault)
        self.batch.feedforward[0] = after
        nominal = self.batch.controller.nominal_resistance(1)[0]
        if np.array_equal(before != nominal, after != nominal):
            return None
        motors = ", ".join(f"motor {i + 1} {after[i]:.3f} ohm" for i in np.flatnonzero(after != nominal))
        return self._event(EventKind.RECONFIGURED, self.plan.plan_id,
                           detail=f"allocation on the estimate: {motors or 'all motors nominal'}")

    # -- stepping ------------------------------------------------------------------------------------
    def step(self) -> list[Event]:
        """Advance one physics step; returns the events it raised."""
        if self.done:
            return []
        self.events = []
        self._apply_faults()
        if self.batch.navigation.stride == 0:
            self.navigation.advance(self.steps)
            self.batch.navigation.error[0] = self.navigation.error[_HORIZONTAL]
        self.batch.run(self.steps + 1)
        self.steps += 1
        if self.awaiting_clearance and self.time >= self._plan_t0:  # no answer in time: it flies as alone
            self.awaiting_clearance = False
        self.sensors.accumulate(self.state, self.last_output)
        self.navigation.record(self.steps, self.state.position[0], self.state.velocity[0])
        if self.due(PROGRESS_RATE):
            self.progress.observe(self.state.position[0])
        events, ended = int(self.batch.events[0]), Outcome(self.batch.outcome[0])
        if events & EVENT_POWER_CUT:
            self._event(EventKind.CRASHED, self.plan.plan_id, detail="pack below cut-off voltage: power lost")
        if events & EVENT_TIER:
            self._failsafe(self.failsafe_tier, ended == Outcome.FLYING)
        if events & EVENT_TAKEOFF:
            self._event(EventKind.TAKEOFF, self.plan.plan_id)
        self._check_progress()
        if ended != Outcome.FLYING:
            self._end(ended)
        return list(self.events)

    def _apply_faults(self) -> None:
        while self._pending_faults and self._pending_faults[0].time <= self.time:
            fault = self._pending_faults.pop(0)
            self._active_faults.append((fault, self._parameter(fault)[fault.motor if fault.motor >= 0 else 0]))
            where = f"motor {fault.motor + 1}" if fault.component == "motor" else "battery"
            self._event(EventKind.FAULT_INJECTED, self.plan.plan_id,
                        detail=f"{where} {fault.parameter} x{fault.factor:g} ({'ramp' if fault.duration else 'step'})")
        for fault, onset in self._active_faults:
            progress = 1.0 if fault.duration == 0 else min((self.time - fault.time) / fault.duration, 1.0)
            value = onset * (1.0 + (fault.factor - 1.0) * progress)
            self._parameter(fault)[fault.motor if fault.motor >= 0 else 0] = value

    def _parameter(self, fault: Fault) -> np.ndarray:
        d = self.degradation
        if fault.component == "motor":
            return {"resistance": d.motor_resistance, "viscous_friction": d.motor_viscous,
                    "static_friction": d.motor_static}[fault.parameter][0]
        return {"capacity": d.capacity, "r0": d.r0}[fault.parameter]

    def _failsafe(self, tier: int, act: bool) -> None:
        """Report a newly reached battery failsafe tier and, while flying, take its action (failsafe.py)."""
        action = failsafe_action(tier, self.onboard_soc, self._airborne, bool(self.batch.powered[0]),
                                 emergency_landing(self.plan), self.plan.cruise_speed, self.state.position[0].copy(),
                                 self.scenario.city, self.scenario.landing_spots, self.params.failsafe, MAX_ALTITUDE)
        self._event(EventKind.FAILSAFE, self.plan.plan_id, detail=action.detail)
        if action.waypoints is not None and act:
            self._fly(Plan(self.plan.plan_id, REASON_FAILSAFE, "onboard_failsafe", action.waypoints, action.speed,
                           True, issuer="onboard"))

    def _check_progress(self) -> None:
        t_rel = self.time - self._plan_t0
        times = self.trajectory.waypoint_times
        while self._next_waypoint < len(times) and t_rel >= times[self._next_waypoint]:
            i = self._next_waypoint
            miss = np.linalg.norm(self.state.position[0] - self.plan.waypoints[i])
            self._event(EventKind.WAYPOINT_REACHED, self.plan.plan_id, i, f"{miss:.2f} m from the waypoint")
            self._next_waypoint += 1

    def _end(self, ended: Outcome) -> None:
        """The flight rules ended the flight (uav_model.flight_rules): its events and its outcome."""
        plan_id = self.plan.plan_id
        if ended == Outcome.LANDED:
            spot = self._nearest_spot()
            at_goal = np.linalg.norm(self.state.position[0, :2] - self.scenario.waypoints[-1]) <= LANDED_SPOT_RADIUS
            self._event(EventKind.LANDED, plan_id, detail=spot or "no landing spot")
            # a landing plan diverts the flight, even to the goal: completed means the mission's route was flown
            self._finish(FlightResult.COMPLETED if at_goal and not emergency_landing(self.plan)
                         else FlightResult.EMERGENCY_LANDED, spot)
            return
        if ended == Outcome.COLLIDED:
            self.collided = True
            self._event(EventKind.COLLIDED, plan_id, detail=f"clearance {self.min_obstacle_distance:.2f} m")
        elif ended == Outcome.HARD_LANDING:
            self._event(EventKind.CRASHED, plan_id, detail=f"hit the ground at {self.last_output.touchdown_speed[0]:.1f} m/s")
        elif ended == Outcome.LOST_CONTROL:
            self._event(EventKind.CRASHED, plan_id, detail=ended.message)
        elif ended == Outcome.TIMEOUT:
            self._event(EventKind.TIMEOUT, plan_id, detail=f"{self.scenario.timeout:g} s")
        self._finish(FlightResult.TIMEOUT if ended == Outcome.TIMEOUT else FlightResult.CRASHED, "")

    def collide_with(self, other: str, gap: float) -> None:
        """Another vehicle's hull touched this one's (uav_model.fleet.hull_separation < 0, uav_sim_node.world):
        the flight ends, collided and crashed, as it does on a building."""
        if self.done:
            return
        self.collided = True
        self._event(EventKind.COLLIDED, self.plan.plan_id, detail=f"with {other}: hulls {gap:.2f} m apart")
        self._finish(FlightResult.CRASHED, "")

    def _closest_spot(self, xy: np.ndarray):
        """The landing spot closest to ``xy``, or None if the scenario has none."""
        return min(self.scenario.landing_spots, key=lambda s: np.linalg.norm(s.xy - xy), default=None)

    def _nearest_spot(self) -> str:
        """The name of the landing spot the vehicle is on (within LANDED_SPOT_RADIUS), or ""."""
        xy = self.state.position[0, :2]
        best = self._closest_spot(xy)
        return best.name if best is not None and np.linalg.norm(best.xy - xy) <= LANDED_SPOT_RADIUS else ""

    def _finish(self, outcome: FlightResult, spot: str) -> None:
        self.progress.observe(self.state.position[0])
        self.outcome = FlightOutcome(outcome, self.collided, self.min_obstacle_distance, float(self.state.soc[0]),
                                     self.time, spot, self.progress.fraction)

    def _event(self, kind: EventKind, plan_id: int, index: int = -1, detail: str = "", reason: str = "") -> Event:
        event = Event(self.time, kind, plan_id, index, detail, reason)
        self.events.append(event)
        return event


_HORIZONTAL = [0, 1, 3, 4]  # x, y, vx, vy of the navigation solution's error (position, velocity)


def _initial_degradation(scenario: Scenario, params: VehicleParams) -> Degradation:
    d = Degradation.nominal(params, 1)
    d.capacity *= scenario.battery_factors["capacity"]
    d.r0 *= scenario.battery_factors["r0"]
    arrays = {"resistance": d.motor_resistance, "viscous_friction": d.motor_viscous,
              "static_friction": d.motor_static}
    for (motor, name), factor in scenario.motor_factors.items():
        arrays[name][0, motor] *= factor
    return d
