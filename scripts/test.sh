#!/usr/bin/env bash
# The test command: every test, end-to-end missions included. Extra arguments go to pytest,
# e.g. `scripts/test.sh -m fast` for the quick subset without ROS.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ ! -x "$ROOT/.venv/bin/python" ] || [ ! -f "$ROOT/ros_ws/install/.uav_msgs.sha256" ]; then
  echo "not set up: run scripts/setup.sh first" >&2
  exit 2
fi
cd "$ROOT"
exec "$ROOT/.venv/bin/python" -m uav_graph.env -- "$ROOT/.venv/bin/python" -m pytest "$@"
