"""A whole scenario: the mission (uav_model/mission.py) and what only the world knows.

The world's part of a scenario file is the vehicle's true state of health and charge, the faults to
inject during the flight, and the seed of its noise. The simulator flies it; the cloud never reads it
(its package may not import this module: the import-linter contract in pyproject.toml).
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

from .mission import MISSION_FIELDS, LandingSpot, Mission, ScenarioError, FieldReader, parse_mission, read_scenario_file

__all__ = ["BATTERY_PARAMETERS", "MOTOR_PARAMETERS", "Fault", "LandingSpot", "Scenario", "ScenarioError",
           "load_scenario", "parse_scenario"]

MOTOR_PARAMETERS = ("resistance", "viscous_friction", "static_friction")
BATTERY_PARAMETERS = ("capacity", "r0")


@dataclass(frozen=True)
class Fault:
    """A change of one component parameter, by ``factor`` of its value, as a step or a linear ramp."""

    time: float          # onset, sim time [s]
    component: str       # "motor" or "battery"
    motor: int           # 0-based motor index (files count motors from 1 as in Fig. 1); -1 for battery
    parameter: str       # one of MOTOR_PARAMETERS or BATTERY_PARAMETERS
    factor: float        # final value = factor * value at onset
    duration: float      # 0 for a step, ramp length otherwise [s]


@dataclass(frozen=True, kw_only=True)
class Scenario(Mission):
    """The mission and the world's truth: what the simulator flies."""

    seed: int
    initial_soc: float
    battery_factors: dict[str, float]            # parameter -> factor of nominal
    motor_factors: dict[tuple[int, str], float]  # (motor, parameter) -> factor of nominal
    faults: tuple[Fault, ...]

    @property
    def mission(self) -> Mission:
        """The part the cloud may know, without the world's fields."""
        return Mission(**{f.name: getattr(self, f.name) for f in fields(Mission)})


def parse_scenario(data, source: str = "<scenario>", radius: float | None = None) -> Scenario:
    """Validate a whole scenario mapping (as read from YAML): the mission (:func:`~uav_model.mission.
    parse_mission`, for a vehicle of ``radius``) and the world."""
    mission = parse_mission(data, source, radius)
    root = FieldReader(data, "", source)
    seed = int(root.number("seed", 0, 0, 2**31 - 1))
    ba = root.child("battery", {})
    initial_soc = ba.number("initial_soc", 1.0, 0.0, 1.0)
    ba.finish()

    de = root.child("degradation", {})
    bd = de.child("battery", {})
    battery_factors = {p: bd.number(p, 1.0, 0.0, 10.0, strict_low=True) for p in BATTERY_PARAMETERS}
    bd.finish()
    motor_factors = {}
    for i, entry in enumerate(de.items("motors", [])):
        mr = FieldReader(entry, f"degradation.motors[{i}]", source)
        motor = int(mr.number("motor", low=1, high=8)) - 1
        for p in MOTOR_PARAMETERS:
            if mr.has(p):
                motor_factors[(motor, p)] = mr.number(p, low=0.0, high=20.0, strict_low=True)
        mr.finish()
    de.finish()

    faults = []
    for i, entry in enumerate(root.items("faults", [])):
        fr = FieldReader(entry, f"faults[{i}]", source)
        component = fr.text("component", choices=("motor", "battery"))
        allowed = MOTOR_PARAMETERS if component == "motor" else BATTERY_PARAMETERS
        motor = int(fr.number("motor", low=1, high=8)) - 1 if component == "motor" else -1
        kind = fr.text("kind", "step", choices=("step", "ramp"))
        faults.append(Fault(
            time=fr.number("time", low=0.0),
            component=component,
            motor=motor,
            parameter=fr.text("parameter", choices=allowed),
            factor=fr.number("factor", low=0.0, high=20.0, strict_low=True),
            duration=fr.number("duration", low=0.0, strict_low=True) if kind == "ramp" else 0.0,
        ))
        fr.finish()

    root.finish(ignore=MISSION_FIELDS)
    return Scenario(**{f.name: getattr(mission, f.name) for f in fields(Mission)}, seed=seed,
                    initial_soc=initial_soc, battery_factors=battery_factors, motor_factors=motor_factors,
                    faults=tuple(faults))


def load_scenario(name_or_path: str | Path, radius: float | None = None) -> Scenario:
    """Load a shipped scenario by name (``nominal``) or any scenario file by path (see :func:`parse_scenario`)."""
    data, source = read_scenario_file(name_or_path)
    return parse_scenario(data, source, radius)
