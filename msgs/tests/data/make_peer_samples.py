#!/usr/bin/env python3
"""Writes the peer-encoded samples that `msgs/tests/cross_check_samples.rs` decodes.

The sample values are those of `msgs/tests/common/mod.rs` (built here by
`cross_check_rosbags.samples`). Output, in `msgs/tests/data/peer_cdr/`:

- `<Type>.le.cdr`, `<Type>.be.cdr`: rosbags' CDR encoder, little and big endian, every type;
- `<Type>.rclpy.cdr`: `rclpy.serialization.serialize_message` (ROS 2 Kilted, rmw_fastrtps_cpp,
  i.e. Fast CDR: what a ROS 2 node puts on the wire and in a bag), every standard type. Our own
  `pumpsph_msgs` types need a colcon build of `msgs/ros/pumpsph_msgs` to be importable by rclpy;
  they are covered by rosbags here and by the rclpy peer test (`tests/peers/`, `--custom`).

Run once after changing a sample or a message definition, from the workspace root, in a venv
with the packages of `tests/peers/requirements.txt` plus `ros-diagnostic-msgs`:

    RMW_IMPLEMENTATION=rmw_fastrtps_cpp python msgs/tests/data/make_peer_samples.py
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from cross_check_rosbags import make_store, samples  # noqa: E402

OUT = HERE / 'peer_cdr'


def rclpy_value(store_value, module_type):
    """The rosbags value `store_value` as an instance of the rclpy message class `module_type`."""
    msg = module_type()
    for name in msg.get_fields_and_field_types():
        v = getattr(store_value, name)
        field_type = type(getattr(msg, name))
        if hasattr(v, '__dataclass_fields__'):
            v = rclpy_value(v, field_type)
        elif isinstance(v, list):
            elems = msg.get_fields_and_field_types()[name]
            inner = elems.split('<', 1)[1].rstrip('>')  # e.g. sequence<diagnostic_msgs/KeyValue>
            pkg, cls = inner.split('/')
            mod = importlib.import_module(f'{pkg}.msg')
            v = [rclpy_value(e, getattr(mod, cls)) for e in v]
        elif msg.get_fields_and_field_types()[name] == 'octet':
            # rclpy wants bytes for `byte` fields; an int is accepted but serialised as garbage.
            v = bytes([v])
        setattr(msg, name, v)
    return msg


def main() -> int:
    from rclpy.serialization import serialize_message

    store, store_id = make_store()
    OUT.mkdir(exist_ok=True)
    written = []
    for name, (typename, value) in samples(store).items():
        for order, little in (('le', True), ('be', False)):
            path = OUT / f'{name}.{order}.cdr'
            path.write_bytes(bytes(store.serialize_cdr(value, typename, little_endian=little)))
            written.append(path.name)
        pkg, _, cls = typename.split('/')
        if pkg == 'pumpsph_msgs':
            continue
        msg_type = getattr(importlib.import_module(f'{pkg}.msg'), cls)
        path = OUT / f'{name}.rclpy.cdr'
        path.write_bytes(serialize_message(rclpy_value(value, msg_type)))
        written.append(path.name)
    print(f'rosbags typestore {store_id.value}; wrote {len(written)} files to {OUT}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
