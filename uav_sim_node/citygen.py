"""Seeded random cities and missions: a grid of blocks with one rectangular building each (some left
open as plazas), streets between them, and a route along the street centre lines.

The missions carry the two hazards the framework is for (paper 5.3, 5.4), at rates a campaign can
measure: in ``NARROW_PASS_P`` of them one building beside the route juts into the street and leaves a
pass of ``NARROW_PASS_M`` metres (the motor_fault experiment's tight pass: a healthy vehicle clears it,
one drifting after a motor fault may not); half of them get a motor fault of random size, motor and time;
and the pack holds ``ENDURANCE`` times the charge the route needs above the cloud's SoC floor (less
than one: it cannot finish the route), with the route's need estimated from ``SOC_PER_SECOND``. With
``battery_faults``, ``BATTERY_FAULT_P`` of them also get a battery fault in flight (the battery fault
study's kinds: an r0 ramp or a capacity step, of random size and time), drawn from a stream of its own, so
that every mission is otherwise the one it is without them.

:func:`random_scenario` returns the mapping a scenario YAML file holds, so that every generated mission
can be written out, read back through the same validation and rerun alone from its file and seed.
"""
from __future__ import annotations

import numpy as np

from uav_model.mission import THRESHOLD_DEFAULTS

ORIGIN = {"lat": 36.1447, "lon": -86.8027, "alt": 180.0}
NARROW_PASS_P = 0.5
NARROW_PASS_M = (1.5, 4.0)    # clearance between the route's centre line and the jutting wall [m]
ENDURANCE = (0.0, 1.5)        # pack charge above the floor over the route's need: 2 in 3 cannot finish above it
SOC_FLOOR = THRESHOLD_DEFAULTS["soc_floor"]  # the cloud's floor, as scenarios default it
SOC_PER_SECOND = 5.6e-4       # charge a new pack spends per second at 1 m/s cruise, measured on generated flights
CLIMB_AND_LAND_S = 30.0       # take-off to 10 m, landing and arming [s]
BATTERY_FAULT_P = 0.25        # share of the missions with a battery fault, when asked for
BATTERY_STREAM = 1            # the battery faults' random stream: numpy's seed sequence (seed, BATTERY_STREAM)


def random_scenario(seed: int, *, faults: bool = True, healthy: bool = False, battery_faults: bool = False) -> dict:
    """The scenario mapping of ``seed``; ``faults`` false: no motor fault; ``healthy``: the same city and
    route with a full new pack, no wear and no fault; ``battery_faults``: a battery fault in
    ``BATTERY_FAULT_P`` of the missions besides. Coordinates are rounded to centimetres."""
    rng = np.random.default_rng(seed)
    buildings, spots, corners, xs, ys, street = _grid_city(rng, (2, 5), (6.0, 14.0))
    a, b = rng.choice(len(corners), size=2, replace=False)
    start, goal = np.array(corners[a]), np.array(corners[b])
    route = _street_route(start, goal, rng)
    for k in rng.choice(len(corners), size=2, replace=False):
        spots.append({"name": f"corner_{k}", "xy": [round(float(corners[k][0]), 2), round(float(corners[k][1]), 2)]})
    length = float(np.abs(goal - start).sum())
    if rng.random() < NARROW_PASS_P:
        _narrow_pass(buildings, [start, *map(np.array, route)], street, float(rng.uniform(*NARROW_PASS_M)), rng)
    capacity = round(float(rng.uniform(0.7, 1.0)), 3)  # a worn pack reads fuller onboard
    need = SOC_PER_SECOND * (length + CLIMB_AND_LAND_S) / capacity
    initial_soc = round(float(np.clip(SOC_FLOOR + need * rng.uniform(*ENDURANCE), 0.12, 1.0)), 3)
    scenario = {
        "name": f"random_{seed}",
        "description": f"generated city {len(xs) - 1}x{len(ys) - 1} blocks, {len(buildings)} buildings, route {length:.0f} m",
        "seed": int(seed),
        "map": _map(buildings, xs, ys),
        "landing_spots": spots,
        "start": {"xy": [float(start[0]), float(start[1])], "yaw_deg": 0.0},
        "mission": {"altitude": 10.0, "cruise_speed": 1.0, "waypoints": route},
        "wind": {"nominal": [round(float(v), 2) for v in (*rng.uniform(-1.5, 1.5, 2), 0.0)],
                 "turbulence": round(float(rng.uniform(0.0, 5.0)), 2)},
        "battery": {"initial_soc": initial_soc},
        "degradation": {"battery": {"capacity": capacity, "r0": round(float(rng.uniform(1.0, 1.5)), 3)}},
        "timeout": round(length / 1.0 * 2 + 120, 0),
    }
    if healthy:
        scenario["description"] += ", healthy"
        scenario["battery"] = {"initial_soc": 1.0}
        del scenario["degradation"]
        return scenario
    if faults and rng.random() < 0.5:
        scenario["faults"] = [_motor_fault(rng, length)]
    if battery_faults and (battery := np.random.default_rng((seed, BATTERY_STREAM))).random() < BATTERY_FAULT_P:
        scenario["faults"] = [*scenario.get("faults", []), _battery_fault(battery, length)]
    return scenario


def random_fleet(seed: int, vehicles: int) -> dict:
    """A fleet mapping (uav_model.fleet) of ``vehicles`` on random street routes in one generated city:
    distinct take-off corners and distinct goals, all at 10 m and 1 m/s, so that routes cross and share
    streets; new full packs, and in half of the vehicles a motor fault as :func:`random_scenario` draws
    them. The streets are 12-18 m wide, room for one vehicle to pass another."""
    rng = np.random.default_rng(seed)
    cols = 3 + int(np.ceil(np.sqrt(vehicles) / 2))
    buildings, spots, corners, xs, ys, _ = _grid_city(rng, (cols, cols + 1), (12.0, 18.0))
    if len(corners) < 2 * vehicles:
        raise ValueError(f"{vehicles} vehicles need {2 * vehicles} street corners, the city has {len(corners)}")
    chosen = rng.choice(len(corners), size=2 * vehicles, replace=False)
    entries, longest = [], 0.0
    for k in range(vehicles):
        start, goal = np.array(corners[chosen[2 * k]]), np.array(corners[chosen[2 * k + 1]])
        length = float(np.abs(goal - start).sum())
        longest = max(longest, length)
        entry = {"name": f"uav{k + 1}", "seed": int(seed * 100 + k),
                 "start": {"xy": [float(start[0]), float(start[1])], "yaw_deg": 0.0},
                 "mission": {"altitude": 10.0, "cruise_speed": 1.0, "waypoints": _street_route(start, goal, rng)}}
        if rng.random() < 0.5:
            entry["faults"] = [_motor_fault(rng, length)]
        entries.append(entry)
    return {"name": f"fleet{vehicles}_random_{seed}",
            "description": f"{vehicles} vehicles on random routes in a generated city of {len(buildings)} buildings",
            "map": _map(buildings, xs, ys), "landing_spots": spots,
            "wind": {"nominal": [round(float(v), 2) for v in (*rng.uniform(-1.0, 1.0, 2), 0.0)],
                     "turbulence": round(float(rng.uniform(0.0, 3.0)), 2)},
            "timeout": round(longest * 2 + 120, 0), "vehicles": entries}


def _grid_city(rng: np.random.Generator, cols: tuple[int, int], street_width: tuple[float, float]):
    """A grid of blocks with one building each (15 % left open as plazas, which are landing spots) and the
    streets' corners: (buildings, spots, corners, street centre xs, ys, street width)."""
    ncols, rows = int(rng.integers(*cols)), int(rng.integers(*cols))
    block = float(rng.uniform(25.0, 40.0))
    street = float(rng.uniform(*street_width))  # the route runs on its centre line
    pitch = block + street
    # street centre lines run between and around the blocks
    xs = [street / 2 + i * pitch for i in range(ncols + 1)]
    ys = [street / 2 + j * pitch for j in range(rows + 1)]
    buildings, spots = [], []
    for i in range(ncols):
        for j in range(rows):
            x0, y0 = street + i * pitch, street + j * pitch
            if rng.random() < 0.15:
                spots.append({"name": f"plaza_{i}_{j}", "xy": [round(x0 + block / 2, 2), round(y0 + block / 2, 2)]})
                continue
            inset = rng.uniform(0.0, 2.0, 4)
            buildings.append({"name": f"b{i}_{j}",
                              "x": [round(float(x0 + inset[0]), 2), round(float(x0 + block - inset[1]), 2)],
                              "y": [round(float(y0 + inset[2]), 2), round(float(y0 + block - inset[3]), 2)],
                              "height": round(float(rng.uniform(20.0, 60.0)), 1)})
    # street corners to the centimetre, before anything is derived from them: the legs stay axis-aligned
    corners = [(round(x, 2), round(y, 2)) for x in xs for y in ys]
    return buildings, spots, corners, xs, ys, street


def _street_route(start: np.ndarray, goal: np.ndarray, rng: np.random.Generator) -> list[list[float]]:
    """An L along the street centre lines from ``start`` to ``goal``, turning first along x or y."""
    turn = (goal[0], start[1]) if rng.random() < 0.5 else (start[0], goal[1])
    route = [list(map(float, p)) for p in (turn, goal) if np.linalg.norm(np.subtract(p, start)) > 1e-6]
    return [p for k, p in enumerate(route) if k == 0 or p != route[k - 1]] or [list(map(float, goal))]


def _motor_fault(rng: np.random.Generator, length: float) -> dict:
    """A step in one motor's winding resistance at a random time of a route of ``length`` metres."""
    return {"time": round(float(rng.uniform(10.0, 10.0 + length)), 1), "component": "motor",
            "motor": int(rng.integers(1, 9)), "parameter": "resistance",
            "factor": round(float(rng.uniform(1.5, 3.5)), 2), "kind": "step"}


def _battery_fault(rng: np.random.Generator, length: float) -> dict:
    """A battery fault at a random time of a route of ``length`` metres: half of them r0 ramping to x1.5-4
    over 20-90 s (a cell going bad), half a step of the capacity to x0.6-0.9 (a cell lost)."""
    time = round(float(rng.uniform(10.0, 10.0 + length)), 1)
    if rng.random() < 0.5:
        return {"time": time, "component": "battery", "parameter": "r0", "factor": round(float(rng.uniform(1.5, 4.0)), 2),
                "kind": "ramp", "duration": round(float(rng.uniform(20.0, 90.0)), 1)}
    return {"time": time, "component": "battery", "parameter": "capacity",
            "factor": round(float(rng.uniform(0.6, 0.9)), 2), "kind": "step"}


def _map(buildings: list[dict], xs: list[float], ys: list[float]) -> dict:
    return {"origin": dict(ORIGIN), "bounds": {"x": [-20.0, round(xs[-1] + 20.0, 2)], "y": [-20.0, round(ys[-1] + 20.0, 2)]},
            "buildings": buildings}


def _narrow_pass(buildings: list[dict], route: list[np.ndarray], street: float, clearance: float,
                 rng: np.random.Generator) -> None:
    """Move the street-side wall of one building beside a route leg to ``clearance`` from the leg.

    Beside: its wall faces the leg across half a street plus the largest inset (2 m).
    """
    beside = []
    for a, b in zip(route[:-1], route[1:]):
        axis = 0 if abs(b[0] - a[0]) > 1e-6 else 1          # the leg runs along x (0) or y (1)
        lo, hi = sorted((a[axis], b[axis]))
        line = a[1 - axis]
        across = ("y", "x")[axis]
        along = ("x", "y")[axis]
        for bld in buildings:
            e0, e1 = bld[across]
            inside_leg = bld[along][0] >= lo and bld[along][1] <= hi
            if inside_leg and 0 < line - e1 <= street / 2 + 2.0 + 1e-6:
                beside.append((bld, across, 1, line - clearance))
            elif inside_leg and 0 < e0 - line <= street / 2 + 2.0 + 1e-6:
                beside.append((bld, across, 0, line + clearance))
    if beside:
        bld, across, side, wall = beside[int(rng.integers(len(beside)))]
        bld[across][side] = round(float(wall), 2)
        bld["name"] += "_narrow"
