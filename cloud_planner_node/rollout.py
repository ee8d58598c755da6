"""The prediction loop of paper 5.2 (eq 14), compiled: M sampled vehicles flown to the end of a plan.

One call runs every step of every sample: reference lookup, the cascaded controller, Dryden gusts, the
octocopter model (the simulator's own per-vehicle functions, uav_sim_node.control.control_vehicle and
uav_sim_node.vehicle.step_vehicle), the pack protection and the landing rule of the simulator's Flight,
and records positions, SoC and terminal voltage every ``stride`` steps. Samples are independent, so the
loop over them runs on all cores; the turbulence noise is a counter-based hash of (seed, sample, step),
so the result does not depend on the number of threads or on the order they run in.
"""
from __future__ import annotations

import numba
import numpy as np

from uav_sim_node.control import control_vehicle
from uav_sim_node.vehicle import FAST, step_vehicle

FLYING, COMPLETED, POWER_LOST, LOST_CONTROL, HORIZON = 0, 1, 2, 3, 4
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)


@numba.njit(cache=True)
def _mix(z):
    """splitmix64's finaliser: a bijective scramble of a 64-bit counter."""
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@numba.njit(cache=True)
def _normal_pair(seed, sample, counter):
    """Two independent standard normals for (seed, sample, counter), by Box-Muller."""
    base = _mix(seed ^ _mix(np.uint64(sample) * _GOLDEN + np.uint64(counter)))
    u1 = ((base >> np.uint64(11)) + np.uint64(1)) * (1.0 / 9007199254740993.0)
    u2 = (_mix(base) >> np.uint64(11)) * (1.0 / 9007199254740992.0)
    r = np.sqrt(-2.0 * np.log(u1))
    return r * np.cos(2.0 * np.pi * u2), r * np.sin(2.0 * np.pi * u2)


@numba.njit(cache=True, fastmath=FAST, parallel=True)
def rollout(pos, vel, eul, rates, omega, soc, i_d, v_term, i_pack, q_drawn, integ,   # state (M, ...), updated
            r_eq, d_f, t_f, capacity, r0,                                           # degradation (M, ...)
            table, table_dt, traj_index, traj_length, t_start, yaw_ref, lands,      # references
            gust, gust_ad, gust_noise, gust_out, wind_nominal, seed,                # turbulence (M, 5) ...
            dt, steps, stride, cutoff_voltage, cutoff_hold, max_tilt,
            model_c, control_c,
            rec_pos, rec_soc, rec_voltage, status, end_step):                       # outputs
    n_motors = omega.shape[1]
    for n in numba.prange(pos.shape[0]):
        u = np.empty((1, n_motors))
        ref = np.empty((3, 1, 3))
        wind = np.empty((1, 3))
        f_spec, v_out, i_out, touchdown = np.empty((1, 3)), np.empty((1, n_motors)), np.empty((1, n_motors)), np.empty(1)
        x_next = np.empty(gust.shape[1])
        z = np.empty(gust.shape[1] + 1)
        below = 0.0
        power = True
        status[n] = FLYING
        end_step[n] = steps
        k_traj, last = traj_index[n], traj_length[traj_index[n]] - 1
        for k in range(steps):
            # Reference of the plan at this sample's time along it, held at the end (ReferenceBank).
            s = max((t_start[n] + k * dt) / table_dt, 0.0)
            i0 = min(int(s), last)
            i1 = min(i0 + 1, last)
            w = min(max(s - i0, 0.0), 1.0)
            for j in range(3):
                for c in range(3):
                    ref[j, 0, c] = table[k_traj, i0, 3 * j + c] * (1.0 - w) + table[k_traj, i1, 3 * j + c] * w
            at_end = lands[k_traj] and s >= last and pos[n, 2] <= 0.05
            control_vehicle(0, pos[n:n + 1], vel[n:n + 1], eul[n:n + 1], rates[n:n + 1], integ[n:n + 1],
                            v_term[n:n + 1], ref[0], ref[1], ref[2], yaw_ref[n:n + 1], dt, control_c, u)
            if not power or at_end:
                for i in range(n_motors):
                    u[0, i] = 0.0
            # Dryden forming filters, exact discretisation (uav_sim_node.wind.DrydenTurbulence).
            for j in range(0, z.shape[0], 2):
                z[j], z[j + 1] = _normal_pair(seed, n, k * z.shape[0] + j)
            for i in range(x_next.shape[0]):
                acc = 0.0
                for j in range(x_next.shape[0]):
                    acc += gust_ad[i, j] * gust[n, j] + gust_noise[i, j] * z[j]
                x_next[i] = acc
            for c in range(3):
                acc = wind_nominal[c]
                for j in range(x_next.shape[0]):
                    acc += gust_out[c, j] * x_next[j]
                wind[0, c] = acc
            gust[n, :] = x_next
            step_vehicle(0, pos[n:n + 1], vel[n:n + 1], eul[n:n + 1], rates[n:n + 1], omega[n:n + 1],
                         soc[n:n + 1], i_d[n:n + 1], v_term[n:n + 1], i_pack[n:n + 1], q_drawn[n:n + 1],
                         r_eq[n:n + 1], d_f[n:n + 1], t_f[n:n + 1], capacity[n:n + 1], r0[n:n + 1],
                         u, wind, dt, model_c, f_spec, v_out, i_out, touchdown)
            # The simulator's rules (uav_sim_node.flight): pack protection, landing, loss of control.
            if power:
                below = below + dt if v_term[n] < cutoff_voltage else 0.0
                if below >= cutoff_hold:
                    power = False
            if k % stride == 0:
                r = k // stride
                for c in range(3):
                    rec_pos[n, r, c] = pos[n, c]
                rec_soc[n, r] = soc[n]
                rec_voltage[n, r] = v_term[n]
            if abs(eul[n, 0]) > max_tilt or abs(eul[n, 1]) > max_tilt:
                status[n], end_step[n] = LOST_CONTROL, k
                break
            if not power and pos[n, 2] <= 0.0:
                status[n], end_step[n] = POWER_LOST, k
                break
            if at_end and vel[n, 0] ** 2 + vel[n, 1] ** 2 + vel[n, 2] ** 2 < 0.09:
                status[n], end_step[n] = COMPLETED, k
                break
        if status[n] == FLYING:
            status[n] = HORIZON
        # hold the last recorded values after the sample's end
        r_end = end_step[n] // stride
        for r in range(r_end + 1, rec_pos.shape[1]):
            for c in range(3):
                rec_pos[n, r, c] = pos[n, c]
            rec_soc[n, r] = soc[n]
            rec_voltage[n, r] = v_term[n]
