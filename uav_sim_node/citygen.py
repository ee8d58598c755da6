"""Seeded random cities and missions: a grid of blocks with one rectangular building each (some left
open as plazas), streets between them, and a route along the street centre lines.

:func:`random_scenario` returns the mapping a scenario YAML file holds, so that every generated mission
can be written out, read back through the same validation and rerun alone from its file and seed.
"""
from __future__ import annotations

import numpy as np

ORIGIN = {"lat": 36.1447, "lon": -86.8027, "alt": 180.0}


def random_scenario(seed: int, *, faults: bool = True) -> dict:
    rng = np.random.default_rng(seed)
    cols, rows = int(rng.integers(2, 5)), int(rng.integers(2, 5))
    block = float(rng.uniform(25.0, 40.0))
    street = float(rng.uniform(6.0, 14.0))  # the route runs on its centre line: 3-7 m from the walls
    pitch = block + street
    # street centre lines run between and around the blocks
    xs = [street / 2 + i * pitch for i in range(cols + 1)]
    ys = [street / 2 + j * pitch for j in range(rows + 1)]
    buildings, spots = [], []
    for i in range(cols):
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
    corners = [(x, y) for x in xs for y in ys]
    a, b = rng.choice(len(corners), size=2, replace=False)
    start, goal = np.array(corners[a]), np.array(corners[b])
    turn = (goal[0], start[1]) if rng.random() < 0.5 else (start[0], goal[1])
    route = [list(map(float, p)) for p in (turn, goal) if np.linalg.norm(np.subtract(p, start)) > 1e-6]
    route = [p for k, p in enumerate(route) if k == 0 or p != route[k - 1]]
    for k in rng.choice(len(corners), size=2, replace=False):
        spots.append({"name": f"corner_{k}", "xy": [round(float(corners[k][0]), 2), round(float(corners[k][1]), 2)]})
    length = float(np.abs(goal - start).sum())
    scenario = {
        "name": f"random_{seed}",
        "description": f"generated city {cols}x{rows} blocks, {len(buildings)} buildings, route {length:.0f} m",
        "seed": int(seed),
        "map": {"origin": dict(ORIGIN),
                "bounds": {"x": [-20.0, round(xs[-1] + 20.0, 2)], "y": [-20.0, round(ys[-1] + 20.0, 2)]},
                "buildings": buildings},
        "landing_spots": spots,
        "start": {"xy": [float(start[0]), float(start[1])], "yaw_deg": 0.0},
        "mission": {"altitude": 10.0, "cruise_speed": 1.0, "waypoints": route or [list(map(float, goal))]},
        "wind": {"nominal": [round(float(v), 2) for v in (*rng.uniform(-1.5, 1.5, 2), 0.0)],
                 "turbulence": round(float(rng.uniform(0.0, 5.0)), 2)},
        "battery": {"initial_soc": round(float(rng.uniform(0.12, 1.0)), 3)},  # some packs too low for the route
        "degradation": {"battery": {"capacity": round(float(rng.uniform(0.8, 1.0)), 3),
                                    "r0": round(float(rng.uniform(1.0, 1.5)), 3)}},
        "timeout": round(length / 1.0 * 2 + 120, 0),
    }
    if faults and rng.random() < 0.5:
        scenario["faults"] = [{"time": round(float(rng.uniform(10.0, 10.0 + length)), 1), "component": "motor",
                               "motor": int(rng.integers(1, 9)), "parameter": "resistance",
                               "factor": round(float(rng.uniform(1.5, 3.5)), 2), "kind": "step"}]
    return scenario
