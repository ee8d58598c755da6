#!/usr/bin/env python3
"""Benchmark what a seal costs (uav_interfaces/seals.py): sealing and checking one message of each sealed
kind, against rclpy's own serialization of the same message in the same run (a part of the per-message floor
that ``scripts/bench_transport.py`` measures end to end), and per flight of a recorded run: how many sealed
messages its bag holds, times their cost, against the run's wall time.

Prints a markdown table, and with ``--csv`` writes it (the performance page's table).
"""
from __future__ import annotations

import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import csv
import json
import sys
import time
from pathlib import Path

from uav_interfaces.contract import (ESTIMATE_BATTERY, ESTIMATE_HEALTH, ESTIMATE_SEALED_ODOMETRY, NAMESPACE, STATUS,
                                     SYNC_ACK, SYNC_TICK, qualified)
from uav_setup.cli import OneLineParser

KEY, NONCE = bytes(range(1, 33)), bytes(range(16))


def messages() -> dict[str, object]:
    """One message of each sealed kind, as the graph fills it."""
    from uav_msgs.msg import BatteryEstimate, HealthEstimate, MissionStatus, SealedOdometry, SyncAck, SyncTick

    odometry = SealedOdometry(child_frame_id="base_link")
    odometry.header.frame_id = "map"
    odometry.pose.covariance = [0.1] * 36
    odometry.twist.covariance = [0.1] * 36
    return {ESTIMATE_SEALED_ODOMETRY.name: odometry,
            ESTIMATE_BATTERY.name: BatteryEstimate(soc=0.9, voltage=24.0),
            ESTIMATE_HEALTH.name: HealthEstimate(motor_resistance=[0.1] * 8, motor_resistance_std=[0.01] * 8,
                                              motor_friction=[1e-4] * 8, motor_friction_std=[1e-5] * 8,
                                              motor_fault=[False] * 8),
            STATUS.name: MissionStatus(event=1, detail="waypoint 2 reached"),
            SYNC_TICK.name: SyncTick(), SYNC_ACK.name: SyncAck(node="/uav1/estimator")}


def per_message(fn, repeat: int) -> float:
    """Seconds per call of ``fn``, the best of five rounds of ``repeat``."""
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(repeat):
            fn()
        best = min(best, (time.perf_counter() - t0) / repeat)
    return best


def main() -> int:
    parser = OneLineParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=2000, help="calls per round (default 2000)")
    parser.add_argument("--run", type=Path, help="a run's folder (bag/, summary.json): the cost per flight")
    parser.add_argument("--csv", type=Path, help="write the table here")
    args = parser.parse_args()
    if args.run and not (args.run / "summary.json").is_file():
        parser.error(f"--run {args.run}: no summary.json there (a run's folder, as run_mission.py --out writes it)")
    from rclpy.serialization import serialize_message

    from uav_interfaces.seals import Sealer, SealCheck

    sealer, check = Sealer(KEY, "uav1", NONCE), SealCheck(KEY, "uav1", lambda text: None, NONCE)
    rows, cost = [], {}
    for topic, msg in messages().items():
        serialize = per_message(lambda m=msg: serialize_message(m), args.repeat)
        seal = per_message(lambda t=topic, m=msg: sealer(t, m), args.repeat)
        sealed = sealer(topic, msg)
        verify = per_message(lambda t=topic, m=sealed: check.admits(t, m, "bench"), args.repeat)
        cost[topic] = seal + verify
        rows.append([topic, f"{serialize * 1e6:.1f}", f"{seal * 1e6:.1f}", f"{verify * 1e6:.1f}",
                     f"{(seal + verify) / serialize:.1f}"])
    header = ["`scripts/bench_seal.py`: message", "rclpy serialize [us]", "seal [us]", "check [us]", "seal + check / serialize"]
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    print("\n".join("| " + " | ".join(row) + " |" for row in rows))
    if args.csv:
        with args.csv.open("w", newline="") as f:
            csv.writer(f).writerows([header, *rows])
    if args.run:
        from uav_bags.bag import read_raw

        summary = json.loads((args.run / "summary.json").read_text())
        topics = {qualified(NAMESPACE, t): t for t in cost if t != SYNC_ACK.name}
        counts = {t: len(raw) for t, raw in read_raw(args.run / "bag", list(topics)).items()}
        acks = counts[qualified(NAMESPACE, SYNC_TICK.name)]  # not recorded: the estimator's, one per tick (the others' are rarer)
        seconds = sum(n * cost[topics[t]] for t, n in counts.items()) + acks * cost[SYNC_ACK.name]
        print(f"\nper flight of {args.run}: {sum(counts.values()) + acks} sealed messages, "
              f"{seconds:.2f} s of sealing and checking, {seconds / summary['wall_time_s']:.1%} of its "
              f"{summary['wall_time_s']:.1f} s of wall time")
    return 0


if __name__ == "__main__":
    sys.exit(main())
