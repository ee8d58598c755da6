"""The profiles' table: the same missions off, under the paper's profile and under a budget (uav_studies.profiles)."""
from __future__ import annotations

import pytest

from uav_studies import profiles

pytestmark = pytest.mark.fast


def flight(seed: int, framework: str, outcome: str, accepted: float | str = "") -> dict:
    return {"mission_seed": str(seed), "framework": framework, "outcome": outcome,
            "crashed": str(int(outcome == "crashed")), "completed": str(int(outcome == "completed")),
            "emergency_landed": str(int(outcome == "emergency_landed")), "route_progress": "1.0",
            "flight_time_s": "100", "initial_soc": "0.9", "final_soc": "0.5", "accepted_risk": str(accepted)}


OFF = [flight(s, "off", o) for s, o in enumerate(["crashed", "crashed", "completed", "completed"])]
PAPER = OFF + [flight(s, "on", o, 0.1) for s, o in enumerate(["crashed", "completed", "crashed", "completed"])]
BUDGET = OFF + [flight(s, "on", o, 0.01) for s, o in enumerate(["emergency_landed", "completed", "completed",
                                                                  "completed"])] + [flight(9, "on", "crashed", 0.5)]


def test_each_profile_counts_its_own_flights_over_the_missions_all_flew():
    off, paper, budget = profiles.table({"paper": PAPER, "budget 0.01": BUDGET})
    assert [r["profile"] for r in (off, paper, budget)] == ["off", "paper", "budget 0.01"]
    assert (off["flights"], off["losses"], paper["losses"], budget["losses"]) == (4, 2, 2, 0)  # mission 9: one campaign
    assert budget["completed"].startswith("3 = 75.0%") and budget["emergency landed"].startswith("1 = 25.0%")
    assert budget["charge used"].startswith("0.4")


def test_the_pairs_against_the_paper_and_the_losses_the_accepted_risk_expected():
    _, paper, budget = profiles.table({"paper": PAPER, "budget 0.01": BUDGET})
    assert budget["lost here only / under the paper only (McNemar p)"] == "0 / 2 (p = 0.5)"
    assert paper["lost here only / under the paper only (McNemar p)"] == "-"
    assert paper["losses expected from the accepted risk"].startswith("0.4 [")  # 4 x 0.1
    assert profiles.mcnemar(profiles.flights(PAPER, "paper"), profiles.flights(PAPER, "paper")) == (0, 0, 1.0)
