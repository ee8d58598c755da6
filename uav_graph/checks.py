"""The main command's checks of the files, folders and ports a run would use: each problem as one line,
before anything starts; nothing is created."""
from __future__ import annotations

import os
import re
import socket
import tempfile
from pathlib import Path

import yaml

from uav_interfaces.contract import NAMESPACE, vehicle_id
from uav_interfaces.plan_auth import PlanKeyError, load_key
from uav_model.fleet import Fleet, load_fleet
from uav_model.mission import ScenarioError
from uav_setup import env
from uav_setup.node_config import parameter_error
from uav_view.channels import HOST

from uav_graph.run_config import Layout, MissionConfig, node_parameters


def check_inputs(args, fleet: Fleet) -> str:
    """What is wrong with the files and folders a run would use, as one line, or ""; nothing is created."""
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        return f"--out {out}: exists and is not a folder"
    existing = next(p for p in [out, *out.resolve().parents] if p.exists())
    if not existing.is_dir() or not _writable(existing):
        return f"--out {out}: cannot write in {existing}"
    if args.domain_id is not None and not 0 <= args.domain_id <= env.MAX_DOMAIN_ID:
        return f"--domain-id {args.domain_id}: must be in [0, {env.MAX_DOMAIN_ID}] (Fast DDS refuses larger ids)"
    if args.seed is not None and not 0 <= args.seed < 2**32:
        return f"--seed {args.seed}: must be in [0, 2^32)"
    if getattr(args, "view", None) is not None:
        reason = _port_error(args.view)
        if reason:
            return f"--view {args.view}: {reason}"
    for path in args.params_file:
        reason = _params_file_error(Path(path))
        if reason:
            return f"--params-file {path}: {reason}"
    try:
        load_key(vehicle_id(NAMESPACE))
    except PlanKeyError as exc:
        return str(exc)
    if args.health_record is not None:
        from estimator_node.health_record import HealthRecord
        from uav_model.airframe import load_params

        layout = Layout.of(fleet)
        if not layout.single and args.health_record.exists() and not args.health_record.is_dir():
            return (f"--health-record {args.health_record}: a fleet keeps a folder of records, one per vehicle "
                    f"(<name>.json); this is a file")
        for i in range(len(layout.names)):
            record = layout.health_record(args.health_record, i)
            if record is not None and record.exists():
                try:
                    HealthRecord.load(record, load_params())
                except ValueError as exc:
                    return f"--health-record: {exc}"
    return ""


def shadowed_setting(cfg: MissionConfig, fleet: Fleet) -> str:
    """A ``--params-file`` setting, under a wildcard node name (``/**/uav_sim``), of a parameter the run sets
    for that node by its own name (run_config.node_parameters), as one line, or "": ROS gives the node's own
    name precedence, so the setting would be lost without a word."""
    ours = node_parameters(cfg, fleet, cfg.seed)
    for path in cfg.params_files:
        for pattern, entry in yaml.safe_load(Path(path).read_text(encoding="utf-8")).items():
            if "*" not in str(pattern):
                continue
            for node, mine in ours.items():
                lost = sorted(set(entry["ros__parameters"]) & set(mine["ros__parameters"]))
                if lost and _matches(str(pattern), node):
                    return (f"--params-file {path}: {pattern!r} sets {lost[0]!r}, which the run sets for {node} "
                            f"from its own options, so this would be lost; set it under '{node}'")
    return ""


def _matches(pattern: str, node: str) -> bool:
    """Whether a parameter file's node name ``pattern`` (``*`` one name, ``**`` any number) covers ``node``."""
    parts = ("(/[^/]+)*" if part == "**" else "/" + re.escape(part).replace(r"\*", "[^/]*")
             for part in pattern.strip("/").split("/"))
    return re.fullmatch("".join(parts), node) is not None


def _writable(folder: Path) -> bool:
    """Whether a folder can be made in ``folder``: tried and removed at once, since permissions alone do not
    say it (root may write anywhere by its mode, yet not make a folder in /proc)."""
    if not os.access(folder, os.W_OK | os.X_OK):
        return False
    try:
        os.rmdir(tempfile.mkdtemp(dir=folder, prefix=".uav_out_probe_"))
    except OSError:
        return False
    return True


def _port_error(port: int) -> str:
    """Why the live view cannot serve on its host's ``port``, or ""."""
    if not 0 <= port <= 65535:
        return "a port must be in [0, 65535]"
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        try:
            sock.bind((HOST, port))
        except OSError as exc:
            return f"cannot serve on {HOST}:{port} ({exc.strerror})"
    return ""


def _params_file_error(path: Path) -> str:
    """Why ``path`` is not a ROS parameter file (``node: {ros__parameters: {...}}`` mappings), or ""."""
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return "no such file"
    except (OSError, UnicodeDecodeError) as exc:
        return f"unreadable ({getattr(exc, 'strerror', None) or exc})"
    except yaml.YAMLError as exc:
        return f"not valid YAML ({' '.join(str(exc).split())})"
    if not isinstance(data, dict) or not data:
        return f"must map node names to {{ros__parameters: ...}}, got {type(data).__name__}"
    for node, entry in data.items():
        if not isinstance(entry, dict) or not isinstance(entry.get("ros__parameters"), dict):
            return f"node {node!r} must hold a 'ros__parameters' mapping, got {entry!r}"
        for name, value in entry["ros__parameters"].items():
            reason = parameter_error(str(node), str(name), value) or _named_file_error(str(node), str(name), value)
            if reason:
                return reason
    return ""


def _named_file_error(node: str, name: str, value) -> str:
    """Why the file a node's parameter names cannot be used, as the command line's own checks of the same
    file would say, or "": a plan key, a scenario, a health record, an estimator checkpoint."""
    if not isinstance(value, str) or not value:
        return ""
    parts = node.strip("/").split("/")
    vehicle = parts[0] if len(parts) > 1 and "*" not in parts[0] else vehicle_id(NAMESPACE)
    try:
        if name == "plan_key_file":
            load_key(vehicle, value)
        elif name == "scenario":
            load_fleet(value)
        elif name in ("health_record", "checkpoint") and Path(value).exists():
            from estimator_node import checkpoint
            from estimator_node.health_record import HealthRecord
            from uav_model.airframe import load_params

            if name == "health_record":
                HealthRecord.load(value, load_params())
            else:
                checkpoint.load(Path(value), load_params(), vehicle)
    except (PlanKeyError, ScenarioError, ValueError) as exc:
        return f"{node}: {name}: {exc}"
    return ""
