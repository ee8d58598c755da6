"""A rogue node on the vehicle's domain throws over a thousand hostile plans at one mission.

low_battery is flown in-process twice on the same seed: first undisturbed (flight A, whose genuine plan 1
from 5.5 s the rogue keeps), then with the rogue (flight B). The rogue learns flight B's nonce from the
vehicle's active plan, as anyone on the domain can, and sends: unsigned plans; plans under another key; flight A's
genuine plan (the cross-flight replay); flight B's genuine plan again once it has seen it (replay within
the flight); that plan altered under its genuine signature; plans validly signed with the vehicle's key
(an insider) but absurd (NaN, 1e9 m, no waypoint, 100 000 waypoints) or stamped 30 s ahead; and a 1 kHz flood of
unsigned and foreign-key plans across the cloud's own replan. None flies, each is counted by reason,
the cloud's replan (the same as in flight A) flies, and the flight ends as the undisturbed one does
(tests/integration/test_closed_loop.py, the README's experiments): at west_plaza above the 10 % floor.
"""
from __future__ import annotations

import copy
import time

import numpy as np
import pytest

from .rogue import RogueNode


pytestmark = [pytest.mark.ros, pytest.mark.mission]

FLOOD = 1000


class Rogue(RogueNode):
    """Attacks the plan topic of /uav1 as the flight goes."""

    def __init__(self, domain_id: int, earlier_plan):
        super().__init__(domain_id)
        self.earlier_plan = earlier_plan

    def attack(self, node) -> None:
        from rclpy.qos import HistoryPolicy
        from rosgraph_msgs.msg import Clock
        from uav_msgs.msg import MissionPlan

        from uav_interfaces.contract import TOPICS
        from uav_interfaces.plan_auth import load_key, sign
        from uav_interfaces.plan_codec import plan_to_msg
        from uav_interfaces.ros import seconds, topic_qos
        from uav_model.plan import REASON_COLLISION_RISK, Plan

        qos = topic_qos(TOPICS["plan"], 5000)
        qos.history = HistoryPolicy.KEEP_LAST
        pub = node.create_publisher(MissionPlan, "plan", qos)
        seen = {"active": None, "genuine": None, "now": 0.0}
        node.create_subscription(MissionPlan, "mission/active_plan", lambda m: seen.update(active=m),
                                 topic_qos(TOPICS["mission/active_plan"]))

        def on_plan(m) -> None:  # the cloud's own plan of this flight (the rogue hears its own plans too)
            if m.issuer != "rogue" and seen["active"] is not None and m.flight_nonce == seen["active"].flight_nonce:
                seen.update(genuine=m)
        node.create_subscription(MissionPlan, "plan", on_plan, topic_qos(TOPICS["plan"], 100))
        node.create_subscription(Clock, "/clock", lambda m: seen.update(now=seconds(m.clock)), 10)
        key, other_key = load_key("uav1"), bytes(range(32))
        serial = iter(range(10**6, 10**7))
        spin = self.spin

        def plan(waypoints, nonce) -> MissionPlan:
            msg = plan_to_msg(Plan(next(serial), REASON_COLLISION_RISK, "rogue", np.asarray(waypoints, float), 1.0, True,
                                   issuer="rogue"), seen["now"])
            msg.vehicle_id, msg.flight_nonce = "uav1", list(nonce)
            return msg

        def send(msg, reason: str) -> None:
            pub.publish(msg)
            self.sent[reason] += 1

        spin(lambda: seen["active"] is not None and seen["now"] > 1.0)
        nonce, route = bytes(seen["active"].flight_nonce), [[w.position.x, w.position.y, w.position.z]
                                                             for w in seen["active"].waypoints]
        send(self.earlier_plan, "nonce")                                       # flight A's genuine plan
        send(plan(route, nonce), "signature")                                  # unsigned
        send(sign(plan(route, nonce), other_key), "signature")                 # another key
        send(sign(plan(route, b"\0" * 16), key), "nonce")                      # the right key, no flight's nonce
        nan = np.array(route)
        nan[1, 0] = np.nan
        send(sign(plan(nan, nonce), key), "content")                           # absurd, validly signed
        send(sign(plan(np.array(route) + [1e9, 0, 0], nonce), key), "content")
        empty = plan(route, nonce)
        empty.waypoints = []
        send(sign(empty, key), "content")
        send(sign(plan(np.tile(route[0], (100_000, 1)), nonce), key), "oversized")
        ahead = plan(route, nonce)
        ahead.header.stamp.sec += 30  # stamped 30 s ahead of the vehicle's clock
        send(sign(ahead, key), "stale")
        spin(lambda: seen["now"] > 4.0)  # the flood, at 1 kHz, across the cloud's replan (about 5 s)
        start = time.monotonic()
        for i in range(FLOOD):
            msg = plan(route, nonce)
            send(msg if i % 2 else sign(msg, other_key), "signature")
            while time.monotonic() < start + (i + 1) * 1e-3:
                self.executor.spin_once(timeout_sec=0.0)
        spin(lambda: seen["genuine"] is not None)
        genuine = seen["genuine"]
        for _ in range(3):                                                     # replayed within the flight
            send(genuine, "plan_id")
        altered = MissionPlan(**{f: getattr(genuine, f) for f in genuine.get_fields_and_field_types()})
        altered.cruise_speed = 3.0                                             # under the genuine signature
        send(altered, "signature")
        spin(lambda: False)


@pytest.fixture(scope="module")
def flights(_low_battery_flight, tmp_path_factory, new_domain_id):
    """Flight A undisturbed (conftest.py), flight B under attack: (summary A, summary B, what the rogue
    sent, out B)."""
    from uav_bags.bag import read_raw
    from uav_graph.run_config import MissionConfig
    from uav_graph.runner import run_mission

    root = tmp_path_factory.mktemp("rogue")
    # the whole mission: the cloud predicts the flight to its end, the time limit included, so a flight
    # cut short by an earlier time limit would be assessed, and replanned, differently
    flown, a = _low_battery_flight
    a = copy.deepcopy(a)
    assert a["outcome"] == "emergency_landed"
    from rclpy.serialization import deserialize_message
    from uav_msgs.msg import MissionPlan

    earlier = [deserialize_message(raw, MissionPlan) for raw in read_raw(flown / "bag", ["/uav1/plan"])["/uav1/plan"]]
    assert len(earlier) == 1
    domain = new_domain_id()
    rogue = Rogue(domain, earlier[0])
    rogue.start()
    try:
        b = run_mission(MissionConfig("low_battery", root / "b", in_process=True, domain_id=domain))
    finally:
        rogue.stop.set()
        rogue.join(timeout=30)
    assert rogue.error is None, rogue.error
    return a, b, rogue.sent, root / "b"


def test_over_a_thousand_hostile_plans_none_flies_each_is_counted_and_the_mission_is_unchanged(flights):
    a, b, sent, _ = flights
    plans = b["plans"]
    assert sum(sent.values()) >= FLOOD + 10
    assert plans["received"] == sum(sent.values()) + 1 and plans["queued"] == 0
    assert plans["flown"] == 1 and plans["received"] == plans["flown"] + plans["rejected_total"]
    assert plans["rejected"] == dict(sent)
    assert plans["unreported"] > 0  # the flood was counted, not reported one by one
    # replans: the plans the vehicle authenticated; the insider's were, and were refused on their content
    cloud = [r | {"compute_s": None} for r in b["replans"] if r["issuer"] != "rogue"]
    assert cloud == [r | {"compute_s": None} for r in a["replans"]] and cloud[0]["accepted"]
    insider = [r for r in b["replans"] if r["issuer"] == "rogue"]
    assert len(insider) == sent["content"] + sent["stale"] and not any(r["accepted"] for r in insider)
    assert b["outcome"] == "emergency_landed" and b["landing_spot"] == "west_plaza" and not b["collided"]
    assert b["final_soc"] > 0.1 and b["min_obstacle_distance_m"] > 5.0


def test_the_genuine_plan_of_an_earlier_flight_is_rejected_naming_the_nonce(flights):
    from uav_bags.bag import read_messages

    *_, out = flights
    status = read_messages(out / "bag", ["/uav1/mission/status"])["/uav1/mission/status"]
    first = next(m for m in status if m.plan_id == 1)  # flight A's plan 1 arrives before flight B's own
    assert first.event == 3 and "flight_nonce" in first.detail and "another flight" in first.detail, first.detail
