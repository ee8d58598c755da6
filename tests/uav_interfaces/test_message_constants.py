"""The model layer cannot import uav_msgs, so it writes the constants it shares with the messages itself;
this holds each to the .msg file it mirrors (plan reasons, the cloud's decisions, the failsafe tiers, the mission's
events and how a flight ends)."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from cloud_planner_node import risk
from uav_model import events, flight_rules, plan

pytestmark = pytest.mark.fast
MSG = Path(__file__).resolve().parents[2] / "msgs" / "uav_msgs" / "msg"


def constants(name: str, prefix: str) -> dict[str, int]:
    text = (MSG / f"{name}.msg").read_text()
    return {m[1]: int(m[2]) for m in re.finditer(rf"^uint8 ({prefix}\w+)=(\d+)", text, re.M)}


def test_plan_reasons_and_decisions_are_the_messages_constants():
    assert constants("MissionPlan", "REASON_") == {f"REASON_{n.upper()}": v for v, n in plan.REASON_NAMES.items()}
    assert constants("RiskAssessment", "DECISION_") == {"DECISION_CONTINUE": risk.CONTINUE,
                                                        "DECISION_REPLAN_COLLISION": risk.REPLAN_COLLISION,
                                                        "DECISION_REPLAN_BATTERY": risk.REPLAN_BATTERY}


def test_the_failsafe_tiers_are_those_the_risk_message_documents():
    line = next(l for l in (MSG / "RiskAssessment.msg").read_text().splitlines() if "end_failsafe_tier" in l)
    documented = dict((int(v), n) for v, n in re.findall(r"(\d) (none|warn|return|land)", line))
    assert documented == {flight_rules.TIER_NONE: "none"} | flight_rules.TIER_NAMES


def test_the_events_and_the_outcomes_are_the_messages():
    assert {k.name for k in events.EventKind} == set(constants("MissionStatus", ""))
    assert {k.value for k in events.EventKind} == {k.name.lower() for k in events.EventKind}
    line = next(l for l in (MSG / "MissionOutcome.msg").read_text().splitlines() if l.startswith("string outcome"))
    assert line.split("#")[1].split() == " | ".join(events.FLOWN).split()
    from uav_interfaces.ros import STATUS_CODES

    assert set(STATUS_CODES) == set(events.EventKind)
