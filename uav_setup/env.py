"""The process environment a ROS 2 process of this project needs, set without sourcing anything, and the
set-up it needs, run on first use.

rclpy from wheels finds the interface package through AMENT_PREFIX_PATH, its Python modules through
PYTHONPATH and its shared libraries through LD_LIBRARY_PATH; the loader reads the last one only at
process start, so :func:`ensure` re-executes the interpreter once when it is missing. DDS stays on
loopback through the shipped Fast DDS profile (docs/design.md). :func:`set_up` runs ``scripts/setup.sh`` when
what it last set up (the requirements, the interface definitions, the set-up itself) has changed, so that
the main command and the test command work on a fresh clone with no step before them.
"""
from __future__ import annotations

import argparse
import glob
import hashlib
import os
import subprocess
import sys
from pathlib import Path
from xml.etree import ElementTree

ROOT = Path(__file__).resolve().parents[1]
INSTALL = ROOT / "ros_ws" / "install"
VENV = ROOT / ".venv"
FASTDDS_PROFILE = ROOT / "config" / "fastdds_loopback.xml"
_MARK = "UAV_RISK_ENV"
SETUP = ROOT / "scripts" / "setup.sh"
SET_UP_MARK = VENV / ".set-up.sha256"  # the fingerprint of what scripts/setup.sh last set up
_SETTING_UP = "UAV_RISK_SETTING_UP"
MAX_DOMAIN_ID = 232  # Fast DDS refuses larger ROS domain ids (its port formula)


def default_domain_id() -> int:
    """ROS_DOMAIN_ID from the environment, else one derived from the process id (runs do not collide)."""
    if os.environ.get("ROS_DOMAIN_ID", "").isdigit():
        return int(os.environ["ROS_DOMAIN_ID"])
    return os.getpid() % 100 + 1


def socket_buffers(profile: Path = FASTDDS_PROFILE) -> dict[str, int]:
    """The UDP transport's socket buffer sizes [bytes] the Fast DDS ``profile`` sets, by element name
    (``sendBufferSize``, ``receiveBufferSize``)."""
    ns = {"f": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}
    udp = next(d for d in ElementTree.parse(profile).iterfind(".//f:transport_descriptor", ns)
               if d.findtext("f:type", namespaces=ns) == "UDPv4")
    return {name: int(udp.findtext(f"f:{name}", "", namespaces=ns)) for name in ("sendBufferSize", "receiveBufferSize")}


def kernel_cache() -> Path:
    """Where numba caches the compiled kernels: per user, outside the checkout (which may be read-only)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "uav_risk" / "numba"


def ros_environment(base: dict[str, str] | None = None, domain_id: int | None = None,
                    profile: Path | None = None) -> dict[str, str]:
    """Return a copy of ``base`` (default ``os.environ``) with the ROS 2 variables of this project; DDS
    on loopback, or as the Fast DDS ``profile`` says (a two-host run's link: uav_graph/hosts.py)."""
    env = dict(os.environ if base is None else base)
    venv = VENV if VENV.is_dir() else Path(sys.prefix)

    def prepend(name: str, *paths: Path) -> None:
        parts = [str(p) for p in paths] + [p for p in env.get(name, "").split(os.pathsep) if p]
        env[name] = os.pathsep.join(dict.fromkeys(parts))

    site = glob.glob(str(INSTALL / "lib" / "python3*" / "site-packages"))
    prepend("PYTHONPATH", ROOT, *map(Path, site))
    prepend("LD_LIBRARY_PATH", INSTALL / "lib", venv / "lib")
    prepend("AMENT_PREFIX_PATH", INSTALL, venv)
    env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(profile or FASTDDS_PROFILE)
    env["RMW_IMPLEMENTATION"] = "rmw_fastrtps_cpp"
    # rmw_fastrtps replaces the profile's transports when a discovery range is set, and its
    # LOCALHOST range still binds other interfaces: the profile alone keeps DDS on loopback.
    env.pop("ROS_AUTOMATIC_DISCOVERY_RANGE", None)
    env.pop("ROS_STATIC_PEERS", None)
    env.setdefault("RCUTILS_COLORIZED_OUTPUT", "0")
    env["NUMBA_CACHE_DIR"] = str(kernel_cache())
    # The prediction's own threads use the cores (cloud_planner_node.prediction); OpenBLAS's pool has
    # nothing to gain on the few-by-few matrices factorised here, and its spinning workers take a core
    # from them (best of 5 assessments at M = 500 on 2 cores: 0.34 s, against 0.38-0.49 s with the pool).
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    env[_MARK] = "1"
    return env


def setup_fingerprint() -> str:
    """A hash of every file whose change needs ``scripts/setup.sh`` again."""
    files = [ROOT / "requirements.txt", ROOT / "pyproject.toml", ROOT / "scripts" / "setup.sh",
             *sorted(ROOT.glob("msgs/*/CMakeLists.txt")), *sorted(ROOT.glob("msgs/*/package.xml")),
             *sorted(ROOT.glob("msgs/*/msg/*.msg"))]
    digest = hashlib.sha256()
    for path in files:
        digest.update(str(path.relative_to(ROOT)).encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def set_up() -> None:
    """Run ``scripts/setup.sh`` unless it has set up these very files; a failed set-up has said in one line
    what failed, and this process exits with code 2."""
    if os.environ.get(_SETTING_UP) == "1":  # called from within the set-up itself
        return
    try:
        if SET_UP_MARK.read_text().strip() == setup_fingerprint():
            return
    except OSError:
        pass
    print("uav-risk: setting up (scripts/setup.sh; minutes the first time, seconds after)", file=sys.stderr,
          flush=True)
    if subprocess.run(["bash", str(SETUP)], stdout=sys.stderr, env={**os.environ, _SETTING_UP: "1"}).returncode:
        sys.exit(2)


def ensure() -> None:
    """Re-execute this process once, in the project's virtual environment with :func:`ros_environment`,
    unless it already runs there (so ``python3 scripts/run_mission.py`` just works)."""
    python = VENV / "bin" / "python"
    in_venv = Path(sys.prefix).resolve() == VENV.resolve() or not python.exists()
    if os.environ.get(_MARK) == "1" and in_venv:
        return
    interpreter = sys.executable if in_venv else str(python)
    os.execve(interpreter, [interpreter, *sys.orig_argv[1:]], ros_environment())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="import rclpy and uav_msgs, then exit")
    parser.add_argument("--set-up", action="store_true", help="run scripts/setup.sh if what it sets up changed")
    parser.add_argument("--mark-set-up", action="store_true", help="record that scripts/setup.sh has just run")
    parser.add_argument("command", nargs=argparse.REMAINDER, help="-- COMMAND ...: run it in the environment")
    args = parser.parse_args()
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if args.set_up:
        set_up()
        return 0
    if args.mark_set_up:
        SET_UP_MARK.write_text(setup_fingerprint() + "\n")
        return 0
    if command:
        os.execvpe(command[0], command, ros_environment())
    ensure()
    if args.check:
        import rclpy  # noqa: F401
        from uav_msgs.msg import MissionPlan  # noqa: F401

        print(f"ok: rclpy and uav_msgs import from {INSTALL}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
