#!/usr/bin/env python3
"""Benchmark the README's main command: one mission, in each mode, with its wall time split by work.

Each graph mode runs ``scripts/run_mission.py`` as a user does (a fresh process tree, lock-step,
deterministic); the direct loop (uav_direct.loop, the campaign's) runs here. The split comes from the
run's ``summary.json`` (``work_s``: each process's CPU time and the work its nodes timed,
uav_interfaces/work.py):

- step: the simulator's vehicle, rules and sensors; estimate: the onboard filters; assess: the cloud's
  decision loop (its replans included); record: writing the bag;
- barrier: wall time the simulator waited for its lock-step peers (spinning meanwhile);
- ROS/DDS: every process's CPU time outside the timed work: executors, (de)serialisation, transport;
- taken: the messages DDS delivered to the processes' subscriptions (``taken_messages``: one message
  delivered to two subscribers counts twice), and the ROS/DDS time per message taken.

``--cold`` first empties the compiled-kernel cache and runs set-up's warm-up, as a fresh
``scripts/setup.sh`` does, then flies the first mode twice: the first flight after set-up and a later one.
Prints a markdown table; the README quotes it.
"""
from __future__ import annotations

import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from uav_setup import env
from uav_setup.cli import OneLineParser

ROOT = Path(__file__).resolve().parents[1]
MODES = {"processes": [], "in-process": ["--in-process"], "two-host": ["--two-host"]}
TIMED = ("step", "estimate", "assess", "record")


def run_graph(scenario: str, mode: str, out: Path) -> dict:
    """Fly ``scenario`` with the main command in ``mode``; its summary, with the command's own wall time."""
    cmd = [sys.executable, str(ROOT / "scripts" / "run_mission.py"), "--scenario", scenario, "--out", str(out),
           "--no-plots", *MODES[mode]]
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        raise SystemExit(f"{mode}: exit {done.returncode}: {done.stderr.strip().splitlines()[-1:]}")
    return json.loads((out / "summary.json").read_text()) | {"command_s": wall}


def run_direct(scenario: str) -> dict:
    from uav_direct.loop import fly_direct
    from uav_model.airframe import load_params
    from uav_model.scenario import load_scenario

    s = load_scenario(scenario)
    t0 = time.perf_counter()
    summary = fly_direct(s, load_params(), s.seed)
    return summary | {"command_s": time.perf_counter() - t0}


def row(mode: str, s: dict) -> str:
    work = s.get("work_s", {})
    total = {k: sum(w.get(k, 0.0) for w in work.values()) for k in (*TIMED, "cpu", "barrier")}
    overhead = total["cpu"] - sum(total[k] for k in TIMED) if total["cpu"] else 0.0
    cells = [f"{total[k]:.1f}" for k in (*TIMED, "barrier")]
    taken = sum(s.get("taken_messages", {}).values())
    per_message = f"{overhead / taken * 1e6:.0f}" if taken else "-"
    return (f"| {mode} | {s['command_s']:.1f} | {s['sim_time_s']:.1f} | {s['sim_time_s'] / s['command_s']:.2f} | "
            + " | ".join(cells) + f" | {overhead:.1f} | {total['cpu']:.1f} | {taken / 1e3:.1f} | {per_message} | "
            f"{s['outcome']} |")


def main() -> int:
    parser = OneLineParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="nominal")
    parser.add_argument("--modes", nargs="+", default=[*MODES, "direct"], choices=[*MODES, "direct"])
    parser.add_argument("--cold", action="store_true", help="empty the kernel cache and warm it as set-up does, then fly the first mode twice")
    args = parser.parse_args()
    from uav_graph import hosts

    modes = [m for m in args.modes if m != "two-host" or not hosts.available()]  # available(): why not
    warm = ""
    if args.cold:  # what a fresh set-up does: an empty cache, then scripts/setup.sh's warm-up
        shutil.rmtree(env.kernel_cache(), ignore_errors=True)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "uav_direct.warm"], check=True, capture_output=True)
        warm = f"; the set-up's kernel warm-up (uav_direct/warm.py) took {time.perf_counter() - t0:.1f} s"
        modes = [modes[0], *modes]
    print(f"`scripts/bench_mission.py --scenario {args.scenario}`{' --cold' * args.cold}: wall [s] of the whole "
          f"command (start-up included); work [s] summed over the processes{warm}\n")
    print("| mode | wall | sim time | x real time | step | estimate | assess | record | barrier | ROS/DDS | CPU | "
          "taken [k] | ROS/DDS per taken [us] | outcome |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for i, mode in enumerate(modes):
            s = run_direct(args.scenario) if mode == "direct" else run_graph(args.scenario, mode, Path(tmp) / str(i))
            label = f"{mode} ({'first' if i == 0 else 'second'})" if args.cold and i < 2 else mode
            print(row(label, s), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
