"""Scenario files: shipped ones load; a malformed one names the field and the value, and starts nothing."""
from __future__ import annotations

import copy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from uav_model.mission import SHIPPED
from uav_model.scenario import ScenarioError, load_scenario, parse_scenario

pytestmark = pytest.mark.fast
ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", ["nominal", "motor_fault", "low_battery"])
def test_shipped_scenarios_load_with_clear_routes(name):
    s = load_scenario(name)
    assert s.name == name
    assert s.city.clearance(s.mission_waypoints()).min() > 2.0  # the route keeps the 2 m clearance


def test_motor_fault_is_on_motor_2_and_low_battery_is_short_of_charge():
    fault = load_scenario("motor_fault").faults[0]
    assert (fault.motor, fault.parameter, fault.factor) == (1, "resistance", 3.0)
    assert load_scenario("low_battery").initial_soc < 0.2


def _nominal():
    return yaml.safe_load((SHIPPED / "nominal.yaml").read_text())


@pytest.mark.parametrize("mutate, field, value", [
    (lambda d: d["mission"].update(cruise_speed=-1), "mission.cruise_speed", "-1"),
    (lambda d: d["mission"]["waypoints"].__setitem__(1, [94, "north"]), "mission.waypoints[1]", "north"),
    (lambda d: d["mission"]["waypoints"].append([25, 25]), "mission.waypoints[2]", "[25.0, 25.0]"),
    (lambda d: d["map"]["buildings"][0].update(x=[40, 10]), "map.buildings[0].x", "[40, 10]"),
    (lambda d: d["battery"].update(initial_soc=float("nan")), "battery.initial_soc", "nan"),
    (lambda d: d.update(faults=[{"time": 3, "component": "motor", "motor": 9, "parameter": "resistance",
                                 "factor": 2}]), "faults[0].motor", "9"),
    (lambda d: d.update(faults=[{"time": 3, "component": "battery", "parameter": "resistance",
                                 "factor": 2}]), "faults[0].parameter", "resistance"),
    (lambda d: d["wind"].update(turbulence="hurricane"), "wind.turbulence", "hurricane"),
    (lambda d: d.update(colour="blue"), "colour", ""),
    (lambda d: d["start"].update(xy=[500, 0]), "start.xy", "500"),
])
def test_malformed_field_is_named_with_its_value(mutate, field, value):
    data = copy.deepcopy(_nominal())
    mutate(data)
    with pytest.raises(ScenarioError) as err:
        parse_scenario(data, "test.yaml")
    assert f"'{field}'" in str(err.value)
    assert value in str(err.value)


def test_run_mission_stops_on_a_bad_file_with_exit_code_2(tmp_path):
    data = _nominal()
    data["mission"]["altitude"] = "high"
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_mission.py"), "--scenario", str(bad),
                           "--out", str(out)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "'mission.altitude'" in proc.stderr and "'high'" in proc.stderr
    assert not out.exists()  # nothing started, nothing written


@pytest.mark.parametrize("seed", range(25))
def test_generated_missions_validate_keep_clearance_and_repeat(seed):
    from uav_sim_node import citygen

    data = citygen.random_scenario(seed)
    assert citygen.random_scenario(seed) == data  # a seed determines the mission
    s = parse_scenario(copy.deepcopy(data), f"random_{seed}")
    route = s.mission_waypoints()
    legs_xy = np.diff(route[:, :2], axis=0)
    assert np.all((legs_xy == 0.0).any(axis=1))  # every leg runs exactly along x or y (the narrow pass needs it)
    legs = np.concatenate([np.linspace(a, b, 400) for a, b in zip(route[:-1], route[1:])]) if len(route) > 1 else route
    d = s.city.distance(legs[:, :2]).min(axis=0)
    narrow = np.array(["_narrow" in n for n in s.city.names])
    assert np.all(d[~narrow] >= 3.0)  # street centre lines: half a street (6-14 m) from the walls
    lo, hi = citygen.NARROW_PASS_M
    assert narrow.sum() <= 1 and np.all((d[narrow] >= lo - 1e-6) & (d[narrow] <= hi + 1e-6))  # the one tight pass
    assert len(s.landing_spots) >= 2
    length = np.abs(np.diff(route[:, :2], axis=0)).sum()
    need = citygen.SOC_PER_SECOND * (length + citygen.CLIMB_AND_LAND_S) / s.battery_factors["capacity"]
    endurance = (s.initial_soc - citygen.SOC_FLOOR) / need
    assert s.initial_soc == 0.12 or citygen.ENDURANCE[0] - 0.01 <= endurance <= citygen.ENDURANCE[1] + 0.01


@pytest.mark.parametrize("seed", range(10))
def test_a_healthy_mission_has_the_same_city_and_route_a_full_new_pack_and_centimetre_coordinates(seed):
    from uav_sim_node import citygen

    data, healthy = citygen.random_scenario(seed), citygen.random_scenario(seed, healthy=True)
    assert healthy["map"] == data["map"] and healthy["mission"] == data["mission"] and healthy["start"] == data["start"]
    assert healthy["battery"] == {"initial_soc": 1.0} and "degradation" not in healthy and "faults" not in healthy
    s = parse_scenario(copy.deepcopy(healthy), f"random_{seed}")
    assert s.initial_soc == 1.0 and not s.faults and set(s.battery_factors.values()) <= {1.0} and not s.motor_factors

    def coordinates(m):
        yield from m["start"]["xy"]
        yield from (v for p in m["mission"]["waypoints"] for v in p)
        yield from (v for b in m["map"]["buildings"] for v in (*b["x"], *b["y"]))
        yield from (v for spot in m["landing_spots"] for v in spot["xy"])
    assert all(round(v, 2) == v for v in coordinates(data))


def test_generated_missions_carry_the_hazards_at_their_rates():
    from uav_sim_node import citygen

    missions = [citygen.random_scenario(seed) for seed in range(200)]
    narrow = np.mean([any("_narrow" in b["name"] for b in m["map"]["buildings"]) for m in missions])
    faults = np.mean([bool(m.get("faults")) for m in missions])
    # a draw finds no building beside its route in some 6 % of the missions; fewer narrow passes mean a leg was
    # misread (as when the start was not rounded with the route)
    assert 0.4 < narrow <= citygen.NARROW_PASS_P + 0.07 and 0.4 < faults < 0.6


def test_battery_faults_come_in_a_quarter_of_the_missions_and_change_nothing_else():
    """The campaign's --battery-faults: a stream of their own, so each mission is otherwise the one flown
    without them (the committed campaigns' missions stay as they were)."""
    from uav_sim_node import citygen

    with_them = [citygen.random_scenario(seed, battery_faults=True) for seed in range(400)]
    battery = [[f for f in m.get("faults", []) if f["component"] == "battery"] for m in with_them]
    assert abs(np.mean([bool(b) for b in battery]) - citygen.BATTERY_FAULT_P) < 0.06
    kinds = {(f["parameter"], f["kind"]) for b in battery for f in b}
    assert kinds == {("r0", "ramp"), ("capacity", "step")}
    for seed, (m, b) in enumerate(zip(with_them, battery)):
        plain = citygen.random_scenario(seed)
        others = [f for f in m.get("faults", []) if f["component"] != "battery"]
        assert {k: v for k, v in m.items() if k != "faults"} == {k: v for k, v in plain.items() if k != "faults"}
        assert others == plain.get("faults", [])
        if b:
            parse_scenario(copy.deepcopy(m), f"random_{seed}")  # what a campaign writes reads back


@pytest.mark.parametrize("change, reason", [
    (lambda w, p: (w, dict(plan_id=0)), "not newer"),
    (lambda w, p: (np.vstack([w] * 100), {}), "1 <= W <= 200"),
    (lambda w, p: (w + [[np.nan, 0, 0]], {}), "non-finite"),
    (lambda w, p: (w + [[1e4, 0, 0]], {}), "waypoints[0] [10000.0"),
    (lambda w, p: (w + [[0, 0, 500]], {}), "altitude 510 m"),
    (lambda w, p: (np.vstack([w[:1], [[25.0, 25.0, 10.0]], w[1:]]), {}), "waypoints[1] [25.0, 25.0, 10.0] lies within 0.9 m of building"),
    (lambda w, p: (w, dict(cruise_speed=40.0)), "cruise_speed 40.0"),
])
def test_onboard_plan_validation_names_the_field_and_value(params, change, reason):
    from uav_model.plan import REASON_COLLISION_RISK, Plan
    from uav_sim_node.flight import Flight

    flight = Flight(load_scenario("motor_fault"), params, 1)  # b0 covers (25, 25)
    w, fields = change(flight.plan.waypoints.copy(), params)
    plan = Plan(fields.get("plan_id", 1), REASON_COLLISION_RISK, "test", w, fields.get("cruise_speed", 1.0), True)
    event = flight.accept(plan)
    assert event.kind == "plan_rejected" and reason in event.detail, event.detail
    assert flight.plan.plan_id == 0


def test_the_mission_is_what_the_cloud_may_know_and_the_cloud_takes_nothing_else(params):
    from dataclasses import fields

    from cloud_planner_node.assessor import MissionAssessor
    from uav_model.mission import Mission, load_mission

    scenario, mission = load_scenario("motor_fault"), load_mission("motor_fault")
    names = {f.name for f in fields(Mission)}
    assert not names & {"faults", "initial_soc", "battery_factors", "motor_factors", "seed"}
    assert type(scenario.mission) is Mission and scenario.mission.name == mission.name
    assert np.array_equal(scenario.mission.waypoints, mission.waypoints) and scenario.faults
    with pytest.raises(TypeError, match="takes the Mission"):
        MissionAssessor(scenario, params)
    MissionAssessor(mission, params)


def test_the_world_part_is_checked_by_the_scenario_loader_only(tmp_path):
    from uav_model.mission import load_mission

    text = (SHIPPED / "motor_fault.yaml").read_text().replace("factor: 3.0", "factor: -3.0")
    assert "factor: -3.0" in text
    path = tmp_path / "bad_fault.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioError, match=r"faults\[0\]\.factor"):
        load_scenario(path)
    assert load_mission(path).name == "motor_fault"  # the cloud never reads the faults
