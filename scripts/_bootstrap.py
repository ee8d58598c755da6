"""Imported first by every script: runs it in the project's virtual environment with the ROS variables.

This interpreter may be any Python 3 (``python3 scripts/run_mission.py``), without the project installed;
so uav_setup/env.py, which needs only the standard library, is loaded by its path and re-executes the
script once in ``.venv``, where the project is installed (``pip install -e .`` in scripts/setup.sh), after
running that set-up if what it sets up has changed since it last ran (on a fresh clone: never ran).
"""
import importlib.util
from pathlib import Path

_spec = importlib.util.spec_from_file_location("_uav_risk_env", Path(__file__).resolve().parents[1] / "uav_setup" / "env.py")
_env = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_env)
_env.set_up()  # a fresh clone, or changed requirements or interfaces: scripts/setup.sh first
_env.ensure()
