#!/usr/bin/env python3
"""Closed loop over Zenoh: the PI flow controller of flow_controller_rclpy.py, as an
eclipse-zenoh peer (no ROS installation; CDR through rosbags' typestore).

    pumpsph run launch_configs/node_pump_2d_control.toml
    python tests/peers/flow_controller_zenoh.py --setpoint 120

Reads the plant card with a `get` on pump/plant_info (the node's queryable answers with it:
Zenoh's stand-in for a latched topic), answers every pump/state with one speed command on
pump/cmd/speed_rpm, and exits 0 when the mean flow over the last --check-window simulated
seconds is within --tolerance of the set point with every command inside the node's limits.
"""
import argparse
import json
import queue
import sys
import time

import zenoh

from flow_pi import FlowPI, settled_error
from pumpsph_types import typestore


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--connect", default="tcp/127.0.0.1:7447")
    ap.add_argument("--setpoint", type=float, default=120.0, help="m^3/h")
    ap.add_argument("--kp", type=float, default=FlowPI.kp, help="rpm per m^3/h")
    ap.add_argument("--ki", type=float, default=FlowPI.ki, help="rpm per (m^3/h s)")
    ap.add_argument("--check-window", type=float, default=0.1, help="simulated s")
    ap.add_argument("--tolerance", type=float, default=0.05)
    ap.add_argument("--flip-sign", action="store_true")
    ap.add_argument("--timeout", type=float, default=600.0, help="wall s")
    a = ap.parse_args()
    ts = typestore()
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("connect/endpoints", f'["{a.connect}"]')
    s = zenoh.open(conf)
    states = queue.Queue()
    sub = s.declare_subscriber("pump/state", lambda smp: states.put(ts.deserialize_cdr(bytes(smp.payload.to_bytes()), "pumpsph_msgs/msg/PumpState")))
    pub = s.declare_publisher("pump/cmd/speed_rpm")
    deadline = time.monotonic() + a.timeout
    card = None
    while card is None and time.monotonic() < deadline:
        for reply in s.get("pump/plant_info"):
            if reply.ok is not None:
                card = json.loads(ts.deserialize_cdr(bytes(reply.ok.payload.to_bytes()), "std_msgs/msg/String").data)
        if card is None:
            time.sleep(0.2)
    while not pub.matching_status.matching and time.monotonic() < deadline:
        time.sleep(0.01)
    if card is None:
        print("FAIL: no plant card from pump/plant_info", file=sys.stderr)
        return 1
    lim, start = card["command"], card["start"]
    pi = FlowPI(kp=a.kp, ki=a.ki, u_min=lim["min_rpm"], u_max=lim["max_rpm"], sign=-1.0 if a.flip_sign else 1.0)
    pi.integral = pi.clamp(start["shaft_rpm"])  # bumpless: start at the plant's speed
    Float64 = ts.types["std_msgs/msg/Float64"]
    send = lambda u: pub.put(bytes(ts.serialize_cdr(Float64(data=u), "std_msgs/msg/Float64")))
    # The node waits at its start time for the first command (that state may have gone out
    # before our subscriber matched): hold its speed; then one command per state.
    t0 = start["time_s"]
    answered, last_t, samples, commands, done = {t0}, t0, [], [pi.integral], False
    send(commands[-1])
    while not done and time.monotonic() < deadline:
        try:
            m = states.get(timeout=1.0)
        except queue.Empty:
            continue
        t = m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec
        q = 3600.0 * m.flow_rate
        if t > t0:
            samples.append((t, q))
        done = m.health == 3
        if not done and t not in answered:
            answered.add(t)
            commands.append(pi.update(a.setpoint, q, t - last_t))
            last_t = t
            send(commands[-1])
    sub.undeclare()
    s.close()
    mean, err, n = settled_error(samples, a.setpoint, a.check_window)
    inside = all(pi.u_min <= u <= pi.u_max for u in commands)
    print(f"zenoh flow controller: card {card['scene']['name']} dp {card['spacing_m']} m; {len(commands)} commands; "
          f"mean flow over the last {a.check_window} s {mean:.2f} m3/h against {a.setpoint:.1f} ({100 * err:+.2f} %, {n} samples)")
    ok = done and n >= 3 and abs(err) <= a.tolerance and inside
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
