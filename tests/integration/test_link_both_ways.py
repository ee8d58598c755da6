"""The graph and the direct loop fly one cloud (cloud_planner_node.cloud): over a 1 s link, both apply the link's
rule (the cloud waits out the uplink and takes it off T_avail), so motor_fault's replan is decided, sent and taken
over at the same sim times either way."""
from __future__ import annotations

import pytest

from uav_model.link import LinkConfig

pytestmark = [pytest.mark.ros, pytest.mark.mission]
LINK = LinkConfig(latency=1.0)


def test_a_replan_over_a_1_s_link_takes_over_at_the_same_time_in_the_graph_and_the_direct_loop(params, tmp_path,
                                                                                               domain_id):
    from uav_direct.loop import DirectConfig, fly_direct
    from uav_graph.run_config import MissionConfig
    from uav_graph.runner import run_mission
    from uav_model.scenario import load_scenario

    sc = load_scenario("motor_fault")
    direct = fly_direct(sc, params, sc.seed, DirectConfig(link=LINK))
    graph = run_mission(MissionConfig("motor_fault", tmp_path, in_process=True, domain_id=domain_id, link=LINK))

    def replans(summary):
        return [(r["plan_id"], r["planner"], r["time"], r["accepted"], r["taken_over_at"]) for r in summary["replans"]]
    assert replans(graph) == replans(direct) and any(r[-1] is not None for r in replans(graph))
    # a plan takes over no sooner than its delay after the decision, once it has crossed the downlink
    assert all(taken >= decided + 1.0 for _, _, decided, _, taken in replans(graph) if taken is not None)
    assert graph["first_assessment"] == direct["first_assessment"]
    assert graph["outcome"] == direct["outcome"] == "completed"
