"""The prediction loop of paper 5.2 (eq 14), compiled: M sampled vehicles flown to the end of a plan.

One call runs every step of every sample: reference lookup, the simulator's cascaded controller and
octocopter model over the whole batch (uav_model.control.control_batch, uav_model.vehicle.step_batch),
Dryden gusts, the navigation error the vehicle flies with (uav_sim_node.navigation_solution: the
horizontal loops close on truth plus that error, here a first-order Gauss-Markov process stepped every
``stride`` steps), and the simulator's rules (pack protection, landing, loss of control, as in
uav_sim_node.flight); positions, SoC and terminal voltage are recorded every ``stride`` steps and frozen
once a sample has ended. The turbulence and navigation noise is a counter-based hash of (seed, sample,
step), so a sample's draws do not depend on how many other samples run beside it.
"""
from __future__ import annotations

import numba
import numpy as np

from uav_model.control import control_batch
from uav_model.vehicle import FAST, step_batch

FLYING, COMPLETED, POWER_LOST, LOST_CONTROL, HORIZON = 0, 1, 2, 3, 4
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)


@numba.njit(cache=True)
def _mix(z):
    """splitmix64's finaliser: a bijective scramble of a 64-bit counter."""
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@numba.njit(cache=True)
def normal_pair(seed, sample, counter):
    """Two independent standard normals for (seed, sample, counter), by Box-Muller."""
    base = _mix(np.uint64(seed) ^ _mix(np.uint64(sample) * _GOLDEN + np.uint64(counter)))
    u1 = ((base >> np.uint64(11)) + np.uint64(1)) * (1.0 / 9007199254740993.0)
    u2 = (_mix(base) >> np.uint64(11)) * (1.0 / 9007199254740992.0)
    r = np.sqrt(-2.0 * np.log(u1))
    return r * np.cos(2.0 * np.pi * u2), r * np.sin(2.0 * np.pi * u2)


@numba.njit(cache=True, fastmath=FAST)
def rollout(pos, vel, eul, rates, omega, soc, i_d, v_term, i_pack, q_drawn, integ,   # state (M, ...), updated
            r_eq, d_f, t_f, capacity, r0,                                           # degradation (M, ...)
            table, table_dt, traj_index, traj_length, t_start, yaw_ref, lands,      # references
            gust, gust_ad, gust_noise, gust_out, wind_nominal, seed,                # turbulence
            nav_err, nav_decay, nav_drive, nav_seed,                                # navigation error
            dt, steps, stride, cutoff_voltage, cutoff_hold, max_tilt,               # rules
            model_c, control_c,                                                     # model constants
            rec_pos, rec_soc, rec_voltage, status, end_step):                       # outputs
    m, n_motors, n_gust = pos.shape[0], omega.shape[1], gust.shape[1]
    p_ref, v_ref, a_ref = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
    nav_pos, nav_vel, xi = np.empty((m, 3)), np.empty((m, 3)), np.empty(4)
    u, wind = np.empty((m, n_motors)), np.empty((m, 3))
    f_spec, v_out, i_out, touchdown = np.empty((m, 3)), np.empty((m, n_motors)), np.empty((m, n_motors)), np.empty(m)
    x_next, z = np.empty(n_gust), np.empty(n_gust + n_gust % 2)
    below, power, at_end = np.zeros(m), np.ones(m, dtype=np.bool_), np.zeros(m, dtype=np.bool_)
    status[:] = FLYING
    end_step[:] = steps
    flying = m
    for k in range(steps):
        if flying == 0:
            break
        # Reference of each sample's plan at its time along it, held at the end (trajectory.ReferenceBank).
        for n in range(m):
            j_traj, last = traj_index[n], traj_length[traj_index[n]] - 1
            s = max((t_start[n] + k * dt) / table_dt, 0.0)
            i0 = min(int(s), last)
            i1 = min(i0 + 1, last)
            w = min(max(s - i0, 0.0), 1.0)
            for c in range(3):
                p_ref[n, c] = table[j_traj, i0, c] * (1.0 - w) + table[j_traj, i1, c] * w
                v_ref[n, c] = table[j_traj, i0, 3 + c] * (1.0 - w) + table[j_traj, i1, 3 + c] * w
                a_ref[n, c] = table[j_traj, i0, 6 + c] * (1.0 - w) + table[j_traj, i1, 6 + c] * w
            at_end[n] = lands[j_traj] and s >= last and pos[n, 2] <= 0.05
            # The navigation solution: e <- a e + drive xi every stride steps, e = (x, y, vx, vy) error.
            if k > 0 and k % stride == 0:
                xi[0], xi[1] = normal_pair(nav_seed, n, 2 * (k // stride))  # by record: the same at any dt
                xi[2], xi[3] = normal_pair(nav_seed, n, 2 * (k // stride) + 1)
                for i in range(4):
                    acc = nav_decay * nav_err[n, i]
                    for j in range(i + 1):
                        acc += nav_drive[i, j] * xi[j]
                    nav_err[n, i] = acc
            for c in range(3):
                nav_pos[n, c], nav_vel[n, c] = pos[n, c], vel[n, c]
            for c in range(2):
                nav_pos[n, c] += nav_err[n, c]
                nav_vel[n, c] += nav_err[n, 2 + c]
        control_batch(nav_pos, nav_vel, eul, rates, integ, v_term, p_ref, v_ref, a_ref, yaw_ref, dt, u, *control_c)
        for n in range(m):
            if not power[n] or at_end[n] or status[n] != FLYING:
                u[n, :] = 0.0
            # Dryden forming filters, exact discretisation (uav_model.wind.DrydenTurbulence).
            for j in range(0, z.shape[0], 2):
                z[j], z[j + 1] = normal_pair(seed, n, k * z.shape[0] + j)
            for i in range(n_gust):
                acc = 0.0
                for j in range(n_gust):
                    acc += gust_ad[i, j] * gust[n, j] + gust_noise[i, j] * z[j]
                x_next[i] = acc
            for c in range(3):
                acc = wind_nominal[c]
                for j in range(n_gust):
                    acc += gust_out[c, j] * x_next[j]
                wind[n, c] = acc
            gust[n, :] = x_next
        step_batch(pos, vel, eul, rates, omega, soc, i_d, v_term, i_pack, q_drawn, r_eq, d_f, t_f, capacity, r0,
                   u, wind, dt, f_spec, v_out, i_out, touchdown, *model_c)
        # The simulator's rules (uav_sim_node.flight): pack protection, landing, loss of control.
        for n in range(m):
            if status[n] != FLYING:
                continue
            if power[n]:
                below[n] = below[n] + dt if v_term[n] < cutoff_voltage else 0.0
                power[n] = below[n] < cutoff_hold
            if k % stride == 0:
                r = k // stride
                for c in range(3):
                    rec_pos[n, r, c] = pos[n, c]
                rec_soc[n, r] = soc[n]
                rec_voltage[n, r] = v_term[n]
            ended = FLYING
            if abs(eul[n, 0]) > max_tilt or abs(eul[n, 1]) > max_tilt:
                ended = LOST_CONTROL
            elif not power[n] and pos[n, 2] <= 0.0:
                ended = POWER_LOST
            elif at_end[n] and vel[n, 0] ** 2 + vel[n, 1] ** 2 + vel[n, 2] ** 2 < 0.09:
                ended = COMPLETED
            if ended != FLYING:
                status[n], end_step[n] = ended, k
                flying -= 1
                for r in range(k // stride + 1, rec_pos.shape[1]):  # frozen from here on
                    for c in range(3):
                        rec_pos[n, r, c] = pos[n, c]
                    rec_soc[n, r] = soc[n]
                    rec_voltage[n, r] = v_term[n]
    for n in range(m):
        if status[n] == FLYING:
            status[n] = HORIZON
