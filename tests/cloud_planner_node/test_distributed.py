"""A fleet's predictions on Dask (cloud_planner_node.distributed): the round's predictions made on a
LocalCluster's workers are the ones made here, and a missing scheduler is named."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cloud_planner_node.assessor import AssessorConfig, MissionAssessor
from cloud_planner_node.distributed import ClusterUnavailable, DaskPredictions
from cloud_planner_node.fleet_planner import predict_here
from cloud_planner_node.planner import CloudPlanner, PlannerConfig
from cloud_planner_node.prediction import WindBelief
from tests.cloud_planner_node.test_risk import belief
from uav_model.fleet import load_fleet
from uav_sim_node.world import World, fleet_seeds


@pytest.mark.fast
def test_no_scheduler_at_the_address_is_named():
    with pytest.raises(ClusterUnavailable, match="tcp://127.0.0.1:9"):
        DaskPredictions("tcp://127.0.0.1:9", timeout=1.0)


def test_a_rounds_predictions_on_the_workers_are_the_ones_made_here(params):
    from dask.distributed import LocalCluster

    fleet = load_fleet("fleet_crossing")
    world = World(fleet, params, fleet_seeds(fleet, None))
    planners, requests = [], []
    for k, (flight, scenario) in enumerate(zip(world.flights, fleet.scenarios)):
        planner = CloudPlanner(MissionAssessor(scenario.mission, params, AssessorConfig(samples=100)), None,
                               PlannerConfig(seed=k))
        planner.activate(flight.plan, flight.plan_start, 0.0)
        planners.append(planner)
        wind = WindBelief(np.asarray(scenario.wind_nominal, dtype=float), scenario.turbulence_w20,
                          flight.reference_airspeed)
        requests.append((dataclasses.replace(belief(0.04), position=flight.state.position[0].copy()), wind))
    here = predict_here(planners, requests)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      host="127.0.0.1") as cluster:
        pool = DaskPredictions(cluster.scheduler_address)
        try:
            there = pool(planners, requests)
        finally:
            pool.close()
    assert pool.fallbacks == 0 and len(there) == 2
    for a, b in zip(here, there):
        assert np.array_equal(a.position, b.position) and np.array_equal(a.end_index, b.end_index)
        assert a.position.shape[1] > 100  # whole routes were flown
