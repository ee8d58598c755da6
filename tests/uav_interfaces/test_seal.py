"""What the vehicle's side reports is sealed to its key and flight (uav_interfaces/plan_auth.py): the signed
content of a message is the same on both sides of the wire, and any change to a field is found."""
from __future__ import annotations

import pytest

pytestmark = pytest.mark.fast

KEY, OTHER_KEY = bytes(range(1, 33)), bytes(range(2, 34))
NONCE = bytes(range(16))


def outcome():
    from uav_msgs.msg import MissionOutcome

    msg = MissionOutcome(outcome="emergency_landed", collided=False, min_obstacle_distance=9.16, final_soc=0.103,
                         sim_time=68.0, landing_spot="west_plaza", route_progress=0.25, vehicles=["uav2"],
                         vehicle_separation=[3.5])
    msg.header.frame_id = "map"
    return msg


def test_the_signed_content_survives_the_wire():
    """The CDR bytes rclpy serializes leave their alignment padding uninitialised (an odd-length string before
    a double): the seal covers the fields, not those bytes."""
    from rclpy.serialization import deserialize_message, serialize_message
    from uav_msgs.msg import MissionOutcome

    from uav_interfaces.plan_auth import canonical, seal, unsealed

    sent = seal(outcome(), KEY, "uav1", NONCE)
    received = deserialize_message(serialize_message(sent), MissionOutcome)
    assert canonical(received) == canonical(sent)
    assert unsealed(received, KEY, "uav1", NONCE) == ""


@pytest.mark.parametrize("field, value", [("outcome", "completed"), ("collided", True), ("final_soc", 0.9),
                                          ("landing_spot", "west_plaz"), ("vehicles", []),
                                          ("vehicle_separation", [3.5, 0.0]), ("min_obstacle_distance", 42.0)])
def test_a_changed_field_breaks_the_seal(field, value):
    from uav_interfaces.plan_auth import seal, unsealed

    msg = seal(outcome(), KEY, "uav1", NONCE)
    setattr(msg, field, value)
    assert unsealed(msg, KEY, "uav1", NONCE) == "signature"


def test_a_nested_field_is_covered_too():
    from uav_interfaces.plan_auth import seal, unsealed

    msg = seal(outcome(), KEY, "uav1", NONCE)
    msg.header.stamp.sec = 20
    assert unsealed(msg, KEY, "uav1", NONCE) == "signature"


def test_unsealed_names_why():
    from uav_msgs.msg import MissionOutcome

    from uav_interfaces.plan_auth import seal, unsealed

    assert unsealed(MissionOutcome(), KEY, "uav1", NONCE) == "signature"  # unsigned
    assert unsealed(seal(outcome(), OTHER_KEY, "uav1", NONCE), KEY, "uav1", NONCE) == "signature"
    assert unsealed(seal(outcome(), KEY, "uav2", NONCE), KEY, "uav1", NONCE) == "vehicle"
    assert unsealed(seal(outcome(), KEY, "uav1", bytes(16)), KEY, "uav1", NONCE) == "nonce"  # another flight
    assert unsealed(seal(outcome(), KEY, "uav1", b""), KEY, "uav1", b"") == "nonce"  # no flight known yet
