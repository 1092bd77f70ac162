#!/usr/bin/env python3
"""Closed loop over ROS 2: a PI controller (rclpy) that holds the pump's discharge flow at a set
point by commanding the impeller speed, against the pumpsph node in lockstep mode.

Run the plant, then this controller (two shells, same ROS_DOMAIN_ID; README, "Closed loop"):

    pumpsph run launch_configs/node_pump_2d_control.toml --ros2
    python tests/peers/flow_controller_rclpy.py --setpoint 120

It needs pumpsph_msgs importable (PumpState carries the flow; build it with
tests/peers/build_msgs.sh). It reads the plant card from the latched /pump/plant_info
(transient-local, so it arrives although the node published it before this process started)
and takes the command limits from it, answers every /pump/state with one speed command on
/pump/cmd/speed_rpm (lockstep: the node waits for it before it advances), on simulated time
(dt from the states' stamps), and reports the real-time factor from /pump/state/stats.

Exit 0 when the node ended (health STOPPED), the mean flow over the last --check-window
simulated seconds is within --tolerance of the set point, and every command stayed inside the
node's limits; 1 otherwise. --flip-sign reverses the controller's action (it must then fail).
It also checks the other topics a ROS 2 peer sees, as the test of the node's interfaces:
the flange pressures, the shaft wrench (torque opposing the rotation) and /clock arrive, and
each /pump/discharge/flow (FlowRate) equals the PumpState flow of its stamp.
"""
import argparse
import json
import sys
import time

import rclpy
from geometry_msgs.msg import WrenchStamped
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure
from std_msgs.msg import Float64, String

from flow_pi import FlowPI, settled_error


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--setpoint", type=float, default=120.0, help="discharge flow set point, m^3/h")
    ap.add_argument("--kp", type=float, default=FlowPI.kp, help="rpm per m^3/h")
    ap.add_argument("--ki", type=float, default=FlowPI.ki, help="rpm per (m^3/h s)")
    ap.add_argument("--check-window", type=float, default=0.1, help="simulated s at the end over which the flow is judged")
    ap.add_argument("--tolerance", type=float, default=0.05, help="allowed relative error of the mean flow")
    ap.add_argument("--flip-sign", action="store_true", help="reverse the control action (a sign error: must fail)")
    ap.add_argument("--timeout", type=float, default=600.0, help="wall seconds")
    a = ap.parse_args()
    try:
        from pumpsph_msgs.msg import PumpState, PumpStateStats
    except ImportError as e:
        print(f"FAIL: pumpsph_msgs does not import ({e}); build it with tests/peers/build_msgs.sh", file=sys.stderr)
        return 1

    rclpy.init()
    node = rclpy.create_node("flow_controller")
    reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pub = node.create_publisher(Float64, "/pump/cmd/speed_rpm", reliable)
    pi = FlowPI(kp=a.kp, ki=a.ki, sign=-1.0 if a.flip_sign else 1.0)
    st = {"card": None, "states": [], "answered": set(), "last_t": None, "commands": [], "rtf": [], "done": False}

    def command(t, flow_m3h):
        dt = 0.0 if st["last_t"] is None else t - st["last_t"]
        st["last_t"] = t
        u = pi.update(a.setpoint, flow_m3h, dt)
        st["commands"].append(u)
        pub.publish(Float64(data=u))

    def on_state(m):
        t = m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec
        q = 3600.0 * m.flow_rate
        st["states"].append((t, q, m.shaft_speed_rpm))
        if m.health == 3:  # HEALTH_STOPPED: the run is over
            st["done"] = True
            return
        if t not in st["answered"]:
            st["answered"].add(t)
            command(t, q)

    def on_card(m):
        st["card"] = json.loads(m.data)
        lim = st["card"].get("command", {})
        pi.u_min = float(lim.get("min_rpm", pi.u_min))
        pi.u_max = float(lim.get("max_rpm", pi.u_max))
        # Bumpless transfer: the integral starts at the plant's speed (a warm start's).
        pi.integral = pi.clamp(float(st["card"].get("start", {}).get("shaft_rpm", 0.0)))

    node.create_subscription(String, "/pump/plant_info", on_card, latched)
    node.create_subscription(PumpState, "/pump/state", on_state, reliable)
    node.create_subscription(PumpStateStats, "/pump/state/stats", lambda m: st["rtf"].append(m.real_time_factor), reliable)
    from pumpsph_msgs.msg import FlowRate
    stamp = lambda h: h.stamp.sec + 1e-9 * h.stamp.nanosec
    st.update({"pressure": 0, "clock": 0, "torque": [], "flow": {}})
    count = lambda k: (lambda m: st.__setitem__(k, st[k] + 1))
    node.create_subscription(FluidPressure, "/pump/suction/pressure", count("pressure"), reliable)
    node.create_subscription(FluidPressure, "/pump/discharge/pressure", count("pressure"), reliable)
    node.create_subscription(WrenchStamped, "/pump/shaft/wrench", lambda m: st["torque"].append(m.wrench.torque.z), reliable)
    node.create_subscription(Clock, "/clock", count("clock"), QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST))
    node.create_subscription(FlowRate, "/pump/discharge/flow", lambda m: st["flow"].__setitem__(stamp(m.header), m.flow_rate), reliable)

    deadline = time.monotonic() + a.timeout
    # Discovery: the node's command subscription and state publisher, and the card (latched:
    # it comes although it was published before we joined). Then answer the first state (at
    # the card's start time), which the node published before our subscription matched if it
    # matched late: hold the plant's speed for that period.
    while pub.get_subscription_count() == 0 or node.count_publishers("/pump/state") == 0 or st["card"] is None:
        rclpy.spin_once(node, timeout_sec=0.1)
        if time.monotonic() > deadline:
            print(f"FAIL: discovery (command subscribers {pub.get_subscription_count()}, card {st['card'] is not None})", file=sys.stderr)
            return 1
    t0 = float(st["card"].get("start", {}).get("time_s", 0.0))
    if t0 not in st["answered"]:
        st["answered"].add(t0)
        st["last_t"] = t0
        st["commands"].append(pi.integral)
        pub.publish(Float64(data=pi.integral))
    while not st["done"] and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    end = time.monotonic() + 2.0  # the last samples of the other topics (bounded)
    while time.monotonic() < end and len(st["flow"]) < len(st["states"]):
        rclpy.spin_once(node, timeout_sec=0.1)
    node.destroy_node()
    rclpy.shutdown()
    return report(a, pi, st)


def report(a, pi, st):
    card = st["card"] or {}
    t0 = float(card.get("start", {}).get("time_s", 0.0))
    samples = [(t, q) for t, q, _ in st["states"] if t > t0]
    mean, err, n = settled_error(samples, a.setpoint, a.check_window)
    lim = (pi.u_min, pi.u_max)
    inside = all(lim[0] <= u <= lim[1] for u in st["commands"])
    rtf = [r for r in st["rtf"] if r == r and r > 0.0]
    print(f"plant card: {card.get('scene', {}).get('name')} at dp {card.get('spacing_m')} m, "
          f"{card.get('particles', {}).get('fluid')} fluid particles, commands {lim[0]}-{lim[1]} rpm")
    print(f"flow set point {a.setpoint:.1f} m3/h{' (sign flipped)' if a.flip_sign else ''}: "
          f"{len(st['commands'])} commands, {len(samples)} states, final speed {st['states'][-1][2] if st['states'] else float('nan'):.0f} rpm")
    print(f"mean flow over the last {a.check_window} s: {mean:.2f} m3/h ({n} samples), error {100 * err:+.2f} % (tolerance {100 * a.tolerance:.0f} %)")
    if rtf:
        print(f"real-time factor (from /pump/state/stats): {sum(rtf) / len(rtf):.4f}")
    flows = {round(t, 9): q / 3600.0 for t, q, _ in st["states"]}
    matched = [t for t in st["flow"] if round(t, 9) in flows]
    interfaces = {
        "flange pressures arrive": st["pressure"] >= len(st["states"]),
        "/clock arrives": st["clock"] > 0,
        "the fluid torque opposes the rotation": bool(st["torque"]) and st["torque"][-1] < 0.0,
        "each FlowRate equals the PumpState flow of its stamp": len(matched) >= len(st["states"]) - 1
        and all(abs(st["flow"][t] - flows[round(t, 9)]) <= 1e-12 * max(1.0, abs(flows[round(t, 9)])) for t in matched),
    }
    for k, v in interfaces.items():
        if not v:
            print(f"FAIL: {k}")
    ok = st["done"] and n >= 3 and abs(err) <= a.tolerance and inside and st["card"] is not None and all(interfaces.values())
    if not inside:
        print(f"FAIL: a command left the node's limits {lim}: {min(st['commands'])}..{max(st['commands'])}")
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
