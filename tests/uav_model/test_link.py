"""The link model (uav_model/link.py): latency, loss at its rate and by its seed, outage, order."""
from __future__ import annotations

import math

import pytest

from uav_model.link import Link, LinkConfig

pytestmark = pytest.mark.fast


def test_messages_arrive_after_the_latency_in_order():
    link = Link(LinkConfig(latency=1.0), "up")
    for k in range(10):
        link.send(0.1 * k, k)
    assert link.deliver(0.95) == [] and link.in_flight == 10
    assert link.deliver(1.45) == [0, 1, 2, 3, 4]
    assert link.deliver(10.0) == [5, 6, 7, 8, 9] and link.delivered == 10 and link.lost == 0


def test_losses_follow_the_rate_and_the_seed():
    def lost(seed, direction="up"):
        link = Link(LinkConfig(drop=0.2, seed=seed), direction)
        return [not link.send(0.0, k) for k in range(5000)]
    a = lost(1)
    assert 0.18 < sum(a) / len(a) < 0.22
    assert lost(1) == a and lost(2) != a and lost(1, "down") != a


def test_an_outage_loses_everything_inside_it_only():
    link = Link(LinkConfig(cut_from=2.0, cut_until=5.0), "down")
    sent = [link.send(t, t) for t in (1.0, 2.0, 4.9, 5.0)]
    assert sent == [True, False, False, True] and link.deliver(9.0) == [1.0, 5.0]
    forever = Link(LinkConfig(cut_from=3.0), "up")
    assert not forever.send(1e6, "x") and forever.config.cut_until == math.inf


@pytest.mark.parametrize("kwargs, field", [(dict(latency=-1.0), "latency"), (dict(latency=math.nan), "latency"),
                                           (dict(drop=1.5), "drop"), (dict(cut_from=5.0, cut_until=1.0), "cut_from")])
def test_a_bad_link_names_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        LinkConfig(**kwargs)


@pytest.fixture(scope="module")
def through_a_lossy_link(params):
    """Issue 7 must-show, on the cores without DDS: 1 s each way and 20 % of the messages lost (the graph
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
    """Issue 7 must-show, on the cores: nothing crosses from 3 s on, before the cloud's diversion (5.5 s);
    the cloud stops assessing stale estimates and the onboard failsafe lands the vehicle at mid_street
    (the graph through the relay, `--link-cut 3 inf`: the same, README's fault table)."""
    from uav_direct.loop import DirectConfig, fly_direct
    from uav_model.scenario import load_scenario

    sc = load_scenario("low_battery")
    s = fly_direct(sc, params, sc.seed, DirectConfig(link=LinkConfig(cut_from=3.0)))
    assert s["outcome"] == "emergency_landed" and s["landing_spot"] == "mid_street" and not s["collided"]
    assert not any(r["accepted"] for r in s["replans"]) and s["final_soc"] < 0.05
    assert s["risk_assessments"] < 10  # stale estimates are not assessed
