"""The checks the code is held to: the layers of DESIGN.md (every import points down, node packages do not import
each other, the model layer is free of ROS: the import-linter contracts in pyproject.toml), every module
imports, ruff finds nothing ([tool.ruff] in pyproject.toml) and mypy nothing in the model and interface layers,
the estimator and the cloud ([tool.mypy])."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.fast
def test_the_layer_contracts_are_kept():
    linter = Path(sys.executable).with_name("lint-imports")
    run = subprocess.run([str(linter), "--no-cache"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
    assert "Contracts: 3 kept, 0 broken." in run.stdout


@pytest.mark.fast
def test_every_module_of_every_layer_imports():
    """A moved module leaves no import behind (the ROS modules included: the test command runs in the ROS
    environment)."""
    import importlib
    import pkgutil

    for package in ("uav_model", "uav_interfaces", "uav_sim_node", "estimator_node", "cloud_planner_node",
                    "uav_graph"):
        root = importlib.import_module(package)
        for info in pkgutil.walk_packages(root.__path__, f"{package}."):
            importlib.import_module(info.name)


@pytest.mark.fast
def test_ruff_finds_nothing():
    ruff = Path(sys.executable).with_name("ruff")
    run = subprocess.run([str(ruff), "check", "."], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]


@pytest.mark.fast
def test_mypy_finds_nothing_in_any_package():
    run = subprocess.run([sys.executable, "-m", "mypy"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
