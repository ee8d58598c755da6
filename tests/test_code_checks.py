"""The checks the code is held to: the layers of the design (every import points down, node packages do not import
each other, the model layer is free of ROS: the import-linter contracts in pyproject.toml), no import cycle between
modules, every module imports, every topic name written once (in the contract), ruff finds nothing ([tool.ruff] in
pyproject.toml) and mypy nothing in any package ([tool.mypy])."""
from __future__ import annotations

import ast
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]["root_packages"]


@pytest.mark.fast
def test_the_layer_contracts_are_kept():
    linter = Path(sys.executable).with_name("lint-imports")
    run = subprocess.run([str(linter), "--no-cache"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
    assert " kept, 0 broken." in run.stdout


@pytest.mark.fast
def test_every_module_of_every_layer_imports():
    """A moved module leaves no import behind (the ROS modules included: the test command runs in the ROS
    environment)."""
    import importlib
    import pkgutil

    for package in PACKAGES:
        root = importlib.import_module(package)
        for info in pkgutil.walk_packages(root.__path__, f"{package}."):
            importlib.import_module(info.name)


@pytest.mark.fast
def test_no_two_modules_import_each_other_even_through_others():
    import grimp
    import networkx as nx

    graph = grimp.build_graph(*PACKAGES, include_external_packages=False)
    edges = nx.DiGraph((importer, imported) for importer in graph.modules
                       for imported in graph.find_modules_directly_imported_by(importer))
    assert [sorted(c) for c in nx.strongly_connected_components(edges) if len(c) > 1] == []


@pytest.mark.fast
def test_the_design_pages_picture_of_the_packages_is_drawn_from_the_code():
    run = subprocess.run([sys.executable, str(ROOT / "scripts" / "draw_layers.py"), "--check"], cwd=ROOT,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr


def _topic_literals(path: Path, names: set[str]) -> list[str]:
    """Where ``path`` writes a topic's name as a string: any string that names a topic with a slash in it, and a
    one-word topic name given to a call that takes a topic (publisher, subscription, qualified, ...)."""
    tree = ast.parse(path.read_text())
    docstrings = {id(node.body[0].value) for node in ast.walk(tree)
                  if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
                  and node.body and isinstance(node.body[0], ast.Expr) and isinstance(node.body[0].value, ast.Constant)}
    takes_topic = {"publisher", "subscription", "qualified", "create_publisher", "create_subscription",
                   "resolve_topic_name"}
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docstrings:
            if node.value in names and "/" in node.value:
                found.append(f"{path.relative_to(ROOT)}:{node.lineno}: {node.value!r}")
        if isinstance(node, ast.Call) and getattr(node.func, "id", getattr(node.func, "attr", "")) in takes_topic:
            for arg in node.args:
                if isinstance(arg, ast.Constant) and arg.value in names:
                    found.append(f"{path.relative_to(ROOT)}:{node.lineno}: {arg.value!r}")
    return found


@pytest.mark.fast
def test_every_topic_name_is_written_once_in_the_contract():
    """Nodes, tools and scripts name topics by the contract's constants (uav_interfaces.contract), never by
    their strings; the tests may spell them out."""
    from uav_interfaces.contract import CLOCK, SYNC_ACK, TOPICS

    names = set(TOPICS) | {CLOCK.name, SYNC_ACK.name}
    sources = [p for package in [*PACKAGES, "scripts"] for p in sorted((ROOT / package).rglob("*.py"))
               if p != ROOT / "uav_interfaces" / "contract.py"]
    assert [hit for p in sources for hit in _topic_literals(p, names)] == []


@pytest.mark.fast
def test_ruff_finds_nothing():
    ruff = Path(sys.executable).with_name("ruff")
    run = subprocess.run([str(ruff), "check", "."], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]


@pytest.mark.fast
def test_mypy_finds_nothing_in_any_package():
    run = subprocess.run([sys.executable, "-m", "mypy"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
