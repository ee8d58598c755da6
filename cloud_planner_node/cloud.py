"""The cloud assembled from its parameters, one way for the node and the direct loop.

One :class:`~cloud_planner_node.planner.CloudPlanner` per vehicle (its mission's assessor, the shared roadmap,
its own DE seed), the safety bound between vehicles (whose reaction time is the link's latency and the plan's
take-over delay), and the :class:`~cloud_planner_node.fleet_planner.FleetPlanner` that judges them in rounds.
:func:`over_link` is the rule a link's latency puts on the cloud's timing, which both loops apply the same way.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Sequence

from uav_model.mission import Mission
from uav_model.airframe import VehicleParams

from .assessor import AssessorConfig, MissionAssessor
from .fleet_planner import FleetPlanner, PredictRound, predict_here
from .planner import CloudPlanner, PlannerConfig
from .prm import Roadmap
from .traffic import SafetyBound


def over_link(assessor: AssessorConfig, planner: PlannerConfig, latency: float) -> tuple[AssessorConfig, PlannerConfig]:
    """The cloud's configs when a link of one-way ``latency`` [s] lies between it and the vehicle: it waits that
    much longer after a due time for its estimates (``input_delay``), and takes at least that much off T_avail
    (``link_latency``, eq 28). Without a link (``latency`` 0) the configs are as given."""
    if latency <= 0.0:
        return assessor, planner
    return (replace(assessor, link_latency=max(assessor.link_latency, latency)),
            replace(planner, input_delay=planner.input_delay + latency))


def assemble(names: Sequence[str], missions: Sequence[Mission], params: VehicleParams, assessor: AssessorConfig,
             planner: PlannerConfig, roadmap: Roadmap, seeds: Sequence[int], dynamic_bound: bool = False,
             predict_round: PredictRound = predict_here) -> FleetPlanner:
    """The cloud of the vehicles ``names`` on their ``missions``: vehicle k's planner runs the DE with ``seeds[k]``;
    one vehicle is a fleet of one."""
    planners = [CloudPlanner(MissionAssessor(mission, params, assessor), roadmap, replace(planner, seed=seed))
                for mission, seed in zip(missions, seeds, strict=True)]
    bound = SafetyBound.for_mission(missions[0], dynamic_bound, assessor.link_latency + planner.plan_delay)
    return FleetPlanner(tuple(names), planners, params.frame.radius, bound, predict_round)
