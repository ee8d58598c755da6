"""The onboard battery failsafe (uav_model/failsafe.py): its charge estimate, its tiers, its return
route, and how a latched failsafe treats the cloud's plans."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from uav_model.failsafe import BatteryMonitor, clear_ground_point, return_waypoints
from uav_model.flight_rules import TIER_LAND, TIER_NONE, TIER_RETURN, TIER_WARN, tier_of
from uav_model.plan import REASON_BATTERY_RISK, REASON_COLLISION_RISK, REASON_FAILSAFE, Plan
from uav_model.scenario import load_scenario
from uav_sim_node.flight import Flight

pytestmark = pytest.mark.fast


def test_monitor_reads_the_rest_voltage_then_counts_the_rated_charge(params):
    b = params.battery
    monitor = BatteryMonitor(b)
    for _ in range(20):  # on the pad: the open-circuit voltage of a pack at 0.6
        monitor.rest_reading(float(b.ocv(np.array(0.6))))
    assert monitor.soc == pytest.approx(0.6, abs=1e-3)
    assert monitor.rest_reading(float("nan")) == monitor.soc  # a bad reading changes nothing
    flight = Flight(load_scenario("nominal"), params, 3)
    while flight.time < flight.plan_start:  # the rest voltage, read on the pad
        flight.readings()
        flight.step()
    rest, drawn = flight.onboard_soc, 0.0
    while flight.time < 10.0:
        flight.readings()
        flight.step()
        drawn += flight.state.pack_current[0] * flight.dt
    # after arming the flight rules count the pack current against the rated capacity, not the true one
    assert flight.onboard_soc == pytest.approx(rest - drawn / b.capacity, abs=1e-9)
    assert drawn > 0.0


def test_each_tier_is_reported_once_and_never_undone(params):
    p = params.failsafe
    assert tier_of(float("nan"), p.warn_soc, p.return_soc, p.land_soc) == TIER_NONE
    assert [tier_of(s, p.warn_soc, p.return_soc, p.land_soc) for s in (0.5, p.warn_soc, p.return_soc, p.land_soc)] \
        == [TIER_NONE, TIER_WARN, TIER_RETURN, TIER_LAND]
    flight = _airborne_at(Flight(load_scenario("nominal"), params, 3), p.warn_soc)
    flight.readings()
    assert [e.detail for e in flight.step() if e.kind == "failsafe"] == [f"battery warn: onboard SoC {p.warn_soc:.3f}"]
    flight.readings()
    assert not [e for e in flight.step() if e.kind == "failsafe"]
    flight.batch.onboard_soc[0] = p.land_soc  # a jump past the return tier goes straight to land
    flight.readings()
    (land,) = [e.detail for e in flight.step() if e.kind == "failsafe"]
    assert land.startswith("battery land: onboard SoC") and "landing at" in land
    flight.batch.onboard_soc[0] = 0.9
    flight.readings()
    flight.step()
    assert flight.failsafe_tier == TIER_LAND


def test_the_return_climbs_over_the_buildings_on_its_line_only(params):
    city = load_scenario("low_battery").city  # b4: x 102-132, y 10-40, 25 m
    fp = params.failsafe
    over = return_waypoints(city, np.array([123.5, 49.0, 10.0]), np.array([94.0, 0.0]), fp, 120.0)
    assert over[:, 2].max() == pytest.approx(25.0 + fp.transit_margin)
    assert np.allclose(over[1, :2], [123.5, 49.0]) and np.allclose(over[-1, :2], [94.0, 0.0])  # climbs in place
    street = return_waypoints(city, np.array([94.0, 48.0, 10.0]), np.array([94.0, 0.0]), fp, 120.0)
    assert len(street) == 2 and np.all(street[:, 2] == 10.0)  # mid-street south: no building within 3 m
    capped = return_waypoints(city, np.array([123.5, 49.0, 10.0]), np.array([94.0, 0.0]), fp, 20.0)
    assert capped[:, 2].max() == 20.0


def test_landing_in_place_moves_off_a_roof_to_the_nearest_clear_ground(params):
    city = load_scenario("low_battery").city
    assert np.allclose(clear_ground_point(city, np.array([94.0, 48.0]), 3.0), [94.0, 48.0])
    ground = clear_ground_point(city, np.array([105.5, 19.7]), 3.0)  # over b4, 3.5 m from its west wall
    assert ground[0] == pytest.approx(102.0 - 3.0, abs=0.01) and ground[1] == pytest.approx(19.7)
    assert city.distance(ground).min() >= 3.0


def _airborne_at(flight: Flight, soc: float) -> Flight:
    while flight.time < 20.0:
        flight.readings()
        flight.step()
    flight.batch.onboard_soc[0] = soc
    return flight


def test_the_return_tier_takes_over_and_then_gives_way_only_to_an_emergency_landing(params):
    flight = _airborne_at(Flight(load_scenario("low_battery"), params, 3), params.failsafe.return_soc)
    flight.readings()
    events = flight.step()
    assert [e.kind for e in events][:2] == ["failsafe", "plan_accepted"] and "returning to" in events[0].detail
    assert flight.plan.reason == REASON_FAILSAFE and flight.plan.issuer == "onboard"
    assert flight.plan.cruise_speed == params.failsafe.return_speed
    w = flight.plan.waypoints
    detour = Plan(5, REASON_COLLISION_RISK, "de", w, 1.0, True)
    assert flight.accept(detour).kind == "plan_rejected"
    landing = Plan(6, REASON_BATTERY_RISK, "prm", w, 1.0, True)
    assert flight.accept(landing).kind == "plan_accepted"
    flight.batch.onboard_soc[0] = params.failsafe.land_soc
    flight.readings()
    assert any(e.kind == "failsafe" and "landing at" in e.detail for e in flight.step())
    event = flight.accept(dataclasses.replace(landing, plan_id=7))
    assert event.kind == "plan_rejected" and "(land) has latched" in event.detail


def test_an_emergency_landing_under_way_is_not_replaced_by_the_return(params):
    flight = _airborne_at(Flight(load_scenario("low_battery"), params, 3), 0.5)
    w = np.array([flight.state.position[0], [0.0, 0.0, 10.0]])
    assert flight.accept(Plan(1, REASON_BATTERY_RISK, "prm", w, 1.0, True)).kind == "plan_accepted"
    flight.batch.onboard_soc[0] = params.failsafe.return_soc
    flight.readings()
    (event,) = [e for e in flight.step() if e.kind == "failsafe"]
    assert "already landing" in event.detail and flight.plan.plan_id == 1
