#!/usr/bin/env bash
# The test command: every test, end-to-end missions included, on UAV_TEST_WORKERS (default 2) pytest
# workers, a test file per worker at a time (its module fixtures are built once). Extra arguments go to
# pytest, e.g. `scripts/test.sh -m fast` for the quick subset without ROS; UAV_TEST_WORKERS=0 runs in
# this process (for -s, pdb).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# set up first if needed (a fresh clone, changed requirements or interfaces): uav_setup/env.py, set_up
python3 "$ROOT/uav_setup/env.py" --set-up || exit 2
cd "$ROOT"
exec "$ROOT/.venv/bin/python" -m uav_setup.env -- "$ROOT/.venv/bin/python" -m pytest \
  -n "${UAV_TEST_WORKERS:-2}" --dist loadfile "$@"
