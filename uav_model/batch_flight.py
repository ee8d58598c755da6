"""N vehicles flying their references under the flight rules: the one vehicle of the simulator and the cloud.

:func:`fly` is the compiled step loop. The simulator's flight (uav_sim_node/flight.py) runs it with N = 1,
one step at a time, around its sensors and its plans; the cloud's prediction (paper 5.2, eq 14-15,
cloud_planner_node/prediction.py) runs it with N = M samples to the end of the plan. Each step of each
vehicle:

1. the reference of its trajectory at its plan time (trajectory.reference_at), held at its start before
   that (a plan taking over later); a vehicle that has not taken off is disarmed on the pad until then;
2. the navigation solution its position loops close on: the truth plus a horizontal error
   (uav_sim_node/navigation_solution.py explains why), set from outside every step, or stepped here as
   the first-order Gauss-Markov process of the prediction every ``stride`` steps;
3. the cascaded controller of Fig. 2 (control.control_batch), the motors cut while disarmed, without
   power or landed;
4. the Dryden gusts of eq 4 (wind.gust_one) and the octocopter of eq 1-9 (vehicle.step_batch), its pack's r0
   rising where its Degradation says so;
5. the flight rules (flight_rules.apply_rules).

A vehicle stops at its end (an :class:`~uav_model.flight_rules.Outcome`), at ``k_stop``, or, when asked,
at a new failsafe tier that acts (return or land), for its caller to give it the failsafe's trajectory.
All noise is counter-based (uav_model.noise), keyed by the vehicle's sample id and the step, so a batch
split into parts flies each vehicle as the whole batch would; the loop releases the GIL, so that the
parts can fly on threads (cloud_planner_node/prediction.py).
"""
from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass

import numba
import numpy as np

from .control import CascadedController, control_batch
from .flight_rules import EVENT_TIER, LANDED_HEIGHT, TIER_RETURN, FlightRules, Outcome, apply_rules, tier_of
from .noise import normal_pair
from .airframe import VehicleParams
from .trajectory import ReferenceBank, reference_at
from .vehicle import FAST, Degradation, OctocopterModel, StepOutput, VehicleState, attitude_trig, step_batch
from .wind import DrydenTurbulence, gust_one


@numba.njit(cache=True, fastmath=FAST, nogil=True)
def fly(k_stop, pause_on_tier, state, degradation, feedforward, reference, turbulence, navigation, progress, outputs,
        recording, rules, model_c, control_c):
    """Step every vehicle from its ``progress`` step to ``k_stop``, its end or (``pause_on_tier``) a tier.

    The steps run in order; at step k the vehicles at step k move together through the batched controller,
    model and rules (``active``), and a vehicle resumed from a pause joins them when k reaches its step.
    """
    pos, vel, eul, rates, omega, soc, i_d, v_term, i_pack, q_drawn, integ = state
    r_eq, d_f, t_f, capacity, r0, r0_rate, r0_rise_end = degradation
    table, table_dt, offset, length, duration, traj_index, t_start, yaw_ref, lands = reference
    gust, gust_ad, gust_noise, gust_out, wind_nominal, gust_seed, sample = turbulence
    nav_err, nav_decay, nav_drive, nav_seed, nav_stride, nav_scale = navigation
    step, below, powered, airborne, onboard_soc, tier, outcome, events, min_clearance, collided_at = progress
    f_spec, v_out, i_out, touchdown, wind = outputs
    rec_origin, rec_stride, rec_pos, rec_soc, rec_voltage = recording
    (dt, cutoff_voltage, cutoff_hold, radius, collision_ends, crash_touchdown, crash_tilt, timeout, rated_capacity,
     warn_soc, return_soc, land_soc, rectangles, heights) = rules
    n_vehicles, records = pos.shape[0], rec_pos.shape[1]
    ref = np.empty((n_vehicles, 9))
    p_ref, v_ref, a_ref = np.empty((n_vehicles, 3)), np.empty((n_vehicles, 3)), np.empty((n_vehicles, 3))
    nav_pos, nav_vel, xi = np.empty((n_vehicles, 3)), np.empty((n_vehicles, 3)), np.empty(4)
    u, trig = np.empty((n_vehicles, omega.shape[1])), np.empty((n_vehicles, 6))
    z, x_next = np.empty(gust.shape[1] + gust.shape[1] % 2), np.empty(gust.shape[1])
    active, armed = np.zeros(n_vehicles, dtype=np.bool_), np.zeros(n_vehicles, dtype=np.bool_)
    at_end, paused = np.zeros(n_vehicles, dtype=np.bool_), np.zeros(n_vehicles, dtype=np.bool_)
    k = k_stop
    for n in range(n_vehicles):
        if outcome[n] == Outcome.FLYING:
            k = min(k, step[n])
    while k < k_stop:
        later = k_stop  # the next step a waiting vehicle resumes at
        moving = 0
        for n in range(n_vehicles):
            active[n] = outcome[n] == Outcome.FLYING and not paused[n] and step[n] == k
            if outcome[n] == Outcome.FLYING and not paused[n] and step[n] > k:
                later = min(later, step[n])
            if not active[n]:
                continue
            moving += 1
            j = traj_index[n]
            if rec_stride > 0 and (k - rec_origin) % rec_stride == 0 and (k - rec_origin) // rec_stride < records:
                r = (k - rec_origin) // rec_stride
                rec_pos[n, r, :] = pos[n, :]
                rec_soc[n, r], rec_voltage[n, r] = soc[n], v_term[n]
            t_plan = t_start[n] + k * dt
            reference_at(table, table_dt, offset, length, j, t_plan, ref, n)
            for c in range(3):
                p_ref[n, c], v_ref[n, c], a_ref[n, c] = ref[n, c], ref[n, 3 + c], ref[n, 6 + c]
            armed[n] = airborne[n] or t_plan >= 0.0  # on the pad until its first plan starts
            if not armed[n]:
                integ[n, :] = 0.0
            if nav_stride > 0 and k > 0 and k % nav_stride == 0:
                xi[0], xi[1] = normal_pair(nav_seed, sample[n], 2 * (k // nav_stride))
                xi[2], xi[3] = normal_pair(nav_seed, sample[n], 2 * (k // nav_stride) + 1)
                for i in range(4):
                    acc = nav_decay * nav_err[n, i]
                    for m in range(i + 1):
                        acc += nav_drive[i, m] * xi[m]
                    nav_err[n, i] = acc
            scale = nav_scale[min(k // nav_stride, nav_scale.shape[0] - 1)] if nav_stride > 0 else 1.0
            for c in range(3):
                nav_pos[n, c], nav_vel[n, c] = pos[n, c], vel[n, c]
            for c in range(2):
                nav_pos[n, c] += scale * nav_err[n, c]
                nav_vel[n, c] += scale * nav_err[n, 2 + c]
        if moving == 0:
            k = later
            continue
        attitude_trig(eul, active, trig)
        control_batch(nav_pos, nav_vel, eul, trig, rates, integ, v_term, feedforward, p_ref, v_ref, a_ref, yaw_ref,
                      dt, u, active, *control_c)
        for n in range(n_vehicles):
            if not active[n]:
                continue
            j = traj_index[n]
            t_plan = t_start[n] + k * dt
            if (not armed[n] or not powered[n]
                    or (airborne[n] and lands[n] and t_plan >= duration[j] and pos[n, 2] <= LANDED_HEIGHT)):
                u[n, :] = 0.0
            gust_one(n, gust, gust_ad, gust_noise, gust_out, wind_nominal, gust_seed, sample, k, wind, z, x_next)
            at_end[n] = lands[n] and t_start[n] + (k + 1) * dt >= duration[j]
            step[n] = k + 1
        step_batch(pos, vel, eul, rates, omega, soc, i_d, v_term, i_pack, q_drawn, r_eq, d_f, t_f, capacity, r0, u,
                   wind, trig, dt, f_spec, v_out, i_out, touchdown, active, *model_c)
        for n in range(n_vehicles):
            if active[n] and k * dt < r0_rise_end[n]:
                r0[n] += r0_rate[n] * dt
        apply_rules(active, k + 1, armed, at_end, pos, vel, eul, v_term, i_pack, touchdown, below, powered, airborne,
                    onboard_soc, tier, min_clearance, collided_at, outcome, events, *rules)
        if pause_on_tier:
            for n in range(n_vehicles):
                paused[n] = (active[n] and events[n] & EVENT_TIER != 0 and tier[n] >= TIER_RETURN
                             and outcome[n] == Outcome.FLYING)
        k += 1
    for n in range(n_vehicles):
        if rec_stride > 0 and not paused[n] and (outcome[n] != Outcome.FLYING or step[n] >= k_stop):
            for r in range(max((step[n] - rec_origin + rec_stride - 1) // rec_stride, 0), records):  # frozen
                rec_pos[n, r, :] = pos[n, :]
                rec_soc[n, r], rec_voltage[n, r] = soc[n], v_term[n]


@dataclass
class NavigationError:
    """The horizontal error of the navigation solution, (N, 4): x, y [m], vx, vy [m/s], estimate - truth.

    ``stride`` 0: set from outside before every step (the simulator's estimates). Otherwise a first-order
    Gauss-Markov process e <- decay e + drive xi, stepped every ``stride`` steps (the prediction's), and
    flown as ``scale[q] e`` over its q-th step (the last entry beyond the array): the error of a filter
    whose covariance shrinks as it converges, at the process's own correlation.
    """

    error: np.ndarray
    decay: float = 1.0
    drive: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((4, 4)))
    seed: int = 0
    stride: int = 0
    scale: np.ndarray = dataclasses.field(default_factory=lambda: np.ones(1))

    def __post_init__(self) -> None:
        self.drive = np.ascontiguousarray(self.drive, dtype=float)
        self.scale = np.ascontiguousarray(self.scale, dtype=float)

    def arrays(self) -> tuple:
        return self.error, float(self.decay), self.drive, int(self.seed), int(self.stride), self.scale


@dataclass
class Recording:
    """Position, SoC and terminal voltage of every vehicle every ``stride`` steps from step ``origin``."""

    origin: int
    stride: int
    position: np.ndarray   # (N, R, 3)
    soc: np.ndarray        # (N, R)
    voltage: np.ndarray    # (N, R)

    @classmethod
    def empty(cls, n: int, records: int, origin: int = 0, stride: int = 1) -> "Recording":
        return cls(origin, stride, np.zeros((n, records, 3)), np.zeros((n, records)), np.zeros((n, records)))

    def arrays(self) -> tuple:
        return int(self.origin), int(self.stride), self.position, self.soc, self.voltage

    def extended(self, records: int) -> "Recording":
        """This recording lengthened to ``records``, the new ones holding each vehicle's last."""
        return Recording(self.origin, self.stride, held(self.position, records), held(self.soc, records),
                         held(self.voltage, records))


def held(a: np.ndarray, records: int) -> np.ndarray:
    """Records ``a`` (N, R, ...) lengthened to ``records`` along R, each vehicle holding its last one."""
    return np.concatenate([a, np.repeat(a[:, -1:], max(records - a.shape[1], 0), axis=1)], axis=1)


_PER_VEHICLE = ("samples", "feedforward", "step", "below", "powered", "airborne", "onboard_soc", "tier", "outcome",
                "events", "min_clearance", "collided_at", "wind", "index", "t_start", "lands", "yaw")
_NO_RECORDING = Recording(0, 0, np.zeros((0, 0, 3)), np.zeros((0, 0)), np.zeros((0, 0)))


class BatchFlight:
    """N vehicles, their references, gusts, navigation error and rule state, stepped by :func:`fly`.

    The arrays are the callers' own and are updated in place: ``state`` (VehicleState), ``degradation``,
    ``turbulence.state``, ``navigation.error`` and the rule state (``step``, ``powered``, ``airborne``,
    ``onboard_soc``, ``tier``, ``outcome``, ``events``, ``min_clearance``, ``collided_at``). Kernel time is ``step * dt``
    from the origin the caller chose; a vehicle's plan time is ``t_start + step * dt``.
    """

    def __init__(self, params: VehicleParams, rules: FlightRules, state: VehicleState, degradation: Degradation,
                 turbulence: DrydenTurbulence, wind_nominal: np.ndarray, navigation: NavigationError,
                 samples: np.ndarray, onboard_soc: np.ndarray, airborne: np.ndarray, timeout: float,
                 model: OctocopterModel | None = None, controller: CascadedController | None = None):
        n = len(state)
        self.params, self.rules, self.state, self.degradation = params, rules, state, degradation
        self.turbulence, self.navigation = turbulence, navigation
        self.model = model or OctocopterModel(params)
        self.controller = controller or CascadedController(params)
        self.wind_nominal = np.ascontiguousarray(wind_nominal, dtype=float)
        self.samples = np.ascontiguousarray(samples, dtype=np.int64)
        self.step = np.zeros(n, dtype=np.int64)
        self.below = np.zeros(n)
        self.powered = np.ones(n, dtype=np.bool_)
        self.airborne = np.array(airborne, dtype=np.bool_)
        self.onboard_soc = np.array(onboard_soc, dtype=float)
        f = params.failsafe  # the onboard charge only falls: its tier so far is the one it is in now
        self.tier = np.array([tier_of(s, f.warn_soc, f.return_soc, f.land_soc) for s in self.onboard_soc],
                             dtype=np.int64)
        self.outcome = np.zeros(n, dtype=np.int64)
        self.events = np.zeros(n, dtype=np.int64)
        self.min_clearance = np.full(n, np.inf)
        self.collided_at = np.full(n, -1, dtype=np.int64)
        self.output = StepOutput(np.tile([0.0, 0.0, params.frame.gravity], (n, 1)), np.zeros((n, params.motors.count)),
                                 np.zeros((n, params.motors.count)), np.zeros(n))
        self.wind = np.tile(self.wind_nominal, (n, 1))
        # the winding resistances each controller's allocation assumes (control.control_batch): the nominal
        # motor's until the vehicle reconfigures on its own fault report (control.CascadedController.reconfigured)
        self.feedforward = self.controller.nominal_resistance(n)
        self.timeout = timeout
        self.bank: ReferenceBank | None = None  # what fly_references gives each vehicle to fly:
        self.index, self.t_start = np.zeros(n, dtype=np.int64), np.zeros(n)
        self.lands, self.yaw = np.zeros(n, dtype=np.bool_), np.zeros(n)  # the heading each vehicle holds [rad]

    def fly_references(self, bank: ReferenceBank, index: np.ndarray, t_start: np.ndarray, lands: np.ndarray,
                       yaw: np.ndarray) -> None:
        """Vehicle n flies trajectory ``index[n]`` of ``bank`` from plan time ``t_start[n]`` at step 0."""
        self.bank = bank
        self.index = np.ascontiguousarray(index, dtype=np.int64)
        self.t_start = np.ascontiguousarray(t_start, dtype=float)
        self.lands = np.ascontiguousarray(lands, dtype=np.bool_)
        self.yaw = np.ascontiguousarray(yaw, dtype=float)

    def run(self, k_stop: int, pause_on_tier: bool = False, recording: Recording | None = None) -> None:
        """Step every vehicle to step ``k_stop``, its end, or (``pause_on_tier``) a return or land tier."""
        s, d, b, w = self.state, self.degradation, self.bank, self.turbulence
        if b is None:
            raise RuntimeError("BatchFlight.run before fly_references: no reference to fly")
        fly(int(k_stop), pause_on_tier,
            (s.position, s.velocity, s.euler, s.rates, s.motor_speed, s.soc, s.diffusion_current,
             s.terminal_voltage, s.pack_current, s.charge_drawn, s.integrator),
            (d.motor_resistance, d.motor_viscous, d.motor_static, d.capacity, d.r0, d.r0_rate, d.r0_rise_end),
            self.feedforward,
            (b.table, float(b.dt), b.offset, b.length, b.duration, self.index, self.t_start, self.yaw, self.lands),
            (w.state, w.ad, w.noise, w.to_enu, self.wind_nominal, int(w.seed), self.samples),
            self.navigation.arrays(),
            (self.step, self.below, self.powered, self.airborne, self.onboard_soc, self.tier, self.outcome,
             self.events, self.min_clearance, self.collided_at),
            (self.output.specific_force, self.output.motor_voltage, self.output.motor_current,
             self.output.touchdown_speed, self.wind),
            (recording or _NO_RECORDING).arrays(), self.rules.constants(self.timeout),
            self.model.constants, self.controller.constants)

    def take(self, index: np.ndarray) -> "BatchFlight":
        """The vehicles at ``index`` (repetition allowed), with copies of all their arrays."""
        index = np.asarray(index)
        taken = copy.copy(self)
        taken.state, taken.degradation = self.state.take(index), self.degradation.take(index)
        taken.turbulence = copy.copy(self.turbulence)
        taken.turbulence.state = self.turbulence.state[index]
        taken.navigation = dataclasses.replace(self.navigation, error=self.navigation.error[index])
        taken.output = StepOutput(*(getattr(self.output, f.name)[index] for f in dataclasses.fields(StepOutput)))
        for name in _PER_VEHICLE:
            setattr(taken, name, getattr(self, name)[index])
        return taken

    def paused(self) -> np.ndarray:
        """Indices of the vehicles stopped at a new return or land tier, still flying."""
        return np.flatnonzero((self.outcome == Outcome.FLYING) & ((self.events & EVENT_TIER) != 0)
                              & (self.tier >= TIER_RETURN))

