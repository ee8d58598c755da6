"""A run's summary from its bag and its vehicles' outcomes, key for key as the direct loop writes it.

Each vehicle's entry holds its outcome (``truth/outcome``, from the simulator) and the cloud's work for it
(:func:`risk_summary`: the assessments, every decision to replan, the replans the vehicle authenticated and
whether it flew them, its own count of every plan it received); a fleet's adds each pair's closest approach.
The records common to both loops are cloud_planner_node.report's.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from cloud_planner_node.report import assessment_entry, predicted_end_entry, reassessed, replan_budget
from cloud_planner_node.route_search import plan_cost
from uav_direct.loop import separation_summary
from uav_interfaces.contract import (ACTIVE_PLAN, CLOCK, DIAGNOSTICS, ESTIMATE_BATTERY, ESTIMATE_HEALTH,
                                     ESTIMATE_SEALED_ODOMETRY, NAMESPACE, OUTCOME, PLAN, RISK, SIM_NODE, STATUS,
                                     SYNC_TICK, qualified, vehicle_id)
from uav_interfaces.plan_auth import announced_by, authenticate
from uav_interfaces.plan_codec import plan_from_msg
from uav_interfaces.seals import SealCheck, unsealed
from uav_model.events import FlightResult
from uav_model.plan import REASON_NAMES
from uav_model.route_rules import MAX_WAYPOINTS

from uav_bags.bag import read_ros_messages


def vehicle_outcome(o, sim_time: float) -> dict:
    """A vehicle's outcome (its truth/outcome), or ``interrupted`` at ``sim_time`` if it never came."""
    if o is None:  # interrupted (Ctrl-C) before the flight ended
        return {"outcome": FlightResult.INTERRUPTED, "sim_time_s": round(sim_time, 6)}
    return {"outcome": o.outcome, "collided": bool(o.collided),
            "min_obstacle_distance_m": round(float(o.min_obstacle_distance), 6),
            "final_soc": round(float(o.final_soc), 6), "route_progress": round(float(o.route_progress), 4),
            "sim_time_s": round(float(o.sim_time), 6), "landing_spot": o.landing_spot or None}


def fleet_separation(names: tuple[str, ...], outcomes: dict, namespaces: tuple[str, ...]) -> dict:
    """Each pair's closest approach, from the vehicles' outcomes (the same table as the direct loop's)."""
    n = len(names)
    closest = np.full((n, n), np.inf)
    for i, ns in enumerate(namespaces):
        o = outcomes.get(ns)
        if o is not None:
            for other, d in zip(o.vehicles, o.vehicle_separation):
                closest[i, names.index(other)] = d
    return separation_summary(names, np.minimum(closest, closest.T))


# the topics whose every message is sealed (uav_interfaces.seals), by the vehicle's side or the cloud
SEALED = (ESTIMATE_SEALED_ODOMETRY, ESTIMATE_BATTERY, ESTIMATE_HEALTH, STATUS, OUTCOME, RISK, SYNC_TICK)


def refused_messages(bag: Path, key: bytes, namespace: str = NAMESPACE) -> dict[str, dict[str, int]]:
    """What the bag holds on the sealed topics of the vehicle of ``namespace`` that its receivers refuse, by
    topic and reason (uav_interfaces.seals), the vehicle's reports of its plans on /diagnostics included: an
    intruder's messages, none in an undisturbed run."""
    names = [qualified(namespace, t.name) for t in (ACTIVE_PLAN, DIAGNOSTICS, *SEALED)]
    msgs = read_ros_messages(bag, names)
    check = _check(msgs[names[0]], key, namespace)
    for status in _plan_reports(msgs[DIAGNOSTICS.name], namespace):
        check.admits_status(status)
    for topic, name in zip(SEALED, names[2:]):
        for m in msgs[name]:
            check.admits(topic.name, m)
    sealed = {(t.clock.sec, t.clock.nanosec) for t in msgs[names[-1]] if not unsealed(t, key, check.vehicle_id, check.nonce)}
    fakes = sum((t.clock.sec, t.clock.nanosec) not in sealed for t in read_ros_messages(bag, [CLOCK.name])[CLOCK.name])
    if sealed and fakes:  # a tick on /clock that the graph's clock never sealed (a fleet's: not counted here)
        check.refused[CLOCK.name] = {"unsealed": fakes}
    return check.refused


def _check(active: list, key: bytes, namespace: str) -> SealCheck:
    """A check of the vehicle's flight, its nonce from the first active plan the vehicle itself announced."""
    vehicle = vehicle_id(namespace)
    own = next((m for m in active if announced_by(m, key, vehicle)), None)
    return SealCheck(key, vehicle, lambda text: None, bytes(own.flight_nonce) if own is not None else b"")


def cloud_summary(bag: Path, key: bytes, namespace: str = NAMESPACE) -> dict:
    """The cloud's work for the vehicle of ``namespace``, as a summary reports it (see :func:`risk_summary`)."""
    risk = risk_summary(bag, key, namespace)
    return {"max_risk": risk["max_risk"], "first_assessment": risk["first"], "risk_assessments": risk["count"],
            "replan_decisions": risk["decisions"], "replans": risk["replans"], "plans": risk["plans"],
            "predicted_ends": risk["predicted_ends"]}


def risk_summary(bag: Path, key: bytes, namespace: str = NAMESPACE) -> dict:
    """The cloud's work in a run's bag: its assessments (count, the largest f_mfail, each decision to replan),
    the replans (time, reason, planner, compute time, risk before and after, whether and when the vehicle took
    it over),
    and the vehicle's account of every plan it received (``plans``: received, flown, rejected by reason).

    Replans are the plans on ``plan`` that the vehicle authenticated (its key, id and flight nonce, the
    nonce from its own signed active plan), the first of each id; anything else on that topic is rogue
    traffic, which ``plans`` counts. Flown: the vehicle announced it as its active plan. The assessments are
    those the cloud sealed in this flight (:func:`refused_messages` counts the rest).
    """
    vehicle = vehicle_id(namespace)
    names = [qualified(namespace, t.name) for t in (RISK, PLAN, ACTIVE_PLAN, DIAGNOSTICS)]
    msgs = read_ros_messages(bag, names)
    risk, plans, active, diagnostics = (msgs[name] for name in names)
    check = _check(active, key, namespace)
    risk = [m for m in risk if check.admits(RISK.name, m)]

    def t(m) -> float:
        return round(m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, 3)

    causes = {1: "collision", 2: "battery"}
    own = [m for m in active if announced_by(m, key, vehicle)]
    nonce = check.nonce
    taken_over: dict[tuple[int, str], float] = {}  # (plan id, planner): when the vehicle first announced it as its active plan
    for m in own:
        taken_over.setdefault((m.plan_id, m.planner), t(m))
    replans, seen = [], set()
    for p in plans:
        if p.plan_id in seen or authenticate(p, key, vehicle, nonce, MAX_WAYPOINTS):
            continue
        seen.add(p.plan_id)
        before = [m for m in risk if m.plan_id < p.plan_id and t(m) <= t(p)]
        of_plan = [m for m in risk if m.plan_id == p.plan_id]
        after = of_plan[0] if of_plan else None
        replans.append({"time": t(p), "plan_id": int(p.plan_id), "reason": REASON_NAMES.get(p.reason, str(p.reason)),
                        "planner": p.planner, "issuer": p.issuer, "compute_s": round(after.compute_time, 3) if after else None,
                        "risk_before": round(before[-1].f_mfail, 4) if before else None,
                        "risk_after": round(after.f_mfail, 4) if after else None,
                        "accepted": (p.plan_id, p.planner) in taken_over,
                        "taken_over_at": taken_over.get((p.plan_id, p.planner)),
                        **reassessed([m.f_mfail for m in of_plan[1:]]),
                        **replan_budget(after.compute_time if after else None,
                                        before[-1].t_avail if before else None),
                        "cost": plan_cost((q := plan_from_msg(p)).waypoints, after.end_time, after.end_soc,
                                          q.start_time).entry() if after else None})
    summary = {"count": len(risk), "max_risk": None, "first": None, "decisions": [], "replans": replans,
               "plans": _plan_counts([r for r in _plan_reports(diagnostics, namespace) if check.admits_status(r)]),
               "predicted_ends": [predicted_end_entry(t(m), m.plan_id, m.end_outcome, m.end_outcome_share,
                                                      m.end_failsafe_tier, m.end_landing_spot, m.end_landing_share,
                                                      m.end_time, m.end_soc) for m in risk]}
    if not risk:
        return summary
    worst = max(risk, key=lambda m: m.f_mfail)
    summary["first"] = assessment_entry(t(risk[0]), risk[0].f_mfail, risk[0].fc_max, risk[0].frul_max)
    summary["decisions"] = [{"time": t(m), "plan_id": int(m.plan_id), "cause": causes[m.decision],
                             "f_mfail": round(m.f_mfail, 4), "fc_max": round(m.fc_max, 4),
                             "frul_max": round(m.frul_max, 4), "t_avail": round(m.t_avail, 2),
                             "compute_s": round(m.compute_time, 3)} for m in risk if m.decision in causes]
    summary["max_risk"] = {"f_mfail": round(worst.f_mfail, 4), "fc_max": round(max(m.fc_max for m in risk), 4),
                           "frul_max": round(max(m.frul_max for m in risk), 4), "time": t(worst)}
    return summary


def _plan_reports(diagnostics: list, namespace: str) -> list:
    """The vehicle's reports of the plans it received (uav_sim_node.plan_intake), from ``/diagnostics``."""
    name = f"{qualified(namespace, SIM_NODE)}: plans"
    return [s for m in diagnostics for s in m.status if s.name == name]


def _plan_counts(reports: list) -> dict | None:
    """The vehicle's last sealed report of the plans it received, as the summary gives it."""
    last = reports[-1] if reports else None
    if last is None:
        return None
    values = {kv.key: int(kv.value) for kv in last.values if kv.key not in ("estimates_rejected", "seal")}
    rejected = {k.removeprefix("rejected/"): v for k, v in values.items() if k.startswith("rejected/")}
    return {"received": values["received"], "flown": values["flown"], "queued": values["queued"],
            "rejected": rejected, "rejected_total": sum(rejected.values()), "unreported": values["unreported"]}
