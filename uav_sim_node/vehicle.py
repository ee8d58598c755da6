"""The octocopter of paper section 4, batched over N vehicles: one model for simulator and predictor.

Every array carries the vehicle index first, so the single simulated vehicle is the case N = 1 and the
cloud's Monte Carlo prediction runs the very same equations over thousands of samples.

- Rigid body by Newton-Euler (eq 1), ZYX Euler angles, ENU world and FLU body frames (REP-103).
- Eight rotors, thrust c_T w^2 and reaction torque T_load(w) ~ c_Q w^2 (eq 2).
- Form drag on the air-relative velocity, per body axis with its reference area (eq 3).
- BLDC motors (eq 5-6), integrated by exponential Euler, exact for the linearised motor, so the
  13 ms electro-mechanical time constant is stable at the 5 ms step and at coarser predictor steps.
- Li-Po pack by the equivalent circuit (eq 7-9); the ideal ESC conserves power, so the pack current I
  solves V_term(I) I = sum_i v_i i_i with V_term = V_ocv(SoC) - R_d i_d - R_0 I (a quadratic).
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from .params import VehicleParams


@dataclass
class Degradation:
    """Component parameters that degrade (paper 4.5), per vehicle."""

    motor_resistance: np.ndarray  # (N, 8) R_eq [ohm]
    motor_viscous: np.ndarray     # (N, 8) D_f [N m s/rad]
    motor_static: np.ndarray      # (N, 8) T_f [N m]
    capacity: np.ndarray          # (N,) Q [A s]
    r0: np.ndarray                # (N,) [ohm]

    @classmethod
    def nominal(cls, params: VehicleParams, n: int) -> "Degradation":
        m, b = params.motors, params.battery
        ones = np.ones((n, m.count))
        return cls(ones * m.resistance, ones * m.viscous_friction, ones * m.static_friction,
                   np.full(n, b.capacity), np.full(n, b.r0))

    def copy(self) -> "Degradation":
        return Degradation(**{f.name: getattr(self, f.name).copy() for f in fields(self)})


@dataclass
class VehicleState:
    """Dynamic state of N vehicles (SI units, ENU world, FLU body)."""

    position: np.ndarray          # (N, 3) [m]
    velocity: np.ndarray          # (N, 3) [m/s]
    euler: np.ndarray             # (N, 3) roll, pitch, yaw [rad]
    rates: np.ndarray             # (N, 3) body rates p, q, r [rad/s]
    motor_speed: np.ndarray       # (N, 8) [rad/s]
    soc: np.ndarray               # (N,) state of charge [1] (eq 7)
    diffusion_current: np.ndarray  # (N,) i_d [A] (eq 8)
    terminal_voltage: np.ndarray  # (N,) V_out [V] (eq 9)
    pack_current: np.ndarray      # (N,) [A], positive discharging
    charge_drawn: np.ndarray      # (N,) integral of pack current [A s]
    integrator: np.ndarray        # (N, 6) controller integrals: x, y, z [m s], roll, pitch, yaw [rad s]

    @classmethod
    def at_rest(cls, params: VehicleParams, position: np.ndarray, yaw: np.ndarray | float = 0.0,
                soc: np.ndarray | float = 1.0) -> "VehicleState":
        """Vehicles standing still with motors off at ``position`` (N, 3)."""
        position = np.atleast_2d(np.asarray(position, dtype=float)).copy()
        n = len(position)
        euler = np.zeros((n, 3))
        euler[:, 2] = yaw
        soc = np.broadcast_to(np.asarray(soc, dtype=float), (n,)).copy()
        return cls(position, np.zeros((n, 3)), euler, np.zeros((n, 3)), np.zeros((n, params.motors.count)),
                   soc, np.zeros(n), params.battery.ocv(soc), np.zeros(n), np.zeros(n), np.zeros((n, 6)))

    def copy(self) -> "VehicleState":
        return VehicleState(**{f.name: getattr(self, f.name).copy() for f in fields(self)})

    def take(self, index: np.ndarray) -> "VehicleState":
        """The vehicles at ``index`` (fancy indexing, so also repetition for sampling)."""
        return VehicleState(**{f.name: getattr(self, f.name)[index] for f in fields(self)})

    def __len__(self) -> int:
        return len(self.position)


@dataclass
class StepOutput:
    """What the sensors see of one step, per vehicle."""

    specific_force: np.ndarray  # (N, 3) accelerometer truth in base_link [m/s^2]
    motor_voltage: np.ndarray   # (N, 8) averaged voltage applied [V]
    motor_current: np.ndarray   # (N, 8) [A]
    touchdown_speed: np.ndarray  # (N,) vertical speed at ground contact this step, 0 otherwise [m/s]


def rotation_matrix(euler: np.ndarray) -> np.ndarray:
    """R_be(phi, theta, psi) = Rz(psi) Ry(theta) Rx(phi): base_link to map, shape (N, 3, 3)."""
    cr, sr = np.cos(euler[:, 0]), np.sin(euler[:, 0])
    cp, sp = np.cos(euler[:, 1]), np.sin(euler[:, 1])
    cy, sy = np.cos(euler[:, 2]), np.sin(euler[:, 2])
    r = np.empty((len(euler), 3, 3))
    r[:, 0, 0] = cy * cp
    r[:, 0, 1] = cy * sp * sr - sy * cr
    r[:, 0, 2] = cy * sp * cr + sy * sr
    r[:, 1, 0] = sy * cp
    r[:, 1, 1] = sy * sp * sr + cy * cr
    r[:, 1, 2] = sy * sp * cr - cy * sr
    r[:, 2, 0] = -sp
    r[:, 2, 1] = cp * sr
    r[:, 2, 2] = cp * cr
    return r


def euler_rates(euler: np.ndarray, rates: np.ndarray) -> np.ndarray:
    """Eq 13: Euler angle rates from body rates, shape (N, 3)."""
    sr, cr = np.sin(euler[:, 0]), np.cos(euler[:, 0])
    tp, cp = np.tan(euler[:, 1]), np.cos(euler[:, 1])
    p, q, r = rates[:, 0], rates[:, 1], rates[:, 2]
    return np.stack([p + (q * sr + r * cr) * tp, q * cr - r * sr, (q * sr + r * cr) / cp], axis=1)


class OctocopterModel:
    """Equations of motion of the octocopter; :meth:`step` advances N vehicles in place."""

    def __init__(self, params: VehicleParams):
        self.params = params
        f, m = params.frame, params.motors
        self.motor_xy = params.motor_xy
        self.spin = m.spin.astype(float)
        self.inertia = f.inertia
        self.drag_gain = 0.5 * f.air_density * f.drag_coefficient * f.drag_area  # (3,)

    def step(self, state: VehicleState, degradation: Degradation, voltage_command: np.ndarray,
             wind: np.ndarray, dt: float) -> StepOutput:
        """Advance all vehicles by ``dt`` under the motor voltage commands (N, 8) and wind (N, 3)."""
        p = self.params
        m, f, b = p.motors, p.frame, p.battery
        s = state

        # ESC: the averaged motor voltage cannot exceed the pack's terminal voltage (eq 6).
        v = np.clip(voltage_command, 0.0, s.terminal_voltage[:, None])
        w = s.motor_speed
        r_eq = degradation.motor_resistance
        i_free = (v - m.back_emf * w) / r_eq
        current = np.clip(i_free, 0.0, m.current_limit)  # no regeneration; ESC current limit
        linear = (i_free > 0.0) & (i_free < m.current_limit)
        load = m.load_torque(w)
        # Eq 5 by exponential Euler on the motor linearised about w.
        accel = (m.back_emf * current - load - degradation.motor_viscous * w - degradation.motor_static) / m.inertia
        decay = (np.where(linear, m.back_emf**2 / r_eq, 0.0) + m.load_torque_slope(w)
                 + degradation.motor_viscous) / m.inertia
        phi = -np.expm1(-decay * dt) / decay
        s.motor_speed = np.maximum(w + accel * phi, 0.0)

        # Eq 7-9: pack current from the electrical power the motors draw.
        power = np.sum((m.back_emf * w + r_eq * current) * current, axis=1)
        emf = b.ocv(s.soc) - b.rd * s.diffusion_current
        disc = np.maximum(emf**2 - 4.0 * degradation.r0 * power, 0.0)
        pack_current = 2.0 * power / (emf + np.sqrt(disc))
        s.pack_current = pack_current
        s.terminal_voltage = emf - degradation.r0 * pack_current
        s.soc = s.soc - pack_current * dt / degradation.capacity
        s.diffusion_current = s.diffusion_current + (pack_current - s.diffusion_current) * (
            -np.expm1(-dt / (b.rd * b.cd)))
        s.charge_drawn = s.charge_drawn + pack_current * dt

        # Eq 2: rotor thrust and reaction torques (about body z, against each rotor's spin).
        thrust = m.thrust_coefficient * w**2
        torque = np.stack([thrust @ self.motor_xy[:, 1], -(thrust @ self.motor_xy[:, 0]),
                           -(load @ self.spin)], axis=1)

        # Eq 3: form drag on the air-relative velocity, per body axis.
        rot = rotation_matrix(s.euler)
        v_air_body = np.einsum("nji,nj->ni", rot, s.velocity - wind)
        drag_body = -self.drag_gain * np.abs(v_air_body) * v_air_body
        force_body = drag_body
        force_body[:, 2] += thrust.sum(axis=1)
        # Eq 1 in the world frame: m a = R F_b - m g e_z.
        accel_world = np.einsum("nij,nj->ni", rot, force_body) / f.mass
        accel_world[:, 2] -= f.gravity

        j = self.inertia
        jw = s.rates * j
        rate_dot = (torque - np.cross(s.rates, jw)) / j
        v_old = s.velocity
        s.velocity = v_old + accel_world * dt
        s.position = s.position + s.velocity * dt
        s.euler = s.euler + euler_rates(s.euler, s.rates) * dt
        s.euler[:, 2] = np.mod(s.euler[:, 2] + np.pi, 2 * np.pi) - np.pi
        s.rates = s.rates + rate_dot * dt

        # Ground: a vehicle at or below z = 0 moving down comes to rest level.
        ground = (s.position[:, 2] <= 0.0) & (s.velocity[:, 2] <= 0.0)
        touchdown = np.where(ground, -s.velocity[:, 2], 0.0)
        if ground.any():
            s.position[ground, 2] = 0.0
            s.velocity[ground] = 0.0
            s.rates[ground] = 0.0
            s.euler[ground, :2] = 0.0
        accel_eff = (s.velocity - v_old) / dt
        accel_eff[:, 2] += f.gravity
        specific_force = np.einsum("nji,nj->ni", rot, accel_eff)
        return StepOutput(specific_force, v, current, touchdown)
