"""Cascaded control of Fig. 2, batched: position and altitude loops, attitude PIDs, control allocation.

The altitude PID sets the collective thrust, the position controller turns the horizontal acceleration
demand into roll and pitch references saturated at ``max_tilt_deg`` (which keeps the Euler angles far
from gimbal lock, paper 7), three attitude PIDs give the body torques, and the allocation maps thrust
and torques to per-motor speeds and then to motor voltages by the *nominal* motor model (eq 5-6 in
steady state), limited by the pack voltage. The controller does not know the degradation: a motor whose
winding resistance has grown delivers less speed for the same voltage, and the loops must make up for it.
"""
from __future__ import annotations

import numpy as np

from .params import VehicleParams
from .vehicle import VehicleState


class CascadedController:
    def __init__(self, params: VehicleParams):
        self.params = params
        c, m, f = params.control, params.motors, params.frame
        xy = params.motor_xy
        self.hover_speed = np.sqrt(params.hover_thrust_per_motor / m.thrust_coefficient)
        c_q = float(m.load_torque(np.array(self.hover_speed))) / self.hover_speed**2
        yaw_per_thrust = c_q / m.thrust_coefficient
        mixer = np.stack([np.ones(m.count), xy[:, 1], -xy[:, 0], -m.spin * yaw_per_thrust])  # (4, 8)
        self.allocation = np.linalg.pinv(mixer)  # (8, 4): [T, tau_x, tau_y, tau_z] -> rotor thrusts
        self.max_tilt = np.deg2rad(c.max_tilt_deg)
        self.max_horizontal_accel = f.gravity * np.tan(self.max_tilt)
        self.kp_pos = np.array([c.position_kp, c.position_kp, c.altitude_kp])
        self.kd_pos = np.array([c.position_kd, c.position_kd, c.altitude_kd])
        self.ki_pos = np.array([c.position_ki, c.position_ki, c.altitude_ki])
        self.integrator_limit = c.integrator_limit
        self.max_rotor_thrust = m.thrust_coefficient * (2.5 * self.hover_speed) ** 2

    def __call__(self, state: VehicleState, p_ref: np.ndarray, v_ref: np.ndarray, a_ref: np.ndarray,
                 yaw_ref: np.ndarray | float, dt: float) -> np.ndarray:
        """Motor voltage commands (N, 8) [V]; updates the integrators in ``state``."""
        p = self.params
        c, m, f = p.control, p.motors, p.frame
        e_pos = p_ref - state.position
        integ = state.integrator
        integ[:, :3] = np.clip(integ[:, :3] + e_pos * dt, -self.integrator_limit[:3], self.integrator_limit[:3])
        a_des = a_ref + self.kp_pos * e_pos + self.kd_pos * (v_ref - state.velocity) + self.ki_pos * integ[:, :3]
        a_xy = a_des[:, :2]
        norm = np.hypot(a_xy[:, 0], a_xy[:, 1])
        a_xy *= np.minimum(1.0, self.max_horizontal_accel / np.maximum(norm, 1e-9))[:, None]
        a_z = np.clip(a_des[:, 2], -c.max_climb_accel, c.max_climb_accel)

        roll, pitch, yaw = state.euler[:, 0], state.euler[:, 1], state.euler[:, 2]
        cy, sy = np.cos(yaw), np.sin(yaw)
        lift = f.gravity + a_z
        ax_body = a_xy[:, 0] * cy + a_xy[:, 1] * sy
        ay_body = -a_xy[:, 0] * sy + a_xy[:, 1] * cy
        pitch_ref = np.clip(np.arctan2(ax_body, lift), -self.max_tilt, self.max_tilt)
        roll_ref = np.clip(np.arctan2(-ay_body * np.cos(pitch_ref), lift), -self.max_tilt, self.max_tilt)
        collective = f.mass * lift / (np.cos(roll) * np.cos(pitch))

        e_att = np.stack([roll_ref - roll, pitch_ref - pitch,
                          np.mod(yaw_ref - yaw + np.pi, 2 * np.pi) - np.pi], axis=1)
        integ[:, 3:] = np.clip(integ[:, 3:] + e_att * dt, -self.integrator_limit[3:], self.integrator_limit[3:])
        torque = f.inertia * (c.attitude_kp * e_att + c.attitude_ki * integ[:, 3:] - c.attitude_kd * state.rates)

        wrench = np.concatenate([collective[:, None], torque], axis=1)
        rotor_thrust = np.clip(wrench @ self.allocation.T, 0.0, self.max_rotor_thrust)
        speed = np.sqrt(rotor_thrust / m.thrust_coefficient)
        # Nominal steady state of eq 5-6: K_e i = T_load + D_f w + T_f, v = R i + K_e w.
        current = (m.load_torque(speed) + m.viscous_friction * speed + m.static_friction) / m.back_emf
        voltage = m.resistance * current + m.back_emf * speed
        return np.minimum(voltage, state.terminal_voltage[:, None])
