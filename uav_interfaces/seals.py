"""Sealed reports: what the vehicle's side and the cloud decide on, bound to one vehicle and one flight.

A plan is signed (uav_interfaces.plan_auth); everything else that a flight or a decision turns on is
*sealed* the same way, with the vehicle's key, its id and the flight nonce: the estimates the vehicle
flies on and the cloud assesses, the vehicle's status and outcome, the cloud's assessments, the clock's
ticks and the lock-step acknowledgements. Each carries a ``sequence`` per topic and sender. The simulator's
own reports (:data:`ORDERED`) are taken only newer than the last: it lives as long as the flight, so its
numbering never restarts, and a replayed "landed" would end the cloud's work. A node that is restarted
mid-flight (the estimator, the cloud, a relay) numbers from 1 again, so its messages are not held to their
order; replayed, they change nothing: an estimate is kept by its stamp, an acknowledgement only ever moves
the clock forward, a tick already heard is heard again. Without the key, a participant on the domain can
read these messages, not forge or alter them, nor replay them into another flight (docs/design.md,
"Threat model").

:class:`Sealer` is the sending side, :class:`SealCheck` the receiving side: it drops what fails, counts it
by topic and reason, and holds what comes before it knows the flight's nonce until it does.
"""
from __future__ import annotations

import hashlib
import hmac
import struct
from collections.abc import Callable

from diagnostic_msgs.msg import KeyValue

from uav_interfaces.contract import DIAGNOSTICS, OUTCOME, STATUS
from uav_interfaces.plan_auth import canonical, sign, verify

ORDERED = (STATUS.name, OUTCOME.name, DIAGNOSTICS.name)  # the simulator's reports, taken only in order
EARLY = 1000  # messages a SealCheck holds until it knows the flight's nonce; the rest are counted as "nonce"


def seal(msg, key: bytes, vehicle_id: str, nonce: bytes):
    """``msg`` (a message with ``vehicle_id``, ``flight_nonce`` and ``signature`` fields) bound to this vehicle
    and flight and signed (in place, and returned)."""
    msg.vehicle_id, msg.flight_nonce = vehicle_id, list(nonce)
    return sign(msg, key)


def unsealed(msg, key: bytes, vehicle_id: str, nonce: bytes) -> str:
    """Why ``msg`` is not sealed (:func:`seal`) for this vehicle in this flight: ``signature``, ``vehicle``
    or ``nonce``; "" when it is."""
    if not verify(msg, key):
        return "signature"
    if msg.vehicle_id != vehicle_id:
        return "vehicle"
    return "" if bytes(msg.flight_nonce) == nonce and nonce else "nonce"


def _status_mac(status, values: list, key: bytes, vehicle_id: str, nonce: bytes) -> bytes:
    raw = vehicle_id.encode()
    content = canonical(type(status)(level=status.level, name=status.name, message=status.message,
                                     hardware_id=status.hardware_id, values=values))
    return hmac.new(key, struct.pack("<I", len(raw)) + raw + nonce + content, hashlib.sha256).digest()


def seal_status(status, key: bytes, vehicle_id: str, nonce: bytes, sequence: int):
    """A diagnostic_msgs/DiagnosticStatus sealed in its own values, as a standard message has no field for it:
    a ``sequence`` and, last, a ``seal``, the hex HMAC over the status, the vehicle id and the flight nonce."""
    status.values.append(KeyValue(key="sequence", value=str(sequence)))
    mac = _status_mac(status, list(status.values), key, vehicle_id, nonce)
    status.values.append(KeyValue(key="seal", value=mac.hex()))
    return status


def status_unsealed(status, key: bytes, vehicle_id: str, nonce: bytes) -> str:
    """Why the DiagnosticStatus ``status`` is not sealed (:func:`seal_status`) for this vehicle in this flight:
    ``signature`` (unsealed, altered, another key, vehicle or flight: its text says not which) or ""."""
    values = list(status.values)
    if len(values) < 2 or values[-1].key != "seal" or values[-2].key != "sequence":
        return "signature"
    genuine = _status_mac(status, values[:-1], key, vehicle_id, nonce).hex()
    return "" if nonce and hmac.compare_digest(values[-1].value, genuine) else "signature"


class Sealer:
    """Seals what one node sends for one vehicle, numbering each topic's messages from 1 (once ``nonce``,
    the flight's, is known: before, nothing it seals would be taken)."""

    def __init__(self, key: bytes, vehicle_id: str, nonce: bytes = b""):
        self.key, self.vehicle_id, self.nonce = key, vehicle_id, nonce
        self._sequence: dict[str, int] = {}

    def __call__(self, topic: str, msg):
        """``msg``, about to be sent on ``topic``, numbered (if it has a ``sequence``) and sealed."""
        if hasattr(msg, "sequence"):
            msg.sequence = self._sequence[topic] = self._sequence.get(topic, 0) + 1
        return seal(msg, self.key, self.vehicle_id, self.nonce)

    def diagnostics(self, array):
        """A diagnostic_msgs/DiagnosticArray with each status sealed (:func:`seal_status`), numbered by name."""
        for status in array.status:
            name = f"{DIAGNOSTICS.name}:{status.name}"
            self._sequence[name] = self._sequence.get(name, 0) + 1
            seal_status(status, self.key, self.vehicle_id, self.nonce, self._sequence[name])
        return array


class SealCheck:
    """What one node takes from one vehicle's side: a message sealed with the vehicle's key, for it, in this
    flight, and (if numbered) newer on its topic than the last one taken. The rest is dropped, counted in
    ``refused`` by topic and reason, and ``warn`` is told of the first of each kind and every hundredth."""

    def __init__(self, key: bytes, vehicle_id: str, warn: Callable[[str], None], nonce: bytes = b""):
        self.key, self.vehicle_id, self.warn, self.nonce = key, vehicle_id, warn, nonce
        self.refused: dict[str, dict[str, int]] = {}  # topic -> reason -> count
        self._last: dict[str, int] = {}
        self._early: list[tuple[str, object, Callable]] = []

    def know(self, nonce: bytes) -> None:
        """The flight's nonce (from the vehicle's signed active plan): what waited for it is checked now."""
        if nonce == self.nonce:
            return
        self.nonce, early, self._early = nonce, self._early, []
        for topic, msg, callback in early:
            self._take(topic, msg, callback)

    def vouches(self, msg) -> bool:
        """Whether ``msg`` is sealed by the vehicle's side at all, in whichever flight (its nonce is then that
        flight's, as an active plan's is: a peer behind a slow link learns the flight from the clock's tick)."""
        return verify(msg, self.key) and msg.vehicle_id == self.vehicle_id

    def taking(self, topic: str, callback: Callable) -> Callable:
        """A subscription callback for ``topic`` that hands ``callback`` only what passes."""
        return lambda msg: self._take(topic, msg, callback)

    def admits(self, topic: str, msg, sender: str = "") -> bool:
        """Whether ``msg`` on ``topic`` passes (and, if numbered, is now the last taken from its ``sender``, where
        several send on the topic); counts it if not."""
        reason = unsealed(msg, self.key, self.vehicle_id, self.nonce)
        return self._admitted(topic, f"{topic}:{sender}", reason, None if reason else getattr(msg, "sequence", None))

    def _admitted(self, topic: str, numbered: str, reason: str, sequence: int | None) -> bool:
        if sequence is not None and topic in ORDERED:
            if sequence <= self._last.get(numbered, 0):
                reason = "sequence"
            else:
                self._last[numbered] = sequence
        if reason:
            counts = self.refused.setdefault(topic, {})
            counts[reason] = counts.get(reason, 0) + 1
            if counts[reason] % 100 == 1:
                self.warn(f"{topic} ignored ({reason}): not sealed by this vehicle's side in this flight, or a "
                          f"replay ({counts[reason]} so far)")
        return not reason

    def admits_status(self, status) -> bool:
        """Whether the DiagnosticStatus ``status`` passes (:func:`seal_status`), numbered newer than the last of
        its name; counts it under /diagnostics if not."""
        reason = status_unsealed(status, self.key, self.vehicle_id, self.nonce)
        return self._admitted(DIAGNOSTICS.name, f"{DIAGNOSTICS.name}:{status.name}", reason,
                              None if reason else int(status.values[-2].value))

    def counts(self) -> dict[str, int]:
        """The refusals as flat counters, ``refused/<topic>/<reason>``, for /diagnostics and the summary."""
        return {f"refused/{topic}/{reason}": n for topic, reasons in sorted(self.refused.items())
                for reason, n in sorted(reasons.items())}

    def _take(self, topic: str, msg, callback: Callable) -> None:
        if not self.nonce and len(self._early) < EARLY:
            self._early.append((topic, msg, callback))
        elif self.admits(topic, msg):
            callback(msg)
