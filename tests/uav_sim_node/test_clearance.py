"""The vehicle's wait on the pad for the cloud's check before take-off (uav_sim_node.flight.Flight.await_clearance)."""
from __future__ import annotations

import pytest

from uav_model.events import EventKind, FlightResult
from uav_model.scenario import load_scenario
from uav_sim_node.flight import Flight

pytestmark = pytest.mark.fast


def flown(flight: Flight, until: float) -> list:
    events = []
    while flight.time < until - 1e-9 and not flight.done:
        events += flight.step()
    return events


@pytest.fixture
def waiting(params) -> Flight:
    flight = Flight(load_scenario("nominal"), params, 1)
    flight.await_clearance(10.0)
    return flight


def test_it_stays_on_the_pad_until_cleared_and_takes_off_at_once(waiting, params):
    assert not any(e.kind == EventKind.TAKEOFF for e in flown(waiting, params.trajectory.arming_delay + 3.0))
    assert waiting.state.position[0, 2] < 0.05
    waiting.clear()
    assert waiting.plan_start == pytest.approx(waiting.time) and not waiting.awaiting_clearance
    assert any(e.kind == EventKind.TAKEOFF for e in flown(waiting, waiting.time + 3.0))


def test_held_it_is_not_flown_and_says_why(waiting):
    flown(waiting, 1.0)
    event = waiting.hold("f_mfail 0.338 over the risk budget 0.01")
    assert event.kind == EventKind.HELD_ON_PAD and "0.338" in event.detail
    assert waiting.done and waiting.ended().outcome == FlightResult.NOT_FLOWN and waiting.ended().route_progress < 0.05
    assert waiting.hold("again") is None  # answered once


def test_without_an_answer_it_flies_as_alone_after_the_timeout(waiting, params):
    flown(waiting, params.trajectory.arming_delay + 10.0 + 0.01)
    assert not waiting.awaiting_clearance and waiting.plan_start == pytest.approx(params.trajectory.arming_delay + 10.0)
    waiting.clear()  # too late: nothing changes
    assert waiting.plan_start == pytest.approx(params.trajectory.arming_delay + 10.0)
