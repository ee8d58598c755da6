"""The main command's progress line: sim time, speed against real time, ETA, the last risk, the last event.

Drawn in place on a terminal (stderr), a few times a second; off the terminal (a pipe, a file, CI) it
prints nothing. The ETA comes from the cloud's last assessment, whose samples' median end
(``RiskAssessment.end_time``) is the predicted end of the flight; before the first one, it is unknown.
"""
from __future__ import annotations

import sys
import time
from typing import TextIO

from rclpy.node import Node
from uav_msgs.msg import MissionStatus, RiskAssessment

from uav_interfaces.contract import NAMESPACE, RISK, STATUS
from uav_interfaces.ros import STATUS_NAMES, seconds, subscription, topic_qos

REDRAW_PERIOD = 0.25  # [s] of wall time


def progress_line(sim_time: float, wall: float, end_time: float | None, f_mfail: float | None,
                  event: str) -> str:
    """The text of the line (no terminal control)."""
    speed = sim_time / wall if wall > 0 else 0.0
    if end_time is not None and speed > 0 and end_time > sim_time:
        eta = f"ETA {(end_time - sim_time) / speed:4.0f} s"
    else:
        eta = "ETA    ?"
    risk = f"f_mfail {f_mfail:.3f}" if f_mfail is not None else "f_mfail   -  "
    return f"t = {sim_time:6.1f} s  {speed:4.1f}x real time  {eta}  {risk}  {event}".rstrip()


class ProgressNode(Node):
    """Listens to ``risk`` and ``mission/status`` and draws the line on ``stream`` (the runner makes one only
    when stderr is a terminal; off a terminal, nothing is drawn either)."""

    def __init__(self, namespace: str = NAMESPACE, stream: TextIO | None = None, **kwargs):
        super().__init__("progress", namespace=namespace, **kwargs)
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty()
        self.wall0 = time.monotonic()
        self.end_time: float | None = None
        self.f_mfail: float | None = None
        self.event = ""
        self._drawn = 0.0
        subscription(self, RiskAssessment, RISK.name, self._on_risk, topic_qos(RISK, 100))
        subscription(self, MissionStatus, STATUS.name, self._on_status, topic_qos(STATUS))

    def _on_risk(self, msg: RiskAssessment) -> None:
        self.f_mfail = msg.f_mfail
        self.end_time = msg.end_time if msg.end_time > 0 else None

    def _on_status(self, msg: MissionStatus) -> None:
        name = STATUS_NAMES.get(msg.event, str(msg.event))
        self.event = f"{name} at {seconds(msg.header.stamp):.1f} s"

    def update(self, sim_time: float) -> None:
        """Redraw, at most every REDRAW_PERIOD of wall time."""
        now = time.monotonic()
        if not self.enabled or now - self._drawn < REDRAW_PERIOD:
            return
        self._drawn = now
        self.stream.write("\r\x1b[2K" + progress_line(sim_time, now - self.wall0, self.end_time, self.f_mfail,
                                                      self.event))
        self.stream.flush()

    def finish(self) -> None:
        """End the line, so that what follows starts on a line of its own."""
        if self.enabled and self._drawn:
            self.stream.write("\n")
            self.stream.flush()
