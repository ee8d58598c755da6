"""The vehicle's onboard battery failsafe: its own charge estimate and three tiers of action.

The cloud's battery risk (paper 5.4, eq 21-24) diverts a vehicle long before its pack runs out, but only
while the link carries estimates up and plans down. Onboard, independent of the link and of the
estimator, the autopilot keeps the last resort that PX4 (``BAT_LOW_THR``, ``BAT_CRIT_THR``,
``BAT_EMERGEN_THR``) and ArduPilot (``BATT_LOW_MAH``, ``BATT_CRT_MAH``) keep:

* its own state of charge, as those autopilots estimate it: the open-circuit voltage curve inverted at
  the mean rest voltage read on the pad before arming, then coulomb counting of the measured pack
  current against the *rated* capacity (a worn pack therefore reads fuller than it is);
* tiers on that estimate, each taken once and never undone: ``warn_soc`` reports, ``return_soc`` flies
  to the nearest landing spot (climbing over the buildings the straight line would pass too close to,
  as a return-to-launch climbs to its return altitude) at ``return_speed`` and lands there, ``land_soc``
  lands where it is, or beside the building it is over (:func:`clear_ground_point`).

A plan that already ends with an emergency landing (from the cloud or from this failsafe) is not
replaced by the return tier; only the land tier overrides it.
"""
from __future__ import annotations

import numpy as np

from .city import City
from .params import BatteryParams, FailsafeParams

TIER_NONE, TIER_WARN, TIER_RETURN, TIER_LAND = 0, 1, 2, 3
TIER_NAMES = {TIER_WARN: "warn", TIER_RETURN: "return", TIER_LAND: "land"}


class BatteryMonitor:
    """The autopilot's state of charge: rest-voltage look-up before arming, coulomb counting after."""

    def __init__(self, battery: BatteryParams):
        self._soc_grid = np.linspace(0.0, 1.0, 1001)
        self._ocv_grid = battery.ocv(self._soc_grid)
        self._capacity = battery.capacity
        self._rest_sum, self._rest_count = 0.0, 0
        self._last_time: float | None = None
        self.soc = float("nan")

    def reading(self, t: float, voltage: float, current: float, armed: bool) -> None:
        """Take one pack reading (terminal voltage [V], current [A]) at sim time ``t`` [s]."""
        if not (np.isfinite(voltage) and np.isfinite(current)):
            return
        if not armed or self._rest_count == 0:
            self._rest_sum += voltage
            self._rest_count += 1
            self.soc = float(np.interp(self._rest_sum / self._rest_count, self._ocv_grid, self._soc_grid))
        else:
            self.soc -= current * (t - self._last_time) / self._capacity
        self._last_time = t


class BatteryFailsafe:
    """The tier reached by the monitor's charge; :meth:`escalation` reports each new tier once."""

    def __init__(self, params: FailsafeParams):
        self.params = params
        self.tier = TIER_NONE

    def escalation(self, soc: float) -> int:
        """The tier newly reached at charge ``soc``, or TIER_NONE if it is not a new one."""
        if not np.isfinite(soc):
            return TIER_NONE
        p = self.params
        tier = TIER_LAND if soc <= p.land_soc else TIER_RETURN if soc <= p.return_soc else \
            TIER_WARN if soc <= p.warn_soc else TIER_NONE
        if tier <= self.tier:
            return TIER_NONE
        self.tier = tier
        return tier


def return_waypoints(city: City, position: np.ndarray, spot_xy: np.ndarray, params: FailsafeParams,
                     ceiling: float) -> np.ndarray:
    """Waypoints (W, 3) from ``position`` to above ``spot_xy``: straight, over the buildings it passes.

    The line is checked at the current altitude every metre; every building closer than
    ``params.clearance`` to it sets the transit altitude to its height plus ``params.transit_margin``
    (capped at ``ceiling``). The vehicle climbs in place, crosses at that altitude and is left above the
    spot for the landing leg.
    """
    start = np.asarray(position, dtype=float)
    end = np.array([*spot_xy, start[2]])
    n = max(int(np.ceil(np.linalg.norm(end[:2] - start[:2]))), 1) + 1
    line = start + np.linspace(0.0, 1.0, n)[:, None] * (end - start)
    near = city.distance(line[:, :2]).min(axis=0) < params.clearance if len(city.heights) else np.zeros(0, bool)
    above = city.heights[near & (city.heights > start[2] - params.transit_margin)]
    if above.size == 0:
        return np.array([start, end])
    z = min(float(above.max()) + params.transit_margin, ceiling)
    return np.array([start, [*start[:2], z], [*spot_xy, z]])


def clear_ground_point(city: City, xy: np.ndarray, clearance: float) -> np.ndarray:
    """The ground point nearest ``xy`` at least ``clearance`` from every building footprint.

    ``xy`` itself when it is clear; else the closest of the points just outside each edge of the
    buildings that are too close (the roof below is no landing site), that is clear of all of them.
    """
    xy = np.asarray(xy, dtype=float)
    d = city.distance(xy)
    if len(d) == 0 or d.min() >= clearance:
        return xy
    candidates = []
    for x0, x1, y0, y1 in city.rectangles[d < clearance]:
        candidates += [[x0 - clearance - 1e-3, xy[1]], [x1 + clearance + 1e-3, xy[1]],
                       [xy[0], y0 - clearance - 1e-3], [xy[0], y1 + clearance + 1e-3]]
    candidates = np.array(candidates)
    ok = (city.distance(candidates).min(axis=1) >= clearance) & city.inside_bounds(candidates)
    if not ok.any():
        return xy
    c = candidates[ok]
    return c[np.argmin(np.linalg.norm(c - xy, axis=1))]
