"""Cascaded control of Fig. 2, batched: position and altitude loops, attitude PIDs, control allocation.

The altitude PID sets the collective thrust, the position controller turns the horizontal acceleration
demand into roll and pitch references saturated at ``max_tilt_deg`` (which keeps the Euler angles far
from gimbal lock, paper 7), three attitude PIDs give the body torques, and the allocation maps thrust
and torques to per-motor speeds and then to motor voltages by the *nominal* motor model (eq 5-6 in
steady state), limited by the pack voltage. The controller does not know the degradation: a motor whose
winding resistance has grown delivers less speed for the same voltage, and the loops must make up for it.
"""
from __future__ import annotations

import numba
import numpy as np

from .airframe import RPM_PER_RAD_S, VehicleParams
from .vehicle import FAST, VehicleState, attitude_trig, wrap_angle


@numba.njit(cache=True, fastmath=FAST)
def _pid(pos, vel, integ, p_ref, v_ref, a_ref, n, k, dt, kp, kd, ki, i_lim) -> float:
    """Acceleration demand on axis k: PID on the position error plus the reference's feed-forward."""
    e = p_ref[n, k] - pos[n, k]
    integ[n, k] = min(max(integ[n, k] + e * dt, -i_lim[k]), i_lim[k])
    return a_ref[n, k] + kp[k] * e + kd[k] * (v_ref[n, k] - vel[n, k]) + ki[k] * integ[n, k]


@numba.njit(cache=True, fastmath=FAST)
def _attitude_pid(e, rates, integ, n, k, dt, i_lim, kp, ki, kd, inertia) -> float:
    """Body torque on axis k: PID on the attitude error, derivative on the body rate."""
    integ[n, 3 + k] = min(max(integ[n, 3 + k] + e * dt, -i_lim[3 + k]), i_lim[3 + k])
    return inertia[k] * (kp[k] * e + ki[k] * integ[n, 3 + k] - kd[k] * rates[n, k])


@numba.njit(cache=True, fastmath=FAST)
def control_batch(pos, vel, eul, trig, rates, integ, v_term, p_ref, v_ref, a_ref, yaw_ref, dt, out, active,
                  kp, kd, ki, i_lim, max_acc_xy, max_acc_z, tan_tilt, att_kp, att_ki, att_kd,
                  inertia, mass, g, allocation, max_thrust, c_t, k_e, r_nom, d_f, t_f, lt_a, lt_b, rpm):
    """Motor voltages of the vehicles whose ``active`` is set into ``out``; ``trig`` holds their attitude's
    cosines and sines (vehicle.attitude_trig); the constants are ``CascadedController.constants``."""
    n_motors = allocation.shape[0]
    for n in range(pos.shape[0]):
        if not active[n]:
            continue
        # Position and altitude PID to an acceleration demand, the horizontal part saturated.
        ax = _pid(pos, vel, integ, p_ref, v_ref, a_ref, n, 0, dt, kp, kd, ki, i_lim)
        ay = _pid(pos, vel, integ, p_ref, v_ref, a_ref, n, 1, dt, kp, kd, ki, i_lim)
        az = _pid(pos, vel, integ, p_ref, v_ref, a_ref, n, 2, dt, kp, kd, ki, i_lim)
        scale = min(1.0, max_acc_xy / max(np.sqrt(ax * ax + ay * ay), 1e-9))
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
            out[n, i] = min(r_nom * current + k_e * w, v_term[n])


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
        self.max_tilt = np.deg2rad(c.max_tilt_deg)
        self.max_horizontal_accel = f.gravity * np.tan(self.max_tilt)
        self.kp_pos = np.array([c.position_kp, c.position_kp, c.altitude_kp])
        self.kd_pos = np.array([c.position_kd, c.position_kd, c.altitude_kd])
        self.ki_pos = np.array([c.position_ki, c.position_ki, c.altitude_ki])
        self.integrator_limit = np.asarray(c.integrator_limit, dtype=float)
        self.max_rotor_thrust = m.thrust_coefficient * (2.5 * self.hover_speed) ** 2
        lt_a, lt_b = m.load_torque_rpm
        # the trailing arguments of control_batch, in its order
        self.constants = (self.kp_pos, self.kd_pos, self.ki_pos, self.integrator_limit, float(self.max_horizontal_accel),
                          float(c.max_climb_accel), float(np.tan(self.max_tilt)), np.asarray(c.attitude_kp, dtype=float),
                          np.asarray(c.attitude_ki, dtype=float), np.asarray(c.attitude_kd, dtype=float),
                          np.asarray(f.inertia, dtype=float), float(f.mass), float(f.gravity), self.allocation,
                          float(self.max_rotor_thrust), float(m.thrust_coefficient), float(m.back_emf),
                          float(m.resistance), float(m.viscous_friction), float(m.static_friction), float(lt_a),
                          float(lt_b), RPM_PER_RAD_S)

    def __call__(self, state: VehicleState, p_ref: np.ndarray, v_ref: np.ndarray, a_ref: np.ndarray,
                 yaw_ref: np.ndarray | float, dt: float,
                 navigation: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """Motor voltage commands (N, 8) [V]; updates the integrators in ``state``.

        ``navigation``: the (position, velocity) the outer loops close on, the vehicle's navigation
        solution (uav_sim_node.navigation_solution); the true state's when omitted. The attitude loops
        always use the true attitude and rates (the gyro-driven attitude estimate of a flight controller).
        """
        n = len(state)

        def rows(a: np.ndarray | float, width: int) -> np.ndarray:
            return np.ascontiguousarray(np.broadcast_to(a, (n, width)) if width else np.broadcast_to(a, (n,)),
                                        dtype=float)

        out = np.empty((n, self.params.motors.count))
        position, velocity = (state.position, state.velocity) if navigation is None else navigation
        active, trig = np.ones(n, dtype=np.bool_), np.empty((n, 6))
        attitude_trig(state.euler, active, trig)
        control_batch(rows(position, 3), rows(velocity, 3), state.euler, trig, state.rates, state.integrator,
                      state.terminal_voltage, rows(p_ref, 3), rows(v_ref, 3), rows(a_ref, 3), rows(yaw_ref, 0),
                      float(dt), out, active, *self.constants)
        return out
