"""Authenticated plans, and everything else the vehicle's side and the cloud decide on, bound to one vehicle
and one flight (the Fast DDS wheel has no security plugins).

The scheme follows MAVLink 2 message signing: a secret key per vehicle shared with its ground side,
made out of band (``scripts/setup.sh``), and a truncation-free HMAC-SHA256 over every field of the
message. Where MAVLink binds a signature to a link id and a 48-bit timestamp that never repeats, this
binds it to the vehicle's id and to a **flight nonce**: 16 random bytes that the vehicle draws as it
starts and announces on its own plan, ``mission/active_plan``, which it signs with the same key.

- The vehicle flies a plan only if its signature matches under the vehicle's key (not forged, not
  altered, not from another key), it names this vehicle, it carries this flight's nonce (a plan
  captured in an earlier flight is refused, though sim time restarts at 0 every flight), it was issued
  within ``max_age`` of sim time, and its id is newer than the active plan's (a plan replayed within the
  flight is refused, uav_sim_node.flight.Flight.validate). The oversized are refused before any hashing.
- The cloud takes the nonce only from an active plan whose signature matches.
- Everything else that a flight or a decision turns on is sealed the same way (uav_interfaces.seals).
- Not protected against: someone who holds the key file (it is the trust anchor, like MAVLink's secret
  key); reading the traffic (nothing is encrypted); denial of service (a flood costs the vehicle one
  HMAC per plan and is counted; an active plan replayed from an earlier flight can make the cloud sign
  with that flight's nonce, and its plans are then refused, not flown).

Keys are 32 random bytes, written as 64 hex characters, one file per vehicle
(``~/.config/uav_risk/keys/<vehicle>.key``, or under the folder UAV_KEY_DIR names), readable by their
owner only (mode 0600). A missing, unreadable, shared, malformed or weak key stops with
:class:`PlanKeyError` naming the file.
"""
from __future__ import annotations

import argparse
import hashlib
import hmac
import os
import secrets
import stat
import struct
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

KEY_BYTES = 32
NONCE_BYTES = 16
MIN_DISTINCT_KEY_BYTES = 16   # a random 32-byte key has ~30 distinct bytes; 64 zeros have one
KEY_DIR_ENV = "UAV_KEY_DIR"
DEFAULT_KEY_DIR = Path.home() / ".config" / "uav_risk" / "keys"


class PlanKeyError(ValueError):
    """A vehicle key that cannot be used; the message names the file and why."""


def key_path(vehicle: str) -> Path:
    """Where the key of ``vehicle`` (e.g. ``uav1``) lives."""
    return Path(os.environ.get(KEY_DIR_ENV) or DEFAULT_KEY_DIR) / f"{vehicle}.key"


def load_key(vehicle: str, path: str | Path | None = None) -> bytes:
    """The key of ``vehicle`` (from ``path``, else :func:`key_path`), after checking its file and format."""
    path = Path(path) if path else key_path(vehicle)
    try:
        info = path.stat()
        text = path.read_text(encoding="ascii").strip()
    except FileNotFoundError:
        raise PlanKeyError(f"plan key {path}: no such file; scripts/setup.sh makes it") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise PlanKeyError(f"plan key {path}: unreadable ({getattr(exc, 'strerror', None) or exc})") from None
    if not stat.S_ISREG(info.st_mode):
        raise PlanKeyError(f"plan key {path}: not a regular file")
    if info.st_mode & 0o077:
        raise PlanKeyError(f"plan key {path}: mode {stat.S_IMODE(info.st_mode):04o} lets others read it; "
                           f"expected 0600 (chmod 600 {path})")
    try:
        key = bytes.fromhex(text)
    except ValueError:
        key = b""
    if len(key) != KEY_BYTES:
        raise PlanKeyError(f"plan key {path}: expected {2 * KEY_BYTES} hex characters, got {len(text)} characters")
    if len(set(key)) < MIN_DISTINCT_KEY_BYTES:
        raise PlanKeyError(f"plan key {path}: weak ({len(set(key))} distinct bytes in {KEY_BYTES}); "
                           "make a random one with scripts/setup.sh")
    return key


def make_key(vehicle: str, path: str | Path | None = None) -> Path:
    """Write a new random key for ``vehicle``, mode 0600, unless one exists; returns its path."""
    path = Path(path) if path else key_path(vehicle)
    path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:
        return path
    with os.fdopen(fd, "w") as f:
        f.write(secrets.token_hex(KEY_BYTES) + "\n")
    return path


def new_nonce() -> bytes:
    """A flight nonce: drawn by the vehicle as it starts, never again."""
    return secrets.token_bytes(NONCE_BYTES)


_NUMBERS = {"boolean": "?", "octet": "u1", "char": "u1", "uint8": "u1", "int8": "i1", "int16": "<i2",
            "uint16": "<u2", "int32": "<i4", "uint32": "<u4", "int64": "<i8", "uint64": "<u8", "float": "<f4",
            "double": "<f8"}  # rosidl field type -> its little-endian numpy dtype


def _text(value: str) -> bytes:
    raw = value.encode()
    return struct.pack("<I", len(raw)) + raw


def _encoder(field_type: str):
    """How to encode one field of ``field_type`` (a rosidl type string: ``double``, ``string<=8``,
    ``sequence<uint8>``, ``double[36]``, ``std_msgs/Header``, ...) into bytes of a fixed layout."""
    sequence = field_type.startswith("sequence<")
    inner = field_type[len("sequence<"):-1].split(",")[0] if sequence else field_type.split("[")[0]
    counted = sequence or "[" in field_type  # every array carries its length: no two layouts share bytes
    one: Callable[[Any], bytes]
    if inner.startswith(("string", "wstring")):
        one = _text
    elif inner in _NUMBERS:
        dtype = np.dtype(_NUMBERS[inner])

        def numbers(value) -> bytes:  # rclpy gives bytes (an octet, a byte array), or numbers
            return bytes(value) if isinstance(value, bytes | bytearray) else np.asarray(value, dtype).tobytes()
        if counted:
            return lambda value: struct.pack("<I", len(value)) + numbers(value)
        return numbers
    else:
        one = canonical
    if counted:
        return lambda value: struct.pack("<I", len(value)) + b"".join(one(v) for v in value)
    return one


_LAYOUTS: dict[type, tuple] = {}  # by message class: (field name, its encoder), the signature left out


def _layout(cls: type) -> tuple:
    if cls not in _LAYOUTS:
        fields = getattr(cls, "get_fields_and_field_types")().items()  # every rclpy message class has it
        _LAYOUTS[cls] = tuple((name, _encoder(t)) for name, t in fields if name != "signature")
    return _LAYOUTS[cls]


def canonical(msg) -> bytes:
    """The signed content of any ROS message: every field but ``signature``, in declaration order and a fixed
    little-endian encoding (strings and arrays with their lengths; numbers as their wire type, so a value
    reads back the same on the far side). Not the CDR bytes rclpy serializes: their alignment padding is
    left uninitialised, and differs from one serialization of the same message to the next."""
    return b"".join(encode(getattr(msg, name)) for name, encode in _layout(type(msg)))


def _mac(msg, key: bytes) -> bytes:
    return hmac.new(key, canonical(msg), hashlib.sha256).digest()


def sign(msg, key: bytes):
    """``msg`` with its signature set (in place, and returned)."""
    msg.signature = list(_mac(msg, key))
    return msg


def verify(msg, key: bytes) -> bool:
    return hmac.compare_digest(bytes(msg.signature), _mac(msg, key))


def announced_by(msg, key: bytes, vehicle_id: str) -> bool:
    """Whether the active plan ``msg`` was announced by the vehicle ``vehicle_id``: its signature matches and
    it names that vehicle (the cloud takes the flight nonce only from such an announcement)."""
    return verify(msg, key) and msg.vehicle_id == vehicle_id


@dataclass(frozen=True)
class Rejection:
    reason: str   # one of REASONS: what the plan failed first
    detail: str   # the field and the value


# The reasons a plan is refused, in the order they are checked (the last two by the vehicle's Flight).
REASONS = ("oversized", "signature", "vehicle", "nonce", "stale", "plan_id", "content")


def authenticate(msg, key: bytes, vehicle_id: str, nonce: bytes, max_waypoints: int) -> Rejection | None:
    """Why the vehicle ``vehicle_id`` in the flight of ``nonce`` must refuse ``msg`` as not its own, or None."""
    if len(msg.waypoints) > max_waypoints:
        return Rejection("oversized", f"waypoints: {len(msg.waypoints)} > {max_waypoints}, not authenticated")
    if not verify(msg, key):
        return Rejection("signature", "signature does not match (unsigned, forged, altered or another key)")
    if msg.vehicle_id != vehicle_id:
        return Rejection("vehicle", f"vehicle_id {msg.vehicle_id!r} is not this vehicle ({vehicle_id!r})")
    if bytes(msg.flight_nonce) != nonce:
        return Rejection("nonce", f"flight_nonce {bytes(msg.flight_nonce).hex()[:12] or 'empty'}... is not this "
                                  f"flight's ({nonce.hex()[:12]}...): a plan from another flight")
    return None


def stale(msg, now: float, max_age: float, ahead: float) -> Rejection | None:
    """Why ``msg`` is not fresh at sim time ``now`` (issued more than ``max_age`` ago or ``ahead`` in the
    future), or None."""
    issued = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
    if not now - max_age <= issued <= now + ahead:
        return Rejection("stale", f"header.stamp {issued:.2f} s is not within {max_age:g} s of now ({now:.2f} s)")
    return None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Make (if missing) and check the plan key of each vehicle.")
    parser.add_argument("vehicles", nargs="+", help="vehicle ids, e.g. uav1")
    args = parser.parse_args(argv)
    for vehicle in args.vehicles:
        path = make_key(vehicle)
        try:
            load_key(vehicle, path)
        except PlanKeyError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        print(f"ok: plan key of {vehicle} at {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
