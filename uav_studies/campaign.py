"""A seeded campaign: N random urban missions, each flown with the framework on and off.

Mission k of a campaign with seed S is ``uav_sim_node.citygen.random_scenario(S + k)`` (city, route,
wind, turbulence, a narrow pass, a short or worn pack, a motor fault of random size, motor and time in
half of them; with ``battery_faults`` a battery fault in flight in a quarter besides), written to
``missions/random_<seed>.yaml`` (``random_<seed>_battery_faults.yaml``). It is flown by the direct loop
(uav_direct.loop) twice: framework on (estimator and cloud: assessment and replanning) and off (the plan
is never changed; the vehicle has only its onboard battery failsafe). Each
flight is a CSV row, appended as soon as it lands, so an interrupted campaign resumes where it stopped;
a row holds the scenario file and seed that rerun it alone (``scripts/run_mission.py --scenario FILE
--seed SEED``, with ``--no-cloud`` for framework off).

The table gives per framework setting the rate of each outcome with its Wilson 95 % interval and the
mean of each continuous figure with its t interval, and, the flights being paired by mission, the
missions lost with one setting only, with McNemar's exact test.
"""
from __future__ import annotations

import csv
import dataclasses
import sys
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any
from pathlib import Path

import numpy as np
import yaml
from scipy import stats

from uav_model.events import FlightResult
from uav_model.mission import TAU_SAFE_RATIO

from uav_studies import cluster
from uav_studies.cluster import J
from uav_studies.statistics import mean_interval, wilson

FIELDS = ["mission_seed", "framework", "outcome", "collided", "crashed", "completed", "emergency_landed",
          "min_clearance_m", "final_soc", "route_progress", "flight_time_s", "replans", "diverted",
          "replan_latency_s", "rejected_plans", "unflyable_replans", "max_risk", "accepted_risk", "alarms", "first_time",
          "first_fmfail", "first_fc", "first_frul", "fault", "battery_fault", "initial_soc", "scenario_file", "wall_s"]


class CampaignError(ValueError):
    """An output folder that holds another campaign's table."""


@dataclass(frozen=True)
class CampaignFlight:
    """One flight of a campaign, as a worker receives it: the mission, framework on or off, and the cloud's settings."""

    mission_seed: int
    framework: str   # on | off
    scenario_file: str
    samples: int
    battery_policy: str  # cloud_planner_node.battery_replan.POLICIES
    threads: int = 1  # of each prediction: the cores a worker has to itself (the flight is the same on any)
    tau_fail: float | None = None  # None: the mission's; else tau_safe keeps the paper's ratio to it (TAU_SAFE_RATIO)
    scenario_text: str = ""  # the file's text, for a worker that does not share the disk ("": read the file)
    assessor: tuple[tuple[str, Any], ...] = ()  # AssessorConfig fields set other than the node's defaults
    vehicle_params: str = ""  # the vehicle's parameter file ("": uav_model.airframe.DEFAULT_PARAMS)
    detector: str = "regression"  # the estimator's motor fault detector (uav_studies.fault_report.DETECTORS)



def with_tau_fail(scenario, tau_fail: float | None):
    """``scenario`` judged at ``tau_fail`` (and tau_safe at the paper's ratio to it); None: unchanged."""
    if tau_fail is None:
        return scenario
    th = scenario.thresholds | {"tau_fail": tau_fail, "tau_safe": TAU_SAFE_RATIO * tau_fail}
    return dataclasses.replace(scenario, thresholds=th)


def mission_file(out: Path, seed: int, battery_faults: bool = False) -> Path:
    """Write (once) and return the scenario file of mission ``seed``, with the generator's battery faults
    (``battery_faults``: a file of its own name, so that a folder never mixes the two)."""
    from uav_model.scenario import parse_scenario
    from uav_sim_node.citygen import random_scenario

    path = out / "missions" / f"random_{seed}{'_battery_faults' if battery_faults else ''}.yaml"
    if not path.exists():
        data = random_scenario(seed, battery_faults=battery_faults)
        parse_scenario(data, path.stem)  # what is written reads back
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def fly(job: CampaignFlight) -> dict:
    """One flight of the campaign as a CSV row."""
    from cloud_planner_node.assessor import AssessorConfig
    from cloud_planner_node.planner import PlannerConfig
    from uav_direct.loop import DirectConfig, fly_direct
    from uav_model.fleet import load_fleet
    from uav_model.airframe import DEFAULT_PARAMS, load_params
    from uav_model.plan import REASON_BATTERY_RISK, REASON_NAMES
    from uav_studies.fault_report import estimator_config
    (scenario,) = load_fleet(job.scenario_file, text=job.scenario_text).scenarios  # a fleet of one
    scenario = with_tau_fail(scenario, job.tau_fail)
    assessor = dataclasses.replace(AssessorConfig(samples=job.samples, threads=job.threads), **dict(job.assessor))
    s = fly_direct(scenario, load_params(job.vehicle_params or DEFAULT_PARAMS), job.mission_seed,
                   DirectConfig(cloud=job.framework == "on", assessor=assessor,
                                planner=PlannerConfig(battery_policy=job.battery_policy),
                                estimator=estimator_config(job.detector)))
    latency = [r["compute_s"] for r in s["replans"]]
    first = s["first_assessment"] or {}
    taken = [r for r in s["replans"] if r["accepted"]]
    return {"mission_seed": job.mission_seed, "framework": job.framework, "outcome": s["outcome"],
            "collided": int(s["collided"]), "crashed": int(s["outcome"] == FlightResult.CRASHED),
            "completed": int(s["outcome"] == FlightResult.COMPLETED), "emergency_landed": int(s["outcome"] == FlightResult.EMERGENCY_LANDED),
            "min_clearance_m": s["min_obstacle_distance_m"], "final_soc": s["final_soc"],
            "route_progress": s["route_progress"], "flight_time_s": s["sim_time_s"], "replans": len(s["replans"]),
            "diverted": int(any(r["accepted"] and r["reason"] == REASON_NAMES[REASON_BATTERY_RISK]
                                for r in s["replans"])),
            "replan_latency_s": round(float(np.mean(latency)), 3) if latency else "",
            "rejected_plans": sum(r["rejected"] is not None for r in s["replans"]),
            "unflyable_replans": s["unflyable_replans"],
            "max_risk": "" if s["max_risk"] is None else s["max_risk"]["f_mfail"],
            "accepted_risk": taken[-1]["risk_after"] if taken else first.get("f_mfail", ""),
            "alarms": s["alarms"], "first_time": first.get("time", ""), "first_fmfail": first.get("f_mfail", ""),
            "first_fc": first.get("fc_max", ""), "first_frul": first.get("frul_max", ""),
            "fault": int(bool(scenario.faults)),
            "battery_fault": int(any(f.component == "battery" for f in scenario.faults)),
            "initial_soc": scenario.initial_soc,
            "scenario_file": job.scenario_file, "wall_s": s["wall_time_s"]}


def read_rows(path: Path) -> list[dict]:
    if not path.exists():
        return []
    with path.open() as f:
        return list(csv.DictReader(f))


def run(missions: int, seed: int, out: Path, workers: int = 1, samples: int | None = None,
        battery_policy: str | None = None, tau_fail: float | None = None, scheduler: str | None = None,
        assessor: dict | None = None, battery_faults: bool = False, vehicle_params: str = "",
        detector: str = "regression") -> list[dict]:
    """Fly what the CSV does not hold yet (``samples`` per assessment, ``battery_policy``, the AssessorConfig
    fields ``assessor`` sets; None: the cloud node's; ``tau_fail``: None, the missions'; ``battery_faults``:
    the generator's; the vehicle of ``vehicle_params`` with the estimator's ``detector``) on Dask
    (uav_studies.cluster: a LocalCluster of ``workers``, or the cluster at ``scheduler``); returns every row."""
    from cloud_planner_node.assessor import AssessorConfig
    from cloud_planner_node.planner import PlannerConfig

    samples = AssessorConfig().samples if samples is None else samples
    battery_policy = PlannerConfig().battery_policy if battery_policy is None else battery_policy
    table = flights_table(out, FIELDS)
    done = {(int(r["mission_seed"]), r["framework"]) for r in read_rows(table)}
    threads = cluster.flight_threads(workers, scheduler)
    files = {k: mission_file(out, seed + k, battery_faults) for k in range(missions)}
    jobs = [CampaignFlight(seed + k, fw, str(files[k]), samples, battery_policy, threads, tau_fail, files[k].read_text(),
                   tuple(sorted((assessor or {}).items())), vehicle_params, detector)
            for k in range(missions) for fw in ("on", "off") if (seed + k, fw) not in done]
    finished = sum(seed <= s < seed + missions for s, _ in done)  # of this run's flights (a table may hold more)

    def report(job: CampaignFlight, rows: list[dict]) -> None:
        nonlocal finished
        finished += 1
        _progress(finished, 2 * missions, rows[0])

    append_as_flown(table, FIELDS, ((job, [row]) for job, row in cluster.map_unordered(fly, jobs, workers, scheduler)),
                    report)
    return read_rows(table)


def flights_table(out: Path, fields: list[str]) -> Path:
    """``out``/flights.csv, begun with its header, or refused if it holds another campaign's columns."""
    out.mkdir(parents=True, exist_ok=True)
    table = out / "flights.csv"
    if table.exists():
        with table.open() as f:
            header = next(csv.reader(f), [])
        if header != fields:
            missing = next((c for c in fields if c not in header), None)
            raise CampaignError(f"{table} is another campaign's table (column {missing or header!r} differs): "
                                "give a new --out")
    else:
        with table.open("w", newline="") as f:
            csv.DictWriter(f, fields).writeheader()
    return table


def append_as_flown(table: Path, fields: list[str], results: Iterable[tuple[J, list[dict]]],
                    report: Callable[[J, list[dict]], None]) -> None:
    """Append each flight's rows to ``table`` as it lands, flushed, so that an interrupted campaign resumes."""
    landed = False
    with table.open("a", newline="") as f:
        writer = csv.DictWriter(f, fields)
        for job, rows in results:
            writer.writerows(rows)
            f.flush()
            report(job, rows)
            landed = True
    if landed:
        sys.stderr.write("\n")


def _progress(done: int, total: int, row: dict) -> None:
    width = 30
    bar = "#" * int(width * done / total) + "-" * (width - int(width * done / total))
    sys.stderr.write(f"\r[{bar}] {done}/{total} mission {row['mission_seed']} {row['framework']}: "
                     f"{row['outcome']:<16}")
    sys.stderr.flush()


RATES = [("collision", "collided"), ("collision or crash (a collision ends as crashed)", "crashed"),
         ("completed", "completed"), ("emergency landing", "emergency_landed")]
MEANS = [("min clearance [m]", "min_clearance_m"), ("final SoC", "final_soc"), ("flight time [s]", "flight_time_s"),
         ("route progress (share of the route flown)", "route_progress"), ("replan latency [s]", "replan_latency_s")]


def summarise(rows: list[dict]) -> str:
    """The campaign's markdown table: framework on against off, and read as a detector."""
    from uav_studies import detector  # the cloud's modules: not on the import of the campaign, which its workers spawn

    by = {fw: [r for r in rows if r["framework"] == fw] for fw in ("on", "off")}
    lines = [f"| per flight | framework on (n = {len(by['on'])}) | framework off (n = {len(by['off'])}) |",
             "|---|---|---|"]
    for label, key in [*RATES, ("not flown (held on the pad)", FlightResult.NOT_FLOWN)]:
        cells = []
        for fw in ("on", "off"):
            hits = [int(r["outcome"] == key) if key == FlightResult.NOT_FLOWN else int(r[key]) for r in by[fw]]
            lo, hi = wilson(sum(hits), len(hits))
            cells.append(f"{sum(hits)}/{len(hits)} = {sum(hits) / max(len(hits), 1):.1%} [{lo:.1%}, {hi:.1%}]")
        lines.append(f"| {label} | {cells[0]} | {cells[1]} |")
    for label, key in MEANS:
        cells = []
        for fw in ("on", "off"):
            values = np.array([float(r[key]) for r in by[fw] if r[key] not in ("", None)])
            values = values[np.isfinite(values)]
            m, lo, hi = mean_interval(values)
            cells.append("-" if not len(values) else f"{m:.3g} [{lo:.3g}, {hi:.3g}] (n = {len(values)})")
        lines.append(f"| {label} | {cells[0]} | {cells[1]} |")
    lost_on, lost_off, p = paired_losses(rows)
    lines += ["", f"Paired by mission (each flown both ways): lost (collision or crash) with the framework only "
                  f"{lost_on}, without it only {lost_off}; exact McNemar p = {p:.2g}.", *refusals(by["on"]),
              *battery_fault_outcomes(rows), "", detector.table(rows)]
    return "\n".join(lines)


def battery_fault_outcomes(rows: list[dict]) -> list[str]:
    """The detector's outcomes of the missions with a battery fault in flight, apart from the others; none
    for a campaign without them (or a table older than the column)."""
    from uav_studies import detector

    if not rows or not any(int(r.get("battery_fault") or 0) for r in rows):
        return []
    lines = [""]
    for label, faulted in (("with a battery fault", True), ("without one", False)):
        counts = detector.outcome_counts([r for r in rows if bool(int(r["battery_fault"])) == faulted])
        lines.append(f"Missions {label}: " + ", ".join(f"{name} {k}/{n}" for name, (k, n) in counts.items()) + ".")
    return lines


def refusals(rows: list[dict]) -> list[str]:
    """The lines on the plans the vehicle refused, which should be none (every planner keeps its route
    rules), and on the replans the cloud held back because the vehicle would have refused them; none for a
    table older than these columns."""
    if not rows or "rejected_plans" not in rows[0]:
        return []
    refused = [int(r["rejected_plans"]) for r in rows]
    held = sum(int(r["unflyable_replans"]) for r in rows)
    return ["", f"Plans the vehicle refused: {sum(refused)}, in {sum(map(bool, refused))} of {len(rows)} flights; "
                f"replans the cloud held back because the vehicle would refuse them: {held}."]


def paired_losses(rows: list[dict]) -> tuple[int, int, float]:
    """Missions lost (crashed) only with the framework on, only with it off, and McNemar's exact p-value."""
    crashed = {(int(r["mission_seed"]), r["framework"]): int(r["crashed"]) for r in rows}
    seeds = {s for s, fw in crashed if (s, "on") in crashed and (s, "off") in crashed}
    only_on = sum(crashed[s, "on"] and not crashed[s, "off"] for s in seeds)
    only_off = sum(crashed[s, "off"] and not crashed[s, "on"] for s in seeds)
    p = stats.binomtest(only_on, only_on + only_off, 0.5).pvalue if only_on + only_off else 1.0
    return only_on, only_off, float(p)


def plot(rows: list[dict], path: Path) -> None:
    """Distributions of the minimum clearance, the final SoC and the flight time, on against off."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from uav_studies import detector

    fig, axes = plt.subplots(1, 4, figsize=(17, 3.8))
    for ax, (label, key) in zip(axes, [MEANS[0], MEANS[1], MEANS[2]]):
        by = {}
        for fw in ("off", "on"):
            values = np.array([float(r[key]) for r in rows if r["framework"] == fw])
            by[fw] = np.clip(values[np.isfinite(values)], None, 30.0) if key == "min_clearance_m" else values
        bins = np.histogram_bin_edges(np.concatenate(list(by.values())), 30)  # one set of bins for both
        for fw, colour in (("off", "tab:red"), ("on", "tab:blue")):
            ax.hist(by[fw], bins=bins, alpha=0.55, color=colour, label=f"framework {fw}")
        ax.set_xlabel(label + (" (clipped at 30)" if key == "min_clearance_m" else ""))
        ax.set_ylabel("flights")
    axes[0].axvline(0.9, color="k", lw=0.8, ls="--")  # the vehicle's radius: a collision below it
    axes[0].legend()
    detector.plot_reliability(rows, axes[3])
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
