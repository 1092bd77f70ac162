#!/usr/bin/env bash
# The project's test command (the README's, and what .ci/run calls).
#
# 1. Rust: every crate's unit and integration tests (the solver is optimised even in the test
#    profile, see Cargo.toml), including coarse validation cases.
# 2. Real peers: an rclpy controller (ROS 2 Kilted from PyPI, Fast DDS), a Python eclipse-zenoh
#    listener and Python mcap / mcap-ros2-support / rosbags readers, against the built node.
#    Their Python packages are installed into a venv (.venv-peers, git-ignored) from PyPI, and
#    our ROS package msgs/ros/pumpsph_msgs is built with colcon against it
#    (tests/peers/build_msgs.sh, into target/ros_ws), so that the rclpy controller also
#    receives PumpState and FlowRate through ROS 2's own type support.
#    Set PUMPSPH_SKIP_PEERS=1 to run only the Rust tests.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo test --workspace"
cargo test --workspace --no-fail-fast 2>&1 | tee /tmp/pumpsph-cargo-test.log
status=${PIPESTATUS[0]}
if [ "$status" -ne 0 ]; then
  echo "cargo test failed (exit $status)"
  exit "$status"
fi

if [ "${PUMPSPH_SKIP_PEERS:-0}" = "1" ]; then
  echo "== peer tests skipped (PUMPSPH_SKIP_PEERS=1)"
  exit 0
fi
if [ ! -x tests/peers/run_peer_tests.sh ]; then
  echo "== no peer tests in this checkout"
  exit 0
fi

echo "== real-peer tests (rclpy, eclipse-zenoh, mcap, rosbags)"
venv=.venv-peers
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r tests/peers/requirements.txt -r tests/peers/requirements-colcon.txt
echo "== colcon build of msgs/ros/pumpsph_msgs"
eval "$(tests/peers/build_msgs.sh "$venv")"
export PUMPSPH_PEER_CUSTOM=1
cargo build -p pumpsph
tests/peers/run_peer_tests.sh "$PWD/target/debug/pumpsph" "$PWD/$venv/bin/python"
