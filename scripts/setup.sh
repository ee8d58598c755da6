#!/usr/bin/env bash
# One-command set-up: virtual environment, pinned requirements, cmake export repair, interface builds, plan
# key, compiled kernels. Idempotent: a second run only checks and takes seconds. The main command and the
# test command run it themselves when what it sets up has changed (uav_setup/env.py: set_up). A step that
# fails ends it with one line naming the step and its log, and exit code 2.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
PY="$VENV/bin/python"
STAMP="$VENV/.requirements.sha256"
LOGS="$ROOT/ros_ws"
mkdir -p "$LOGS"
STEP="the virtual environment (python3 -m venv)"
LOG=""
trap 'echo "set-up failed: $STEP${LOG:+ (see $LOG)}" >&2; exit 2' ERR

[ -x "$PY" ] || python3 -m venv "$VENV" > "$LOGS/venv.log" 2>&1
want="$(sha256sum "$ROOT/requirements.txt" "$ROOT/pyproject.toml" | sha256sum | cut -d' ' -f1)"
if [ "$(cat "$STAMP" 2>/dev/null)" != "$want" ]; then
  STEP="pip install -r requirements.txt"; LOG="$LOGS/pip.log"
  "$PY" -m pip install --quiet -r "$ROOT/requirements.txt" > "$LOG" 2>&1
  STEP="pip install -e . (the project)"
  "$PY" -m pip install --quiet --no-deps --config-settings editable_mode=compat -e "$ROOT" >> "$LOG" 2>&1
  echo "$want" > "$STAMP"
fi
STEP="the cmake export repair"; LOG=""

# The wheels' exported cmake files name the build host's Python and numpy include folders.
py_inc="$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')"
np_inc="$("$PY" -c 'import numpy; print(numpy.get_include())')"
grep -rlZ --include='*.cmake' '/opt/python/cp311-cp311' "$VENV/share" 2>/dev/null | xargs -0 -r sed -i \
  -e "s#/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include#$np_inc#g" \
  -e "s#/opt/python/cp311-cp311/include/python3.11#$py_inc#g" || true

# Build and install the interface packages (msgs/*: uav_msgs, and tf2_msgs, which no wheel ships) when
# their sources changed.
INSTALL="$ROOT/ros_ws/install"
msg_hash="$(cat "$ROOT"/msgs/*/CMakeLists.txt "$ROOT"/msgs/*/package.xml "$ROOT"/msgs/*/msg/*.msg | sha256sum | cut -d' ' -f1)"
if [ "$(cat "$INSTALL/.uav_msgs.sha256" 2>/dev/null)" != "$msg_hash" ]; then
  rm -rf "$ROOT/ros_ws/build" "$INSTALL"
  export AMENT_PREFIX_PATH="$VENV" CMAKE_PREFIX_PATH="$VENV"
  export PATH="$VENV/bin:$PATH"
  for pkg in "$ROOT"/msgs/*/; do
    name="$(basename "$pkg")"
    BUILD="$ROOT/ros_ws/build/$name"
    STEP="cmake configure of $name"; LOG="$LOGS/$name-configure.log"
    cmake -S "$pkg" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF \
      -DCMAKE_INSTALL_PREFIX="$INSTALL" -DPython3_EXECUTABLE="$PY" -DPYTHON_EXECUTABLE="$PY" \
      -DPython3_FIND_VIRTUALENV=ONLY > "$LOG" 2>&1
    STEP="cmake build of $name"; LOG="$LOGS/$name-build.log"
    cmake --build "$BUILD" -j2 > "$LOG" 2>&1
    STEP="cmake install of $name"; LOG=""
    cmake --install "$BUILD" > /dev/null
  done
  echo "$msg_hash" > "$INSTALL/.uav_msgs.sha256"
fi

# The plan signing key of each vehicle, kept outside the repository, mode 0600 (uav_interfaces/plan_auth.py).
STEP="the plan key of uav1"; LOG=""
"$PY" -m uav_interfaces.plan_auth uav1

STEP="the import check of rclpy and the interfaces"
"$PY" -m uav_setup.env --check
STEP="the kernels' compilation"
"$PY" -m uav_direct.warm  # every compiled kernel into the kernel cache, so that no flight compiles
"$PY" -m uav_setup.env --mark-set-up  # what this set up, so that the commands know when to run it again
