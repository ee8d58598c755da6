"""A stranger on the domain, with no key, cannot end the mission for the cloud or write its result.

low_battery is flown in-process twice on the same seed: undisturbed (conftest.py), and with a rogue node that
sends a fake mission/status "landed" at 2 s (unsigned: before, the cloud stopped assessing), replays the
vehicle's own first status (sealed, but not newer), and sends fake truth/outcome "completed" at 20 s, one
unsigned and one under another key (before, the runner stopped there and wrote it). Every fake is refused
and counted, and the flight's summary is the undisturbed one's.
"""
from __future__ import annotations

import copy
import threading
from collections import Counter

import pytest

pytestmark = [pytest.mark.ros, pytest.mark.mission]

SAME = ("outcome", "collided", "min_obstacle_distance_m", "final_soc", "route_progress", "sim_time_s", "landing_spot",
        "first_assessment", "risk_assessments", "max_risk", "predicted_ends")  # of the summary, key for key


class Rogue(threading.Thread):
    """A node of its own (own context) on /uav1's status and outcome topics."""

    def __init__(self, domain_id: int):
        super().__init__(daemon=True)
        self.domain_id = domain_id
        self.sent: Counter[str] = Counter()
        self.stop = threading.Event()
        self.error: BaseException | None = None

    def run(self) -> None:
        try:
            self._attack()
        except BaseException as exc:  # noqa: BLE001  (reported by the test)
            self.error = exc

    def _attack(self) -> None:
        import rclpy
        from rosgraph_msgs.msg import Clock
        from uav_msgs.msg import MissionOutcome, MissionStatus

        from uav_interfaces.contract import TOPICS
        from uav_interfaces.executor import StaticSingleThreadedExecutor
        from uav_interfaces.plan_auth import seal
        from uav_interfaces.ros import seconds, stamp, topic_qos

        context = rclpy.Context()
        rclpy.init(context=context, domain_id=self.domain_id)
        node = rclpy.create_node("rogue", namespace="/uav1", context=context)
        executor = StaticSingleThreadedExecutor(context=context)
        executor.add_node(node)
        status = node.create_publisher(MissionStatus, "mission/status", topic_qos(TOPICS["mission/status"]))
        outcome = node.create_publisher(MissionOutcome, "truth/outcome", topic_qos(TOPICS["truth/outcome"]))
        seen = {"now": 0.0, "first": None}
        node.create_subscription(Clock, "/clock", lambda m: seen.update(now=seconds(m.clock)), 10)
        node.create_subscription(MissionStatus, "mission/status",
                                 lambda m: seen["first"] or m.vehicle_id != "uav1" or seen.update(first=m),
                                 topic_qos(TOPICS["mission/status"]))

        def spin(until) -> None:
            while not until() and not self.stop.is_set():
                executor.spin_once(timeout_sec=0.01)

        def fake_outcome() -> MissionOutcome:
            return MissionOutcome(outcome="completed", collided=False, min_obstacle_distance=42.0, final_soc=0.9,
                                  sim_time=seen["now"], route_progress=1.0, vehicle_id="uav1")

        try:
            spin(lambda: seen["now"] > 2.0 and seen["first"] is not None)
            landed = MissionStatus(event=MissionStatus.LANDED, plan_id=0, detail="rogue", sequence=10**6,
                                   vehicle_id="uav1")
            landed.header.stamp = stamp(seen["now"])
            status.publish(landed)
            self.sent["status signature"] += 1
            status.publish(seen["first"])  # the vehicle's own, sealed, again
            self.sent["status sequence"] += 1
            spin(lambda: seen["now"] > 20.0)
            outcome.publish(fake_outcome())
            outcome.publish(seal(fake_outcome(), bytes(range(32)), "uav1", bytes(seen["first"].flight_nonce)))
            self.sent["outcome signature"] += 2
            spin(lambda: False)
        finally:
            node.destroy_node()
            rclpy.try_shutdown(context=context)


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


def test_fake_status_and_outcome_change_nothing_and_are_counted(flights):
    a, b, sent, _ = flights
    assert sent == {"status signature": 1, "status sequence": 1, "outcome signature": 2}
    assert {k: b[k] for k in SAME} == {k: a[k] for k in SAME}
    assert [r | {"compute_s": None} for r in b["replans"]] == [r | {"compute_s": None} for r in a["replans"]]
    assert b["refused_outcomes"] == {"signature": 2} and a["refused_outcomes"] == {}
    assert b["outcome"] == "emergency_landed" and b["sim_time_s"] > 40.0  # not the fake's 20 s "completed"


def test_the_cloud_counts_the_status_it_refused_by_reason(flights):
    from uav_bags.bag import read_messages

    *_, out = flights
    diagnostics = read_messages(out / "bag", ["/diagnostics"])["/diagnostics"]
    cloud = [{kv.key: kv.value for kv in s.values} for m in diagnostics for s in m.status if "cloud_planner" in s.name]
    assert cloud and cloud[-1].get("status_refused_signature") == "1" and cloud[-1].get("status_refused_sequence") == "1"
