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

    from uav_interfaces.plan_auth import canonical
    from uav_interfaces.seals import seal, unsealed

    sent = seal(outcome(), KEY, "uav1", NONCE)
    received = deserialize_message(serialize_message(sent), MissionOutcome)
    assert canonical(received) == canonical(sent)
    assert unsealed(received, KEY, "uav1", NONCE) == ""


@pytest.mark.parametrize("field, value", [("outcome", "completed"), ("collided", True), ("final_soc", 0.9),
                                          ("landing_spot", "west_plaz"), ("vehicles", []),
                                          ("vehicle_separation", [3.5, 0.0]), ("min_obstacle_distance", 42.0)])
def test_a_changed_field_breaks_the_seal(field, value):
    from uav_interfaces.seals import seal, unsealed

    msg = seal(outcome(), KEY, "uav1", NONCE)
    setattr(msg, field, value)
    assert unsealed(msg, KEY, "uav1", NONCE) == "signature"


def test_a_nested_field_is_covered_too():
    from uav_interfaces.seals import seal, unsealed

    msg = seal(outcome(), KEY, "uav1", NONCE)
    msg.header.stamp.sec = 20
    assert unsealed(msg, KEY, "uav1", NONCE) == "signature"


def test_unsealed_names_why():
    from uav_msgs.msg import MissionOutcome

    from uav_interfaces.seals import seal, unsealed

    assert unsealed(MissionOutcome(), KEY, "uav1", NONCE) == "signature"  # unsigned
    assert unsealed(seal(outcome(), OTHER_KEY, "uav1", NONCE), KEY, "uav1", NONCE) == "signature"
    assert unsealed(seal(outcome(), KEY, "uav2", NONCE), KEY, "uav1", NONCE) == "vehicle"
    assert unsealed(seal(outcome(), KEY, "uav1", bytes(16)), KEY, "uav1", NONCE) == "nonce"  # another flight
    assert unsealed(seal(outcome(), KEY, "uav1", b""), KEY, "uav1", b"") == "nonce"  # no flight known yet


def status(event: int = 0):
    from uav_msgs.msg import MissionStatus

    return MissionStatus(event=event, detail="armed")


def test_a_check_takes_each_numbered_message_once_and_counts_the_rest():
    from uav_interfaces.seals import Sealer, SealCheck

    warnings, taken = [], []
    sealer = Sealer(KEY, "uav1", NONCE)
    check = SealCheck(KEY, "uav1", warnings.append, NONCE)
    take = check.taking("mission/status", taken.append)
    first, second = sealer("mission/status", status()), sealer("mission/status", status(1))
    assert (first.sequence, second.sequence) == (1, 2)
    for msg in (first, second, first, status(), seal_as(status(), OTHER_KEY)):  # a replay, unsigned, foreign
        take(msg)
    assert taken == [first, second]
    assert check.counts() == {"refused/mission/status/sequence": 1, "refused/mission/status/signature": 2}
    assert len(warnings) == 2  # the first of each kind


def seal_as(msg, key: bytes):
    from uav_interfaces.seals import seal

    return seal(msg, key, "uav1", NONCE)


def test_what_comes_before_the_nonce_waits_for_it():
    from uav_interfaces.seals import Sealer, SealCheck

    taken = []
    check = SealCheck(KEY, "uav1", print)
    take = check.taking("mission/status", taken.append)
    early = Sealer(KEY, "uav1", NONCE)("mission/status", status())
    take(early)
    take(Sealer(KEY, "uav1", bytes(16))("mission/status", status()))  # of another flight
    assert taken == [] and check.refused == {}
    check.know(NONCE)
    assert taken == [early] and check.counts() == {"refused/mission/status/nonce": 1}


def test_a_diagnostic_status_is_sealed_in_its_values():
    """diagnostic_msgs has no field for a seal: the status carries it as its last two values."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

    from uav_interfaces.seals import Sealer, SealCheck

    def report(received: int):
        return DiagnosticArray(status=[DiagnosticStatus(name="/uav1/uav_sim: plans", hardware_id="uav1",
                                                        values=[KeyValue(key="received", value=str(received))])])

    sealer, check = Sealer(KEY, "uav1", NONCE), SealCheck(KEY, "uav1", print, NONCE)
    first, second = (sealer.diagnostics(report(n)).status[0] for n in (1, 2))
    assert [kv.key for kv in first.values] == ["received", "sequence", "seal"]
    altered = sealer.diagnostics(report(3)).status[0]
    altered.values[0].value = "0"
    fake = report(0).status[0]
    assert [check.admits_status(s) for s in (first, second, first, altered, fake)] == [True, True, False, False, False]
    assert check.counts() == {"refused//diagnostics/sequence": 1, "refused//diagnostics/signature": 2}


def test_a_restarted_senders_estimates_are_taken_though_numbered_from_1_again():
    """Only the simulator's reports are held to their order: a restarted estimator numbers from 1 again."""
    from uav_msgs.msg import BatteryEstimate

    from uav_interfaces.seals import Sealer, SealCheck

    check = SealCheck(KEY, "uav1", print, NONCE)
    before = [Sealer(KEY, "uav1", NONCE)("estimate/battery", BatteryEstimate(soc=s)) for s in (0.9, 0.8)]
    after = Sealer(KEY, "uav1", NONCE)("estimate/battery", BatteryEstimate(soc=0.7))
    assert after.sequence == 1
    assert [check.admits("estimate/battery", m) for m in (*before, after)] == [True, True, True]
