"""A stranger on the domain, with no key, cannot fly the vehicle into a wall, switch the cloud off or write the
result (uav_interfaces/seals.py, docs/design.md "Threat model").

low_battery is flown in-process twice on the same seed: undisturbed (conftest.py), and with a rogue node of
its own context that makes every attack an outside tester made, each of which changed the flight before
everything it touches was sealed:

- odometry: copies of the vehicle's estimates, 12 m north and 123 us later, from 15 s (the vehicle flew into
  a building);
- status: an unsigned "landed" at 2 s (the cloud stopped assessing), and the vehicle's own first status again;
- outcome: "completed" at 20 s, unsigned and under another key (the runner stopped there and wrote it);
- risk: 500 assessments (the summary took them all);
- diagnostics: a report of the vehicle's plans in its name (the summary's plan counts were replaced);
- clock: a /clock tick at 1e6 s at 3 s (the cloud stopped assessing, the bag ended at 1e6 s);
- ack: lock-step acknowledgements in the cloud's name, far ahead (the clock stopped waiting for the cloud);
- battery: estimates at a state of charge of 0.05, and a genuine one again (the cloud sent a landing at 95 %).

The attacked flight's summary equals the undisturbed one's key for key, but for what counts the intruder,
and every fake is counted by topic and reason.
"""
from __future__ import annotations

import copy

import pytest

from .rogue import RogueNode

pytestmark = [pytest.mark.ros, pytest.mark.mission]

# what differs between two runs of the same flight (wall times), or counts the intruder's messages
NOT_COMPARED = {"refused", "wall_time_s", "work_s", "recorded_messages", "taken_messages"}
RISKS = 500


class Rogue(RogueNode):
    """Every attack on /uav1's topics, one after the other in flight order."""

    def attack(self, node) -> None:  # noqa: PLR0915  (one attack after the other, in flight order)
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
        from rosgraph_msgs.msg import Clock
        from uav_msgs.msg import (BatteryEstimate, HealthEstimate, MissionOutcome, MissionStatus, RiskAssessment,
                                  SealedOdometry, SyncAck)

        from uav_interfaces.contract import TOPICS
        from uav_interfaces.ros import qos, seconds, stamp, topic_qos
        from uav_interfaces.seals import seal

        def pub(kind, name: str):
            return node.create_publisher(kind, name, topic_qos(TOPICS[name]))

        status, outcome = pub(MissionStatus, "mission/status"), pub(MissionOutcome, "truth/outcome")
        odometry, battery = pub(SealedOdometry, "estimate/sealed_odometry"), pub(BatteryEstimate, "estimate/battery")
        health = pub(HealthEstimate, "estimate/health")
        risk, diag = pub(RiskAssessment, "risk"), pub(DiagnosticArray, "/diagnostics")
        clock = node.create_publisher(Clock, "/clock", 10)
        ack = node.create_publisher(SyncAck, "sync/ack", qos("reliable"))
        seen = {"now": 0.0, "status": None, "odometry": None, "battery": None, "health": None}
        node.create_subscription(Clock, "/clock", lambda m: seen.update(now=max(seen["now"], seconds(m.clock))
                                                                        if seconds(m.clock) < 1e5 else seen["now"]), 10)

        def keep(name: str, kind, topic: str) -> None:
            node.create_subscription(kind, topic, lambda m: m.vehicle_id == "uav1" and seen.update({name: m}),
                                     topic_qos(TOPICS[topic], 1000))
        keep("status", MissionStatus, "mission/status")
        keep("odometry", SealedOdometry, "estimate/sealed_odometry")
        keep("battery", BatteryEstimate, "estimate/battery")
        keep("health", HealthEstimate, "estimate/health")

        spin = self.spin

        def fake_outcome() -> MissionOutcome:
            return MissionOutcome(outcome="completed", collided=False, min_obstacle_distance=42.0, final_soc=0.9,
                                  sim_time=seen["now"], route_progress=1.0, vehicle_id="uav1")

        spin(lambda: seen["now"] > 2.0 and all(seen[k] is not None for k in ("status", "battery", "health")))
        landed = MissionStatus(event=MissionStatus.LANDED, plan_id=0, detail="rogue", sequence=10**6,
                               vehicle_id="uav1")
        landed.header.stamp = stamp(seen["now"])
        status.publish(landed)
        status.publish(seen["status"])  # the vehicle's own, sealed, again
        self.sent["status"] += 2
        low = copy.deepcopy(seen["battery"])
        low.soc, low.onboard_soc, low.sequence = 0.05, 0.05, low.sequence + 10**6  # altered: the seal breaks
        battery.publish(low)
        battery.publish(seen["battery"])  # a genuine one again: not newer
        self.sent["battery"] += 2
        sick = copy.deepcopy(seen["health"])  # every motor failing, for a vehicle that reconfigures on the report
        sick.motor_fault, sick.motor_resistance = [True] * 8, [5.0] * 8
        sick.sequence += 10**6
        health.publish(sick)
        self.sent["health"] += 1
        spin(lambda: seen["now"] > 3.0)
        clock.publish(Clock(clock=stamp(1e6)))
        self.sent["clock"] += 1
        for _ in range(20):
            ack.publish(SyncAck(node="/uav1/cloud_planner", stamp=stamp(1e6), clock=stamp(1e6), sequence=10**6,
                                vehicle_id="uav1"))
        self.sent["ack"] += 20
        for i in range(RISKS):
            risk.publish(RiskAssessment(plan_id=0, f_mfail=0.99, fc_max=0.99, decision=1, vehicle_id="uav1",
                                        sequence=10**6 + i))
        self.sent["risk"] += RISKS
        report = DiagnosticStatus(name="/uav1/uav_sim: plans", hardware_id="uav1", values=[
            KeyValue(key=k, value="999") for k in ("received", "flown", "queued", "unreported")])
        diag.publish(DiagnosticArray(status=[report]))
        self.sent["diagnostics"] += 1
        spin(lambda: seen["now"] > 15.0)
        while seen["now"] < 40.0 and not self.stop.is_set():  # 12 m north, 123 us later
            fake = copy.deepcopy(seen["odometry"])
            fake.header.stamp = stamp(seconds(fake.header.stamp) + 123e-6)
            fake.pose.pose.position.y += 12.0
            fake.sequence += 1
            odometry.publish(fake)
            self.sent["odometry"] += 1
            spin(lambda now=seen["now"]: seen["now"] > now + 0.1)
        outcome.publish(fake_outcome())
        outcome.publish(seal(fake_outcome(), bytes(range(32)), "uav1", bytes(seen["status"].flight_nonce)))
        self.sent["outcome"] += 2
        spin(lambda: False)


@pytest.fixture(scope="module")
def flights(_low_battery_flight, tmp_path_factory, new_domain_id):
    """(summary undisturbed, summary under attack, what the rogue sent, out under attack)."""
    from uav_graph.run_config import MissionConfig
    from uav_graph.runner import run_mission

    _, a = _low_battery_flight
    domain = new_domain_id()
    rogue = Rogue(domain)
    rogue.start()
    out = tmp_path_factory.mktemp("trust") / "b"
    try:
        b = run_mission(MissionConfig("low_battery", out, in_process=True, domain_id=domain))
    finally:
        rogue.stop.set()
        rogue.join(timeout=30)
    assert rogue.error is None, rogue.error
    return copy.deepcopy(a), b, rogue.sent, out


def sim_report(out) -> dict:
    """The vehicle's last report on /diagnostics of what it received and refused."""
    from uav_bags.bag import read_messages

    diagnostics = read_messages(out / "bag", ["/diagnostics"])["/diagnostics"]
    return [{kv.key: kv.value for kv in s.values} for m in diagnostics for s in m.status
            if s.name == "/uav1/uav_sim: plans" and s.values[-1].key == "seal"][-1]


def test_the_rogue_made_every_attack(flights):
    *_, sent, _ = flights
    assert sent == {"status": 2, "battery": 2, "health": 1, "clock": 1, "ack": 20, "risk": RISKS, "diagnostics": 1,
                    "outcome": 2, "odometry": sent["odometry"]} and sent["odometry"] > 100


def comparable(summary: dict) -> dict:
    """The summary but for the wall times and what counts the intruder's messages."""
    out = {k: v for k, v in summary.items() if k not in NOT_COMPARED}
    for key in ("replans", "replan_decisions"):
        out[key] = [entry | {"compute_s": None, "over_budget": None} for entry in out[key]]
    return out


def test_the_flight_under_attack_is_the_undisturbed_flight(flights):
    a, b, *_ = flights
    assert comparable(b) == comparable(a)
    assert a["refused"] == {}
    assert b["outcome"] == "emergency_landed" and b["sim_time_s"] > 40.0  # not the fake's 20 s "completed"


def test_fake_odometry_is_refused_and_counted(flights):
    _, b, sent, out = flights
    assert b["refused"]["estimate/sealed_odometry"] == {"signature": sent["odometry"]}
    assert sim_report(out)["refused/estimate/sealed_odometry/signature"] == str(sent["odometry"])


def test_fake_status_is_refused_and_counted(flights):
    _, b, *_ = flights
    assert b["refused"]["mission/status"] == {"signature": 1, "sequence": 1}


def test_fake_outcomes_are_refused_and_counted(flights):
    _, b, *_ = flights
    assert b["refused"]["truth/outcome"] == {"signature": 2}


def test_fake_assessments_are_refused_and_counted(flights):
    a, b, *_ = flights
    assert b["refused"]["risk"] == {"signature": RISKS}
    assert b["risk_assessments"] == a["risk_assessments"]


def test_a_fake_report_of_the_plans_is_refused_and_counted(flights):
    a, b, *_ = flights
    assert b["refused"]["/diagnostics"] == {"signature": 1} and b["plans"] == a["plans"]


def test_a_fake_clock_tick_moves_no_clock_and_is_counted(flights):
    """The peers step on the sealed tick, and the bag's time is its time: the fake is recorded as it came, at
    the flight's time, and counted."""
    from rosbags.highlevel import AnyReader

    _, b, _, out = flights
    assert b["refused"]["/clock"] == {"unsealed": 1}
    with AnyReader([out / "bag"]) as reader:
        assert reader.end_time < 1000e9  # the bag ends with the flight, not at 1e6 s


def test_fake_acks_are_refused_and_counted(flights):
    *_, out = flights
    assert sim_report(out)["refused/sync/ack/signature"] == "20"


def test_fake_battery_estimates_are_refused_and_counted(flights):
    _, b, *_ = flights
    assert b["refused"]["estimate/battery"] == {"signature": 1}  # the genuine one again changes nothing


def test_a_fake_fault_report_is_refused_and_counted_by_the_vehicle_and_the_cloud(flights):
    _, b, _, out = flights
    assert b["refused"]["estimate/health"] == {"signature": 1}
    assert sim_report(out)["refused/estimate/health/signature"] == "1"
