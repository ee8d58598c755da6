"""What the cloud may know of a scenario: the city, the route, the landing spots, the forecast, the rules.

A scenario file (YAML, see README "Scenario format") holds two parts. This module reads the first, the
:class:`Mission`: everything an operator files before the flight and the cloud plans with. The second,
what only the world knows (the faults to inject, the true degradation and charge of the vehicle, the
seed of its noise), is read by uav_model/scenario.py, which the cloud's package may not import (the
import-linter contract in pyproject.toml). :func:`load_mission` validates every field it reads and
raises :class:`ScenarioError` naming the field and the offending value, so that nothing starts on a
bad file.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
import yaml

from .city import City
from .route_rules import CRUISE_SPEED, MAX_ALTITUDE, MAX_WAYPOINTS, route_error
from .wind import W20_PRESETS

SHIPPED = Path(__file__).with_name("scenarios")
MAX_FILE_BYTES = 1 << 18   # a scenario is a few kB (2000 buildings: 120 kB); the parse cost stays under a second
MAX_BUILDINGS = 2000
MAX_VALUES = 100_000        # values a scenario's YAML may stand for, its aliases expanded (2000 buildings: 26 000)
MAX_TIMEOUT = 86400.0       # [s] a day: longer than any pack lasts
THRESHOLD_DEFAULTS = {"dsafe": 1.0, "tau_fail": 0.8, "tau_safe": 0.6, "min_clearance": 2.0, "soc_floor": 0.1}
# the paper's tau_safe / tau_fail (0.6 / 0.8), kept when a study sweeps tau_fail
TAU_SAFE_RATIO = THRESHOLD_DEFAULTS["tau_safe"] / THRESHOLD_DEFAULTS["tau_fail"]
MISSION_FIELDS = ("name", "description", "map", "landing_spots", "start", "mission", "wind", "thresholds", "timeout")
WORLD_FIELDS = ("seed", "battery", "degradation", "faults")  # read by uav_model/scenario.py only
# a fleet file (uav_model/fleet.py): the fields every vehicle shares, and what each vehicle's entry holds
SHARED_FIELDS = tuple(f for f in MISSION_FIELDS if f not in ("start", "mission"))
VEHICLE_FIELDS = ("name", "start", "mission", *WORLD_FIELDS)
MAX_VEHICLES = 64
VEHICLE_NAME = re.compile(r"[a-z][a-z0-9_]{0,31}$")  # one ROS name token: the vehicle's namespace
DEFAULT_NAME = "uav1"  # the one vehicle of a single-vehicle scenario


class ScenarioError(ValueError):
    """A scenario file is malformed; the message names the field and the value."""


@dataclass(frozen=True)
class LandingSpot:
    name: str
    xy: np.ndarray  # (2,) [m]


@dataclass(frozen=True)
class Mission:
    """The part of a scenario the cloud may know."""

    name: str
    description: str
    origin: tuple[float, float, float]  # geodetic latitude, longitude [deg], altitude [m] of map (0,0,0)
    city: City
    landing_spots: tuple[LandingSpot, ...]
    start: np.ndarray                 # (2,) take-off point [m]
    start_yaw: float                  # [rad]
    altitude: float                   # flight altitude [m]
    cruise_speed: float               # [m/s]
    waypoints: np.ndarray             # (W, 2) [m]
    wind_nominal: np.ndarray          # (3,) forecast [m/s]
    turbulence_w20: float             # forecast [m/s]
    thresholds: dict[str, float]
    timeout: float                    # [s]
    source: str = field(default="", compare=False)

    def mission_waypoints(self) -> np.ndarray:
        """The plan's waypoints in 3-D: take-off point, route, all at flight altitude, (W+1, 3)."""
        xy = np.vstack([self.start, self.waypoints])
        return np.column_stack([xy, np.full(len(xy), self.altitude)])


class FieldReader:
    """Typed access to a YAML mapping that reports errors with the dotted field path."""

    def __init__(self, data, path: str, source: str):
        if not isinstance(data, dict):
            raise ScenarioError(f"{source}: field '{path or '<root>'}' must be a mapping, got {data!r}")
        self.data, self.path, self.source = data, path, source
        self.used: set[str] = set()

    def _name(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def fail(self, key: str, message: str, value) -> ScenarioError:
        return ScenarioError(f"{self.source}: field '{self._name(key)}' {message}, got {value!r}")

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default=...):
        self.used.add(key)
        if key not in self.data:
            if default is ...:
                raise ScenarioError(f"{self.source}: missing field '{self._name(key)}'")
            return default
        return self.data[key]

    def number(self, key: str, default=..., low: float = -np.inf, high: float = np.inf,
               strict_low: bool = False) -> float:
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
            raise self.fail(key, "must be a finite number", value)
        if value < low or value > high or (strict_low and value <= low):
            bound = f"> {low}" if strict_low else f"in [{low}, {high}]"
            raise self.fail(key, f"must be {bound}", value)
        return float(value)

    def text(self, key: str, default=..., choices: tuple[str, ...] | None = None) -> str:
        value = self.raw(key, default)
        if not isinstance(value, str) or (choices and value not in choices):
            raise self.fail(key, f"must be one of {list(choices)}" if choices else "must be a string", value)
        return value

    def vector(self, key: str, size: int, default=...) -> np.ndarray:
        value = self.raw(key, default)
        arr = _as_vector(value, size)
        if arr is None:
            raise self.fail(key, f"must be a list of {size} finite numbers", value)
        return arr

    def child(self, key: str, default=...) -> "FieldReader":
        return FieldReader(self.raw(key, default), self._name(key), self.source)

    def items(self, key: str, default=...) -> list:
        value = self.raw(key, default)
        if not isinstance(value, list):
            raise self.fail(key, "must be a list", value)
        return value

    def finish(self, ignore: tuple[str, ...] = ()) -> None:
        """Refuse a field that was not read (``ignore``: fields another parser reads)."""
        unknown = sorted(set(self.data) - self.used - set(ignore))
        if unknown:
            raise ScenarioError(f"{self.source}: unknown field '{self._name(unknown[0])}'"
                                f" (known: {sorted(self.used)})")


def _as_vector(value, size: int) -> np.ndarray | None:
    if not isinstance(value, (list, tuple)) or len(value) != size:
        return None
    if any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value):
        return None
    arr = np.asarray(value, dtype=float)
    return arr if np.all(np.isfinite(arr)) else None


def _interval(r: FieldReader, key: str) -> tuple[float, float]:
    lo, hi = r.vector(key, 2)
    if not lo < hi:
        raise r.fail(key, "must be [min, max] with min < max", r.data[key])
    return float(lo), float(hi)


def parse_mission(data, source: str = "<scenario>", radius: float | None = None) -> Mission:
    """Validate the mission part of a scenario mapping (as read from YAML) and build the :class:`Mission`.

    Its own plan (take-off point and route at altitude) keeps the route rules every plan keeps
    (route_rules.py), for a vehicle of ``radius`` (default: the shipped vehicle's). The world's fields
    are left unread.
    """
    root = FieldReader(data, "", source)
    name = root.text("name")
    description = root.text("description", "")

    m = root.child("map")
    origin_r = m.child("origin")
    origin = (origin_r.number("lat", low=-90, high=90), origin_r.number("lon", low=-180, high=180),
              origin_r.number("alt", 0.0))
    origin_r.finish()
    bounds_r = m.child("bounds")
    bounds = np.array([*_interval(bounds_r, "x"), *_interval(bounds_r, "y")])
    bounds_r.finish()
    rects, heights, names = [], [], []
    buildings = m.items("buildings")
    if len(buildings) > MAX_BUILDINGS:
        raise m.fail("buildings", f"must hold at most {MAX_BUILDINGS} buildings", f"{len(buildings)} buildings")
    for i, b in enumerate(buildings):
        br = FieldReader(b, f"map.buildings[{i}]", source)
        rect = [*_interval(br, "x"), *_interval(br, "y")]
        heights.append(br.number("height", low=0.0, strict_low=True))
        names.append(br.text("name", f"b{i}"))
        br.finish()
        rects.append(rect)
    m.finish()
    city = City(np.array(rects, dtype=float).reshape(-1, 4), np.array(heights, dtype=float), tuple(names), bounds)

    def in_map(r: FieldReader, key: str, xy: np.ndarray, what: str) -> None:
        if not city.inside_bounds(xy):
            raise r.fail(key, f"({what}) must lie inside map.bounds {bounds.tolist()}", xy.tolist())
        if len(city.heights) and city.distance(xy).min() <= 0.0:
            inside = city.names[int(np.argmin(city.distance(xy)))]
            raise r.fail(key, f"({what}) must not lie inside building '{inside}'", xy.tolist())

    spots = []
    for i, s in enumerate(root.items("landing_spots", [])):
        sr = FieldReader(s, f"landing_spots[{i}]", source)
        xy = sr.vector("xy", 2)
        in_map(sr, "xy", xy, "landing spot")
        spots.append(LandingSpot(sr.text("name", f"L{i}"), xy))
        sr.finish()

    st = root.child("start")
    start = st.vector("xy", 2)
    in_map(st, "xy", start, "take-off point")
    start_yaw = np.deg2rad(st.number("yaw_deg", 0.0, -360, 360))
    st.finish()

    mi = root.child("mission")
    altitude = mi.number("altitude", low=1.0, high=MAX_ALTITUDE)
    cruise = mi.number("cruise_speed", 1.0, low=CRUISE_SPEED[0], high=CRUISE_SPEED[1])
    wps = mi.items("waypoints")
    if not 0 < len(wps) < MAX_WAYPOINTS:  # the take-off point is the plan's first waypoint
        raise mi.fail("waypoints", f"must hold 1 to {MAX_WAYPOINTS - 1} waypoints", f"{len(wps)} waypoints")
    waypoints = []
    for i, w in enumerate(wps):
        point = _as_vector(w, 2)
        if point is None:
            raise mi.fail(f"waypoints[{i}]", "must be [x, y] in metres", w)
        in_map(mi, f"waypoints[{i}]", point, "waypoint")
        waypoints.append(point)
    mi.finish()
    route = np.column_stack([np.vstack([start, waypoints]), np.full(len(waypoints) + 1, altitude)])
    broken = route_error(route, cruise, city, default_radius() if radius is None else radius)
    if broken:
        raise ScenarioError(f"{source}: {_route_field(*broken)}")

    wr = root.child("wind", {})
    wind = wr.vector("nominal", 3, [0.0, 0.0, 0.0])
    turb = wr.raw("turbulence", "none")
    if isinstance(turb, str):
        if turb not in W20_PRESETS:
            raise wr.fail("turbulence", f"must be a number [m/s] or one of {list(W20_PRESETS)}", turb)
        w20 = W20_PRESETS[turb]
    else:
        w20 = wr.number("turbulence", low=0.0, high=30.0)
    wr.finish()

    th = root.child("thresholds", {})
    thresholds = {k: th.number(k, v, low=0.0) for k, v in THRESHOLD_DEFAULTS.items()}
    thresholds["risk_budget"] = th.number("risk_budget", 0.0, low=0.0, high=1.0)  # 0: the paper's profile
    th.finish()
    timeout = root.number("timeout", 900.0, low=1.0, high=MAX_TIMEOUT, strict_low=True)
    root.finish(ignore=WORLD_FIELDS)
    return Mission(name, description, origin, city, tuple(spots), start, float(start_yaw), altitude, cruise,
                   np.array(waypoints), wind, float(w20), thresholds, timeout, source)



def _route_field(where: str, what: str) -> str:
    """A route rule's verdict on plan 0 (route_rules.route_error) in the scenario's own field names."""
    def name(i: int) -> str:
        return "start.xy" if i == 0 else f"mission.waypoints[{i - 1}]"

    if "[" not in where:  # the whole route or its speed: already checked field by field above
        return f"field 'mission.{where}' {what}"
    i = int(where[where.index("[") + 1:-1])
    if where.startswith("legs"):
        return f"field '{name(i + 1)}': the leg to it from {name(i)}, {what}"
    return f"field '{name(i)}' {what}"


def read_scenario_file(name_or_path: str | Path):
    """The YAML mapping of a shipped scenario by name (``nominal``) or of any scenario file; returns
    (mapping, path as text)."""
    path = Path(name_or_path)
    if not path.suffix and not path.exists():
        path = SHIPPED / f"{name_or_path}.yaml"
    if not path.is_file():
        shipped = sorted(p.stem for p in SHIPPED.glob("*.yaml"))
        raise ScenarioError(f"scenario '{name_or_path}' is neither a file nor a shipped scenario {shipped}")
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ScenarioError(f"{path}: {size} bytes, more than a scenario's {MAX_FILE_BYTES} bytes")
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{path}: not a text file (byte {exc.start} is not UTF-8)") from None
    except OSError as exc:
        raise ScenarioError(f"{path}: unreadable ({exc.strerror})") from None
    return parse_yaml(text, str(path)), str(path)


def parse_yaml(text: str, source: str):
    """The mapping a scenario file's ``text`` holds (a duplicate key is an error), as read from ``source``:
    what a campaign's job carries to a worker that may not share the submitter's disk."""
    if len(text.encode("utf-8")) > MAX_FILE_BYTES:
        raise ScenarioError(f"{source}: more than a scenario's {MAX_FILE_BYTES} bytes")
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{source}: not valid YAML: {' '.join(str(exc).split())}") from None
    except RecursionError:
        raise ScenarioError(f"{source}: not a scenario: nested too deeply") from None


def split_fleet(data, source: str) -> tuple[str, str, list[tuple[str, dict, str]]] | None:
    """A fleet mapping's name, description and, per vehicle, its name, the single-vehicle scenario mapping
    it stands for (the shared fields merged into its entry) and where that is in the file; None for a
    single-vehicle scenario. Checks the names and where each field sits; the rest is each vehicle's
    scenario's to validate (uav_model.scenario, or :func:`parse_mission` for the cloud)."""
    root = FieldReader(data, "", source)
    if not root.has("vehicles"):
        return None
    name, description = root.text("name"), root.text("description", "")
    items = root.items("vehicles")
    if not 0 < len(items) <= MAX_VEHICLES:
        raise root.fail("vehicles", f"must list 1 to {MAX_VEHICLES} vehicles", f"{len(items)} vehicles")
    for key in ("start", "mission", *WORLD_FIELDS):
        if root.has(key):
            raise root.fail(key, "belongs to each vehicle in a fleet file (vehicles[i]." + key + ")", root.raw(key))
    shared = {k: data[k] for k in SHARED_FIELDS if k in data}
    entries: list[tuple[str, dict, str]] = []
    for i, entry in enumerate(items):
        vr = FieldReader(entry, f"vehicles[{i}]", source)
        vname = vr.text("name", f"uav{i + 1}")
        if not VEHICLE_NAME.match(vname):
            raise vr.fail("name", "must be a ROS name token (a lower-case letter, then letters, digits or _)", vname)
        if any(vname == other for other, _, _ in entries):
            raise vr.fail("name", "must be unique in the fleet", vname)
        vr.finish(ignore=VEHICLE_FIELDS)
        merged = {**shared, **{k: v for k, v in entry.items() if k != "name"}, "name": f"{name}/{vname}"}
        entries.append((vname, merged, f"{source}: vehicles[{i}] ({vname})"))
    root.finish(ignore=("vehicles",) + SHARED_FIELDS)
    return name, description, entries


def load_fleet_missions(name_or_path: str | Path, radius: float | None = None
                        ) -> tuple[tuple[str, ...], tuple[Mission, ...]]:
    """The vehicles' names and missions of a fleet file, or of a single-vehicle scenario (a fleet of one
    named DEFAULT_NAME): what the cloud may know of a fleet (uav_model.fleet reads the rest)."""
    data, source = read_scenario_file(name_or_path)
    split = split_fleet(data, source)
    if split is None:
        return (DEFAULT_NAME,), (parse_mission(data, source, radius),)
    _, _, entries = split
    return (tuple(vname for vname, _, _ in entries),
            tuple(parse_mission(merged, where, radius) for _, merged, where in entries))


def load_mission(name_or_path: str | Path, radius: float | None = None) -> Mission:
    """The mission of a shipped scenario by name or of any scenario file by path (see :func:`parse_mission`)."""
    data, source = read_scenario_file(name_or_path)
    return parse_mission(data, source, radius)


class _UniqueKeyLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
    """SafeLoader that refuses a mapping with the same key twice (plain YAML keeps the last silently), and
    a document that its aliases expand to more than ``MAX_VALUES`` values or that refers to itself (a
    "billion laughs": a few hundred bytes that every reader of the mapping would walk for hours)."""

    def construct_document(self, node):
        _expanded_size(node, {})
        return super().construct_document(node)

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r} (line {key_node.start_mark.line + 1})", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep)


def _expanded_size(node, sizes: dict[int, int | None]) -> int:
    """How many values ``node`` stands for with every alias expanded (``sizes``: by node, None while it is
    being counted); a YAMLError past MAX_VALUES or on a node within itself."""
    key = id(node)
    if key in sizes:
        known = sizes[key]
        if known is None:
            raise yaml.YAMLError(f"line {node.start_mark.line + 1}: an alias refers to the value it is in")
        return known
    sizes[key] = None
    children = node.value if isinstance(node, yaml.SequenceNode) else (
        [n for pair in node.value for n in pair] if isinstance(node, yaml.MappingNode) else [])
    size = 1 + sum(_expanded_size(child, sizes) for child in children)
    if size > MAX_VALUES:
        raise yaml.YAMLError(f"its aliases expand to more than {MAX_VALUES} values (line {node.start_mark.line + 1})")
    sizes[key] = size
    return size


@lru_cache(maxsize=1)
def default_radius() -> float:
    """The shipped vehicle's frame radius [m], what a scenario's routes are checked for by default."""
    from .airframe import load_params

    return load_params().frame.radius
