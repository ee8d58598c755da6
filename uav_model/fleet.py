"""A fleet: many vehicles in one city (docs/design.md, "A fleet"), read from one scenario file.

A fleet file holds the city, the landing spots, the forecast, the thresholds and the timeout once, and a
``vehicles`` list; each entry holds what a single-vehicle scenario holds of one vehicle (``start``,
``mission``, ``seed``, ``battery``, ``degradation``, ``faults``) under a ``name`` that becomes its ROS
namespace (``/uav1``). Every vehicle is read through the single-vehicle validation
(uav_model.scenario.parse_scenario) with the shared fields merged in, so each rule is written once; an
error names the vehicle (``vehicles[1]``) and then the field. A file without ``vehicles`` is a fleet of
one named ``uav1``: every single-vehicle scenario stays valid.

Two vehicles collide when their hulls touch (:func:`hull_separation` < 0), the rule the world
(uav_sim_node.world) applies to the truth and the cloud's traffic risk (cloud_planner_node.traffic) to
the predicted samples.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .mission import DEFAULT_NAME, ScenarioError, default_radius, parse_yaml, read_scenario_file, split_fleet
from .scenario import Scenario, parse_scenario

__all__ = ["DEFAULT_NAME", "Fleet", "hull_separation", "load_fleet", "parse_fleet"]


def hull_separation(a: np.ndarray, b: np.ndarray, radius_a: float, radius_b: float) -> np.ndarray:
    """Distance between two vehicles' hulls, the centres' distance less both radii [m] (< 0: they touch);
    positions (..., 3) broadcast against each other."""
    return np.linalg.norm(np.asarray(a) - np.asarray(b), axis=-1) - (radius_a + radius_b)


@dataclass(frozen=True)
class Fleet:
    """The vehicles of one city, in the file's order (which is also their right of way, cloud_planner_node.
    fleet_planner)."""

    name: str
    description: str
    names: tuple[str, ...]            # namespaces, unique
    scenarios: tuple[Scenario, ...]   # what the world flies, one per vehicle
    source: str = ""

    def __len__(self) -> int:
        return len(self.names)

    @property
    def single(self) -> bool:
        return len(self.names) == 1


def parse_fleet(data, source: str = "<scenario>", radius: float | None = None) -> Fleet:
    """Validate a fleet mapping (or a single-vehicle scenario, a fleet of one) for vehicles of ``radius``."""
    split = split_fleet(data, source)
    if split is None:
        scenario = parse_scenario(data, source, radius)
        return Fleet(scenario.name, scenario.description, (DEFAULT_NAME,), (scenario,), source)
    name, description, entries = split
    names = [vname for vname, _, _ in entries]
    scenarios = [parse_scenario(merged, where, radius) for _, merged, where in entries]
    _check_pads(scenarios, names, source, radius)
    return Fleet(name, description, tuple(names), tuple(scenarios), source)


def _check_pads(scenarios: list[Scenario], names: list[str], source: str, radius: float | None) -> None:
    """No two vehicles take off touching each other."""
    r = default_radius() if radius is None else radius
    for i in range(len(scenarios)):
        for j in range(i):
            gap = float(hull_separation(np.append(scenarios[i].start, 0.0), np.append(scenarios[j].start, 0.0), r, r))
            if gap < 0.0:
                raise ScenarioError(f"{source}: field 'vehicles[{i}].start.xy' {scenarios[i].start.tolist()}: the "
                                    f"pad overlaps {names[j]}'s by {-gap:.2f} m (vehicle radius {r} m)")


def load_fleet(name_or_path: str | Path, radius: float | None = None, text: str = "") -> Fleet:
    """Load a shipped scenario or fleet by name or any scenario file by path (see :func:`parse_fleet`); with
    ``text``, the file's contents, as a campaign's job carries them to a worker without the submitter's disk."""
    if text:
        return parse_fleet(parse_yaml(text, str(name_or_path)), str(name_or_path), radius)
    data, source = read_scenario_file(name_or_path)
    return parse_fleet(data, source, radius)
