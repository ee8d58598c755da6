"""One simulated flight, free of ROS: vehicle, wind, faults, sensors, the active plan and its events.

:class:`Flight` owns the only ground truth of the graph. The node (``node.py``) steps it, turns its
measurements into messages and feeds it the plans it receives.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uav_model.control import CascadedController
from uav_model.failsafe import (TIER_LAND, TIER_NAMES, TIER_NONE, TIER_RETURN, BatteryFailsafe, BatteryMonitor,
                                clear_ground_point, return_waypoints)
from uav_model.flight_rules import CRASH_TILT, CRASH_TOUCHDOWN_SPEED, CUTOFF_HOLD, LANDED_SPOT_RADIUS
from uav_model.params import VehicleParams
from uav_model.plan import REASON_BATTERY_RISK, REASON_FAILSAFE, REASON_INITIAL, Plan
from uav_model.readings import BatteryReading, EscReading, GpsReading, ImuReading, MagReading, Reading
from uav_model.route_rules import MAX_ALTITUDE, route_error
from uav_model.scenario import Fault, Scenario, ScenarioError
from uav_model.trajectory import Trajectory, plan_trajectory
from uav_model.vehicle import Degradation, OctocopterModel, StepOutput, VehicleState
from uav_model.wind import DrydenTurbulence, low_altitude_scales

from .navigation_solution import NavigationSolution
from .sensors import SensorSuite


@dataclass(frozen=True)
class Event:
    time: float
    kind: str          # takeoff, waypoint_reached, plan_accepted, plan_rejected, landed, collided, crashed,
    plan_id: int       # timeout, fault_injected
    waypoint_index: int = -1
    detail: str = ""
    reason: str = ""   # plan_rejected: plan_id (not newer), failsafe (latched) or content (route_rules)


@dataclass(frozen=True)
class Outcome:
    outcome: str       # completed (landed at the mission goal) | emergency_landed | crashed | timeout
    collided: bool
    min_obstacle_distance: float
    final_soc: float
    sim_time: float
    landing_spot: str


class Flight:
    """The simulated vehicle flying a scenario, one physics step at a time."""

    def __init__(self, scenario: Scenario, params: VehicleParams, seed: int):
        self.scenario = scenario
        self.params = params
        self.dt = params.step
        self.rng = np.random.default_rng(seed)
        self.model = OctocopterModel(params)
        self.controller = CascadedController(params)
        start = np.array([[*scenario.start, 0.0]])
        self.state = VehicleState.at_rest(params, start, scenario.start_yaw, scenario.initial_soc)
        self.degradation = _initial_degradation(scenario, params)
        self.wind_nominal = scenario.wind_nominal
        self.reference_airspeed = scenario.cruise_speed + float(np.linalg.norm(scenario.wind_nominal[:2]))
        heading = float(np.arctan2(scenario.wind_nominal[1], scenario.wind_nominal[0]))
        self.turbulence = DrydenTurbulence(low_altitude_scales(scenario.altitude, scenario.turbulence_w20),
                                           self.reference_airspeed, self.dt, 1, self.rng, heading)
        self.wind = self.wind_nominal[None, :].copy()
        self.sensors = SensorSuite(params.sensors, 1, self.rng)
        self.steps = 0
        self.navigation = NavigationSolution(self.dt, params.control.navigation_delay)
        self.navigation.record(0, self.state.position[0], self.state.velocity[0])
        self.last_output = StepOutput(np.array([[0.0, 0.0, params.frame.gravity]]), np.zeros((1, 8)),
                                      np.zeros((1, 8)), np.zeros(1))
        self._pending_faults = sorted(scenario.faults, key=lambda f: f.time)
        self._active_faults: list[tuple[Fault, float]] = []
        self._below_cutoff = 0.0
        self.power_lost = False
        self.battery_monitor = BatteryMonitor(params.battery)
        self.failsafe = BatteryFailsafe(params.failsafe)
        self.outcome: Outcome | None = None
        self.min_obstacle_distance = float("inf")
        self.collided = False
        self.plan: Plan | None = None
        self.trajectory: Trajectory | None = None
        self._plan_t0 = 0.0
        self._next_waypoint = 0
        self._airborne = False
        self.initial_plan = Plan(0, REASON_INITIAL, "scenario", scenario.mission_waypoints(),
                                 scenario.cruise_speed, True)
        self.events: list[Event] = []
        first = self.accept(self.initial_plan)
        if first.kind == "plan_rejected":  # a vehicle larger than the one scenario.py checked the route for
            raise ScenarioError(f"{scenario.source}: the mission cannot be flown by this vehicle: {first.detail}")
        # The vehicle sits armed on the pad first: the pack at rest shows its open-circuit voltage.
        self._plan_t0 = params.trajectory.arming_delay

    @property
    def time(self) -> float:
        return self.steps * self.dt

    @property
    def done(self) -> bool:
        return self.outcome is not None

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
            found.append(BatteryReading(t, float(v[0]), float(i[0])))
            self.battery_monitor.reading(t, float(v[0]), float(i[0]), armed=t >= self._plan_t0)
        if self.due(sp.esc_rate):
            v, i, w = self.sensors.esc(s, out)
            found.append(EscReading(t, v[0], i[0], w[0]))
        return found

    # -- plans ---------------------------------------------------------------------------------------
    def validate(self, plan: Plan) -> tuple[str, str]:
        """Why ``plan`` cannot be flown, as (reason, the field and the value), or ("", "").

        Onboard checks, whoever sent the plan: a newer id; once the battery failsafe has latched
        (failsafe.py), only an emergency landing plan replaces its return, and nothing its landing; and
        the route rules every plan keeps, the scenario's own included (route_rules.py).
        """
        current = -1 if self.plan is None else self.plan.plan_id
        if plan.plan_id <= current:
            return "plan_id", f"plan_id {plan.plan_id} is not newer than the active plan {current}"
        if self.failsafe.tier == TIER_LAND or (self.failsafe.tier == TIER_RETURN and not _emergency_landing(plan)):
            return "failsafe", (f"reason {plan.reason}: the onboard battery failsafe ({TIER_NAMES[self.failsafe.tier]})"
                                " has latched; it gives way to an emergency landing plan only before it lands")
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
            return self._event("plan_rejected", plan.plan_id, detail=detail, reason=reason)
        return self._fly(plan)

    def _fly(self, plan: Plan) -> Event:
        t0 = plan.start_time if 0.0 < plan.start_time <= self.time else self.time
        takeoff = None if self._airborne else np.array([*self.state.position[0, :2], 0.0])
        v_start = 0.0
        if self.trajectory is not None:
            v_start = float(np.linalg.norm(self.trajectory.sample(np.array([t0 - self._plan_t0]))[1][0]))
        self.trajectory = plan_trajectory(plan.waypoints, plan.cruise_speed, self.params.trajectory,
                                          takeoff_from=takeoff, land=plan.ends_with_landing, v_start=v_start)
        self.plan = plan
        self._plan_t0 = t0
        self._next_waypoint = 0
        return self._event("plan_accepted", plan.plan_id, detail=f"{plan.planner}: {len(plan.waypoints)} waypoints")

    @property
    def plan_start(self) -> float:
        """Sim time at which the active plan's reference trajectory starts [s]."""
        return self._plan_t0

    def reference(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        p, v, a = self.trajectory.sample(np.array([self.time - self._plan_t0]))
        return p[0], v[0], a[0]

    # -- stepping ------------------------------------------------------------------------------------
    def step(self) -> list[Event]:
        """Advance one physics step; returns the events it raised."""
        if self.done:
            return []
        self.events = []
        self._apply_faults()
        self.navigation.advance(self.steps)
        armed = self.time >= self._plan_t0
        if not armed:
            self.state.integrator[:] = 0.0  # disarmed on the pad: the loops do not wind up
        p_ref, v_ref, a_ref = self.trajectory.sample(np.array([self.time - self._plan_t0]))
        nav = self.navigation.solution(self.state.position, self.state.velocity)
        u = self.controller(self.state, p_ref, v_ref, a_ref, self.scenario.start_yaw, self.dt, navigation=nav)
        if self.power_lost or self._landed_at_end() or not armed:
            u[:] = 0.0
        self.wind = self.wind_nominal + self.turbulence.advance()
        self.last_output = self.model.step(self.state, self.degradation, u, self.wind, self.dt)
        self.sensors.accumulate(self.state, self.last_output)
        self.steps += 1
        self.navigation.record(self.steps, self.state.position[0], self.state.velocity[0])
        self._check_battery()
        self._check_failsafe()
        self._check_progress()
        self._check_safety()
        return list(self.events)

    def _landed_at_end(self) -> bool:
        return (self._airborne and self.plan.ends_with_landing
                and self.time - self._plan_t0 >= self.trajectory.duration
                and self.state.position[0, 2] <= 0.05)

    def _apply_faults(self) -> None:
        while self._pending_faults and self._pending_faults[0].time <= self.time:
            fault = self._pending_faults.pop(0)
            self._active_faults.append((fault, self._parameter(fault)[fault.motor if fault.motor >= 0 else 0]))
            where = f"motor {fault.motor + 1}" if fault.component == "motor" else "battery"
            self._event("fault_injected", self.plan.plan_id,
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

    def _check_battery(self) -> None:
        if self.state.terminal_voltage[0] < self.params.battery.cutoff_voltage and not self.power_lost:
            self._below_cutoff += self.dt
            if self._below_cutoff >= CUTOFF_HOLD:
                self.power_lost = True
                self._event("crashed", self.plan.plan_id, detail="pack below cut-off voltage: power lost")
        else:
            self._below_cutoff = 0.0

    def _check_failsafe(self) -> None:
        """Act on a newly reached battery failsafe tier (failsafe.py)."""
        tier = self.failsafe.escalation(self.battery_monitor.soc)
        if tier == TIER_NONE:
            return
        detail = f"battery {TIER_NAMES[tier]}: onboard SoC {self.battery_monitor.soc:.3f}"
        if tier < TIER_RETURN or not self._airborne or self.power_lost:
            self._event("failsafe", self.plan.plan_id, detail=detail)
            return
        if tier == TIER_RETURN and _emergency_landing(self.plan):
            self._event("failsafe", self.plan.plan_id, detail=f"{detail}; already landing with plan {self.plan.plan_id}")
            return
        here = self.state.position[0].copy()
        spot = self._closest_spot(here[:2])
        if tier == TIER_RETURN and spot is not None:
            waypoints = return_waypoints(self.scenario.city, here, spot.xy, self.params.failsafe, MAX_ALTITUDE)
            detail += f"; returning to {spot.name}"
        else:
            ground = clear_ground_point(self.scenario.city, here[:2], self.params.failsafe.clearance)
            waypoints = np.array([here, [*ground, here[2]]])
            detail += f"; landing at {ground.round(1).tolist()}"
        self._event("failsafe", self.plan.plan_id, detail=detail)
        speed = max(self.plan.cruise_speed, self.params.failsafe.return_speed)
        self._fly(Plan(self.plan.plan_id, REASON_FAILSAFE, "onboard_failsafe", waypoints, speed, True, issuer="onboard"))

    def _check_progress(self) -> None:
        z = self.state.position[0, 2]
        if not self._airborne and z > 0.5:
            self._airborne = True
            self._event("takeoff", self.plan.plan_id)
        t_rel = self.time - self._plan_t0
        times = self.trajectory.waypoint_times
        while self._next_waypoint < len(times) and t_rel >= times[self._next_waypoint]:
            i = self._next_waypoint
            miss = np.linalg.norm(self.state.position[0] - self.plan.waypoints[i])
            self._event("waypoint_reached", self.plan.plan_id, i, f"{miss:.2f} m from the waypoint")
            self._next_waypoint += 1
        if self._landed_at_end() and np.linalg.norm(self.state.velocity[0]) < 0.3:
            spot = self._nearest_spot()
            at_goal = np.linalg.norm(self.state.position[0, :2] - self.scenario.waypoints[-1]) <= LANDED_SPOT_RADIUS
            kind = "emergency_landed" if _emergency_landing(self.plan) and not at_goal else "completed"
            self._event("landed", self.plan.plan_id, detail=spot or "no landing spot")
            self._finish(kind, spot)

    def _closest_spot(self, xy: np.ndarray):
        """The landing spot closest to ``xy``, or None if the scenario has none."""
        return min(self.scenario.landing_spots, key=lambda s: np.linalg.norm(s.xy - xy), default=None)

    def _nearest_spot(self) -> str:
        """The name of the landing spot the vehicle is on (within LANDED_SPOT_RADIUS), or ""."""
        xy = self.state.position[0, :2]
        best = self._closest_spot(xy)
        return best.name if best is not None and np.linalg.norm(best.xy - xy) <= LANDED_SPOT_RADIUS else ""

    def _check_safety(self) -> None:
        pos = self.state.position
        clearance = float(self.scenario.city.clearance(pos)[0])
        self.min_obstacle_distance = min(self.min_obstacle_distance, clearance)
        if self.done:
            return
        if clearance < self.params.frame.radius:
            self.collided = True
            self._event("collided", self.plan.plan_id, detail=f"clearance {clearance:.2f} m")
            self._finish("crashed", "")
        elif self.last_output.touchdown_speed[0] > CRASH_TOUCHDOWN_SPEED:
            self._event("crashed", self.plan.plan_id,
                        detail=f"hit the ground at {self.last_output.touchdown_speed[0]:.1f} m/s")
            self._finish("crashed", "")
        elif np.any(np.abs(self.state.euler[0, :2]) > CRASH_TILT):
            self._event("crashed", self.plan.plan_id, detail="lost attitude control")
            self._finish("crashed", "")
        elif self.power_lost and pos[0, 2] <= 0.0:
            self._finish("crashed", "")
        elif self.time >= self.scenario.timeout:
            self._event("timeout", self.plan.plan_id, detail=f"{self.scenario.timeout:g} s")
            self._finish("timeout", "")

    def _finish(self, outcome: str, spot: str) -> None:
        self.outcome = Outcome(outcome, self.collided, self.min_obstacle_distance, float(self.state.soc[0]),
                               self.time, spot)

    def _event(self, kind: str, plan_id: int, index: int = -1, detail: str = "", reason: str = "") -> Event:
        event = Event(self.time, kind, plan_id, index, detail, reason)
        self.events.append(event)
        return event


def _emergency_landing(plan: Plan) -> bool:
    return plan.ends_with_landing and plan.reason in (REASON_BATTERY_RISK, REASON_FAILSAFE)


def _initial_degradation(scenario: Scenario, params: VehicleParams) -> Degradation:
    d = Degradation.nominal(params, 1)
    d.capacity *= scenario.battery_factors["capacity"]
    d.r0 *= scenario.battery_factors["r0"]
    arrays = {"resistance": d.motor_resistance, "viscous_friction": d.motor_viscous,
              "static_friction": d.motor_static}
    for (motor, name), factor in scenario.motor_factors.items():
        arrays[name][0, motor] *= factor
    return d
