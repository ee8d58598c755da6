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

The step is one compiled loop over the vehicles (numba): the cloud runs it for thousands of samples per
decision, and a fused loop does in one pass what array code does in some hundred passes over memory.
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numba
import numpy as np

from .airframe import RPM_PER_RAD_S, VehicleParams

# Reassociation and fused multiply-add, but NaN and infinity keep their IEEE meaning.
FAST = {"nsz", "arcp", "contract", "afn", "reassoc"}


@dataclass
class Degradation:
    """Component parameters that degrade (paper 4.5), per vehicle.

    ``r0`` rises by ``r0_rate`` while the kernel's time is before ``r0_rise_end`` (batch_flight.fly): the
    cloud's samples fly on a rise of the pack's resistance the estimator sees (cloud_planner_node.prediction).
    The simulator's truth changes its parameters from outside instead (uav_model.scenario's faults), with
    no rise.
    """

    motor_resistance: np.ndarray  # (N, 8) R_eq [ohm]
    motor_viscous: np.ndarray     # (N, 8) D_f [N m s/rad]
    motor_static: np.ndarray      # (N, 8) T_f [N m]
    capacity: np.ndarray          # (N,) Q [A s]
    r0: np.ndarray                # (N,) [ohm]
    r0_rate: np.ndarray | None = None      # (N,) [ohm/s]; None: zeros
    r0_rise_end: np.ndarray | None = None  # (N,) kernel time the rise stops at [s]; None: zeros

    def __post_init__(self) -> None:
        n = len(self.r0)
        self.r0_rate = np.zeros(n) if self.r0_rate is None else np.ascontiguousarray(self.r0_rate, dtype=float)
        self.r0_rise_end = (np.zeros(n) if self.r0_rise_end is None
                            else np.ascontiguousarray(self.r0_rise_end, dtype=float))

    @classmethod
    def nominal(cls, params: VehicleParams, n: int) -> "Degradation":
        m, b = params.motors, params.battery
        ones = np.ones((n, m.count))
        return cls(ones * m.resistance, ones * m.viscous_friction, ones * m.static_friction,
                   np.full(n, b.capacity), np.full(n, b.r0))

    def copy(self) -> "Degradation":
        return Degradation(**{f.name: getattr(self, f.name).copy() for f in fields(self)})

    def take(self, index: np.ndarray) -> "Degradation":
        """The vehicles at ``index`` (fancy indexing, so also repetition)."""
        return Degradation(**{f.name: getattr(self, f.name)[index] for f in fields(self)})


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


@numba.njit(cache=True, fastmath=FAST)
def rotation_entries(cr, sr, cp, sp, cy, sy):
    """Row-major entries of R_be = Rz(psi) Ry(theta) Rx(phi), base_link to map, from the cosines and
    sines of roll, pitch and yaw."""
    return (cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
            sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
            -sp, cp * sr, cp * cr)


@numba.njit(cache=True, fastmath=FAST)
def _rotation_of(euler):
    """:func:`rotation_entries` of one attitude (roll, pitch, yaw) [rad]."""
    return rotation_entries(np.cos(euler[0]), np.sin(euler[0]), np.cos(euler[1]), np.sin(euler[1]),
                            np.cos(euler[2]), np.sin(euler[2]))


@numba.njit(cache=True, fastmath=FAST)
def field_in_body(euler, field_map):
    """A field fixed in the map (the Earth's magnetic field: the magnetometer's truth) as base_link sees it,
    R_be^T m, for each row (roll, pitch, yaw) of ``euler`` (N, 3); in the unit of ``field_map``."""
    out = np.empty((euler.shape[0], 3))
    for n in range(euler.shape[0]):
        r = _rotation_of(euler[n])
        for c in range(3):
            out[n, c] = r[c] * field_map[0] + r[3 + c] * field_map[1] + r[6 + c] * field_map[2]
    return out


@numba.njit(cache=True, fastmath=FAST)
def euler_rate_entries(cr, sr, cp, sp, p, q, r):
    """Eq 13: (phi, theta, psi) rates from body rates, given cos/sin of roll and pitch."""
    return p + (q * sr + r * cr) * sp / cp, q * cr - r * sr, (q * sr + r * cr) / cp


_LN2_HI, _LN2_LO = 6.93147180369123816490e-01, 1.90821492927058770002e-10  # ln 2 split (fdlibm)
_TWO_TO_MINUS = 2.0 ** -np.arange(64.0)  # 2^-k, exact
_EXPM1_TAYLOR = 1.0 / np.cumprod(np.arange(2.0, 14.0))[::-1]  # 1/13! .. 1/2!, Horner's order


@numba.njit(cache=True, fastmath=FAST, inline="always")
def one_minus_exp(x):
    """1 - e^-x for x >= 0 (``-np.expm1(-x)``, within an ulp), in arithmetic the compiler inlines.

    Cody-Waite: e^-x = 2^-k e^r with k = round(x / ln 2) and |r| <= ln(2) / 2, so that
    1 - e^-x = (1 - 2^-k) - 2^-k expm1(r), expm1(r) by its Taylor series to r^13 (truncation < 1e-17)
    and 1 - 2^-k exact. From x = 40 on, e^-x is below half an ulp of 1; a NaN stays NaN.
    """
    if not x < 40.0:
        return 1.0 if x >= 40.0 else x
    k = np.floor(x / _LN2_HI + 0.5)
    r = (k * _LN2_HI - x) + k * _LN2_LO
    p = _EXPM1_TAYLOR[0]
    for c in _EXPM1_TAYLOR[1:]:
        p = p * r + c
    scale = _TWO_TO_MINUS[int(k)]
    return (1.0 - scale) - scale * ((p * r + 1.0) * r)


@numba.njit(cache=True, fastmath=FAST)
def attitude_trig(eul, active, trig):
    """cos and sin of roll, pitch and yaw of the ``active`` rows into ``trig`` (N, 6): the one evaluation
    a step's controller and model share."""
    for n in range(eul.shape[0]):
        if active[n]:
            for c in range(3):
                trig[n, 2 * c], trig[n, 2 * c + 1] = np.cos(eul[n, c]), np.sin(eul[n, c])


@numba.njit(cache=True, fastmath=FAST, inline="always")
def wrap_angle(a):
    """``a`` [rad] wrapped into [-pi, pi)."""
    return a - 2.0 * np.pi * np.floor((a + np.pi) / (2.0 * np.pi))


@numba.njit(cache=True, fastmath=FAST)
def _rotation_batch(euler: np.ndarray) -> np.ndarray:
    out = np.empty((euler.shape[0], 3, 3))
    for n in range(euler.shape[0]):
        e = _rotation_of(euler[n])
        for k in range(9):
            out[n, k // 3, k % 3] = e[k]
    return out


def rotation_matrix(euler: np.ndarray) -> np.ndarray:
    """R_be(phi, theta, psi) = Rz(psi) Ry(theta) Rx(phi): base_link to map, shape (N, 3, 3)."""
    return _rotation_batch(np.ascontiguousarray(euler, dtype=float))


@numba.njit(cache=True, fastmath=FAST)
def _ocv(coefficients: np.ndarray, cells: float, soc: float) -> float:
    """Pack open-circuit voltage by Horner's rule on the clipped SoC (params.BatteryParams.ocv)."""
    s = min(max(soc, 0.0), 1.0)
    v = coefficients[0]
    for c in coefficients[1:]:
        v = v * s + c
    return cells * v


@numba.njit(cache=True, fastmath=FAST)
def step_batch(pos, vel, eul, rates, omega, soc, i_d, v_term, i_pack, q_drawn,       # state, updated
               r_eq, d_f, t_f, capacity, r0,                                           # degradation
               u, wind, trig, dt,                                                      # inputs
               f_spec, v_out, i_out, touchdown, active,                                # outputs, rows
               k_e, i_max, j_m, lt_a, lt_b, rpm, c_t, motor_xy, spin,                  # motors ...
               ocv_c, cells, rd, diffusion_time, inertia, drag, mass, g):              # pack, frame
    """Advance the vehicles of the arrays whose ``active`` is set by ``dt``; ``trig`` holds their attitude's
    cosines and sines (:func:`attitude_trig`); the constants are ``OctocopterModel.constants``."""
    n_motors = omega.shape[1]
    diffusion_decay = -np.expm1(-dt / diffusion_time)
    for n in range(pos.shape[0]):
        if not active[n]:
            continue
        # ESC and motors (eq 5-6): averaged voltage limited by the pack, exponential Euler on w.
        power = 0.0
        thrust_sum = tau_x = tau_y = tau_z = 0.0
        for i in range(n_motors):
            w = omega[n, i]
            v = min(max(u[n, i], 0.0), v_term[n])
            conductance = 1.0 / r_eq[n, i]
            i_free = (v - k_e * w) * conductance
            current = min(max(i_free, 0.0), i_max)  # no regeneration; ESC current limit
            load = max((lt_a * w * rpm + lt_b) * w * rpm, 0.0)
            slope = max(2.0 * lt_a * w * rpm + lt_b, 0.0) * rpm
            accel = (k_e * current - load - d_f[n, i] * w - t_f[n, i]) / j_m
            decay = slope + d_f[n, i]
            if 0.0 < i_free < i_max:
                decay += k_e * k_e * conductance
            decay /= j_m
            phi = one_minus_exp(decay * dt) / decay if decay * dt > 1e-12 else dt  # -> dt as decay -> 0
            omega[n, i] = max(w + accel * phi, 0.0)
            power += (k_e * w + r_eq[n, i] * current) * current
            thrust = c_t * w * w  # eq 2
            thrust_sum += thrust
            tau_x += thrust * motor_xy[i, 1]
            tau_y -= thrust * motor_xy[i, 0]
            tau_z -= load * spin[i]
            v_out[n, i] = v
            i_out[n, i] = current
        # Pack (eq 7-9): the current that delivers the motors' electrical power.
        emf = _ocv(ocv_c, cells, soc[n]) - rd * i_d[n]
        current = 2.0 * power / (emf + np.sqrt(max(emf * emf - 4.0 * r0[n] * power, 0.0)))
        i_pack[n] = current
        v_term[n] = emf - r0[n] * current
        soc[n] -= current * dt / capacity[n]
        i_d[n] += (current - i_d[n]) * diffusion_decay
        q_drawn[n] += current * dt

        # Form drag on the air-relative velocity in base_link (eq 3), thrust along body z.
        cr, sr, cp, sp = trig[n, 0], trig[n, 1], trig[n, 2], trig[n, 3]
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = rotation_entries(cr, sr, cp, sp, trig[n, 4], trig[n, 5])
        ax, ay, az = vel[n, 0] - wind[n, 0], vel[n, 1] - wind[n, 1], vel[n, 2] - wind[n, 2]
        bx = r00 * ax + r10 * ay + r20 * az
        by = r01 * ax + r11 * ay + r21 * az
        bz = r02 * ax + r12 * ay + r22 * az
        fx = -drag[0] * abs(bx) * bx
        fy = -drag[1] * abs(by) * by
        fz = -drag[2] * abs(bz) * bz + thrust_sum
        # Newton-Euler (eq 1): translation in the map frame, rotation in base_link.
        acc = ((r00 * fx + r01 * fy + r02 * fz) / mass, (r10 * fx + r11 * fy + r12 * fz) / mass,
               (r20 * fx + r21 * fy + r22 * fz) / mass - g)
        p, q, r = rates[n, 0], rates[n, 1], rates[n, 2]
        jx, jy, jz = inertia[0], inertia[1], inertia[2]
        p_dot = (tau_x - (q * jz * r - r * jy * q)) / jx
        q_dot = (tau_y - (r * jx * p - p * jz * r)) / jy
        r_dot = (tau_z - (p * jy * q - q * jx * p)) / jz
        de = euler_rate_entries(cr, sr, cp, sp, p, q, r)
        v_old = (vel[n, 0], vel[n, 1], vel[n, 2])
        for k in range(3):
            vel[n, k] += acc[k] * dt
            pos[n, k] += vel[n, k] * dt
            eul[n, k] += de[k] * dt
        eul[n, 2] = wrap_angle(eul[n, 2])
        rates[n, 0] = p + p_dot * dt
        rates[n, 1] = q + q_dot * dt
        rates[n, 2] = r + r_dot * dt

        # Ground: a vehicle at or below z = 0 moving down comes to rest level.
        touchdown[n] = 0.0
        if pos[n, 2] <= 0.0 and vel[n, 2] <= 0.0:
            touchdown[n] = -vel[n, 2]
            pos[n, 2] = 0.0
            for k in range(3):
                vel[n, k] = 0.0
                rates[n, k] = 0.0
            eul[n, 0] = eul[n, 1] = 0.0
        # Accelerometer truth: the specific force of the step actually taken, in base_link.
        ex = (vel[n, 0] - v_old[0]) / dt
        ey = (vel[n, 1] - v_old[1]) / dt
        ez = (vel[n, 2] - v_old[2]) / dt + g
        f_spec[n, 0] = r00 * ex + r10 * ey + r20 * ez
        f_spec[n, 1] = r01 * ex + r11 * ey + r21 * ez
        f_spec[n, 2] = r02 * ex + r12 * ey + r22 * ez


class OctocopterModel:
    """Equations of motion of the octocopter; :meth:`step` advances N vehicles in place."""

    def __init__(self, params: VehicleParams):
        self.params = params
        f, m, b = params.frame, params.motors, params.battery
        self.motor_xy = np.ascontiguousarray(params.motor_xy)
        self.spin = m.spin.astype(float)
        self.inertia = np.asarray(f.inertia, dtype=float)
        self.drag_gain = 0.5 * f.air_density * f.drag_coefficient * f.drag_area  # (3,)
        lt_a, lt_b = m.load_torque_rpm
        # the trailing arguments of step_batch, in its order
        self.constants = (float(m.back_emf), float(m.current_limit), float(m.inertia), float(lt_a), float(lt_b),
                          RPM_PER_RAD_S, float(m.thrust_coefficient), self.motor_xy, self.spin,
                          np.asarray(b.ocv_coefficients, dtype=float), float(b.cells), float(b.rd),
                          float(b.rd * b.cd), self.inertia, np.asarray(self.drag_gain, dtype=float),
                          float(f.mass), float(f.gravity))

    def step(self, state: VehicleState, degradation: Degradation, voltage_command: np.ndarray,
             wind: np.ndarray, dt: float) -> StepOutput:
        """Advance all vehicles by ``dt`` under the motor voltage commands (N, 8) and wind (N, 3)."""
        s, d = state, degradation
        n, count = len(s), self.params.motors.count
        out = StepOutput(np.empty((n, 3)), np.empty((n, count)), np.empty((n, count)), np.empty(n))
        active, trig = np.ones(n, dtype=np.bool_), np.empty((n, 6))
        attitude_trig(s.euler, active, trig)
        step_batch(s.position, s.velocity, s.euler, s.rates, s.motor_speed, s.soc, s.diffusion_current,
                   s.terminal_voltage, s.pack_current, s.charge_drawn,
                   d.motor_resistance, d.motor_viscous, d.motor_static, d.capacity, d.r0,
                   np.ascontiguousarray(voltage_command, dtype=float),
                   np.ascontiguousarray(np.broadcast_to(wind, (n, 3)), dtype=float), trig, float(dt),
                   out.specific_force, out.motor_voltage, out.motor_current, out.touchdown_speed, active,
                   *self.constants)
        return out
