"""A seeded fleet campaign: N random fleets of 2-10 vehicles, each flown with the cloud on and off.

Mission k of a campaign with seed S is ``uav_sim_node.citygen.random_fleet(S + k, V_k)``, V_k running
through the range of fleet sizes, written to ``missions/fleet_<seed>.yaml``. Each is flown by the direct
loop (uav_direct.loop.fly_fleet) with the cloud on (one cloud for the fleet: traffic risk, right of way,
deconfliction) and off (each vehicle alone), on Dask (uav_studies.cluster). Every flight appends its rows to
``flights.csv`` at once, one per vehicle and one per pair of vehicles, so an interrupted campaign resumes
where it stopped. The table gives, on against off, the per-vehicle and per-pair rates with Wilson 95 %
intervals, and the smallest and the median of the pairs' closest approaches.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from uav_model.events import FlightResult
from uav_studies import cluster
from uav_studies.statistics import wilson

FIELDS = ["mission_seed", "framework", "bound", "vehicles", "kind", "name", "outcome", "collided", "vehicle_collision",
          "crashed", "completed", "closer_than_dsafe", "min_distance_m", "final_soc", "route_progress", "replans",
          "scenario_file", "wall_s"]
SIZES = (2, 10)  # vehicles per fleet, the range


@dataclass(frozen=True)
class FleetFlight:
    mission_seed: int
    framework: str      # on | off
    scenario_file: str
    samples: int
    threads: int = 1
    dynamic_bound: bool = False  # dsafe between vehicles: the dynamic bound (cloud_planner_node.traffic)
    scenario_text: str = ""      # the file's text, for a worker that does not share the disk ("": read the file)


def fleet_size(k: int, sizes: tuple[int, int]) -> int:
    """Vehicles of mission k: the sizes in turn."""
    return sizes[0] + k % (sizes[1] - sizes[0] + 1)


def mission_file(out: Path, seed: int, vehicles: int) -> Path:
    """Write (once) and return the fleet file of mission ``seed``."""
    from uav_model.fleet import parse_fleet
    from uav_sim_node.citygen import random_fleet

    path = out / "missions" / f"fleet_{seed}.yaml"
    if not path.exists():
        data = random_fleet(seed, vehicles)
        parse_fleet(data, path.stem)  # what is written reads back
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def fly(job: FleetFlight) -> list[dict]:
    """One fleet flight as CSV rows: each vehicle's, then each pair's."""
    from cloud_planner_node.assessor import AssessorConfig
    from uav_model.fleet import load_fleet
    from uav_model.airframe import load_params
    from uav_sim_node.world import fleet_seeds

    from uav_direct.loop import DirectConfig, fly_fleet

    fleet = load_fleet(job.scenario_file, text=job.scenario_text)
    s = fly_fleet(fleet, load_params(), fleet_seeds(fleet, None),
                  DirectConfig(cloud=job.framework == "on", dynamic_bound=job.dynamic_bound,
                               assessor=AssessorConfig(samples=job.samples, threads=job.threads)))
    dsafe = fleet.scenarios[0].thresholds["dsafe"]
    common = {"mission_seed": job.mission_seed, "framework": job.framework, "bound": bound_name(job.dynamic_bound),
              "vehicles": len(fleet),
              "scenario_file": job.scenario_file, "wall_s": s["wall_time_s"]}
    touched = {p[k] for p in s["pairs"] if p["min_separation_m"] < 0.0 for k in ("a", "b")}
    rows = []
    for name, v in s["vehicles"].items():
        rows.append(common | {
            "kind": "vehicle", "name": name, "outcome": v["outcome"], "collided": int(v["collided"]),
            "vehicle_collision": int(name in touched), "crashed": int(v["outcome"] == FlightResult.CRASHED),
            "completed": int(v["outcome"] == FlightResult.COMPLETED), "closer_than_dsafe": "",
            "min_distance_m": v["min_obstacle_distance_m"], "final_soc": v["final_soc"],
            "route_progress": v["route_progress"], "replans": len(v["replans"])})
    for p in s["pairs"]:
        d = p["min_separation_m"]
        rows.append(common | {
            "kind": "pair", "name": f"{p['a']}-{p['b']}", "outcome": "", "collided": int(d < 0.0),
            "vehicle_collision": int(d < 0.0), "crashed": "", "completed": "", "closer_than_dsafe": int(d < dsafe),
            "min_distance_m": d, "final_soc": "", "route_progress": "", "replans": ""})
    return rows


def bound_name(dynamic: bool) -> str:
    return "dynamic" if dynamic else "static"


def run(missions: int, seed: int, out: Path, workers: int = 1, samples: int | None = None,
        sizes: tuple[int, int] = SIZES, scheduler: str | None = None, dynamic_bound: bool = False) -> list[dict]:
    """Fly what the CSV does not hold yet on Dask (a LocalCluster of ``workers``, or ``scheduler``), with
    the static or the ``dynamic_bound`` between vehicles (one per campaign folder)."""
    from cloud_planner_node.assessor import AssessorConfig

    from uav_studies.campaign import CampaignError, append_as_flown, flights_table, read_rows

    samples = AssessorConfig().samples if samples is None else samples
    table = flights_table(out, FIELDS)
    rows = read_rows(table)
    if rows and (other := rows[0]["bound"]) != bound_name(dynamic_bound):
        raise CampaignError(f"{table} was flown with the {other} bound: give a new --out for the "
                            f"{bound_name(dynamic_bound)} one")
    done = {(int(r["mission_seed"]), r["framework"]) for r in rows}
    threads = cluster.flight_threads(workers, scheduler)
    files = {k: mission_file(out, seed + k, fleet_size(k, sizes)) for k in range(missions)}
    jobs = [FleetFlight(seed + k, fw, str(files[k]), samples, threads, dynamic_bound, files[k].read_text())
            for k in range(missions) for fw in ("on", "off") if (seed + k, fw) not in done]
    finished = sum(seed <= s < seed + missions for s, _ in done)  # of this run's flights (a table may hold more)

    def report(job: FleetFlight, rows: list[dict]) -> None:
        nonlocal finished
        finished += 1
        lost = sum(int(r["collided"]) for r in rows if r["kind"] == "pair")
        sys.stderr.write(f"\r{finished}/{2 * missions} fleet {job.mission_seed} {job.framework}: "
                         f"{rows[0]['vehicles']} vehicles, {lost} pairs collided     ")
        sys.stderr.flush()

    append_as_flown(table, FIELDS, cluster.map_unordered(fly, jobs, workers, scheduler), report)
    return read_rows(table)


VEHICLE_RATES = [("collision (building or vehicle)", "collided"), ("collision with a vehicle", "vehicle_collision"),
                 ("collision or crash", "crashed"), ("completed", "completed")]
PAIR_RATES = [("pairs that collided", "collided"), ("pairs closer than dsafe", "closer_than_dsafe")]


def summarise(rows: list[dict]) -> str:
    """The fleet campaign's markdown table, cloud on against off, per vehicle and per pair."""
    def cell(subset: list[dict], key: str) -> str:
        hits = [int(r[key]) for r in subset]
        lo, hi = wilson(sum(hits), len(hits))
        return f"{sum(hits)}/{len(hits)} = {sum(hits) / max(len(hits), 1):.1%} [{lo:.1%}, {hi:.1%}]"

    by = {(kind, fw): [r for r in rows if r["kind"] == kind and r["framework"] == fw]
          for kind in ("vehicle", "pair") for fw in ("on", "off")}
    fleets = {fw: len({r["mission_seed"] for r in rows if r["framework"] == fw}) for fw in ("on", "off")}
    lines = [f"| | cloud on ({fleets['on']} fleets) | cloud off ({fleets['off']} fleets) |", "|---|---|---|"]
    for label, key in VEHICLE_RATES:
        lines.append(f"| per vehicle: {label} | {cell(by['vehicle', 'on'], key)} | {cell(by['vehicle', 'off'], key)} |")
    for label, key in PAIR_RATES:
        lines.append(f"| per pair: {label} | {cell(by['pair', 'on'], key)} | {cell(by['pair', 'off'], key)} |")
    cells = []
    for fw in ("on", "off"):
        values = np.array([float(r["min_distance_m"]) for r in by["pair", fw]])
        cells.append("-" if not len(values) else f"{values.min():.2f} (median {np.median(values):.1f}, n = {len(values)})")
    lines.append(f"| per pair: closest approach, hull to hull [m]: the smallest | {cells[0]} | {cells[1]} |")
    return "\n".join(lines)
