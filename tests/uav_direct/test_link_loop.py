"""The direct loop over a link (uav_model.link in each direction): motor_fault's replan crosses a slow, lossy
link, and with the link cut the onboard failsafe lands low_battery."""
from __future__ import annotations

import pytest

from uav_model.link import LinkConfig


@pytest.fixture(scope="module")
def through_a_lossy_link(params):
    """On the cores without DDS: 1 s each way and 20 % of the messages lost (the graph
    through the relay: `run_mission.py --scenario motor_fault --link-latency 1 --link-drop 0.2`)."""
    from uav_direct.loop import DirectConfig, fly_direct
    from uav_model.scenario import load_scenario

    sc = load_scenario("motor_fault")
    return fly_direct(sc, params, sc.seed, DirectConfig(link=LinkConfig(latency=1.0, drop=0.2, seed=2)))


@pytest.mark.slow
def test_the_motor_fault_replan_crosses_a_slow_lossy_link(through_a_lossy_link):
    s = through_a_lossy_link
    assert any(r["planner"] == "de" and r["accepted"] and r["time"] > 25.0 for r in s["replans"])


@pytest.mark.slow
def test_the_motor_fault_replan_through_a_slow_lossy_link_completes(through_a_lossy_link):
    s = through_a_lossy_link
    assert s["outcome"] == "completed" and not s["collided"] and s["min_obstacle_distance_m"] > 1.0
    assert 0.18 < s["link"]["lost"] / s["link"]["sent"] < 0.22


@pytest.mark.slow
def test_low_battery_with_the_link_cut_after_take_off_lands_by_the_onboard_failsafe(params):
    """On the cores: nothing crosses from 3 s on, before the cloud's diversion (5.5 s);
    the cloud stops assessing stale estimates and the onboard failsafe lands the vehicle at mid_street
    (the graph through the relay, `--link-cut 3 inf`: the same, README's fault table)."""
    from uav_direct.loop import DirectConfig, fly_direct
    from uav_model.scenario import load_scenario

    sc = load_scenario("low_battery")
    s = fly_direct(sc, params, sc.seed, DirectConfig(link=LinkConfig(cut_from=3.0)))
    assert s["outcome"] == "emergency_landed" and s["landing_spot"] == "mid_street" and not s["collided"]
    assert not any(r["accepted"] for r in s["replans"]) and s["final_soc"] < 0.05
    assert s["risk_assessments"] < 10  # stale estimates are not assessed


@pytest.mark.slow
def test_an_announcement_the_link_lost_is_made_good_by_its_repeat(params):
    """motor_fault with the link cut from 28.7 s, after the DE's plan 1 was sent and before the vehicle took
    it over and announced it, to 36 s: the repeats of the announcement (contract.ANNOUNCE_RATE) tell the cloud
    once the link is back, so it sends no plan built on plan 0, which the vehicle no longer flies (without
    them it sent plan 3 from plan 0 at 38.2 s, and the vehicle took it over)."""
    from uav_direct.loop import DirectConfig, fly_direct
    from uav_model.scenario import load_scenario

    sc = load_scenario("motor_fault")
    s = fly_direct(sc, params, sc.seed, DirectConfig(link=LinkConfig(latency=0.5, cut_from=28.7, cut_until=36.0)))
    (first, *later) = s["replans"]
    assert first["accepted"] and 28.7 <= first["taken_over_at"] < 36.0  # announced inside the cut
    assert all(r["from_plan"] >= first["plan_id"] for r in later if r["time"] >= 36.0)
    assert s["outcome"] == "completed" and not s["collided"]
