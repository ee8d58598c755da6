"""The campaign: the direct loop reproduces the graph's closed-loop outcomes, a campaign writes
a row per flight that reruns it, resumes where it stopped, and reports intervals that are right."""
from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from cloud_planner_node.assessor import AssessorConfig
from cloud_planner_node.planner import PlannerConfig
from uav_studies import campaign
from uav_direct.loop import DirectConfig, fly_direct
from uav_model.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]


def test_wilson_interval_matches_its_closed_form():
    assert campaign.wilson(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    lo, hi = campaign.wilson(50, 100)
    assert lo == pytest.approx(0.4038, abs=1e-4) and hi == pytest.approx(0.5962, abs=1e-4)
    m, lo, hi = campaign.mean_interval(np.array([1.0, 2.0, 3.0, 4.0]))
    assert m == 2.5 and hi - m == pytest.approx(stats.t.ppf(0.975, 3) * np.std([1, 2, 3, 4], ddof=1) / 2)


def test_the_direct_loop_lands_the_low_battery_vehicle_early_and_without_the_cloud_late(params):
    """As the node graph does (tests/integration): PRM to west_plaza at 10 % charge (the paper's nearest
    spot), or, the vehicle alone, its onboard failsafe's return to mid_street with a few per cent left. The
    route policy flies the same: no waypoint beyond the climb is in reach above the floor."""
    sc = load_scenario("low_battery")
    on = fly_direct(sc, params, sc.seed, DirectConfig(assessor=AssessorConfig(samples=200),
                                                      planner=PlannerConfig(battery_policy="nearest")))
    off = fly_direct(sc, params, sc.seed, DirectConfig(cloud=False))
    assert on["outcome"] == "emergency_landed" and on["landing_spot"] == "west_plaza"
    (replan,) = on["replans"]
    assert replan["planner"] == "prm" and replan["accepted"] and replan["time"] < 10.0
    assert off["outcome"] == "emergency_landed" and off["landing_spot"] == "mid_street" and not off["replans"]
    assert off["final_soc"] < 0.05 < 0.1 < on["final_soc"] and off["sim_time_s"] > 2 * on["sim_time_s"]
    route = fly_direct(sc, params, sc.seed, DirectConfig(assessor=AssessorConfig(samples=200),
                                                         planner=PlannerConfig(battery_policy="route")))
    for key in ("outcome", "landing_spot", "final_soc", "route_progress", "min_obstacle_distance_m", "sim_time_s"):
        assert route[key] == on[key]


def test_a_campaign_writes_a_row_per_flight_and_resumes(tmp_path):
    rows = campaign.run(1, 7, tmp_path, workers=1, samples=30)
    assert sorted(r["framework"] for r in rows) == ["off", "on"]
    for r in rows:  # the row holds what reruns the flight alone
        assert load_scenario(r["scenario_file"]).name == "random_7" and int(r["mission_seed"]) == 7
        assert r["outcome"] in ("completed", "emergency_landed", "crashed", "timeout")
    # interrupted after the first flight: the second is flown again, the first is not
    table = tmp_path / "flights.csv"
    lines = table.read_text().splitlines()
    table.write_text("\n".join(lines[:2]) + "\n")
    again = campaign.run(1, 7, tmp_path, workers=1, samples=30)
    assert len(again) == 2 and {r["framework"] for r in again} == {"on", "off"}
    assert again[0] == next(csv.DictReader(lines[:2]))
    text = campaign.summarise(again)
    assert "collision or crash" in text and "(n = 1)" in text


@pytest.mark.fast
def test_battery_fault_missions_are_reported_apart():
    def row(seed, fw, battery, crashed=0, diverted=0, completed=1):
        return {"mission_seed": seed, "framework": fw, "battery_fault": int(battery), "crashed": crashed,
                "collided": crashed, "alarms": diverted, "diverted": diverted, "outcome": "completed",
                "completed": completed, "final_soc": 0.3}
    rows = [row(1, "on", True, diverted=1, completed=0), row(1, "off", True),       # a false alarm
            row(2, "on", True, diverted=1, completed=0), row(2, "off", True, crashed=1, completed=0),  # a save
            row(3, "on", False), row(3, "off", False)]
    lines = campaign.battery_fault_outcomes(rows)
    assert "with a battery fault: misses 0/2, saves 1/2, false alarms 1/2, needless losses 0/2" in lines[1]
    assert "without one: misses 0/1, saves 0/1, false alarms 0/1" in lines[2]
    assert campaign.battery_fault_outcomes([{**r, "battery_fault": 0} for r in rows]) == []


def test_paired_losses_count_the_discordant_missions_and_test_them_exactly():
    rows = [{"mission_seed": s, "framework": fw, "crashed": int(c)}
            for s, (on, off) in enumerate([(0, 1)] * 6 + [(1, 0)] + [(1, 1)] * 3 + [(0, 0)] * 10)
            for fw, c in (("on", on), ("off", off))]
    only_on, only_off, p = campaign.paired_losses(rows)
    assert (only_on, only_off) == (1, 6)
    assert p == pytest.approx(2 * sum(stats.binom.pmf(k, 7, 0.5) for k in range(2)))  # two-sided, 1 of 7


def test_a_tau_sweep_flies_only_the_on_flights_again_and_tabulates_each_tau(tmp_path):
    """scripts/tau_sweep.py on a one-mission campaign: the off-flight is the base's, the on-flight is flown
    at the new tau_fail, and the table has the base's row and the new one."""
    base = tmp_path / "base"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "campaign.py"), "--missions", "1", "--seed", "7",
                           "--samples", "30", "--out", str(base)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    sweep = subprocess.run([sys.executable, str(ROOT / "scripts" / "tau_sweep.py"), "--base", str(base), "--taus",
                            "0.5", "--out", str(tmp_path / "sweep")], capture_output=True, text=True, timeout=600)
    assert sweep.returncode == 0, sweep.stderr[-2000:]
    rows = campaign.read_rows(tmp_path / "sweep" / "tau_0.5" / "flights.csv")
    off = [r for r in campaign.read_rows(base / "flights.csv") if r["framework"] == "off"]
    assert sorted(r["framework"] for r in rows) == ["off", "on"] and [r for r in rows if r["framework"] == "off"] == off
    lines = (tmp_path / "sweep" / "table.md").read_text().splitlines()
    assert lines[0].startswith("`scripts/tau_sweep.py --base") and "battery policy route" in lines[0]
    assert [line.split(" |")[0] for line in lines[4:6]] == ["| 0.5 (0.375)", "| 0.8 (0.6)"]
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "tau_sweep.py"), "--base", str(base), "--taus",
                          "1.5", "--out", str(tmp_path / "bad")], capture_output=True, text=True, timeout=600)
    assert bad.returncode == 2 and "--taus must lie in (0, 1)" in bad.stderr
