"""The profiles' table: the same missions off, under the paper's profile and under a budget (uav_studies.profiles)."""
from __future__ import annotations

import pytest

from uav_studies import profiles

pytestmark = pytest.mark.fast


def flight(seed: int, framework: str, outcome: str, accepted: float | str = "", final_soc: float = 0.5) -> dict:
    return {"mission_seed": str(seed), "framework": framework, "outcome": outcome, "collided": "0",
            "crashed": str(int(outcome == "crashed")), "completed": str(int(outcome == "completed")),
            "emergency_landed": str(int(outcome == "emergency_landed")), "route_progress": "1.0",
            "flight_time_s": "100", "initial_soc": "0.9", "final_soc": str(final_soc), "accepted_risk": str(accepted)}


OFF = [flight(s, "off", o) for s, o in enumerate(["crashed", "crashed", "completed", "completed"])]
PAPER = OFF + [flight(s, "on", o, 0.1) for s, o in enumerate(["crashed", "completed", "crashed", "completed"])]
BUDGET = OFF + [flight(s, "on", o, 0.01) for s, o in enumerate(["emergency_landed", "completed", "completed",
                                                                  "completed"])] + [flight(9, "on", "crashed", 0.5)]


def test_each_profile_counts_its_own_flights_over_the_missions_all_flew():
    off, paper, budget = profiles.table({"paper": PAPER, "budget 0.01": BUDGET})
    assert [r["profile"] for r in (off, paper, budget)] == ["off", "paper", "budget 0.01"]
    assert (off["flights"], off["losses"], paper["losses"], budget["losses"]) == (4, 2, 2, 0)  # mission 9: one campaign
    assert budget["completed above the floor"].startswith("3 = 75.0%")
    assert budget["emergency landed"].startswith("1 = 25.0%")
    assert budget["charge used"].startswith("0.4")


def test_the_pairs_against_the_paper_and_the_losses_the_accepted_risk_expected():
    _, paper, budget = profiles.table({"paper": PAPER, "budget 0.01": BUDGET})
    assert budget["lost here only / under the paper only (McNemar p)"] == "0 / 2 (p = 0.5)"
    assert paper["lost here only / under the paper only (McNemar p)"] == "-"
    assert paper["losses expected from the accepted risk"].startswith("0.4 [")  # 4 x 0.1
    assert profiles.mcnemar(profiles.flights(PAPER, "paper"), profiles.flights(PAPER, "paper")) == (0, 0, 1.0)


def test_a_completion_below_the_floor_is_not_counted_and_a_flight_held_on_the_pad_accepted_no_risk():
    """Completed means at the goal above the cloud's floor (uav_studies.detector.safely_completed); a flight
    held on the pad carries the risk it was held for, which no one accepted."""
    held = OFF + [flight(0, "on", "not_flown", 0.9), flight(1, "on", "completed", 0.02, final_soc=0.05),
                  flight(2, "on", "completed", 0.03), flight(3, "on", "completed", 0.01)]
    _, budget = profiles.table({"budget 0.01": held})
    assert budget["completed above the floor"].startswith("2 = 50.0%") and budget["not flown"].startswith("1 = 25.0%")
    assert budget["losses expected from the accepted risk"].startswith("0.1 [")  # 0.02 + 0.03 + 0.01, not 0.9
