"""Authenticated plans (the Fast DDS wheel has no security plugins, so the application signs its plans).

The cloud signs every uav_msgs/MissionPlan with HMAC-SHA256 over a canonical little-endian encoding of
every field but ``signature`` (header stamp and frame, id, reason, planner, start time, each waypoint's
position and arrival time, cruise speed, landing flag, issuer; strings length-prefixed); the vehicle
recomputes it and flies only plans whose signature matches, that
are fresh (issued at most ``max_age`` seconds of sim time ago) and newer than the active one. The shared
key is created by ``scripts/setup.sh`` outside the repository (``~/.config/uav_risk/plan_key``, or the
file named by UAV_PLAN_KEY_FILE).
"""
from __future__ import annotations

import hashlib
import hmac
import os
import struct
from pathlib import Path

from uav_msgs.msg import MissionPlan

DEFAULT_KEY_FILE = Path.home() / ".config" / "uav_risk" / "plan_key"


def key_file() -> Path:
    return Path(os.environ.get("UAV_PLAN_KEY_FILE", DEFAULT_KEY_FILE))


def load_key(path: str | Path | None = None) -> bytes:
    """The plan key; a missing or empty key file stops with a message saying how to make one."""
    path = Path(path) if path else key_file()
    try:
        key = path.read_text().strip()
    except OSError as exc:
        raise RuntimeError(f"plan key {path}: {exc.strerror}; scripts/setup.sh creates it") from exc
    if len(key) < 32:
        raise RuntimeError(f"plan key {path}: expected at least 32 hex characters, got {len(key)}")
    return key.encode()


def _text(value: str) -> bytes:
    raw = value.encode()
    return struct.pack("<I", len(raw)) + raw


def canonical(msg: MissionPlan) -> bytes:
    """The signed content of a plan: every field but the signature, in a fixed encoding."""
    h, s = msg.header, msg.start_time
    out = [struct.pack("<iI", h.stamp.sec, h.stamp.nanosec), _text(h.frame_id),
           struct.pack("<QB", msg.plan_id, msg.reason), _text(msg.planner), struct.pack("<iI", s.sec, s.nanosec),
           struct.pack("<I", len(msg.waypoints))]
    out += [struct.pack("<4d", w.position.x, w.position.y, w.position.z, w.arrival_time) for w in msg.waypoints]
    out += [struct.pack("<d?", msg.cruise_speed, msg.ends_with_landing), _text(msg.issuer)]
    return b"".join(out)


def _mac(msg: MissionPlan, key: bytes) -> bytes:
    return hmac.new(key, canonical(msg), hashlib.sha256).digest()


def sign(msg: MissionPlan, key: bytes) -> MissionPlan:
    """``msg`` with its signature set (in place, and returned)."""
    msg.signature = list(_mac(msg, key))
    return msg


def verify(msg: MissionPlan, key: bytes) -> bool:
    return hmac.compare_digest(bytes(msg.signature), _mac(msg, key))
