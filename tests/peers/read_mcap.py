#!/usr/bin/env python3
"""Read pumpsph recordings with the Python `mcap` + `mcap-ros2-support` reader and with
`rosbags` (AnyReader), decoding every message. Arguments: .mcap files or rosbag2 directories.
Exit 0 when every file is readable by both and every message decodes."""
import sys
from pathlib import Path

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader


def check_mcap(path: Path) -> int:
    n = 0
    topics = {}
    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        assert header.profile == "ros2", f"profile {header.profile!r}"
        for _schema, channel, _message, decoded in reader.iter_decoded_messages():
            topics[channel.topic] = topics.get(channel.topic, 0) + 1
            n += 1
            assert decoded is not None
        md = list(reader.iter_metadata())
    assert n > 0, "no messages"
    print(f"  mcap: {n} messages on {len(topics)} topics, metadata {[m.name for m in md]}")
    return n


def check_rosbags(path: Path) -> int:
    n = 0
    with AnyReader([path]) as r:
        for conn, _t, raw in r.messages():
            r.deserialize(raw, conn.msgtype)
            n += 1
    print(f"  rosbags: {n} messages")
    return n


def main(args):
    bad = 0
    for a in args:
        p = Path(a)
        print(p)
        try:
            files = sorted(p.glob("*.mcap")) if p.is_dir() else [p]
            n_mcap = sum(check_mcap(f) for f in files)
            n_rb = check_rosbags(p)
            assert n_mcap == n_rb, f"mcap {n_mcap} != rosbags {n_rb}"
        except Exception as e:  # noqa: BLE001
            print(f"  FAIL: {type(e).__name__}: {e}")
            bad += 1
    print("PASS" if bad == 0 else f"FAIL ({bad} files)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
