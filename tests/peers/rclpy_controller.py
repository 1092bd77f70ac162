#!/usr/bin/env python3
"""A real ROS 2 controller (rclpy, Fast DDS) for the pumpsph node in lockstep mode.

It publishes an rpm ramp on /pump/cmd/speed_rpm (std_msgs/Float64, reliable), one command per
received /pump/shaft/speed_rpm sample, and receives the flange pressures
(sensor_msgs/FluidPressure), the shaft wrench (geometry_msgs/WrenchStamped) and /clock
(best effort). With --custom it also receives our own types, built from msgs/ros/pumpsph_msgs
with colcon (tests/peers/build_msgs.sh): /pump/state (PumpState) and /pump/discharge/flow
(FlowRate), decoded by ROS 2's own type support, not by ours.

Exit 0 when the ramp raised the measured speed and changed the torque (and, with --custom,
every PumpState's speed is the speed topic's sample of the same step, steps and stamps rise,
and each discharge FlowRate equals the PumpState of its stamp), 1 otherwise.
Environment: RMW_IMPLEMENTATION=rmw_fastrtps_cpp, ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST,
ROS_DOMAIN_ID (same as the node).
"""
import argparse
import sys
import time

import rclpy
from geometry_msgs.msg import WrenchStamped
from rclpy.qos import QoSProfile, ReliabilityPolicy, HistoryPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure
from std_msgs.msg import Float64


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ramp-step", type=float, default=20.0)
    ap.add_argument("--max-rpm", type=float, default=120.0)
    ap.add_argument("--samples", type=int, default=16, help="speed samples to receive (the node's states after t = 0, the final one included)")
    ap.add_argument("--timeout", type=float, default=120.0, help="wall seconds")
    ap.add_argument("--custom", action="store_true", help="also check /pump/state and /pump/discharge/flow (pumpsph_msgs must import)")
    a = ap.parse_args()
    if a.custom:
        try:
            from pumpsph_msgs.msg import FlowRate, PumpState
        except ImportError as e:
            print(f"FAIL: --custom, but pumpsph_msgs does not import ({e}); build it with tests/peers/build_msgs.sh", file=sys.stderr)
            return 1

    rclpy.init()
    node = rclpy.create_node("rclpy_controller")
    got = {"speed": [], "torque": [], "suction": 0, "discharge": 0, "clock": 0}
    reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
    best_effort = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST)
    pub = node.create_publisher(Float64, "/pump/cmd/speed_rpm", reliable)
    k = [1]

    def send():
        rpm = min(a.ramp_step * k[0], a.max_rpm)
        k[0] += 1
        pub.publish(Float64(data=rpm))

    def on_speed(m):
        got["speed"].append(m.data)
        send()

    node.create_subscription(Float64, "/pump/shaft/speed_rpm", on_speed, reliable)
    node.create_subscription(WrenchStamped, "/pump/shaft/wrench", lambda m: got["torque"].append(m.wrench.torque.z), reliable)
    node.create_subscription(FluidPressure, "/pump/suction/pressure", lambda m: got.__setitem__("suction", got["suction"] + 1), reliable)
    node.create_subscription(FluidPressure, "/pump/discharge/pressure", lambda m: got.__setitem__("discharge", got["discharge"] + 1), reliable)
    node.create_subscription(Clock, "/clock", lambda m: got.__setitem__("clock", got["clock"] + 1), best_effort)
    got["state"], got["flow"] = [], {}
    if a.custom:
        stamp = lambda h: h.stamp.sec * 1_000_000_000 + h.stamp.nanosec
        node.create_subscription(PumpState, "/pump/state", lambda m: got["state"].append((stamp(m.header), m.step, m.shaft_speed_rpm, m.flow_rate, m.health)), reliable)
        node.create_subscription(FlowRate, "/pump/discharge/flow", lambda m: got["flow"].__setitem__(stamp(m.header), (m.header.frame_id, m.flow_rate)), reliable)

    deadline = time.monotonic() + a.timeout
    # Wait for the node's command subscription (discovery), then answer the first state.
    # Also wait until the node's state publishers are discovered, so that the answer to the
    # first command is not published before our subscriptions match (lockstep would stall).
    watched = ["/pump/shaft/speed_rpm", "/pump/shaft/wrench"] + (["/pump/state", "/pump/discharge/flow"] if a.custom else [])
    while pub.get_subscription_count() == 0 or any(node.count_publishers(t) == 0 for t in watched):
        rclpy.spin_once(node, timeout_sec=0.1)
        if time.monotonic() > deadline:
            print("FAIL: the node's command subscription never matched", file=sys.stderr)
            return 1
    send()
    while len(got["speed"]) < a.samples and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    # Let the last in-flight samples of the other topics arrive (bounded).
    end = time.monotonic() + 2.0
    behind = lambda: got["suction"] < len(got["speed"]) or got["clock"] == 0 or (a.custom and len(got["state"]) < len(got["speed"]))
    while time.monotonic() < end and behind():
        rclpy.spin_once(node, timeout_sec=0.1)
    node.destroy_node()
    rclpy.shutdown()

    sp, tq = got["speed"], got["torque"]
    print(f"rclpy_controller: {len(sp)} speed, {len(tq)} wrench, {got['suction']}/{got['discharge']} pressure, {got['clock']} clock samples")
    if sp:
        print(f"  speed {sp[0]:.1f} -> {sp[-1]:.1f} rpm, torque {tq[0] if tq else float('nan'):.3e} -> {tq[-1] if tq else float('nan'):.3e} N m")
    ok = (
        len(sp) >= a.samples
        and sp[-1] > sp[0] + 50.0
        and len(tq) >= 2
        and tq[-1] < 0.0
        and abs(tq[-1] - tq[0]) > 0.2 * abs(tq[0])
        and got["suction"] > 0
        and got["discharge"] > 0
        and got["clock"] > 0
    )
    if a.custom:
        st, fl = got["state"], got["flow"]
        matched = [(s, fl[s[0]]) for s in st if s[0] in fl]
        print(f"  {len(st)} PumpState, {len(fl)} FlowRate samples, {len(matched)} matched by stamp; state speeds {[round(s[2], 1) for s in st[:4]]}...")
        checks = {
            "a PumpState for every speed sample": len(st) >= len(sp),
            "PumpState speeds are the speed topic's": [s[2] for s in st[: len(sp)]] == sp[: len(st)],
            "steps and stamps rise": all(b[0] > x[0] and b[1] > x[1] for x, b in zip(st, st[1:])),
            "discharge FlowRate = PumpState.flow_rate at each stamp": len(matched) >= len(st) - 1 and all(f == ("discharge", s[3]) for s, f in matched),
            "finite flow": all(s[3] == s[3] and abs(s[3]) < 1e3 for s in st),
        }
        for k, v in checks.items():
            if not v:
                print(f"  FAIL: {k}")
        ok = ok and all(checks.values())
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
