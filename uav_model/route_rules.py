"""The rules a route must keep to be flown: one set for the scenario's own plan and for every replan.

The scenario validator (scenario.py) and the vehicle's onboard check (flight.Flight.validate) both call
:func:`route_error`, so a scenario that loads always flies its plan 0 and a replan is held to what the
scenario was: a bounded number of finite waypoints inside the map (the geofence), between the ground
and ``MAX_ALTITUDE``, each waypoint and each straight leg between two at least the vehicle's radius
from every building that reaches above it, and a cruise speed in ``CRUISE_SPEED``.
"""
from __future__ import annotations

import numpy as np

from .city import City

MAX_WAYPOINTS = 200             # waypoints in one plan
MAX_ALTITUDE = 120.0            # [m], the usual regulatory ceiling
CRUISE_SPEED = (0.1, 10.0)      # the cruise speeds a scenario or any plan may ask for [m/s]


def route_error(waypoints, cruise_speed: float, city: City, radius: float) -> tuple[str, str] | None:
    """The first rule the route breaks, as (field, what is wrong with its value), or None.

    ``field`` is ``waypoints``, ``waypoints[i]``, ``legs[i]`` (from waypoint i to i + 1) or ``cruise_speed``.
    """
    w = np.asarray(waypoints, dtype=float)
    if w.ndim != 2 or w.shape[1] != 3 or not 0 < len(w) <= MAX_WAYPOINTS:
        return "waypoints", f"must be a (W, 3) array with 1 <= W <= {MAX_WAYPOINTS}, got shape {w.shape}"
    finite = np.isfinite(w).all(axis=1)
    if not finite.all():
        i = int(np.argmin(finite))
        return f"waypoints[{i}]", f"holds a non-finite number: {w[i].tolist()}"
    outside = ~city.inside_bounds(w[:, :2])
    if outside.any():
        i = int(np.argmax(outside))
        return f"waypoints[{i}]", f"{w[i, :2].round(2).tolist()} lies outside the map bounds {city.bounds.tolist()}"
    out_of_air = (w[:, 2] < 0.0) | (w[:, 2] > MAX_ALTITUDE)
    if out_of_air.any():
        i = int(np.argmax(out_of_air))
        return f"waypoints[{i}]", f"altitude {w[i, 2]:g} m is not in [0, {MAX_ALTITUDE:g}] m"
    points, legs = _clearances(w, city)
    inside = points < radius
    if inside.any():
        i = int(np.argmax(inside))
        return f"waypoints[{i}]", f"{w[i].round(2).tolist()} lies within {radius:g} m of building '{_nearest(city, w[i])}'"
    if legs.size:
        close = legs.min(axis=1) < radius
        if close.any():
            i = int(np.argmax(close))
            k = int(np.argmin(legs[i]))
            return (f"legs[{i}]", f"{w[i].round(2).tolist()} -> {w[i + 1].round(2).tolist()} passes {legs[i, k]:.2f} m "
                                  f"from building '{city.names[k]}' (at least {radius:g} m)")
    low, high = CRUISE_SPEED
    if not (np.isfinite(cruise_speed) and low <= cruise_speed <= high):
        return "cruise_speed", f"{cruise_speed} is not in [{low:g}, {high:g}] m/s"
    return None


def clearance_shortfall(waypoints, city: City, radius: float) -> float:
    """[m] the sum over the waypoints and the straight legs between them of how far each comes inside
    ``radius`` of a building: 0 when the route keeps route_error's clearance rules."""
    points, legs = _clearances(np.asarray(waypoints, dtype=float), city)
    short = np.maximum(radius - points, 0.0).sum()
    return float(short + (np.maximum(radius - legs.min(axis=1), 0.0).sum() if legs.size else 0.0))


def _clearances(w: np.ndarray, city: City) -> tuple[np.ndarray, np.ndarray]:
    """The clearance of each waypoint (W,) and of each straight leg to each building (W - 1, K)."""
    legs = city.segment_clearance(w[:-1], w[1:]) if len(w) > 1 and len(city.heights) else np.empty((0, 0))
    return city.clearance(w), legs


def _nearest(city: City, point: np.ndarray) -> str:
    return city.names[int(np.argmin(city.distance(point[:2])))]
