"""The cloud's two extension points, replanners and risk metrics by name (cloud_planner_node.replanners,
.risk_metrics), and the tutorial's replanner flown as docs/tutorial.md says: by name, in the direct loop and
through the graph."""
from __future__ import annotations

import dataclasses
import subprocess
import sys

import pytest
import yaml

from cloud_planner_node import replanners, risk_metrics
from cloud_planner_node.assessor import AssessorConfig, MissionAssessor
from cloud_planner_node.planner import PlannerConfig
from cloud_planner_node.risk import REPLAN_COLLISION, assess
from uav_model.parameters import parameter_fields


@pytest.mark.fast
def test_the_shipped_replanners_and_metrics_are_registered_and_the_templates_are_not():
    # in a fresh interpreter: a test of this run may have imported the templates (every module imports)
    found = subprocess.run([sys.executable, "-c", "from cloud_planner_node import replanners, risk_metrics; "
                            "print(sorted(replanners.REPLANNERS), sorted(risk_metrics.RISK_METRICS))"],
                           capture_output=True, text=True, timeout=120)
    assert found.stdout.split("\n")[0] == "['paper', 'straight_to_spot'] ['paper']", found.stderr[-2000:]
    assert risk_metrics.RISK_METRICS["paper"] is assess
    specs = {f.name: spec for f, spec in parameter_fields(PlannerConfig)} | dict(
        (f.name, spec) for f, spec in parameter_fields(AssessorConfig))
    assert specs["replanner"].choices == ("paper", "straight_to_spot") and specs["risk_metric"].choices == ("paper",)


@pytest.mark.fast
def test_two_of_one_name_are_refused():
    with pytest.raises(ValueError, match="two replanners are called 'paper'"):
        replanners.register("paper")(lambda request: replanners.Kept(""))
    with pytest.raises(ValueError, match="two risk metrics are called 'paper'"):
        risk_metrics.register("paper")(lambda *args: None)


@pytest.mark.fast
def test_the_assessor_decides_on_the_metric_its_parameter_names(params):
    """A metric that puts every record at F_c 0.95 makes the nominal mission's first assessment a collision
    replan; the paper's finds nothing."""
    from uav_direct.flown import flown_to

    def alarmed(prediction, city, thresholds, cutoff, vertex=False, plan=None, traffic=None):
        a = assess(prediction, city, thresholds, cutoff, vertex, plan, traffic)
        fc = a.fc * 0 + 0.95
        return dataclasses.replace(a, fc=fc, fc_max=0.95, f_mfail=0.95, decision=REPLAN_COLLISION)

    risk_metrics.register("test_alarmed")(alarmed)
    try:
        _, _, belief, wind, assessor, plan = flown_to(params, "nominal", 6.0)
        paper, _, _ = assessor.assess(belief, wind, plan, 0, samples=50)
        other = MissionAssessor(assessor.mission, params, AssessorConfig(risk_metric="test_alarmed"))
        alarm, _, _ = other.assess(belief, wind, plan, 0, samples=50)
    finally:
        del risk_metrics.RISK_METRICS["test_alarmed"]
    assert paper.decision == 0 and paper.f_mfail < 0.1
    assert alarm.decision == REPLAN_COLLISION and alarm.f_mfail == 0.95


@pytest.mark.slow
def test_the_tutorials_replanner_lands_motor_fault_in_the_direct_loop(params):
    from uav_direct.loop import DirectConfig, fly_direct
    from uav_model.scenario import load_scenario

    sc = load_scenario("motor_fault")
    s = fly_direct(sc, params, sc.seed, DirectConfig(planner=PlannerConfig(replanner="straight_to_spot")))
    assert s["replans"] and all(r["planner"] == "straight_to_spot" and r["accepted"] for r in s["replans"])
    assert s["outcome"] == "emergency_landed" and not s["collided"] and s["landing_spot"]


@pytest.mark.ros
@pytest.mark.mission
def test_the_tutorials_replanner_lands_motor_fault_through_the_graph_by_a_params_file(tmp_path, domain_id):
    from uav_graph.run_config import MissionConfig
    from uav_graph.runner import run_mission

    params_file = tmp_path / "straight.yaml"
    params_file.write_text(yaml.safe_dump({"/uav1/cloud_planner": {"ros__parameters": {
        "replanner": "straight_to_spot"}}}))
    s = run_mission(MissionConfig("motor_fault", tmp_path / "run", in_process=True, domain_id=domain_id,
                                  params_files=(str(params_file),)))
    assert s["replans"] and all(r["planner"] == "straight_to_spot" for r in s["replans"])
    assert any(r["accepted"] for r in s["replans"]) and s["plans"]["rejected_total"] == 0
    assert s["outcome"] == "emergency_landed" and not s["collided"] and s["landing_spot"]
