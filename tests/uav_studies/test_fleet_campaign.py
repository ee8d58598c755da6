"""The fleet campaign on Dask (uav_studies.fleet_campaign, uav_studies.cluster): a two-mission campaign on a
LocalCluster of two workers, the first mission through a scheduler's address as a real cluster is used,
rows per vehicle and per pair, and the second run resuming where the first stopped."""
from __future__ import annotations

import pytest

from uav_studies import fleet_campaign

pytestmark = pytest.mark.slow


def test_a_two_mission_fleet_campaign_runs_on_a_local_cluster_of_two_workers_and_resumes(tmp_path):
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None, host="127.0.0.1") as cluster:
        first = fleet_campaign.run(1, 5, tmp_path, samples=50, sizes=(2, 2), scheduler=cluster.scheduler_address)
    assert len(first) == 2 * 3  # on and off: two vehicles and their pair each
    rows = fleet_campaign.run(2, 5, tmp_path, workers=2, samples=50, sizes=(2, 2))
    assert len(rows) == 12 and rows[:6] == first  # mission 5 was not flown again
    for fw in ("on", "off"):
        for seed in ("5", "6"):
            mine = [r for r in rows if r["framework"] == fw and r["mission_seed"] == seed]
            assert sorted(r["kind"] for r in mine) == ["pair", "vehicle", "vehicle"]
            assert {r["name"] for r in mine} == {"uav1", "uav2", "uav1-uav2"}
    table = fleet_campaign.summarise(rows)
    assert "cloud on (2 fleets)" in table and "per pair: pairs closer than dsafe" in table
    assert (tmp_path / "missions" / "fleet_6.yaml").exists()
