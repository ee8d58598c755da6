"""The README's figures that the code defines: kept true by a test, not by hand."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from uav_model.wind import W20_PRESETS

pytestmark = pytest.mark.fast
README = Path(__file__).resolve().parents[1] / "README.md"


def test_the_turbulence_presets_table_gives_the_models_w20():
    rows = dict(re.findall(r"^\| `(\w+)` \| ([0-9.]+)", README.read_text(), flags=re.M))
    assert {name: rows.get(name) for name in W20_PRESETS} == {name: f"{w20:.1f}" for name, w20 in W20_PRESETS.items()}


def test_the_readme_names_every_option_of_the_main_command():
    from uav_graph import command

    options = set(re.findall(r"add_argument\(\"(--[a-z-]+)\"", Path(command.__file__).read_text()))
    usage = README.read_text()
    assert options and {o for o in options if f"[{o}" not in usage and f"{o} " not in usage} == set()
