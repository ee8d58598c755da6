"""What the flight controller flies on: the onboard estimate, not the truth.

A real vehicle's position and velocity loops close on its navigation solution, so the estimator's error
carries into the flight: the vehicle flies the reference *as estimated*, and the true path departs from
the reference by the estimation error. That is why the cloud's prediction has to spread the samples by
the estimator's error (cloud_planner_node.prediction), and what makes the predicted band cover the truth.

The simulator models the solution as truth plus the error of the newest estimate that is at least
``delay`` old: the error is taken against the truth at the estimate's own stamp and held until the next,
as a flight controller that propagates a delayed fix with its IMU would. Only the horizontal loops fly
on the estimate: the altitude loop holds the height a real vehicle takes from its barometer and
rangefinder (which land it on the ground and which this estimator, GPS-only in height, does not have),
modelled as the true height; the collision risk with buildings is horizontal. Estimates arrive with
:meth:`NavigationSolution.push`; before the first one the solution is the truth (the vehicle is still on
the pad). Everything is keyed by the physics step, so a run stays a function of the scenario and seed.
"""
from __future__ import annotations

from collections import deque

import numpy as np

HORIZONTAL = np.array([1.0, 1.0, 0.0, 1.0, 1.0, 0.0])  # the error components the loops fly on
MAX_STAMP = 1e9  # [s] (32 years): a stamp beyond is a broken clock, and would overflow the step count


class NavigationSolution:
    def __init__(self, dt: float, delay: float, history: float = 2.0):
        if not 0.0 <= delay < history:
            raise ValueError(f"control.navigation_delay must lie in [0, {history:g}) s, got {delay}")
        self.dt = dt
        self.delay = delay
        self.error = np.zeros(6)            # estimate - truth, horizontal: position [m], velocity [m/s]
        self.newest_stamp = -np.inf         # of the estimates received
        self.stale = 0                      # estimates older than the truth history, dropped
        size = int(np.ceil(history / dt)) + 1
        self._truth = np.zeros((size, 6))
        self._truth_step = np.full(size, -1, dtype=np.int64)
        self._queue: deque[tuple[int, int, np.ndarray]] = deque()  # (due step, stamp step, estimate)

    def record(self, step: int, position: np.ndarray, velocity: np.ndarray) -> None:
        """The truth at ``step`` (kept for ``history`` seconds, to take the error of late estimates against)."""
        i = step % len(self._truth_step)
        self._truth[i, :3], self._truth[i, 3:] = position, velocity
        self._truth_step[i] = step

    def push(self, stamp: float, position: np.ndarray, velocity: np.ndarray) -> str:
        """Queue an estimate stamped ``stamp``; returns why it was refused, or the empty string."""
        for name, value in (("position", position), ("velocity", velocity)):
            if np.shape(value) != (3,):
                return f"estimate {name} has shape {np.shape(value)}, expected (3,)"
            if not np.all(np.isfinite(value)):
                return f"estimate {name} {np.asarray(value).tolist()} holds a non-finite value"
        if not (np.isfinite(stamp) and abs(stamp) <= MAX_STAMP):
            return f"estimate stamp {stamp} is not a finite time within {MAX_STAMP:g} s"
        x = np.concatenate([np.asarray(position, dtype=float), np.asarray(velocity, dtype=float)])
        if stamp <= self.newest_stamp:
            return f"estimate stamp {stamp:.3f} s is not after the last one {self.newest_stamp:.3f} s"
        self.newest_stamp = stamp
        at = int(round(stamp / self.dt))
        self._queue.append((int(round((stamp + self.delay) / self.dt)), at, x))
        return ""

    def current_for(self, time: float) -> bool:
        """Whether every estimate the solution at ``time`` uses has arrived (the lock-step wait)."""
        return self.newest_stamp >= time - self.delay - 1e-9

    def advance(self, step: int) -> None:
        """Take up the estimates due by ``step``."""
        while self._queue and self._queue[0][0] <= step:
            _, at, x = self._queue.popleft()
            i = at % len(self._truth_step)
            if self._truth_step[i] != at:
                self.stale += 1
                continue
            self.error = (x - self._truth[i]) * HORIZONTAL

    def solution(self, position: np.ndarray, velocity: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The navigation solution (position, velocity) of a vehicle truly at ``position``, ``velocity``."""
        return position + self.error[:3], velocity + self.error[3:]
