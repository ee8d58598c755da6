"""``run_mission.py --direct``: a scenario or a fleet flown in the direct loop (uav_direct.loop.fly_fleet).

The nodes' cores wired directly (no DDS, so no bag), as the campaigns fly. A fleet's summary (each pair's
closest approach, the collisions between vehicles, and every vehicle's own summary) goes to
OUT/summary.json, and each vehicle's summary to OUT/<name>/summary.json, as the graph writes them
(uav_graph.runner); a single vehicle's summary goes to OUT/summary.json.
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from cloud_planner_node.assessor import AssessorConfig
from cloud_planner_node.planner import PlannerConfig
from uav_model.fleet import Fleet
from uav_model.airframe import load_params
from uav_sim_node.world import World, fleet_seeds

from uav_direct.loop import DirectConfig, fly_fleet
from uav_model.link import LinkConfig

# the options of a flight through the graph that the direct loop has no use for
GRAPH_ONLY = ("realtime", "in_process", "domain_id", "params_file", "kill", "health_record", "view", "two_host")


def unsupported(args) -> str:
    """The first graph-only option set on the command line, as its flag, or ""."""
    for name in GRAPH_ONLY:
        value = getattr(args, name, None)
        if value not in (None, False, 0, 0.0, [], ()):
            return "--" + name.replace("_", "-")
    return ""


def run_fleet(fleet: Fleet, out: Path, seed: int | None, *, cloud: bool = True, replan: bool = True,
              link: LinkConfig | None = None, dynamic_bound: bool = False, risk_budget: float = 0.0) -> dict:
    """Fly ``fleet`` and write its summaries under ``out`` (``risk_budget``: AssessorConfig's); returns the
    fleet's summary."""
    config = DirectConfig(cloud=cloud, planner=PlannerConfig(replan=replan), link=link or LinkConfig(),
                          dynamic_bound=dynamic_bound, assessor=AssessorConfig(risk_budget=risk_budget))
    line = ProgressLine() if sys.stderr.isatty() else None
    summary = fly_fleet(fleet, load_params(), fleet_seeds(fleet, seed), config, progress=line)
    if line is not None:
        sys.stderr.write("\n")
    out.mkdir(parents=True, exist_ok=True)
    if fleet.single:
        (out / "summary.json").write_text(json.dumps(summary["vehicles"][fleet.names[0]], indent=2))
        return summary
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    for name, vehicle in summary["vehicles"].items():
        (out / name).mkdir(exist_ok=True)
        (out / name / "summary.json").write_text(json.dumps(vehicle, indent=2))
    return summary


class ProgressLine:
    """The fleet's progress on the terminal: sim time, speed against real time, vehicles flying, the
    closest two hulls have come so far."""

    def __init__(self):
        self.wall0 = time.monotonic()

    def __call__(self, t: float, world: World) -> None:
        wall = time.monotonic() - self.wall0
        flying = sum(not f.done for f in world.flights)
        closest = float(np.min(world.min_separation)) if len(world.flights) > 1 else float("inf")
        sys.stderr.write(f"\rt = {t:6.1f} s  {t / max(wall, 1e-9):4.1f}x real time  {flying}/{len(world.flights)} "
                         f"flying  closest {closest:6.2f} m ")
        sys.stderr.flush()


def headline(summary: dict) -> dict:
    """What the command prints: the fleet's separation and each vehicle's outcome."""
    return {"fleet": summary["fleet"], "framework": summary["framework"],
            "min_separation_m": summary["min_separation_m"], "vehicle_collisions": summary["vehicle_collisions"],
            "vehicles": {name: {k: v[k] for k in ("outcome", "collided", "min_obstacle_distance_m", "final_soc",
                                                  "sim_time_s") if k in v} | {"replans": len(v["replans"])}
                         for name, v in summary["vehicles"].items()},
            "wall_time_s": summary["wall_time_s"]}
