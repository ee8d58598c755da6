#!/usr/bin/env python3
"""Estimator figures from a run's bag alone: the paper's Fig. 5 (position estimate with its 3-sigma band
against truth) and Fig. 13 (terminal voltage and SoC estimate against measurement and truth).

    scripts/plot_estimator.py OUT          # reads OUT/bag, writes OUT/fig5_position.png, OUT/fig13_battery.png
"""
from __future__ import annotations

import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import sys
from pathlib import Path

import numpy as np


import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from uav_direct.flown import Trace

from uav_studies.evaluation import navigation_metrics, trace_from_bag
from uav_setup.cli import OneLineParser


def position_figure(trace: Trace, path: Path) -> None:
    t = np.asarray(trace.nav_t)
    x, truth = np.asarray(trace.nav_x), np.asarray(trace.truth_x)
    sd = np.sqrt(np.asarray(trace.nav_P)[:, [0, 1, 2], [0, 1, 2]])
    m = navigation_metrics(trace)
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for k, (ax, name) in enumerate(zip(axes, "xyz")):
        ax.fill_between(t, x[:, k] - 3 * sd[:, k], x[:, k] + 3 * sd[:, k], color="tab:blue", alpha=0.25,
                        label="estimate +- 3 sigma")
        ax.plot(t, x[:, k], color="tab:blue", lw=1, label="SPKF estimate")
        ax.plot(t, truth[:, k], color="k", lw=1, ls="--", label="truth")
        ax.set_ylabel(f"{name} [m]")
    axes[0].legend(loc="best", fontsize=8)
    axes[0].set_title(f"Position estimate (Fig. 5): RMS error {m.position_rms:.2f} m, "
                      f"NEES in 95 % band {m.nees_in_band:.0%}")
    axes[-1].set_xlabel("sim time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def battery_figure(trace: Trace, path: Path) -> None:
    t = np.asarray(trace.battery_t)
    soc, sd = np.asarray(trace.soc), np.sqrt(np.asarray(trace.soc_var))
    fig, (ax_v, ax_s) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    ax_v.plot(t, trace.voltage_true, color="0.6", lw=0.8, label="measured")
    ax_v.plot(t, trace.voltage_est, color="tab:red", lw=1, label="SPKF estimate")
    ax_v.set_ylabel("terminal voltage [V]")
    ax_v.legend(loc="best", fontsize=8)
    ax_v.set_title("Battery estimate (Fig. 13)")
    ax_s.fill_between(t, soc - 3 * sd, soc + 3 * sd, color="tab:red", alpha=0.25, label="estimate +- 3 sigma")
    ax_s.plot(t, soc, color="tab:red", lw=1, label="SPKF estimate")
    ax_s.plot(t, trace.soc_true, color="k", lw=1, ls="--", label="truth")
    ax_s.set_ylabel("SoC [1]")
    ax_s.set_xlabel("sim time [s]")
    ax_s.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> int:
    parser = OneLineParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="run folder holding bag/")
    args = parser.parse_args()
    bag = args.run / "bag"
    if not bag.exists():
        parser.error(f"{bag} does not exist")
    trace = trace_from_bag(bag)
    if not trace.nav_t:
        print(f"error: {bag} holds no estimate/odometry matched with truth", file=sys.stderr)
        return 2
    position_figure(trace, args.run / "fig5_position.png")
    battery_figure(trace, args.run / "fig13_battery.png")
    print(f"wrote {args.run / 'fig5_position.png'} and {args.run / 'fig13_battery.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
