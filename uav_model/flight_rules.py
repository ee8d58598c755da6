"""The rules that change or end a flight, one compiled set for the simulator and the cloud's prediction.

:func:`apply_rules` runs after every physics step of every vehicle, the simulated one
(uav_sim_node/flight.py, N = 1) and the predicted ones (cloud_planner_node/prediction.py, N = M), both
through uav_model/batch_flight.py; nothing else decides how a flight ends. In order:

* pack protection: below ``cutoff_voltage`` for ``CUTOFF_HOLD`` the pack opens and the motors stop;
* the onboard battery failsafe (failsafe.py): the autopilot's coulomb-counted charge and its tiers;
* take-off: first above ``AIRBORNE_HEIGHT``;
* the end, the first that holds of: landed at the end of a landing plan, closer to a building than the
  vehicle's radius, a touchdown faster than ``CRASH_TOUCHDOWN_SPEED``, a tilt beyond ``CRASH_TILT``, on
  the ground without power, the mission's time limit. Each end is one :class:`Outcome`.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numba
import numpy as np

from .city import City, rectangle_distance2
from .airframe import VehicleParams

CRASH_TOUCHDOWN_SPEED = 2.0   # vertical speed at ground contact that breaks the vehicle [m/s]
CRASH_TILT = np.deg2rad(60.0)  # attitude beyond which the vehicle is lost [rad]
CUTOFF_HOLD = 1.0             # the pack protection opens after this long below cut-off [s]
LANDED_SPOT_RADIUS = 5.0      # a landing this close to a spot counts as on it [m]
AIRBORNE_HEIGHT = 0.5         # above this the vehicle has taken off [m]
LANDED_HEIGHT = 0.05          # at or below this at the end of a landing plan the vehicle is down [m]
LANDED_SPEED = 0.3            # ... and comes to rest below this speed [m/s]

TIER_NONE, TIER_WARN, TIER_RETURN, TIER_LAND = 0, 1, 2, 3
TIER_NAMES = {TIER_WARN: "warn", TIER_RETURN: "return", TIER_LAND: "land"}

# bits of a step's events
EVENT_TAKEOFF, EVENT_POWER_CUT, EVENT_TIER = 1, 2, 4


class Outcome(IntEnum):
    """How a flight (simulated or predicted) stands after a step."""

    FLYING = 0
    LANDED = 1
    COLLIDED = 2
    HARD_LANDING = 3
    LOST_CONTROL = 4
    POWER_LOST = 5
    TIMEOUT = 6
    HORIZON = 7

    @property
    def message(self) -> str:
        return _MESSAGES[self]

    @property
    def crashed(self) -> bool:
        return self in (Outcome.COLLIDED, Outcome.HARD_LANDING, Outcome.LOST_CONTROL, Outcome.POWER_LOST)


_MESSAGES = {
    Outcome.FLYING: "flying",
    Outcome.LANDED: "landed at the end of its plan",
    Outcome.COLLIDED: "closer to a building than the vehicle's radius",
    Outcome.HARD_LANDING: f"hit the ground faster than {CRASH_TOUCHDOWN_SPEED:g} m/s",
    Outcome.LOST_CONTROL: f"lost attitude control (tilt beyond {np.rad2deg(CRASH_TILT):.0f} deg)",
    Outcome.POWER_LOST: "fell without power after the pack protection opened",
    Outcome.TIMEOUT: "the mission's time limit passed",
    Outcome.HORIZON: "still flying at the end of the prediction horizon",
}


@dataclass(frozen=True)
class FlightRules:
    """The constants of :func:`apply_rules` for one vehicle type in one city."""

    dt: float                 # physics step [s]
    cutoff_voltage: float     # [V]
    radius: float             # the vehicle's radius, its collision distance [m]
    rated_capacity: float     # what the onboard coulomb counter divides by [A s]
    collision_ends: bool      # a collision ends the flight; else it is noted and the vehicle flies on
    warn_soc: float
    return_soc: float
    land_soc: float
    rectangles: np.ndarray    # (K, 4) building footprints [m]
    heights: np.ndarray       # (K,) [m]

    @classmethod
    def of(cls, params: VehicleParams, city: City, dt: float, collision_ends: bool = True) -> "FlightRules":
        """``collision_ends`` False: the prediction's samples fly on through a building they hit, so that the
        distance statistics of the collision risk (paper eq 17-19) are those of the whole predicted path."""
        f = params.failsafe
        return cls(float(dt), float(params.battery.cutoff_voltage), float(params.frame.radius),
                   float(params.battery.capacity), collision_ends, float(f.warn_soc), float(f.return_soc),
                   float(f.land_soc),
                   city.rectangles, city.heights)

    def constants(self, timeout: float) -> tuple:
        """The trailing arguments of :func:`apply_rules`, with the time limit ``timeout`` in kernel time."""
        return (self.dt, self.cutoff_voltage, CUTOFF_HOLD, self.radius, self.collision_ends, CRASH_TOUCHDOWN_SPEED,
                CRASH_TILT, float(timeout), self.rated_capacity, self.warn_soc, self.return_soc, self.land_soc,
                self.rectangles, self.heights)


@numba.njit(cache=True)
def tier_of(soc, warn_soc, return_soc, land_soc):
    """The failsafe tier of an onboard charge ``soc`` (TIER_NONE when it is not a number)."""
    if not soc == soc:
        return TIER_NONE
    if soc <= land_soc:
        return TIER_LAND
    if soc <= return_soc:
        return TIER_RETURN
    if soc <= warn_soc:
        return TIER_WARN
    return TIER_NONE


@numba.njit(cache=True, inline="always")
def clearance(x, y, z, rectangles, heights):
    """Horizontal distance from (x, y) to the nearest building that reaches above ``z`` [m]."""
    best = np.inf
    for k in range(heights.shape[0]):
        if z < heights[k]:
            best = min(best, rectangle_distance2(x, y, rectangles, k))
    return np.sqrt(best)  # the square root is monotonic: one for the nearest


@numba.njit(cache=True)
def apply_rules(active, k, armed, at_end, pos, vel, eul, v_term, i_pack, touchdown,
                below, powered, airborne, onboard_soc, tier, min_clearance, collided_at, outcome, events,
                dt, cutoff_voltage, cutoff_hold, radius, collision_ends, crash_touchdown, crash_tilt, timeout,
                rated_capacity, warn_soc, return_soc, land_soc, rectangles, heights):
    """The rules after step ``k`` (ending at kernel time k dt) of the vehicles whose ``active`` is set.

    ``armed``: the step flew a started plan; ``at_end``: the vehicle is past the end of a landing plan.
    Updates the rule state (``below`` .. ``collided_at``, the first step closer to a building than the
    radius, -1 before) and writes each vehicle's ``outcome`` and the bits of its step's ``events``.
    """
    t = k * dt
    for n in range(pos.shape[0]):
        if not active[n]:
            continue
        ev = 0
        if powered[n]:
            if v_term[n] < cutoff_voltage:
                below[n] += dt
                if below[n] >= cutoff_hold:
                    powered[n] = False
                    ev |= EVENT_POWER_CUT
            else:
                below[n] = 0.0
        if armed[n]:
            onboard_soc[n] -= i_pack[n] * dt / rated_capacity
        reached = tier_of(onboard_soc[n], warn_soc, return_soc, land_soc)
        if reached > tier[n]:
            tier[n] = reached
            ev |= EVENT_TIER
        if not airborne[n] and pos[n, 2] > AIRBORNE_HEIGHT:
            airborne[n] = True
            ev |= EVENT_TAKEOFF
        events[n] = ev
        d = clearance(pos[n, 0], pos[n, 1], pos[n, 2], rectangles, heights)
        min_clearance[n] = min(min_clearance[n], d)
        speed2 = vel[n, 0] ** 2 + vel[n, 1] ** 2 + vel[n, 2] ** 2
        if airborne[n] and at_end[n] and pos[n, 2] <= LANDED_HEIGHT and speed2 < LANDED_SPEED**2:
            outcome[n] = Outcome.LANDED
            continue
        if d < radius:
            if collided_at[n] < 0:
                collided_at[n] = k
            if collision_ends:
                outcome[n] = Outcome.COLLIDED
                continue
        if touchdown[n] > crash_touchdown:
            outcome[n] = Outcome.HARD_LANDING
        elif abs(eul[n, 0]) > crash_tilt or abs(eul[n, 1]) > crash_tilt:
            outcome[n] = Outcome.LOST_CONTROL
        elif not powered[n] and pos[n, 2] <= 0.0:
            outcome[n] = Outcome.POWER_LOST
        elif t >= timeout:
            outcome[n] = Outcome.TIMEOUT
