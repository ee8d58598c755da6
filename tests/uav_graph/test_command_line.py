"""Every bad command line or input file stops ``scripts/run_mission.py`` with one line naming the field or the
file, exit code 2, no traceback, and nothing written."""
from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from uav_model.mission import SHIPPED

ROOT = Path(__file__).resolve().parents[2]
pytestmark = [pytest.mark.fast]


def _scenario(tmp: Path, change) -> str:
    data = yaml.safe_load((SHIPPED / "nominal.yaml").read_text())
    change(data)
    path = tmp / "scenario.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def _write(tmp: Path, name: str, content: bytes | str, mode: int = 0o600) -> str:
    path = tmp / name
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    path.chmod(mode)
    return str(path)


def _keys(tmp: Path, content: str, mode: int) -> dict:
    folder = tmp / "keys"
    folder.mkdir()
    _write(folder, "uav1.key", content, mode)
    return {"UAV_KEY_DIR": str(folder)}


def _record(tmp: Path, **change) -> str:
    record = {"capacity": 79200.0, "capacity_std": 7920.0, "r0": 0.01, "r0_std": 0.003,
              "motor_resistance": [0.27] * 8, "motor_resistance_std": [0.0135] * 8,
              "motor_friction": [1e-5] * 8, "motor_friction_std": [5e-6] * 8, "missions": 1, "notes": []}
    return _write(tmp, "health.json", json.dumps(record | change))


def _params(tmp: Path, node: str, name: str, value: str) -> str:
    return _write(tmp, "p.yaml", yaml.safe_dump({node: {"ros__parameters": {name: value}}}))


def _checkpoint(tmp: Path, time=1.0, state="{}") -> str:
    """A checkpoint file whose header holds and whose estimator is ``state`` (JSON text) at ``time``."""
    from estimator_node.checkpoint import FORMAT, VERSION

    header = json.dumps({"format": FORMAT, "version": VERSION, "vehicle": "uav1", "time": time})
    return _write(tmp, "checkpoint.json", header[:-1] + f', "estimator": {{"object": "Estimator", "state": {state}}}}}')


LAUGHS = "a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n" + "".join(
    f"{c}: &{c} [{', '.join(['*' + p] * 9)}]\n" for p, c in zip("abcdefgh", "bcdefghi"))
DEEP = "[" * 100_000 + "]" * 100_000

_TAKEN = socket.socket()  # a port the live view cannot take
_TAKEN.bind(("127.0.0.1", 0))
_TAKEN.listen()
RANDOM_KEY = "5f" * 8 + "a3c9e1" * 8 + "0b7d42" * 2  # 64 hex characters, many distinct bytes

# (id, extra arguments given tmp, environment given tmp, what the message must name)
CASES = [
    ("binary scenario", lambda t: ["--scenario", _write(t, "bin.yaml", b"\xff\xfe\x00\x81 yaml")], None,
     "not a text file"),
    ("duplicate key", lambda t: ["--scenario", _write(t, "dup.yaml", (SHIPPED / "nominal.yaml").read_text()
                                                      + "\nseed: 4\n")], None, "duplicate key 'seed'"),
    ("201 waypoints", lambda t: ["--scenario", _scenario(t, lambda d: d["mission"].update(
        waypoints=[[94, 48]] * 201))], None, "field 'mission.waypoints' must hold 1 to 199"),
    ("waypoint by a wall", lambda t: ["--scenario", _scenario(t, lambda d: d["mission"].update(
        waypoints=[[40.5, 40.0], [94, 48]]))], None, "mission.waypoints[0]' [40.5, 40.0, 10.0] lies within 0.9 m"),
    ("leg through a block", lambda t: ["--scenario", _scenario(t, lambda d: d["mission"].update(
        waypoints=[[94, 48], [94, 0], [0, 25]]))], None, "field 'mission.waypoints[2]': the leg to it"),
    ("billion laughs", lambda t: ["--scenario", _write(t, "laughs.yaml", LAUGHS)], None,
     "its aliases expand to more than 100000 values"),
    ("out is a file", lambda t: ["--out", _write(t, "taken", "x")], None, "exists and is not a folder"),
    ("out under /proc", lambda t: ["--out", "/proc/x/out"], None, "--out /proc/x/out: cannot write in /proc"),
    ("out unwritable", lambda t: ["--out", "/proc/1/uav_out"], None, "--out /proc/1/uav_out: cannot write"),
    ("domain id", lambda t: ["--domain-id", "300"], None, "--domain-id 300: must be in [0, 232]"),
    ("negative seed", lambda t: ["--seed", "-1"], None, "--seed -1"),
    ("no params file", lambda t: ["--params-file", str(t / "missing.yaml")], None, "missing.yaml: no such file"),
    ("bad params file", lambda t: ["--params-file", _write(t, "p.yaml", "uav_sim: {samples: 3}\n")], None,
     "node 'uav_sim' must hold a 'ros__parameters' mapping"),
    ("param out of range", lambda t: ["--params-file", _write(t, "p.yaml", "/**/cloud_planner: {ros__parameters: "
                                                                           "{samples: 0}}\n")], None,
     "parameter 'samples' must lie in [1, 100000], got 0"),
    ("param type", lambda t: ["--params-file", _write(t, "p.yaml", "/uav1/uav_sim: {ros__parameters: "
                                                                   "{plan_max_age: 5}}\n")], None,
     "parameter 'plan_max_age' of uav_sim must be a floating-point number (5.0, not 5), got 5"),
    ("param choice", lambda t: ["--params-file", _write(t, "p.yaml", "/uav1/uav_sim: {ros__parameters: "
                                                                     "{navigation_source: gps}}\n")], None,
     "parameter 'navigation_source' must be one of ['estimate', 'truth'], got 'gps'"),
    ("param shadowed", lambda t: ["--params-file", _write(t, "p.yaml", "/**/uav_sim: {ros__parameters: "
                                                                       "{seed: 5}}\n")], None,
     "'/**/uav_sim' sets 'seed', which the run sets for /uav1/uav_sim from its own options"),
    ("param unknown", lambda t: ["--params-file", _write(t, "p.yaml", "/uav1/estimator: {ros__parameters: "
                                                                      "{odometry_hz: 50.0}}\n")], None,
     "estimator has no parameter 'odometry_hz'"),
    ("params readable key", lambda t: ["--params-file", _params(t, "/uav1/uav_sim", "plan_key_file", _write(
        t, "k.key", RANDOM_KEY, 0o644))], None, "plan_key_file: plan key"),
    ("params scenario by a wall", lambda t: ["--params-file", _params(t, "/uav1/uav_sim", "scenario", _scenario(
        t, lambda d: d["mission"].update(waypoints=[[40.5, 40.0], [94, 48]])))], None,
     "/uav1/uav_sim: scenario: "),
    ("params deep record", lambda t: ["--params-file", _params(t, "/uav1/estimator", "health_record", _write(
        t, "rec.json", '{"capacity": ' + DEEP + "}"))], None, "nested too deeply"),
    ("checkpoint state a list", lambda t: ["--params-file", _params(t, "/uav1/estimator", "checkpoint", _checkpoint(
        t, state="[1, 2]"))], None, "the state of a 'Estimator' is a list"),
    ("checkpoint state an int", lambda t: ["--params-file", _params(t, "/uav1/estimator", "checkpoint", _checkpoint(
        t, state="3"))], None, "the state of a 'Estimator' is a int"),
    ("checkpoint nested", lambda t: ["--params-file", _params(t, "/uav1/estimator", "checkpoint", _checkpoint(
        t, state=DEEP))], None, "nested too deeply"),
    ("checkpoint time 1e9", lambda t: ["--params-file", _params(t, "/uav1/estimator", "checkpoint", _checkpoint(
        t, time=1e9))], None, "time 1000000000.0 is not a sim time"),
    ("checkpoint time inf", lambda t: ["--params-file", _params(t, "/uav1/estimator", "checkpoint", _checkpoint(
        t, time=float("inf")))], None, "time inf is not a sim time"),
    ("checkpoint time nan", lambda t: ["--params-file", _params(t, "/uav1/estimator", "checkpoint", _checkpoint(
        t, time=float("nan")))], None, "time nan is not a sim time"),
    ("no key", lambda t: [], lambda t: {"UAV_KEY_DIR": str(t / "nokeys")}, "uav1.key: no such file"),
    ("readable key", lambda t: [], lambda t: _keys(t, RANDOM_KEY, 0o644), "mode 0644 lets others read it"),
    ("zero key", lambda t: [], lambda t: _keys(t, "0" * 64, 0o600), "weak (1 distinct bytes"),
    ("short key", lambda t: [], lambda t: _keys(t, "ab" * 8, 0o600), "expected 64 hex characters"),
    ("scalar record", lambda t: ["--health-record", _record(t, motor_resistance=0.27)], None,
     "motor_resistance must be 8 positive numbers, got 0.27"),
    ("string record", lambda t: ["--health-record", _record(t, capacity="full")], None,
     "capacity must be a positive number, got 'full'"),
    ("binary record", lambda t: ["--health-record", _write(t, "rec.json", b"\x80\x04\x95 pickle")], None,
     "rec.json"),
    ("deep record", lambda t: ["--health-record", _write(t, "rec.json", '{"capacity": ' + DEEP + "}")], None,
     "nested too deeply"),
    ("unknown flag", lambda t: ["--fly-faster"], None, "unrecognized arguments: --fly-faster"),
    ("kill what", lambda t: ["--kill", "simulator", "3"], None, "--kill: process 'simulator'"),
    ("kill a cloud not flown", lambda t: ["--no-cloud", "--kill", "cloud", "3"], None,
     "--kill: process 'cloud' is not one of ['estimator']"),
    ("link drop", lambda t: ["--link-drop", "1.5"], None, "link drop must be a probability"),
    ("risk budget", lambda t: ["--risk-budget", "1.5"], None, "--risk-budget must be a probability in [0, 1), got 1.5"),
    ("view port", lambda t: ["--view", "70000"], None, "--view 70000: a port must be in [0, 65535]"),
    ("view port taken", lambda t: ["--view", str(_TAKEN.getsockname()[1])], None,
     f"--view {_TAKEN.getsockname()[1]}: cannot serve on 127.0.0.1:{_TAKEN.getsockname()[1]}"),
    ("view on two hosts", lambda t: ["--view", "--two-host"], None, "--view serves on this host's loopback"),
]


def _argv(tmp_path: Path, args) -> list[str]:
    return ["--scenario", "nominal", "--out", str(tmp_path / "run"), "--no-plots"] + args(tmp_path)


@pytest.mark.parametrize("case, args, environment, expected", CASES, ids=[c[0] for c in CASES])
def test_a_bad_command_line_stops_with_one_line_and_exit_2(tmp_path, monkeypatch, capsys, case, args, environment,
                                                           expected):
    """Through ``uav_graph.command.main``, in this process; a case that got past the checks would fly."""
    from uav_graph import command

    def fly(cfg, hosts=None):
        raise AssertionError(f"{case}: the run started")

    monkeypatch.setattr(command, "run_mission", fly)
    for name, value in (environment(tmp_path) if environment else {}).items():
        monkeypatch.setenv(name, value)
    with pytest.raises(SystemExit) as stop:
        command.main(_argv(tmp_path, args))
    err = capsys.readouterr()
    lines = err.err.strip().splitlines()
    assert stop.value.code == 2 and len(lines) == 1 and expected in lines[0], err.err
    assert not err.out and not (tmp_path / "run").exists()  # nothing half-written


FLEET_CASES = [
    ("fleet kill", ["--kill", "estimator", "3"],
     "--kill: process 'estimator' is not one of ['estimator_uav1', 'estimator_uav2', 'cloud']"),
    ("fleet record file", ["--health-record", str(Path(__file__))], "a fleet keeps a folder of records"),
    ("fleet direct in-process", ["--direct", "--in-process"], "--in-process: the direct loop has no use for it"),
    ("fleet no scheduler", ["--scheduler", "tcp://127.0.0.1:9"], "--scheduler: no Dask scheduler at 'tcp://127.0.0.1:9'"),
    ("scheduler alone", None, "--scheduler: the cloud's predictions of a fleet's rounds run there; not with one vehicle"),
]


@pytest.mark.parametrize("case, args, expected", FLEET_CASES, ids=[c[0] for c in FLEET_CASES])
def test_a_fleet_refuses_what_it_does_not_fly_with_in_one_line(tmp_path, monkeypatch, capsys, case, args, expected):
    from uav_direct import fleet_run
    from uav_graph import command

    def fly(*_, **__):
        raise AssertionError(f"{case}: the run started")

    monkeypatch.setattr(command, "run_mission", fly)
    monkeypatch.setattr(fleet_run, "run_fleet", fly)
    argv = (["--scenario", "fleet_crossing", *args] if args is not None
            else ["--scenario", "nominal", "--scheduler", "tcp://127.0.0.1:9"])
    with pytest.raises(SystemExit) as stop:
        command.main([*argv, "--out", str(tmp_path / "run")])
    lines = capsys.readouterr().err.strip().splitlines()
    assert stop.value.code == 2 and len(lines) == 1 and expected in lines[0], lines
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("case", ["binary scenario", "zero key", "domain id"])
def test_the_script_itself_prints_one_line_and_no_traceback(tmp_path, case):
    """The same through ``scripts/run_mission.py`` (its re-execution in the environment included)."""
    _, args, environment, expected = next(c for c in CASES if c[0] == case)
    env = dict(os.environ) | (environment(tmp_path) if environment else {})
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_mission.py"), *_argv(tmp_path, args)],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1 and expected in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr + proc.stdout and not proc.stdout
    assert not (tmp_path / "run").exists()


def test_the_progress_line_tells_sim_time_speed_eta_risk_and_the_last_event():
    from uav_graph.progress import progress_line

    line = progress_line(60.0, 20.0, 150.0, 0.123, "waypoint_reached at 58.2 s")
    assert line == "t =   60.0 s   3.0x real time  ETA   30 s  f_mfail 0.123  waypoint_reached at 58.2 s"
    assert "ETA    ?" in progress_line(1.0, 1.0, None, None, "") and "f_mfail   -" in progress_line(1.0, 1.0, None, None, "")


def test_the_progress_line_is_quiet_off_a_terminal(domain_id):
    import io

    import rclpy
    from rclpy.context import Context

    from uav_graph.progress import ProgressNode

    context = Context()
    rclpy.init(context=context, domain_id=domain_id)
    try:
        quiet = io.StringIO()
        node = ProgressNode(stream=quiet, context=context)
        node.update(10.0)
        node.finish()
        assert quiet.getvalue() == "" and not node.enabled
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
