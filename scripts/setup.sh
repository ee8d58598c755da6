#!/usr/bin/env bash
# One-command set-up: virtual environment, pinned requirements, cmake export repair, uav_msgs build.
# Idempotent: a second run only checks and takes seconds.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
PY="$VENV/bin/python"
STAMP="$VENV/.requirements.sha256"

[ -x "$PY" ] || python3 -m venv "$VENV"
want="$(sha256sum "$ROOT/requirements.txt" "$ROOT/pyproject.toml" | sha256sum | cut -d' ' -f1)"
if [ "$(cat "$STAMP" 2>/dev/null)" != "$want" ]; then
  "$PY" -m pip install --quiet -r "$ROOT/requirements.txt"
  "$PY" -m pip install --quiet --no-deps --config-settings editable_mode=compat -e "$ROOT"
  echo "$want" > "$STAMP"
fi

# The wheels' exported cmake files name the build host's Python and numpy include folders.
py_inc="$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')"
np_inc="$("$PY" -c 'import numpy; print(numpy.get_include())')"
grep -rlZ --include='*.cmake' '/opt/python/cp311-cp311' "$VENV/share" 2>/dev/null | xargs -0 -r sed -i \
  -e "s#/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include#$np_inc#g" \
  -e "s#/opt/python/cp311-cp311/include/python3.11#$py_inc#g" || true

# Build and install the interface packages (msgs/*: uav_msgs, and tf2_msgs, which no wheel ships) when
# their sources changed.
mkdir -p "$ROOT/ros_ws"
INSTALL="$ROOT/ros_ws/install"
msg_hash="$(cat "$ROOT"/msgs/*/CMakeLists.txt "$ROOT"/msgs/*/package.xml "$ROOT"/msgs/*/msg/*.msg | sha256sum | cut -d' ' -f1)"
if [ "$(cat "$INSTALL/.uav_msgs.sha256" 2>/dev/null)" != "$msg_hash" ]; then
  rm -rf "$ROOT/ros_ws/build" "$INSTALL"
  export AMENT_PREFIX_PATH="$VENV" CMAKE_PREFIX_PATH="$VENV"
  export PATH="$VENV/bin:$PATH"
  for pkg in "$ROOT"/msgs/*/; do
    name="$(basename "$pkg")"
    BUILD="$ROOT/ros_ws/build/$name"
    cmake -S "$pkg" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF \
      -DCMAKE_INSTALL_PREFIX="$INSTALL" -DPython3_EXECUTABLE="$PY" -DPYTHON_EXECUTABLE="$PY" \
      -DPython3_FIND_VIRTUALENV=ONLY > "$ROOT/ros_ws/$name-configure.log" 2>&1 \
      || { tail -40 "$ROOT/ros_ws/$name-configure.log"; exit 1; }
    cmake --build "$BUILD" -j2 > "$ROOT/ros_ws/$name-build.log" 2>&1 \
      || { tail -40 "$ROOT/ros_ws/$name-build.log"; exit 1; }
    cmake --install "$BUILD" > /dev/null
  done
  echo "$msg_hash" > "$INSTALL/.uav_msgs.sha256"
fi

# The plan signing key of each vehicle, kept outside the repository, mode 0600 (uav_interfaces/plan_auth.py).
"$PY" -m uav_interfaces.plan_auth uav1

"$PY" -m uav_graph.env --check
"$PY" -m uav_graph.warm  # every compiled kernel into the kernel cache, so that no flight compiles
