"""Cascaded control of Fig. 2, batched: position and altitude loops, attitude PIDs, control allocation.

The altitude PID sets the collective thrust, the position controller turns the horizontal acceleration
demand into roll and pitch references saturated at the tilt limit (which keeps the Euler angles far from
gimbal lock and the pitch references smooth, paper 7), three attitude PIDs give the body torques, and the
allocation maps thrust and torques to per-motor speeds and then to motor voltages by the motor model
(eq 5-6 in steady state, v = R i + K_e w), limited by the pack voltage.

The allocation's winding resistance R is the nominal motor's. A motor whose resistance has grown then
delivers less speed for the same voltage, and only the attitude integrators make up for it: under a step
to 3.5 times its resistance they saturate (``integrator_limit``) and the vehicle tilts away, into the
building beside it 2-5 s after the onset. With ``fault_reconfiguration`` (airframes/tarot_t18_reflex.yaml)
the vehicle reconfigures on its own estimator's report, over no link: the voltage of a motor reported
faulty follows from its estimated resistance (:meth:`CascadedController.reconfigured`), so that it gives
the speed asked of it again while the pack has the voltage (a winding at 3.5 times 0.27 ohm needs 17.9 V
at hover, under the pack's 22 V). Of the reflexes measured (stopping, slowing, landing and this one;
docs/studies/fault-report.md) it is the one that keeps these vehicles in the air. The cloud's prediction
flies it too. The paper's vehicle (tarot_t18.yaml) does not reconfigure.

The position loops can hold a vehicle in a steady wind (airframes/tarot_t18_wind.yaml): an integral with
the authority to carry the wind's drag (eq 3) leaves no standing offset, and with ``anti_windup`` it is
integrated conditionally (it does not grow while the demand it adds to is saturated and the error pushes
further), so that a gust or a long transient does not wind it up; the paper's tuning integrates
throughout. The tilt limit follows from the airframe's thrust margin rather than a fixed angle: at full
tilt the collective that holds the height may take ``tilt_thrust_share`` of the thrust the motors give on
a pack at its cut-off voltage, the rest is left to the attitude loops and the climb; ``max_tilt_deg`` caps
it (PX4's default in position mode, 45 degrees).
"""
from __future__ import annotations

import numba
import numpy as np

from .airframe import RPM_PER_RAD_S, VehicleParams
from .vehicle import FAST, VehicleState, attitude_trig, wrap_angle


@numba.njit(cache=True, fastmath=FAST)
def _demand(pos, vel, integ, p_ref, v_ref, a_ref, n, k, kp, kd, ki) -> float:
    """Acceleration demand on axis k: PID on the position error plus the reference's feed-forward."""
    return a_ref[n, k] + kp[k] * (p_ref[n, k] - pos[n, k]) + kd[k] * (v_ref[n, k] - vel[n, k]) + ki[k] * integ[n, k]


@numba.njit(cache=True, fastmath=FAST)
def _integrate(pos, p_ref, integ, n, k, dt, i_lim, demand, saturated) -> None:
    """The position error's integral on axis k, conditionally (anti-windup): it is held while the demand is
    saturated and the error would drive it further out."""
    e = p_ref[n, k] - pos[n, k]
    if saturated and e * demand > 0.0:
        return
    integ[n, k] = min(max(integ[n, k] + e * dt, -i_lim[k]), i_lim[k])


@numba.njit(cache=True, fastmath=FAST)
def _attitude_pid(e, rates, integ, n, k, dt, i_lim, kp, ki, kd, inertia) -> float:
    """Body torque on axis k: PID on the attitude error, derivative on the body rate."""
    integ[n, 3 + k] = min(max(integ[n, 3 + k] + e * dt, -i_lim[3 + k]), i_lim[3 + k])
    return inertia[k] * (kp[k] * e + ki[k] * integ[n, 3 + k] - kd[k] * rates[n, k])


@numba.njit(cache=True, fastmath=FAST)
def control_batch(pos, vel, eul, trig, rates, integ, v_term, r_ff, p_ref, v_ref, a_ref, yaw_ref, dt, out, active,
                  kp, kd, ki, i_lim, anti_windup, max_acc_xy, max_acc_z, tan_tilt, att_kp, att_ki, att_kd,
                  inertia, mass, g, allocation, max_thrust, c_t, k_e, d_f, t_f, lt_a, lt_b, rpm):
    """Motor voltages of the vehicles whose ``active`` is set into ``out``; ``trig`` holds their attitude's
    cosines and sines (vehicle.attitude_trig), ``r_ff`` (N, 8) the winding resistances their allocation
    assumes; the constants are ``CascadedController.constants``."""
    n_motors = allocation.shape[0]
    for n in range(pos.shape[0]):
        if not active[n]:
            continue
        # Position and altitude PID to an acceleration demand, the horizontal part saturated.
        if not anti_windup:  # the integral always grows (within its limit), then the demand
            for k in range(3):
                _integrate(pos, p_ref, integ, n, k, dt, i_lim, 0.0, False)
        ax = _demand(pos, vel, integ, p_ref, v_ref, a_ref, n, 0, kp, kd, ki)
        ay = _demand(pos, vel, integ, p_ref, v_ref, a_ref, n, 1, kp, kd, ki)
        az = _demand(pos, vel, integ, p_ref, v_ref, a_ref, n, 2, kp, kd, ki)
        horizontal = np.sqrt(ax * ax + ay * ay)
        if anti_windup:
            _integrate(pos, p_ref, integ, n, 0, dt, i_lim, ax, horizontal > max_acc_xy)
            _integrate(pos, p_ref, integ, n, 1, dt, i_lim, ay, horizontal > max_acc_xy)
            _integrate(pos, p_ref, integ, n, 2, dt, i_lim, az, abs(az) > max_acc_z)
        scale = min(1.0, max_acc_xy / max(horizontal, 1e-9))
        ax, ay = ax * scale, ay * scale
        az = min(max(az, -max_acc_z), max_acc_z)

        # Attitude references from the demand, rotated into the heading frame and saturated.
        roll, pitch, yaw = eul[n, 0], eul[n, 1], eul[n, 2]
        cy, sy = trig[n, 4], trig[n, 5]
        lift = g + az  # > 0: the climb demand is limited below g
        # pitch_ref = atan2(a_x,body, lift), roll_ref = atan2(-a_y,body cos(pitch_ref), lift), each within
        # max_tilt; saturating their tangents is the same and spares the trigonometry.
        tan_pitch = min(max((ax * cy + ay * sy) / lift, -tan_tilt), tan_tilt)
        tan_roll = min(max((ax * sy - ay * cy) / (lift * np.sqrt(1.0 + tan_pitch * tan_pitch)), -tan_tilt), tan_tilt)
        pitch_ref, roll_ref = np.arctan(tan_pitch), np.arctan(tan_roll)
        e_att = (roll_ref - roll, pitch_ref - pitch, wrap_angle(yaw_ref[n] - yaw))
        tx = _attitude_pid(e_att[0], rates, integ, n, 0, dt, i_lim, att_kp, att_ki, att_kd, inertia)
        ty = _attitude_pid(e_att[1], rates, integ, n, 1, dt, i_lim, att_kp, att_ki, att_kd, inertia)
        tz = _attitude_pid(e_att[2], rates, integ, n, 2, dt, i_lim, att_kp, att_ki, att_kd, inertia)
        collective = mass * lift / (trig[n, 0] * trig[n, 2])

        # Allocation to rotor thrusts, then the nominal steady state of eq 5-6 to motor voltages:
        # K_e i = T_load(w) + D_f w + T_f,  v = R i + K_e w.
        for i in range(n_motors):
            thrust = (allocation[i, 0] * collective + allocation[i, 1] * tx + allocation[i, 2] * ty
                      + allocation[i, 3] * tz)
            w = np.sqrt(min(max(thrust, 0.0), max_thrust) / c_t)
            load = max((lt_a * w * rpm + lt_b) * w * rpm, 0.0)
            current = (load + d_f * w + t_f) / k_e
            out[n, i] = min(r_ff[n, i] * current + k_e * w, v_term[n])


class CascadedController:
    def __init__(self, params: VehicleParams):
        self.params = params
        c, m, f = params.control, params.motors, params.frame
        xy = params.motor_xy
        self.hover_speed = np.sqrt(params.hover_thrust_per_motor / m.thrust_coefficient)
        c_q = float(m.load_torque(np.array(self.hover_speed))) / self.hover_speed**2
        yaw_per_thrust = c_q / m.thrust_coefficient
        mixer = np.stack([np.ones(m.count), xy[:, 1], -xy[:, 0], -m.spin * yaw_per_thrust])  # (4, 8)
        self.allocation = np.ascontiguousarray(np.linalg.pinv(mixer))  # (8, 4): [T, tau] -> rotor thrusts
        if not 0.0 < c.max_climb_accel < f.gravity:
            raise ValueError(f"control.max_climb_accel must lie in (0, g), got {c.max_climb_accel}")
        if not 0.0 < c.tilt_thrust_share <= 1.0:
            raise ValueError(f"control.tilt_thrust_share must lie in (0, 1], got {c.tilt_thrust_share}")
        if not 0.0 < c.max_tilt_deg < 90.0:
            raise ValueError(f"control.max_tilt_deg must lie in (0, 90) degrees, got {c.max_tilt_deg}")
        self.max_rotor_speed = m.max_speed(params.battery.cutoff_voltage)
        usable = c.tilt_thrust_share * m.count * m.thrust_coefficient * self.max_rotor_speed**2
        if usable <= f.mass * f.gravity:
            raise ValueError(f"control.tilt_thrust_share {c.tilt_thrust_share} of the thrust at cut-off voltage "
                             f"({usable / c.tilt_thrust_share:.1f} N) does not lift the vehicle's weight "
                             f"({f.mass * f.gravity:.1f} N)")
        self.max_tilt = min(np.deg2rad(c.max_tilt_deg), float(np.arccos(f.mass * f.gravity / usable)))
        self.max_horizontal_accel = f.gravity * np.tan(self.max_tilt)
        self.kp_pos = np.array([c.position_kp, c.position_kp, c.altitude_kp])
        self.kd_pos = np.array([c.position_kd, c.position_kd, c.altitude_kd])
        self.ki_pos = np.array([c.position_ki, c.position_ki, c.altitude_ki])
        self.integrator_limit = np.asarray(c.integrator_limit, dtype=float)
        self.max_rotor_thrust = m.thrust_coefficient * (2.5 * self.hover_speed) ** 2
        lt_a, lt_b = m.load_torque_rpm
        # the trailing arguments of control_batch, in its order
        self.constants = (self.kp_pos, self.kd_pos, self.ki_pos, self.integrator_limit, bool(c.anti_windup),
                          float(self.max_horizontal_accel),
                          float(c.max_climb_accel), float(np.tan(self.max_tilt)), np.asarray(c.attitude_kp, dtype=float),
                          np.asarray(c.attitude_ki, dtype=float), np.asarray(c.attitude_kd, dtype=float),
                          np.asarray(f.inertia, dtype=float), float(f.mass), float(f.gravity), self.allocation,
                          float(self.max_rotor_thrust), float(m.thrust_coefficient), float(m.back_emf),
                          float(m.viscous_friction), float(m.static_friction), float(lt_a),
                          float(lt_b), RPM_PER_RAD_S)

    def nominal_resistance(self, n: int) -> np.ndarray:
        """The allocation's winding resistances (n, 8) of an unreconfigured controller: the nominal motor's."""
        return np.full((n, self.params.motors.count), self.params.motors.resistance)

    def reconfigured(self, estimate: np.ndarray, fault: np.ndarray) -> np.ndarray:
        """The allocation's winding resistances (8,) once the onboard estimator reports the motors ``fault``
        (8,) faulty with resistances ``estimate`` (8,): theirs for those motors, the nominal for the others;
        the nominal throughout without ``control.fault_reconfiguration``.

        The vehicle's reflex on its own fault report (module docstring), the same rule for the simulator
        (uav_sim_node.flight.Flight.report_health) and for the cloud's samples (cloud_planner_node.prediction).
        """
        nominal = self.nominal_resistance(1)[0]
        if not self.params.control.fault_reconfiguration:
            return nominal
        fault = np.asarray(fault, dtype=bool)
        return np.where(fault, np.asarray(estimate, dtype=float), nominal)

    def __call__(self, state: VehicleState, p_ref: np.ndarray, v_ref: np.ndarray, a_ref: np.ndarray,
                 yaw_ref: np.ndarray | float, dt: float,
                 navigation: tuple[np.ndarray, np.ndarray] | None = None,
                 feedforward: np.ndarray | None = None) -> np.ndarray:
        """Motor voltage commands (N, 8) [V]; updates the integrators in ``state``.

        ``navigation``: the (position, velocity) the outer loops close on, the vehicle's navigation
        solution (uav_sim_node.navigation_solution); the true state's when omitted. The attitude loops
        always use the true attitude and rates (the gyro-driven attitude estimate of a flight controller).
        ``feedforward``: the winding resistances (N, 8) the allocation assumes; the nominal when omitted.
        """
        n = len(state)

        def rows(a: np.ndarray | float, width: int) -> np.ndarray:
            return np.ascontiguousarray(np.broadcast_to(a, (n, width)) if width else np.broadcast_to(a, (n,)),
                                        dtype=float)

        out = np.empty((n, self.params.motors.count))
        position, velocity = (state.position, state.velocity) if navigation is None else navigation
        active, trig = np.ones(n, dtype=np.bool_), np.empty((n, 6))
        attitude_trig(state.euler, active, trig)
        r_ff = self.nominal_resistance(n) if feedforward is None else np.ascontiguousarray(feedforward, dtype=float)
        control_batch(rows(position, 3), rows(velocity, 3), state.euler, trig, state.rates, state.integrator,
                      state.terminal_voltage, r_ff, rows(p_ref, 3), rows(v_ref, 3), rows(a_ref, 3), rows(yaw_ref, 0),
                      float(dt), out, active, *self.constants)
        return out
