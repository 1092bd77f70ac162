"""Shared helpers of the Python peers: a rosbags typestore with pumpsph_msgs registered
from the .msg files in msgs/ros, for decoding CDR payloads received over Zenoh."""
from pathlib import Path

from rosbags.typesys import Stores, get_types_from_msg, get_typestore

ROOT = Path(__file__).resolve().parents[2]


def typestore():
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for msg in sorted((ROOT / "msgs/ros/pumpsph_msgs/msg").glob("*.msg")):
        types.update(get_types_from_msg(msg.read_text(), f"pumpsph_msgs/msg/{msg.stem}"))
    store.register(types)
    return store
