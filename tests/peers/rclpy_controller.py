#!/usr/bin/env python3
"""A real ROS 2 controller (rclpy, Fast DDS) for the pumpsph node in lockstep mode.

It publishes an rpm ramp on /pump/cmd/speed_rpm (std_msgs/Float64, reliable), one command per
received /pump/shaft/speed_rpm sample, and receives the flange pressures
(sensor_msgs/FluidPressure), the shaft wrench (geometry_msgs/WrenchStamped) and /clock
(best effort). pumpsph_msgs (PumpState, FlowRate) are not available to a pip-installed rclpy
without a colcon build, so this peer checks the standard-type topics only.

Exit 0 when the ramp raised the measured speed and changed the torque, 1 otherwise.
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
    a = ap.parse_args()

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

    deadline = time.monotonic() + a.timeout
    # Wait for the node's command subscription (discovery), then answer the first state.
    # Also wait until the node's state publishers are discovered, so that the answer to the
    # first command is not published before our subscriptions match (lockstep would stall).
    while pub.get_subscription_count() == 0 or node.count_publishers("/pump/shaft/speed_rpm") == 0 or node.count_publishers("/pump/shaft/wrench") == 0:
        rclpy.spin_once(node, timeout_sec=0.1)
        if time.monotonic() > deadline:
            print("FAIL: the node's command subscription never matched", file=sys.stderr)
            return 1
    send()
    while len(got["speed"]) < a.samples and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    # Let the last in-flight samples of the other topics arrive (bounded).
    end = time.monotonic() + 2.0
    while time.monotonic() < end and (got["suction"] < len(got["speed"]) or got["clock"] == 0):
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
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
