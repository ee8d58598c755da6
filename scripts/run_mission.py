#!/usr/bin/env python3
"""Fly a scenario through the node graph: see ``uav_graph/mission.py`` and the README."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from uav_graph import env  # noqa: E402

env.ensure()
from uav_graph.mission import main  # noqa: E402

sys.exit(main())
