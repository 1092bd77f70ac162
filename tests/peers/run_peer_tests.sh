#!/usr/bin/env bash
# Real-peer tests of the pumpsph node. Builds nothing.
# Usage: tests/peers/run_peer_tests.sh PATH/TO/pumpsph [PYTHON]
#   PYTHON: an interpreter with ros-rclpy ros-std-msgs ros-sensor-msgs ros-geometry-msgs
#   ros-rosgraph-msgs ros-rmw-fastrtps-cpp eclipse-zenoh mcap mcap-ros2-support rosbags
#   (default /tmp/venv-ros/bin/python).
#   PUMPSPH_PEER_CUSTOM=1: the environment holds our colcon-built pumpsph_msgs (eval the output
#   of tests/peers/build_msgs.sh), and the rclpy controller checks PumpState and FlowRate too.
# Runs from the workspace root; exits non-zero if any peer test fails.
set -u
BIN=$(realpath "${1:?usage: run_peer_tests.sh PATH/TO/pumpsph [PYTHON]}")
PY=${2:-/tmp/venv-ros/bin/python}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
cd "$ROOT"
OUT=$(mktemp -d /tmp/pumpsph-peers.XXXXXX)
export RMW_IMPLEMENTATION=rmw_fastrtps_cpp ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-57}
FAILED=()
pass() { echo "== PASS: $1"; }
fail() { echo "== FAIL: $1"; FAILED+=("$1"); }

wait_node() { # pid, name, seconds
  local pid=$1 name=$2 t=$3
  for _ in $(seq $((t * 10))); do kill -0 "$pid" 2>/dev/null || { wait "$pid"; return $?; }; sleep 0.1; done
  echo "$name: node still running after ${t}s, killing"; kill -INT "$pid"; wait "$pid"; return 124
}

# 1. rclpy controller over DDS, lockstep (the standard types only: without our colcon-built
#    pumpsph_msgs; with them, the closed loop below checks the same topics and ours).
if [ "${PUMPSPH_PEER_CUSTOM:-0}" != "1" ]; then
  "$BIN" run launch_configs/node_lockstep.toml --ros2 --quiet --end-time 0.8 --record-file "$OUT/ros2.mcap" > "$OUT/node_ros2.log" 2>&1 &
  NODE=$!
  if timeout 150 "$PY" tests/peers/rclpy_controller.py --samples 16; then r=0; else r=1; fi
  wait_node $NODE rclpy 60; n=$?
  [ $r -eq 0 ] && [ $n -eq 0 ] && pass "rclpy controller (DDS)" || { fail "rclpy controller (DDS) (peer $r, node $n)"; tail -5 "$OUT/node_ros2.log"; }
fi

# 2. eclipse-zenoh peer, lockstep.
"$BIN" run launch_configs/node_lockstep.toml --quiet --end-time 0.8 --record-file "$OUT/zenoh.mcap" > "$OUT/node_zenoh.log" 2>&1 &
NODE=$!
if timeout 150 "$PY" tests/peers/zenoh_listener.py --samples 12; then r=0; else r=1; fi
wait_node $NODE zenoh 60; n=$?
[ $r -eq 0 ] && [ $n -eq 0 ] && pass "zenoh peer" || { fail "zenoh peer (peer $r, node $n)"; tail -5 "$OUT/node_zenoh.log"; }

# 2b. The closed loops (README, "Closed loop"): a PI controller holds the discharge flow at
#     100 m3/h by commanding the speed of the warm 2D pump (7 mm, from 1000 rpm at 0.2 s),
#     over ROS 2 (rclpy, needs our pumpsph_msgs: with PUMPSPH_PEER_CUSTOM=1). It must end
#     within 5 % of the set point with every command inside the node's limits.
if [ "${PUMPSPH_PEER_CUSTOM:-0}" = "1" ]; then
  "$BIN" run launch_configs/node_pump_2d_control.toml --ros2 --quiet --end-time 0.35 --record-file "$OUT/pi_ros2.mcap" > "$OUT/node_pi_ros2.log" 2>&1 &
  NODE=$!
  if (cd tests/peers && timeout 400 "$PY" flow_controller_rclpy.py --setpoint 100 --check-window 0.05); then r=0; else r=1; fi
  wait_node $NODE "rclpy flow loop" 60; n=$?
  [ $r -eq 0 ] && [ $n -eq 0 ] && pass "closed loop over ROS 2 (rclpy PI, flow within 5 %)" || { fail "closed loop over ROS 2 (peer $r, node $n)"; tail -5 "$OUT/node_pi_ros2.log"; }
fi
# The Zenoh closed loop (tests/peers/flow_controller_zenoh.py, the same controller) is a
# shipped example, run by hand (README, "Closed loop"; measured: +0.42 %, and -60 % with the
# sign flipped): one closed loop in CI keeps it inside its budget.

# 3. A run stopped by SIGINT once under way (waits for the "plant ready" log line).
"$BIN" run launch_configs/node_paddle_loop.toml --end-time 60 --quiet --record-file "$OUT/sigint.mcap" > "$OUT/node_sigint.log" 2>&1 &
NODE=$!
for _ in $(seq 600); do grep -q "plant ready" "$OUT/node_sigint.log" && break; sleep 0.1; done
for _ in $(seq 600); do s=$(stat -c %s "$OUT/sigint.mcap" 2>/dev/null || echo 0); [ "$s" -gt 20000 ] && break; sleep 0.1; done
kill -INT $NODE; wait $NODE; n=$?
[ $n -eq 0 ] && pass "SIGINT exit status" || fail "SIGINT exit status $n"

# 4. A run that hits a solver blow-up (exit status 2 by design).
"$BIN" run tests/scenes/node_blowup.toml --quiet --record-file "$OUT/blowup.mcap" > "$OUT/node_blowup.log" 2>&1; n=$?
[ $n -eq 2 ] && grep -q "SOLVER FAILURE" "$OUT/node_blowup.log" && pass "blow-up reported (exit 2)" || fail "blow-up run exit $n"

# 5. A rosbag2 directory (record.rosbag2 = true: metadata.yaml next to the .mcap), the paddle
#    plant's config with that one change.
sed -e "s|^scene = \"\([^\"]*\)\"|scene = \"$ROOT/launch_configs/\1\"|" -e "s|^rosbag2 = false|rosbag2 = true|" launch_configs/node_paddle_loop.toml > "$OUT/rosbag2.toml"
"$BIN" run "$OUT/rosbag2.toml" --quiet --end-time 0.3 --record-file "$OUT/bag" > "$OUT/node_rosbag2.log" 2>&1; n=$?
[ $n -eq 0 ] && [ -f "$OUT/bag/metadata.yaml" ] && pass "rosbag2 directory written" || fail "rosbag2 directory run exit $n"

# 6. Every recording (and the committed reference) read by mcap-ros2-support and rosbags (the
#    rosbag2 directory through its metadata.yaml).
FILES=(); for f in ros2 zenoh sigint blowup pi_ros2; do [ -f "$OUT/$f.mcap" ] && FILES+=("$OUT/$f.mcap"); done
CARDS=(--card "$OUT/zenoh.mcap"); [ -f "$OUT/pi_ros2.mcap" ] && CARDS+=(--card "$OUT/pi_ros2.mcap")
if "$PY" tests/peers/read_mcap.py "${FILES[@]}" "$OUT/bag" recordings/reference/paddle_loop_2d.mcap "${CARDS[@]}"; then
  pass "recordings read by mcap + rosbags"
else
  fail "recordings read by mcap + rosbags"
fi

echo "logs and recordings: $OUT"
if [ ${#FAILED[@]} -eq 0 ]; then echo "ALL PEER TESTS PASSED"; exit 0; fi
printf 'FAILED: %s\n' "${FAILED[@]}"; exit 1
