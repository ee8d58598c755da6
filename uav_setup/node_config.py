"""The shipped parameter files ``config/<node>.yaml``, written from the nodes' config dataclasses.

Each node module lists its parameter groups (``PARAMETER_GROUPS``: a name prefix and a config dataclass
whose fields are made with uav_model.parameters.parameter); the node declares them with their
descriptors (uav_interfaces.ros.declare_config) and this module writes the same fields, with their
descriptions, units and ranges as comments, to the file the runner passes first. So a default lives on
its dataclass field and nowhere else; ``python3 -m uav_setup.node_config`` rewrites the files after a
change, and tests/uav_setup/test_node_config.py fails while a shipped file differs from what it would write.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml

from uav_model.parameters import default_of, parameter_fields

from uav_setup import env

CONFIG_DIR = env.ROOT / "config"
NODES = ("uav_sim", "estimator", "cloud_planner")  # their files, in the order the runner passes them
GRAPH_PARAMS = CONFIG_DIR / "graph.yaml"  # of every node (use_sim_time), written by hand, passed first


def node_groups() -> dict[str, tuple]:
    """Each node's parameter groups (imports the node modules, and with them rclpy)."""
    from cloud_planner_node import node as cloud
    from estimator_node import node as estimator
    from uav_sim_node import node as sim

    return dict(zip(NODES, (sim.PARAMETER_GROUPS, estimator.PARAMETER_GROUPS, cloud.PARAMETER_GROUPS)))


def parameter_error(node: str, name: str, value) -> str:
    """Why a parameter file cannot set ``name`` to ``value`` on ``node`` (its key in the file, such as
    ``/uav1/cloud_planner`` or ``/**/estimator``), or ""; a node that is not one of ours is not checked."""
    base = node.rstrip("/").rsplit("/", 1)[-1]
    groups = node_groups().get(base)
    if groups is None:
        return ""
    known = []
    for prefix, cls in groups:
        for f, spec in parameter_fields(cls):
            known.append(prefix + f.name)
            if prefix + f.name != name:
                continue
            default = default_of(f)
            kinds = {bool: "true or false", int: "an integer", float: "a floating-point number (5.0, not 5)",
                     str: "a string", tuple: "a list"}
            kind = type(default)
            if type(value) is not kind and not (kind is tuple and isinstance(value, list)):
                return f"parameter '{name}' of {base} must be {kinds[kind]}, got {value!r}"
            return spec.error(name, value)
    return f"{base} has no parameter '{name}' (it has: {', '.join(known)})"


def config_path(node: str) -> Path:
    return CONFIG_DIR / f"{node}.yaml"


def shipped_ros_args() -> list[str]:
    """``--params-file`` of every shipped file, the graph's first: what a runner passes before its own."""
    args = []
    for path in (GRAPH_PARAMS, *map(config_path, NODES)):
        args += ["--params-file", str(path)]
    return args


def render(node: str, groups) -> str:
    """The text of ``config/<node>.yaml``."""
    lines = [f"# Parameters of the {node} node, with their defaults. Written by `python3 -m uav_setup.node_config`",
             "# from the node's config dataclasses (do not edit: copy it, change the copy, pass it with",
             "# run_mission.py --params-file). Every parameter is read-only once the node runs.",
             f"/**/{node}:", "  ros__parameters:"]
    for prefix, cls in groups:
        lines.append(f"    # -- {cls.__name__} ({cls.__module__})")
        for f, spec in parameter_fields(cls):
            default = default_of(f)
            lines.append(f"    # {spec.text()}")
            value = list(default) if isinstance(default, tuple) else default
            text = yaml.safe_dump({prefix + f.name: value}, default_flow_style=True, width=1000).strip()
            text = text[1:-1] if text.startswith("{") else text
            lines.append(("    # " if value == [] else "    ") + text)  # an empty list has no ROS type
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only report the files that differ; exit 1 if any")
    args = parser.parse_args(argv)
    stale = []
    for node, groups in node_groups().items():
        path, text = config_path(node), render(node, groups)
        if path.exists() and path.read_text() == text:
            continue
        stale.append(path)
        if not args.check:
            path.write_text(text)
    for path in stale:
        print(f"{'differs' if args.check else 'wrote'}: {path}")
    return 1 if args.check and stale else 0


if __name__ == "__main__":
    env.ensure()
    sys.exit(main())
