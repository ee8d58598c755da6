"""The vehicle's onboard battery failsafe: its own charge estimate and three tiers of action.

The cloud's battery risk (paper 5.4, eq 21-24) diverts a vehicle long before its pack runs out, but only
while the link carries estimates up and plans down. Onboard, independent of the link and of the
estimator, the autopilot keeps the last resort that PX4 (``BAT_LOW_THR``, ``BAT_CRIT_THR``,
``BAT_EMERGEN_THR``) and ArduPilot (``BATT_LOW_MAH``, ``BATT_CRT_MAH``) keep:

* its own state of charge, as those autopilots estimate it: the open-circuit voltage curve inverted at
  the mean rest voltage read on the pad before arming (:class:`BatteryMonitor`), then coulomb counting
  of the pack current against the *rated* capacity (a worn pack therefore reads fuller than it is). The
  counter runs in the flight rules (flight_rules.apply_rules) at every physics step on the pack current:
  a power module's white noise averages out of the integral, and the cloud's prediction then counts
  exactly as the vehicle does;
* tiers on that estimate, each taken once and never undone: ``warn_soc`` reports, ``return_soc`` flies
  to the nearest landing spot (climbing over the buildings the straight line would pass too close to,
  as a return-to-launch climbs to its return altitude) at ``return_speed`` and lands there, ``land_soc``
  lands where it is, or beside the building it is over (:func:`clear_ground_point`). The flight
  rules report a new tier; :func:`failsafe_action` says what it does, for the simulator and the cloud.

A plan that already ends with an emergency landing (from the cloud or from this failsafe) is not
replaced by the return tier; only the land tier overrides it. The other way round, once a tier has
latched the vehicle takes only an emergency landing in place of its return, and nothing in place of its
landing (:func:`failsafe_refusal`): the simulator's onboard check and the cloud, before it sends a plan,
ask the same function.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .city import City
from .flight_rules import TIER_LAND, TIER_NAMES, TIER_RETURN, tier_of
from .airframe import BatteryParams, FailsafeParams
from .mission import LandingSpot
from .plan import Plan, emergency_landing



class BatteryMonitor:
    """The autopilot's charge before arming: the open-circuit voltage curve at the mean rest voltage.

    After arming the coulomb counter of the flight rules (flight_rules.apply_rules) carries it on.
    """

    def __init__(self, battery: BatteryParams):
        self._soc_grid = np.linspace(0.0, 1.0, 1001)
        self._ocv_grid = battery.ocv(self._soc_grid)
        self._rest_sum, self._rest_count = 0.0, 0
        self.soc = float("nan")

    def rest_reading(self, voltage: float) -> float:
        """Take one terminal voltage reading on the pad [V]; returns the charge it gives so far."""
        if np.isfinite(voltage):
            self._rest_sum += voltage
            self._rest_count += 1
            self.soc = float(np.interp(self._rest_sum / self._rest_count, self._ocv_grid, self._soc_grid))
        return self.soc


def latched_tier(onboard_soc: float, params: FailsafeParams) -> int:
    """The tier latched at onboard charge ``onboard_soc``: the counter only falls in flight, so the tier of
    the charge now is the highest it has reached (flight_rules.tier_of)."""
    return int(tier_of(onboard_soc, params.warn_soc, params.return_soc, params.land_soc))


def failsafe_refusal(tier: int, plan: Plan) -> tuple[str, str] | None:
    """Why the vehicle refuses ``plan`` with the failsafe latched at ``tier``, as (reason, detail), or None:
    at the return tier only an emergency landing replaces the return, at the land tier nothing replaces the
    landing."""
    if tier == TIER_LAND or (tier == TIER_RETURN and not emergency_landing(plan)):
        return "failsafe", (f"reason {plan.reason}: the onboard battery failsafe ({TIER_NAMES[tier]}) has latched; "
                            "it gives way to an emergency landing plan only before it lands")
    return None


@dataclass(frozen=True)
class FailsafeAction:
    """What a newly reached tier does: fly ``waypoints`` at ``speed`` and land (None: report only)."""

    detail: str
    waypoints: np.ndarray | None = None
    speed: float = 0.0


def failsafe_action(tier: int, soc: float, airborne: bool, powered: bool, landing: bool, cruise_speed: float,
                    position: np.ndarray, city: City, spots: Sequence[LandingSpot], params: FailsafeParams,
                    ceiling: float) -> FailsafeAction:
    """The action of ``tier``, newly reached at onboard charge ``soc``, for the simulator and the prediction.

    Only a vehicle in the air with power acts; the return tier leaves an emergency landing under way
    (``landing``) alone; with no landing spot the return lands in place like the land tier.
    """
    detail = f"battery {TIER_NAMES[tier]}: onboard SoC {soc:.3f}"
    if tier < TIER_RETURN or not airborne or not powered:
        return FailsafeAction(detail)
    if tier == TIER_RETURN and landing:
        return FailsafeAction(f"{detail}; already landing")
    here = np.asarray(position, dtype=float)
    spot = min(spots, key=lambda s: np.linalg.norm(s.xy - here[:2]), default=None)
    if tier == TIER_RETURN and spot is not None:
        waypoints = return_waypoints(city, here, spot.xy, params, ceiling)
        detail += f"; returning to {spot.name}"
    else:
        ground = clear_ground_point(city, here[:2], params.clearance)
        waypoints = np.array([here, [*ground, here[2]]])
        detail += f"; landing at {ground.round(1).tolist()}"
    return FailsafeAction(detail, waypoints, max(cruise_speed, params.return_speed))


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
    around = []
    for x0, x1, y0, y1 in city.rectangles[d < clearance]:
        around += [[x0 - clearance - 1e-3, xy[1]], [x1 + clearance + 1e-3, xy[1]],
                   [xy[0], y0 - clearance - 1e-3], [xy[0], y1 + clearance + 1e-3]]
    candidates = np.array(around)
    ok = (city.distance(candidates).min(axis=1) >= clearance) & city.inside_bounds(candidates)
    if not ok.any():
        return xy
    c = candidates[ok]
    return c[np.argmin(np.linalg.norm(c - xy, axis=1))]
