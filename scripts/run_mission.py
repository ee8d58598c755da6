#!/usr/bin/env python3
"""Fly a scenario through the node graph: see ``uav_graph/command.py`` and the README."""
import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import sys

from uav_graph.command import main

sys.exit(main())
