#!/usr/bin/env python3
"""A real Zenoh peer (eclipse-zenoh) for the pumpsph node in lockstep mode.

Connects to the node's endpoint, subscribes to every key under pump/ and to clock, decodes
the CDR payloads with rosbags (pumpsph_msgs registered from msgs/ros), and drives an rpm ramp
on pump/cmd/speed_rpm (CDR std_msgs/Float64), one command per received pump/state.
Exit 0 when all topics decoded and the ramp raised the measured speed, 1 otherwise.
"""
import argparse
import sys
import threading
import time

import zenoh

from pumpsph_types import typestore


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--connect", default="tcp/127.0.0.1:7447")
    ap.add_argument("--samples", type=int, default=10, help="minimum states expected")
    ap.add_argument("--timeout", type=float, default=120.0)
    a = ap.parse_args()
    ts = typestore()
    types = {
        "clock": "rosgraph_msgs/msg/Clock",
        "pump/state": "pumpsph_msgs/msg/PumpState",
        "pump/suction/pressure": "sensor_msgs/msg/FluidPressure",
        "pump/discharge/pressure": "sensor_msgs/msg/FluidPressure",
        "pump/suction/flow": "pumpsph_msgs/msg/FlowRate",
        "pump/discharge/flow": "pumpsph_msgs/msg/FlowRate",
        "pump/shaft/wrench": "geometry_msgs/msg/WrenchStamped",
        "pump/shaft/speed_rpm": "std_msgs/msg/Float64",
        "pump/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
        "pump/state/stats": "pumpsph_msgs/msg/PumpStateStats",
    }
    counts = {k: 0 for k in types}
    errors = []
    states = []
    lock = threading.Lock()
    cond = threading.Condition(lock)

    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("connect/endpoints", f'["{a.connect}"]')
    s = zenoh.open(conf)

    def on_sample(sample):
        key = str(sample.key_expr)
        ty = types.get(key)
        if ty is None:
            return
        try:
            msg = ts.deserialize_cdr(bytes(sample.payload.to_bytes()), ty)
        except Exception as e:  # noqa: BLE001 - report any decoding failure
            errors.append(f"{key}: {e}")
            return
        with cond:
            counts[key] += 1
            if key == "pump/state":
                states.append(msg)
                cond.notify_all()

    subs = [s.declare_subscriber("pump/**", on_sample), s.declare_subscriber("clock", on_sample)]
    pub = s.declare_publisher("pump/cmd/speed_rpm")
    Float64 = ts.types["std_msgs/msg/Float64"]

    def send(rpm):
        pub.put(bytes(ts.serialize_cdr(Float64(data=rpm), "std_msgs/msg/Float64")))

    deadline = time.monotonic() + a.timeout
    while not pub.matching_status.matching:
        if time.monotonic() > deadline:
            print("FAIL: no matching command subscriber", file=sys.stderr)
            return 1
        time.sleep(0.01)
    k = 1
    send(20.0)
    seen = 0
    with cond:
        while not (states and states[-1].health == 3):  # HEALTH_STOPPED: the node is done
            if not cond.wait(timeout=max(0.0, deadline - time.monotonic())):
                break
            while seen < len(states):
                seen += 1
                k += 1
                send(min(20.0 * k, 120.0))
    time.sleep(0.5)  # let the samples of the other keys that belong to the last state land
    for x in subs:
        x.undeclare()
    s.close()
    sp = [m.shaft_speed_rpm for m in states]
    tq = [m.shaft_torque for m in states]
    print(f"zenoh_listener: {counts}")
    if sp:
        print(f"  speed {sp[0]:.1f} -> {sp[-1]:.1f} rpm, torque {tq[0]:.3e} -> {tq[-1]:.3e} N m")
    missing = [k for k, n in counts.items() if n == 0 and k != "pump/diagnostics"]
    ok = not errors and not missing and len(sp) >= a.samples and sp[-1] > sp[0] + 50.0
    if errors:
        print("decode errors:", errors[:5])
    if missing:
        print("nothing received on:", missing)
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
