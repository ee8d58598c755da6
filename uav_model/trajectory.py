"""Reference trajectories: a cubic B-spline through the plan's waypoints flown at cruise speed.

The paper smooths the waypoint polyline with a cubic B-spline (1, 6.2) and flies it at a set cruise
speed (7). Here every interior waypoint gets two extra control points ``corner_radius`` either side of
it on the adjacent legs, so the clamped cubic B-spline is straight along the legs and rounds each corner
within that radius (convex-hull property: it never leaves the control polygon's hull). The curve is
re-parameterised by arc length and flown with a trapezoidal speed profile; take-off and landing are
vertical legs. The result is a table sampled at a fixed time step, which the single vehicle and the
batched predictor evaluate alike.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numba
import numpy as np
from scipy.interpolate import BSpline

from .airframe import TrajectoryParams


@dataclass(frozen=True)
class Trajectory:
    """A time-sampled reference: position, velocity and acceleration every ``dt`` seconds, ENU [m]."""

    dt: float
    position: np.ndarray       # (S, 3)
    velocity: np.ndarray       # (S, 3)
    acceleration: np.ndarray   # (S, 3)
    waypoint_times: np.ndarray  # (W,) time at which the curve passes closest to each plan waypoint [s]

    @property
    def duration(self) -> float:
        return (len(self.position) - 1) * self.dt

    @cached_property
    def _bank(self) -> "ReferenceBank":
        return ReferenceBank([self])

    def sample(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Reference (p, v, a) at times ``t`` after the start, held at the end."""
        return self._bank.sample(np.zeros(np.shape(t), dtype=int), t)


@numba.njit(cache=True, inline="always")
def reference_at(table, table_dt, offset, length, j, t, out, row):
    """Trajectory ``j`` of a bank at time ``t`` after its start, held at its end, into ``out[row]`` (9,).

    Linear interpolation between the table's samples; returns the sample index reached, unclamped.
    """
    s = max(t / table_dt, 0.0)
    last = length[j] - 1
    i0 = min(int(s), last)
    i1 = min(i0 + 1, last)
    w = min(max(s - i0, 0.0), 1.0)
    a, b = offset[j] + i0, offset[j] + i1
    for c in range(9):
        out[row, c] = table[a, c] * (1.0 - w) + table[b, c] * w
    return s


@numba.njit(cache=True)
def _sample_bank(table, table_dt, offset, length, index, t, out):
    for n in range(index.shape[0]):
        reference_at(table, table_dt, offset, length, index[n], t[n], out, n)


class ReferenceBank:
    """Several trajectories in one table, one after another, evaluated for many vehicles at once.

    ``table`` (sum of lengths, 9) holds position, velocity and acceleration; trajectory j is the rows
    ``offset[j]`` to ``offset[j] + length[j]``.
    """

    def __init__(self, trajectories: list[Trajectory]):
        dts = {t.dt for t in trajectories}
        if len(dts) != 1:
            raise ValueError(f"trajectories must share one sample time, got {sorted(dts)}")
        self.dt = dts.pop()
        self.trajectories = list(trajectories)
        self.length = np.array([len(t.position) for t in trajectories], dtype=np.int64)
        self.offset = np.concatenate([[0], np.cumsum(self.length)[:-1]]).astype(np.int64)
        self.duration = (self.length - 1) * self.dt
        self.table = np.concatenate([np.concatenate([t.position, t.velocity, t.acceleration], axis=1)
                                     for t in trajectories])

    def extended(self, trajectories: list[Trajectory]) -> "ReferenceBank":
        """This bank with ``trajectories`` added after its own (their indices follow on)."""
        return ReferenceBank(self.trajectories + list(trajectories))

    def sample(self, index: np.ndarray | int, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Trajectory ``index[n]`` at time ``t[n]``; returns three (..., 3) arrays (p, v, a)."""
        index, t = np.broadcast_arrays(np.asarray(index, dtype=np.int64), np.asarray(t, dtype=float))
        out = np.empty((index.size, 9))
        _sample_bank(self.table, float(self.dt), self.offset, self.length, np.ascontiguousarray(index.ravel()),
                     np.ascontiguousarray(t.ravel()), out)
        row = out.reshape(*index.shape, 9)
        return row[..., 0:3], row[..., 3:6], row[..., 6:9]


def control_polygon(waypoints: np.ndarray, corner_radius: float) -> np.ndarray:
    """Control points for the clamped cubic B-spline through ``waypoints`` (W, 3)."""
    w = np.asarray(waypoints, dtype=float)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(w, axis=0), axis=1) > 1e-6])
    w = w[keep]
    if len(w) < 2:
        return w
    pts = [w[0]]
    for i in range(1, len(w) - 1):
        a, b = w[i] - w[i - 1], w[i + 1] - w[i]
        la, lb = np.linalg.norm(a), np.linalg.norm(b)
        r = min(corner_radius, 0.4 * la, 0.4 * lb)
        pts += [w[i] - a / la * r, w[i], w[i] + b / lb * r]
    pts.append(w[-1])
    # Four collinear control points make a straight span: split every leg between corners in three,
    # so that each corner's rounding stays local to it.
    dense = [pts[0]]
    for a, b in zip(pts[:-1], pts[1:]):
        if np.linalg.norm(b - a) > 2.0 * corner_radius or len(pts) == 2:
            dense += [a + (b - a) / 3.0, a + 2.0 * (b - a) / 3.0]
        dense.append(b)
    return np.array(dense)


def bspline_path(waypoints: np.ndarray, corner_radius: float, resolution: float = 0.05) -> np.ndarray:
    """Dense points along the clamped cubic B-spline through ``waypoints``, about ``resolution`` apart."""
    ctrl = control_polygon(waypoints, corner_radius)
    if len(ctrl) < 2:
        return ctrl
    n = len(ctrl)
    # Chord-length knots keep the parameter speed even along legs of different length.
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(ctrl, axis=0), axis=1))])
    interior = np.convolve(chord[1:-1], np.ones(3) / 3.0, mode="valid") if n > 4 else np.array([])
    interior = interior / chord[-1]
    knots = np.concatenate([np.zeros(4), interior, np.ones(4)])
    spline = BSpline(knots, ctrl, 3)
    count = max(int(np.ceil(chord[-1] / resolution)) * 2, 16)
    return spline(np.linspace(0.0, 1.0, count))


def speed_profile(length: float, v_max: float, accel: float, v_start: float = 0.0) -> tuple[np.ndarray, float]:
    """Trapezoidal s(t) from speed ``v_start`` to rest over ``length``; returns (coefficient table, T).

    The table is evaluated by :func:`_profile_at`. Speeds are capped at ``v_max``.
    """
    v0 = min(v_start, v_max)
    d_acc = max(v_max**2 - v0**2, 0.0) / (2 * accel)
    d_dec = v_max**2 / (2 * accel)
    if d_acc + d_dec > length:  # triangular: peak speed below v_max
        v_peak = np.sqrt(max((2 * accel * length + v0**2) / 2.0, v0**2 / 2.0))
        v_peak = max(v_peak, v0)
        d_acc = (v_peak**2 - v0**2) / (2 * accel)
        d_dec = max(length - d_acc, 0.0)
        accel_dec = v_peak**2 / (2 * d_dec) if d_dec > 0 else accel
    else:
        v_peak = v_max
        accel_dec = accel
    t1 = (v_peak - v0) / accel
    t2 = t1 + (length - d_acc - d_dec) / v_peak if v_peak > 0 else t1
    t3 = t2 + (v_peak / accel_dec if accel_dec > 0 else 0.0)
    return np.array([v0, v_peak, accel, accel_dec, t1, t2, t3, d_acc, length - d_dec]), t3


def _profile_at(prof: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    v0, vp, a, ad, t1, t2, t3, s1, s2 = prof
    t = np.clip(t, 0.0, t3)
    s = np.where(t < t1, v0 * t + 0.5 * a * t**2,
                 np.where(t < t2, s1 + vp * (t - t1), s2 + vp * (t - t2) - 0.5 * ad * (t - t2) ** 2))
    v = np.where(t < t1, v0 + a * t, np.where(t < t2, vp, vp - ad * (t - t2)))
    acc = np.where(t < t1, a, np.where(t < t2, 0.0, -ad))
    return s, np.maximum(v, 0.0), acc


def _fly_path(points: np.ndarray, speed: float, accel: float, dt: float, v_start: float = 0.0):
    """Sample a dense polyline at time step ``dt`` with the trapezoidal speed profile."""
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    if arc[-1] < 1e-9:
        p = points[:1]
        return p, np.zeros_like(p), np.zeros_like(p), arc
    prof, total = speed_profile(arc[-1], speed, accel, v_start)
    t = np.arange(0.0, total + dt, dt)
    s, v, acc = _profile_at(prof, t)
    pos = np.stack([np.interp(s, arc, points[:, k]) for k in range(3)], axis=1)
    tangent = np.gradient(pos, axis=0)
    norm = np.linalg.norm(tangent, axis=1, keepdims=True)
    tangent = np.divide(tangent, norm, out=np.zeros_like(tangent), where=norm > 1e-12)
    vel = tangent * v[:, None]
    accel_vec = np.gradient(vel, dt, axis=0)
    return pos, vel, accel_vec, s


def plan_trajectory(waypoints: np.ndarray, cruise_speed: float, params: TrajectoryParams, *,
                    takeoff_from: np.ndarray | None = None, land: bool = False,
                    v_start: float = 0.0) -> Trajectory:
    """The reference of a plan: optional vertical take-off, the B-spline leg, optional vertical landing.

    ``waypoints`` (W, 3) are the plan's control waypoints at flight altitude. ``takeoff_from`` is the
    ground point below the first waypoint; ``land`` descends below the last waypoint to the ground.
    """
    waypoints = np.asarray(waypoints, dtype=float)
    dt = params.sample_time
    parts = []
    if takeoff_from is not None:
        climb = np.array([takeoff_from, waypoints[0]], dtype=float)
        parts.append(_fly_path(climb, params.climb_speed, params.accel, dt)[:3])
    path = bspline_path(waypoints, params.corner_radius)
    pos, vel, acc, _ = _fly_path(path, cruise_speed, params.accel, dt, v_start)
    t_cruise0 = sum(len(p[0]) for p in parts) * dt
    d = np.linalg.norm(pos[:, None, :] - waypoints[None, :, :], axis=2)
    waypoint_times = t_cruise0 + np.argmin(d, axis=0) * dt
    parts.append((pos, vel, acc))
    if land:
        ground = waypoints[-1].copy()
        ground[2] = 0.0
        parts.append(_fly_path(np.array([waypoints[-1], ground]), params.climb_speed, params.accel, dt)[:3])
    position = np.concatenate([p[0] for p in parts])
    velocity = np.concatenate([p[1] for p in parts])
    acceleration = np.concatenate([p[2] for p in parts])
    return Trajectory(dt, position, velocity, acceleration, waypoint_times)
