#!/usr/bin/env bash
# Build our ROS 2 package msgs/ros/pumpsph_msgs with colcon against the PyPI ROS 2 wheels of a
# venv, as a ROS user would in a workspace, and print the environment that makes it importable
# by that venv's rclpy (eval the output).
# Usage: tests/peers/build_msgs.sh VENV_DIR [WORKSPACE_DIR]   (workspace default target/ros_ws)
#   VENV_DIR: a venv with tests/peers/requirements.txt and requirements-colcon.txt installed.
# The wheels were built under /opt/python/cp3XX-cp3XX and some of their exported CMake targets
# still name that interpreter's include and site-packages folders; those paths are pointed at
# the venv's own (only in the venv's share/ folder) before the build.
set -euo pipefail
VENV=$(realpath "${1:?usage: build_msgs.sh VENV_DIR [WORKSPACE_DIR]}")
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
WS=$(realpath -m "${2:-$ROOT/target/ros_ws}")
PY="$VENV/bin/python"
INC=$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')
SITE=$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
VER=$("$PY" -c 'import sys; print(f"{sys.version_info.major}.{sys.version_info.minor}")')
if [ ! -f "$INC/Python.h" ]; then
  echo "build_msgs.sh: no Python.h under $INC (install the Python development headers)" >&2
  exit 1
fi
{ grep -rlE "/opt/python/cp3[0-9]+-cp3[0-9]+" "$VENV/share" --include='*.cmake' 2>/dev/null || true; } | while read -r f; do
  sed -i -E "s|/opt/python/cp3[0-9]+-cp3[0-9]+/include/python$VER|$INC|g; s|/opt/python/cp3[0-9]+-cp3[0-9]+/lib/python$VER/site-packages|$SITE|g" "$f"
done
rm -rf "$WS/build" "$WS/install" "$WS/log"
mkdir -p "$WS/src"
ln -sfn "$ROOT/msgs/ros/pumpsph_msgs" "$WS/src/pumpsph_msgs"
(
  cd "$WS"
  export PATH="$VENV/bin:$PATH" AMENT_PREFIX_PATH="$VENV" CMAKE_PREFIX_PATH="$VENV"
  colcon build --event-handlers console_cohesion- --cmake-args -DBUILD_TESTING=OFF -DPython3_EXECUTABLE="$PY" > "$WS/build.log" 2>&1
) || { echo "build_msgs.sh: colcon build failed, see $WS/build.log and $WS/log/latest_build" >&2; tail -20 "$WS/build.log" >&2; exit 1; }
P="$WS/install/pumpsph_msgs"
echo "export PYTHONPATH=\"$P/lib/python$VER/site-packages\${PYTHONPATH:+:\$PYTHONPATH}\""
echo "export LD_LIBRARY_PATH=\"$P/lib\${LD_LIBRARY_PATH:+:\$LD_LIBRARY_PATH}\""
echo "export AMENT_PREFIX_PATH=\"$P:$VENV\""
