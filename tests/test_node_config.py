"""Node parameters from one place: the config dataclasses (uav_model/parameters.py), declared on the
nodes with their descriptors, and the shipped config/<node>.yaml written from them."""
from __future__ import annotations

import pytest

from uav_graph import node_config
from uav_model.parameters import default_of, parameter_fields

pytestmark = pytest.mark.fast


def test_the_shipped_parameter_files_are_the_ones_the_dataclasses_write(capsys):
    assert node_config.main(["--check"]) == 0, capsys.readouterr().out + " (python3 -m uav_graph.node_config)"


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
    override.write_text("/**/estimator:\n  ros__parameters:\n    odometry_rate: 25.0\n")
    context = Context()
    rclpy.init(args=["test", "--ros-args", "--params-file", str(node_config.config_path("estimator")),
                     "--params-file", str(override)], context=context, domain_id=domain_id)
    try:
        node = EstimatorNode(namespace="/uav1", context=context)
        d = node.describe_parameter("odometry_rate")
        assert d.read_only and d.floating_point_range[0].from_value == 0.1 and "[Hz]" in d.description
        assert node.get_parameter("odometry_rate").value == 25.0 and node.estimator.config.odometry_rate == 25.0
        assert node.get_parameter("checkpoint_period").value == 0.1  # from the shipped file
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
