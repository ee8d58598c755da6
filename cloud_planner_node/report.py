"""Records of a run's summary that the node graph (mission.py, from its bag) and the direct loop
(direct.py, from the cores) both write, so that their summaries compare key for key."""
from __future__ import annotations

from cloud_planner_node.collision_replan import CollisionReplanConfig
from uav_model.flight_rules import TIER_NAMES


def predicted_end_entry(time: float, plan_id: int, outcome: str, share: float, tier: int, spot: str,
                        spot_share: float, end_time: float, end_soc: float) -> dict:
    """How an assessment at sim ``time`` predicted plan ``plan_id`` to end (cloud_planner_node.prediction.
    PredictedEnd): outcome and its share of the samples, the failsafe tier, landing spot and share, end time
    and charge."""
    return {"time": round(time, 3), "plan_id": int(plan_id), "outcome": outcome.lower(), "share": round(share, 3),
            "failsafe": TIER_NAMES.get(tier, "none"), "spot": spot or None, "spot_share": round(spot_share, 3),
            "end_time": round(end_time, 2), "end_soc": round(end_soc, 4)}


REASSESSMENTS = 3  # of a replan's plan, reported beside the risk it was claimed at


def assessment_entry(time: float, f_mfail: float, fc_max: float, frul_max: float) -> dict:
    """One assessment's risks (eq 16, 20, 24) at sim ``time``: the summary's ``first_assessment``, the one
    the campaign's calibration holds against the flight without the framework (uav_studies.detector)."""
    return {"time": round(time, 3), "f_mfail": round(f_mfail, 4), "fc_max": round(fc_max, 4),
            "frul_max": round(frul_max, 4)}


def reassessed(later: list[float]) -> dict:
    """The f_mfail of the first REASSESSMENTS assessments of a replan's plan after the one it was sent with:
    what the cloud found of the plan once the vehicle flew it, beside ``risk_after``, its claimed risk."""
    return {"reassessed": [round(f, 4) for f in later[:REASSESSMENTS]]}


def replan_budget(compute_s: float | None, t_avail: float | None) -> dict:
    """A replan's compute against its budget, the share of T_avail the DE may spend in real time
    (cloud_planner_node.collision_replan): ``budget_s`` and whether the replan went ``over_budget``."""
    if compute_s is None or t_avail is None:
        return {"budget_s": None, "over_budget": None}
    budget = CollisionReplanConfig().budget_fraction * max(t_avail, 0.0)
    return {"budget_s": round(budget, 2), "over_budget": bool(compute_s > budget)}
