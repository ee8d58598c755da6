"""The campaign read as a detector (uav_studies/detector.py): its outcomes per mission, and calibration."""
import numpy as np
import pytest

from uav_studies import detector

pytestmark = pytest.mark.fast


def row(seed: int, fw: str, crashed=0, collided=0, completed=1, clearance=5.0, soc=0.3, alarms=0, diverted=0,
        fc=0.0, frul=0.0, max_risk=0.0) -> dict:
    return {"mission_seed": seed, "framework": fw, "crashed": crashed, "collided": collided, "completed": completed,
            "min_clearance_m": clearance, "final_soc": soc, "alarms": alarms, "diverted": diverted,
            "first_fc": fc, "first_frul": frul, "first_fmfail": max(fc, frul), "max_risk": max_risk}


def test_each_mission_is_a_miss_a_save_a_false_alarm_or_a_needless_loss_by_its_pair():
    rows = [row(1, "off", crashed=1, collided=1), row(1, "on", alarms=2),                # save
            row(2, "off", crashed=1, collided=1), row(2, "on", crashed=1, alarms=1),     # miss: lost anyway
            row(3, "off", crashed=1), row(3, "on", completed=0),                         # miss: no alarm
            row(4, "off"), row(4, "on", completed=0, alarms=1, diverted=1),              # false alarm
            row(5, "off", soc=0.05), row(5, "on", completed=0, alarms=1, diverted=1),    # a needed diversion
            row(6, "off"), row(6, "on", crashed=1),                                      # needless loss
            row(7, "on")]                                                                # unpaired: not counted
    counts = detector.outcome_counts(rows)
    assert counts == {"misses": (2, 6), "saves": (2, 6), "false alarms": (1, 6), "needless losses": (1, 6)}


def test_a_flight_held_on_the_pad_that_would_have_completed_is_a_false_alarm():
    held = dict(row(1, "on", completed=0), outcome="not_flown")
    rows = [row(1, "off"), held, row(2, "off", completed=0, soc=0.05), dict(row(2, "on", completed=0), outcome="not_flown")]
    assert detector.outcome_counts(rows)["false alarms"] == (1, 2)  # mission 2 would have ended under the floor


def test_a_calibrated_forecast_has_the_event_at_its_rate_and_a_low_brier_score():
    rng = np.random.default_rng(3)
    p = rng.uniform(0.0, 1.0, 2000)
    happened = rng.uniform(0.0, 1.0, 2000) < p
    rows = [r for k in range(2000) for r in (row(k, "on", fc=p[k]),
                                             row(k, "off", clearance=0.5 if happened[k] else 5.0))]
    r = detector.reliability(rows, "F_c")
    keep = r.count > 20
    assert np.all((r.low[keep] <= r.mean[keep] + 0.02) & (r.mean[keep] - 0.02 <= r.high[keep]))
    assert r.brier == pytest.approx(1 / 6, abs=0.02) and r.n == 2000  # E[p(1 - p)] for p uniform
    overconfident = [dict(x, first_fc=float(x["first_fc"] > 0.5)) if x["framework"] == "on" else x for x in rows]
    assert detector.reliability(overconfident, "F_c").brier > r.brier + 0.05


def test_the_calibration_table_counts_each_bins_events_as_they_happened():
    """15 of 22 missions at F_c 0.2 came close (15 / 22 * 22 falls just under 15 in floating point)."""
    rows = [r for k in range(22) for r in (row(k, "on", fc=0.2), row(k, "off", clearance=0.5 if k < 15 else 5.0))]
    assert detector.reliability(rows, "F_c").hits.tolist() == [0, 0, 15, 0, 0, 0, 0, 0]
    f_c = next(line for line in detector.table(rows).splitlines() if line.startswith("| F_c |"))
    assert "| 15/22 [" in f_c


def test_the_flights_that_never_alarmed_lose_what_their_risk_said():
    """Quiet on-flights whose highest risk p is calibrated lose about the sum of p; alarmed ones are not
    counted, and an event is coming within dsafe (or a collision) or the battery failing."""
    rng = np.random.default_rng(5)
    p = rng.uniform(0.0, 0.8, 1000)
    hit = rng.uniform(0.0, 1.0, 1000) < p
    rows = [row(k, "on", max_risk=p[k], clearance=0.95 if hit[k] and k % 2 else 5.0,
                soc=0.05 if hit[k] and not k % 2 else 0.3) for k in range(1000)]
    rows += [row(2000 + k, "on", alarms=1, max_risk=0.9, clearance=0.5) for k in range(50)]
    q = detector.quiet(rows)
    assert q.n == 1000 and q.events == hit.sum()
    assert abs(q.events - q.expected) < 3.0 * np.sqrt((p * (1 - p)).sum())


def test_a_higher_threshold_misses_more_failures_and_raises_fewer_false_alarms():
    rows = [r for k, (p, failed) in enumerate([(0.05, False), (0.4, False), (0.85, False), (0.5, True), (0.95, True),
                                               (0.99, True)])
            for r in (row(k, "on", frul=p), row(k, "off", soc=0.05 if failed else 0.3))]
    curve = {tau: (m, n, f, k) for tau, m, n, f, k in detector.tradeoff(rows, (0.3, 0.8, 0.99))}
    assert curve == {0.3: (0, 3, 2, 3), 0.8: (1, 3, 1, 3), 0.99: (3, 3, 0, 3)}


def test_the_closed_loop_table_has_a_row_per_tau_with_its_own_on_flights_against_the_shared_off_flights():
    off = [row(1, "off", crashed=1, collided=1), row(2, "off")]
    loose = off + [dict(row(1, "on", alarms=1), route_progress=0.5, emergency_landed=0),
                   dict(row(2, "on", completed=0, alarms=1, diverted=1), route_progress=0.2, emergency_landed=1)]
    strict = off + [dict(row(1, "on", crashed=1, collided=1, completed=0), route_progress=0.4, emergency_landed=0),
                    dict(row(2, "on"), route_progress=1.0, emergency_landed=0)]
    lines = detector.closed_loop({detector.tau_label(0.5): loose, detector.tau_label(0.9): strict}).splitlines()
    assert lines[2].startswith("| 0.5 (0.375) | 0/2 | 1/2 | 1/2 | 0/2 | 0.0% ") and lines[2].endswith(" | 0.35 |")
    assert lines[3].startswith("| 0.9 (0.675) | 1/2 | 0/2 | 0/2 | 0/2 | 50.0% ") and lines[3].endswith(" | 0.70 |")


def test_a_swept_tau_fail_keeps_the_papers_ratio_to_tau_safe():
    from uav_studies.campaign import with_tau_fail
    from uav_model.scenario import load_scenario

    s = load_scenario("nominal")
    assert with_tau_fail(s, None) is s
    swept = with_tau_fail(s, 0.5)
    assert swept.thresholds["tau_fail"] == 0.5 and swept.thresholds["tau_safe"] == pytest.approx(0.375)
    assert swept.thresholds["dsafe"] == s.thresholds["dsafe"] and np.array_equal(swept.waypoints, s.waypoints)


def test_campaigns_compared_share_their_off_flights_or_are_refused_in_one_line(tmp_path):
    import csv
    import subprocess
    import sys
    from pathlib import Path

    def campaign(name: str, rows: list[dict]) -> str:
        (tmp_path / name).mkdir()
        with (tmp_path / name / "flights.csv").open("w", newline="") as f:
            writer = csv.DictWriter(f, [*rows[0], "outcome", "emergency_landed", "route_progress"])
            writer.writeheader()
            writer.writerows(dict(r, outcome="x", emergency_landed=0, route_progress=1.0) for r in rows)
        return f"{name}={tmp_path / name}"

    off = [row(1, "off", crashed=1, collided=1), row(2, "off")]
    a = campaign("a", off + [row(1, "on", crashed=1, collided=1), row(2, "on")])
    b = campaign("b", off + [row(1, "on", alarms=1), row(2, "on")])
    other = campaign("c", [row(1, "off"), row(2, "off"), row(1, "on"), row(2, "on")])
    script = [sys.executable, str(Path(__file__).resolve().parents[2] / "scripts" / "compare_campaigns.py")]
    done = subprocess.run([*script, a, b], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0] == "2 missions flown by every campaign"
    assert lines[4].startswith("| a | 1/2 | 0/2 |") and lines[5].startswith("| b | 0/2 | 1/2 |")
    refused = subprocess.run([*script, a, other], capture_output=True, text=True, timeout=120)
    assert refused.returncode == 2 and refused.stderr.strip().splitlines() == [
        f"compare_campaigns.py: error: {other}: its off-flights are not those of {a}"]
