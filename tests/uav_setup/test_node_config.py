"""Node parameters from one place: the config dataclasses (uav_model/parameters.py), declared on the
nodes with their descriptors, and the shipped config/<node>.yaml written from them."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from cloud_planner_node.assessor import AssessorConfig
from uav_setup import node_config
from uav_model.parameters import default_of, parameter_fields, setting

pytestmark = pytest.mark.fast
ROOT = Path(__file__).resolve().parents[2]


def test_the_shipped_parameter_files_are_the_ones_the_dataclasses_write(capsys):
    assert node_config.main(["--check"]) == 0, capsys.readouterr().out + " (python3 -m uav_setup.node_config)"


def test_every_parameter_has_a_description_and_its_default_keeps_its_own_range():
    for node, groups in node_config.node_groups().items():
        names = [prefix + f.name for prefix, cls in groups for f, _ in parameter_fields(cls)]
        assert len(names) == len(set(names)), node
        for prefix, cls in groups:
            for f, spec in parameter_fields(cls):
                assert spec.description, (node, f.name)
                assert spec.error(f.name, default_of(f)) == "", (node, f.name)


def test_a_node_declares_its_parameters_read_only_with_their_ranges_and_takes_the_file(tmp_path, domain_id):
    import rclpy
    from rclpy.context import Context

    from estimator_node.node import EstimatorNode

    override = tmp_path / "estimator.yaml"
    override.write_text("/**/estimator:\n  ros__parameters:\n    odometry_rate: 25.0\n"
                        "    motor_health_persistence: 0.5\n")
    context = Context()
    rclpy.init(args=["test", "--ros-args", "--params-file", str(node_config.config_path("estimator")),
                     "--params-file", str(override)], context=context, domain_id=domain_id)
    try:
        node = EstimatorNode(namespace="/uav1", context=context)
        d = node.describe_parameter("odometry_rate")
        assert d.read_only and d.floating_point_range[0].from_value == 0.1 and "[Hz]" in d.description
        assert node.get_parameter("odometry_rate").value == 25.0 and node.estimator.config.odometry_rate == 25.0
        assert node.get_parameter("checkpoint_period").value == 0.1  # from the shipped file
        d = node.describe_parameter("motor_health_persistence")  # a prefixed group: the fault detector's
        assert d.read_only and "[s]" in d.description and node.estimator.motors.config.persistence == 0.5
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


@pytest.mark.parametrize("text, expected", [
    ("navigation_floor=0.6", ("navigation_floor", 0.6)), ("path_risk=true", ("path_risk", True)),
    ("dsafe_from_hull=False", ("dsafe_from_hull", False)), ("samples=40", ("samples", 40))])
def test_a_command_lines_setting_takes_the_fields_type(text, expected):
    assert setting(AssessorConfig, text) == expected


@pytest.mark.parametrize("text, message", [
    ("navigation_floor", "'navigation_floor' is not NAME=VALUE"), ("floor=0.6", "'floor=0.6' is not NAME=VALUE"),
    ("navigation_floor=-1", "parameter 'navigation_floor' must lie in [0.0, 100.0] m, got -1.0"),
    ("path_risk=yes", "parameter 'path_risk' takes a bool (true or false), got 'yes'"),
    ("samples=4.5", "parameter 'samples' takes a int, got '4.5'")])
def test_a_bad_setting_names_the_parameter_and_the_value(text, message):
    with pytest.raises(ValueError) as e:
        setting(AssessorConfig, text)
    assert message in str(e.value)


@pytest.mark.parametrize("args, message", [
    (["--assessor", "path_risk=maybe"], "--assessor: parameter 'path_risk' takes a bool (true or false), got 'maybe'"),
    (["--assessor", "samples=40"], "--assessor samples=40: samples is the script's own (--samples)"),
    (["--vehicle-params", "no_such_vehicle.yaml"],
     "--vehicle-params no_such_vehicle.yaml: [Errno 2] No such file or directory: 'no_such_vehicle.yaml'"),
    (["--detector", "hunch"], "argument --detector: invalid choice: 'hunch' (choose from 'regression', 'change test')")])
def test_the_campaign_refuses_a_bad_setting_in_one_line(tmp_path, args, message):
    out = tmp_path / "campaign"
    run = subprocess.run([sys.executable, str(ROOT / "scripts" / "campaign.py"), "--missions", "1", "--out", str(out),
                          *args], capture_output=True, text=True, timeout=120)
    assert run.returncode == 2 and run.stderr.strip().splitlines() == [f"campaign.py: error: {message}"], run.stderr
    assert "Traceback" not in run.stderr and not out.exists()
