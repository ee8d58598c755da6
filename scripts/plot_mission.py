#!/usr/bin/env python3
"""Figures of one run from its bag alone (the map comes from the bag's ``mission/scenario``):

- ``map.png``: buildings, landing spots, the planned and replanned paths, the flown (true) and estimated
  paths, and where the fault, the replans, a collision and the landing happened (paper Fig. 6, 8, 10, 11, 14);
- ``risk.png``: f_mfail, F_c^max and F_rul^max of every assessment with tau_fail and tau_safe, and the
  per-step profiles of the first warning and of the first assessment of the new plan (Fig. 7, 9, 12);
- ``fig5_position.png``, ``fig13_battery.png``: the estimator against truth (Fig. 5, 13).

    scripts/plot_mission.py OUT        # reads OUT/bag, writes the PNGs into OUT
"""
from __future__ import annotations

import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import sys
from pathlib import Path

import numpy as np
import yaml


import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import Rectangle
from plot_estimator import battery_figure, position_figure

from uav_bags.bag import read_messages
from uav_studies.evaluation import trace_from_bag
from uav_interfaces.contract import (ACTIVE_PLAN, ESTIMATE_ODOMETRY, NAMESPACE, PLAN, RISK, SCENARIO, STATUS,
                                     TRUTH_ODOMETRY, qualified)
from uav_model.airframe import load_params
from uav_model.scenario import parse_scenario
from uav_model.trajectory import bspline_path
from uav_setup.cli import OneLineParser

# uav_msgs/MissionStatus events drawn on the map
FAULT, COLLIDED, LANDED, CRASHED = 8, 5, 4, 6


def _t(m) -> float:
    return m.header.stamp.sec + m.header.stamp.nanosec * 1e-9


def _xy_at(times: np.ndarray, xy: np.ndarray, t: float) -> np.ndarray:
    return xy[min(int(np.searchsorted(times, t)), len(xy) - 1)]


def map_figure(msgs: dict, path: Path) -> None:
    sc = parse_scenario(yaml.safe_load(msgs[SCENARIO][-1].data), "bag")
    truth = msgs[TRUTH_ODOMETRY]
    tt = np.array([_t(m) for m in truth])
    xy = np.array([[m.pose.pose.position.x, m.pose.pose.position.y] for m in truth])
    est = np.array([[m.pose.pose.position.x, m.pose.pose.position.y] for m in msgs[ESTIMATE_ODOMETRY]])
    fig, ax = plt.subplots(figsize=(8, 7))
    for (x0, x1, y0, y1), name, h in zip(sc.city.rectangles, sc.city.names, sc.city.heights):
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, color="0.75", zorder=1))
        ax.text((x0 + x1) / 2, (y0 + y1) / 2, f"{name}\n{h:g} m", ha="center", va="center", fontsize=8)
    for spot in sc.landing_spots:
        ax.plot(*spot.xy, "g^", ms=10, zorder=3)
        ax.annotate(spot.name, spot.xy, textcoords="offset points", xytext=(5, 5), fontsize=8, color="g")
    corner = load_params().trajectory.corner_radius
    for i, plan in enumerate(msgs[ACTIVE_PLAN]):
        w = np.array([[p.position.x, p.position.y, p.position.z] for p in plan.waypoints])
        curve = bspline_path(w, corner) if len(w) > 1 else w
        label = f"plan {plan.plan_id} ({plan.planner})"
        ax.plot(curve[:, 0], curve[:, 1], "--", lw=1.5, color="tab:blue" if i == 0 else "tab:orange", label=label,
                zorder=2)
        ax.plot(w[:, 0], w[:, 1], "o", ms=3, color="tab:blue" if i == 0 else "tab:orange", zorder=2)
        if i:
            ax.plot(*_xy_at(tt, xy, _t(plan)), "o", mfc="none", mec="tab:orange", ms=12, mew=2, zorder=4)
    if len(est):
        ax.plot(est[:, 0], est[:, 1], color="tab:cyan", lw=0.6, alpha=0.7, label="estimated", zorder=2)
    ax.plot(xy[:, 0], xy[:, 1], "k", lw=1.2, label="flown (truth)", zorder=3)
    marks = {FAULT: ("rx", "fault"), COLLIDED: ("r*", "collision"), LANDED: ("go", "landed"), CRASHED: ("rX", "crash")}
    for e in msgs[STATUS]:
        if e.event in marks:
            style, label = marks[e.event]
            ax.plot(*_xy_at(tt, xy, _t(e)), style, ms=12, mew=2, zorder=5, label=f"{label} at {_t(e):.1f} s")
    b = sc.city.bounds
    ax.set_xlim(b[0], b[1])
    ax.set_ylim(b[2], b[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x east [m]")
    ax.set_ylabel("y north [m]")
    ax.set_title(f"{sc.name}: {sc.description}", fontsize=9)
    ax.legend(loc="best", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def risk_figure(msgs: dict, path: Path, tau_fail: float, tau_safe: float) -> None:
    risk = msgs[RISK]
    if not risk:
        return
    t = np.array([_t(m) for m in risk])
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6.5))
    top.plot(t, [m.fc_max for m in risk], "o-", ms=3, label="F_c^max (eq 20)")
    top.plot(t, [m.frul_max for m in risk], "s-", ms=3, label="F_rul^max (eq 24)")
    for y, name, style in ((tau_fail, "tau_fail", "r--"), (tau_safe, "tau_safe", "g:")):
        top.axhline(y, color=style[0], ls=style[1:], lw=1)
        top.text(t[0], y + 0.01, name, color=style[0], fontsize=8)
    for e in msgs[STATUS]:
        if e.event == FAULT:
            top.axvline(_t(e), color="r", lw=0.8)
    for p in msgs[PLAN]:
        top.axvline(_t(p), color="tab:orange", lw=1.2)
        top.text(_t(p), 1.02, f"replan {p.plan_id} ({p.planner})", color="tab:orange", fontsize=8)
    top.set_ylim(-0.02, 1.08)
    top.set_xlabel("sim time of the assessment [s]")
    top.set_ylabel("probability")
    top.legend(loc="center right", fontsize=8)
    warning = next((m for m in risk if m.decision), None)
    after = next((m for m in risk if warning is not None and m.plan_id > warning.plan_id), None)
    for m, style, label in ((warning, "r", "first warning"), (after, "g", "new plan")):
        if m is not None:
            bottom.plot(m.profile_time, m.profile_fc, style, lw=1.2,
                        label=f"{label}, assessed at {_t(m):.1f} s: f (eq 19), max over buildings")
            if max(m.profile_frul, default=0) > 0:
                bottom.plot(m.profile_time, m.profile_frul, style + ":", lw=1.2, label=f"{label}: F_rul")
    bottom.axhline(tau_fail, color="r", ls="--", lw=1)
    bottom.axhline(tau_safe, color="g", ls=":", lw=1)
    bottom.set_xlabel("predicted sim time [s]")
    bottom.set_ylabel("probability")
    bottom.set_ylim(-0.02, 1.02)
    if warning is not None:
        bottom.legend(loc="best", fontsize=8)
    else:
        bottom.text(0.5, 0.5, "no assessment above tau_fail", ha="center", transform=bottom.transAxes)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_run(run: Path) -> list[Path]:
    """Every figure of the run at ``run`` (its bag/); returns the files written."""
    topics = [SCENARIO, TRUTH_ODOMETRY, ESTIMATE_ODOMETRY, ACTIVE_PLAN, STATUS, RISK, PLAN]
    raw = read_messages(run / "bag", [qualified(NAMESPACE, t.name) for t in topics])
    msgs = {t: raw[qualified(NAMESPACE, t.name)] for t in topics}
    if not msgs[SCENARIO] or not msgs[TRUTH_ODOMETRY]:
        raise ValueError(f"{run / 'bag'} holds no mission/scenario or truth/odometry")
    sc = parse_scenario(yaml.safe_load(msgs[SCENARIO][-1].data), "bag")
    written = [run / "map.png", run / "risk.png"]
    map_figure(msgs, written[0])
    risk_figure(msgs, written[1], sc.thresholds["tau_fail"], sc.thresholds["tau_safe"])
    trace = trace_from_bag(run / "bag")
    if trace.nav_t:
        position_figure(trace, run / "fig5_position.png")
        battery_figure(trace, run / "fig13_battery.png")
        written += [run / "fig5_position.png", run / "fig13_battery.png"]
    return [p for p in written if p.exists()]


def main() -> int:
    parser = OneLineParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="run folder holding bag/")
    args = parser.parse_args()
    if not (args.run / "bag").exists():
        parser.error(f"{args.run / 'bag'} does not exist")
    try:
        written = plot_run(args.run)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print("wrote " + ", ".join(str(p) for p in written))
    return 0


if __name__ == "__main__":
    sys.exit(main())
